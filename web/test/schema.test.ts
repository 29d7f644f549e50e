import { describe, expect, it } from "vitest";
import {
  defaultFor,
  getAt,
  optionLabel,
  paramsSchema,
  resolve,
  setAt,
  unitOf,
  variants,
  withDefaults,
} from "../src/panel/schema";
import { TRACKS } from "../src/model/doc";

describe("panel schema", () => {
  it("has a parameter schema for every track, from proto", () => {
    for (const t of TRACKS) expect(paramsSchema(t).type).toBe("object");
  });

  it("defaults fill the union and the required fields", () => {
    const motion = withDefaults(paramsSchema("motion"), {}) as Record<string, unknown>;
    expect(motion["scale_m"]).toBe(10);
    expect((motion["shape"] as { kind: string }).kind).toBe("circle");
    const stage = resolve({ $ref: "#/$defs/CurveStage" });
    expect(defaultFor(stage)).toEqual({ kind: "curve", points: [[0, 0], [0, 0]] });
  });

  it("a discriminated union lists its variants", () => {
    const shape = resolve(paramsSchema("motion").properties?.["shape"] ?? {});
    expect(Object.keys(variants(shape)?.values ?? {})).toContain("star");
  });

  it("setAt copies, never mutates", () => {
    const v = { a: { b: [1, 2, 3] } };
    const w = setAt(v, ["a", "b", 1], 9);
    expect(getAt(w, ["a", "b"])).toEqual([1, 9, 3]);
    expect(v.a.b).toEqual([1, 2, 3]);
    expect(getAt(setAt(w, ["a", "b", 0], undefined), ["a", "b"])).toEqual([9, 3]);
  });

  it("reads units from the description", () => {
    expect(unitOf(paramsSchema("motion").properties?.["scale_m"] ?? {})).toBe("m");
  });

  it("a choice reads as words, its unit apart, an acronym in capitals", () => {
    expect(optionLabel("band_peaks")).toBe("Band peaks");
    expect(optionLabel("pulse_rate_hz")).toBe("Pulse rate (Hz)");
    expect(optionLabel("height_m")).toBe("Height (m)");
    expect(optionLabel("lsap")).toBe("LSAP");
    expect(optionLabel("ease-in")).toBe("Ease-in");
    expect(optionLabel(4)).toBe("4");
    expect(optionLabel("_")).toBe("_");
  });

  it("every choice a clip's panel offers reads as words", () => {
    const all = TRACKS.flatMap((t) => enums(paramsSchema(t)));
    expect(all).toContain("pulse_rate_hz");
    {
      for (const e of all) {
        const label = optionLabel(e);
        expect(label).not.toContain("_");
        expect(label.charAt(0)).toBe(label.charAt(0).toUpperCase());
      }
    }
  });
});

function enums(s: unknown, seen = new Set<unknown>()): unknown[] {
  if (typeof s !== "object" || s === null || seen.has(s)) return [];
  seen.add(s);
  const own = Array.isArray((s as { enum?: unknown }).enum) ? ((s as { enum: unknown[] }).enum) : [];
  return [...own, ...Object.values(s).flatMap((v) => enums(v, seen))];
}
