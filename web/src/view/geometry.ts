/** The parts of one vessel, shared by the merged drawing and the benchmark's instanced one so both draw the
 *  same triangles. Segment counts are what a hull a few pixels to a few hundred pixels wide needs: the rings
 *  dominate the triangle count, and under software GL triangles, not pixels, bound the frame. */

import * as THREE from "three";

/** Ring placement per zone, for a 1 m hull [m]: internal on the deck, waterline at the rim, submersible at
 *  the water's surface just outside the hull. The radii are spread so that the three bands read apart from
 *  above and at an angle, even when a hull is a dozen pixels wide. */
export const RING = [
  { y: 0.26, radius: 0.2, tube: 0.055 },
  { y: 0.1, radius: 0.5, tube: 0.05 },
  { y: 0.0, radius: 0.7, tube: 0.06 },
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

/** A zone's light spilling on the water: a disc `radiusHulls` hull diameters out, opaque white at the
 *  centre and fading to nothing at the rim (per-vertex alpha, so no texture has to load). */
export function glowGeometry(hullDiameterM: number, radiusHulls: number, y = 0.02): THREE.BufferGeometry {
  const geo = new THREE.CircleGeometry(hullDiameterM * radiusHulls, GLOW_SEGMENTS).rotateX(-Math.PI / 2).translate(0, y, 0);
  const n = geo.getAttribute("position").count;
  const rgba = new Float32Array(n * 4).fill(1);
  for (let i = 1; i < n; i++) rgba[i * 4 + 3] = 0; // vertex 0 is the centre, the rest the rim
  geo.setAttribute("color", new THREE.BufferAttribute(rgba, 4));
  return geo;
}

const GLOW_SEGMENTS = 16;

/** The laminar jet's diameter as drawn at true scale [m]. */
export const JET_DIAMETER_M = 0.12;

/** A 1 m jet column, scaled in y to its height: the bright core. */
export function jetGeometry(): THREE.BufferGeometry {
  return new THREE.CylinderGeometry(JET_DIAMETER_M / 2, JET_DIAMETER_M * 0.7, 1, 8, 1, true).translate(0, 0.5, 0);
}

/** The light the jet's water carries, a wider and fainter sheath around the core. */
export function jetHaloGeometry(): THREE.BufferGeometry {
  return new THREE.CylinderGeometry(JET_DIAMETER_M * 1.1, JET_DIAMETER_M * 1.6, 1, 8, 1, true).translate(0, 0.5, 0);
}

/** Additive, unlit, no depth writes: light adds to what is behind it. No fog: fog mixes a fragment toward the
 *  fog colour, and added to what is behind it that brightens the distance instead of dimming the light. */
function lightMaterial(opacity: number): THREE.MeshBasicMaterial {
  const m = new THREE.MeshBasicMaterial({ color: 0xffffff, toneMapped: false, transparent: true, opacity, blending: THREE.AdditiveBlending, depthWrite: false, side: THREE.DoubleSide, fog: false });
  // three.js draws a transparent double-sided mesh twice (back faces, then front) so that blending comes out
  // in depth order; addition does not depend on order, so one pass draws the same picture.
  m.forceSinglePass = true;
  return m;
}

export function glowMaterial(opacity = 0.55): THREE.MeshBasicMaterial {
  return onWaterMaterial(opacity, true);
}

export function jetMaterial(): THREE.MeshBasicMaterial {
  return lightMaterial(0.8);
}

export function jetHaloMaterial(): THREE.MeshBasicMaterial {
  return lightMaterial(0.12);
}

/** Light on or in the water (a glow, a reflection): drawn right after the water and before the hulls, so it
 *  shows on the water but never over a boat. The depth test is off because these lie on or under the
 *  surface, where a software rasteriser's 16-bit depth buffer cannot tell them from the water at a few
 *  tens of metres (the glow simply vanished). */
export function onWaterMaterial(opacity: number, vertexColors = false): THREE.MeshBasicMaterial {
  const m = new THREE.MeshBasicMaterial({ color: 0xffffff, vertexColors, toneMapped: false, opacity, blending: THREE.AdditiveBlending, depthWrite: false, depthTest: false, side: THREE.DoubleSide, fog: false });
  m.transparent = false; // in the opaque pass, ordered by renderOrder after the water
  return m;
}

/** Render order: the water first, the light on it next, then everything else. */
export const WATER_ORDER = -2;
export const ON_WATER_ORDER = -1;

export function hullMaterial(): THREE.MeshStandardMaterial {
  return new THREE.MeshStandardMaterial({ color: 0xdfe6ee, roughness: 0.5 });
}

/** Where a part sits: on the hull (scaled with it), on the water (scaled flat, with the hull), as light on
 *  the water (scaled flat, see `screenScale`), along the jet (its height in y), or as the jet's reflection
 *  (the jet mirrored in the surface). */
export type Placement = "hull" | "water" | "glow" | "jet" | "reflection";

/** One part of a vessel as both fleet layers draw it. */
export interface Part {
  readonly name: string;
  geometry(hullDiameterM: number): THREE.BufferGeometry;
  material(): THREE.Material;
  readonly placement: Placement;
  /** The light zone that colours it, or null for a part with its own colour. */
  readonly zone: number | null;
  /** How far its colour is lifted toward white (water in a jet scatters light) [0–1]. */
  readonly whiten: number;
  /** Drawn for far vessels too (an impostor replaces only the hull-mounted parts). */
  readonly always: boolean;
  readonly renderOrder: number;
}

const unlit = (color: number): (() => THREE.Material) => () => new THREE.MeshBasicMaterial({ color, toneMapped: false });

function part(name: string, p: Partial<Part> & Pick<Part, "geometry" | "material" | "placement">): Part {
  return { name, zone: null, whiten: 0, always: p.placement !== "hull", renderOrder: 0, ...p };
}

/** Every part of a vessel, in draw order. */
export const PARTS: readonly Part[] = [
  part("hull", { geometry: hullGeometry, material: hullMaterial, placement: "hull" }),
  part("bow", { geometry: bowGeometry, material: unlit(0x222a33), placement: "hull" }),
  ...RING.map((_, zone) => part(`ring${zone}`, { geometry: (h) => ringGeometry(zone, h), material: unlit(0xffffff), placement: "hull", zone })),
  part("glow-submersible", { geometry: (h) => glowGeometry(h, 2.2, 0.015), material: () => glowMaterial(0.7), placement: "glow", zone: 2, renderOrder: ON_WATER_ORDER }),
  part("glow-waterline", { geometry: (h) => glowGeometry(h, 1.1, 0.03), material: () => glowMaterial(0.45), placement: "glow", zone: 1, renderOrder: ON_WATER_ORDER }),
  part("jet", { geometry: jetGeometry, material: jetMaterial, placement: "jet", zone: 0, whiten: 0.35 }),
  part("jet-halo", { geometry: jetHaloGeometry, material: jetHaloMaterial, placement: "jet", zone: 0, whiten: 0.2 }),
  part("jet-reflection", { geometry: jetGeometry, material: () => onWaterMaterial(0.22), placement: "reflection", zone: 0, whiten: 0.2, renderOrder: ON_WATER_ORDER }),
];

/** Below this height the jet is off and not drawn [m]. */
const JET_OFF_M = 0.02;
/** The jet's nozzle above the water [m]. */
export const NOZZLE_M = 0.2;
/** The smallest a hull is drawn across on screen, however far [px]. */
export const MIN_HULL_PX = 16;
/** The thinnest a jet is drawn across on screen [px]. */
export const MIN_JET_PX = 2.5;

/** How much a far vessel is enlarged so it stays readable: 1 at true scale, more when its hull would span
 *  fewer than MIN_HULL_PX; the jet is widened (never lengthened) to stay MIN_JET_PX wide. Its light on the
 *  water grows by the square root of the hull's enlargement: enough to show the colour around the enlarged
 *  hull, while in a dense far formation the glows still read as one per boat instead of one white sheet
 *  (and cost a quarter of the pixels at 4× enlargement). */
export function screenScale(hullPx: number, hullDiameterM: number): { hull: number; jet: number; glow: number } {
  const px = Math.max(hullPx, 1e-6);
  const jetPx = (px / hullDiameterM) * JET_DIAMETER_M;
  const hull = Math.max(1, MIN_HULL_PX / px);
  return { hull, jet: Math.max(1, MIN_JET_PX / jetPx), glow: Math.sqrt(hull) };
}

/** A part's instance transform at a vessel: position (x, z) [three.js world, m], heading, jet height [m]. */
export function placePart(
  out: THREE.Matrix4,
  placement: Placement,
  at: { x: number; z: number; q: THREE.Quaternion; jetM: number; scale: { hull: number; jet: number; glow: number } },
  v: THREE.Vector3,
  s: THREE.Vector3,
): THREE.Matrix4 {
  const { x, z, q, jetM, scale } = at;
  const jet = jetM;
  if ((placement === "jet" || placement === "reflection") && jet < JET_OFF_M) {
    return out.compose(v.set(x, 0, z), q, s.setScalar(0)); // no jet: nothing drawn, not a flat disc
  }
  switch (placement) {
    case "hull":
      return out.compose(v.set(x, 0.05, z), q, s.setScalar(scale.hull));
    case "water":
      return out.compose(v.set(x, 0, z), q, s.set(scale.hull, 1, scale.hull));
    case "glow":
      return out.compose(v.set(x, 0, z), q, s.set(scale.glow, 1, scale.glow));
    case "jet":
      return out.compose(v.set(x, NOZZLE_M, z), q, s.set(scale.jet, jet, scale.jet));
    case "reflection":
      return out.compose(v.set(x, -NOZZLE_M, z), q, s.set(scale.jet, -jet, scale.jet));
  }
}
