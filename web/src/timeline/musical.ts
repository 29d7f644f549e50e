/** Musical time for the transport and the grid: bars|beats, the local tempo and meter, the snap grid's
 *  subdivisions, and clip titles in an artist's words. Pure: times in, text and times out. */

import type { SnapTarget } from "./snap";

/** "all": every rhythm time (bars, beats, onsets, sections), the default; "onset": bars and onsets only. */
export type GridChoice = "all" | "bar" | "beat" | "1/2" | "1/4" | "onset" | "off";
export const GRID_CHOICES: readonly GridChoice[] = ["all", "bar", "beat", "1/2", "1/4", "onset", "off"];
/** The snap menu's words: a compound beat splits in three, so "½ beat" is a third of a 6/8 beat. */
export const GRID_WORDS: Partial<Record<GridChoice, string>> = {
  all: "beats + onsets",
  off: "grid off",
  "1/2": "½ beat (⅓ in 6/8)",
  "1/4": "¼ beat (⅙ in 6/8)",
};

function lastAtOrBefore(sorted: readonly number[], t: number): number {
  let lo = 0;
  let hi = sorted.length;
  while (lo < hi) {
    const mid = (lo + hi) >>> 1;
    if ((sorted[mid] as number) <= t + 1e-9) lo = mid + 1;
    else hi = mid;
  }
  return lo - 1;
}

export interface MusicalPosition {
  /** 1-based bar, beat in the bar, and the sixteenth within the beat (1–4, or 1–6 in a beat of three eighths);
   *  null before the first beat. */
  bar: number;
  beat: number;
  tick: number;
  /** Beats per minute between this beat and the next [1/min], and this bar's length [beats]. */
  bpm: number;
  beatsPerBar: number;
}

/** Where tS falls in the grid [s; track time]: bar.beat.sixteenth, the local tempo and the bar's meter.
 *  `tatums` gives each beat's division (3: a 6/8 beat, six sixteenths); absent, every beat is in two. */
export function musicalPosition(tS: number, beatsS: readonly number[], barsS: readonly number[], tatums?: readonly number[]): MusicalPosition | null {
  const k = lastAtOrBefore(beatsS, tS);
  if (k < 0 || beatsS.length < 2) return null;
  const beatT = beatsS[k] as number;
  const next = beatsS[Math.min(k + 1, beatsS.length - 1)] as number;
  const prev = beatsS[Math.max(k - 1, 0)] as number;
  const ibi = next > beatT ? next - beatT : beatT - prev;
  const b = lastAtOrBefore(barsS, tS);
  const barT = b >= 0 ? (barsS[b] as number) : (beatsS[0] as number);
  const barEnd = b + 1 < barsS.length ? (barsS[b + 1] as number) : Infinity;
  const first = lastAtOrBefore(beatsS, barT);
  const inBar = beatsS.filter((t) => t >= barT - 1e-9 && t < barEnd - 1e-9).length;
  const sixteenths = 2 * (tatums?.[k] === 3 ? 3 : 2);
  return {
    bar: Math.max(b, 0) + 1,
    beat: k - Math.max(first, 0) + 1,
    tick: Math.min(sixteenths, Math.floor(((tS - beatT) / ibi) * sixteenths) + 1),
    bpm: 60 / ibi,
    beatsPerBar: Number.isFinite(barEnd) ? inBar : Math.max(inBar, 1),
  };
}

export function formatBarsBeats(p: MusicalPosition | null): string {
  return p ? `${p.bar}.${p.beat}.${p.tick}` : "—";
}

/** n − 1 evenly spaced times between each pair of beats (n = 2: eighths of a quarter-note beat); n may be
 *  given per beat, for the beat that starts each gap. */
export function subdivisions(beatsS: readonly number[], n: number | readonly number[]): number[] {
  const out: number[] = [];
  for (let i = 0; i + 1 < beatsS.length; i++) {
    const a = beatsS[i] as number;
    const parts = typeof n === "number" ? n : (n[i] ?? 2);
    const step = ((beatsS[i + 1] as number) - a) / parts;
    for (let k = 1; k < parts; k++) out.push(a + k * step);
  }
  return out;
}

/** The rhythm targets a grid choice snaps to (markers, clip edges and the playhead are always targets). */
export function gridTargets(choice: GridChoice, rhythm: readonly SnapTarget[]): SnapTarget[] {
  const beatTargets = rhythm.filter((r) => r.kind === "beat");
  const beats = beatTargets.map((r) => r.tS);
  const bars = rhythm.filter((r) => r.kind === "bar" || r.kind === "section");
  switch (choice) {
    case "all":
      return [...rhythm];
    case "off":
      return [];
    case "bar":
      return bars;
    case "beat":
      return rhythm.filter((r) => r.kind !== "onset");
    case "1/2":
    case "1/4": {
      // A beat splits into its tatums (eighths of a quarter, or the three eighths of a 6/8 beat), or in two again.
      const parts = beatTargets.map((r) => (r.tatums ?? 2) * (choice === "1/2" ? 1 : 2));
      const extra = subdivisions(beats, parts).map((tS) => ({ tS, kind: "beat" as const }));
      return [...rhythm.filter((r) => r.kind !== "onset"), ...extra];
    }
    case "onset":
      return [...bars, ...rhythm.filter((r) => r.kind === "onset")];
  }
}

/** What the snap line says it snapped to: "beat 3.2", "bar 17", "onset", "marker", "clip edge". */
export function snapLabel(target: SnapTarget, beatsS: readonly number[], barsS: readonly number[], tatums?: readonly number[]): string {
  const p = musicalPosition(target.tS + 1e-6, beatsS, barsS, tatums);
  switch (target.kind) {
    case "bar":
      return p ? `bar ${p.bar}` : "bar";
    case "beat":
      return p ? `beat ${p.bar}.${p.beat}${p.tick > 1 ? `.${p.tick}` : ""}` : "beat";
    case "section":
      return "section";
    case "edge":
      return "clip edge";
    default:
      return target.kind;
  }
}

const SHAPE_WORDS: Record<string, string> = {
  circle: "Circle",
  ellipse: "Ellipse",
  line: "Line",
  arc: "Arc",
  polygon: "Polygon",
  star: "Star",
  grid: "Grid",
  spiral: "Spiral",
  heart: "Heart",
  "figure-eight": "Figure eight",
  svg: "Drawn shape",
  paths: "Imported paths",
};
const TRANSITION_WORDS: Record<string, string> = {
  lsap: "Assigned transition",
  manual: "Manual transition",
  scp: "Collision-free transition",
};
const LIGHT_WORDS: Record<string, string> = {
  solid: "Solid colour",
  fade: "Fade",
  gradient: "Gradient",
  rainbow: "Rainbow",
  strobe: "Strobe",
  pulse: "Pulse",
  sparkle: "Sparkle",
  feature: "Follows the music",
  trigger: "On the beat",
};

function pathCount(shape: unknown): number {
  const paths = (shape as { paths?: unknown[] } | undefined)?.paths;
  return Array.isArray(paths) ? paths.length : 0;
}

function kindOf(o: unknown): string | undefined {
  return o && typeof o === "object" ? String((o as { kind?: string }).kind ?? "") || undefined : undefined;
}

/** A length as an artist reads it: 165.6050955 → "166", 19.87 → "19.9", 2.5 → "2.5". */
function metres(m: number): string {
  const digits = Math.abs(m) >= 100 ? 0 : Math.abs(m) >= 10 ? 1 : 2;
  return String(Number(m.toFixed(digits)));
}

/** A clip's title in an artist's words ("Circle, 30 m across", "Assigned transition", "Jet pulse, 3 m"). */
export function plainTitle(type: string, params: Record<string, unknown> | undefined): string {
  const p = params ?? {};
  switch (type) {
    case "motion": {
      const kind = kindOf(p["shape"]) ?? "circle";
      if (kind === "paths") return `Imported paths, ${pathCount(p["shape"])} vessels`;
      const shape = SHAPE_WORDS[kind] ?? "Shape";
      const size = typeof p["scale_m"] === "number" ? p["scale_m"] : 10;
      return `${shape}, ${metres(size)} m across`;
    }
    case "transition":
      return TRANSITION_WORDS[String(p["mode"] ?? "lsap")] ?? "Transition";
    case "light":
      return LIGHT_WORDS[kindOf(p["effect"]) ?? "solid"] ?? "Light";
    case "jet": {
      const mode = String(p["mode"] ?? "on");
      const height = typeof p["height_m"] === "number" ? p["height_m"] : 3;
      return mode === "off" ? "Jet off" : `Jet ${mode === "pulse" ? "pulse" : "on"}, ${metres(height)} m`;
    }
    default: {
      const k = kindOf(p["pattern"]) ?? "envelope";
      return `Intensity: ${k}`;
    }
  }
}
