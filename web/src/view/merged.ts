/** Many copies of one small geometry drawn as one mesh, their vertices placed on the CPU each frame.
 *
 *  Under a software rasteriser (SwiftShader, which headless and GPU-less browsers fall back to) an instanced
 *  draw costs about as much per instance as a separate draw call: 200 glows drawn as instances are 200 draws.
 *  Written into one buffer they are one. Placing a few thousand vertices in JavaScript costs well under a
 *  millisecond a frame, and a GPU takes one buffer upload as happily as an instance buffer. */

import * as THREE from "three";

/** How a part's copies reach the GPU: merged into one buffer (ours) or as three.js instances (the bench's
 *  reference, the approach three.js documents for many copies of one mesh). */
export type Drawing = "merged" | "instanced";

/** A part's copies, as the fleet layer fills them: an InstancedMesh or a MergedMesh. */
export interface Copies extends THREE.Object3D {
  count: number;
  setMatrixAt(i: number, m: THREE.Matrix4): void;
  setColorAt(i: number, c: THREE.Color): void;
}

/** Mark a part's copies for upload after a frame's `count` were written. */
export function finishCopies(mesh: Copies, count: number): void {
  if (mesh instanceof MergedMesh) {
    mesh.finish(count);
    return;
  }
  if (mesh instanceof THREE.InstancedMesh) {
    mesh.count = count;
    mesh.instanceMatrix.needsUpdate = true;
    if (mesh.instanceColor) mesh.instanceColor.needsUpdate = true;
  }
}

/** The reference drawing: three.js instances, updated every frame, never culled (the copies move). */
export function instancedCopies(geo: THREE.BufferGeometry, mat: THREE.Material, capacity: number): THREE.InstancedMesh {
  const m = new THREE.InstancedMesh(geo, mat, capacity);
  m.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
  m.frustumCulled = false;
  m.count = 0;
  return m;
}

export interface MergedOptions {
  /** Also carry each vertex's template position as the attribute `local` (for shaders that paint in the
   *  part's own frame). */
  local?: boolean;
  /** Attributes set once per copy (`setCopyAttribute`), by name and item size. */
  perCopy?: Readonly<Record<string, number>>;
}

export class MergedMesh extends THREE.Mesh implements Copies {
  /** Copies drawn (three.js' own Mesh.count is for WebGPU instancing; WebGL ignores it). */
  override count = 0;
  private readonly tplPosition: Float32Array;
  private readonly tplNormal: Float32Array | null;
  private readonly tplColor: Float32Array;
  private readonly colorSize: number;
  private readonly verts: number;
  private readonly indices: number;
  private readonly matrices: Float64Array;
  /** Each copy's last colour (r, g, b): a light that holds its colour is not rewritten or uploaded. */
  private readonly colors: Float32Array;
  private colorsChanged = true;
  /** Copies whose colours the GPU holds as they are now. */
  private uploadedColors = 0;

  constructor(template: THREE.BufferGeometry, material: THREE.Material, readonly capacity: number, options: MergedOptions = {}) {
    const tpl = template.index ? template : template.clone().setIndex([...Array(template.getAttribute("position").count).keys()]);
    const position = tpl.getAttribute("position") as THREE.BufferAttribute;
    const normal = tpl.getAttribute("normal") as THREE.BufferAttribute | undefined;
    const color = tpl.getAttribute("color") as THREE.BufferAttribute | undefined;
    const index = tpl.index as THREE.BufferAttribute;
    const verts = position.count;
    const colorSize = color?.itemSize ?? 3;
    const geo = new THREE.BufferGeometry();
    const dynamic = (size: number): THREE.BufferAttribute => new THREE.BufferAttribute(new Float32Array(capacity * verts * size), size).setUsage(THREE.DynamicDrawUsage);
    geo.setAttribute("position", dynamic(3));
    if (normal) geo.setAttribute("normal", dynamic(3));
    geo.setAttribute("color", dynamic(colorSize));
    if (options.local) geo.setAttribute("local", repeated(position.array as Float32Array, capacity, 3));
    for (const [name, size] of Object.entries(options.perCopy ?? {})) geo.setAttribute(name, dynamic(size));
    geo.setIndex(repeatedIndex(index.array, verts, capacity));
    geo.setDrawRange(0, 0);
    if (!(material instanceof THREE.ShaderMaterial)) (material as THREE.MeshBasicMaterial).vertexColors = true;
    super(geo, material);
    this.frustumCulled = false; // the copies move every frame: no bounds to cull by
    this.tplPosition = Float32Array.from(position.array);
    this.tplNormal = normal ? Float32Array.from(normal.array) : null;
    this.tplColor = color ? Float32Array.from(color.array) : new Float32Array(verts * 3).fill(1);
    this.colorSize = colorSize;
    this.verts = verts;
    this.indices = index.count;
    this.matrices = new Float64Array(capacity * 16);
    this.colors = new Float32Array(capacity * 3).fill(Number.NaN);
    for (let i = 0; i < capacity; i++) this.setColorAt(i, WHITE);
  }

  /** Copy `i` placed by `m` (its template's vertices and normals transformed into the world). */
  setMatrixAt(i: number, m: THREE.Matrix4): void {
    if (i >= this.capacity) return;
    const e = m.elements;
    this.matrices.set(e, i * 16);
    const pos = (this.geometry.getAttribute("position") as THREE.BufferAttribute).array as Float32Array;
    const t = this.tplPosition;
    const base = i * this.verts * 3;
    for (let v = 0; v < this.verts * 3; v += 3) {
      const x = t[v] as number;
      const y = t[v + 1] as number;
      const z = t[v + 2] as number;
      pos[base + v] = (e[0] as number) * x + (e[4] as number) * y + (e[8] as number) * z + (e[12] as number);
      pos[base + v + 1] = (e[1] as number) * x + (e[5] as number) * y + (e[9] as number) * z + (e[13] as number);
      pos[base + v + 2] = (e[2] as number) * x + (e[6] as number) * y + (e[10] as number) * z + (e[14] as number);
    }
    if (this.tplNormal) this.placeNormals(base, e);
  }

  private placeNormals(base: number, e: readonly number[]): void {
    const out = (this.geometry.getAttribute("normal") as THREE.BufferAttribute).array as Float32Array;
    const t = this.tplNormal as Float32Array;
    for (let v = 0; v < this.verts * 3; v += 3) {
      const x = t[v] as number;
      const y = t[v + 1] as number;
      const z = t[v + 2] as number;
      // The parts are scaled uniformly or along their axis; normalising undoes the scale's length change.
      const nx = (e[0] as number) * x + (e[4] as number) * y + (e[8] as number) * z;
      const ny = (e[1] as number) * x + (e[5] as number) * y + (e[9] as number) * z;
      const nz = (e[2] as number) * x + (e[6] as number) * y + (e[10] as number) * z;
      const k = 1 / (Math.hypot(nx, ny, nz) || 1);
      out[base + v] = nx * k;
      out[base + v + 1] = ny * k;
      out[base + v + 2] = nz * k;
    }
  }

  getMatrixAt(i: number, out: THREE.Matrix4): THREE.Matrix4 {
    return out.fromArray(this.matrices, i * 16);
  }

  /** Copy `i`'s colour: `c` times the template's own vertex colour (and its alpha, if it has one). */
  setColorAt(i: number, c: THREE.Color): void {
    if (i >= this.capacity) return;
    const last = this.colors;
    // Compared as stored (float32), so a colour set again compares equal to itself.
    const r = Math.fround(c.r), g = Math.fround(c.g), b = Math.fround(c.b);
    if (last[i * 3] === r && last[i * 3 + 1] === g && last[i * 3 + 2] === b) return;
    last[i * 3] = r;
    last[i * 3 + 1] = g;
    last[i * 3 + 2] = b;
    this.colorsChanged = true;
    const out = (this.geometry.getAttribute("color") as THREE.BufferAttribute).array as Float32Array;
    const t = this.tplColor;
    const n = this.colorSize;
    const base = i * this.verts * n;
    for (let v = 0; v < this.verts * n; v += n) {
      out[base + v] = (t[v] as number) * c.r;
      out[base + v + 1] = (t[v + 1] as number) * c.g;
      out[base + v + 2] = (t[v + 2] as number) * c.b;
      if (n === 4) out[base + v + 3] = t[v + 3] as number;
    }
  }

  /** Copy `i`'s value of a per-copy attribute, on every one of its vertices. */
  setCopyAttribute(name: string, i: number, values: readonly number[]): void {
    if (i >= this.capacity) return;
    const attr = this.geometry.getAttribute(name) as THREE.BufferAttribute;
    const out = attr.array as Float32Array;
    const n = attr.itemSize;
    for (let v = 0; v < this.verts; v++) out.set(values, (i * this.verts + v) * n);
  }

  /** Draw the first `count` copies; upload only what they span. */
  finish(count: number): void {
    this.count = Math.min(count, this.capacity);
    this.geometry.setDrawRange(0, this.count * this.indices);
    const colors = this.geometry.getAttribute("color");
    for (const attr of Object.values(this.geometry.attributes)) {
      const a = attr as THREE.BufferAttribute;
      if (a.usage !== THREE.DynamicDrawUsage) continue;
      // Copies beyond the last count keep their colour, so a larger count later still needs the upload.
      if (a === colors && !this.colorsChanged && this.count <= this.uploadedColors) continue;
      if (a === colors) this.uploadedColors = this.count;
      a.clearUpdateRanges();
      a.addUpdateRange(0, Math.max(1, this.count * this.verts * a.itemSize));
      a.needsUpdate = true;
    }
    this.colorsChanged = false;
  }
}

const WHITE = new THREE.Color(1, 1, 1);

function repeated(src: Float32Array, copies: number, size: number): THREE.BufferAttribute {
  const out = new Float32Array(src.length * copies);
  for (let k = 0; k < copies; k++) out.set(src, k * src.length);
  return new THREE.BufferAttribute(out, size);
}

function repeatedIndex(src: ArrayLike<number>, verts: number, copies: number): THREE.BufferAttribute {
  const total = src.length * copies;
  const out = verts * copies > 65535 ? new Uint32Array(total) : new Uint16Array(total);
  for (let k = 0; k < copies; k++) {
    for (let i = 0; i < src.length; i++) out[k * src.length + i] = (src[i] as number) + k * verts;
  }
  return new THREE.BufferAttribute(out, 1);
}
