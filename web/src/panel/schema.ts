/** The clip parameter schemas, straight from proto's generated JSON Schema (proto/schemas/Project.json),
 *  and the pure helpers the panel needs: resolve refs, make defaults, set a value at a path. */

import projectSchema from "../../../proto/schemas/Project.json";
import type { TrackName } from "../model/doc";

export interface JSONSchema {
  $ref?: string;
  type?: string | string[];
  title?: string;
  description?: string;
  default?: unknown;
  const?: unknown;
  enum?: unknown[];
  pattern?: string;
  minimum?: number;
  maximum?: number;
  exclusiveMinimum?: number;
  exclusiveMaximum?: number;
  minItems?: number;
  maxLength?: number;
  maxItems?: number;
  properties?: Record<string, JSONSchema>;
  required?: string[];
  additionalProperties?: boolean | JSONSchema;
  propertyNames?: JSONSchema;
  items?: JSONSchema;
  prefixItems?: JSONSchema[];
  oneOf?: JSONSchema[];
  anyOf?: JSONSchema[];
  discriminator?: { propertyName: string; mapping: Record<string, string> };
}

type Json = unknown;
const DEFS = (projectSchema as unknown as { $defs: Record<string, JSONSchema> }).$defs;

const PARAMS_DEF: Record<TrackName, string> = {
  motion: "MotionParams",
  transition: "TransitionParams",
  light: "LightParams",
  jet: "JetParams",
  intensity: "IntensityParams",
};

export function paramsSchema(track: TrackName): JSONSchema {
  const s = DEFS[PARAMS_DEF[track]];
  if (!s) throw new Error(`proto schema has no ${PARAMS_DEF[track]}`);
  return s;
}

export function fleetSchema(): JSONSchema {
  return resolve({ $ref: "#/$defs/FleetConfig" });
}

export function resolve(s: JSONSchema): JSONSchema {
  let cur = s;
  for (let guard = 0; cur.$ref && guard < 16; guard++) {
    const name = cur.$ref.replace("#/$defs/", "");
    const target = DEFS[name];
    if (!target) throw new Error(`unresolved ${cur.$ref}`);
    cur = { ...target, ...(cur.description ? { description: cur.description } : {}) };
  }
  return cur;
}

/** The variants of a discriminated union, by their discriminator value. */
export function variants(s: JSONSchema): { key: string; values: Record<string, JSONSchema> } | null {
  if (!s.oneOf || !s.discriminator) return null;
  // oneOf order, not the mapping's: the first variant is the model's default.
  const byRef = new Map(Object.entries(s.discriminator.mapping).map(([k, ref]) => [ref, k]));
  const values: Record<string, JSONSchema> = {};
  for (const item of s.oneOf) {
    const key = item.$ref ? byRef.get(item.$ref) : undefined;
    if (key !== undefined) values[key] = resolve(item);
  }
  return { key: s.discriminator.propertyName, values };
}

/** `X | None` as X, with the fact that it may be null. */
export function nullable(s: JSONSchema): { inner: JSONSchema; nullable: boolean } {
  if (s.anyOf && s.anyOf.some((a) => a.type === "null")) {
    const rest = s.anyOf.filter((a) => a.type !== "null");
    if (rest.length === 1 && rest[0]) return { inner: { ...resolve(rest[0]), description: s.description }, nullable: true };
  }
  return { inner: s, nullable: false };
}

function holdsZero(s: JSONSchema): boolean {
  return (
    (s.minimum === undefined || s.minimum <= 0) &&
    (s.exclusiveMinimum === undefined || s.exclusiveMinimum < 0) &&
    (s.maximum === undefined || s.maximum >= 0) &&
    (s.exclusiveMaximum === undefined || s.exclusiveMaximum > 0)
  );
}

/** A valid value for the schema: its default, else the smallest thing that satisfies it (zero for a number
 *  whose range holds it). */
export function defaultFor(schema: JSONSchema): Json {
  const s = resolve(schema);
  if (s.default !== undefined) return structuredClone(s.default);
  if (s.const !== undefined) return s.const;
  if (s.enum) return s.enum[0];
  const v = variants(s);
  if (v) return defaultFor(Object.values(v.values)[0] as JSONSchema);
  if (s.anyOf) return s.anyOf.some((a) => a.type === "null") ? null : defaultFor(s.anyOf[0] as JSONSchema);
  switch (s.type) {
    case "number":
    case "integer":
      // Zero where the range holds it (a transfer curve's point, an offset), else the range's low end.
      if (holdsZero(s)) return 0;
      return s.minimum ?? (s.exclusiveMinimum !== undefined ? s.exclusiveMinimum + (s.type === "integer" ? 1 : 0.1) : 0);
    case "string":
      return s.pattern?.includes("[0-9a-fA-F]{6}") ? "#ffffff" : "";
    case "boolean":
      return false;
    case "array":
      if (s.prefixItems) return s.prefixItems.map(defaultFor);
      return Array.from({ length: s.minItems ?? 0 }, () => defaultFor(s.items ?? {}));
    case "object": {
      const out: Record<string, Json> = {};
      for (const [k, p] of Object.entries(s.properties ?? {})) {
        const r = resolve(p);
        if (s.required?.includes(k) || r.default !== undefined || r.const !== undefined) out[k] = defaultFor(p);
      }
      return out;
    }
    default:
      return null;
  }
}

/** Fill what a stored document left to the server's defaults, so the panel shows the values in force. */
export function withDefaults(schema: JSONSchema, value: Json): Json {
  const s = resolve(schema);
  const v = variants(s);
  if (v && value && typeof value === "object") {
    const kind = (value as Record<string, Json>)[v.key];
    const variant = v.values[String(kind)];
    return variant ? withDefaults(variant, value) : value;
  }
  if (s.type !== "object" || !s.properties) return value ?? defaultFor(s);
  const base = (value && typeof value === "object" ? value : {}) as Record<string, Json>;
  const out: Record<string, Json> = { ...base };
  for (const [k, p] of Object.entries(s.properties)) {
    if (out[k] === undefined) {
      const d = defaultFor(p);
      if (d !== null || s.required?.includes(k)) out[k] = d;
    } else if (resolve(p).type === "object" || variants(resolve(p))) {
      out[k] = withDefaults(p, out[k]);
    }
  }
  return out;
}

export type Path = readonly (string | number)[];

export function getAt(value: Json, path: Path): Json {
  let cur = value;
  for (const k of path) cur = cur == null ? undefined : (cur as Record<string | number, Json>)[k];
  return cur;
}

/** A copy of `value` with `path` set to `v` (or removed when `v` is undefined). */
export function setAt(value: Json, path: Path, v: Json): Json {
  if (path.length === 0) return v;
  const [head, ...rest] = path as [string | number, ...(string | number)[]];
  if (Array.isArray(value) || typeof head === "number") {
    const arr = Array.isArray(value) ? [...value] : [];
    const next = setAt(arr[head as number], rest, v);
    if (next === undefined) arr.splice(head as number, 1);
    else arr[head as number] = next;
    return arr;
  }
  const obj = { ...((value ?? {}) as Record<string, Json>) };
  const next = setAt(obj[head], rest, v);
  if (next === undefined) delete obj[head];
  else obj[head] = next;
  return obj;
}

/** "Bounding-box width (major extent) [m]" → "m". */
export function unitOf(s: JSONSchema): string {
  const m = /\[([^\]]+)\]\s*$/.exec(s.description ?? "");
  return m && m[1] !== "1" ? (m[1] as string) : "";
}

export function labelOf(key: string, s: JSONSchema): string {
  const words = key.replace(/_(m|s|rad|hz|mps|radps|mps2)$/, "").replace(/_/g, " ");
  return s.title && !s.title.includes(" ") ? words : words.charAt(0).toUpperCase() + words.slice(1);
}

const ACRONYMS = new Set(["lsap", "rms", "rgb", "midi", "json", "scp", "rts", "imu", "gnss", "rtk", "gps", "hsv"]);
const UNIT_SUFFIX: Record<string, string> = { m: "m", s: "s", rad: "rad", hz: "Hz", mps: "m/s", radps: "rad/s" };

/** What a choice reads as: "band_peaks" → "Band peaks", "pulse_rate_hz" → "Pulse rate (Hz)", "lsap" → "LSAP".
 *  Only the text: the option's value stays the proto's own, which is what the document stores. */
export function optionLabel(value: unknown): string {
  const raw = String(value);
  const parts = raw.split("_").filter((p) => p !== "");
  const last = parts.length > 1 ? parts[parts.length - 1] : undefined;
  const unit = last !== undefined ? UNIT_SUFFIX[last] : undefined;
  if (unit) parts.pop();
  const words = parts.map((p) => (ACRONYMS.has(p.toLowerCase()) ? p.toUpperCase() : p));
  const text = words.join(" ");
  const capital = text.charAt(0).toUpperCase() + text.slice(1);
  if (capital === "") return raw;
  return unit ? `${capital} (${unit})` : capital;
}
