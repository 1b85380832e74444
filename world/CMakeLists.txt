# Targets of world/ are added here as they land.
