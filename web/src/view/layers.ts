/** The fleet in 3D: hulls, the three light rings, the glow on the water and the jets. One InstancedMesh per
 *  part, so 200 vessels are a handful of draw calls. ENU maps to three.js as east → +x, north → −z, up → +y. */

import * as THREE from "three";
import type { FleetFrame } from "../preview/buffer";
import { Impostors } from "./impostor";
import { bowGeometry, glowGeometry, glowMaterial, hullGeometry, hullMaterial, jetGeometry, jetMaterial, RING, ringGeometry } from "./geometry";

/** Whether the vessel at (x, z) [three.js world, m] is too small on screen for full geometry. */
export type FarTest = (x: number, z: number) => boolean;

export interface FleetLayer {
  readonly group: THREE.Group;
  update(frame: FleetFrame, flagged: ReadonlySet<number>, far?: FarTest): void;
  dispose(): void;
}

export const JET_MAX_M = 6;
const ZONES = 3;

function basic(color: number, extra: THREE.MeshBasicMaterialParameters = {}): THREE.MeshBasicMaterial {
  return new THREE.MeshBasicMaterial({ color, toneMapped: false, ...extra });
}

export class InstancedFleet implements FleetLayer {
  readonly group = new THREE.Group();
  private readonly hulls: THREE.InstancedMesh;
  private readonly bows: THREE.InstancedMesh;
  private readonly rings: THREE.InstancedMesh[];
  private readonly glow: THREE.InstancedMesh;
  private readonly jets: THREE.InstancedMesh;
  private readonly alarms: THREE.InstancedMesh;
  /** Far vessels: one quad each instead of hull, bow and rings. */
  private readonly impostors: Impostors;
  private readonly m = new THREE.Matrix4();
  private readonly q = new THREE.Quaternion();
  private readonly v = new THREE.Vector3();
  private readonly s = new THREE.Vector3();
  private readonly c = new THREE.Color();
  private readonly up = new THREE.Vector3(0, 1, 0);

  constructor(
    readonly capacity: number,
    hullDiameterM: number,
  ) {
    this.hulls = this.mesh(hullGeometry(hullDiameterM), hullMaterial());
    this.bows = this.mesh(bowGeometry(hullDiameterM), basic(0x222a33));
    this.rings = RING.map((_, zone) => this.mesh(ringGeometry(zone, hullDiameterM), basic(0xffffff)));
    this.glow = this.mesh(glowGeometry(hullDiameterM), glowMaterial());
    this.jets = this.mesh(jetGeometry(), jetMaterial());
    this.alarms = this.mesh(
      new THREE.RingGeometry(hullDiameterM * 0.9, hullDiameterM * 1.15, 32).rotateX(-Math.PI / 2).translate(0, 0.04, 0),
      basic(0xff2a2a, { transparent: true, opacity: 0.9, side: THREE.DoubleSide }),
    );
    this.impostors = new Impostors(capacity, hullDiameterM);
    this.group.add(this.impostors.mesh);
    for (const mesh of [...this.rings, this.glow, this.jets]) mesh.setColorAt(0, this.c.set(0));
  }

  private mesh(geo: THREE.BufferGeometry, mat: THREE.Material): THREE.InstancedMesh {
    const m = new THREE.InstancedMesh(geo, mat, this.capacity);
    m.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
    m.frustumCulled = false;
    m.count = 0;
    this.group.add(m);
    return m;
  }

  update(frame: FleetFrame, flagged: ReadonlySet<number>, far: FarTest = () => false): void {
    const n = Math.min(frame.n, this.capacity);
    let alarmCount = 0;
    let near = 0;
    let distant = 0;
    for (let j = 0; j < n; j++) {
      const x = frame.motion[j * 4] as number;
      const z = -(frame.motion[j * 4 + 1] as number);
      const heading = frame.motion[j * 4 + 2] as number;
      const jet = Math.min(JET_MAX_M, Math.max(0, frame.motion[j * 4 + 3] as number));
      const isFar = far(x, z);
      this.q.setFromAxisAngle(this.up, heading);
      this.m.compose(this.v.set(x, 0.05, z), this.q, this.s.set(1, 1, 1));
      if (!isFar) {
        this.hulls.setMatrixAt(near, this.m);
        this.bows.setMatrixAt(near, this.m);
        for (const ring of this.rings) ring.setMatrixAt(near, this.m);
      }
      this.glow.setMatrixAt(j, this.m);
      for (let zone = 0; zone < ZONES; zone++) {
        const o = j * 9 + zone * 3;
        this.c.setRGB((frame.rgb[o] as number) / 255, (frame.rgb[o + 1] as number) / 255, (frame.rgb[o + 2] as number) / 255);
        if (isFar) this.impostors.set(distant, this.m, zone, this.c);
        else (this.rings[zone] as THREE.InstancedMesh).setColorAt(near, this.c);
        if (zone === 1) this.glow.setColorAt(j, this.c);
        if (zone === 0) this.jets.setColorAt(j, this.c.lerp(WHITE, 0.35));
      }
      if (isFar) distant++;
      else near++;
      this.m.compose(this.v.set(x, 0.2, z), this.q, this.s.set(1, Math.max(jet, 1e-3), 1));
      this.jets.setMatrixAt(j, this.m);
      if (flagged.has(j)) {
        this.m.compose(this.v.set(x, 0, z), this.q, this.s.set(1, 1, 1));
        this.alarms.setMatrixAt(alarmCount++, this.m);
      }
    }
    for (const mesh of [this.hulls, this.bows, ...this.rings]) this.finish(mesh, near);
    for (const mesh of [this.glow, this.jets]) this.finish(mesh, n);
    this.impostors.finish(distant);
    this.alarms.count = alarmCount;
    this.alarms.instanceMatrix.needsUpdate = true;
  }

  /** How many vessels are drawn in full and as impostors (for tests and the benchmark). */
  get counts(): { near: number; far: number } {
    return { near: this.hulls.count, far: this.impostors.mesh.count };
  }

  private finish(mesh: THREE.InstancedMesh, count: number): void {
    mesh.count = count;
    mesh.instanceMatrix.needsUpdate = true;
    if (mesh.instanceColor) mesh.instanceColor.needsUpdate = true;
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
  private readonly pucks: THREE.InstancedMesh;
  private readonly lines: THREE.LineSegments;
  private readonly pos: Float32Array;
  private readonly m = new THREE.Matrix4();

  constructor(readonly capacity: number, hullDiameterM: number) {
    this.pucks = new THREE.InstancedMesh(
      new THREE.CylinderGeometry(hullDiameterM * 0.35, hullDiameterM * 0.35, 0.5, 16).translate(0, 0.35, 0),
      new THREE.MeshBasicMaterial({ color: 0xffb02e, toneMapped: false }),
      capacity,
    );
    this.pucks.frustumCulled = false;
    this.pucks.count = 0;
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
    this.pucks.count = k;
    this.pucks.instanceMatrix.needsUpdate = true;
    const attr = this.lines.geometry.getAttribute("position") as THREE.BufferAttribute;
    attr.needsUpdate = true;
    this.lines.geometry.setDrawRange(0, k * 2);
  }
}
