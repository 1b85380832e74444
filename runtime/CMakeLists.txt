# Targets of runtime/ are added here as they land.
