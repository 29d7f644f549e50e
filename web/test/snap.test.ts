import { describe, expect, it } from "vitest";
import { snapSpan, snapTime, sortTargets, type SnapTarget } from "../src/timeline/snap";

const beats: SnapTarget[] = sortTargets(Array.from({ length: 100 }, (_, i) => ({ tS: i * 0.5, kind: "beat" as const })));

describe("snapping", () => {
  it("pulls to the nearest target inside the pixel radius", () => {
    const s = { pxPerS: 100, originS: 0 };
    expect(snapTime(10.04, beats, s, 8).tS).toBe(10); // 4 px away
    expect(snapTime(10.1, beats, s, 8).tS).toBe(10.1); // 10 px away: no snap
    expect(snapTime(10.46, beats, s, 8).tS).toBe(10.5);
  });

  it("the radius is in pixels, so the same drag snaps at one zoom and not at another", () => {
    const t = 10.1; // 0.1 s from a beat
    expect(snapTime(t, beats, { pxPerS: 50, originS: 0 }, 8).tS).toBe(10); // 5 px
    expect(snapTime(t, beats, { pxPerS: 200, originS: 0 }, 8).tS).toBe(t); // 20 px
  });

  it("Alt bypasses it", () => {
    expect(snapTime(10.01, beats, { pxPerS: 100, originS: 0 }, 8, true)).toEqual({ tS: 10.01, target: null });
  });

  it("a bar line wins over a beat at the same time", () => {
    const targets = sortTargets([...beats, { tS: 2, kind: "bar" }]);
    expect(snapTime(2.01, targets, { pxPerS: 100, originS: 0 }).target?.kind).toBe("bar");
  });

  it("a moving span snaps by its closer edge and keeps its length", () => {
    const s = { pxPerS: 100, originS: 0 };
    const edges = sortTargets([{ tS: 20, kind: "edge" }]);
    const r = snapSpan(15.97, 4, edges, s); // end at 19.97: 3 px from 20
    expect(r.tS).toBeCloseTo(16, 9);
    expect(snapSpan(15.5, 4, edges, s).target).toBeNull();
  });

  it("never moves a time further than the radius", () => {
    const s = { pxPerS: 37, originS: 0 };
    for (let t = 0; t < 50; t += 0.0137) {
      const r = snapTime(t, beats, s, 8);
      expect(Math.abs(r.tS - t) * s.pxPerS).toBeLessThanOrEqual(8 + 1e-9);
    }
  });
});
