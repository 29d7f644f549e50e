/** The DAW timeline: a canvas with the ruler, the audio reference lanes and the five clip tracks. It owns
 *  only view state (zoom, scroll, the gesture in progress); the document, the selection and the playhead
 *  belong to the Studio, which it tells about every edit. */

import {
  clipsInRange,
  clipsOf,
  createClipAt,
  moveClips,
  resizeClip,
  TRACKS,
  type AnyClip,
  type Project,
  type TrackName,
} from "../model/doc";
import { pickLevel, rhythmTargets, type AudioReference } from "./audio-ref";
import { type GridChoice, gridTargets, plainTitle, snapLabel } from "./musical";
import { clampOrigin, formatTime, pxToTime, rulerStep, scrollBy, timeToPx, zoomAt, zoomToFit, type TimeScale } from "./scale";
import { snapSpan, snapTime, sortTargets, type SnapTarget } from "./snap";
import { softwareGl } from "../ui/gpu";

export const HEADER_PX = 96;
export const RULER_PX = 26;
export const WAVE_PX = 60;
export const BAND_PX = 16;
export const TRACK_PX = 42;
const EDGE_PX = 6;

export const TRACK_LABEL: Record<TrackName, string> = {
  motion: "Motion",
  transition: "Transition",
  jet: "Jet",
  light: "Light",
  intensity: "Intensity",
};
const TRACK_COLOR: Record<TrackName, string> = {
  motion: "#2f8fdd",
  transition: "#8a63d2",
  jet: "#2bb3a3",
  light: "#e0a526",
  intensity: "#d8578b",
};

export interface TimelineHost {
  doc(): Project;
  selection(): ReadonlySet<string>;
  playheadS(): number;
  loop(): { startS: number; endS: number } | null;
  violatingClips(): ReadonlyMap<string, string>;
  violationSpans(): readonly { t0: number; t1: number }[];
  edit(doc: Project, label: string, key?: string): void;
  sealEdit(): void;
  select(ids: string[]): void;
  seek(tS: number): void;
  newId(): string;
  /** True while the artist edits the beat grid: then a beat line in the audio lane can be dragged. */
  gridEditing(): boolean;
  /** The beat at fromS dragged to toS [s; show time]; one gesture is one undo step (same key). */
  dragBeat(fromS: number, toS: number, key: string): void;
}

type Gesture =
  | { kind: "none" }
  | { kind: "scrub" }
  | { kind: "beat"; fromS: number; key: string }
  | { kind: "move"; base: Project; ids: Set<string>; grabS: number; key: string; anchor: AnyClip }
  | { kind: "resize"; base: Project; id: string; edge: "start" | "end"; key: string }
  | { kind: "marquee"; x0: number; y0: number; x1: number; y1: number; additive: boolean };

export class Timeline {
  readonly canvas: HTMLCanvasElement;
  /** Where draw() paints: the visible canvas, or with `back` the off-screen one. */
  private readonly ctx: CanvasRenderingContext2D;
  private readonly back: { canvas: HTMLCanvasElement; screen: CanvasRenderingContext2D; shown: Uint32Array | null } | null;
  private scale: TimeScale = { pxPerS: 4, originS: 0 };
  private gesture: Gesture = { kind: "none" };
  private audio: AudioReference | null = null;
  private rhythm: SnapTarget[] = [];
  private showBands = false;
  private dirty = true;
  private snapHint: SnapTarget | null = null;
  /** Snapping on or off (the S key and the toolbar toggle), and what the rhythm grid snaps to. */
  snapOn = true;
  /** What the last snap line said (for tests). */
  lastSnapLabel = "";
  grid: GridChoice = "all";
  private readonly playhead: HTMLDivElement;
  private playheadPx = NaN;
  private gestureCount = 0;

  constructor(
    private readonly host: TimelineHost,
    parent: HTMLElement,
  ) {
    this.canvas = document.createElement("canvas");
    this.canvas.className = "timeline";
    this.canvas.dataset["testid"] = "timeline";
    this.canvas.tabIndex = 0;
    parent.append(this.canvas);
    // Without a GPU every repaint of the page is composited by the software GL, which costs the CPU the
    // planner needs to answer the edit. So the timeline paints on a CPU canvas off screen and reaches the
    // screen only when its picture changed (an edit of a clip's parameters often changes nothing here).
    const software = softwareGl();
    const visible = this.canvas.getContext("2d", { willReadFrequently: software });
    const back = software ? document.createElement("canvas") : null;
    const ctx = back ? back.getContext("2d", { willReadFrequently: true }) : visible;
    if (!ctx || !visible) throw new Error("no 2D canvas");
    this.ctx = ctx;
    this.back = back ? { canvas: back, screen: visible, shown: null } : null;
    this.canvas.addEventListener("pointerdown", (e) => this.down(e));
    this.canvas.addEventListener("pointermove", (e) => this.moveEvt(e));
    this.canvas.addEventListener("pointerup", (e) => this.up(e));
    this.canvas.addEventListener("dblclick", (e) => this.dbl(e));
    this.canvas.addEventListener("wheel", (e) => this.wheel(e), { passive: false });
    new ResizeObserver(() => this.invalidate()).observe(parent);
    // The playhead is its own element over the canvas: while playing only it moves, which the compositor
    // does for free, instead of the whole timeline being repainted every frame.
    this.playhead = document.createElement("div");
    this.playhead.className = "playhead";
    this.playhead.dataset["testid"] = "playhead";
    parent.append(this.playhead);
    const frame = (): void => {
      if (this.dirty) this.draw();
      this.placePlayhead();
      requestAnimationFrame(frame);
    };
    requestAnimationFrame(frame);
  }

  // ---- view state ------------------------------------------------------------------------------------
  get timeScale(): TimeScale {
    return this.scale;
  }

  get trackWidthPx(): number {
    return Math.max(10, this.canvas.clientWidth - HEADER_PX);
  }

  setAudio(ref: AudioReference | null): void {
    this.audio = ref;
    this.rhythm = ref ? rhythmTargets(ref) : [];
    this.invalidate();
  }

  toggleBands(): boolean {
    this.showBands = !this.showBands;
    this.invalidate();
    return this.showBands;
  }

  zoom(factor: number, anchorPx = this.trackWidthPx / 2): void {
    this.setScale(zoomAt(this.scale, anchorPx, factor));
  }

  /** Keys and buttons zoom about the playhead when it is in view (as DAWs do), else about the centre. */
  zoomAtPlayhead(factor: number): void {
    const x = timeToPx(this.scale, this.host.playheadS());
    this.zoom(factor, x >= 0 && x <= this.trackWidthPx ? x : this.trackWidthPx / 2);
  }

  zoomToFit(): void {
    this.setScale(zoomToFit(this.host.doc().duration_s, this.trackWidthPx));
  }

  scroll(dxPx: number): void {
    this.setScale(scrollBy(this.scale, dxPx));
  }

  /** Keep the playhead on screen while playing. */
  follow(tS: number): void {
    const x = timeToPx(this.scale, tS);
    if (x < 0 || x > this.trackWidthPx - 20) this.setScale({ ...this.scale, originS: tS - 0.1 * (this.trackWidthPx / this.scale.pxPerS) });
  }

  private setScale(s: TimeScale): void {
    this.scale = clampOrigin(s, this.trackWidthPx, this.host.doc().duration_s);
    this.invalidate();
  }

  invalidate(): void {
    this.dirty = true;
  }

  /** Screen position of a clip's centre (for tests and the panel anchor). */
  clipRect(id: string): DOMRect | null {
    for (const track of TRACKS) {
      const c = clipsOf(this.host.doc(), track).find((k) => k.id === id);
      if (!c) continue;
      const x = HEADER_PX + timeToPx(this.scale, c.start_s);
      const w = c.duration_s * this.scale.pxPerS;
      const r = this.canvas.getBoundingClientRect();
      return new DOMRect(r.left + x, r.top + this.trackTop(track), w, TRACK_PX - 4);
    }
    return null;
  }

  /** Screen x, y inside a track at a show time (for tests). */
  pointAt(track: TrackName, tS: number): { x: number; y: number } {
    const r = this.canvas.getBoundingClientRect();
    return { x: r.left + HEADER_PX + timeToPx(this.scale, tS), y: r.top + this.trackTop(track) + TRACK_PX / 2 };
  }

  // ---- geometry --------------------------------------------------------------------------------------
  private lanesPx(): number {
    return RULER_PX + WAVE_PX + (this.showBands ? BAND_PX * (this.audio?.bands.length ?? 0) : 0);
  }

  private trackTop(track: TrackName): number {
    return this.lanesPx() + TRACKS.indexOf(track) * TRACK_PX;
  }

  private trackAt(y: number): TrackName | null {
    const i = Math.floor((y - this.lanesPx()) / TRACK_PX);
    return i >= 0 && i < TRACKS.length ? (TRACKS[i] as TrackName) : null;
  }

  private hit(x: number, y: number): { clip: AnyClip; edge: "start" | "end" | null } | null {
    const track = this.trackAt(y);
    if (!track || x < HEADER_PX) return null;
    const t = pxToTime(this.scale, x - HEADER_PX);
    const clips = [...clipsOf(this.host.doc(), track)].sort((a, b) => (b.layer ?? 0) - (a.layer ?? 0));
    for (const c of clips) {
      const x0 = HEADER_PX + timeToPx(this.scale, c.start_s);
      const x1 = x0 + c.duration_s * this.scale.pxPerS;
      if (x < x0 - 2 || x > x1 + 2) continue;
      const edgePx = Math.min(EDGE_PX, (x1 - x0) / 3);
      if (x - x0 <= edgePx) return { clip: c, edge: "start" };
      if (x1 - x <= edgePx) return { clip: c, edge: "end" };
      if (t >= c.start_s && t <= c.start_s + c.duration_s) return { clip: c, edge: null };
    }
    return null;
  }

  private local(e: MouseEvent): { x: number; y: number } {
    const r = this.canvas.getBoundingClientRect();
    return { x: e.clientX - r.left, y: e.clientY - r.top };
  }

  /** Everything a time can snap to, except the edges of the clips being dragged. */
  private targets(exclude: ReadonlySet<string>): SnapTarget[] {
    const doc = this.host.doc();
    const edges: SnapTarget[] = [{ tS: 0, kind: "edge" }, { tS: doc.duration_s, kind: "edge" }];
    for (const track of TRACKS) {
      for (const c of clipsOf(doc, track)) {
        if (exclude.has(c.id)) continue;
        edges.push({ tS: c.start_s, kind: "edge" }, { tS: c.start_s + c.duration_s, kind: "edge" });
      }
    }
    const markers = (doc.markers ?? []).map((m) => ({ tS: m.t_s, kind: "marker" as const }));
    const offset = doc.audio?.offset_s ?? 0;
    if (!this.snapOn) return [];
    const shifted = offset ? this.rhythm.map((r) => ({ ...r, tS: r.tS + offset })) : this.rhythm;
    const rhythm = gridTargets(this.grid, shifted);
    return sortTargets([...rhythm, ...edges, ...markers, { tS: this.host.playheadS(), kind: "playhead" }]);
  }

  // ---- gestures --------------------------------------------------------------------------------------
  /** The beat line [s; show time] within 6 px of a point in the audio lane, while the grid is edited. */
  private beatNear(x: number, y: number): number | null {
    if (!this.host.gridEditing() || !this.audio || y < RULER_PX || y > RULER_PX + WAVE_PX) return null;
    const offset = this.host.doc().audio?.offset_s ?? 0;
    let best: number | null = null;
    let bestPx = 6;
    for (const b of this.audio.beatsS) {
      const d = Math.abs(this.xOf(b + offset) - x);
      if (d <= bestPx) {
        bestPx = d;
        best = b + offset;
      }
    }
    return best;
  }

  private down(e: PointerEvent): void {
    this.canvas.focus();
    const { x, y } = this.local(e);
    if (x < HEADER_PX) return;
    this.canvas.setPointerCapture(e.pointerId);
    const tS = pxToTime(this.scale, x - HEADER_PX);
    if (y < RULER_PX) {
      this.gesture = { kind: "scrub" };
      this.host.seek(Math.max(0, Math.min(tS, this.host.doc().duration_s)));
      return;
    }
    const beat = this.beatNear(x, y);
    if (beat !== null) {
      this.gesture = { kind: "beat", fromS: beat, key: `g${++this.gestureCount}` };
      return;
    }
    const hit = this.hit(x, y);
    const doc = this.host.doc();
    const key = `g${++this.gestureCount}`;
    if (hit) {
      const sel = new Set(this.host.selection());
      if (e.shiftKey || e.ctrlKey || e.metaKey) {
        if (sel.has(hit.clip.id)) sel.delete(hit.clip.id);
        else sel.add(hit.clip.id);
        this.host.select([...sel]);
        return;
      }
      if (!sel.has(hit.clip.id)) this.host.select([hit.clip.id]);
      if (hit.edge) this.gesture = { kind: "resize", base: doc, id: hit.clip.id, edge: hit.edge, key };
      else {
        const ids = sel.has(hit.clip.id) ? sel : new Set([hit.clip.id]);
        this.gesture = { kind: "move", base: doc, ids, grabS: tS, key, anchor: hit.clip };
      }
      return;
    }
    this.gesture = { kind: "marquee", x0: x, y0: y, x1: x, y1: y, additive: e.shiftKey };
  }

  private moveEvt(e: PointerEvent): void {
    const { x, y } = this.local(e);
    const g = this.gesture;
    if (g.kind === "none") {
      const hit = this.hit(x, y);
      const beat = this.beatNear(x, y) !== null;
      this.canvas.style.cursor = beat ? "col-resize" : y < RULER_PX && x > HEADER_PX ? "text" : hit?.edge ? "ew-resize" : hit ? "grab" : "default";
      return;
    }
    const tS = pxToTime(this.scale, x - HEADER_PX);
    if (g.kind === "scrub") this.host.seek(Math.max(0, Math.min(tS, this.host.doc().duration_s)));
    else if (g.kind === "beat") this.host.dragBeat(g.fromS, tS, g.key);
    else if (g.kind === "move") this.dragMove(g, tS, e.altKey);
    else if (g.kind === "resize") this.dragResize(g, tS, e.altKey);
    else {
      g.x1 = x;
      g.y1 = y;
      this.invalidate();
    }
  }

  private dragMove(g: Extract<Gesture, { kind: "move" }>, tS: number, alt: boolean): void {
    const raw = g.anchor.start_s + (tS - g.grabS);
    const snapped = snapSpan(raw, g.anchor.duration_s, this.targets(g.ids), this.scale, undefined, alt);
    this.snapHint = snapped.target;
    this.host.edit(moveClips(g.base, g.ids, snapped.tS - g.anchor.start_s), "move clips", g.key);
  }

  private dragResize(g: Extract<Gesture, { kind: "resize" }>, tS: number, alt: boolean): void {
    const snapped = snapTime(tS, this.targets(new Set([g.id])), this.scale, undefined, alt);
    this.snapHint = snapped.target;
    this.host.edit(resizeClip(g.base, g.id, g.edge, snapped.tS), "resize clip", g.key);
  }

  private up(e: PointerEvent): void {
    const g = this.gesture;
    this.gesture = { kind: "none" };
    this.snapHint = null;
    if (this.canvas.hasPointerCapture(e.pointerId)) this.canvas.releasePointerCapture(e.pointerId);
    if (g.kind === "move" || g.kind === "resize" || g.kind === "beat") this.host.sealEdit();
    if (g.kind === "marquee") this.finishMarquee(g);
    this.invalidate();
  }

  private finishMarquee(g: Extract<Gesture, { kind: "marquee" }>): void {
    const moved = Math.abs(g.x1 - g.x0) > 3 || Math.abs(g.y1 - g.y0) > 3;
    if (!moved) {
      if (!g.additive) this.host.select([]);
      return;
    }
    const lo = Math.min(g.y0, g.y1);
    const hi = Math.max(g.y0, g.y1);
    const tracks = TRACKS.filter((t) => this.trackTop(t) + TRACK_PX > lo && this.trackTop(t) < hi);
    const t0 = pxToTime(this.scale, Math.min(g.x0, g.x1) - HEADER_PX);
    const t1 = pxToTime(this.scale, Math.max(g.x0, g.x1) - HEADER_PX);
    const ids = clipsInRange(this.host.doc(), tracks, t0, t1);
    this.host.select(g.additive ? [...new Set([...this.host.selection(), ...ids])] : ids);
  }

  private dbl(e: MouseEvent): void {
    const { x, y } = this.local(e);
    const track = this.trackAt(y);
    if (!track || x < HEADER_PX || this.hit(x, y)) return;
    const raw = pxToTime(this.scale, x - HEADER_PX);
    const t = snapTime(raw, this.targets(new Set()), this.scale, undefined, e.altKey).tS;
    const { doc, clip } = createClipAt(this.host.doc(), track, t, this.host.newId());
    this.host.edit(doc, `add ${track} clip`);
    this.host.select([clip.id]);
  }

  private wheel(e: WheelEvent): void {
    e.preventDefault();
    const { x } = this.local(e);
    if (e.ctrlKey || e.metaKey) this.zoom(Math.exp(-e.deltaY * 0.0015), Math.max(0, x - HEADER_PX));
    else this.scroll(e.shiftKey ? e.deltaY || e.deltaX : e.deltaX || e.deltaY);
  }

  // ---- drawing ---------------------------------------------------------------------------------------
  private draw(): void {
    this.dirty = false;
    const dpr = window.devicePixelRatio || 1;
    const w = this.canvas.clientWidth;
    const hgt = this.lanesPx() + TRACKS.length * TRACK_PX + 4;
    if (this.canvas.style.height !== `${hgt}px`) this.canvas.style.height = `${hgt}px`;
    const width = Math.round(w * dpr);
    const height = Math.round(hgt * dpr);
    for (const canvas of this.back ? [this.canvas, this.back.canvas] : [this.canvas]) {
      if (canvas.width !== width || canvas.height !== height) {
        canvas.width = width;
        canvas.height = height;
        if (this.back) this.back.shown = null;
      }
    }
    const c = this.ctx;
    c.setTransform(dpr, 0, 0, dpr, 0, 0);
    c.fillStyle = "#11161d";
    c.fillRect(0, 0, w, hgt);
    this.drawRuler(w);
    this.drawWave(w);
    this.drawTracks(w);
    this.drawOverlays(hgt);
    if (this.back) this.present(this.back, width, height);
  }

  /** Copy the off-screen picture to the screen, unless the screen already shows exactly it. */
  private present(back: NonNullable<Timeline["back"]>, width: number, height: number): void {
    if (width === 0 || height === 0) return;
    const px = new Uint32Array(this.ctx.getImageData(0, 0, width, height).data.buffer);
    if (back.shown && samePixels(px, back.shown)) return;
    back.shown = px;
    back.screen.drawImage(back.canvas, 0, 0);
  }

  private xOf(tS: number): number {
    return HEADER_PX + timeToPx(this.scale, tS);
  }

  private drawRuler(w: number): void {
    const c = this.ctx;
    const doc = this.host.doc();
    c.fillStyle = "#1a212b";
    c.fillRect(HEADER_PX, 0, w - HEADER_PX, RULER_PX);
    const loop = this.host.loop();
    if (loop) {
      c.fillStyle = "rgba(90,170,255,0.25)";
      c.fillRect(this.xOf(loop.startS), 0, (loop.endS - loop.startS) * this.scale.pxPerS, RULER_PX);
    }
    for (const v of this.host.violationSpans()) {
      c.fillStyle = "rgba(255,60,60,0.7)";
      c.fillRect(this.xOf(v.t0), RULER_PX - 4, Math.max(2, (v.t1 - v.t0) * this.scale.pxPerS), 4);
    }
    const step = rulerStep(this.scale);
    const t0 = Math.max(0, Math.floor(this.scale.originS / step) * step);
    const t1 = Math.min(doc.duration_s, pxToTime(this.scale, w));
    c.fillStyle = "#9aa7b5";
    c.strokeStyle = "#3a4654";
    c.font = "10px system-ui, sans-serif";
    for (let t = t0; t <= t1 + 1e-9; t += step) {
      const x = this.xOf(t);
      c.beginPath();
      c.moveTo(x + 0.5, 12);
      c.lineTo(x + 0.5, RULER_PX);
      c.stroke();
      c.fillText(formatTime(t), x + 3, 10);
    }
    for (const m of doc.markers ?? []) {
      const x = this.xOf(m.t_s);
      c.fillStyle = "#f5d142";
      c.beginPath();
      c.moveTo(x - 5, 12);
      c.lineTo(x + 5, 12);
      c.lineTo(x, 20);
      c.fill();
      if (m.label) c.fillText(m.label, x + 6, 22);
    }
  }

  private drawWave(w: number): void {
    const c = this.ctx;
    const top = RULER_PX;
    c.fillStyle = "#0d1218";
    c.fillRect(HEADER_PX, top, w - HEADER_PX, WAVE_PX);
    c.fillStyle = "#6b7785";
    c.font = "11px system-ui, sans-serif";
    c.fillText("Audio", 8, top + 18);
    const ref = this.audio;
    if (!ref) return;
    const offset = this.host.doc().audio?.offset_s ?? 0;
    const level = pickLevel(ref.levels, this.scale.pxPerS);
    const mid = top + WAVE_PX / 2;
    if (level) {
      c.fillStyle = "#4aa3df";
      for (let px = 0; px < w - HEADER_PX; px++) {
        const a = pxToTime(this.scale, px) - offset;
        const b = pxToTime(this.scale, px + 1) - offset;
        const i0 = Math.max(0, Math.floor(a / level.bucketS));
        const i1 = Math.min(level.max.length, Math.max(i0 + 1, Math.ceil(b / level.bucketS)));
        if (i0 >= level.max.length || i1 <= 0) continue;
        let lo = 0;
        let hi = 0;
        for (let i = i0; i < i1; i++) {
          lo = Math.min(lo, level.min[i] as number);
          hi = Math.max(hi, level.max[i] as number);
        }
        c.fillRect(HEADER_PX + px, mid - hi * (WAVE_PX / 2 - 2), 1, Math.max(1, (hi - lo) * (WAVE_PX / 2 - 2)));
      }
    }
    this.drawRhythm(ref, offset, top);
    if (this.showBands) this.drawBands(ref, offset, top + WAVE_PX, w);
  }

  private drawRhythm(ref: AudioReference, offset: number, top: number): void {
    const c = this.ctx;
    const beatPx = this.scale.pxPerS * (ref.beatsS.length > 1 ? (ref.beatsS.at(-1)! - ref.beatsS[0]!) / (ref.beatsS.length - 1) : 1);
    const lines: [number[], string, number][] = [
      [ref.sectionsS, "rgba(255,120,200,0.9)", WAVE_PX],
      [ref.barsS, "rgba(255,255,255,0.45)", WAVE_PX],
      [beatPx > 4 ? ref.beatsS : [], "rgba(255,255,255,0.16)", WAVE_PX],
      [ref.onsetsS, "rgba(255,200,80,0.7)", 6],
    ];
    for (const [times, color, len] of lines) {
      c.strokeStyle = color;
      c.beginPath();
      for (const t of times) {
        const x = Math.round(this.xOf(t + offset)) + 0.5;
        if (x < HEADER_PX || x > this.canvas.clientWidth) continue;
        c.moveTo(x, top + WAVE_PX - len);
        c.lineTo(x, top + WAVE_PX);
      }
      c.stroke();
    }
  }

  private drawBands(ref: AudioReference, offset: number, top: number, w: number): void {
    const c = this.ctx;
    ref.bands.forEach((band, k) => {
      const y0 = top + k * BAND_PX;
      c.fillStyle = "#0b0f14";
      c.fillRect(HEADER_PX, y0, w - HEADER_PX, BAND_PX - 1);
      c.fillStyle = "#6b7785";
      c.font = "9px system-ui, sans-serif";
      c.fillText(band.name, 8, y0 + 11);
      c.fillStyle = `hsl(${200 + k * 40}, 60%, 55%)`;
      for (let px = 0; px < w - HEADER_PX; px += 2) {
        const i = Math.floor((pxToTime(this.scale, px) - offset) * ref.bandRateHz);
        const v = i >= 0 && i < band.values.length ? (band.values[i] as number) : 0;
        c.fillRect(HEADER_PX + px, y0 + BAND_PX - 1 - v * (BAND_PX - 2), 2, v * (BAND_PX - 2));
      }
    });
  }

  private drawTracks(w: number): void {
    const c = this.ctx;
    const doc = this.host.doc();
    const sel = this.host.selection();
    const bad = this.host.violatingClips();
    for (const track of TRACKS) {
      const y = this.trackTop(track);
      c.fillStyle = TRACKS.indexOf(track) % 2 ? "#151b23" : "#131920";
      c.fillRect(0, y, w, TRACK_PX);
      c.fillStyle = "#c9d3dd";
      c.font = "12px system-ui, sans-serif";
      c.fillText(TRACK_LABEL[track], 10, y + TRACK_PX / 2 + 4);
    }
    this.drawGridThroughTracks(this.trackTop(TRACKS[0] as TrackName), TRACKS.length * TRACK_PX);
    for (const track of TRACKS) {
      const y = this.trackTop(track);
      const clips = [...clipsOf(doc, track)].sort((a, b) => (a.layer ?? 0) - (b.layer ?? 0));
      for (const clip of clips) this.drawClip(track, clip, y, sel.has(clip.id), bad.get(clip.id) ?? null);
    }
    const end = this.xOf(doc.duration_s);
    c.fillStyle = "rgba(0,0,0,0.45)";
    if (end < w) c.fillRect(end, RULER_PX, w - end, this.lanesPx() + TRACKS.length * TRACK_PX);
  }

  /** Bar lines (and beat lines when they are far enough apart) behind the clips of every track. */
  private drawGridThroughTracks(top: number, height: number): void {
    const ref = this.audio;
    if (!ref) return;
    const c = this.ctx;
    const offset = this.host.doc().audio?.offset_s ?? 0;
    const beatPx = this.scale.pxPerS * (ref.beatsS.length > 1 ? (ref.beatsS.at(-1)! - ref.beatsS[0]!) / (ref.beatsS.length - 1) : 1);
    const layers: [readonly number[], string][] = [
      [beatPx > 6 ? ref.beatsS : [], "rgba(255,255,255,0.06)"],
      [ref.barsS, "rgba(255,255,255,0.2)"],
    ];
    for (const [times, color] of layers) {
      c.strokeStyle = color;
      c.beginPath();
      for (const t of times) {
        const x = Math.round(this.xOf(t + offset)) + 0.5;
        if (x < HEADER_PX || x > this.canvas.clientWidth) continue;
        c.moveTo(x, top);
        c.lineTo(x, top + height);
      }
      c.stroke();
    }
  }

  private drawClip(track: TrackName, clip: AnyClip, y: number, selected: boolean, violation: string | null): void {
    const c = this.ctx;
    const x = this.xOf(clip.start_s);
    const w = Math.max(2, clip.duration_s * this.scale.pxPerS);
    if (x + w < HEADER_PX || x > this.canvas.clientWidth) return;
    const inset = Math.min(8, (clip.layer ?? 0) * 3);
    c.globalAlpha = clip.muted ? 0.35 : 1;
    c.fillStyle = TRACK_COLOR[track];
    c.fillRect(x, y + 3 + inset, w, TRACK_PX - 6 - inset);
    c.globalAlpha = 1;
    if (violation) {
      c.strokeStyle = "#ff3b3b";
      c.lineWidth = 3;
      c.strokeRect(x + 1.5, y + 4.5 + inset, w - 3, TRACK_PX - 9 - inset);
    }
    if (selected) {
      c.strokeStyle = "#ffffff";
      c.lineWidth = 2;
      c.strokeRect(x + 1, y + 3 + inset, w - 2, TRACK_PX - 6 - inset);
    }
    c.lineWidth = 1;
    if (w > 30) {
      c.save();
      c.beginPath();
      c.rect(x, y, w, TRACK_PX);
      c.clip();
      c.fillStyle = "#0b1016";
      c.font = "11px system-ui, sans-serif";
      c.fillText((violation ? "⚠ " : "") + clipTitle(clip), x + 5, y + TRACK_PX / 2 + 4);
      c.restore();
    }
  }

  private placePlayhead(): void {
    const x = Math.round(this.xOf(this.host.playheadS()));
    if (x === this.playheadPx) return;
    this.playheadPx = x;
    const visible = x >= HEADER_PX && x <= this.canvas.clientWidth;
    this.playhead.style.display = visible ? "" : "none";
    if (visible) this.playhead.style.transform = `translateX(${x}px)`;
  }

  private drawOverlays(hgt: number): void {
    const c = this.ctx;
    const g = this.gesture;
    if (g.kind === "marquee") {
      c.strokeStyle = "#8cc4ff";
      c.setLineDash([4, 3]);
      c.strokeRect(Math.min(g.x0, g.x1), Math.min(g.y0, g.y1), Math.abs(g.x1 - g.x0), Math.abs(g.y1 - g.y0));
      c.setLineDash([]);
    }
    if (this.snapHint) {
      const x = this.xOf(this.snapHint.tS) + 0.5;
      c.strokeStyle = "#7dff9b";
      c.beginPath();
      c.moveTo(x, RULER_PX);
      c.lineTo(x, hgt);
      c.stroke();
      const offset = this.host.doc().audio?.offset_s ?? 0;
      const beats = (this.audio?.beatsS ?? []).map((b) => b + offset);
      const bars = (this.audio?.barsS ?? []).map((b) => b + offset);
      const label = snapLabel(this.snapHint, beats, bars, this.audio?.meters?.map((m) => m.subdivision));
      this.lastSnapLabel = label;
      c.font = "11px system-ui, sans-serif";
      const w = c.measureText(label).width + 8;
      c.fillStyle = "rgba(12,40,20,0.9)";
      c.fillRect(x + 3, RULER_PX + 2, w, 15);
      c.fillStyle = "#7dff9b";
      c.fillText(label, x + 7, RULER_PX + 13);
    }
  }
}

export function clipTitle(clip: AnyClip): string {
  if (clip.label) return clip.label;
  return plainTitle(clip.type ?? "motion", clip.params as Record<string, unknown> | undefined);
}

function samePixels(a: Uint32Array, b: Uint32Array): boolean {
  if (a.length !== b.length) return false;
  for (let i = 0; i < a.length; i++) if (a[i] !== b[i]) return false;
  return true;
}
