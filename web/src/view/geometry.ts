/** The parts of one vessel, shared by the instanced layer and the benchmark's naive one so both draw the
 *  same triangles. Segment counts are what a hull a few pixels to a few hundred pixels wide needs: the rings
 *  dominate the triangle count, and under software GL triangles, not pixels, bound the frame. */

import * as THREE from "three";

/** Ring placement per zone, for a 1 m hull [m]: internal on the deck, waterline at the rim, submersible just
 *  under water. */
export const RING = [
  { y: 0.3, radius: 0.18, tube: 0.035 },
  { y: 0.1, radius: 0.52, tube: 0.04 },
  { y: -0.05, radius: 0.6, tube: 0.05 },
] as const;

const RING_TUBE_SEGMENTS = 4;
const RING_SEGMENTS = 24;
const ROUND_SEGMENTS = 16;

export function hullGeometry(hullDiameterM: number): THREE.BufferGeometry {
  const r = hullDiameterM / 2;
  return new THREE.CylinderGeometry(r, r * 0.85, 0.22, ROUND_SEGMENTS);
}

export function bowGeometry(hullDiameterM: number): THREE.BufferGeometry {
  const r = hullDiameterM / 2;
  return new THREE.BoxGeometry(r * 0.5, 0.05, r * 0.2).translate(r * 0.6, 0.13, 0);
}

/** Zone `zone`'s light ring, in the hull's frame. */
export function ringGeometry(zone: number, hullDiameterM: number): THREE.BufferGeometry {
  const z = RING[zone] ?? RING[0];
  const k = hullDiameterM;
  return new THREE.TorusGeometry(z.radius * k, z.tube * Math.max(k, 0.6), RING_TUBE_SEGMENTS, RING_SEGMENTS)
    .rotateX(Math.PI / 2)
    .translate(0, z.y, 0);
}

/** The waterline zone's light spilling on the water. */
export function glowGeometry(hullDiameterM: number): THREE.BufferGeometry {
  return new THREE.CircleGeometry(hullDiameterM * 1.6, RING_SEGMENTS).rotateX(-Math.PI / 2).translate(0, 0.02, 0);
}

/** A 1 m jet column, scaled in y to its height. */
export function jetGeometry(): THREE.BufferGeometry {
  return new THREE.CylinderGeometry(0.05, 0.09, 1, 8, 1, true).translate(0, 0.5, 0);
}

export function glowMaterial(): THREE.MeshBasicMaterial {
  return new THREE.MeshBasicMaterial({ color: 0xffffff, toneMapped: false, transparent: true, opacity: 0.35, blending: THREE.AdditiveBlending, depthWrite: false });
}

export function jetMaterial(): THREE.MeshBasicMaterial {
  return new THREE.MeshBasicMaterial({ color: 0xffffff, toneMapped: false, transparent: true, opacity: 0.65, blending: THREE.AdditiveBlending, depthWrite: false });
}

export function hullMaterial(): THREE.MeshStandardMaterial {
  return new THREE.MeshStandardMaterial({ color: 0xdfe6ee, roughness: 0.5 });
}
