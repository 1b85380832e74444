# Targets of bench/ are added here as they land.
