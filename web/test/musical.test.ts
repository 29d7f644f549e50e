import { describe, expect, it } from "vitest";
import { formatBarsBeats, gridTargets, musicalPosition, plainTitle, snapLabel, subdivisions } from "../src/timeline/musical";
import type { SnapTarget } from "../src/timeline/snap";

// 120 BPM, bars of 3 from t = 1 s.
const beats = Array.from({ length: 13 }, (_, k) => 1 + k * 0.5);
const bars = [1, 2.5, 4, 5.5, 7];

describe("musical time", () => {
  it("reads bar.beat.sixteenth, the tempo and the bar length", () => {
    const p = musicalPosition(2.5 + 0.5 + 0.26, beats, bars);
    expect(formatBarsBeats(p)).toBe("2.2.3");
    expect(p?.bpm).toBeCloseTo(120, 6);
    expect(p?.beatsPerBar).toBe(3);
    expect(musicalPosition(0.5, beats, bars)).toBeNull(); // before the first beat there is no grid
  });

  it("subdivides between beats and snaps only to the chosen grid", () => {
    expect(subdivisions([0, 1, 2], 4)).toEqual([0.25, 0.5, 0.75, 1.25, 1.5, 1.75]);
    const rhythm: SnapTarget[] = [
      ...beats.map((tS) => ({ tS, kind: "beat" as const })),
      ...bars.map((tS) => ({ tS, kind: "bar" as const })),
      { tS: 1.1, kind: "onset" },
    ];
    expect(gridTargets("off", rhythm)).toEqual([]);
    expect(gridTargets("all", rhythm)).toHaveLength(rhythm.length);
    expect(gridTargets("bar", rhythm).every((t) => t.kind === "bar")).toBe(true);
    expect(gridTargets("beat", rhythm).some((t) => t.kind === "onset")).toBe(false);
    expect(gridTargets("1/2", rhythm).some((t) => Math.abs(t.tS - 1.25) < 1e-9)).toBe(true);
    expect(gridTargets("onset", rhythm).some((t) => t.kind === "onset")).toBe(true);
  });

  it("counts a beat of three eighths in six sixteenths", () => {
    const t = beats.map(() => 3);
    expect(formatBarsBeats(musicalPosition(2.5 + 0.5 + 0.26, beats, bars, t))).toBe("2.2.4");
    expect(formatBarsBeats(musicalPosition(2.5 + 0.5 + 0.49, beats, bars, t))).toBe("2.2.6");
    expect(snapLabel({ tS: 3 + 1 / 3, kind: "beat" }, beats, bars, t)).toBe("beat 2.2.5");
    expect(snapLabel({ tS: 3 + 1 / 3, kind: "beat" }, beats, bars)).toBe("beat 2.2.3"); // in two: sixteenths of four
  });

  it("labels what the snap line snapped to", () => {
    expect(snapLabel({ tS: 3, kind: "beat" }, beats, bars)).toBe("beat 2.2");
    expect(snapLabel({ tS: 4, kind: "bar" }, beats, bars)).toBe("bar 3");
    expect(snapLabel({ tS: 4, kind: "edge" }, beats, bars)).toBe("clip edge");
  });

  it("titles clips in plain words", () => {
    expect(plainTitle("transition", { mode: "lsap" })).toBe("Assigned transition");
    expect(plainTitle("motion", { shape: { kind: "circle" }, scale_m: 20 })).toBe("Circle, 20 m across");
    expect(plainTitle("jet", { mode: "pulse", height_m: 4 })).toBe("Jet pulse, 4 m");
    expect(plainTitle("motion", { shape: { kind: "circle" }, scale_m: 165.60509554140125 })).toBe("Circle, 166 m across");
    expect(plainTitle("motion", { shape: { kind: "grid" }, scale_m: 19.872611464968156 })).toBe("Grid, 19.9 m across");
    expect(plainTitle("jet", { mode: "on", height_m: 2.5 })).toBe("Jet on, 2.5 m");
    const paths = { kind: "paths", paths: [{ t_s: [0], x_m: [0], y_m: [0] }, { t_s: [0], x_m: [1], y_m: [0] }] };
    expect(plainTitle("motion", { shape: paths, scale_m: 10 })).toBe("Imported paths, 2 vessels");
  });
});
