/** A far vessel as one flat quad: hull, bow mark and the three light rings painted by the fragment shader
 *  from the ring radii. A hull a dozen pixels wide shows the same thing as ~650 triangles of tori and
 *  cylinder. */

import * as THREE from "three";
import { RING } from "./geometry";
import { type Copies, type Drawing, finishCopies, instancedCopies, MergedMesh } from "./merged";

/** Below this hull diameter on screen a vessel is drawn as an impostor [px]. */
export const IMPOSTOR_BELOW_PX = 14;
/** Outermost painted radius, in 1 m-hull units: the submersible ring's outer edge. */
const OUTER = (RING[2]?.radius ?? 0.6) + (RING[2]?.tube ?? 0.05) + 0.01;

/** Instanced: the quad's own vertices and the instance's matrix. Merged: the vertices already placed in the
 *  world, with the quad's own coordinates beside them (`local`). */
const vertex = (merged: boolean): string => /* glsl */ `
attribute vec3 zone0;
attribute vec3 zone1;
attribute vec3 zone2;
${merged ? "attribute vec3 local;" : ""}
uniform float hullM;
varying vec2 vP;
varying vec3 vZ0;
varying vec3 vZ1;
varying vec3 vZ2;
void main() {
  vP = ${merged ? "local" : "position"}.xz / hullM;
  vZ0 = zone0;
  vZ1 = zone1;
  vZ2 = zone2;
  gl_Position = projectionMatrix * modelViewMatrix * ${merged ? "" : "instanceMatrix *"} vec4(position, 1.0);
}`;

const FRAGMENT = /* glsl */ `
uniform vec3 hullColor;
uniform vec3 bowColor;
varying vec2 vP;
varying vec3 vZ0;
varying vec3 vZ1;
varying vec3 vZ2;
void main() {
  float r = length(vP);
  if (r > ${OUTER.toFixed(3)}) discard;
  vec3 c = hullColor;
  if (r > ${((RING[1]?.radius ?? 0.52) + (RING[1]?.tube ?? 0.04) + 0.005).toFixed(3)}) c = vZ2;
  else if (r > ${((RING[1]?.radius ?? 0.52) - (RING[1]?.tube ?? 0.04) - 0.005).toFixed(3)}) c = vZ1;
  else if (abs(r - ${(RING[0]?.radius ?? 0.18).toFixed(3)}) < ${((RING[0]?.tube ?? 0.035) + 0.015).toFixed(3)}) c = vZ0;
  else if (vP.x > 0.22 && vP.x < 0.42 && abs(vP.y) < 0.06) c = bowColor;
  gl_FragColor = vec4(c, 1.0);
  #include <colorspace_fragment>
}`;

export class Impostors {
  readonly mesh: Copies;
  private readonly zones: THREE.InstancedBufferAttribute[] = [];

  constructor(capacity: number, hullDiameterM: number, drawing: Drawing = "merged") {
    const size = 2 * OUTER * hullDiameterM;
    const geo = new THREE.PlaneGeometry(size, size).rotateX(-Math.PI / 2).translate(0, 0.12, 0);
    const merged = drawing === "merged";
    const mat = new THREE.ShaderMaterial({
      vertexShader: vertex(merged),
      fragmentShader: FRAGMENT,
      uniforms: {
        hullM: { value: hullDiameterM },
        hullColor: { value: new THREE.Color(0xdfe6ee).multiplyScalar(0.8) },
        bowColor: { value: new THREE.Color(0x222a33) },
      },
    });
    if (merged) {
      this.mesh = new MergedMesh(geo, mat, capacity, { local: true, perCopy: { zone0: 3, zone1: 3, zone2: 3 } });
      return;
    }
    this.zones = [0, 1, 2].map((z) => {
      const attr = new THREE.InstancedBufferAttribute(new Float32Array(capacity * 3), 3).setUsage(THREE.DynamicDrawUsage);
      geo.setAttribute(`zone${z}`, attr);
      return attr;
    });
    this.mesh = instancedCopies(geo, mat, capacity);
  }

  /** Vessel `i`: its hull's matrix and its zones' colours (linear, like the ring materials'). */
  set(i: number, matrix: THREE.Matrix4, zone: number, color: THREE.Color): void {
    if (zone === 0) this.mesh.setMatrixAt(i, matrix);
    if (this.mesh instanceof MergedMesh) this.mesh.setCopyAttribute(`zone${zone}`, i, [color.r, color.g, color.b]);
    else (this.zones[zone] as THREE.InstancedBufferAttribute).setXYZ(i, color.r, color.g, color.b);
  }

  finish(count: number): void {
    finishCopies(this.mesh, count);
    for (const z of this.zones) z.needsUpdate = true;
  }
}
