"""Effects that land on the beat the audience hears: each actuator is commanded its lead time early.

The tracks the compiler renders are what the audience should see ("as seen"): a jet clip on a beat means the
column stands at its height on that beat. A laminar jet takes time to rise (the pump's latency plus the
water's flight, calibrated per nozzle in `FleetConfig.effects`), a light its driver latency. And sound is
slow: an audience `audience_from_speakers_m` away hears each beat that much later (343 m/s), while it sees
the boats at once. So every effect channel in the show file is its as-seen channel shifted by

    lead = actuator latency − audience_from_speakers_m / 343 m/s

(earlier for a positive lead). The preview shows the as-seen channels, which is what the audience sees.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import scipy.ndimage
from wow_proto.project import EffectTiming, JetCalibration

from wow_planner.compile.jet import JET_SLEW_MPS

F64 = npt.NDArray[np.float64]
SPEED_OF_SOUND_MPS = 343.0
LOOKAHEAD_S = 3.0


def sound_delay_s(timing: EffectTiming) -> float:
    """How late the audience hears the music [s]."""
    return timing.audience_from_speakers_m / SPEED_OF_SOUND_MPS


def light_lead_s(timing: EffectTiming) -> float:
    """How early a light command goes out [s] (negative: later than the show time)."""
    return timing.light_latency_s - sound_delay_s(timing)


def jet_lead_s(
    calibration: JetCalibration, height_m: F64, timing: EffectTiming, rate_hz: float = 10.0
) -> F64:
    """How early each jet sample must be commanded so the column stands at its height on time [s].

    The column a clip asks for takes the pump's slew (height / JET_SLEW_MPS) plus the water's rise to stand,
    so a sample's lead is that of the tallest column in the next LOOKAHEAD_S: the whole rising edge moves
    early together, and the column is at its height on the clip's first beat.
    """
    window = max(1, round(LOOKAHEAD_S * rate_hz))
    ahead = scipy.ndimage.maximum_filter1d(height_m, size=window, origin=-(window // 2), mode="nearest")
    rise = np.interp(ahead, calibration.heights_m, calibration.rise_s) + ahead / JET_SLEW_MPS
    return np.asarray(rise - sound_delay_s(timing), dtype=np.float64)


def advance_lights(lights: npt.NDArray[np.uint8], rate_hz: float, lead_s: float) -> npt.NDArray[np.uint8]:
    """The light frames (T, …) commanded lead_s early: frame k holds what must show at frame k + lead."""
    shift = round(lead_s * rate_hz)
    if shift == 0 or len(lights) == 0:
        return lights
    idx = np.clip(np.arange(len(lights)) + shift, 0, len(lights) - 1)
    return np.ascontiguousarray(lights[idx])


def advance_jet(
    heights_m: F64, valve: npt.NDArray[np.bool_], rate_hz: float, lead_s: F64
) -> tuple[F64, npt.NDArray[np.bool_]]:
    """One vessel's jet (T,) commanded early: the sample that must stand at t is sent at t − lead(t).

    The command times are kept in order (a taller column that needs more lead cannot overtake the one
    before it), then the command series is read back on the sample grid.
    """
    t = np.arange(len(heights_m)) / rate_hz
    sent = np.maximum.accumulate(t - lead_s)
    # Where two samples land on one command time the later one wins, as the pump can only follow one.
    sent = sent + np.arange(len(sent)) * 1e-9
    cmd_h = np.interp(t, sent, heights_m)
    cmd_v = np.interp(t, sent, valve.astype(np.float64)) >= 0.5
    return np.asarray(cmd_h, dtype=np.float64), cmd_v


def anticipate_slew(
    heights_m: F64, valve: npt.NDArray[np.bool_], rate_hz: float
) -> tuple[F64, npt.NDArray[np.bool_]]:
    """The rendered (T, n) jets moved early by their pump ramp only: what the audience sees when the show
    also leads by the water's rise, so a column stands at its height on the beat."""
    out_h = np.empty_like(heights_m)
    out_v = np.empty_like(valve)
    window = max(1, round(LOOKAHEAD_S * rate_hz))
    for i in range(heights_m.shape[1]):
        col = heights_m[:, i]
        ahead = scipy.ndimage.maximum_filter1d(col, size=window, origin=-(window // 2), mode="nearest")
        out_h[:, i], out_v[:, i] = advance_jet(col, valve[:, i], rate_hz, ahead / JET_SLEW_MPS)
    return out_h, out_v


def advance_effects(
    lights: npt.NDArray[np.uint8],
    heights_m: F64,
    valve: npt.NDArray[np.bool_],
    vessel_ids: list[str],
    timing: EffectTiming,
    light_hz: float,
    jet_hz: float,
) -> tuple[npt.NDArray[np.uint8], F64, npt.NDArray[np.bool_]]:
    """Every vessel's lights and jet as the show file carries them: commanded their actuators' lead early."""
    out_h = np.empty_like(heights_m)
    out_v = np.empty_like(valve)
    for i, vid in enumerate(vessel_ids):
        cal = timing.nozzles.get(vid, timing.jet)
        lead = jet_lead_s(cal, heights_m[:, i], timing, jet_hz)
        out_h[:, i], out_v[:, i] = advance_jet(heights_m[:, i], valve[:, i], jet_hz, lead)
    return advance_lights(lights, light_hz, light_lead_s(timing)), out_h, out_v
