/** What the timeline draws under the tracks: the waveform pyramid, rhythm markers and band lanes, all on
 *  show time (track time + the audio's offset). */

import type { Meter } from "./grid";
import type { SnapTarget } from "./snap";

export interface WaveLevel {
  bucketS: number;
  min: Float32Array;
  max: Float32Array;
}

export interface AudioReference {
  /** Finest first; the timeline picks the coarsest level with ≥ 1 bucket per pixel. */
  levels: WaveLevel[];
  beatsS: number[];
  barsS: number[];
  /** Each beat's position in its bar (1 = downbeat) and its bar's length, as analysed (or as gridded). */
  positions: number[];
  beatsPerBar: number[];
  /** Each beat's notation: the artist's grid's, or the analysis' (a beat it hears divided in three is written
   *  as three eighths); absent, every beat is a quarter in twos. */
  meters?: Meter[];
  /** Bar number of each beat (1 = first full bar); empty when the analysis' bars are not counted. */
  bars: number[];
  /** False when the analysis found no steady pulse (no beats: the artist sets a grid by hand). */
  steady: boolean;
  tempoBpm: number;
  onsetsS: number[];
  sectionsS: number[];
  /** Normalised band energy lanes, sampled at `bandRateHz`. */
  bands: { name: string; values: Float32Array }[];
  bandRateHz: number;
}

export function emptyReference(): AudioReference {
  return { levels: [], beatsS: [], barsS: [], positions: [], beatsPerBar: [], bars: [], steady: false, tempoBpm: 0, onsetsS: [], sectionsS: [], bands: [], bandRateHz: 1 };
}

export function pickLevel(levels: readonly WaveLevel[], pxPerS: number): WaveLevel | null {
  let best = levels[0] ?? null;
  for (const l of levels) if (l.bucketS * pxPerS <= 1) best = l;
  return best;
}

export function rhythmTargets(ref: AudioReference): SnapTarget[] {
  return [
    ...ref.beatsS.map((tS, i) => ({ tS, kind: "beat" as const, tatums: ref.meters?.[i]?.subdivision ?? 2 })),
    ...ref.barsS.map((tS) => ({ tS, kind: "bar" as const })),
    ...ref.onsetsS.map((tS) => ({ tS, kind: "onset" as const })),
    ...ref.sectionsS.map((tS) => ({ tS, kind: "section" as const })),
  ];
}
