/** The Studio's entry: sign in from the URL, then route between the project list and a project. */

import { adoptTokenFromUrl } from "./api/client";
import { renderHome } from "./app/home";
import { loadProject } from "./app/store";
import { Studio } from "./app/studio";
import { $ } from "./ui/dom";
import "./styles.css";

declare global {
  interface Window {
    __wow?: { studio: Studio | null };
  }
}

adoptTokenFromUrl();
const host = $("#app");
let studio: Studio | null = null;
window.__wow = { studio: null };

async function route(): Promise<void> {
  const m = /^#\/p\/([0-9a-f-]{36})(\?new)?$/.exec(location.hash);
  studio?.destroy();
  studio = null;
  window.__wow = { studio: null };
  if (!m || !m[1]) return renderHome(host, (id, fresh) => (location.hash = `#/p/${id}${fresh ? "?new" : ""}`));
  try {
    const { doc, revision } = await loadProject(m[1]);
    studio = new Studio(host, doc, revision, () => (location.hash = ""));
    window.__wow = { studio };
    if (m[2]) studio.openAudio();
  } catch (e) {
    host.textContent = `Could not open the project: ${e instanceof Error ? e.message : String(e)}`;
  }
}

window.addEventListener("hashchange", () => void route());
void route();
