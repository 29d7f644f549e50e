/** The project's first steps: the master audio (upload with progress, then the analysis status) and the
 *  fleet (count, hull, limits from proto's FleetConfig schema, and the show area drawn on the water). */

import { api, ok } from "../api/client";
import { uploadAudio, type AudioInfo } from "../api/upload";
import { allClips, type FleetConfig, type Point2, type Project } from "../model/doc";
import { renderForm } from "../panel/form";
import { fleetSchema, withDefaults, type JSONSchema } from "../panel/schema";
import { h } from "../ui/dom";
import type { Viewport } from "../view/viewport";

function modal(host: HTMLElement, title: string, testid: string): { box: HTMLElement; close: () => void } {
  const close = h("button", { class: "mini", text: "✕", "data-testid": `${testid}-close` });
  const box = h("section", { class: "panel step", "data-testid": testid }, h("header", {}, h("span", { class: "title", text: title }), close));
  host.querySelector(`[data-testid=${testid}]`)?.remove();
  host.append(box);
  const done = (): void => box.remove();
  close.onclick = done;
  return { box, close: done };
}

export class AudioStep {
  constructor(host: HTMLElement, doc: Project, onAudio: (doc: Project) => void) {
    const { box, close } = modal(host, "Master audio", "audio-step");
    const input = h("input", { type: "file", accept: "audio/*,.wav,.flac,.aif,.aiff,.caf,.w64,.ogg,.mp3,.m4a", "data-testid": "audio-file" });
    const bar = h("progress", { max: 1, value: 0, "data-testid": "upload-progress" });
    const status = h("p", { class: "status", "data-testid": "analysis-status", text: doc.audio ? `current: ${doc.audio.filename || doc.audio.audio_id.slice(0, 12)}` : "no audio yet" });
    box.append(h("p", { text: "WAV, FLAC, AIFF, CAF, OGG, MP3 or M4A. The audio service analyses beats, onsets, sections and bands." }), input, bar, status);
    input.onchange = async () => {
      const file = input.files?.[0];
      if (!file) return;
      try {
        status.textContent = "uploading…";
        const info = await uploadAudio(file, (f) => {
          bar.value = f;
          status.textContent = `uploading ${Math.round(f * 100)} %`;
        });
        bar.value = 1;
        const ready = await waitForAnalysis(info.audio_id, (i) => {
          status.textContent = `analysis: ${i.status} ${Math.round((i.progress ?? 0) * 100)} %`;
        });
        status.textContent = `analysis: ready · ${ready.tempo_bpm?.toFixed(1) ?? "?"} BPM · ${ready.duration_s.toFixed(1)} s`;
        onAudio(withAudio(doc, ready));
        setTimeout(close, 600);
      } catch (e) {
        status.textContent = `failed: ${e instanceof Error ? e.message : String(e)}`;
        status.classList.add("bad");
      }
    };
  }
}

async function waitForAnalysis(audioId: string, onInfo: (i: AudioInfo) => void): Promise<AudioInfo> {
  for (;;) {
    const info = ok(await api.audio.GET("/v1/audio/{audio_id}", { params: { path: { audio_id: audioId } } }));
    onInfo(info);
    if (info.status === "ready") return info;
    if (info.status === "failed") throw new Error(info.error ?? "the analysis failed");
    await new Promise((r) => setTimeout(r, 400));
  }
}

/** The show runs as long as the song, unless clips already run past it. */
export function withAudio(doc: Project, info: AudioInfo): Project {
  const lastEnd = Math.max(0, ...allClips(doc).map((e) => e.clip.start_s + e.clip.duration_s));
  const duration = Math.max(lastEnd, Math.round(info.duration_s * 100) / 100);
  return {
    ...doc,
    duration_s: duration,
    audio: { audio_id: info.audio_id, filename: info.filename, duration_s: info.duration_s, sample_rate_hz: info.sample_rate_hz, offset_s: 0 },
  };
}

/** FleetConfig without what the setup edits another way (area) or not here (origin, vessel constants). */
function editableFleet(): JSONSchema {
  const s = fleetSchema();
  const props = { ...(s.properties ?? {}) };
  delete props["area"];
  delete props["origin"];
  delete props["vessel"];
  delete props["effects"]; // actuator calibration: set at the dock, not while drawing the area
  return { ...s, properties: props };
}

export class FleetSetup {
  private fleet: FleetConfig;
  private draft: Point2[] = [];
  private drawing = false;

  constructor(
    host: HTMLElement,
    doc: Project,
    private readonly viewport: Viewport,
    onApply: (doc: Project) => void,
  ) {
    this.fleet = withDefaults(fleetSchema(), doc.fleet) as FleetConfig;
    const { box, close } = modal(host, "Fleet setup", "fleet-step");
    const form = h("div", { class: "form" });
    const schema = editableFleet();
    const redraw = (): void =>
      renderForm(form, schema, this.fleet, (v, structural) => {
        // The area is drawn on the water, not in the form: keep the one drawn since the form was built.
        this.fleet = { ...(v as FleetConfig), area: this.fleet.area };
        if (structural) redraw();
      });
    redraw();
    const info = h("p", { class: "status", "data-testid": "area-info" });
    const showInfo = (): void => {
      const pts = this.fleet.area?.points ?? [];
      info.textContent = this.drawing ? `drawing: ${this.draft.length} point(s) — click on the water, then Finish` : `show area: ${pts.length} vertices, ${polygonArea(pts).toFixed(0)} m²`;
    };
    const draw = h("button", { "data-testid": "draw-area", text: "Draw area" });
    const finish = h("button", { "data-testid": "finish-area", text: "Finish area", disabled: true });
    const apply = h("button", { class: "primary", "data-testid": "fleet-apply", text: "Apply" });
    const canvas = viewport.renderer.domElement;
    const click = (e: MouseEvent): void => {
      if (!this.drawing) return;
      const p = viewport.pick(e.clientX, e.clientY);
      if (!p) return;
      this.draft.push(p);
      viewport.setDraft(this.draft);
      finish.disabled = this.draft.length < 3;
      showInfo();
    };
    canvas.addEventListener("click", click);
    draw.onclick = () => {
      this.drawing = true;
      this.draft = [];
      viewport.setDraft([]);
      viewport.frame(this.fleet.area?.points ?? [], true);
      showInfo();
    };
    finish.onclick = () => {
      if (this.draft.length < 3 || Math.abs(polygonArea(this.draft)) < 1) return;
      this.fleet = { ...this.fleet, area: { points: this.draft } };
      this.drawing = false;
      viewport.setDraft([]);
      viewport.setArea(this.draft, this.fleet.limits?.area_margin_m ?? 1);
      finish.disabled = true;
      showInfo();
    };
    apply.onclick = () => {
      canvas.removeEventListener("click", click);
      viewport.setDraft([]);
      onApply({ ...doc, fleet: { ...doc.fleet, ...this.fleet } });
      close();
    };
    box.append(form, h("div", { class: "row" }, draw, finish), info, h("div", { class: "row" }, apply));
    showInfo();
  }
}

export function polygonArea(pts: readonly Point2[]): number {
  let a = 0;
  for (let i = 0; i < pts.length; i++) {
    const p = pts[i] as Point2;
    const q = pts[(i + 1) % pts.length] as Point2;
    a += p.x_m * q.y_m - q.x_m * p.y_m;
  }
  return Math.abs(a) / 2;
}
