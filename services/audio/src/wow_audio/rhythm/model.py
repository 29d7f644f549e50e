"""The tracker's beat and downbeat network, run with numpy: a small temporal convolutional network.

Input: the log-semitone spectrogram (102 bands × frames at 100 fps). A 3-tap convolution to CHANNELS
channels, then one residual block per dilation (a KERNEL-tap dilated convolution and an ELU), then a 1 × 1
convolution to two logits per frame: beat and downbeat. The receptive field is about ±20 s, enough to hear
bars and phrases, which is what tells a beat from an off-beat.

Two networks of this shape run, and their activations are averaged (an ensemble): `model.npz`, trained by
`bench/rhythm_train.py` on public-domain music rendered from music21's corpus, and `model_game.npz`,
trained on the same excerpts plus excerpts of Freedoom's soundtrack (BSD), sequenced game music with a drum
kit. Either alone loses somewhere the pair does not (bench/RESULTS.md, "Rhythm, eighth run"). The weights
(~0.15 MB each) are this project's own, MIT like the rest of the project.
"""

from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import numpy.typing as npt

F32 = npt.NDArray[np.float32]
CHANNELS = 24
KERNEL = 5
DILATIONS = (1, 2, 4, 8, 16, 32, 64, 128, 256, 512)
MODEL_PATH = Path(__file__).with_name("model.npz")
MODEL_PATHS = (MODEL_PATH, MODEL_PATH.with_name("model_game.npz"))
"""The ensemble's networks."""


class ModelMissingError(RuntimeError):
    """The network's weights are not installed with the package."""


def load_weights(path: Path) -> dict[str, F32]:
    """A weights file as bench/rhythm_train.py writes it (its "meta" entry left out)."""
    with np.load(path) as z:
        return {k: z[k].astype(np.float32) for k in z.files if k != "meta"}


@functools.cache
def _ensemble() -> tuple[dict[str, F32], ...]:
    missing = [str(p) for p in MODEL_PATHS if not p.exists()]
    if missing:
        raise ModelMissingError(f"{', '.join(missing)} missing; train with `python -m bench.rhythm_train`")
    return tuple(load_weights(p) for p in MODEL_PATHS)


def available() -> bool:
    return all(p.exists() for p in MODEL_PATHS)


def _conv(x: F32, w: F32, b: F32, dilation: int = 1) -> F32:
    """'Same' 1-D convolution of x (C_in, T) with w (C_out, C_in, K), as torch's Conv1d computes it."""
    c_out, _c_in, k = w.shape
    pad = dilation * (k - 1) // 2
    xp = np.pad(x, ((0, 0), (pad, pad)))
    t = x.shape[1]
    out = np.broadcast_to(b[:, None], (c_out, t)).copy()
    for j in range(k):
        out += w[:, :, j] @ xp[:, j * dilation : j * dilation + t]
    return out


def _elu(x: F32) -> F32:
    """ELU(x) = max(x, 0) + exp(min(x, 0)) − 1, in x's own buffer (x is a temporary). exp, not expm1:
    numpy vectorises float32 exp and not expm1, and the absolute error (~1e-7) is far below the weights'."""
    neg = np.minimum(x, np.float32(0.0))
    np.exp(neg, out=neg)
    neg -= np.float32(1.0)
    np.maximum(x, np.float32(0.0), out=x)
    x += neg
    return x


def activations(log_bands: F32, weights: dict[str, F32] | None = None) -> tuple[F32, F32]:
    """Beat and downbeat probabilities per frame [1; 0–1]: the mean of the ensemble's, or of one network's
    when its weights are given."""
    if weights is not None:
        return _network(log_bands, weights)
    outs = [_network(log_bands, w) for w in _ensemble()]
    beat, down = (np.mean([o[i] for o in outs], axis=0).astype(np.float32) for i in (0, 1))
    return beat, down


def _network(log_bands: F32, w: dict[str, F32]) -> tuple[F32, F32]:
    h = _elu(_conv(log_bands.astype(np.float32), w["inp.weight"], w["inp.bias"]))
    for i, d in enumerate(DILATIONS):
        h += _elu(_conv(h, w[f"blocks.{i}.conv.weight"], w[f"blocks.{i}.conv.bias"], d))
    logits = _conv(h, w["out.weight"], w["out.bias"])
    prob = 1.0 / (1.0 + np.exp(-logits))
    return prob[0].astype(np.float32), prob[1].astype(np.float32)
