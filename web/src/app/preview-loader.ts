/** Edit → preview: every edit asks the planner for the packed preview of the whole show. The planner
 *  re-renders only what the edit touched and sends only the samples that changed, against the preview held
 *  here. One request is in flight at a time; edits made meanwhile collapse into one follow-up, so a drag
 *  never queues stale work. */

import { ApiError, authHeaders } from "../api/client";
import type { Project } from "../model/doc";
import { PatchMismatch, PreviewBuffer, type PreviewPacked } from "../preview/buffer";

export const PREVIEW_RATE_HZ = 10;

export interface PreviewResult {
  buffer: PreviewBuffer;
  packed: PreviewPacked;
  /** performance.now() of the edit this preview reflects [ms]. */
  editedAtMs: number;
  serverS: number;
  /** performance.now() when the request went out, its body was parsed, and the buffer was built [ms]. */
  sentAtMs: number;
  receivedAtMs: number;
  builtAtMs: number;
}

export class PreviewLoader {
  private busy = false;
  private pending: { doc: Project; editedAtMs: number } | null = null;
  private generation = 0;
  /** The last preview applied: the base the next patch is cut against. */
  private held: PreviewBuffer | null = null;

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
    this.held = null;
  }

  private async run(): Promise<void> {
    this.busy = true;
    while (this.pending) {
      const job = this.pending;
      this.pending = null;
      const gen = this.generation;
      try {
        const base = this.held;
        const sentAtMs = performance.now();
        let packed = await fetchPacked(job.doc, base?.id ?? null);
        const receivedAtMs = performance.now();
        let buffer = gen === this.generation ? this.build(packed, base) : null;
        if (gen === this.generation && buffer === null) {
          packed = await fetchPacked(job.doc, null);
          buffer = new PreviewBuffer(packed);
        }
        if (gen !== this.generation || buffer === null) continue;
        this.held = buffer;
        this.onResult({ buffer, packed, editedAtMs: job.editedAtMs, serverS: packed.elapsed_s, sentAtMs, receivedAtMs, builtAtMs: performance.now() });
      } catch (e) {
        if (gen === this.generation) this.onError(e instanceof Error ? e.message : String(e));
      }
    }
    this.busy = false;
  }

  private build(packed: PreviewPacked, base: PreviewBuffer | null): PreviewBuffer | null {
    try {
      return new PreviewBuffer(packed, base);
    } catch (e) {
      if (e instanceof PatchMismatch) return null; // cut against a preview we no longer hold: fetch it whole
      throw e;
    }
  }
}

/** A raw fetch, not the generated client: the body is megabytes and we want it parsed exactly once. */
async function fetchPacked(doc: Project, baseId: string | null): Promise<PreviewPacked> {
  const res = await fetch("/api/planner/v1/preview/packed", {
    method: "POST",
    headers: { "Content-Type": "application/json", ...authHeaders() },
    body: JSON.stringify({ project: doc, rate_hz: PREVIEW_RATE_HZ, base_preview_id: baseId }),
  });
  const body: unknown = await res.json();
  if (!res.ok) throw new ApiError(res.status, body as ApiError["problem"]);
  return body as PreviewPacked;
}
