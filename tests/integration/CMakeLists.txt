# Integration tests: real processes over Cyclone DDS on loopback.
