/** The straightforward fleet: one Mesh per hull, ring and jet (five draw calls a vessel). Only the viewport
 *  benchmark uses it (`?layer=naive`), as the reference the instanced layer is measured against. */

import * as THREE from "three";
import type { FleetFrame } from "../preview/buffer";
import type { FleetLayer } from "./layers";

/** Light zone per coloured part: the three rings, then the glow (lit by the waterline zone). */
const ZONE_OF_PART = [0, 1, 2, 1];

export class NaiveFleet implements FleetLayer {
  readonly group = new THREE.Group();
  private readonly parts: { hull: THREE.Mesh; rings: THREE.Mesh[]; jet: THREE.Mesh }[] = [];

  constructor(capacity: number, hullDiameterM: number) {
    const r = hullDiameterM / 2;
    for (let j = 0; j < capacity; j++) {
      const hull = new THREE.Mesh(new THREE.CylinderGeometry(r, r * 0.85, 0.22, 24), new THREE.MeshStandardMaterial({ color: 0xdfe6ee }));
      const rings: THREE.Mesh[] = [0.18, 0.52, 0.6].map((rad, k) => {
        const m = new THREE.Mesh(new THREE.TorusGeometry(rad * hullDiameterM, 0.04, 8, 32), new THREE.MeshBasicMaterial());
        m.rotation.x = Math.PI / 2;
        m.position.y = [0.3, 0.1, -0.05][k] as number;
        hull.add(m);
        return m;
      });
      const jet = new THREE.Mesh(
        new THREE.CylinderGeometry(0.05, 0.09, 1, 10, 1, true),
        new THREE.MeshBasicMaterial({ transparent: true, opacity: 0.65, blending: THREE.AdditiveBlending }),
      );
      // The same glow on the water as the instanced layer, so both fill the same pixels.
      const glow = new THREE.Mesh(
        new THREE.CircleGeometry(hullDiameterM * 1.6, 32).rotateX(-Math.PI / 2),
        new THREE.MeshBasicMaterial({ transparent: true, opacity: 0.35, blending: THREE.AdditiveBlending, depthWrite: false }),
      );
      glow.position.y = -0.03;
      hull.add(glow);
      rings.push(glow);
      this.group.add(hull, jet);
      this.parts.push({ hull, rings, jet });
    }
  }

  update(frame: FleetFrame): void {
    this.parts.forEach((p, j) => {
      const on = j < frame.n;
      p.hull.visible = on;
      p.jet.visible = on;
      if (!on) return;
      const x = frame.motion[j * 4] as number;
      const z = -(frame.motion[j * 4 + 1] as number);
      p.hull.position.set(x, 0.05, z);
      p.hull.rotation.y = frame.motion[j * 4 + 2] as number;
      p.rings.forEach((ring, k) => {
        const o = j * 9 + (ZONE_OF_PART[k] as number) * 3;
        (ring.material as THREE.MeshBasicMaterial).color.setRGB((frame.rgb[o] as number) / 255, (frame.rgb[o + 1] as number) / 255, (frame.rgb[o + 2] as number) / 255);
      });
      const h = Math.max(1e-3, frame.motion[j * 4 + 3] as number);
      p.jet.scale.y = h;
      p.jet.position.set(x, 0.2 + h / 2, z);
    });
  }

  dispose(): void {
    this.group.clear();
  }
}
