# Copper-coated steel BBs for toy air guns (seed 001 Fig. 10): 4.5 mm spheres, about 0.35 g
# each; steel at 7850 kg/m^3 in a random loose packing of about 0.6.
name: bbs
kind: granular
description: copper-coated steel BBs for toy guns, 4.5 mm spheres
bulk_density: 4700
grain_diameter: 0.0045
friction: 0.20
restitution: 0.60
cohesion: none
viscosity: 0.0
