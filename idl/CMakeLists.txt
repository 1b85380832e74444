# Targets of idl/ are added here as they land.
