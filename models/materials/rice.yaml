# Long-grain white rice: grains about 7 x 2 mm; the diameter is the narrow dimension.
name: rice
kind: granular
description: long-grain white rice, grains about 7 x 2 mm
bulk_density: 850
grain_diameter: 0.002
friction: 0.45
restitution: 0.20
cohesion: none
viscosity: 0.0
