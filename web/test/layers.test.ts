import * as THREE from "three";
import { describe, expect, it } from "vitest";
import { emptyFrame } from "../src/preview/buffer";
import { MIN_HULL_PX, MIN_JET_PX, JET_DIAMETER_M, PARTS, screenScale } from "../src/view/geometry";
import { IMPOSTOR_BELOW_PX } from "../src/view/impostor";
import type { Drawing } from "../src/view/merged";
import { PartsFleet } from "../src/view/layers";
import { MergedMesh } from "../src/view/merged";

function frame(xs: number[], jetM = 2): ReturnType<typeof emptyFrame> {
  const f = emptyFrame();
  f.n = xs.length;
  f.motion = new Float32Array(xs.flatMap((x) => [x, 0, 0, jetM]));
  f.rgb = new Uint8Array(xs.length * 9).fill(128);
  return f;
}

type Part = THREE.InstancedMesh | MergedMesh;

function mesh(fleet: PartsFleet, name: string): Part {
  const m = fleet.group.getObjectByName(name);
  if (!(m instanceof THREE.InstancedMesh || m instanceof MergedMesh)) throw new Error(`no part ${name}`);
  return m;
}

function scaleOf(m: Part, i: number): THREE.Vector3 {
  const mat = new THREE.Matrix4();
  m.getMatrixAt(i, mat);
  const s = new THREE.Vector3();
  mat.decompose(new THREE.Vector3(), new THREE.Quaternion(), s);
  return s;
}

describe.each<Drawing>(["merged", "instanced"])("the fleet, %s", (drawing) => {
  it("draws far vessels as impostors and near ones in full, every vessel once", () => {
    const fleet = new PartsFleet(8, 1.0, drawing);
    fleet.update(frame([-30, -20, -10, 10, 20]), new Set(), (x: number) => (x > 0 ? IMPOSTOR_BELOW_PX - 1 : 40));
    expect(fleet.counts).toEqual({ near: 3, far: 2 });
    for (const name of ["glow-submersible", "jet", "jet-halo", "jet-reflection"]) expect(mesh(fleet, name).count).toBe(5);
    fleet.update(frame([-30, -20, -10, 10, 20]), new Set());
    expect(fleet.counts).toEqual({ near: 5, far: 0 });
  });

  it("never draws more vessels than it has room for", () => {
    const fleet = new PartsFleet(2, 0.5, drawing);
    fleet.update(frame([1, 2, 3, 4]), new Set(), () => 1);
    expect(fleet.counts).toEqual({ near: 0, far: 2 });
  });

  it("keeps a far vessel at least the minimum size on screen, and a near one at true scale", () => {
    const fleet = new PartsFleet(2, 0.5, drawing);
    fleet.update(frame([0, 5]), new Set(), (x: number) => (x === 0 ? 3 : 60));
    const far = scaleOf(mesh(fleet, "glow-submersible"), 0);
    // 3 px wide at true scale: the hull is enlarged to the minimum, its glow by the square root of that
    expect(far.x).toBeCloseTo(Math.sqrt(MIN_HULL_PX / 3), 5);
    expect(scaleOf(mesh(fleet, "glow-submersible"), 1).x).toBe(1);
    expect(scaleOf(mesh(fleet, "hull"), 0).x).toBe(1); // the near one, in full
  });

  it("draws each jet at its height, mirrored in the water, never thinner than the minimum", () => {
    const fleet = new PartsFleet(1, 0.5, drawing);
    fleet.update(frame([0], 4.5), new Set(), () => 20);
    const jet = scaleOf(mesh(fleet, "jet"), 0);
    const reflection = scaleOf(mesh(fleet, "jet-reflection"), 0);
    expect(jet.y).toBeCloseTo(4.5, 5);
    expect(Math.abs(reflection.y)).toBeCloseTo(4.5, 5);
    const jetPx = (20 / 0.5) * JET_DIAMETER_M * jet.x;
    expect(jetPx).toBeGreaterThanOrEqual(MIN_JET_PX - 1e-9);
  });
});

describe.each<Drawing>(["merged", "instanced"])("jets, %s", (drawing) => {
  it("are not drawn at all while off (no flat disc where the column would be)", () => {
    const fleet = new PartsFleet(1, 0.5, drawing);
    fleet.update(frame([0], 0), new Set(), () => 20);
    const m = new THREE.Matrix4();
    for (const name of ["jet", "jet-halo", "jet-reflection"]) {
      mesh(fleet, name).getMatrixAt(0, m);
      expect(m.elements.slice(0, 12).every((e) => e === 0)).toBe(true); // a zero-size instance
    }
  });
});

describe("screen scale", () => {
  it("is 1 when the hull is large enough and grows as it shrinks", () => {
    expect(screenScale(100, 0.5)).toEqual({ hull: 1, jet: 1, glow: 1 });
    expect(screenScale(MIN_HULL_PX / 2, 0.5).hull).toBeCloseTo(2, 9);
    expect(screenScale(MIN_HULL_PX / 4, 0.5).hull * (MIN_HULL_PX / 4)).toBeCloseTo(MIN_HULL_PX, 9);
    expect(screenScale(MIN_HULL_PX / 4, 0.5).glow).toBeCloseTo(2, 9); // the light grows by the root
  });
});

describe("parts", () => {
  it("colour each light ring from its own zone, and light on the water draws right after the water", () => {
    expect(PARTS.filter((p) => p.name.startsWith("ring")).map((p) => p.zone)).toEqual([0, 1, 2]);
    for (const p of PARTS.filter((p) => p.placement === "reflection" || p.placement === "water")) expect(p.renderOrder).toBeLessThan(0);
  });
});

describe("merged copies", () => {
  const place = new THREE.Matrix4().compose(
    new THREE.Vector3(5, 1, -2),
    new THREE.Quaternion().setFromAxisAngle(new THREE.Vector3(0, 1, 0), 0.7),
    new THREE.Vector3(2, 2, 2),
  );

  it("place each copy's vertices and normals by its matrix, and draw only the copies written", () => {
    const tpl = new THREE.BoxGeometry(1, 2, 3);
    const m = new MergedMesh(tpl, new THREE.MeshBasicMaterial(), 4);
    m.setMatrixAt(1, place);
    m.finish(2);
    const n = tpl.getAttribute("position").count;
    const rot = new THREE.Matrix3().getNormalMatrix(place);
    for (let v = 0; v < n; v++) {
      const want = new THREE.Vector3().fromBufferAttribute(tpl.getAttribute("position"), v).applyMatrix4(place);
      const got = new THREE.Vector3().fromBufferAttribute(m.geometry.getAttribute("position"), n + v);
      expect(got.distanceTo(want)).toBeLessThan(1e-5);
      const wantN = new THREE.Vector3().fromBufferAttribute(tpl.getAttribute("normal"), v).applyMatrix3(rot).normalize();
      const gotN = new THREE.Vector3().fromBufferAttribute(m.geometry.getAttribute("normal"), n + v);
      expect(gotN.distanceTo(wantN)).toBeLessThan(1e-5);
    }
    expect(m.geometry.drawRange.count).toBe(2 * (tpl.index as THREE.BufferAttribute).count);
    expect(m.getMatrixAt(1, new THREE.Matrix4()).equals(place)).toBe(true);
    const index = m.geometry.index as THREE.BufferAttribute;
    expect(index.getX((tpl.index as THREE.BufferAttribute).count)).toBe((tpl.index as THREE.BufferAttribute).getX(0) + n);
  });

  it("colour a copy by its colour times the template's, keeping the template's alpha", () => {
    const tpl = new THREE.PlaneGeometry(1, 1);
    tpl.setAttribute("color", new THREE.BufferAttribute(new Float32Array([1, 1, 1, 1, 0.5, 0.5, 0.5, 0, 1, 1, 1, 1, 1, 1, 1, 0.25]), 4));
    const m = new MergedMesh(tpl, new THREE.MeshBasicMaterial(), 2);
    m.setColorAt(1, new THREE.Color(0.2, 0.4, 0.6));
    const c = m.geometry.getAttribute("color") as THREE.BufferAttribute;
    expect([c.getX(5), c.getY(5), c.getZ(5), c.getW(5)].map((x) => Number(x.toFixed(4)))).toEqual([0.1, 0.2, 0.3, 0]);
    expect(c.getW(7)).toBeCloseTo(0.25, 6);
    expect(c.getX(0)).toBe(1); // copy 0 untouched: white
  });

  it("upload a copy's colour only when it changed, or when more copies are drawn than were uploaded", () => {
    const m = new MergedMesh(new THREE.PlaneGeometry(1, 1), new THREE.MeshBasicMaterial(), 4);
    const color = m.geometry.getAttribute("color") as THREE.BufferAttribute;
    const position = m.geometry.getAttribute("position") as THREE.BufferAttribute;
    const red = new THREE.Color(1, 0, 0);
    const frame = (count: number, c: THREE.Color): void => {
      for (let i = 0; i < count; i++) {
        m.setMatrixAt(i, place);
        m.setColorAt(i, c);
      }
      m.finish(count);
    };
    frame(2, red);
    const [colors, positions] = [color.version, position.version];
    frame(2, new THREE.Color(1, 0, 0)); // the same colours again: the copies moved, the lights did not
    expect(color.version).toBe(colors);
    expect(position.version).toBe(positions + 1);
    m.setColorAt(2, new THREE.Color(1, 1, 1)); // a third copy, still the white it was made with
    m.finish(3); // no colour changed, but copy 2's was never uploaded
    expect(color.version).toBe(colors + 1);
    m.finish(2);
    m.finish(3); // uploaded since, and unchanged
    expect(color.version).toBe(colors + 1);
    frame(3, new THREE.Color(0, 0, 1));
    expect(color.version).toBe(colors + 2);
    expect(color.getZ(0)).toBe(1);
  });

  it("ignore copies past their capacity", () => {
    const m = new MergedMesh(new THREE.PlaneGeometry(1, 1), new THREE.MeshBasicMaterial(), 1);
    m.setMatrixAt(3, place);
    m.setColorAt(3, new THREE.Color(1, 0, 0));
    m.finish(5);
    expect(m.count).toBe(1);
  });
});
