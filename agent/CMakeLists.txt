# Targets of agent/ are added here as they land.
