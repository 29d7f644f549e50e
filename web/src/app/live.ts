/** The live fleet: where every vessel is (telemetry SSE) against where it should be, with deviation and
 *  alert badges; and the operator's show flow, every step behind a confirmation. */

import { api, capabilityUrl, ok, type Schemas } from "../api/client";
import type { Project } from "../model/doc";
import type { PreviewBuffer } from "../preview/buffer";
import { confirmAction, toast } from "../ui/dialog";
import { clear, h } from "../ui/dom";
import type { Viewport } from "../view/viewport";

type FleetView = Schemas<"telemetry">["FleetView"];
type VesselView = Schemas<"telemetry">["VesselView"];
type CommandArgs = Schemas<"operator">["CommandRequest"]["args"];
type CommandReport = Schemas<"operator">["CommandReport"];
type LiveState = Schemas<"operator">["LiveState"];
type NextStep = Schemas<"operator">["NextStep"];

/** GPS seconds → a local clock time; GPS runs 18 s ahead of UTC since 2017 (no leap second since). */
const GPS_EPOCH_UNIX_S = 315_964_800;
const GPS_UTC_LEAP_S = 18;
export function gpsClock(gpsS: number): string {
  return new Date((gpsS + GPS_EPOCH_UNIX_S - GPS_UTC_LEAP_S) * 1000).toLocaleTimeString();
}

/** One line per vessel that did not obey, with its reason; "3 of 4 acked" first. */
export function commandSummary(r: CommandReport): string {
  const outcomes = r.outcomes ?? [];
  const acked = outcomes.filter((o) => o.state === "acked").length;
  const target = r.command.target.vessel_id ?? "the fleet";
  const others = outcomes
    .filter((o) => o.state !== "acked")
    .map((o) => `${o.vessel_id} ${o.state === "no_answer" ? "no answer" : o.state}${o.reason ? ` (${o.reason})` : ""}`);
  return `${r.command.kind} → ${target}: ${acked} of ${outcomes.length} acked${others.length ? `; ${others.join("; ")}` : ""}`;
}

export class LivePanel {
  private source: EventSource | null = null;
  private opening = false;
  private contentHash: string | null = null;
  private actual = new Float32Array(0);
  private expected = new Float32Array(0);
  private readonly list: HTMLElement;
  private readonly log: HTMLElement;
  private readonly history: HTMLElement;
  private readonly nextBox: HTMLElement;
  private readonly head: HTMLElement;
  private readonly steps = new Map<string, HTMLButtonElement>();
  /** What failed before reaching the operator service (a compile, the network): kept beside its log. */
  private readonly localLog: { atMs: number; text: string }[] = [];
  private lastState: LiveState | null = null;
  lastView: FleetView | null = null;

  constructor(
    private readonly box: HTMLElement,
    private readonly viewport: Viewport,
    private readonly doc: () => Project,
    private readonly preview: () => PreviewBuffer | null,
    private readonly follow: (showTimeS: number) => void,
    private readonly ensureSaved: () => Promise<void> = async () => undefined,
  ) {
    this.head = h("p", { class: "status", "data-testid": "live-status", text: "not connected" });
    this.list = h("ul", { class: "vessels", "data-testid": "live-vessels" });
    this.log = h("p", { class: "status", "data-testid": "flow-status" });
    this.history = h("ol", { class: "flow-log", "data-testid": "flow-log", reversed: true });
    this.nextBox = h("div", { class: "next-steps", "data-testid": "next-steps" });
    const scenario = h("select", { "data-testid": "sim-scenario" });
    for (const s of ["calm", "lake-moderate", "lagoon-windy"]) scenario.append(h("option", { value: s, text: s }));
    const step = (label: string, testid: string, title: string, detail: string, run: () => Promise<string>): HTMLButtonElement => {
      const b = h("button", { "data-testid": testid, text: label });
      b.onclick = async () => {
        if (!(await confirmAction(title, detail, label))) return;
        b.disabled = true;
        this.say(`${label}…`);
        try {
          this.say(await run());
        } catch (e) {
          this.say(`${label} failed: ${e instanceof Error ? e.message : String(e)}`, true);
        } finally {
          b.disabled = false;
          void this.refresh();
        }
      };
      this.steps.set(testid, b);
      return b;
    };
    box.append(
      h("h3", { text: "Live fleet" }),
      this.head,
      h(
        "div",
        { class: "flow" },
        step("Compile & upload", "flow-upload", "Upload the show to the fleet?", "The saved project is compiled and every online vessel loads it.", () => this.upload()),
        h("label", {}, "SITL ", scenario),
        step("Validate in SITL", "flow-sim", "Fly the show in simulation?", "The whole fleet flies it in SITL; preflight needs a pass.", () => this.sim(scenario.value)),
        step("To start", "flow-to-start", "Send the fleet to the start?", "Every vessel drives to its first pose now.", () => this.toStart()),
        step("Preflight", "flow-preflight", "Run preflight?", "Checks every vessel against the show; nothing moves.", () => this.preflight()),
        step("Arm", "flow-arm", "Arm the fleet?", "Armed vessels start at the next start time they are sent.", () => this.fleetCommand({ kind: "arm", content_hash: this.hash() })),
        step("Start", "flow-start", "Start the show?", "Preflight, arm and start the whole fleet after a 5 s countdown.", () => this.startShow()),
        step("Abort", "flow-abort", "Abort the show?", "Every vessel stops and holds position.", () => this.fleetCommand({ kind: "abort" })),
        step("Hold", "flow-hold", "Hold the fleet?", "Every running vessel stops where it is and keeps station.", () => this.fleetCommand({ kind: "hold" })),
        step("Resume", "flow-resume", "Resume the show?", "Every holding vessel goes on with the show.", () => this.fleetCommand({ kind: "resume" })),
        step("Return to shore", "flow-rts", "Bring every vessel home?", "Every vessel drives to its home point.", () => this.fleetCommand({ kind: "return_to_shore" })),
        step("Upload again", "flow-reupload", "Load the same show again?", "Every vessel loads the show it flew; this clears an abort.", () => this.reupload()),
      ),
      this.nextBox,
      this.log,
      h("details", { class: "flow-history", open: true }, h("summary", { text: "Messages" }), this.history),
      this.list,
    );
  }

  /** The flow's state from the operator service: the show the fleet holds, what can be done now and the
   *  log of every step, so a reload or a second operator's browser shows the truth. */
  async refresh(): Promise<void> {
    let state: LiveState;
    try {
      state = ok(await api.operator.GET("/v1/live"));
    } catch (e) {
      this.say(`live state unavailable: ${e instanceof Error ? e.message : String(e)}`, true);
      return;
    }
    if (state.content_hash) this.contentHash = state.content_hash;
    this.box.dataset["contentHash"] = state.content_hash ?? "";
    this.lastState = state;
    this.renderNext(state.next_steps ?? []);
    this.renderHistory(state);
  }

  private renderNext(steps: readonly NextStep[]): void {
    clear(this.nextBox);
    if (!steps.length) return;
    this.nextBox.append(h("span", { class: "label", text: "Now: " }));
    for (const s of steps) {
      const target = NEXT_BUTTON[s.action];
      const b = h("button", { class: "mini next", "data-testid": `next-${s.action}`, text: s.label, title: s.why });
      b.onclick = () => (target ? this.steps.get(target)?.click() : undefined);
      this.nextBox.append(b, h("span", { class: "why", text: ` ${s.why}. ` }));
    }
  }

  private renderHistory(state: LiveState | null): void {
    clear(this.history);
    const rows = [
      ...(state?.log ?? []).map((s) => ({ atMs: (s.at_gps_s + GPS_EPOCH_UNIX_S - GPS_UTC_LEAP_S) * 1000, ok: s.ok, text: `${s.step}: ${s.summary}` })),
      ...this.localLog.map((l) => ({ atMs: l.atMs, ok: false, text: l.text })),
    ].sort((a, b) => b.atMs - a.atMs);
    for (const row of rows) {
      const li = h("li", { class: row.ok ? "ok" : "bad", "data-testid": "flow-log-entry" });
      li.append(h("time", { text: new Date(row.atMs).toLocaleTimeString() }), h("span", { text: ` ${row.text}` }));
      this.history.append(li);
    }
  }

  private hash(): string {
    if (!this.contentHash) throw new Error("no show is on the fleet yet: Compile & upload first");
    return this.contentHash;
  }

  private say(text: string, bad = false): void {
    this.log.textContent = text;
    this.log.classList.toggle("bad", bad);
    if (bad) {
      toast(text, "error");
      this.localLog.push({ atMs: Date.now(), text });
      this.renderHistory(this.lastState);
    }
  }

  start(): void {
    if (this.source || this.opening) return;
    this.opening = true;
    void this.refresh();
    void capabilityUrl("telemetry", "/v1/fleet/stream")
      .then((url) => {
        if (!this.opening) return; // stopped while the link was on its way
        this.source = new EventSource(url);
        this.source.addEventListener("fleet", (e) => this.onView(JSON.parse((e as MessageEvent<string>).data) as FleetView));
        this.source.onerror = () => (this.head.textContent = "reconnecting…");
      })
      .catch((e: unknown) => this.say(`live view unavailable: ${String(e)}`, true))
      .finally(() => (this.opening = false));
  }

  stop(): void {
    this.opening = false;
    this.source?.close();
    this.source = null;
    this.viewport.drawActual(this.actual, this.expected, 0);
  }

  private onView(view: FleetView): void {
    this.lastView = view;
    const vs = view.vessels;
    if (this.actual.length < vs.length * 2) {
      this.actual = new Float32Array(vs.length * 2);
      this.expected = new Float32Array(vs.length * 2);
    }
    let n = 0;
    const times: number[] = [];
    for (const v of vs) {
      const s = v.telemetry?.state;
      if (!s) continue;
      this.actual[n * 2] = s.x_m;
      this.actual[n * 2 + 1] = s.y_m;
      this.expected[n * 2] = v.deviation?.expected_x_m ?? NaN;
      this.expected[n * 2 + 1] = v.deviation?.expected_y_m ?? NaN;
      if (v.telemetry?.show_time_s != null) times.push(v.telemetry.show_time_s);
      n++;
    }
    this.viewport.drawActual(this.actual, this.expected, n);
    const online = vs.filter((v) => v.status?.availability === "online").length;
    const active = view.active_show ? ` · show ${view.active_show.content_hash.slice(0, 8)}` : "";
    this.head.textContent = `${vs.length} vessel(s), ${online} online${active}`;
    if (this.box.dataset["positions"] !== String(n)) this.box.dataset["positions"] = String(n);
    if (times.length) this.follow(times.sort((a, b) => a - b)[Math.floor(times.length / 2)] as number);
    this.renderList(vs);
    // The next steps follow the boats' modes: ask the operator again whenever a mode changes.
    const modes = vs.map((v) => `${v.vessel_id}:${v.telemetry?.mode ?? v.status?.mode ?? ""}`).join(",");
    if (modes !== this.modesSeen) {
      this.modesSeen = modes;
      void this.refresh();
    }
  }

  private modesSeen = "";

  private renderList(vs: readonly VesselView[]): void {
    clear(this.list);
    for (const v of vs) {
      const dev = v.deviation ? `${(v.deviation.position_m * 100).toFixed(0)} cm` : "—";
      const mode = v.telemetry?.mode ?? v.status?.mode ?? v.status?.availability ?? "?";
      const off = h("button", { class: "mini", text: "lights off", "data-testid": `lights-off-${v.vessel_id}` });
      off.onclick = async () => {
        if (!(await confirmAction(`Lights off on ${v.vessel_id}?`, "Its three light zones go dark until lights on.", "Lights off"))) return;
        try {
          this.say(await this.command(v.vessel_id, { kind: "lights_off" }));
        } catch (e) {
          this.say(String(e), true);
        }
      };
      const badges = (v.flags ?? []).map((f) => h("span", { class: "badge alert", text: f }));
      const devBadge = h("span", { class: `badge ${v.deviation && v.deviation.position_m > 0.5 ? "alert" : "ok"}`, text: dev });
      this.list.append(h("li", { "data-testid": "live-vessel", "data-vessel": v.vessel_id }, h("strong", { text: v.vessel_id }), h("span", { text: ` ${mode} ` }), devBadge, ...badges, off));
    }
  }

  // ---- the show flow ---------------------------------------------------------------------------------
  private async upload(): Promise<string> {
    await this.ensureSaved();
    const job = ok(await api.planner.POST("/v1/compile", { body: { project_id: this.doc().id } }));
    let status = job;
    while (status.state !== "done" && status.state !== "failed") {
      await new Promise((r) => setTimeout(r, 250));
      status = ok(await api.planner.GET("/v1/jobs/{job_id}", { params: { path: { job_id: job.job_id } } }));
    }
    if (status.state === "failed") throw new Error(status.message ?? "the compile failed");
    const outcome = ok(await api.planner.GET("/v1/jobs/{job_id}/result", { params: { path: { job_id: job.job_id } } }));
    this.contentHash = outcome.content_hash;
    const rep = ok(await api.operator.POST("/v1/upload", { body: { content_hash: outcome.content_hash } }));
    const loaded = rep.vessels.filter((v) => v.ok).length;
    return `show ${outcome.content_hash.slice(0, 8)} on ${loaded}/${rep.vessels.length} vessel(s)${rep.ok ? "" : " — some did not load it"}`;
  }

  private async sim(scenario: string): Promise<string> {
    let job = ok(await api.operator.POST("/v1/sim-jobs", { body: { content_hash: this.hash(), scenario } }));
    while (job.state === "queued" || job.state === "running") {
      this.say(`SITL validation ${job.state}…`);
      job = ok(await api.operator.GET("/v1/sim-jobs/{job_id}", { params: { path: { job_id: job.job_id }, query: { wait_s: 10 } } }));
    }
    if (job.state === "failed" || !job.result) throw new Error(job.error ?? "the simulation failed");
    const r = job.result;
    const flown = `SITL ${r.passed ? "passed" : "FAILED"}: max deviation ${r.max_deviation_m.toPrecision(3)} m, min separation ${r.min_separation_m == null ? "none (one vessel)" : `${r.min_separation_m.toPrecision(3)} m`}`;
    const p = r.planned;
    const show = p ? `; the show: max speed ${p.max_speed_mps.toPrecision(3)} m/s, max accel ${p.max_accel_mps2.toPrecision(3)} m/s², closest ${p.min_separation_m?.toPrecision(3) ?? "—"} m` : "";
    const why = r.reasons?.length ? ` (${r.reasons.slice(0, 3).join("; ")})` : "";
    return flown + show + why;
  }

  private async toStart(): Promise<string> {
    const r = ok(await api.operator.POST("/v1/to-start", { body: { content_hash: this.hash() } }));
    return `to start: ${r.accepted.length} vessel(s) moving, arrive in ${(r.arrive_gps_time_s - r.depart_gps_time_s).toFixed(0)} s${r.refused?.length ? `; refused: ${r.refused.join(", ")}` : ""}`;
  }

  private async preflight(): Promise<string> {
    const r = ok(await api.operator.POST("/v1/preflight", { body: { content_hash: this.hash() } }));
    const bad = r.checks.filter((c) => !c.ok);
    return r.ok ? `preflight passed (${r.checks.length} checks)` : `preflight failed: ${bad.slice(0, 4).map((c) => `${c.vessel_id ?? "show"} ${c.name}: ${c.detail}`).join("; ")}`;
  }

  private async startShow(): Promise<string> {
    const r = await api.operator.POST("/v1/start", { body: { content_hash: this.hash(), countdown_s: 5 } });
    const rep = ok(r);
    return `started: ${rep.accepted.length} vessel(s) at GPS ${rep.start_gps_time_s.toFixed(1)}`;
  }

  private async fleetCommand(args: CommandArgs): Promise<string> {
    return this.command(null, args);
  }

  private async command(vesselId: string | null, args: CommandArgs): Promise<string> {
    const r = ok(await api.operator.POST("/v1/commands", { body: { vessel_id: vesselId, args }, params: { query: { wait_s: 5 } } }));
    return commandSummary(r);
  }

  private async reupload(): Promise<string> {
    const rep = ok(await api.operator.POST("/v1/upload", { body: { content_hash: this.hash() } }));
    const loaded = rep.vessels.filter((v) => v.ok).length;
    const bad = rep.vessels.filter((v) => !v.ok).map((v) => `${v.vessel_id}: ${v.reason ?? v.result ?? "no answer"}`);
    return `show ${rep.content_hash.slice(0, 8)} on ${loaded}/${rep.vessels.length} vessel(s)${bad.length ? `; not loaded: ${bad.join("; ")}` : ""}`;
  }
}

/** Which of the panel's step buttons each next step presses (the button asks for confirmation itself). */
const NEXT_BUTTON: Record<NextStep["action"], string> = {
  upload: "flow-upload",
  reupload: "flow-reupload",
  sim: "flow-sim",
  "to-start": "flow-to-start",
  preflight: "flow-preflight",
  start: "flow-start",
  hold: "flow-hold",
  resume: "flow-resume",
  abort: "flow-abort",
  rts: "flow-rts",
};
