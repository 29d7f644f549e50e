import { describe, expect, it } from "vitest";
import { emptyFrame } from "../src/preview/buffer";
import { InstancedFleet } from "../src/view/layers";

function frame(xs: number[]): ReturnType<typeof emptyFrame> {
  const f = emptyFrame();
  f.n = xs.length;
  f.motion = new Float32Array(xs.flatMap((x) => [x, 0, 0, 2]));
  f.rgb = new Uint8Array(xs.length * 9).fill(128);
  return f;
}

describe("instanced fleet", () => {
  it("draws far vessels as impostors and near ones in full, every vessel once", () => {
    const fleet = new InstancedFleet(8, 1.0);
    fleet.update(frame([-30, -20, -10, 10, 20]), new Set(), (x) => x > 0);
    expect(fleet.counts).toEqual({ near: 3, far: 2 });
    fleet.update(frame([-30, -20, -10, 10, 20]), new Set());
    expect(fleet.counts).toEqual({ near: 5, far: 0 });
  });

  it("never draws more vessels than it has room for", () => {
    const fleet = new InstancedFleet(2, 0.5);
    fleet.update(frame([1, 2, 3, 4]), new Set(), () => true);
    expect(fleet.counts).toEqual({ near: 0, far: 2 });
  });
});
