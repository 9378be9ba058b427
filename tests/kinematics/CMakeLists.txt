# tests of the kinematics layer (filled in below)
