/** The fleet in 3D: hulls, the three light rings, the glow on the water and the jets. One mesh per part, its
 *  copies merged into one buffer (see merged.ts), so 200 vessels are a handful of draw calls on any GL.
 *  ENU maps to three.js as east → +x, north → −z, up → +y. */

import * as THREE from "three";
import type { FleetFrame } from "../preview/buffer";
import { IMPOSTOR_BELOW_PX, Impostors } from "./impostor";
import { type Copies, type Drawing, finishCopies, instancedCopies, MergedMesh } from "./merged";
import { ON_WATER_ORDER, PARTS, placePart, screenScale } from "./geometry";

/** The vessel at (x, z) [three.js world, m]: how many pixels its hull spans on screen. */
export type HullPx = (x: number, z: number) => number;

export interface FleetLayer {
  readonly group: THREE.Group;
  update(frame: FleetFrame, flagged: ReadonlySet<number>, hullPx?: HullPx): void;
  dispose(): void;
}

export const JET_MAX_M = 6;
const ZONES = 3;

function basic(color: number, extra: THREE.MeshBasicMaterialParameters = {}): THREE.MeshBasicMaterial {
  return new THREE.MeshBasicMaterial({ color, toneMapped: false, ...extra });
}

/** Every part in one mesh; the hull-mounted parts of far vessels give way to one impostor quad. */
export class PartsFleet implements FleetLayer {
  readonly group = new THREE.Group();
  private readonly meshes: Copies[];
  private readonly alarms: Copies;
  /** Far vessels: one quad each instead of hull, bow and rings. */
  private readonly impostors: Impostors;
  private readonly m = new THREE.Matrix4();
  private readonly q = new THREE.Quaternion();
  private readonly v = new THREE.Vector3();
  private readonly s = new THREE.Vector3();
  private readonly zone = [new THREE.Color(), new THREE.Color(), new THREE.Color()];
  private readonly c = new THREE.Color();
  private readonly up = new THREE.Vector3(0, 1, 0);

  constructor(
    readonly capacity: number,
    private readonly hullDiameterM: number,
    private readonly drawing: Drawing = "merged",
  ) {
    this.meshes = PARTS.map((p) => {
      const mesh = this.mesh(p.geometry(hullDiameterM), p.material());
      mesh.renderOrder = p.renderOrder;
      mesh.name = p.name;
      if (p.zone !== null) mesh.setColorAt(0, this.c.set(0));
      return mesh;
    });
    this.alarms = this.mesh(
      new THREE.RingGeometry(hullDiameterM * 0.9, hullDiameterM * 1.15, 32).rotateX(-Math.PI / 2).translate(0, 0.04, 0),
      basic(0xff2a2a, { depthTest: false, depthWrite: false, side: THREE.DoubleSide }),
    );
    this.alarms.renderOrder = ON_WATER_ORDER; // on the water, like the glows (see onWaterMaterial)
    this.impostors = new Impostors(capacity, hullDiameterM, drawing);
    this.group.add(this.impostors.mesh);
  }

  private mesh(geo: THREE.BufferGeometry, mat: THREE.Material): Copies {
    const m = this.drawing === "merged" ? new MergedMesh(geo, mat, this.capacity) : instancedCopies(geo, mat, this.capacity);
    this.group.add(m);
    return m;
  }

  update(frame: FleetFrame, flagged: ReadonlySet<number>, hullPx: HullPx = () => Infinity): void {
    const n = Math.min(frame.n, this.capacity);
    const counts = PARTS.map(() => 0);
    let alarmCount = 0;
    let distant = 0;
    for (let j = 0; j < n; j++) {
      const x = frame.motion[j * 4] as number;
      const z = -(frame.motion[j * 4 + 1] as number);
      const jetM = Math.min(JET_MAX_M, Math.max(0, frame.motion[j * 4 + 3] as number));
      const px = hullPx(x, z);
      const isFar = px < IMPOSTOR_BELOW_PX;
      this.q.setFromAxisAngle(this.up, frame.motion[j * 4 + 2] as number);
      const at = { x, z, q: this.q, jetM, scale: screenScale(px, this.hullDiameterM) };
      for (let zone = 0; zone < ZONES; zone++) {
        const o = j * 9 + zone * 3;
        (this.zone[zone] as THREE.Color).setRGB((frame.rgb[o] as number) / 255, (frame.rgb[o + 1] as number) / 255, (frame.rgb[o + 2] as number) / 255);
      }
      if (isFar) {
        placePart(this.m, "hull", at, this.v, this.s);
        for (let zone = 0; zone < ZONES; zone++) this.impostors.set(distant, this.m, zone, this.zone[zone] as THREE.Color);
        distant++;
      }
      PARTS.forEach((p, k) => {
        if (isFar && !p.always) return;
        const mesh = this.meshes[k] as Copies;
        const i = counts[k] as number;
        mesh.setMatrixAt(i, placePart(this.m, p.placement, at, this.v, this.s));
        if (p.zone !== null) mesh.setColorAt(i, this.c.copy(this.zone[p.zone] as THREE.Color).lerp(WHITE, p.whiten));
        counts[k] = i + 1;
      });
      if (flagged.has(j)) {
        placePart(this.m, "water", at, this.v, this.s);
        this.alarms.setMatrixAt(alarmCount++, this.m);
      }
    }
    this.meshes.forEach((mesh, k) => finishCopies(mesh, counts[k] as number));
    this.impostors.finish(distant);
    finishCopies(this.alarms, alarmCount);
  }

  /** How many vessels are drawn in full and as impostors (for tests and the benchmark). */
  get counts(): { near: number; far: number } {
    return { near: (this.meshes[0] as Copies).count, far: this.impostors.mesh.count };
  }

  dispose(): void {
    this.group.traverse((o) => {
      if (o instanceof THREE.Mesh) {
        o.geometry.dispose();
        (o.material as THREE.Material).dispose();
      }
    });
  }
}

const WHITE = new THREE.Color(1, 1, 1);

/** Where the live fleet actually is: small amber pucks, a line to where each should be. */
export class ActualFleet {
  readonly group = new THREE.Group();
  private readonly pucks: MergedMesh;
  private readonly lines: THREE.LineSegments;
  private readonly pos: Float32Array;
  private readonly m = new THREE.Matrix4();

  constructor(readonly capacity: number, hullDiameterM: number) {
    this.pucks = new MergedMesh(
      new THREE.CylinderGeometry(hullDiameterM * 0.35, hullDiameterM * 0.35, 0.5, 16).translate(0, 0.35, 0),
      new THREE.MeshBasicMaterial({ color: 0xffb02e, toneMapped: false }),
      capacity,
    );
    this.pos = new Float32Array(capacity * 6);
    const geo = new THREE.BufferGeometry();
    geo.setAttribute("position", new THREE.BufferAttribute(this.pos, 3).setUsage(THREE.DynamicDrawUsage));
    this.lines = new THREE.LineSegments(geo, new THREE.LineBasicMaterial({ color: 0xffb02e }));
    this.lines.frustumCulled = false;
    this.group.add(this.pucks, this.lines);
  }

  /** `actual` and `expected` as east, north pairs [m; local ENU]; NaN expected draws no line. */
  update(actual: Float32Array, expected: Float32Array, n: number): void {
    const k = Math.min(n, this.capacity);
    for (let j = 0; j < k; j++) {
      const x = actual[j * 2] as number;
      const z = -(actual[j * 2 + 1] as number);
      this.m.makeTranslation(x, 0, z);
      this.pucks.setMatrixAt(j, this.m);
      const ex = expected[j * 2] as number;
      const ez = -(expected[j * 2 + 1] as number);
      const ok = Number.isFinite(ex);
      this.pos.set([x, 0.6, z, ok ? ex : x, 0.6, ok ? ez : z], j * 6);
    }
    this.pucks.finish(k);
    const attr = this.lines.geometry.getAttribute("position") as THREE.BufferAttribute;
    attr.needsUpdate = true;
    this.lines.geometry.setDrawRange(0, k * 2);
  }
}
