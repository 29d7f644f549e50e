import { describe, expect, it } from "vitest";
import { figuresLine } from "../src/app/figures";
import type { ValidationReport } from "../src/preview/buffer";

describe("figuresLine", () => {
  it("prints the flown curve's figures to three significant digits, with the every-heading speed", () => {
    const report = {
      ok: false,
      violations: [],
      elapsed_s: 0.01,
      speed_every_heading_mps: 0.737404816816342,
      figures: {
        max_speed_mps: 0.80381,
        max_accel_mps2: 1.46963,
        max_yaw_rate_radps: 0.2,
        max_thrust_ratio: 1.0956,
        min_separation_m: 2.83771,
        closest_vessels: [],
        per_vessel: [],
      },
    } as unknown as ValidationReport;
    expect(figuresLine(report)).toBe(
      "max speed 0.804 m/s (the hull holds 0.737 m/s in every heading) · max accel 1.47 m/s² · thrust 1.10 × available · closest approach 2.84 m",
    );
  });

  it("is empty without figures", () => {
    expect(figuresLine({ ok: true, violations: [], elapsed_s: 0 } as unknown as ValidationReport)).toBe("");
  });
});
