"""The Raspberry Pi backend: the drivers composed into the agent's Backend and sensor source."""
