/** Typed clients for every service through the gateway (/api/<service>/), generated from their OpenAPI
 *  documents. Every call carries the API token the Studio was opened with (reads need one too); what a
 *  browser fetches without headers (the <audio> element, the telemetry EventSource) uses a capability
 *  link minted for that one path (`capabilityUrl`). */

import createClient, { type Middleware } from "openapi-fetch";
import type { paths as AudioPaths } from "./gen/audio";
import type { paths as OperatorPaths } from "./gen/operator";
import type { paths as PlannerPaths } from "./gen/planner";
import type { paths as ShowstorePaths } from "./gen/showstore";
import type { paths as TelemetryPaths } from "./gen/telemetry";

const TOKEN_KEY = "wow.apiToken";

/** Take `#token=…` from the address (what `wow up` prints), keep it, and clear it from the address bar. */
export function adoptTokenFromUrl(loc: Location = window.location): void {
  const m = /(?:^|[#&])token=([^&]+)/.exec(loc.hash);
  if (!m || !m[1]) return;
  localStorage.setItem(TOKEN_KEY, decodeURIComponent(m[1]));
  history.replaceState(null, "", loc.pathname + loc.search);
}

export function apiToken(): string | null {
  return localStorage.getItem(TOKEN_KEY);
}

export function setApiToken(token: string): void {
  localStorage.setItem(TOKEN_KEY, token);
}

export function authHeaders(): Record<string, string> {
  const t = apiToken();
  return t ? { Authorization: `Bearer ${t}` } : {};
}

const auth: Middleware = {
  onRequest({ request }) {
    const t = apiToken();
    if (t && !request.headers.has("Authorization")) {
      request.headers.set("Authorization", `Bearer ${t}`);
    }
    return request;
  },
};

function client<P extends object>(service: string) {
  const c = createClient<P>({ baseUrl: `${location.origin}/api/${service}` });
  c.use(auth);
  return c;
}

export const api = {
  audio: client<AudioPaths>("audio"),
  planner: client<PlannerPaths>("planner"),
  showstore: client<ShowstorePaths>("showstore"),
  telemetry: client<TelemetryPaths>("telemetry"),
  operator: client<OperatorPaths>("operator"),
};

export type Schemas<S extends "audio" | "planner" | "showstore" | "telemetry" | "operator"> = {
  audio: import("./gen/audio").components["schemas"];
  planner: import("./gen/planner").components["schemas"];
  showstore: import("./gen/showstore").components["schemas"];
  telemetry: import("./gen/telemetry").components["schemas"];
  operator: import("./gen/operator").components["schemas"];
}[S];

/** A problem+json answer, readable in one line. */
export class ApiError extends Error {
  constructor(
    readonly status: number,
    readonly problem: { title?: string; detail?: string | null; errors?: { pointer: string; msg: string }[] | null },
  ) {
    const where = problem.errors?.map((e) => `${e.pointer}: ${e.msg}`).join("; ");
    super(`${status} ${problem.title ?? "error"}${problem.detail ? `: ${problem.detail}` : ""}${where ? ` (${where})` : ""}`);
  }
}

/** Unwrap an openapi-fetch result, throwing ApiError on a problem. */
export function ok<T>(r: { data?: T; error?: unknown; response: Response }): T {
  if (r.error !== undefined || r.data === undefined) {
    throw new ApiError(r.response.status, (r.error ?? {}) as ApiError["problem"]);
  }
  return r.data;
}

/** A time-limited link to GET one of a service's paths without a header, e.g.
 *  `capabilityUrl("audio", "/v1/audio/<id>/file")` → `/api/audio/v1/audio/<id>/file?cap=…`. */
export async function capabilityUrl(service: string, path: string, ttlS = 6 * 3600): Promise<string> {
  const res = await fetch(`/api/${service}/v1/links`, {
    method: "POST",
    headers: { "Content-Type": "application/json", ...authHeaders() },
    body: JSON.stringify({ path, ttl_s: ttlS }),
  });
  if (!res.ok) throw new ApiError(res.status, (await res.json().catch(() => ({}))) as ApiError["problem"]);
  const link = (await res.json()) as { url: string };
  return `/api/${service}${link.url}`;
}
