# tests of the scenario area
