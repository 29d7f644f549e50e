/** The 3D viewport: water, the show area, the fleet layer, the live overlay; orbit controls that keep the
 *  camera above the water, a top-down view, and picking on the water plane (for drawing the show area). */

import * as THREE from "three";
import { OrbitControls } from "three/examples/jsm/controls/OrbitControls.js";
import type { FleetFrame } from "../preview/buffer";
import { ActualFleet, PartsFleet, type FleetLayer, type HullPx } from "./layers";
import type { Drawing } from "./merged";
import { WATER_ORDER } from "./geometry";
import { softwareGl } from "../ui/gpu";

/** The water's colour as the scene's hemisphere and sun light it, read from a lit frame (sRGB). */
const LIT_WATER = 0x03142d;

export interface EnuPoint {
  x_m: number;
  y_m: number;
}

export class Viewport {
  readonly renderer: THREE.WebGLRenderer;
  /** The browser draws WebGL in software (SwiftShader, llvmpipe): no GPU to lean on. */
  readonly software: boolean;
  readonly scene = new THREE.Scene();
  readonly camera = new THREE.PerspectiveCamera(45, 1, 0.1, 5000);
  readonly controls: OrbitControls;
  private fleet: FleetLayer | null = null;
  private actual: ActualFleet | null = null;
  private readonly area = new THREE.Group();
  private readonly draft = new THREE.Group();
  private areaKey = "";
  private hullDiameterM = 0.5;
  /** The fleet last drawn, redrawn when the camera moves (which vessels are far changes with it). */
  private shown: { frame: FleetFrame; flagged: ReadonlySet<number> } | null = null;
  private frames = 0;
  private fpsWindowStart = performance.now();
  fps = 0;
  /** Called once per animation frame; the Studio samples the preview here and calls invalidate() when
   *  the scene changed. */
  onFrame: (nowMs: number) => void = () => {};
  /** Called after a frame was drawn. */
  onRendered: () => void = () => {};
  /** Draw only when something changed: a still scene costs nothing, which on software GL is the
   *  difference between an idle page and a busy one. */
  private dirty = true;

  constructor(readonly host: HTMLElement) {
    // On a software rasteriser multisampling and a high-DPI buffer multiply the cost of every triangle;
    // the scene stays legible without them, and editing stays interactive.
    this.software = softwareGl();
    this.renderer = new THREE.WebGLRenderer({ antialias: !this.software });
    this.renderer.setPixelRatio(this.software ? 1 : Math.min(window.devicePixelRatio, 2));
    this.renderer.domElement.dataset["testid"] = "viewport";
    host.append(this.renderer.domElement);
    this.scene.background = new THREE.Color(0x050a12);
    this.scene.fog = new THREE.Fog(0x050a12, 120, 600);
    this.scene.add(new THREE.HemisphereLight(0x9fb8ff, 0x0a1420, 0.9));
    const sun = new THREE.DirectionalLight(0xffffff, 0.6);
    sun.position.set(30, 60, 20);
    this.scene.add(sun, this.water(), this.area, this.draft);
    this.camera.position.set(0, 45, 60);
    this.controls = new OrbitControls(this.camera, this.renderer.domElement);
    this.controls.maxPolarAngle = Math.PI / 2 - 0.06; // never under the water
    this.controls.minDistance = 2;
    this.controls.maxDistance = 1500;
    this.controls.enableDamping = true;
    this.controls.addEventListener("change", () => {
      this.invalidate();
      if (this.shown && !this.following) this.fleet?.update(this.shown.frame, this.shown.flagged, this.hullPx());
    });
    new ResizeObserver(() => this.resize()).observe(host);
    this.resize();
    this.renderer.setAnimationLoop((t) => this.tick(t));
  }

  private water(): THREE.Mesh {
    const geo = new THREE.PlaneGeometry(4000, 4000).rotateX(-Math.PI / 2);
    // Without a GPU, unlit in the colour the lights give a flat plane (three.js lights Lambert per fragment,
    // a fifth of a software frame for one constant colour).
    const mat = this.software ? new THREE.MeshBasicMaterial({ color: LIT_WATER }) : new THREE.MeshStandardMaterial({ color: 0x0b2a44, roughness: 0.35, metalness: 0.1 });
    const water = new THREE.Mesh(geo, mat);
    water.name = "water";
    water.renderOrder = WATER_ORDER; // before the reflections drawn on it
    const grid = new THREE.GridHelper(400, 40, 0x1d4466, 0x123350);
    grid.position.y = 0.01;
    water.add(grid);
    return water;
  }

  private resize(): void {
    this.invalidate();
    const w = Math.max(1, this.host.clientWidth);
    const hgt = Math.max(1, this.host.clientHeight);
    this.renderer.setSize(w, hgt, false);
    this.renderer.domElement.style.width = `${w}px`;
    this.renderer.domElement.style.height = `${hgt}px`;
    this.camera.aspect = w / hgt;
    this.camera.updateProjectionMatrix();
  }

  invalidate(): void {
    this.dirty = true;
  }

  private tick(t: number): void {
    this.onFrame(t);
    this.controls.update(); // damping: emits "change" while the camera is still moving
    if (!this.dirty) return;
    this.dirty = false;
    this.renderer.render(this.scene, this.camera);
    this.onRendered();
    this.frames++;
    if (t - this.fpsWindowStart >= 1000) {
      this.fps = (this.frames * 1000) / (t - this.fpsWindowStart);
      this.frames = 0;
      this.fpsWindowStart = t;
    }
  }

  /** Rebuild the fleet for a vessel count and hull; "instanced" is the benchmark's reference drawing. */
  setFleet(capacity: number, hullDiameterM: number, drawing: Drawing = "merged"): void {
    if (this.fleet) {
      this.scene.remove(this.fleet.group);
      this.fleet.dispose();
    }
    this.invalidate();
    this.hullDiameterM = hullDiameterM;
    this.shown = null;
    this.fleet = new PartsFleet(capacity, hullDiameterM, drawing);
    this.scene.add(this.fleet.group);
    if (this.actual) this.scene.remove(this.actual.group);
    this.actual = new ActualFleet(capacity, hullDiameterM);
    this.actual.group.visible = false;
    this.scene.add(this.actual.group);
  }

  drawFleet(frame: FleetFrame, flagged: ReadonlySet<number>): void {
    this.invalidate();
    this.shown = { frame, flagged };
    if (this.follow) this.followFleet(frame);
    this.fleet?.update(frame, flagged, this.hullPx());
  }

  /** Keep the formation's centre where the camera looks, the camera's angle and distance as they are. */
  follow = false;
  /** Moving the camera from drawFleet, which updates the fleet itself. */
  private following = false;

  private followFleet(frame: FleetFrame): void {
    if (frame.n === 0) return;
    let sx = 0;
    let sz = 0;
    for (let j = 0; j < frame.n; j++) {
      sx += frame.motion[j * 4] as number;
      sz -= frame.motion[j * 4 + 1] as number;
    }
    const t = this.controls.target;
    const dx = sx / frame.n - t.x;
    const dz = sz / frame.n - t.z;
    if (Math.abs(dx) + Math.abs(dz) < 1e-3) return;
    t.x += dx;
    t.z += dz;
    this.camera.position.x += dx;
    this.camera.position.z += dz;
    this.following = true;
    this.controls.update();
    this.following = false;
  }

  /** How many pixels a hull at (x, z) spans from this camera (its distance, the lens and the canvas). */
  private hullPx(): HullPx {
    const focalPx = this.renderer.domElement.height / 2 / Math.tan((this.camera.fov * Math.PI) / 360);
    const k = this.hullDiameterM * focalPx;
    const c = this.camera.position;
    return (x, z) => k / Math.sqrt((x - c.x) ** 2 + c.y * c.y + (z - c.z) ** 2);
  }

  drawActual(actual: Float32Array, expected: Float32Array, n: number): void {
    if (!this.actual) return;
    this.invalidate();
    this.actual.group.visible = n > 0;
    this.actual.update(actual, expected, n);
  }

  setArea(points: readonly EnuPoint[], marginM: number): void {
    const key = JSON.stringify([points, marginM]);
    if (key === this.areaKey) return; // every edit passes the area by: a redraw only when it changed
    this.areaKey = key;
    this.invalidate();
    disposeAll(this.area);
    if (points.length < 2) return;
    const line = (pts: readonly EnuPoint[], color: number, dashed: boolean): THREE.Line => {
      const geo = new THREE.BufferGeometry().setFromPoints(pts.map((p) => new THREE.Vector3(p.x_m, 0.03, -p.y_m)));
      const mat = dashed ? new THREE.LineDashedMaterial({ color, dashSize: 1, gapSize: 0.7 }) : new THREE.LineBasicMaterial({ color });
      const l = new THREE.LineLoop(geo, mat);
      if (dashed) l.computeLineDistances();
      return l;
    };
    this.area.add(line(points, 0x49d1ff, false));
    if (marginM > 0) this.area.add(line(inset(points, marginM), 0x2a7fa8, true));
  }

  /** The polygon being drawn, vertices as dots. */
  setDraft(points: readonly EnuPoint[]): void {
    this.invalidate();
    disposeAll(this.draft);
    for (const p of points) {
      const dot = new THREE.Mesh(new THREE.SphereGeometry(0.6, 12, 8), new THREE.MeshBasicMaterial({ color: 0xfff27a }));
      dot.position.set(p.x_m, 0.2, -p.y_m);
      this.draft.add(dot);
    }
    if (points.length >= 2) {
      const geo = new THREE.BufferGeometry().setFromPoints(points.map((p) => new THREE.Vector3(p.x_m, 0.05, -p.y_m)));
      this.draft.add(new THREE.Line(geo, new THREE.LineBasicMaterial({ color: 0xfff27a })));
    }
  }

  /** The water-plane point under a client position [m; local ENU], or null above the horizon. */
  pick(clientX: number, clientY: number): EnuPoint | null {
    const r = this.renderer.domElement.getBoundingClientRect();
    const ndc = new THREE.Vector2(((clientX - r.left) / r.width) * 2 - 1, -((clientY - r.top) / r.height) * 2 + 1);
    const ray = new THREE.Raycaster();
    ray.setFromCamera(ndc, this.camera);
    const hit = new THREE.Vector3();
    if (!ray.ray.intersectPlane(new THREE.Plane(new THREE.Vector3(0, 1, 0), 0), hit)) return null;
    return { x_m: Math.round(hit.x * 10) / 10, y_m: Math.round(-hit.z * 10) / 10 };
  }

  /** Client position of an ENU point on the water (for badges and tests). */
  project(p: EnuPoint, heightM = 0): { x: number; y: number } {
    const v = new THREE.Vector3(p.x_m, heightM, -p.y_m).project(this.camera);
    const r = this.renderer.domElement.getBoundingClientRect();
    return { x: r.left + ((v.x + 1) / 2) * r.width, y: r.top + ((1 - v.y) / 2) * r.height };
  }

  /** Frame the area: from above (top-down) or at an angle, at least `minSpanM` across [m]. */
  frame(points: readonly EnuPoint[], topDown: boolean, minSpanM = 20): void {
    const xs = points.map((p) => p.x_m);
    const ys = points.map((p) => p.y_m);
    const cx = xs.length ? (Math.min(...xs) + Math.max(...xs)) / 2 : 0;
    const cy = ys.length ? (Math.min(...ys) + Math.max(...ys)) / 2 : 0;
    const span = Math.max(minSpanM, ...(xs.length ? [Math.max(...xs) - Math.min(...xs), Math.max(...ys) - Math.min(...ys)] : [40]));
    const dist = span / (2 * Math.tan((this.camera.fov * Math.PI) / 360)) * 1.15;
    this.controls.target.set(cx, 0, -cy);
    // Fog and the far plane follow the area's size, so a lake-sized show is not lost in the haze.
    const fog = this.scene.fog;
    if (fog instanceof THREE.Fog) {
      fog.near = Math.max(120, dist * 1.5);
      fog.far = Math.max(600, dist * 6);
    }
    this.camera.far = Math.max(5000, dist * 8);
    this.camera.updateProjectionMatrix();
    if (topDown) this.camera.position.set(cx, dist, -cy + 0.001);
    else this.camera.position.set(cx, dist * 0.6, -cy + dist * 0.75);
    this.camera.lookAt(this.controls.target);
    this.controls.update();
  }
}

function disposeAll(group: THREE.Group): void {
  group.traverse((o) => {
    if (o instanceof THREE.Mesh || o instanceof THREE.Line) {
      o.geometry.dispose();
      (o.material as THREE.Material).dispose();
    }
  });
  group.clear();
}

/** A polygon shrunk by `d` [m] (vertex offset along the bisectors; fine for the convex-ish show areas). */
function inset(points: readonly EnuPoint[], d: number): EnuPoint[] {
  const n = points.length;
  let area = 0;
  for (let i = 0; i < n; i++) {
    const a = points[i] as EnuPoint;
    const b = points[(i + 1) % n] as EnuPoint;
    area += a.x_m * b.y_m - b.x_m * a.y_m;
  }
  const sign = area > 0 ? 1 : -1;
  return points.map((p, i) => {
    const prev = points[(i - 1 + n) % n] as EnuPoint;
    const next = points[(i + 1) % n] as EnuPoint;
    const n1 = normal(prev, p, sign);
    const n2 = normal(p, next, sign);
    const bx = n1.x + n2.x;
    const by = n1.y + n2.y;
    const len = Math.hypot(bx, by) || 1;
    const cos = (bx * n1.x + by * n1.y) / len || 1;
    return { x_m: p.x_m + (bx / len) * (d / cos), y_m: p.y_m + (by / len) * (d / cos) };
  });
}

function normal(a: EnuPoint, b: EnuPoint, sign: number): { x: number; y: number } {
  const dx = b.x_m - a.x_m;
  const dy = b.y_m - a.y_m;
  const len = Math.hypot(dx, dy) || 1;
  return { x: (-dy / len) * sign, y: (dx / len) * sign };
}
