/** Snapping: a time is pulled to the nearest target within a radius measured in pixels, so it feels the
 *  same at every zoom. */

import { type TimeScale } from "./scale";

export type SnapKind = "beat" | "bar" | "onset" | "section" | "marker" | "edge" | "playhead";

export interface SnapTarget {
  readonly tS: number;
  readonly kind: SnapKind;
  /** On a beat: the tatums from it to the next beat (3 in a compound meter), which ½- and ¼-beat snapping
   *  divide it into. */
  readonly tatums?: number;
}

export interface SnapResult {
  readonly tS: number;
  readonly target: SnapTarget | null;
}

export const SNAP_RADIUS_PX = 8;

/** Kinds that win a tie at equal distance: a bar line beats an onset under it. */
const PRIORITY: Record<SnapKind, number> = {
  section: 0,
  marker: 1,
  bar: 2,
  edge: 3,
  playhead: 4,
  beat: 5,
  onset: 6,
};

/** Targets sorted by time, for binary search. */
export function sortTargets(targets: Iterable<SnapTarget>): SnapTarget[] {
  return [...targets].sort((a, b) => a.tS - b.tS || PRIORITY[a.kind] - PRIORITY[b.kind]);
}

function lowerBound(sorted: readonly SnapTarget[], tS: number): number {
  let lo = 0;
  let hi = sorted.length;
  while (lo < hi) {
    const mid = (lo + hi) >>> 1;
    if ((sorted[mid] as SnapTarget).tS < tS) lo = mid + 1;
    else hi = mid;
  }
  return lo;
}

/** The nearest target within `radiusPx` of `tS` at this zoom; `bypass` (Alt held) turns snapping off. */
export function snapTime(
  tS: number,
  sorted: readonly SnapTarget[],
  scale: TimeScale,
  radiusPx = SNAP_RADIUS_PX,
  bypass = false,
): SnapResult {
  if (bypass || sorted.length === 0) return { tS, target: null };
  const radiusS = radiusPx / scale.pxPerS;
  let best: SnapTarget | null = null;
  let bestD = Infinity;
  const i = lowerBound(sorted, tS - radiusS);
  for (let k = i; k < sorted.length; k++) {
    const cand = sorted[k] as SnapTarget;
    if (cand.tS > tS + radiusS) break;
    const d = Math.abs(cand.tS - tS);
    const better = d < bestD - 1e-12 || (Math.abs(d - bestD) <= 1e-12 && best && PRIORITY[cand.kind] < PRIORITY[best.kind]);
    if (better) {
      best = cand;
      bestD = d;
    }
  }
  return best ? { tS: best.tS, target: best } : { tS, target: null };
}

/** Snap a moving span by whichever of its two edges lands closer to a target; the span keeps its length. */
export function snapSpan(
  startS: number,
  durationS: number,
  sorted: readonly SnapTarget[],
  scale: TimeScale,
  radiusPx = SNAP_RADIUS_PX,
  bypass = false,
): SnapResult {
  const a = snapTime(startS, sorted, scale, radiusPx, bypass);
  const b = snapTime(startS + durationS, sorted, scale, radiusPx, bypass);
  const da = a.target ? Math.abs(a.tS - startS) : Infinity;
  const db = b.target ? Math.abs(b.tS - (startS + durationS)) : Infinity;
  if (da === Infinity && db === Infinity) return { tS: startS, target: null };
  return da <= db ? a : { tS: b.tS - durationS, target: b.target };
}
