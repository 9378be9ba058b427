# tests of the validation layer (filled in below)
