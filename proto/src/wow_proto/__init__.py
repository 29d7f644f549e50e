"""Way of Water wire contracts: every message that crosses a process boundary.

Nothing here performs I/O. Services, the vessel agent and the Studio (through the generated JSON Schemas)
all speak these models.
"""

API_VERSION = "v1"
PROTO_VERSION = "1.0.0"
