# tests of the model layer (filled in below)
