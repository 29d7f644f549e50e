import type { ValidationReport } from "../preview/buffer";

/** The show's figures on the flown curve, as `wow compile` prints them (three significant digits). */
export function figuresLine(report: ValidationReport): string {
  const f = report.figures;
  if (!f) return "";
  const parts = [`max speed ${f.max_speed_mps.toPrecision(3)} m/s`];
  if (report.speed_every_heading_mps != null) parts[0] += ` (the hull holds ${report.speed_every_heading_mps.toPrecision(3)} m/s in every heading)`;
  parts.push(`max accel ${f.max_accel_mps2.toPrecision(3)} m/s²`);
  if (f.max_thrust_ratio != null) parts.push(`thrust ${f.max_thrust_ratio.toPrecision(3)} × available`);
  if (f.min_separation_m != null) parts.push(`closest approach ${f.min_separation_m.toPrecision(3)} m`);
  return parts.join(" · ");
}
