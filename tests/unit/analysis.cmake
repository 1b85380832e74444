# tests of the analysis area
