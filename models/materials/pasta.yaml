# Dry elbow macaroni: curved tubes about 8 mm across and 15 mm long; slides easily on smooth
# plastic (the papers' B7-pasta overshoot).
name: pasta
kind: granular
description: dry elbow macaroni, tubes about 8 mm across and 15 mm long
bulk_density: 480
grain_diameter: 0.012
friction: 0.35
restitution: 0.30
cohesion: none
viscosity: 0.0
