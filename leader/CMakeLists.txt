# Targets of leader/ are added here as they land.
