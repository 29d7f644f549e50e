import { describe, expect, it } from "vitest";
import { PreviewBuffer, emptyFrame, type PreviewPacked } from "../src/preview/buffer";

function packed(): PreviewPacked {
  const motion = new Float32Array([0, 0, 3.0, 1, /* v2 */ 5, 5, 0, 0, /* t1 */ 10, 0, -3.0, 3, 5, 5, 0, 0]);
  const rgb = new Uint8Array(2 * 2 * 9).map((_, i) => i);
  const b64 = (u: Uint8Array): string => btoa(String.fromCharCode(...u));
  return {
    t0_s: 2,
    rate_hz: 1,
    n_samples: 2,
    vessel_ids: ["vessel-01", "vessel-02"],
    motion: { dtype: "<f4", shape: [2, 2, 4], data: b64(new Uint8Array(motion.buffer)) },
    rgb: { dtype: "<u1", shape: [2, 2, 9], data: b64(rgb) },
    report: { ok: true, violations: [], min_separation_m: null, max_speed_mps: null } as unknown as PreviewPacked["report"],
    elapsed_s: 0,
  };
}

describe("preview buffer", () => {
  it("interpolates motion, wraps heading the short way and holds lights", () => {
    const b = new PreviewBuffer(packed());
    const f = emptyFrame();
    b.sample(2.5, f);
    expect(f.n).toBe(2);
    expect(f.motion[0]).toBeCloseTo(5);
    expect(f.motion[3]).toBeCloseTo(2);
    expect(Math.abs(f.motion[2] as number)).toBeGreaterThan(3.0); // through ±π, not through 0
    expect(f.motion[4]).toBeCloseTo(5);
    b.sample(2.9, f);
    expect(f.rgb[0]).toBe(18); // second sample's lights
    b.sample(-10, f);
    expect(f.motion[0]).toBe(0); // clamped to the window
    expect(b.covers(3)).toBe(true);
    expect(b.covers(3.5)).toBe(false);
  });

  it("refuses arrays that do not match their shape", () => {
    const p = packed();
    expect(() => new PreviewBuffer({ ...p, n_samples: 3 })).toThrow();
  });
});

describe("base64", () => {
  it("reads the URL-safe alphabet pydantic writes", async () => {
    const { decodeBase64 } = await import("../src/preview/buffer");
    expect([...decodeBase64("-_8")]).toEqual([251, 255]);
    expect([...decodeBase64("+/8=")]).toEqual([251, 255]);
  });
});
