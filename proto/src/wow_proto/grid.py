"""The beat grid the artist owns: tempo and meter segments, warp anchors, and the beats they make.

The analysis proposes a grid; the artist corrects it (first downbeat, a nudge, a new tempo or meter from a bar
on, tap tempo, a dragged beat, a MIDI tempo map or a click track). The correction is stored in the project
as a `GridMap`, versioned with it, and read by snapping and by the compiler; a re-analysis never touches it.

All times here are track time [s; track time]: the grid belongs to the song, wherever the song sits in the
show (`AudioRef.offset_s` maps it to show time).

A segment starts on a downbeat and runs at one tempo and meter until the next segment. Anchors pin beat k
(counted from the first segment's first downbeat, 0-based) to a time; between two anchors the nominal grid is
stretched linearly, so dragging one beat marker warps its neighbours up to the next anchors, as a DAW's warp
markers do. Beats before the first segment (a pickup) are extrapolated back at the first segment's tempo.
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from typing import Literal, cast

import numpy as np
import numpy.typing as npt
from pydantic import Field, model_validator

from wow_proto.base import WowModel

F64 = npt.NDArray[np.float64]
I64 = npt.NDArray[np.int64]
MAX_BEATS = 200_000
"""More beats than a 2-hour show at 1,600 BPM: a grid beyond it is refused, not generated."""


MIN_TEMPO_BPM, MAX_TEMPO_BPM = 10.0, 400.0
"""A segment's beat tempo lies in (MIN, MAX] [1/min]."""
MAX_BEATS_PER_BAR = 32
MAX_TRACK_TIME_S = 86_400.0
"""Furthest from the track's start a grid time may be [s]: a day, far past any song."""


class GridError(ValueError):
    """A grid that cannot be built: overlapping segments, anchors out of order, too many beats."""


BeatUnit = Literal[1, 2, 4, 8, 16, 32, 64]
"""A time signature's denominator: the notated value of its beat (or of a third of it, when compound)."""
Subdivision = Literal[2, 3]


class GridSegment(WowModel):
    start_s: float = Field(
        ge=-MAX_TRACK_TIME_S,
        le=MAX_TRACK_TIME_S,
        description="Downbeat where the segment begins [s; track time]",
    )
    tempo_bpm: float = Field(gt=MIN_TEMPO_BPM, le=MAX_TEMPO_BPM, description="Beat tempo [1/min]")
    beats_per_bar: int = Field(ge=1, le=MAX_BEATS_PER_BAR, description="Beats in each bar [1]")
    beat_unit: BeatUnit = Field(
        default=4, description="Notated beat value: 4 = quarter, 8 = dotted quarter [1]"
    )
    subdivision: Subdivision = Field(default=2, description="Tatums per beat: 3 for compound meters [1]")

    @property
    def beat_s(self) -> float:
        return 60.0 / self.tempo_bpm


class GridAnchor(WowModel):
    beat: int = Field(ge=-10_000, le=MAX_BEATS, description="Beat index from the first downbeat [1]")
    t_s: float = Field(
        ge=-MAX_TRACK_TIME_S, le=MAX_TRACK_TIME_S, description="Where that beat sits [s; track time]"
    )


GridSource = Literal["analysis", "manual", "tap", "midi", "click"]


class GridMap(WowModel):
    """The artist's grid for one song."""

    source: GridSource = Field(default="manual", description="What the grid was last set from")
    segments: list[GridSegment] = Field(min_length=1, max_length=2000)
    anchors: list[GridAnchor] = Field(default_factory=list, max_length=MAX_BEATS)

    @model_validator(mode="after")
    def _ordered(self) -> GridMap:
        starts = [s.start_s for s in self.segments]
        if any(b <= a for a, b in itertools.pairwise(starts)):
            raise ValueError("grid segments must start in increasing time order")
        beats = [a.beat for a in self.anchors]
        times = [a.t_s for a in self.anchors]
        if any(b <= a for a, b in itertools.pairwise(beats)):
            raise ValueError("grid anchors must be in increasing beat order")
        if any(b <= a for a, b in itertools.pairwise(times)):
            raise ValueError("grid anchors must be in increasing time order")
        return self


class GridBeats(WowModel):
    """The beats a grid makes over a track (what snapping and the compiler read)."""

    beats_s: list[float] = Field(description="Beat times [s; track time]")
    beat_positions: list[int] = Field(description="Position in bar, 1 = downbeat [1]")
    bar_numbers: list[int] = Field(description="Bar of each beat, 1 = first full bar [1]")
    tempo_bpm: list[float] = Field(description="Local tempo at each beat [1/min]")
    tatums: list[Subdivision] = Field(
        default_factory=list, description="Tatums in each beat: its segment's subdivision [1]"
    )


# ---- the pure grid ------------------------------------------------------------------------------------
def _nominal(grid: GridMap, duration_s: float) -> tuple[F64, I64, I64, I64]:
    """Beat times before warping, their position in the bar, bar number (0 = the pickup) and tatums.

    The first segment is extended back as far as the track's start or the earliest anchor needs, the last one
    on as far as the track's end or the latest anchor needs; what falls outside the track is cropped later.
    """
    first = grid.segments[0]
    lowest = min([a.beat for a in grid.anchors], default=0)
    pickup = max(int(np.ceil(first.start_s / first.beat_s)) + 1, -lowest)
    if pickup > MAX_BEATS:  # before they are made: a first downbeat an hour in is a quarter million beats
        raise GridError(f"the grid would have more than {MAX_BEATS} beats before its first downbeat")
    times = [first.start_s - k * first.beat_s for k in range(pickup, 0, -1)]
    pos = [(-k) % first.beats_per_bar + 1 for k in range(pickup, 0, -1)]
    bars = [0] * pickup
    tatums = [first.subdivision] * pickup
    bar = 1
    for i, seg in enumerate(grid.segments):
        if i + 1 < len(grid.segments):
            count = max(1, int(np.ceil((grid.segments[i + 1].start_s - seg.start_s) / seg.beat_s - 1e-6)))
        else:
            highest = max([a.beat for a in grid.anchors], default=0) - len(times) + pickup
            count = max(int(np.floor((duration_s - seg.start_s) / seg.beat_s + 1e-9)) + 2, highest + 2, 1)
        if len(times) + count > MAX_BEATS:
            raise GridError(f"the grid would have more than {MAX_BEATS} beats")
        j = np.arange(count)
        times.extend((seg.start_s + j * seg.beat_s).tolist())
        pos.extend((j % seg.beats_per_bar + 1).tolist())
        bars.extend((bar + j // seg.beats_per_bar).tolist())
        tatums.extend([seg.subdivision] * count)
        bar += int(np.ceil(count / seg.beats_per_bar))
    as_int = [np.asarray(x, dtype=np.int64) for x in (pos, bars, tatums)]
    return np.asarray(times), as_int[0], as_int[1], as_int[2]


def _warp(times: F64, first_downbeat: int, anchors: list[GridAnchor]) -> F64:
    """Move anchored beats to their times and stretch the beats between anchors linearly."""
    if not anchors or len(times) == 0:
        return times
    idx = np.arange(len(times)) - first_downbeat
    a_beat = np.array([a.beat for a in anchors], dtype=np.int64)
    a_shift = np.array([a.t_s for a in anchors]) - times[a_beat + first_downbeat]
    # Outside the anchors the whole grid moves with the nearest anchor's shift.
    shift = np.interp(idx, a_beat.astype(np.float64), a_shift)
    out = times + shift
    if np.any(np.diff(out) <= 0):
        raise GridError("the anchors fold the grid: a beat would come before the one before it")
    return out


def grid_beats(grid: GridMap, duration_s: float) -> GridBeats:
    """Every beat of the grid inside [0, duration_s] [s; track time]."""
    times, pos, bars, tatums = _nominal(grid, duration_s)
    first_downbeat = int(np.argmax(bars >= 1))
    warped = _warp(times, first_downbeat, grid.anchors)
    keep = (warped >= -1e-9) & (warped <= duration_s + 1e-9)
    warped, pos, bars, tatums = warped[keep], pos[keep], bars[keep], tatums[keep]
    ibi = np.diff(warped)
    local = 60.0 / np.concatenate([ibi, ibi[-1:]]) if len(ibi) else np.full(len(warped), 0.0)
    return GridBeats(
        beats_s=[round(float(t), 6) for t in warped],
        beat_positions=pos.tolist(),
        bar_numbers=bars.tolist(),
        tempo_bpm=[round(float(b), 4) for b in local],
        tatums=[cast(Subdivision, int(n)) for n in tatums],
    )


def section_tatums(beats_s: F64, starts_s: F64, subdivisions: I64 | Sequence[int]) -> I64:
    """Each beat's tatums from the sections that start at starts_s [s] with those subdivisions: the last
    section that has begun by the beat (the first one before it); 2 where no section is told [1]."""
    beats_s = np.asarray(beats_s, dtype=np.float64)
    told = np.asarray(subdivisions, dtype=np.int64)
    if len(told) == 0:
        return np.full(len(beats_s), 2, dtype=np.int64)
    k = np.clip(np.searchsorted(np.asarray(starts_s), beats_s + 1e-9, side="right") - 1, 0, len(told) - 1)
    return np.asarray(np.where(told[k] == 3, 3, 2), dtype=np.int64)


def tatum_times(beats_s: F64, tatums: I64 | Sequence[int]) -> F64:
    """Every beat and the points that divide it into its tatums, up to the next beat [s]: the eighths of a
    quarter-note beat, the three eighths of a 6/8 beat. The last beat is not divided (nothing follows it)."""
    beats_s = np.asarray(beats_s, dtype=np.float64)
    if len(beats_s) < 2:
        return beats_s
    given = np.asarray(tatums, dtype=np.int64)[: len(beats_s) - 1]
    parts = np.full(len(beats_s) - 1, 2, dtype=np.int64)  # a beat whose division is not told: in two
    parts[: len(given)] = np.where(given == 3, 3, 2)
    start = np.repeat(beats_s[:-1], parts)
    step = np.repeat(np.diff(beats_s) / parts, parts)
    k = np.arange(len(start)) - np.repeat(np.cumsum(parts) - parts, parts)
    return np.concatenate([start + k * step, beats_s[-1:]])


def grid_from_beats(
    beats_s: F64,
    positions: I64,
    beats_per_bar: I64,
    source: GridSource = "analysis",
    notation: tuple[I64, I64] | None = None,
) -> GridMap:
    """A grid that reproduces tracked beats: one segment per run of bars at one meter, every beat anchored.

    This is what the artist starts editing from when they first correct an analysed grid. Each segment's
    tempo is the one that fits its tracked beat count between its first downbeat and the next segment's.
    ``notation`` gives each beat's notated value and tatums (``beat_unit``, ``subdivision``) where the
    source knows them, as a MIDI time signature does: 6/8 is two beats of 8 in threes, 2/4 two of 4 in
    twos. Without it every beat is a quarter in twos; an audio analysis hears beats, not their notation.
    """
    beats_s = np.asarray(beats_s, dtype=np.float64)
    positions = np.asarray(positions, dtype=np.int64)
    if len(beats_s) < 2:
        raise GridError("a grid needs at least two beats")
    downs = np.flatnonzero(positions == 1)
    if len(downs) == 0:
        downs = np.array([0])
    d0 = int(downs[0])
    units, subs = notation if notation is not None else (np.full(len(beats_s), 4), np.full(len(beats_s), 2))

    def meter(k: int | np.integer) -> tuple[int, int, int]:
        return int(beats_per_bar[k]) if len(beats_per_bar) else 4, int(units[k]), int(subs[k])

    starts = [d for i, d in enumerate(downs) if i == 0 or meter(d) != meter(downs[i - 1])]
    segments: list[GridSegment] = []
    for i, d in enumerate(starts):
        stop = starts[i + 1] if i + 1 < len(starts) else len(beats_s) - 1
        span = beats_s[stop] - beats_s[d] if stop > d else 0.5
        bpm = 60.0 * max(int(stop) - int(d), 1) / float(span)
        m, unit, sub = meter(d)
        tempo = float(np.clip(bpm, MIN_TEMPO_BPM + 0.5, MAX_TEMPO_BPM))
        segments.append(
            GridSegment(
                start_s=float(beats_s[d]),
                tempo_bpm=tempo,
                beats_per_bar=m,
                beat_unit=cast(BeatUnit, unit),
                subdivision=cast(Subdivision, sub),
            )
        )
    anchors = [GridAnchor(beat=k - d0, t_s=float(t)) for k, t in enumerate(beats_s)]
    return GridMap(source=source, segments=segments, anchors=anchors)
