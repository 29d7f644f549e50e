/** The project as saved in the show store: autosave with compare-and-set on the revision (If-Match), so a
 *  save from another tab is reported as a conflict and never silently overwritten. */

import { api, ApiError, ok } from "../api/client";
import type { Project } from "../model/doc";

export type SaveState = "saved" | "dirty" | "saving" | "conflict" | "error";

export interface Conflict {
  theirs: Project;
  theirRevision: number;
}

const revisionOf = (etag: string | null): number => Number(/r(\d+)/.exec(etag ?? "")?.[1] ?? 0);

export async function loadProject(id: string): Promise<{ doc: Project; revision: number }> {
  const r = await api.showstore.GET("/v1/projects/{project_id}", { params: { path: { project_id: id } } });
  return { doc: ok(r) as unknown as Project, revision: revisionOf(r.response.headers.get("ETag")) };
}

export async function createProject(doc: Project): Promise<number> {
  const r = await api.showstore.POST("/v1/projects", { body: doc });
  ok(r);
  return revisionOf(r.response.headers.get("ETag"));
}

export class AutoSaver {
  state: SaveState = "saved";
  conflict: Conflict | null = null;
  lastError = "";
  private timer: ReturnType<typeof setTimeout> | null = null;
  private inFlight: Promise<void> | null = null;
  private latest: Project | null = null;

  constructor(
    private revision: number,
    private readonly onState: (s: AutoSaver) => void,
    private readonly delayMs = 400,
  ) {}

  get currentRevision(): number {
    return this.revision;
  }

  /** Queue the document for saving; edits in quick succession are one save. */
  schedule(doc: Project): void {
    this.latest = doc;
    if (this.state === "conflict") return; // waits for the user's choice
    this.set("dirty");
    if (this.timer) clearTimeout(this.timer);
    this.timer = setTimeout(() => void this.flush(), this.delayMs);
  }

  async flush(): Promise<void> {
    if (this.timer) clearTimeout(this.timer);
    this.timer = null;
    if (this.inFlight) await this.inFlight;
    const doc = this.latest;
    if (!doc || this.state === "conflict") return;
    this.latest = null;
    this.inFlight = this.put(doc);
    await this.inFlight;
    this.inFlight = null;
    if (this.latest && (this.state as SaveState) !== "conflict") await this.flush();
  }

  private async put(doc: Project): Promise<void> {
    this.set("saving");
    const r = await api.showstore.PUT("/v1/projects/{project_id}", {
      params: { path: { project_id: doc.id }, header: { "if-match": `"r${this.revision}"` } },
      body: doc,
    });
    if (r.response.status === 412) {
      const theirs = await loadProject(doc.id);
      this.latest = doc;
      this.conflict = { theirs: theirs.doc, theirRevision: theirs.revision };
      this.set("conflict");
      return;
    }
    try {
      ok(r);
      this.revision = revisionOf(r.response.headers.get("ETag"));
      this.set(this.latest ? "dirty" : "saved");
    } catch (e) {
      this.lastError = e instanceof ApiError ? e.message : String(e);
      this.latest = this.latest ?? doc;
      this.set("error");
    }
  }

  /** The user chose: keep theirs (returned, to load) or overwrite with mine (saved on their revision). */
  async resolve(keepMine: boolean, mine: Project): Promise<Project | null> {
    const c = this.conflict;
    if (!c) return null;
    this.conflict = null;
    this.revision = c.theirRevision;
    if (keepMine) {
      this.state = "dirty";
      this.latest = mine;
      await this.flush();
      return null;
    }
    this.latest = null;
    this.set("saved");
    return c.theirs;
  }

  private set(s: SaveState): void {
    this.state = s;
    this.onState(this);
  }
}
