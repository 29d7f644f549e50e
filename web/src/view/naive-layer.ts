/** The straightforward fleet: one Mesh per hull, bow, ring, glow and jet (seven draw calls a vessel). Only
 *  the viewport benchmark uses it (`?layer=naive`), as the reference the instanced layer is measured against;
 *  it draws the same geometry, so the two differ only in how they reach the GPU. */

import * as THREE from "three";
import type { FleetFrame } from "../preview/buffer";
import { bowGeometry, glowGeometry, glowMaterial, hullGeometry, hullMaterial, jetGeometry, jetMaterial, RING, ringGeometry } from "./geometry";
import type { FleetLayer } from "./layers";

/** Light zone per coloured part: the three rings, then the glow (lit by the waterline zone). */
const ZONE_OF_PART = [0, 1, 2, 1];

export class NaiveFleet implements FleetLayer {
  readonly group = new THREE.Group();
  private readonly parts: { hull: THREE.Mesh; lit: THREE.Mesh[]; jet: THREE.Mesh }[] = [];

  constructor(capacity: number, hullDiameterM: number) {
    for (let j = 0; j < capacity; j++) {
      const hull = new THREE.Mesh(hullGeometry(hullDiameterM), hullMaterial());
      hull.add(new THREE.Mesh(bowGeometry(hullDiameterM), new THREE.MeshBasicMaterial({ color: 0x222a33 })));
      const lit = RING.map((_, zone) => new THREE.Mesh(ringGeometry(zone, hullDiameterM), new THREE.MeshBasicMaterial({ toneMapped: false })));
      lit.push(new THREE.Mesh(glowGeometry(hullDiameterM), glowMaterial()));
      hull.add(...lit);
      const jet = new THREE.Mesh(jetGeometry(), jetMaterial());
      this.group.add(hull, jet);
      this.parts.push({ hull, lit, jet });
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
      p.lit.forEach((part, k) => {
        const o = j * 9 + (ZONE_OF_PART[k] as number) * 3;
        (part.material as THREE.MeshBasicMaterial).color.setRGB((frame.rgb[o] as number) / 255, (frame.rgb[o + 1] as number) / 255, (frame.rgb[o + 2] as number) / 255);
      });
      p.jet.position.set(x, 0.2, z);
      p.jet.rotation.y = p.hull.rotation.y;
      p.jet.scale.y = Math.max(1e-3, frame.motion[j * 4 + 3] as number);
    });
  }

  dispose(): void {
    this.group.traverse((o) => {
      if (o instanceof THREE.Mesh) {
        o.geometry.dispose();
        (o.material as THREE.Material).dispose();
      }
    });
    this.group.clear();
  }
}
