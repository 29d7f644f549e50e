"""Light tracks as bytes: a zone's colour with its intensity applied, and a track's runs of one colour."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt


def lit_rgb(rgbi: npt.NDArray[np.uint8]) -> npt.NDArray[np.uint8]:
    """Colours with their intensity applied [0–255], from [..., (r, g, b, intensity·255)] bytes: what a zone
    shows. Integer rounding of colour × intensity / 255 equals rounding the exact quotient: a product of
    two bytes over 255 is never exactly half-way."""
    lit = (rgbi[..., :3].astype(np.uint16) * rgbi[..., 3:4] + 127) // 255
    return lit.astype(np.uint8)


def colour_runs(rgb: npt.NDArray[np.uint8]) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
    """(starts, ends) of the runs of one colour in an (n, 3) track: run k is samples [starts[k], ends[k])."""
    change = np.flatnonzero(np.any(rgb[1:] != rgb[:-1], axis=1)) + 1
    return np.concatenate([[0], change]).astype(np.intp), np.concatenate([change, [len(rgb)]]).astype(np.intp)
