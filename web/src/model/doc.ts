/** The project document (types generated from the show store's OpenAPI) and the pure edits the timeline
 *  makes on it. Every edit returns a new document; the input is never mutated. */

import type { components } from "../api/gen/showstore";

type S = components["schemas"];
export type Project = S["Project"];
export type FleetConfig = S["FleetConfig"];
export type Point2 = S["Point2"];
export type Marker = S["Marker"];

export const TRACKS = ["motion", "transition", "jet", "light", "intensity"] as const;
export type TrackName = (typeof TRACKS)[number];

export interface TrackClip {
  motion: S["MotionClip"];
  transition: S["TransitionClip"];
  jet: S["JetClip"];
  light: S["LightClip"];
  intensity: S["IntensityClip"];
}
export type AnyClip = TrackClip[TrackName];

/** The smallest clip the timeline will make or resize to [s]. */
export const MIN_CLIP_S = 0.1;
/** A new clip's length unless it would run past the show [s]. */
export const DEFAULT_CLIP_S: Record<TrackName, number> = {
  motion: 16,
  transition: 8,
  jet: 8,
  light: 8,
  intensity: 8,
};

export function clipsOf(p: Project, track: TrackName): AnyClip[] {
  return (p.tracks?.[track] ?? []) as AnyClip[];
}

export function allClips(p: Project): { track: TrackName; clip: AnyClip }[] {
  return TRACKS.flatMap((track) => clipsOf(p, track).map((clip) => ({ track, clip })));
}

export function findClip(p: Project, id: string): { track: TrackName; clip: AnyClip } | null {
  return allClips(p).find((e) => e.clip.id === id) ?? null;
}

function withTrack(p: Project, track: TrackName, clips: AnyClip[]): Project {
  return { ...p, tracks: { ...(p.tracks ?? {}), [track]: clips } };
}

function mapClips(p: Project, ids: ReadonlySet<string>, f: (c: AnyClip) => AnyClip): Project {
  let out = p;
  for (const track of TRACKS) {
    const clips = clipsOf(p, track);
    if (clips.some((c) => ids.has(c.id))) out = withTrack(out, track, clips.map((c) => (ids.has(c.id) ? f(c) : c)));
  }
  return out;
}

const round = (t: number): number => Math.round(t * 1e4) / 1e4;

/** A clip of the track's type at `startS`, its parameters left to the schema defaults. */
export function newClip(track: TrackName, startS: number, durationS: number, id: string): AnyClip {
  return { id, type: track, start_s: round(startS), duration_s: round(durationS), params: {} } as AnyClip;
}

export function addClip(p: Project, track: TrackName, clip: AnyClip): Project {
  return withTrack(p, track, [...clipsOf(p, track), clip]);
}

/** A clip starting at `startS`, as long as the default but never past the show's end. */
export function createClipAt(p: Project, track: TrackName, startS: number, id: string): { doc: Project; clip: AnyClip } {
  const start = Math.min(Math.max(0, startS), Math.max(0, p.duration_s - MIN_CLIP_S));
  const duration = Math.max(MIN_CLIP_S, Math.min(DEFAULT_CLIP_S[track], p.duration_s - start));
  const clip = newClip(track, start, duration, id);
  return { doc: addClip(p, track, clip), clip };
}

/** Shift clips by `dtS`; the group stops at the show's ends together, so relative timing is kept. */
export function moveClips(p: Project, ids: ReadonlySet<string>, dtS: number): Project {
  const moving = allClips(p).filter((e) => ids.has(e.clip.id));
  if (!moving.length) return p;
  const minStart = Math.min(...moving.map((e) => e.clip.start_s));
  const maxEnd = Math.max(...moving.map((e) => e.clip.start_s + e.clip.duration_s));
  const dt = Math.min(Math.max(dtS, -minStart), p.duration_s - maxEnd);
  return mapClips(p, ids, (c) => ({ ...c, start_s: round(c.start_s + dt) }));
}

/** Move one edge of a clip to `tS`, keeping at least MIN_CLIP_S and staying inside the show. */
export function resizeClip(p: Project, id: string, edge: "start" | "end", tS: number): Project {
  return mapClips(p, new Set([id]), (c) => {
    const end = c.start_s + c.duration_s;
    if (edge === "end") {
      const e = Math.min(Math.max(tS, c.start_s + MIN_CLIP_S), p.duration_s);
      return { ...c, duration_s: round(e - c.start_s) };
    }
    const s = Math.max(0, Math.min(tS, end - MIN_CLIP_S));
    return { ...c, start_s: round(s), duration_s: round(end - s) };
  });
}

export function deleteClips(p: Project, ids: ReadonlySet<string>): Project {
  let out = p;
  for (const track of TRACKS) {
    const clips = clipsOf(p, track);
    if (clips.some((c) => ids.has(c.id))) out = withTrack(out, track, clips.filter((c) => !ids.has(c.id)));
  }
  return out;
}

export function updateClip(p: Project, id: string, patch: Partial<Pick<AnyClip, "params" | "label" | "muted" | "layer">>): Project {
  return mapClips(p, new Set([id]), (c) => ({ ...c, ...patch }) as AnyClip);
}

export interface Clipboard {
  readonly items: readonly { track: TrackName; clip: AnyClip }[];
}

export function copyClips(p: Project, ids: ReadonlySet<string>): Clipboard {
  return { items: allClips(p).filter((e) => ids.has(e.clip.id)) };
}

/** Paste so the earliest copied clip starts at `atS`; clips that would run past the show are dropped.
 *  Pasted clips go one layer up when they overlap a clip already on their track, so nothing is hidden. */
export function pasteClips(p: Project, board: Clipboard, atS: number, newId: () => string): { doc: Project; ids: string[] } {
  if (!board.items.length) return { doc: p, ids: [] };
  const first = Math.min(...board.items.map((e) => e.clip.start_s));
  let doc = p;
  const ids: string[] = [];
  for (const { track, clip } of board.items) {
    const start = round(atS + clip.start_s - first);
    if (start < 0 || start + clip.duration_s > p.duration_s + 1e-9) continue;
    const layer = overlaps(doc, track, start, clip.duration_s) ? Math.min(15, (clip.layer ?? 0) + 1) : clip.layer ?? 0;
    const id = newId();
    doc = addClip(doc, track, { ...structuredClone(clip), id, start_s: start, layer } as AnyClip);
    ids.push(id);
  }
  return { doc, ids };
}

/** Copies placed right after the selection's end. */
export function duplicateClips(p: Project, ids: ReadonlySet<string>, newId: () => string): { doc: Project; ids: string[] } {
  const board = copyClips(p, ids);
  if (!board.items.length) return { doc: p, ids: [] };
  const end = Math.max(...board.items.map((e) => e.clip.start_s + e.clip.duration_s));
  return pasteClips(p, board, end, newId);
}

function overlaps(p: Project, track: TrackName, startS: number, durationS: number): boolean {
  return clipsOf(p, track).some((c) => c.start_s < startS + durationS && startS < c.start_s + c.duration_s);
}

/** Clips whose span intersects [t0, t1] on the given tracks. */
export function clipsInRange(p: Project, tracks: readonly TrackName[], t0: number, t1: number): string[] {
  const lo = Math.min(t0, t1);
  const hi = Math.max(t0, t1);
  return tracks.flatMap((track) =>
    clipsOf(p, track)
      .filter((c) => c.start_s < hi && lo < c.start_s + c.duration_s)
      .map((c) => c.id),
  );
}

export function setMarkers(p: Project, markers: Marker[]): Project {
  return { ...p, markers: [...markers].sort((a, b) => a.t_s - b.t_s) };
}
