# Targets of report/ are added here as they land.
