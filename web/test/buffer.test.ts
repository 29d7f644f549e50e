import { describe, expect, it } from "vitest";
import { PatchMismatch, PreviewBuffer, emptyFrame, type PreviewPacked } from "../src/preview/buffer";

const b64 = (u: Uint8Array): string => btoa(String.fromCharCode(...u));
const ID = "0".repeat(32);

function packed(): PreviewPacked {
  const motion = new Float32Array([0, 0, 3.0, 1, /* v2 */ 5, 5, 0, 0, /* t1 */ 10, 0, -3.0, 3, 5, 5, 0, 0]);
  const rgb = new Uint8Array(2 * 2 * 9).map((_, i) => i);
  return {
    preview_id: ID,
    base_preview_id: null,
    t0_s: 2,
    rate_hz: 1,
    n_samples: 2,
    vessel_ids: ["vessel-01", "vessel-02"],
    runs: [{ first: 0, count: 2 }],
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

  it("lays a patch over its base and leaves the base as it was", () => {
    const base = new PreviewBuffer(packed());
    const row = new Float32Array([7, 7, 0, 2, 8, 8, 0, 0]);
    const patch: PreviewPacked = {
      ...packed(),
      preview_id: "1".repeat(32),
      base_preview_id: ID,
      runs: [{ first: 1, count: 1 }],
      motion: { dtype: "<f4", shape: [1, 2, 4], data: b64(new Uint8Array(row.buffer)) },
      rgb: { dtype: "<u1", shape: [1, 2, 9], data: b64(new Uint8Array(18).fill(200)) },
    };
    const next = new PreviewBuffer(patch, base);
    const f = emptyFrame();
    next.sample(3, f);
    expect([f.motion[0], f.motion[4], f.rgb[0]]).toEqual([7, 8, 200]);
    next.sample(2, f);
    expect([f.motion[0], f.rgb[0]]).toEqual([0, 0]); // the sample the patch did not touch
    base.sample(3, f);
    expect([f.motion[0], f.rgb[0]]).toEqual([10, 18]);
    expect(next.id).toBe("1".repeat(32));
  });

  it("refuses a patch cut against another preview", () => {
    const other = new PreviewBuffer({ ...packed(), preview_id: "2".repeat(32) });
    const patch: PreviewPacked = { ...packed(), preview_id: "1".repeat(32), base_preview_id: ID, runs: [], motion: { dtype: "<f4", shape: [0, 2, 4], data: "" }, rgb: { dtype: "<u1", shape: [0, 2, 9], data: "" } };
    expect(() => new PreviewBuffer(patch, other)).toThrow(PatchMismatch);
    expect(() => new PreviewBuffer(patch, null)).toThrow(PatchMismatch);
    expect(new PreviewBuffer(patch, new PreviewBuffer(packed())).samples).toBe(2);
  });
});

describe("base64", () => {
  it("reads the URL-safe alphabet pydantic writes", async () => {
    const { decodeBase64 } = await import("../src/preview/buffer");
    expect([...decodeBase64("-_8")]).toEqual([251, 255]);
    expect([...decodeBase64("+/8=")]).toEqual([251, 255]);
  });
});
