"""The console's node: master_console."""
