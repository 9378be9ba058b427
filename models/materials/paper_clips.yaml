# Standard 28 mm steel paper clips (about 0.5 g each): they hook into each other, which acts
# like cohesion and jams small mouths; the diameter is a characteristic size of a clip.
name: paper_clips
kind: granular
description: standard 28 x 8 mm steel wire paper clips, tangle easily
bulk_density: 700
grain_diameter: 0.015
friction: 0.30
restitution: 0.30
cohesion: low
viscosity: 0.0
