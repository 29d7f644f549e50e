"""The Studio (issue 8), in headless Debian chromium with software WebGL (SwiftShader), against `wow up`:

- Edit → preview for a 24-vessel, 5-minute show (goal ≤ 300 ms): a motion clip's parameter changed the way
  the panel changes it (a new value every time, so the planner really re-renders), timed in the page from
  the edit to the first frame drawn with the new preview, with where the time went.
  Reference: the same edit fetched as the plain JSON preview (`POST /v1/preview`, nested lists) and parsed.
- Viewport frame rate with 200 vessels playing: our merged drawing (each part's copies in one buffer, one
  draw call a part) against the same parts as three.js InstancedMesh (`?layer=instanced`), the approach
  three.js documents for many copies of a mesh. Both sides draw the same triangles and impostors, in the same
  page, after the same 2 s of play, five one-second readings each, interleaved.
"""

from __future__ import annotations

import statistics
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import httpx
from wow_cli.stack.credentials import load_or_create

from bench.common import report
from bench.compile import bench_project
from tests.support.browser import chromium
from tests.support.stack import wow_up

EDITS = 20


@contextmanager
def stack() -> Iterator[tuple[str, str]]:
    with tempfile.TemporaryDirectory() as tmp, wow_up(Path(tmp) / "wow") as url:
        yield url, load_or_create(Path(tmp) / "wow" / "credentials.json").api_token


def _store(base: str, token: str, n: int) -> str:
    doc = bench_project(n).model_dump(mode="json")
    r = httpx.post(f"{base}api/showstore/v1/projects", json=doc, headers={"Authorization": f"Bearer {token}"})
    r.raise_for_status()
    return str(doc["id"])


EDIT_JS = """async (k) => {
  const s = window.__wow.studio;
  const before = s.metrics.previewsApplied;
  const doc = structuredClone(s.doc);
  doc.tracks.motion[1].params.scale_m = 20 + 0.37 * k;
  s.edit(doc, 'bench edit');
  while (s.metrics.previewsApplied === before) await new Promise(r => setTimeout(r, 2));
  await new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)));
  return [s.metrics.editToPreviewMs.at(-1), s.metrics.serverMs.at(-1), s.metrics.stagesMs.at(-1)];
}"""

REFERENCE_JS = """async (k) => {
  const doc = structuredClone(window.__wow.studio.doc);
  doc.tracks.motion[1].params.scale_m = 30 + 0.37 * k;
  const t0 = performance.now();
  const res = await fetch('/api/planner/v1/preview', {method: 'POST',
    headers: {'Content-Type': 'application/json',
      Authorization: `Bearer ${localStorage.getItem('wow.apiToken')}`},
    body: JSON.stringify({project: doc, rate_hz: 10})});
  if (!res.ok) throw new Error(`reference preview: ${res.status} ${await res.text()}`);
  const body = await res.json();
  return [performance.now() - t0, body.vessels.length];
}"""


def _open(browser: Any, base: str, token: str, pid: str, query: str = "") -> Any:
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    page.goto(f"{base}{query}#token={token}")
    page.goto(f"{base}{query}#/p/{pid}")
    page.wait_for_function(
        "window.__wow.studio && window.__wow.studio.metrics.previewsApplied > 0", timeout=60_000
    )
    return page


def edit_to_preview(browser: Any, base: str, token: str) -> dict[str, object]:
    page = _open(browser, base, token, _store(base, token, 24))
    page.evaluate(EDIT_JS, 0)  # warm the planner's render cache
    runs = [page.evaluate(EDIT_JS, k) for k in range(1, EDITS + 1)]
    ours = [float(total) / 1000 for total, _, _ in runs]
    server = [float(s) / 1000 for _, s, _ in runs]
    stages = {k: round(statistics.median(float(r[2][k]) for r in runs), 1) for k in runs[0][2]}
    ref = [float(page.evaluate(REFERENCE_JS, k)[0]) / 1000 for k in range(1, 6)]
    page.close()
    return report(
        "studio_edit_to_preview_24v_5min",
        statistics.median(ours),
        statistics.median(ref),
        p90_s=round(sorted(ours)[int(0.9 * len(ours))], 4),
        planner_render_median_s=round(statistics.median(server), 4),
        stage_medians_ms=stages,
        goal="<= 0.3 s",
    )


FPS_READINGS = 5


def _fps(browser: Any, base: str, token: str, pid: str, query: str) -> list[float]:
    """Frame rate while the show plays from 45 s: one reading a second, after 2 s of play [fps]."""
    page = _open(browser, base, token, pid, query)
    page.evaluate("window.__wow.studio.seekTo(45); window.__wow.studio.transport.play()")
    page.wait_for_timeout(2000)
    readings = []
    for _ in range(FPS_READINGS):
        page.wait_for_timeout(1000)
        readings.append(float(page.evaluate("window.__wow.studio.metrics.fps()")))
    page.close()
    return readings


def viewport_fps(browser: Any, base: str, token: str) -> dict[str, object]:
    pid = _store(base, token, 200)
    ours: list[float] = []
    ref: list[float] = []
    for _ in range(2):  # interleaved: drift on the shared machine hits both
        ref += _fps(browser, base, token, pid, "?layer=instanced")
        ours += _fps(browser, base, token, pid, "")
    fps, ref_fps = statistics.median(ours), statistics.median(ref)
    # report() takes seconds: a frame time, so the speedup is the frame-rate ratio.
    return report(
        "studio_viewport_200v_frame",
        1 / fps,
        1 / ref_fps,
        fps=f"{fps:.1f} ({min(ours):.1f}–{max(ours):.1f})",
        reference_fps=f"{ref_fps:.1f} ({min(ref):.1f}–{max(ref):.1f})",
        readings=len(ours),
        goal=">= 16 fps (issue 8)",
    )


def run() -> list[dict[str, object]]:
    with stack() as (base, token), chromium() as browser:
        return [edit_to_preview(browser, base, token), viewport_fps(browser, base, token)]


if __name__ == "__main__":
    run()
