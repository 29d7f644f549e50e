/** The project list: reopen a project, or create one (then the audio and fleet steps follow). */

import { api, apiToken, ok, setApiToken } from "../api/client";
import type { Project } from "../model/doc";
import { clear, h } from "../ui/dom";
import { importFiles } from "./import-paths";
import { createProject } from "./store";

export async function renderHome(host: HTMLElement, open: (id: string, fresh: boolean) => void): Promise<void> {
  clear(host);
  const list = h("ul", { class: "projects", "data-testid": "project-list" });
  const name = h("input", { type: "text", placeholder: "Song title", "data-testid": "new-name", required: true });
  const count = h("input", { type: "number", min: 1, max: 2000, value: 12, "data-testid": "new-count" });
  const duration = h("input", { type: "number", min: 1, max: 7200, value: 180, "data-testid": "new-duration" });
  const create = h("button", { class: "primary", "data-testid": "create", text: "Create project" });
  const err = h("p", { class: "status bad", "data-testid": "home-error" });
  const token = h("input", { type: "password", placeholder: "API token (printed by wow up)", value: apiToken() ?? "", "data-testid": "token" });
  token.onchange = () => setApiToken(token.value.trim());
  create.onclick = async () => {
    if (!name.value.trim()) return void (err.textContent = "give the project a name");
    const doc: Project = {
      id: crypto.randomUUID(),
      name: name.value.trim(),
      duration_s: Number(duration.value) || 180,
      fleet: { vessel_count: Math.max(1, Math.round(Number(count.value) || 12)) },
    };
    try {
      await createProject(doc);
      open(doc.id, true);
    } catch (e) {
      err.textContent = e instanceof Error ? e.message : String(e);
    }
  };
  host.append(
    h(
      "div",
      { class: "home" },
      h("h1", { text: "Way of Water Studio" }),
      h("section", { class: "panel" }, h("h3", { text: "New project" }), h("div", { class: "row" }, name, h("label", {}, "vessels ", count), h("label", {}, "length [s] ", duration), create), err),
      importSection(open),
      h("section", { class: "panel" }, h("h3", { text: "Projects" }), list),
      apiToken() ? null : h("section", { class: "panel" }, h("h3", { text: "Sign in" }), token),
    ),
  );
  try {
    const projects = ok(await api.showstore.GET("/v1/projects")).projects;
    if (!projects.length) list.append(h("li", { class: "empty", text: "No projects yet." }));
    for (const p of [...projects].sort((a, b) => b.updated_at.localeCompare(a.updated_at))) {
      const a = h("a", { href: `#/p/${p.id}`, "data-testid": "project-link", text: p.name });
      list.append(h("li", {}, a, h("span", { class: "meta", text: ` r${p.revision} · ${new Date(p.updated_at).toLocaleString()}` })));
    }
  } catch (e) {
    err.textContent = `the show store did not answer: ${e instanceof Error ? e.message : String(e)}`;
  }
}

/** Paths planned in another tool: a Skybrush .skyc, or one CSV per vehicle, become a new project. */
function importSection(open: (id: string, fresh: boolean) => void): HTMLElement {
  const input = h("input", { type: "file", accept: ".skyc,.csv", multiple: true, "data-testid": "import-files" });
  const say = h("p", { class: "status", "data-testid": "import-status" });
  input.onchange = async () => {
    const files = [...(input.files ?? [])];
    input.value = "";
    say.className = "status";
    say.textContent = `importing ${files.map((f) => f.name).join(", ")} …`;
    try {
      const done = await importFiles(files);
      const doc: Project = { ...done.project, id: crypto.randomUUID() };
      await createProject(doc);
      say.textContent = `imported ${doc.fleet.vessel_count} vessels, ${doc.duration_s} s: ${(done.notes ?? []).join("; ")}`;
      const go = h("button", { class: "primary", "data-testid": "import-open", text: `Open ${doc.name}` });
      go.onclick = () => open(doc.id, false);
      say.append(" ", go);
    } catch (e) {
      say.className = "status bad";
      say.textContent = `import refused: ${e instanceof Error ? e.message : String(e)}`;
    }
  };
  const hint = "A Skybrush .skyc show, or one CSV per vehicle (t,x,y in seconds and metres, local ENU)";
  return h("section", { class: "panel" }, h("h3", { text: "Import paths" }), h("label", { title: hint }, "from .skyc or CSV ", input), say);
}
