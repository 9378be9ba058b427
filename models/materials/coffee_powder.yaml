# Ground coffee: fine, cohesive powder that bridges in small openings; poured by tapping.
name: coffee_powder
kind: powder
description: medium-fine ground coffee, particles about 0.5 mm, cohesive
bulk_density: 350
grain_diameter: 0.0005
friction: 0.60
restitution: 0.05
cohesion: medium
viscosity: 0.0
