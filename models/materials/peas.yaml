# Dried whole green peas: round, free-flowing, "behave like water" (seed 001), 6-8 mm.
name: peas
kind: granular
description: dried whole green peas, round grains about 7 mm
bulk_density: 780
grain_diameter: 0.007
friction: 0.30
restitution: 0.40
cohesion: none
viscosity: 0.0
