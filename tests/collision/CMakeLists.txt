# tests of the collision layer (filled in below)
