"""``wow-vessel hil``: the boat's devices emulated at the wire, fed by the SITL physics."""
