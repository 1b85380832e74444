# Targets of monitor/ are added here as they land.
