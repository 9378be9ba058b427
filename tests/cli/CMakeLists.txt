# tests of the cli layer (filled in below)
