# Tomato pizza sauce: a shear-thinning suspension; the viscosity is an effective value at
# pouring and squeezing shear rates (about 10-50 1/s).
name: sauce
kind: liquid
description: tomato pizza sauce, viscous and shear-thinning
bulk_density: 1080
grain_diameter: 0
friction: 0.0
restitution: 0.0
cohesion: none
viscosity: 2.5
