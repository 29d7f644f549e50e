/** The beat-grid bar: what a DAW offers to correct a song's grid (bar 1 here, nudge, tempo and meter from a
 *  bar on, tap tempo, a dragged beat, a MIDI tempo map or a click track), stored as the project's GridMap. */

import { api, ok } from "../api/client";
import type { Project } from "../model/doc";
import type { AudioReference } from "../timeline/audio-ref";
import {
  barBeatAt,
  changeFromBar,
  dragBeat,
  gridFromBeats,
  type GridMap,
  maybeDoubled,
  type Meter,
  nudge,
  parseMeter,
  scaleTempo,
  setFirstDownbeat,
  signatureOf,
  SIMPLE_QUARTERS,
  steadyGrid,
  tapTempo,
} from "../timeline/grid";
import { toast } from "../ui/dialog";
import { h } from "../ui/dom";

export interface GridHost {
  doc(): Project;
  analysis(): AudioReference | null;
  /** What the timeline draws now: the analysis with the artist's grid applied (computed once per edit). */
  reference(): AudioReference | null;
  edit(doc: Project, label: string, key?: string): void;
  /** The playhead [s; show time]. */
  playheadS(): number;
}

export const NUDGE_S = 0.01;

export function withGrid(doc: Project, grid: GridMap | null): Project {
  if (!doc.audio) return doc;
  return { ...doc, audio: { ...doc.audio, grid } };
}

export class GridBar {
  readonly el: HTMLElement;
  private taps: number[] = [];
  editing = false;

  constructor(private readonly host: GridHost) {
    const btn = (label: string, testid: string, onClick: () => void, title: string): HTMLButtonElement => {
      const b = h("button", { "data-testid": testid, text: label, title });
      b.onclick = onClick;
      return b;
    };
    const midi = h("input", { type: "file", accept: ".mid,.midi,audio/midi", hidden: true, "data-testid": "grid-midi-file" }) as HTMLInputElement;
    midi.onchange = () => void this.importFile(midi, "midi");
    const click = h("input", { type: "file", accept: "audio/*", hidden: true, "data-testid": "grid-click-file" }) as HTMLInputElement;
    click.onchange = () => void this.importFile(click, "click");
    const bpm = h("input", { type: "number", min: "20", max: "400", step: "0.1", "data-testid": "grid-bpm", title: "Tempo [beats a minute; a 6/8 beat is a dotted quarter]" }) as HTMLInputElement;
    const meter = h("input", { type: "text", size: "4", "data-testid": "grid-meter", title: "Time signature: 3/4, 4/4, 5/4, 6/8, 7/8, 12/8 (a bare 3 is 3/4)" }) as HTMLInputElement;
    const half = btn("½ tempo", "grid-half", () => this.scale(0.5), "Half time: every other beat, bars twice as long (the analysis took a subdivision for the beat)");
    this.el = h(
      "div",
      { class: "grid-bar", "data-testid": "grid-bar", hidden: true },
      h("strong", { text: "Grid" }),
      h("span", { class: "grid-info", "data-testid": "grid-info" }),
      btn("Bar 1 here", "grid-bar1", () => this.barOneHere(), "Put the first downbeat at the playhead"),
      btn("◀ 10 ms", "grid-nudge-left", () => this.nudge(-NUDGE_S), "Move the whole grid earlier"),
      btn("10 ms ▶", "grid-nudge-right", () => this.nudge(NUDGE_S), "Move the whole grid later"),
      bpm,
      h("span", { text: "BPM" }),
      meter,
      btn("From this bar", "grid-change", () => this.changeHere(Number(bpm.value), meter.value), "New tempo and meter from the bar at the playhead"),
      half,
      btn("2× tempo", "grid-double", () => this.scale(2), "Double time: a beat between every two (the analysis took every other beat)"),
      btn("Tap (T)", "grid-tap", () => this.tap(performance.now()), "Tap the beat: the tempo of the bar at the playhead follows"),
      btn("MIDI tempo map…", "grid-midi", () => midi.click(), "Import the tempo map your DAW exports"),
      btn("Click track…", "grid-click", () => click.click(), "Take the grid from a click track of this song"),
      btn("Reset to analysis", "grid-reset", () => this.reset(), "Drop your grid and use the analysis again"),
      midi,
      click,
    );
    this.bpmInput = bpm;
    this.meterInput = meter;
    this.halfButton = half;
  }

  private readonly halfButton: HTMLButtonElement;
  private readonly bpmInput: HTMLInputElement;
  private readonly meterInput: HTMLInputElement;

  toggle(): boolean {
    this.editing = !this.editing;
    this.el.hidden = !this.editing;
    this.refresh();
    return this.editing;
  }

  /** The info line and the inputs follow the grid at the playhead. */
  refresh(): void {
    const ref = this.host.reference();
    const info = this.el.querySelector(".grid-info") as HTMLElement;
    const grid = this.host.doc().audio?.grid;
    const source = grid ? `your grid (${grid.source})` : ref?.steady === false ? "no steady pulse found: set a grid" : "analysis";
    const at = this.trackTime();
    const here = ref ? barBeatAt(ref, at) : null;
    const k = ref ? ref.beatsS.findIndex((t) => t > at) - 1 : -1;
    const local = ref && k >= 0 && k + 1 < ref.beatsS.length ? 60 / (ref.beatsS[k + 1]! - ref.beatsS[k]!) : ref?.tempoBpm ?? 0;
    const meter = this.meterAt(ref, k);
    const doubt = ref !== null && ref.steady !== false && maybeDoubled(ref.tempoBpm, grid != null);
    const hint = doubt ? " · fast: if the beat you tap is half this, use ½ tempo" : "";
    info.textContent = `${source} · ${here ? `bar ${here.bar} beat ${here.beat}` : "before bar 1"} · ${local.toFixed(1)} BPM · ${signatureOf(meter)}${hint}`;
    this.halfButton.classList.toggle("suggest", doubt);
    if (document.activeElement !== this.bpmInput) this.bpmInput.value = local ? local.toFixed(1) : "120";
    if (document.activeElement !== this.meterInput) this.meterInput.value = signatureOf(meter);
  }

  /** The meter of beat k as drawn: the grid's notation, or quarters in the analysis' bar length. */
  private meterAt(ref: AudioReference | null, k: number): Meter {
    if (!ref || k < 0) return SIMPLE_QUARTERS;
    return ref.meters?.[k] ?? { ...SIMPLE_QUARTERS, beatsPerBar: ref.beatsPerBar[k] ?? 4 };
  }

  private trackTime(): number {
    return this.host.playheadS() - (this.host.doc().audio?.offset_s ?? 0);
  }

  private duration(): number {
    const doc = this.host.doc();
    return doc.audio?.duration_s ?? doc.duration_s;
  }

  /** The grid being corrected: the artist's, or one made from the analysis (or a plain 120 BPM 4/4). */
  private current(): GridMap {
    const doc = this.host.doc();
    if (doc.audio?.grid) return doc.audio.grid;
    const a = this.host.analysis();
    if (a && a.steady && a.beatsS.length >= 2) return gridFromBeats(a.beatsS, a.positions, a.beatsPerBar, "analysis", a.meters);
    return steadyGrid(Math.max(0, this.trackTime()), 120, 4);
  }

  private apply(grid: GridMap | null, label: string, key?: string): void {
    const doc = this.host.doc();
    if (!doc.audio) return toast("Add the song's audio first");
    this.host.edit(withGrid(doc, grid), label, key);
    this.refresh();
  }

  barOneHere(): void {
    this.apply(setFirstDownbeat(this.current(), this.duration(), this.trackTime()), "set bar 1");
  }

  nudge(dtS: number): void {
    this.apply(nudge(this.current(), dtS), "nudge grid", "grid-nudge");
  }

  changeHere(bpm: number, signature: string): void {
    const meter = parseMeter(signature);
    if (!(bpm >= 20 && bpm <= 400)) return toast("Tempo 20–400 BPM");
    if (!meter) return toast(`"${signature}" is no time signature: write 3/4, 6/8 or 7/8 (up to 32 beats a bar)`);
    this.apply(changeFromBar(this.current(), this.duration(), this.trackTime(), bpm, meter), "tempo and meter from a bar");
  }

  scale(factor: 2 | 0.5): void {
    const scaled = scaleTempo(this.current(), factor);
    if (!scaled) return toast("That tempo is out of the grid's range (10–400 BPM)");
    this.apply(scaled, factor === 2 ? "double-time grid" : "half-time grid");
  }

  tap(nowMs: number): void {
    if (this.taps.length && nowMs - this.taps.at(-1)! > 2000) this.taps = [];
    this.taps.push(nowMs);
    const bpm = tapTempo(this.taps);
    if (bpm === null) return toast(`tap ${4 - this.taps.length} more`);
    this.bpmInput.value = bpm.toFixed(1);
    this.changeHere(bpm, this.meterInput.value || "4/4");
  }

  /** A beat marker dragged in the audio lane [s; show time]. */
  drag(fromS: number, toS: number, key: string): void {
    const off = this.host.doc().audio?.offset_s ?? 0;
    this.apply(dragBeat(this.current(), this.duration(), fromS - off, toS - off), "drag beat", key);
  }

  reset(): void {
    this.apply(null, "reset grid to analysis");
  }

  private async importFile(input: HTMLInputElement, kind: "midi" | "click"): Promise<void> {
    const file = input.files?.[0];
    input.value = "";
    const audio = this.host.doc().audio;
    if (!file || !audio) return;
    const path = { audio_id: audio.audio_id };
    const url = kind === "midi" ? "/v1/audio/{audio_id}/grid/midi" : "/v1/audio/{audio_id}/grid/click";
    try {
      const res = await api.audio.POST(url, {
        params: { path, query: {} },
        body: (await file.arrayBuffer()) as never,
        bodySerializer: (b: unknown) => b as ArrayBuffer,
        headers: { "Content-Type": "application/octet-stream" },
      });
      this.apply(ok(res), kind === "midi" ? "import MIDI tempo map" : "import click track");
      toast(kind === "midi" ? "Tempo map imported" : "Grid taken from the click track");
    } catch (e) {
      toast(`Refused: ${String(e)}`);
    }
  }
}
