/** "Import": a Skybrush .skyc, or one CSV per vehicle (t,x,y[,z]), as a new project whose Motion clip holds
 *  the imported paths. The planner converts and refuses, with the reason; the Studio only picks files. */

import { api, ApiError, authHeaders, ok } from "../api/client";
import type { Project } from "../model/doc";

/** The planner's ImportedProject. */
export interface Imported {
  project: Project;
  notes?: string[];
  music_filename?: string | null;
}

export async function importFiles(files: File[]): Promise<Imported> {
  const skyc = files.filter((f) => f.name.toLowerCase().endsWith(".skyc"));
  const csv = files.filter((f) => f.name.toLowerCase().endsWith(".csv"));
  if (!files.length || skyc.length + csv.length !== files.length) {
    throw new Error("choose one .skyc file, or CSV files (one per vehicle)");
  }
  if (skyc.length > 1 || (skyc.length && csv.length)) throw new Error("import one .skyc file at a time");
  const first = skyc[0];
  if (first) return postSkyc(first);
  const texts = Object.fromEntries(await Promise.all(csv.map(async (f) => [f.name, await f.text()] as const)));
  return ok(await api.planner.POST("/v1/import/csv", { body: { files: texts } })) as unknown as Imported;
}

async function postSkyc(file: File): Promise<Imported> {
  const url = `${location.origin}/api/planner/v1/import/skyc?filename=${encodeURIComponent(file.name)}`;
  const resp = await fetch(url, { method: "POST", headers: { ...authHeaders(), "Content-Type": "application/zip" }, body: file });
  const body: unknown = await resp.json().catch(() => ({ title: resp.statusText }));
  if (!resp.ok) throw new ApiError(resp.status, body as ConstructorParameters<typeof ApiError>[1]);
  return body as Imported;
}
