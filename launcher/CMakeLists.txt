# Targets of launcher/ are added here as they land.
