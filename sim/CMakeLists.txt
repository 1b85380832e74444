# Targets of sim/ are added here as they land.
