/** What the timeline draws under the tracks: the waveform pyramid, rhythm markers and band lanes, all on
 *  show time (track time + the audio's offset). */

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
  onsetsS: number[];
  sectionsS: number[];
  /** Normalised band energy lanes, sampled at `bandRateHz`. */
  bands: { name: string; values: Float32Array }[];
  bandRateHz: number;
}

export function emptyReference(): AudioReference {
  return { levels: [], beatsS: [], barsS: [], onsetsS: [], sectionsS: [], bands: [], bandRateHz: 1 };
}

export function pickLevel(levels: readonly WaveLevel[], pxPerS: number): WaveLevel | null {
  let best = levels[0] ?? null;
  for (const l of levels) if (l.bucketS * pxPerS <= 1) best = l;
  return best;
}

export function rhythmTargets(ref: AudioReference): SnapTarget[] {
  return [
    ...ref.beatsS.map((tS) => ({ tS, kind: "beat" as const })),
    ...ref.barsS.map((tS) => ({ tS, kind: "bar" as const })),
    ...ref.onsetsS.map((tS) => ({ tS, kind: "onset" as const })),
    ...ref.sectionsS.map((tS) => ({ tS, kind: "section" as const })),
  ];
}
