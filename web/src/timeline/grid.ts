/** The artist's beat grid (proto's GridMap): the beats it makes and the edits a DAW offers on it.
 *
 *  The same rules as wow_proto.grid (segments start on downbeats; anchors pin beat k, counted from the first
 *  downbeat, to a time and stretch the beats between anchors linearly; a pickup is extrapolated back at the
 *  first segment's tempo). Times are track time [s]. */

import type { Schemas } from "../api/client";
import type { Project } from "../model/doc";
import type { AudioReference } from "./audio-ref";

export type GridMap = Schemas<"showstore">["GridMap"];
export type GridSegment = Schemas<"showstore">["GridSegment"];
export type GridAnchor = Schemas<"showstore">["GridAnchor"];

export interface GridBeats {
  beatsS: number[];
  positions: number[];
  bars: number[];
  /** Each beat's index from the first downbeat (what an anchor's `beat` counts). */
  index: number[];
  /** Each beat's meter: its segment's notation (a 6/8 beat is a dotted quarter of three tatums). */
  meters: Meter[];
}

/** A bar's notation: its beats, the notated value of a beat (8 in 6/8: three eighths) and its tatums. */
export interface Meter {
  beatsPerBar: number;
  beatUnit: NonNullable<GridSegment["beat_unit"]>;
  subdivision: NonNullable<GridSegment["subdivision"]>;
}

export const SIMPLE_QUARTERS: Meter = { beatsPerBar: 4, beatUnit: 4, subdivision: 2 };
const BEAT_UNITS: readonly Meter["beatUnit"][] = [1, 2, 4, 8, 16, 32, 64];
export const GRID_MAX_BEATS_PER_BAR = 32;

/** A time signature as a grid counts it (the rule of wow_audio.tempo_map's MIDI import): a numerator that is
 *  a multiple of 3 above 3 over 8 or finer is compound, its beat a dotted note of three tatums (6/8 is two
 *  beats, 12/8 four); anything else has one beat per count, in twos. Null for what no grid holds. */
export function meterOf(numerator: number, denominator: number): Meter | null {
  const unit = BEAT_UNITS.find((u) => u === denominator);
  if (unit === undefined || !Number.isInteger(numerator) || numerator < 1) return null;
  const compound = numerator % 3 === 0 && numerator > 3 && unit >= 8;
  const beatsPerBar = compound ? numerator / 3 : numerator;
  if (beatsPerBar > GRID_MAX_BEATS_PER_BAR) return null;
  return { beatsPerBar, beatUnit: unit, subdivision: compound ? 3 : 2 };
}

/** What an artist types for a meter: "3" (three quarters), "3/4", "6/8", "12/8". Null when it is no meter. */
export function parseMeter(text: string): Meter | null {
  const m = /^\s*(\d{1,3})\s*(?:\/\s*(\d{1,2}))?\s*$/.exec(text);
  return m ? meterOf(Number(m[1]), m[2] === undefined ? 4 : Number(m[2])) : null;
}

/** A segment's time signature as written: "3/4", "6/8". */
export function signatureOf(m: Meter): string {
  const compound = m.subdivision === 3 && m.beatUnit >= 8;
  return `${compound ? m.beatsPerBar * 3 : m.beatsPerBar}/${m.beatUnit}`;
}

export function meterOfSegment(s: GridSegment): Meter {
  return { beatsPerBar: s.beats_per_bar, beatUnit: s.beat_unit ?? 4, subdivision: s.subdivision ?? 2 };
}

function segment(startS: number, tempoBpm: number, m: Meter): GridSegment {
  return { start_s: startS, tempo_bpm: tempoBpm, beats_per_bar: m.beatsPerBar, beat_unit: m.beatUnit, subdivision: m.subdivision };
}

const beatS = (s: GridSegment): number => 60 / s.tempo_bpm;

function nominal(grid: GridMap, durationS: number): GridBeats {
  const first = grid.segments[0]!;
  const anchors = grid.anchors ?? [];
  const lowest = Math.min(0, ...anchors.map((a) => a.beat));
  const pickup = Math.max(Math.ceil(first.start_s / beatS(first)) + 1, -lowest);
  const out: GridBeats = { beatsS: [], positions: [], bars: [], index: [], meters: [] };
  for (let k = pickup; k >= 1; k--) {
    out.beatsS.push(first.start_s - k * beatS(first));
    out.positions.push((((-k % first.beats_per_bar) + first.beats_per_bar) % first.beats_per_bar) + 1);
    out.bars.push(0);
    out.index.push(-k);
    out.meters.push(meterOfSegment(first));
  }
  let bar = 1;
  grid.segments.forEach((seg, i) => {
    const next = grid.segments[i + 1];
    const meter = meterOfSegment(seg);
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
      out.meters.push(meter);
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
  const out: GridBeats = { beatsS: [], positions: [], bars: [], index: [], meters: [] };
  times.forEach((t, i) => {
    if (t < -1e-9 || t > durationS + 1e-9) return;
    out.beatsS.push(t);
    out.positions.push(nom.positions[i]!);
    out.bars.push(nom.bars[i]!);
    out.index.push(nom.index[i]!);
    out.meters.push(nom.meters[i]!);
  });
  return out;
}

/** A grid that reproduces tracked beats exactly (every beat anchored): where an artist's correction starts.
 *  `meters` gives each beat's notation where the analysis told it (its beats divide in three); a segment
 *  starts wherever the bar length or the notation changes. */
export function gridFromBeats(beatsS: number[], positions: number[], beatsPerBar: number[], source: GridMap["source"] = "analysis", meters?: readonly Meter[]): GridMap {
  const downs = positions.flatMap((p, i) => (p === 1 ? [i] : []));
  if (!downs.length) downs.push(0);
  const d0 = downs[0]!;
  const meterAt = (d: number): Meter => ({ ...(meters?.[d] ?? SIMPLE_QUARTERS), beatsPerBar: beatsPerBar[d] ?? 4 });
  const same = (a: Meter, b: Meter): boolean => a.beatsPerBar === b.beatsPerBar && a.beatUnit === b.beatUnit && a.subdivision === b.subdivision;
  const starts = downs.filter((d, i) => i === 0 || !same(meterAt(d), meterAt(downs[i - 1]!)));
  const segments: GridSegment[] = starts.map((d, i) => {
    const stop = starts[i + 1] ?? beatsS.length - 1;
    const span = stop > d ? beatsS[stop]! - beatsS[d]! : 0.5;
    const bpm = Math.min(400, Math.max(10.5, (60 * Math.max(stop - d, 1)) / span));
    return segment(beatsS[d]!, bpm, meterAt(d));
  });
  return { source, segments, anchors: beatsS.map((t, k) => ({ beat: k - d0, t_s: t })) };
}

export interface TatumSection {
  start_s: number;
  end_s: number;
  subdivision?: number;
}

/** Each analysed beat's meter: its bar length, and where its section's beats divide in three, a compound
 *  notation (a beat of three eighths, as 6/8 counts it). A beat's section is the last one begun by it (the
 *  first, before any), the rule of wow_proto.grid.section_tatums. */
export function metersFromSections(beatsS: readonly number[], beatsPerBar: readonly number[], sections: readonly TatumSection[]): Meter[] {
  return beatsS.map((t, i) => {
    let sec = sections[0];
    for (const s of sections) if (s.start_s <= t + 1e-9) sec = s; // sections come in time order
    const compound = sec?.subdivision === 3;
    return { beatsPerBar: beatsPerBar[i] ?? 4, beatUnit: compound ? 8 : 4, subdivision: compound ? 3 : 2 };
  });
}

/** A meter, or a bare beat count as that many quarters. */
const asMeter = (meter: Meter | number): Meter => (typeof meter === "number" ? { ...SIMPLE_QUARTERS, beatsPerBar: meter } : meter);

/** A plain grid at one tempo and meter, bar 1 at firstDownbeatS. */
export function steadyGrid(firstDownbeatS: number, tempoBpm: number, meter: Meter | number): GridMap {
  return { source: "manual", segments: [segment(firstDownbeatS, tempoBpm, asMeter(meter))], anchors: [] };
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

/** An analysed tempo at or above this may be the subdivision, not the beat [1/min]: of the 524 scored
 *  tracks reported this fast, about half were at twice their true tempo, mostly drum-kit grooves tracked on
 *  the hi-hat's eighths (bench/RESULTS.md, "Rhythm, fifteenth run"). The tracker cannot yet tell which; the
 *  artist can, by ear. */
export const FAST_BEAT_BPM = 160;

/** Whether to point the artist at *½ tempo*: the analysis' own grid (not one they set) at a fast tempo. */
export function maybeDoubled(tempoBpm: number, artistsGrid: boolean): boolean {
  return !artistsGrid && tempoBpm >= FAST_BEAT_BPM;
}

/** Bar 1 moved to tS: the grid shifts so its first downbeat lands there. */
export function setFirstDownbeat(grid: GridMap, durationS: number, tS: number): GridMap {
  const made = gridBeats(grid, durationS);
  const i = made.bars.findIndex((b) => b >= 1);
  return nudge(grid, tS - (made.beatsS[i] ?? grid.segments[0]!.start_s));
}

/** From the bar containing tS on, a new tempo [beats a minute] and meter (later segments and anchors after it
 *  are dropped). */
export function changeFromBar(grid: GridMap, durationS: number, tS: number, tempoBpm: number, meter: Meter | number): GridMap {
  const made = gridBeats(grid, durationS);
  let start = made.beatsS[0] ?? 0;
  made.beatsS.forEach((t, i) => {
    if (made.positions[i] === 1 && t <= tS + 1e-9) start = t;
  });
  const kept = grid.segments.filter((s) => s.start_s < start - 1e-6);
  const seg = segment(start, tempoBpm, asMeter(meter));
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
export function barBeatAt(made: Pick<GridBeats, "beatsS" | "positions" | "bars">, tS: number): { bar: number; beat: number } | null {
  let k = -1;
  for (let i = 0; i < made.beatsS.length && made.beatsS[i]! <= tS + 1e-9; i++) k = i;
  return k < 0 ? null : { bar: made.bars[k]!, beat: made.positions[k]! };
}

/** The reference the timeline draws and snaps to: the analysis, with the artist's grid in place of its beats. */
export function effectiveReference(doc: Project, analysis: AudioReference | null): AudioReference | null {
  const grid = doc.audio?.grid;
  if (!analysis || !grid) return analysis;
  const duration = doc.audio?.duration_s ?? doc.duration_s;
  const made = gridBeats(grid, duration);
  const bpb = made.positions.map((_, i) => {
    let k = i;
    while (k > 0 && made.positions[k] !== 1) k--;
    let n = k;
    while (n + 1 < made.positions.length && made.positions[n + 1] !== 1) n++;
    return n - k + 1;
  });
  return {
    ...analysis,
    beatsS: made.beatsS,
    barsS: made.beatsS.filter((_, i) => made.positions[i] === 1),
    positions: made.positions,
    beatsPerBar: bpb,
    meters: made.meters,
    bars: made.bars,
    steady: true,
    tempoBpm: grid.segments[0]!.tempo_bpm,
  };
}
