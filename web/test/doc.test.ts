import { describe, expect, it } from "vitest";
import {
  clipsOf,
  copyClips,
  createClipAt,
  deleteClips,
  duplicateClips,
  moveClips,
  pasteClips,
  resizeClip,
  type Project,
} from "../src/model/doc";

const base: Project = {
  id: "00000000-0000-4000-8000-000000000000",
  name: "t",
  duration_s: 60,
  fleet: { vessel_count: 4 },
};
let n = 0;
const nextId = (): string => `00000000-0000-4000-8000-${String(++n).padStart(12, "0")}`;

describe("clip edits", () => {
  it("a new clip fits inside the show", () => {
    const { doc, clip } = createClipAt(base, "motion", 55, nextId());
    expect(clip.start_s).toBe(55);
    expect(clip.duration_s).toBe(5);
    expect(clipsOf(doc, "motion")).toHaveLength(1);
    expect(clipsOf(base, "motion")).toHaveLength(0); // the input is untouched
  });

  it("a group move stops at the ends together", () => {
    let { doc, clip: a } = createClipAt(base, "motion", 10, nextId());
    const r = createClipAt(doc, "light", 40, nextId());
    doc = r.doc;
    const moved = moveClips(doc, new Set([a.id, r.clip.id]), 100);
    expect(clipsOf(moved, "light")[0]?.start_s).toBe(52);
    expect(clipsOf(moved, "motion")[0]?.start_s).toBe(22); // kept 30 s apart
  });

  it("resize keeps a minimum length and the show's bounds", () => {
    const { doc, clip } = createClipAt(base, "jet", 10, nextId());
    expect(clipsOf(resizeClip(doc, clip.id, "end", 5), "jet")[0]?.duration_s).toBeCloseTo(0.1);
    expect(clipsOf(resizeClip(doc, clip.id, "end", 99), "jet")[0]?.duration_s).toBe(50);
    const left = clipsOf(resizeClip(doc, clip.id, "start", 4), "jet")[0];
    expect([left?.start_s, left?.duration_s]).toEqual([4, 14]);
  });

  it("copy, paste, duplicate and delete", () => {
    const { doc, clip } = createClipAt(base, "light", 0, nextId());
    const board = copyClips(doc, new Set([clip.id]));
    const pasted = pasteClips(doc, board, 20, nextId);
    expect(pasted.ids).toHaveLength(1);
    expect(clipsOf(pasted.doc, "light").map((c) => c.start_s)).toEqual([0, 20]);
    const dup = duplicateClips(pasted.doc, new Set(pasted.ids), nextId);
    expect(clipsOf(dup.doc, "light").map((c) => c.start_s)).toEqual([0, 20, 28]);
    const over = pasteClips(doc, board, 2, nextId);
    expect(clipsOf(over.doc, "light")[1]?.layer).toBe(1); // overlapping paste layers on top
    expect(clipsOf(deleteClips(dup.doc, new Set(dup.ids)), "light")).toHaveLength(2);
  });
});
