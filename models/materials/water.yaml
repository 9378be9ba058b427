# Tap water at about 20 C.
name: water
kind: liquid
description: tap water at room temperature
bulk_density: 998
grain_diameter: 0
friction: 0.0
restitution: 0.0
cohesion: none
viscosity: 0.001
