/** The timeline's mapping between show time [s; show time] and screen x [px], and how zoom moves it. */

export interface TimeScale {
  /** Horizontal zoom [px/s]. */
  readonly pxPerS: number;
  /** Show time at the left edge of the track area [s; show time]. */
  readonly originS: number;
}

export const MIN_PX_PER_S = 0.5;
export const MAX_PX_PER_S = 2000;

export function timeToPx(scale: TimeScale, tS: number): number {
  return (tS - scale.originS) * scale.pxPerS;
}

export function pxToTime(scale: TimeScale, xPx: number): number {
  return scale.originS + xPx / scale.pxPerS;
}

/** Keep the origin inside the show so the view never scrolls past its ends [s]. */
export function clampOrigin(scale: TimeScale, widthPx: number, durationS: number): TimeScale {
  const visibleS = widthPx / scale.pxPerS;
  const maxOrigin = Math.max(0, durationS - visibleS);
  return { pxPerS: scale.pxPerS, originS: Math.min(Math.max(0, scale.originS), maxOrigin) };
}

/** Zoom by `factor` keeping the time under `anchorPx` where it is on screen. */
export function zoomAt(scale: TimeScale, anchorPx: number, factor: number): TimeScale {
  const anchorS = pxToTime(scale, anchorPx);
  const pxPerS = Math.min(MAX_PX_PER_S, Math.max(MIN_PX_PER_S, scale.pxPerS * factor));
  return { pxPerS, originS: anchorS - anchorPx / pxPerS };
}

/** The whole show across the track area. */
export function zoomToFit(durationS: number, widthPx: number): TimeScale {
  const pxPerS = Math.min(MAX_PX_PER_S, Math.max(MIN_PX_PER_S, widthPx / Math.max(durationS, 1e-3)));
  return { pxPerS, originS: 0 };
}

export function scrollBy(scale: TimeScale, dxPx: number): TimeScale {
  return { pxPerS: scale.pxPerS, originS: scale.originS + dxPx / scale.pxPerS };
}

/** A ruler step [s] giving ticks at least `minPx` apart: 1-2-5 steps over seconds and minutes. */
export function rulerStep(scale: TimeScale, minPx = 70): number {
  const steps = [0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1, 2, 5, 10, 15, 30, 60, 120, 300, 600, 1200];
  for (const s of steps) if (s * scale.pxPerS >= minPx) return s;
  return 3600;
}

export function formatTime(tS: number): string {
  const sign = tS < 0 ? "-" : "";
  const t = Math.abs(tS);
  const m = Math.floor(t / 60);
  const s = t - m * 60;
  return `${sign}${m}:${s.toFixed(2).padStart(5, "0")}`;
}
