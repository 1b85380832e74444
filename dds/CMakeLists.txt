# Targets of dds/ are added here as they land.
