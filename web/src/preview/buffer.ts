/** The compiled preview held in the browser: packed arrays from POST /v1/preview/packed, sampled at any show
 *  time without allocation (the viewport calls this every frame). After an edit the planner sends a patch,
 *  only the runs of samples that changed, which is laid over the preview it was cut against. */

import type { Schemas } from "../api/client";

export type PreviewPacked = Schemas<"planner">["PreviewPacked"];
export type ValidationReport = Schemas<"planner">["ValidationReport"];

/** One frame of the fleet, reused between calls. */
export interface FleetFrame {
  n: number;
  /** Per vessel: east, north [m; local ENU], heading [rad; ENU], jet height [m]. */
  motion: Float32Array;
  /** Per vessel: 3 zones × r, g, b [0–255]. */
  rgb: Uint8Array;
}

/** Standard or URL-safe base64 (pydantic writes the URL-safe alphabet), padded or not. */
export function decodeBase64(b64: string): Uint8Array {
  // Native where the browser has it (Chromium ≥ 140): megabytes decode in a few milliseconds.
  const native = (Uint8Array as unknown as { fromBase64?: (s: string, o: { alphabet: string }) => Uint8Array }).fromBase64;
  if (native) {
    try {
      return native(b64, { alphabet: "base64url" });
    } catch {
      // fall through to the portable path (e.g. a standard-alphabet string)
    }
  }
  const std = b64.replace(/-/g, "+").replace(/_/g, "/");
  const bin = atob(std.padEnd(std.length + ((4 - (std.length % 4)) % 4), "="));
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}

/** A patch that does not fit the preview held here: ask for the whole preview instead. */
export class PatchMismatch extends Error {}

const MOTION_CH = 4;
const RGB_CH = 9;

export class PreviewBuffer {
  readonly id: string;
  readonly n: number;
  readonly samples: number;
  readonly t0S: number;
  readonly rateHz: number;
  readonly ids: string[];
  private readonly motion: Float32Array;
  private readonly rgb: Uint8Array;

  /** A full preview, or a patch laid over `base` (the preview named by its `base_preview_id`). */
  constructor(p: PreviewPacked, base: PreviewBuffer | null = null) {
    this.id = p.preview_id;
    this.ids = p.vessel_ids;
    this.n = p.vessel_ids.length;
    this.samples = p.n_samples;
    this.t0S = p.t0_s;
    this.rateHz = p.rate_hz;
    const m = decodeBase64(p.motion.data);
    const motion = new Float32Array(m.buffer, m.byteOffset, m.byteLength / 4);
    const rgb = decodeBase64(p.rgb.data);
    const rows = p.runs.reduce((sum, r) => sum + r.count, 0);
    if (motion.length !== rows * this.n * MOTION_CH || rgb.length !== rows * this.n * RGB_CH) {
      throw new Error("preview arrays do not match their shape");
    }
    if (p.base_preview_id == null) {
      if (rows !== this.samples) throw new Error("a full preview must hold every sample");
      this.motion = motion;
      this.rgb = rgb;
      return;
    }
    if (!base || base.id !== p.base_preview_id || !base.sameWindow(this)) throw new PatchMismatch(`patch for ${p.base_preview_id}, holding ${base?.id ?? "nothing"}`);
    this.motion = base.motion.slice();
    this.rgb = base.rgb.slice();
    let at = 0;
    for (const run of p.runs) {
      if (run.first + run.count > this.samples) throw new Error("a patch run leaves the window");
      this.motion.set(motion.subarray(at * this.n * MOTION_CH, (at + run.count) * this.n * MOTION_CH), run.first * this.n * MOTION_CH);
      this.rgb.set(rgb.subarray(at * this.n * RGB_CH, (at + run.count) * this.n * RGB_CH), run.first * this.n * RGB_CH);
      at += run.count;
    }
  }

  private sameWindow(o: PreviewBuffer): boolean {
    return this.samples === o.samples && this.t0S === o.t0S && this.rateHz === o.rateHz && this.ids.length === o.ids.length && this.ids.every((id, j) => id === o.ids[j]);
  }

  get endS(): number {
    return this.t0S + (this.samples - 1) / this.rateHz;
  }

  covers(tS: number): boolean {
    return tS >= this.t0S - 1e-6 && tS <= this.endS + 1e-6;
  }

  /** Write the fleet at `tS` [s; show time] into `out`: motion linearly interpolated, lights held. */
  sample(tS: number, out: FleetFrame): void {
    const n = this.n;
    if (out.motion.length < n * 4) out.motion = new Float32Array(n * 4);
    if (out.rgb.length < n * 9) out.rgb = new Uint8Array(n * 9);
    out.n = n;
    if (this.samples === 0) return;
    const f = Math.min(Math.max((tS - this.t0S) * this.rateHz, 0), this.samples - 1);
    const k = Math.floor(f);
    const k1 = Math.min(k + 1, this.samples - 1);
    const a = f - k;
    const m = this.motion;
    for (let j = 0; j < n; j++) {
      const i0 = (k * n + j) * 4;
      const i1 = (k1 * n + j) * 4;
      for (let c = 0; c < 4; c++) {
        const v0 = m[i0 + c] as number;
        const v1 = m[i1 + c] as number;
        out.motion[j * 4 + c] = c === 2 ? lerpAngle(v0, v1, a) : v0 + (v1 - v0) * a;
      }
    }
    const kr = Math.round(f);
    out.rgb.set(this.rgb.subarray(kr * n * 9, (kr + 1) * n * 9));
  }
}

function lerpAngle(a: number, b: number, t: number): number {
  let d = b - a;
  while (d > Math.PI) d -= 2 * Math.PI;
  while (d < -Math.PI) d += 2 * Math.PI;
  return a + d * t;
}

export function emptyFrame(): FleetFrame {
  return { n: 0, motion: new Float32Array(0), rgb: new Uint8Array(0) };
}
