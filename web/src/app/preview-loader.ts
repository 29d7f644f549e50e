/** Edit → preview: every edit asks the planner for the packed preview of the whole show (incremental on the
 *  server, so only what changed is re-rendered). One request is in flight at a time; edits made meanwhile
 *  collapse into one follow-up, so a drag never queues stale work. */

import { ApiError, authHeaders } from "../api/client";
import type { Project } from "../model/doc";
import { PreviewBuffer, type PreviewPacked } from "../preview/buffer";

export const PREVIEW_RATE_HZ = 10;

export interface PreviewResult {
  buffer: PreviewBuffer;
  packed: PreviewPacked;
  /** performance.now() of the edit this preview reflects [ms]. */
  editedAtMs: number;
  serverS: number;
}

export class PreviewLoader {
  private busy = false;
  private pending: { doc: Project; editedAtMs: number } | null = null;
  private generation = 0;

  constructor(
    private readonly onResult: (r: PreviewResult) => void,
    private readonly onError: (message: string) => void,
  ) {}

  request(doc: Project, editedAtMs = performance.now()): void {
    this.pending = { doc, editedAtMs };
    if (!this.busy) void this.run();
  }

  /** Drop everything in flight (a project was closed). */
  cancel(): void {
    this.generation++;
    this.pending = null;
  }

  private async run(): Promise<void> {
    this.busy = true;
    while (this.pending) {
      const job = this.pending;
      this.pending = null;
      const gen = this.generation;
      try {
        const packed = await fetchPacked(job.doc);
        if (gen !== this.generation) continue;
        this.onResult({ buffer: new PreviewBuffer(packed), packed, editedAtMs: job.editedAtMs, serverS: packed.elapsed_s });
      } catch (e) {
        if (gen === this.generation) this.onError(e instanceof Error ? e.message : String(e));
      }
    }
    this.busy = false;
  }
}

/** A raw fetch, not the generated client: the body is megabytes and we want it parsed exactly once. */
async function fetchPacked(doc: Project): Promise<PreviewPacked> {
  const res = await fetch("/api/planner/v1/preview/packed", {
    method: "POST",
    headers: { "Content-Type": "application/json", ...authHeaders() },
    body: JSON.stringify({ project: doc, rate_hz: PREVIEW_RATE_HZ }),
  });
  const body: unknown = await res.json();
  if (!res.ok) throw new ApiError(res.status, body as ApiError["problem"]);
  return body as PreviewPacked;
}
