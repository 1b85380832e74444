# tests of the observers area
