import { describe, expect, it } from "vitest";
import { clampOrigin, pxToTime, rulerStep, timeToPx, zoomAt, zoomToFit, MAX_PX_PER_S } from "../src/timeline/scale";

describe("time ↔ px", () => {
  it("round-trips at any zoom and origin", () => {
    for (const pxPerS of [0.5, 3, 47.5, 900]) {
      for (const originS of [0, 12.25, 299]) {
        const s = { pxPerS, originS };
        for (const t of [0, 1.5, 100, 299.9]) expect(pxToTime(s, timeToPx(s, t))).toBeCloseTo(t, 9);
      }
    }
  });

  it("zooming keeps the time under the cursor in place", () => {
    const s = { pxPerS: 20, originS: 30 };
    const anchor = 345;
    const before = pxToTime(s, anchor);
    const z = zoomAt(s, anchor, 2.5);
    expect(z.pxPerS).toBe(50);
    expect(pxToTime(z, anchor)).toBeCloseTo(before, 9);
    const out = zoomAt(z, anchor, 1 / 2.5);
    expect(out.pxPerS).toBeCloseTo(20, 9);
    expect(out.originS).toBeCloseTo(30, 9);
  });

  it("zoom is bounded", () => {
    expect(zoomAt({ pxPerS: 1000, originS: 0 }, 0, 100).pxPerS).toBe(MAX_PX_PER_S);
  });

  it("zoom to fit shows the whole show", () => {
    const s = zoomToFit(300, 1200);
    expect(timeToPx(s, 0)).toBe(0);
    expect(timeToPx(s, 300)).toBeCloseTo(1200, 9);
  });

  it("the origin stays inside the show", () => {
    expect(clampOrigin({ pxPerS: 10, originS: -5 }, 1000, 300).originS).toBe(0);
    expect(clampOrigin({ pxPerS: 10, originS: 290 }, 1000, 300).originS).toBe(200);
    expect(clampOrigin({ pxPerS: 1, originS: 50 }, 1000, 300).originS).toBe(0);
  });

  it("ruler ticks are at least the minimum apart", () => {
    for (const pxPerS of [0.5, 2, 10, 100, 1500]) {
      expect(rulerStep({ pxPerS, originS: 0 }, 70) * pxPerS).toBeGreaterThanOrEqual(70);
    }
  });
});
