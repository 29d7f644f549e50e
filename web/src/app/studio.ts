/** The Studio's editor: the timeline, the 3D preview, the parameter panel, validation and the live fleet,
 *  around one project document with undo, autosave and edit → preview. */

import { api, capabilityUrl, ok, type Schemas } from "../api/client";
import {
  copyClips,
  deleteClips,
  duplicateClips,
  allClips,
  pasteClips,
  setMarkers,
  type Clipboard,
  type Project,
} from "../model/doc";
import { emptyFrame, type PreviewBuffer, type ValidationReport } from "../preview/buffer";
import { figuresLine } from "./figures";
import type { AudioReference } from "../timeline/audio-ref";
import { History } from "../timeline/history";
import { formatBarsBeats, GRID_CHOICES, GRID_WORDS, type GridChoice, musicalPosition } from "../timeline/musical";
import { formatTime } from "../timeline/scale";
import { Timeline } from "../timeline/timeline";
import { confirmAction, toast } from "../ui/dialog";
import { $, clear, h, setText } from "../ui/dom";
import { Viewport } from "../view/viewport";
import { loadAudioReference } from "./audio-loader";
import { GridBar } from "./grid-bar";
import { effectiveReference } from "../timeline/grid";
import { exportFor, exportVideo, type ExportFormat } from "./export-video";
import { LivePanel } from "./live";
import { ClipPanel } from "./panel";
import { PreviewLoader, type PreviewResult } from "./preview-loader";
import { FleetSetup, AudioStep } from "./setup";
import { AutoSaver, type SaveState } from "./store";
import { Transport } from "./transport";

type Violation = Schemas<"planner">["Violation"];

/** What tests and the benchmark read: edit → preview latencies and the frame rate. */
export interface StudioMetrics {
  editToPreviewMs: number[];
  /** The planner's render time for each of those previews [ms]. */
  serverMs: number[];
  /** Where each of those went [ms]: waiting for the request slot, the request (planner and transfer),
   *  decoding and patching, and the wait for the frame that drew it. */
  stagesMs: { queued: number; request: number; build: number; toFrame: number }[];
  previewsApplied: number;
  lastReport: ValidationReport | null;
  fps: () => number;
}

export class Studio {
  readonly history: History<Project>;
  readonly transport: Transport;
  readonly metrics: StudioMetrics;
  private selection = new Set<string>();
  private clipboard: Clipboard = { items: [] };
  private readonly saver: AutoSaver;
  private readonly timeline: Timeline;
  private readonly viewport: Viewport;
  private readonly panel: ClipPanel;
  private readonly loader: PreviewLoader;
  private readonly live: LivePanel;
  private preview: PreviewBuffer | null = null;
  private report: ValidationReport | null = null;
  private readonly frame = emptyFrame();
  private flagged = new Set<number>();
  private readonly audioEl = new Audio();
  private readonly root: HTMLElement;
  private fleetKey = "";
  /** The analysis as served; what the timeline draws is it with the artist's grid applied. */
  private analysisRef: AudioReference | null = null;
  private audioRef: AudioReference | null = null;
  private readonly gridBar: GridBar;
  private drawnGrid: unknown = undefined;
  private violationSpans: { t0: number; t1: number; vessels: number[] }[] = [];
  private readonly clockEl: HTMLElement;
  private drawn: { t: number; preview: PreviewBuffer | null; report: ValidationReport | null } = { t: NaN, preview: null, report: null };
  private previewEditedAtMs: number | null = null;
  private previewStages: PreviewResult | null = null;
  private violationsKey = "";
  private previewServerS = 0;
  private clockT = NaN;

  constructor(
    host: HTMLElement,
    doc: Project,
    revision: number,
    private readonly onHome: () => void,
  ) {
    this.history = new History(doc);
    this.transport = new Transport(doc.duration_s);
    this.saver = new AutoSaver(revision, (s) => this.showSave(s));
    this.root = this.layout(host);
    this.clockEl = $("[data-testid=clock]", this.root);
    $("[data-testid=snap-toggle]", this.root).classList.add("on");
    this.viewport = new Viewport($(".viewport-host", this.root));
    this.gridBar = new GridBar({
      doc: () => this.doc,
      analysis: () => this.analysisRef,
      reference: () => this.audioRef,
      edit: (d, label, key) => this.edit(d, label, key),
      playheadS: () => this.transport.playheadS,
    });
    $(".timeline-host", this.root).before(this.gridBar.el);
    this.timeline = new Timeline(this.timelineHost(), $(".timeline-host", this.root));
    this.panel = new ClipPanel($(".side", this.root), (d, label) => this.edit(d, label), () => this.doc);
    this.loader = new PreviewLoader(
      (r) => this.applyPreview(r),
      (m) => this.setStatus(`preview failed: ${m}`, true),
    );
    this.live = new LivePanel($(".live", this.root), this.viewport, () => this.doc, () => this.preview, (t: number) => this.followLive(t), () => this.saver.flush());
    this.metrics = { editToPreviewMs: [], serverMs: [], stagesMs: [], previewsApplied: 0, lastReport: null, fps: () => this.viewport.fps };
    this.viewport.onFrame = () => this.drawFrame();
    this.viewport.onRendered = () => this.afterRender();
    document.addEventListener("keydown", this.keys);
    this.docChanged(true);
    this.timeline.zoomToFit();
    this.viewport.frame(doc.fleet.area?.points ?? [], false);
    void this.loadAudio();
  }

  get doc(): Project {
    return this.history.state;
  }

  destroy(): void {
    document.removeEventListener("keydown", this.keys);
    this.loader.cancel();
    this.live.stop();
    this.audioEl.pause();
    this.viewport.renderer.setAnimationLoop(null);
    this.viewport.renderer.dispose();
  }

  // ---- layout ----------------------------------------------------------------------------------------
  private layout(host: HTMLElement): HTMLElement {
    clear(host);
    const btn = (label: string, testid: string, onClick: () => void, title = ""): HTMLButtonElement => {
      const b = h("button", { "data-testid": testid, text: label, title });
      b.onclick = onClick;
      return b;
    };
    // Groups wrap as a whole onto a second row on a narrow screen: every control stays in reach.
    const group = (...children: HTMLElement[]): HTMLElement => h("div", { class: "group" }, ...children);
    const bar = h(
      "header",
      { class: "bar" },
      group(
        btn("◀ Projects", "home", () => void this.saver.flush().then(this.onHome)),
        h("strong", { class: "name", "data-testid": "project-name", text: this.history.state.name }),
        btn("Audio", "step-audio", () => this.openAudio()),
        btn("Fleet", "step-fleet", () => this.openFleet()),
      ),
      group(
        btn("▶", "play", () => this.transport.toggle(), "Play / stop (Space)"),
        h("span", { class: "clock", "data-testid": "clock", text: "0:00.00" }),
        h("span", { class: "clock bars", "data-testid": "bars-beats", title: "bar.beat.sixteenth", text: "—" }),
        h("span", { class: "tempo", "data-testid": "tempo", title: "tempo and meter at the playhead", text: "" }),
        btn("Loop", "loop", () => this.toggleLoop(), "Loop the selection (L)"),
        btn("Marker", "marker", () => this.addMarker(), "Marker at the playhead (M)"),
      ),
      group(
        btn("Fit", "zoom-fit", () => this.timeline.zoomToFit(), "Zoom to fit (F)"),
        btn("−", "zoom-out", () => this.timeline.zoomAtPlayhead(1 / 1.5), "Zoom out about the playhead (−)"),
        btn("+", "zoom-in", () => this.timeline.zoomAtPlayhead(1.5), "Zoom in about the playhead (+)"),
        btn("Snap", "snap-toggle", () => this.toggleSnap(), "Snapping on/off (S); hold Alt to bypass once"),
        this.gridSelect(),
        btn("Bands", "bands", () => this.timeline.toggleBands(), "Band energy lanes"),
        btn("Grid", "grid-toggle", () => this.toggleGrid(), "Correct the beat grid (G)"),
      ),
      group(
        btn("Top view", "top-view", () => this.frameFleet(true), "From above, framing the formation"),
        btn("3D view", "orbit-view", () => this.frameFleet(false), "At an angle, framing the formation"),
        btn("Area", "area-view", () => this.viewport.frame(this.doc.fleet.area?.points ?? [], false), "Frame the whole show area"),
        btn("Follow", "follow-toggle", () => this.toggleFollow(), "The camera follows the formation's centre"),
      ),
      group(
        btn("↶", "undo", () => this.undo(), "Undo (Ctrl+Z)"),
        btn("↷", "redo", () => this.redo(), "Redo (Ctrl+Shift+Z, Ctrl+Y)"),
        btn("Validate", "validate", () => void this.validate()),
        btn("Live", "live-toggle", () => this.toggleLive()),
        btn("Export video", "export-video", () => void this.exportVideo(), "An MP4 preview with the music, for the client"),
        this.exportSelect(),
      ),
      h(
        "div",
        { class: "group state" },
        h("span", { class: "save", "data-testid": "save-state", text: "saved" }),
        h("span", { class: "status", "data-testid": "status" }),
      ),
    );
    const conflict = h("div", { class: "conflict", "data-testid": "conflict", hidden: true });
    const stage = h(
      "div",
      { class: "stage" },
      h("div", { class: "viewport-host" }),
      h("aside", { class: "side" }, h("section", { class: "violations", "data-testid": "violations" }), h("section", { class: "live", hidden: true })),
    );
    const root = h("div", { class: "studio" }, bar, conflict, stage, h("div", { class: "timeline-host" }), h("div", { class: "modal-host" }));
    host.append(root);
    // Floating panels open below the bar, however many rows it wraps to.
    new ResizeObserver(() => root.style.setProperty("--bar-h", `${bar.offsetHeight}px`)).observe(bar);
    return root;
  }

  private timelineHost(): ConstructorParameters<typeof Timeline>[0] {
    return {
      doc: () => this.doc,
      selection: () => this.selection,
      playheadS: () => this.transport.playheadS,
      loop: () => this.transport.loop,
      violatingClips: () => this.violatingClips(),
      violationSpans: () => (this.report?.violations ?? []).map((v) => ({ t0: v.t_start_s, t1: v.t_end_s })),
      edit: (d, label, key) => this.edit(d, label, key),
      sealEdit: () => this.history.seal(),
      select: (ids) => this.select(ids),
      seek: (t) => this.seek(t),
      newId: () => crypto.randomUUID(),
      gridEditing: () => this.gridBar.editing,
      dragBeat: (from, to, key) => this.gridBar.drag(from, to, key),
    };
  }

  // ---- the document ----------------------------------------------------------------------------------
  /** Every change to the project goes through here: undo step, autosave, preview. */
  edit(doc: Project, label: string, key?: string): void {
    if (doc === this.doc) return;
    this.history.push(doc, label, key ?? null);
    this.docChanged(false);
  }

  undo(): void {
    if (this.history.undo() !== null) this.docChanged(false);
  }

  redo(): void {
    if (this.history.redo() !== null) this.docChanged(false);
  }

  private docChanged(initial: boolean): void {
    const doc = this.doc;
    const live = new Set(allClips(doc).map((e) => e.clip.id));
    this.selection = new Set([...this.selection].filter((id) => live.has(id)));
    if (!initial) this.saver.schedule(doc);
    this.transport.setDuration(doc.duration_s);
    const key = `${doc.fleet.vessel_count}/${doc.fleet.hull_diameter_m ?? 0.5}`;
    if (key !== this.fleetKey) {
      this.fleetKey = key;
      const instanced = new URLSearchParams(location.search).get("layer") === "instanced";
      this.viewport.setFleet(doc.fleet.vessel_count, doc.fleet.hull_diameter_m ?? 0.5, instanced ? "instanced" : "merged");
    }
    this.viewport.setArea(doc.fleet.area?.points ?? [], doc.fleet.limits?.area_margin_m ?? 1);
    this.loader.request(doc);
    this.panel.show(this.selection);
    this.applyGrid();
    this.timeline.invalidate();
    $("[data-testid=project-name]", this.root).textContent = doc.name;
  }

  private select(ids: string[]): void {
    this.selection = new Set(ids);
    this.panel.show(this.selection);
    this.timeline.invalidate();
  }

  private seek(t: number): void {
    this.transport.seek(t);
    this.timeline.invalidate();
    if (this.gridBar.editing) this.gridBar.refresh();
  }

  // ---- preview and validation ------------------------------------------------------------------------
  private applyPreview(r: PreviewResult): void {
    this.preview = r.buffer;
    this.previewEditedAtMs = r.editedAtMs;
    this.previewStages = r;
    this.previewServerS = r.serverS;
    this.setReport(r.packed.report);
    this.metrics.previewsApplied++;
    this.setStatus(`preview ${Math.round(r.serverS * 1000)} ms on the planner`);
    if (!this.fleetFramed && r.buffer.n > 0) {
      this.fleetFramed = true; // once: after that the camera is the artist's
      this.frameFleet(false);
    }
  }

  private fleetFramed = false;

  private toggleFollow(): void {
    this.viewport.follow = !this.viewport.follow;
    $("[data-testid=follow-toggle]", this.root).classList.toggle("on", this.viewport.follow);
    this.drawn = { ...this.drawn, t: Number.NaN }; // draw (and so re-centre) at once, even when paused
  }

  /** Frame the formation over the whole show (where the boats go), not the area around it. */
  private frameFleet(topDown: boolean): void {
    const buf = this.preview;
    if (!buf || buf.n === 0) return this.viewport.frame(this.doc.fleet.area?.points ?? [], topDown);
    const frame = emptyFrame();
    let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
    for (let k = 0; k <= 24; k++) {
      buf.sample(buf.t0S + ((buf.endS - buf.t0S) * k) / 24, frame);
      for (let i = 0; i < frame.n; i++) {
        const x = frame.motion[i * 4] as number, y = frame.motion[i * 4 + 1] as number;
        x0 = Math.min(x0, x); x1 = Math.max(x1, x); y0 = Math.min(y0, y); y1 = Math.max(y1, y);
      }
    }
    if (!Number.isFinite(x0)) return;
    // Close enough that a hull is tens of pixels across, with a margin of a few hulls around the formation.
    const hullM = this.doc.fleet.hull_diameter_m ?? 0.5;
    const pad = 2 + 2 * hullM;
    this.viewport.frame([{ x_m: x0 - pad, y_m: y0 - pad }, { x_m: x1 + pad, y_m: y1 + pad }], topDown, 12 * hullM + 2 * pad);
  }

  async validate(): Promise<void> {
    this.setStatus("validating…");
    try {
      const report = ok(await api.planner.POST("/v1/validate", { body: { project: this.doc } }));
      this.setReport(report);
      this.setStatus(report.ok ? "valid: no violations" : `${report.violations.length} violation(s)`, !report.ok);
    } catch (e) {
      this.setStatus(`validation failed: ${String(e)}`, true);
    }
  }

  private setReport(report: ValidationReport): void {
    const key = JSON.stringify([report.violations, figuresLine(report)]);
    this.report = report;
    this.metrics.lastReport = report;
    this.indexViolations();
    if (key === this.violationsKey) return; // most edits leave the violations as they were: repaint nothing
    this.violationsKey = key;
    this.timeline.invalidate();
    this.renderViolations(report.violations, figuresLine(report));
  }

  private violatingClips(): Map<string, string> {
    const out = new Map<string, string>();
    for (const v of this.report?.violations ?? []) if (v.clip_id) out.set(v.clip_id, v.kind);
    return out;
  }

  private renderViolations(vs: readonly Violation[], figures: string): void {
    const box = $("[data-testid=violations]", this.root);
    clear(box);
    box.append(h("h3", { text: vs.length ? `Violations (${vs.length})` : "No violations" }));
    if (figures) box.append(h("p", { class: "figures", "data-testid": "figures", text: figures }));
    const list = h("ol");
    for (const v of vs.slice(0, 200)) {
      const item = h("li", { class: `violation ${v.kind}`, "data-testid": "violation", text: `${v.kind} · ${v.vessel_ids.join(", ")} · ${formatTime(v.t_start_s)}–${formatTime(v.t_end_s)}: ${v.message}` });
      item.onclick = () => {
        this.seek(v.t_start_s);
        if (v.clip_id) this.select([v.clip_id]);
      };
      list.append(item);
    }
    box.append(list);
  }

  /** Violations as vessel indices of the preview, rebuilt when either changes (not every frame). */
  private indexViolations(): void {
    const index = new Map((this.preview?.ids ?? []).map((id, j) => [id, j]));
    this.violationSpans = (this.report?.violations ?? []).map((v) => ({
      t0: v.t_start_s - 0.05,
      t1: v.t_end_s + 0.05,
      vessels: v.vessel_ids.map((id) => index.get(id) ?? -1).filter((j) => j >= 0),
    }));
  }

  /** Vessels in a violation at the playhead, by index. */
  private flaggedAt(t: number): Set<number> {
    const out = new Set<number>();
    for (const v of this.violationSpans) if (t >= v.t0 && t <= v.t1) for (const j of v.vessels) out.add(j);
    return out;
  }

  private drawFrame(): void {
    const t = this.transport.tick();
    if (this.transport.playing) {
      this.timeline.follow(t); // repaints only when it has to scroll: the playhead moves by itself
    }
    if (t !== this.clockT) {
      this.clockT = t;
      this.clockEl.textContent = formatTime(t);
      this.showMusicalTime(t);
    }
    if (!this.preview || (t === this.drawn.t && this.preview === this.drawn.preview && this.report === this.drawn.report)) return;
    this.preview.sample(t, this.frame);
    this.flagged = this.flaggedAt(t);
    this.viewport.drawFleet(this.frame, this.flagged);
    this.drawn = { t, preview: this.preview, report: this.report };
  }

  /** The latency counts to the first frame drawn with the new preview, not to the response. */
  private afterRender(): void {
    const edited = this.previewEditedAtMs;
    if (edited === null || this.drawn.preview !== this.preview) return;
    this.previewEditedAtMs = null;
    const m = this.metrics;
    const now = performance.now();
    m.editToPreviewMs.push(now - edited);
    m.serverMs.push(this.previewServerS * 1000);
    const r = this.previewStages;
    if (r) m.stagesMs.push({ queued: r.sentAtMs - edited, request: r.receivedAtMs - r.sentAtMs, build: r.builtAtMs - r.receivedAtMs, toFrame: now - r.builtAtMs });
    for (const a of [m.editToPreviewMs, m.serverMs, m.stagesMs]) if (a.length > 200) a.shift();
  }

  // ---- audio -----------------------------------------------------------------------------------------
  private async loadAudio(): Promise<void> {
    const ref = this.doc.audio;
    if (!ref) {
      this.timeline.setAudio(null);
      this.transport.setAudio(null, 0);
      return;
    }
    try {
      this.audioEl.src = await capabilityUrl("audio", `/v1/audio/${ref.audio_id}/file`);
    } catch (e) {
      this.setStatus(`audio not playable: ${String(e)}`, true);
    }
    this.audioEl.preload = "auto";
    this.transport.setAudio(this.audioEl, ref.offset_s ?? 0);
    try {
      this.analysisRef = await loadAudioReference(ref.audio_id);
      this.drawnGrid = undefined;
      this.applyGrid();
      if (!this.analysisRef.steady) this.setStatus("no steady pulse in this track: set a beat grid (Grid)", true);
    } catch (e) {
      this.setStatus(`audio analysis not available yet: ${String(e)}`, true);
    }
  }

  /** The timeline's beats follow the artist's grid; recomputed only when the grid itself changed. */
  private applyGrid(): void {
    const grid = this.doc.audio?.grid ?? null;
    if (grid === this.drawnGrid && this.audioRef) return;
    this.drawnGrid = grid;
    this.audioRef = effectiveReference(this.doc, this.analysisRef);
    if (this.audioRef) this.timeline.setAudio(this.audioRef);
    if (this.gridBar.editing) this.gridBar.refresh();
  }

  private toggleGrid(): void {
    const on = this.gridBar.toggle();
    $("[data-testid=grid-toggle]", this.root).classList.toggle("on", on);
    this.timeline.invalidate();
  }

  // ---- transport helpers ------------------------------------------------------------------------------
  private toggleLoop(): void {
    if (this.transport.loop) this.transport.loop = null;
    else {
      const sel = allClips(this.doc).filter((e) => this.selection.has(e.clip.id));
      if (!sel.length) return toast("Select clips to loop over them");
      this.transport.loop = {
        startS: Math.min(...sel.map((e) => e.clip.start_s)),
        endS: Math.max(...sel.map((e) => e.clip.start_s + e.clip.duration_s)),
      };
    }
    $("[data-testid=loop]", this.root).classList.toggle("on", this.transport.loop !== null);
    this.timeline.invalidate();
  }

  private addMarker(): void {
    const t = Math.round(this.transport.playheadS * 1000) / 1000;
    const markers = this.doc.markers ?? [];
    const label = `M${markers.length + 1}`;
    this.edit(setMarkers(this.doc, [...markers, { t_s: t, label }]), "add marker");
  }

  // ---- keyboard --------------------------------------------------------------------------------------
  private readonly keys = (e: KeyboardEvent): void => {
    const target = e.target as HTMLElement;
    if (target.closest("input, textarea, select, dialog")) return;
    const mod = e.ctrlKey || e.metaKey;
    const k = e.key.toLowerCase();
    const handled = (): void => e.preventDefault();
    if (mod && k === "z" && !e.shiftKey) return handled(), this.undo();
    if ((mod && k === "z" && e.shiftKey) || (mod && k === "y")) return handled(), this.redo();
    if (mod && k === "c") return handled(), void (this.clipboard = copyClips(this.doc, this.selection));
    if (mod && k === "x") {
      handled();
      this.clipboard = copyClips(this.doc, this.selection);
      return this.edit(deleteClips(this.doc, this.selection), "cut clips");
    }
    if (mod && k === "v") {
      handled();
      const r = pasteClips(this.doc, this.clipboard, this.transport.playheadS, () => crypto.randomUUID());
      this.edit(r.doc, "paste clips");
      return this.select(r.ids);
    }
    if (mod && k === "d") {
      handled();
      const r = duplicateClips(this.doc, this.selection, () => crypto.randomUUID());
      this.edit(r.doc, "duplicate clips");
      return this.select(r.ids);
    }
    if (mod && k === "a") return handled(), this.select(allClips(this.doc).map((c) => c.clip.id));
    if (mod) return;
    if (e.key === " ") return handled(), this.transport.toggle();
    if (e.key === "Home") return handled(), this.seek(0);
    if (e.key === "End") return handled(), this.seek(this.doc.duration_s);
    if (e.key === "Delete" || e.key === "Backspace") return handled(), this.edit(deleteClips(this.doc, this.selection), "delete clips");
    if (e.key === "+" || e.key === "=") return handled(), this.timeline.zoomAtPlayhead(1.5);
    if (e.key === "-" || e.key === "_") return handled(), this.timeline.zoomAtPlayhead(1 / 1.5);
    if (k === "s") return handled(), this.toggleSnap();
    if (k === "f") return handled(), this.timeline.zoomToFit();
    if (k === "l") return handled(), this.toggleLoop();
    if (k === "m") return handled(), this.addMarker();
    if (k === "g") return handled(), this.toggleGrid();
    if (k === "t" && this.gridBar.editing) return handled(), this.gridBar.tap(performance.now());
    if (e.key === "Escape") return this.select([]);
  };

  // ---- saving ----------------------------------------------------------------------------------------
  private showSave(s: AutoSaver): void {
    const label: Record<SaveState, string> = { saved: "saved", dirty: "unsaved", saving: "saving…", conflict: "conflict", error: "save failed" };
    const el = $("[data-testid=save-state]", this.root);
    setText(el, s.state === "error" ? `save failed: ${s.lastError}` : label[s.state], `save ${s.state}`);
    const box = $("[data-testid=conflict]", this.root);
    if (box.hidden !== (s.state !== "conflict")) box.hidden = s.state !== "conflict";
    if (s.state !== "conflict" || !s.conflict) return;
    clear(box);
    const theirs = h("button", { "data-testid": "conflict-theirs", text: "Load their version" });
    const mine = h("button", { class: "danger", "data-testid": "conflict-mine", text: "Keep mine (overwrite theirs)" });
    theirs.onclick = () =>
      void s.resolve(false, this.doc).then((doc) => {
        if (!doc) return;
        this.history.reset(doc);
        this.docChanged(true);
      });
    mine.onclick = () =>
      void confirmAction("Overwrite the other version?", `Revision r${s.conflict?.theirRevision} will be replaced by your edits.`, "Overwrite").then((yes) => {
        if (yes) void s.resolve(true, this.doc);
      });
    box.append(h("span", { text: `This project was saved elsewhere (revision r${s.conflict.theirRevision}) while you edited. Your edits are kept here, unsaved.` }), theirs, mine);
  }

  private setStatus(text: string, bad = false): void {
    const el = $("[data-testid=status]", this.root);
    setText(el, text, bad ? "status bad" : "status");
  }

  // ---- steps -----------------------------------------------------------------------------------------
  openAudio(): void {
    new AudioStep($(".modal-host", this.root), this.doc, (doc) => {
      this.edit(doc, "set audio");
      void this.loadAudio();
    });
  }

  openFleet(): void {
    new FleetSetup($(".modal-host", this.root), this.doc, this.viewport, (doc) => {
      this.edit(doc, "fleet setup");
      this.viewport.frame(doc.fleet.area?.points ?? [], false);
    });
  }

  private toggleLive(): void {
    const box = $(".live", this.root);
    box.hidden = !box.hidden;
    $("[data-testid=live-toggle]", this.root).classList.toggle("on", !box.hidden);
    if (box.hidden) this.live.stop();
    else this.live.start();
  }

  // ---- musical time and snapping -----------------------------------------------------------------------
  private showMusicalTime(tS: number): void {
    const r = this.audioRef;
    const off = this.doc.audio?.offset_s ?? 0;
    const tatums = r?.meters?.map((m) => m.subdivision);
    const pos = r ? musicalPosition(tS - off, r.beatsS, r.barsS, tatums) : null;
    setText($("[data-testid=bars-beats]", this.root), formatBarsBeats(pos));
    // Beats a bar and how they divide (6/8 is two beats in three), as the grid or the analysis says.
    const k = r ? r.beatsS.findIndex((t) => t > tS - off) - 1 : -1;
    const inThree = k >= 0 && tatums?.[k] === 3 ? " in 3" : "";
    setText($("[data-testid=tempo]", this.root), pos ? `${pos.bpm.toFixed(1)} BPM · ${pos.beatsPerBar} beats/bar${inThree}` : "");
  }

  private async exportVideo(): Promise<void> {
    try {
      const name = await exportVideo(this.doc, () => this.saver.flush(), (m) => this.setStatus(m));
      this.setStatus(`export: downloaded ${name}`);
    } catch (e) {
      this.setStatus(`export failed: ${e instanceof Error ? e.message : String(e)}`, true);
    }
  }

  /** "Export to…": the show for the tools drone and pyro designers use. */
  private exportSelect(): HTMLSelectElement {
    const sel = h("select", { "data-testid": "export-format", title: "The show in another tool's format" }) as HTMLSelectElement;
    for (const [value, label] of [["", "Export to…"], ["skyc", "Skybrush .skyc"], ["vviz", "Finale 3D .vviz"]] as const) {
      sel.append(h("option", { value, text: label }));
    }
    sel.addEventListener("change", () => {
      const format = sel.value as ExportFormat | "";
      sel.value = "";
      if (format) void this.exportFor(format);
    });
    return sel;
  }

  private async exportFor(format: ExportFormat): Promise<void> {
    try {
      const what = await exportFor(this.doc, format, () => this.saver.flush(), (m) => this.setStatus(m));
      this.setStatus(`export: downloaded ${what}`);
    } catch (e) {
      this.setStatus(`export failed: ${e instanceof Error ? e.message : String(e)}`, true);
    }
  }

  private toggleSnap(): void {
    this.timeline.snapOn = !this.timeline.snapOn;
    const b = $("[data-testid=snap-toggle]", this.root);
    b.classList.toggle("on", this.timeline.snapOn);
    b.setAttribute("aria-pressed", String(this.timeline.snapOn));
    b.textContent = this.timeline.snapOn ? "Snap" : "Snap off";
  }

  private gridSelect(): HTMLSelectElement {
    const sel = h("select", { "data-testid": "snap-grid", title: "What clip edges snap to" });
    for (const g of GRID_CHOICES) sel.append(h("option", { value: g, text: GRID_WORDS[g] ?? g, selected: g === "all" }));
    sel.onchange = () => (this.timeline.grid = sel.value as GridChoice);
    return sel;
  }

  /** During a show the playhead follows the fleet's show time. */
  private followLive(showTimeS: number): void {
    if (!this.transport.playing) this.transport.seek(showTimeS);
    this.timeline.invalidate();
  }

  // ---- for tests and the benchmark ---------------------------------------------------------------------
  viewportPoint(xM: number, yM: number): { x: number; y: number } {
    return this.viewport.project({ x_m: xM, y_m: yM });
  }

  /** Each vessel as drawn at the playhead: where it is on screen, its three zones' colours, its jet. */
  vesselsOnScreen(): { x: number; y: number; jetTop: { x: number; y: number }; rgb: number[]; jetM: number }[] {
    const f = this.frame;
    return Array.from({ length: f.n }, (_, j) => {
      const at = { x_m: f.motion[j * 4] as number, y_m: f.motion[j * 4 + 1] as number };
      const jetM = f.motion[j * 4 + 3] as number;
      return { ...this.viewport.project(at), jetTop: this.viewport.project(at, jetM), rgb: Array.from(f.rgb.subarray(j * 9, j * 9 + 9)), jetM };
    });
  }

  beatTimes(): number[] {
    return this.audioRef?.beatsS.map((t) => t + (this.doc.audio?.offset_s ?? 0)) ?? [];
  }

  /** Every rhythm time a clip edge can snap to [s; show time]. */
  rhythmTimes(): number[] {
    const r = this.audioRef;
    const off = this.doc.audio?.offset_s ?? 0;
    return r ? [...r.beatsS, ...r.barsS, ...r.onsetsS, ...r.sectionsS].map((t) => t + off) : [];
  }

  pxPerS(): number {
    return this.timeline.timeScale.pxPerS;
  }

  seekTo(tS: number): void {
    this.seek(tS);
  }

  refreshPreview(): void {
    this.loader.request(this.doc);
  }

  violatingClipIds(): string[] {
    return [...this.violatingClips().keys()];
  }

  /** How many vessels the 3D view marks as in violation at the playhead. */
  flaggedVessels(): number {
    return this.flagged.size;
  }

  /** Replace the document as if edited (the benchmark loads its show this way). */
  load(doc: Project): void {
    this.edit(doc, "load");
  }

  /** For tests: where a clip sits on screen. */
  clipRect(id: string): DOMRect | null {
    return this.timeline.clipRect(id);
  }

  pointAt(track: Parameters<Timeline["pointAt"]>[0], tS: number): { x: number; y: number } {
    return this.timeline.pointAt(track, tS);
  }
}

export async function confirmDelete(name: string): Promise<boolean> {
  return confirmAction("Delete project?", `“${name}” and its history will be removed.`, "Delete");
}
