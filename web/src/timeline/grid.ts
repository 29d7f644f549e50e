/** The artist's beat grid (proto's GridMap): the beats it makes and the edits a DAW offers on it.
 *
 *  The same rules as wow_proto.grid (segments start on downbeats; anchors pin beat k, counted from the first
 *  downbeat, to a time and stretch the beats between anchors linearly; a pickup is extrapolated back at the
 *  first segment's tempo). Times are track time [s]. */

import type { Schemas } from "../api/client";

export type GridMap = Schemas<"showstore">["GridMap"];
export type GridSegment = Schemas<"showstore">["GridSegment"];
export type GridAnchor = Schemas<"showstore">["GridAnchor"];

export interface GridBeats {
  beatsS: number[];
  positions: number[];
  bars: number[];
  /** Each beat's index from the first downbeat (what an anchor's `beat` counts). */
  index: number[];
}

const beatS = (s: GridSegment): number => 60 / s.tempo_bpm;

function nominal(grid: GridMap, durationS: number): GridBeats {
  const first = grid.segments[0]!;
  const anchors = grid.anchors ?? [];
  const lowest = Math.min(0, ...anchors.map((a) => a.beat));
  const pickup = Math.max(Math.ceil(first.start_s / beatS(first)) + 1, -lowest);
  const out: GridBeats = { beatsS: [], positions: [], bars: [], index: [] };
  for (let k = pickup; k >= 1; k--) {
    out.beatsS.push(first.start_s - k * beatS(first));
    out.positions.push((((-k % first.beats_per_bar) + first.beats_per_bar) % first.beats_per_bar) + 1);
    out.bars.push(0);
    out.index.push(-k);
  }
  let bar = 1;
  grid.segments.forEach((seg, i) => {
    const next = grid.segments[i + 1];
    let count: number;
    if (next) count = Math.max(1, Math.ceil((next.start_s - seg.start_s) / beatS(seg) - 1e-6));
    else {
      const highest = Math.max(0, ...anchors.map((a) => a.beat)) - out.beatsS.length + pickup;
      count = Math.max(Math.floor((durationS - seg.start_s) / beatS(seg) + 1e-9) + 2, highest + 2, 1);
    }
    for (let j = 0; j < count; j++) {
      out.beatsS.push(seg.start_s + j * beatS(seg));
      out.positions.push((j % seg.beats_per_bar) + 1);
      out.bars.push(bar + Math.floor(j / seg.beats_per_bar));
      out.index.push(out.index.length - pickup);
    }
    bar += Math.ceil(count / seg.beats_per_bar);
  });
  return out;
}

function interp(x: number, xs: number[], ys: number[]): number {
  if (x <= xs[0]!) return ys[0]!;
  if (x >= xs.at(-1)!) return ys.at(-1)!;
  let i = 1;
  while (xs[i]! < x) i++;
  const f = (x - xs[i - 1]!) / (xs[i]! - xs[i - 1]!);
  return ys[i - 1]! + f * (ys[i]! - ys[i - 1]!);
}

/** Every beat of the grid inside [0, durationS] [s; track time]. */
export function gridBeats(grid: GridMap, durationS: number): GridBeats {
  const nom = nominal(grid, durationS);
  const firstDown = nom.bars.findIndex((b) => b >= 1);
  const anchors = grid.anchors ?? [];
  let times = nom.beatsS;
  if (anchors.length) {
    const aBeat = anchors.map((a) => a.beat);
    const aShift = anchors.map((a) => a.t_s - nom.beatsS[a.beat + firstDown]!);
    times = nom.beatsS.map((t, i) => t + interp(i - firstDown, aBeat, aShift));
  }
  const out: GridBeats = { beatsS: [], positions: [], bars: [], index: [] };
  times.forEach((t, i) => {
    if (t < -1e-9 || t > durationS + 1e-9) return;
    out.beatsS.push(t);
    out.positions.push(nom.positions[i]!);
    out.bars.push(nom.bars[i]!);
    out.index.push(nom.index[i]!);
  });
  return out;
}

/** A grid that reproduces tracked beats exactly (every beat anchored): where an artist's correction starts. */
export function gridFromBeats(beatsS: number[], positions: number[], beatsPerBar: number[], source: GridMap["source"] = "analysis"): GridMap {
  const downs = positions.flatMap((p, i) => (p === 1 ? [i] : []));
  if (!downs.length) downs.push(0);
  const d0 = downs[0]!;
  const starts = downs.filter((d, i) => i === 0 || beatsPerBar[d] !== beatsPerBar[downs[i - 1]!]);
  const segments: GridSegment[] = starts.map((d, i) => {
    const stop = starts[i + 1] ?? beatsS.length - 1;
    const span = stop > d ? beatsS[stop]! - beatsS[d]! : 0.5;
    const bpm = Math.min(400, Math.max(10.5, (60 * Math.max(stop - d, 1)) / span));
    return { start_s: beatsS[d]!, tempo_bpm: bpm, beats_per_bar: beatsPerBar[d] ?? 4, beat_unit: 4, subdivision: 2 };
  });
  return { source, segments, anchors: beatsS.map((t, k) => ({ beat: k - d0, t_s: t })) };
}

/** A plain grid at one tempo and meter, bar 1 at firstDownbeatS. */
export function steadyGrid(firstDownbeatS: number, tempoBpm: number, beatsPerBar: number): GridMap {
  return { source: "manual", segments: [{ start_s: firstDownbeatS, tempo_bpm: tempoBpm, beats_per_bar: beatsPerBar, beat_unit: 4, subdivision: 2 }], anchors: [] };
}

/** The whole grid moved by dtS (segments and anchors alike). */
export function nudge(grid: GridMap, dtS: number): GridMap {
  return {
    ...grid,
    source: "manual",
    segments: grid.segments.map((s) => ({ ...s, start_s: Math.max(0, s.start_s + dtS) })),
    anchors: (grid.anchors ?? []).map((a) => ({ ...a, t_s: a.t_s + dtS })),
  };
}

export const GRID_MIN_BPM = 10;
export const GRID_MAX_BPM = 400;

/** The whole grid in double time (factor 2) or half time (0.5), bar 1 where it is: every segment's tempo
 *  scales and each anchor moves to the beat it now is, so a grid the tracker took at the wrong metrical level
 *  is mended in one step. At half time the beats between fall away, with their anchors; at double time the
 *  new beats fall half-way between the anchored ones. Null when a tempo would leave the grid's range. */
export function scaleTempo(grid: GridMap, factor: 2 | 0.5): GridMap | null {
  const segments = grid.segments.map((s) => ({ ...s, tempo_bpm: s.tempo_bpm * factor }));
  if (segments.some((s) => !(s.tempo_bpm > GRID_MIN_BPM && s.tempo_bpm <= GRID_MAX_BPM))) return null;
  const anchors = (grid.anchors ?? []).flatMap((a) => {
    if (factor === 2) return [{ ...a, beat: a.beat * 2 }];
    return a.beat % 2 === 0 ? [{ ...a, beat: a.beat / 2 }] : [];
  });
  return { ...grid, source: "manual", segments, anchors };
}

/** Bar 1 moved to tS: the grid shifts so its first downbeat lands there. */
export function setFirstDownbeat(grid: GridMap, durationS: number, tS: number): GridMap {
  const made = gridBeats(grid, durationS);
  const i = made.bars.findIndex((b) => b >= 1);
  return nudge(grid, tS - (made.beatsS[i] ?? grid.segments[0]!.start_s));
}

/** From the bar containing tS on, a new tempo and meter (later segments and anchors after it are dropped). */
export function changeFromBar(grid: GridMap, durationS: number, tS: number, tempoBpm: number, beatsPerBar: number): GridMap {
  const made = gridBeats(grid, durationS);
  let start = made.beatsS[0] ?? 0;
  made.beatsS.forEach((t, i) => {
    if (made.positions[i] === 1 && t <= tS + 1e-9) start = t;
  });
  const kept = grid.segments.filter((s) => s.start_s < start - 1e-6);
  const seg: GridSegment = { start_s: start, tempo_bpm: tempoBpm, beats_per_bar: beatsPerBar, beat_unit: 4, subdivision: 2 };
  // Anchors up to the new bar stay (they pin what the artist already fixed); after it the new tempo rules.
  const at = made.beatsS.findIndex((t) => Math.abs(t - start) < 1e-6);
  const startBeat = made.index[at] ?? 0;
  const keepAnchors = (grid.anchors ?? []).filter((a) => a.beat < startBeat);
  // The new bar is pinned where it is, and counting restarts there only if it is the first downbeat.
  if (keepAnchors.length) keepAnchors.push({ beat: startBeat, t_s: start });
  return { source: "manual", segments: [...kept, seg], anchors: keepAnchors };
}

/** One beat marker dragged to tS: that beat is pinned there and its neighbours stretch up to the next anchors. */
export function dragBeat(grid: GridMap, durationS: number, beatTimeS: number, tS: number): GridMap {
  const made = gridBeats(grid, durationS);
  if (!made.beatsS.length) return grid;
  let i = 0;
  made.beatsS.forEach((t, j) => {
    if (Math.abs(t - beatTimeS) < Math.abs(made.beatsS[i]! - beatTimeS)) i = j;
  });
  const beat = made.index[i]!;
  const anchors = (grid.anchors ?? []).filter((a) => a.beat !== beat);
  // With no anchor yet the whole grid would slide: pin the beats a bar either side, so a drag warps locally.
  if (!anchors.length) {
    for (const j of [i - 4, i + 4]) if (made.beatsS[j] !== undefined) anchors.push({ beat: made.index[j]!, t_s: made.beatsS[j]! });
  }
  const prev = anchors.filter((a) => a.beat < beat).sort((a, b) => b.beat - a.beat)[0];
  const next = anchors.filter((a) => a.beat > beat).sort((a, b) => a.beat - b.beat)[0];
  const t = Math.min(next ? next.t_s - 0.01 : Infinity, Math.max(prev ? prev.t_s + 0.01 : -Infinity, tS));
  anchors.push({ beat, t_s: t });
  anchors.sort((a, b) => a.beat - b.beat);
  return { ...grid, source: "manual", anchors };
}

/** Tap tempo: the median interval of the last taps [ms timestamps] as BPM, or null with fewer than 4 taps. */
export function tapTempo(tapsMs: number[]): number | null {
  const recent = tapsMs.slice(-9);
  if (recent.length < 4) return null;
  const d = recent.slice(1).map((t, i) => t - recent[i]!).sort((a, b) => a - b);
  const mid = d[Math.floor(d.length / 2)]!;
  return mid > 0 ? Math.min(400, Math.max(20, 60000 / mid)) : null;
}

/** The bar and beat at tS ("17.3"), for the transport's bars|beats display. */
export function barBeatAt(made: GridBeats, tS: number): { bar: number; beat: number } | null {
  let k = -1;
  for (let i = 0; i < made.beatsS.length && made.beatsS[i]! <= tS + 1e-9; i++) k = i;
  return k < 0 ? null : { bar: made.bars[k]!, beat: made.positions[k]! };
}
