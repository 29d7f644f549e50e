/** A form generated from a JSON Schema: every clip's floating panel and the fleet setup are built by this
 *  one renderer from proto's schemas, so a new parameter in proto appears here with no Studio change. */

import { clear, h } from "../ui/dom";
import {
  defaultFor,
  getAt,
  labelOf,
  nullable,
  optionLabel,
  resolve,
  setAt,
  unitOf,
  variants,
  type JSONSchema,
  type Path,
} from "./schema";

/** `structural`: the change alters which fields there are (a union's variant, list items, curves), so
 *  the form must be rendered again; otherwise the controls already show the new value. */
export type OnChange = (value: unknown, structural: boolean) => void;

interface Ctx {
  root: unknown;
  commit: OnChange;
}

/** Render `schema` for `value` into `host`; every committed change calls `onChange` with a new whole value.
 *  The form keeps the latest value itself, so it stays usable (and keeps focus) without being rebuilt. */
export function renderForm(host: HTMLElement, schema: JSONSchema, value: unknown, onChange: OnChange): void {
  clear(host);
  const ctx: Ctx = { root: value, commit: onChange };
  host.append(field(ctx, resolve(schema), [], ""));
}

function set(ctx: Ctx, path: Path, v: unknown, structural = false): void {
  ctx.root = setAt(ctx.root, path, v);
  ctx.commit(ctx.root, structural);
}

function field(ctx: Ctx, schema: JSONSchema, path: Path, key: string): HTMLElement {
  const { inner, nullable: canBeNull } = nullable(schema);
  const s = resolve(inner);
  const v = variants(s);
  if (v) return union(ctx, s, v, path, key);
  if (s.type === "object" && s.properties) return object(ctx, s, path, key);
  if (s.type === "object" && s.propertyNames?.enum) return curves(ctx, s, path, key);
  if (s.type === "array") return array(ctx, s, path, key);
  return scalar(ctx, s, path, key, canBeNull);
}

function row(key: string, s: JSONSchema, control: HTMLElement): HTMLElement {
  const unit = unitOf(s);
  return h(
    "label",
    { class: "field", title: s.description ?? "" },
    h("span", { class: "name", text: labelOf(key, s) }),
    control,
    unit ? h("span", { class: "unit", text: unit }) : null,
  );
}

const dataField = (path: Path): string => path.join(".");

function object(ctx: Ctx, s: JSONSchema, path: Path, key: string, skip?: string): HTMLElement {
  const box = h("fieldset", { class: "obj", "data-field": dataField(path) }, key ? h("legend", { text: labelOf(key, s) }) : null);
  for (const [k, p] of Object.entries(s.properties ?? {})) {
    if (k === skip) continue;
    box.append(field(ctx, p, [...path, k], k));
  }
  return box;
}

function union(ctx: Ctx, s: JSONSchema, v: NonNullable<ReturnType<typeof variants>>, path: Path, key: string): HTMLElement {
  const cur = (getAt(ctx.root, path) ?? {}) as Record<string, unknown>;
  const kind = String(cur[v.key] ?? Object.keys(v.values)[0]);
  const select = h("select", { "data-field": dataField([...path, v.key]) });
  for (const k of Object.keys(v.values)) select.append(h("option", { value: k, selected: k === kind, text: optionLabel(k) }));
  select.onchange = () => set(ctx, path, defaultFor(v.values[select.value] ?? {}), true);
  const variant = v.values[kind];
  const box = h("fieldset", { class: "union" }, h("legend", { text: labelOf(key || "kind", s) }), select);
  // Imported paths are thousands of numbers: say what they are rather than draw a field for each.
  if (kind === "paths") return box.appendChild(pathsSummary(cur)) && box;
  if (variant) box.append(object(ctx, variant, path, "", v.key));
  if (kind === "svg") box.append(svgImport(ctx, path));
  return box;
}

/** What an imported paths shape holds, in one line: vessels, keys, time span, source. */
export function pathsSummary(shape: Record<string, unknown>): HTMLElement {
  const paths = Array.isArray(shape["paths"]) ? (shape["paths"] as { t_s?: number[] }[]) : [];
  const keys = paths.reduce((n, p) => n + (p.t_s?.length ?? 0), 0);
  const end = paths.reduce((m, p) => Math.max(m, p.t_s?.[p.t_s.length - 1] ?? 0), 0);
  const source = typeof shape["source"] === "string" && shape["source"] ? ` from ${shape["source"]}` : "";
  const text = `${paths.length} imported paths${source}: ${keys} keys over ${end.toFixed(1)} s (re-import to change them)`;
  return h("p", { class: "hint", "data-field": "paths.summary", text });
}

/** Pick an .svg file; its first path's d attribute becomes the shape. */
function svgImport(ctx: Ctx, path: Path): HTMLElement {
  const input = h("input", { type: "file", accept: ".svg,image/svg+xml", "data-field": `${dataField(path)}.import` });
  input.onchange = async () => {
    const file = input.files?.[0];
    if (!file) return;
    const doc = new DOMParser().parseFromString(await file.text(), "image/svg+xml");
    const d = doc.querySelector("path")?.getAttribute("d");
    if (d) set(ctx, [...path, "path_d"], d, true); // the path's text field must show it
  };
  return row("import_svg", { description: "Import the first path of an SVG file" }, input);
}

function array(ctx: Ctx, s: JSONSchema, path: Path, key: string): HTMLElement {
  const items = (getAt(ctx.root, path) ?? []) as unknown[];
  const item = resolve(s.items ?? {});
  if (item.enum) return enumSet(ctx, s, item, items, path, key);
  if (s.prefixItems) {
    const box = h("span", { class: "tuple" });
    s.prefixItems.forEach((p, i) => box.append(scalar(ctx, resolve(p), [...path, i], "", false, true)));
    return row(key, s, box);
  }
  const box = h("fieldset", { class: "list", "data-field": dataField(path) }, h("legend", { text: labelOf(key, s) }));
  items.forEach((_, i) => {
    const remove = h("button", { class: "mini", title: "Remove", text: "✕", "data-field": `${dataField([...path, i])}.remove` });
    remove.onclick = () => set(ctx, [...path, i], undefined, true);
    box.append(h("div", { class: "item" }, field(ctx, item, [...path, i], `${i + 1}`), remove));
  });
  if (s.maxItems === undefined || items.length < s.maxItems) {
    const add = h("button", { class: "mini", text: "+ add", "data-field": `${dataField(path)}.add` });
    add.onclick = () => set(ctx, [...path, items.length], defaultFor(item), true);
    box.append(add);
  }
  return box;
}

function enumSet(ctx: Ctx, s: JSONSchema, item: JSONSchema, items: unknown[], path: Path, key: string): HTMLElement {
  const box = h("span", { class: "checks" });
  for (const e of item.enum ?? []) {
    const cb = h("input", { type: "checkbox", checked: items.includes(e), "data-field": `${dataField(path)}.${String(e)}` });
    cb.onchange = () => {
      const now = (getAt(ctx.root, path) ?? items) as unknown[]; // the latest, not the list rendered
      const next = (item.enum ?? []).filter((x) => (x === e ? cb.checked : now.includes(x)));
      if (next.length >= (s.minItems ?? 0)) set(ctx, path, next);
      else cb.checked = true;
    };
    box.append(h("label", { class: "check" }, cb, optionLabel(e)));
  }
  return row(key, s, box);
}

/** Keyframe curves: a dict from animatable parameter to its keyframes. */
function curves(ctx: Ctx, s: JSONSchema, path: Path, key: string): HTMLElement {
  const cur = (getAt(ctx.root, path) ?? {}) as Record<string, unknown>;
  const curve = resolve(typeof s.additionalProperties === "object" ? s.additionalProperties : {});
  const box = h("fieldset", { class: "curves", "data-field": dataField(path) }, h("legend", { text: "Keyframes" }));
  for (const param of Object.keys(cur)) {
    const del = h("button", { class: "mini", text: "✕", title: `Stop animating ${param}` });
    del.onclick = () => set(ctx, [...path, param], undefined, true);
    box.append(h("div", { class: "item" }, field(ctx, curve, [...path, param], optionLabel(param)), del));
  }
  const free = (s.propertyNames?.enum ?? []).map(String).filter((p) => !(p in cur));
  if (free.length) {
    const pick = h("select", { "data-field": `${dataField(path)}.add` }, h("option", { value: "", text: "+ animate…" }));
    for (const p of free) pick.append(h("option", { value: p, text: optionLabel(p) }));
    pick.onchange = () => {
      if (pick.value) set(ctx, [...path, pick.value], defaultFor(curve), true);
    };
    box.append(pick);
  }
  void key;
  return box;
}

function scalar(ctx: Ctx, s: JSONSchema, path: Path, key: string, canBeNull: boolean, bare = false): HTMLElement {
  const cur = getAt(ctx.root, path);
  const control = scalarControl(ctx, s, path, cur, canBeNull);
  return bare ? control : row(key, s, control);
}

function scalarControl(ctx: Ctx, s: JSONSchema, path: Path, cur: unknown, canBeNull: boolean): HTMLElement {
  const df = dataField(path);
  if (s.const !== undefined) return h("span", { class: "const", text: String(s.const) });
  if (s.enum) {
    const sel = h("select", { "data-field": df });
    if (canBeNull) sel.append(h("option", { value: "", text: "—", selected: cur == null }));
    for (const e of s.enum) sel.append(h("option", { value: String(e), text: optionLabel(e), selected: e === cur }));
    sel.onchange = () => set(ctx, path, sel.value === "" && canBeNull ? null : sel.value);
    return sel;
  }
  if (s.type === "boolean") {
    const cb = h("input", { type: "checkbox", checked: cur === true, "data-field": df });
    cb.onchange = () => set(ctx, path, cb.checked);
    return cb;
  }
  if (s.type === "number" || s.type === "integer") return numberInput(ctx, s, path, cur, canBeNull);
  if (s.pattern?.includes("[0-9a-fA-F]{6}")) {
    const c = h("input", { type: "color", value: String(cur ?? "#ffffff"), "data-field": df });
    c.onchange = () => set(ctx, path, c.value);
    return c;
  }
  const big = (s.maxLength ?? 0) > 1000;
  const t = big ? h("textarea", { rows: 3, "data-field": df }) : h("input", { type: "text", "data-field": df });
  t.value = String(cur ?? "");
  t.onchange = () => set(ctx, path, t.value);
  return t;
}

function numberInput(ctx: Ctx, s: JSONSchema, path: Path, cur: unknown, canBeNull: boolean): HTMLElement {
  const lo = s.minimum ?? s.exclusiveMinimum;
  const hi = s.maximum ?? s.exclusiveMaximum;
  const step = s.type === "integer" ? 1 : hi !== undefined && lo !== undefined && hi - lo <= 1 ? 0.01 : 0.1;
  const n = h("input", { type: "number", step, min: lo, max: hi, "data-field": dataField(path) });
  n.value = cur == null ? "" : String(cur);
  n.onchange = () => {
    if (n.value === "" && canBeNull) return set(ctx, path, null);
    const x = s.type === "integer" ? Math.round(Number(n.value)) : Number(n.value);
    if (!Number.isFinite(x) || !inRange(s, x)) {
      n.classList.add("bad");
      n.title = `must be ${rangeText(s)}`;
      return;
    }
    n.classList.remove("bad");
    n.title = "";
    set(ctx, path, x);
  };
  return n;
}

function inRange(s: JSONSchema, x: number): boolean {
  if (s.minimum !== undefined && x < s.minimum) return false;
  if (s.maximum !== undefined && x > s.maximum) return false;
  if (s.exclusiveMinimum !== undefined && x <= s.exclusiveMinimum) return false;
  if (s.exclusiveMaximum !== undefined && x >= s.exclusiveMaximum) return false;
  return true;
}

function rangeText(s: JSONSchema): string {
  const lo = s.minimum ?? s.exclusiveMinimum;
  const hi = s.maximum ?? s.exclusiveMaximum;
  return [lo !== undefined ? `${s.minimum !== undefined ? "≥" : ">"} ${lo}` : "", hi !== undefined ? `${s.maximum !== undefined ? "≤" : "<"} ${hi}` : ""]
    .filter(Boolean)
    .join(" and ");
}
