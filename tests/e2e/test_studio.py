"""The Studio in a real browser (Debian's chromium, headless, software WebGL) against `wow up --vessels 4`:
create a project and upload audio, draw the show area, add a Motion clip and drag and resize it, change its
shape and see the 3D preview change, undo, validate and see the violation highlighted, then fly the show on
the simulated fleet and see live positions."""

from __future__ import annotations

import re
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import httpx
import numpy as np
import pytest
from playwright.sync_api import Browser, Page
from wow_cli.stack.credentials import load_or_create

from tests.support.audio import write_click_track
from tests.support.browser import chromium
from tests.support.stack import wow_up

pytestmark = [pytest.mark.integration, pytest.mark.slow, pytest.mark.realtime, pytest.mark.timeout(900)]
ROOT = Path(__file__).resolve().parents[2]
SHOW_S = 30.0


@pytest.fixture(scope="module")
def studio_url(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    if not (ROOT / "web" / "dist" / "index.html").exists():
        pytest.fail("web/dist is not built: run deploy/scripts/bootstrap.sh")
    data = tmp_path_factory.mktemp("studio") / "wow"
    with wow_up(data, "--vessels", "4", "--scenario", "calm", log=data.parent / "up.log") as url:
        yield f"{url}#token={load_or_create(data / 'credentials.json').api_token}"


@pytest.fixture(scope="module")
def browser() -> Iterator[Browser]:
    with chromium() as b:
        yield b


@pytest.fixture(scope="module")
def page(browser: Browser, studio_url: str) -> Iterator[Page]:
    page = browser.new_page(viewport={"width": 1400, "height": 900})
    errors: list[str] = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.goto(studio_url)
    yield page
    assert not errors, errors


def js(page: Page, expr: str) -> Any:
    return page.evaluate(expr)


def doc(page: Page) -> dict[str, Any]:
    return dict(js(page, "window.__wow.studio.doc"))


def motion_clips(page: Page) -> list[dict[str, Any]]:
    return list(doc(page).get("tracks", {}).get("motion", []))


def shape_kind(page: Page) -> str:
    """The first motion clip's shape; parameters left out are the schema default (a circle)."""
    return str(motion_clips(page)[0].get("params", {}).get("shape", {"kind": "circle"})["kind"])


def previews(page: Page) -> int:
    return int(js(page, "window.__wow.studio.metrics.previewsApplied"))


def wait_preview_after(page: Page, count: int) -> None:
    page.wait_for_function(f"window.__wow.studio.metrics.previewsApplied > {count}", timeout=20_000)
    page.wait_for_timeout(1200)  # let the camera damping settle before a screenshot


SHOT_JS = """() => {
  // The renderer does not keep its drawing buffer (a copy every frame, on software GL); a frame drawn in
  // this same task is still there to read.
  const vp = window.__wow.studio.viewport;
  vp.renderer.render(vp.scene, vp.camera);
  const src = document.querySelector('[data-testid=viewport]');
  const c = document.createElement('canvas');
  c.width = src.width; c.height = src.height;
  const g = c.getContext('2d');
  g.drawImage(src, 0, 0);
  return [c.width, c.height, Array.from(g.getImageData(0, 0, c.width, c.height).data)];
}"""


def viewport_shot(page: Page) -> np.ndarray:
    """The WebGL canvas' pixels (RGB), drawn and read back in one task in the page."""
    w, h, data = page.evaluate(SHOT_JS)
    return np.asarray(data, dtype=np.int16).reshape(h, w, 4)[..., :3]


def changed_fraction(a: np.ndarray, b: np.ndarray) -> float:
    return float((np.abs(a - b).sum(axis=2) > 30).mean())


def saved_project(page: Page) -> dict[str, Any]:
    pid = doc(page)["id"]
    base = page.url.split("#")[0]
    page.wait_for_function("document.querySelector('[data-testid=save-state]').textContent === 'saved'")
    token = js(page, "localStorage.getItem('wow.apiToken')")  # the token the Studio signed in with
    resp = httpx.get(f"{base}api/showstore/v1/projects/{pid}", headers={"Authorization": f"Bearer {token}"})
    return dict(resp.json())


def test_1_create_a_project_upload_audio_and_draw_the_area(page: Page, tmp_path_factory: Any) -> None:
    wav = write_click_track(
        tmp_path_factory.mktemp("song") / "song.wav", fmt="WAV", duration_s=SHOW_S, stereo=False
    )
    page.get_by_test_id("new-name").fill("Lake song")
    page.get_by_test_id("new-count").fill("4")
    page.get_by_test_id("new-duration").fill("60")
    page.get_by_test_id("create").click()
    page.get_by_test_id("audio-file").set_input_files(str(wav))
    status = page.get_by_test_id("analysis-status")
    page.wait_for_function(
        "document.querySelector('[data-testid=analysis-status]')?.textContent.includes('ready')",
        timeout=240_000,  # a 60 s song: about 10 s on a quiet machine, past 90 s on a loaded CI machine
    )
    assert page.get_by_test_id("upload-progress").get_attribute("value") == "1"
    assert "BPM" in (status.text_content() or "")
    page.wait_for_function("window.__wow.studio.doc.audio?.audio_id?.length === 64")
    assert doc(page)["duration_s"] == pytest.approx(SHOW_S)  # the show takes the song's length

    page.get_by_test_id("step-fleet").click()
    page.get_by_test_id("draw-area").click()
    page.wait_for_timeout(500)
    corners = [(-20, -15), (20, -15), (20, 15), (-20, 15)]
    for x, y in corners:
        p = js(page, f"window.__wow.studio.viewportPoint({x}, {y})")
        page.mouse.click(p["x"], p["y"])
    page.get_by_test_id("finish-area").click()
    page.get_by_test_id("fleet-apply").click()
    stored = saved_project(page)
    pts = stored["fleet"]["area"]["points"]
    assert len(pts) == 4
    for (x, y), p in zip(corners, pts, strict=True):
        assert p["x_m"] == pytest.approx(x, abs=0.6) and p["y_m"] == pytest.approx(y, abs=0.6)
    assert stored["audio"]["audio_id"] == doc(page)["audio"]["audio_id"]


BAR_REACH_JS = """() => {
  const bar = document.querySelector('header.bar').getBoundingClientRect();
  const out = [];
  for (const el of document.querySelectorAll('header.bar button, header.bar select')) {
    const r = el.getBoundingClientRect();
    const hit = document.elementFromPoint(r.left + r.width / 2, r.top + r.height / 2);
    const onScreen = r.width > 0 && r.left >= 0 && r.right <= window.innerWidth && r.bottom <= bar.bottom;
    if (!onScreen || !(hit === el || el.contains(hit))) out.push(el.dataset.testid || el.textContent);
  }
  return {unreachable: out, barBottom: bar.bottom};
}"""


@pytest.mark.parametrize("width", [1400, 1024])
def test_1b_every_control_of_the_bar_is_in_reach_on_a_laptop_screen(page: Page, width: int) -> None:
    """Nothing is clipped off the right edge or hidden under a panel: at 1400 px the bar used to cut off
    Validate, Live and the exports. A panel opened from the bar opens below it, however many rows it has."""
    page.set_viewport_size({"width": width, "height": 900})
    try:
        page.wait_for_timeout(300)
        reach = js(page, BAR_REACH_JS)
        assert reach["unreachable"] == [], reach
        page.get_by_test_id("step-audio").click()
        panel = page.get_by_test_id("audio-step").bounding_box()
        assert panel is not None and panel["y"] >= reach["barBottom"]
        assert js(page, BAR_REACH_JS)["unreachable"] == []
        page.get_by_test_id("audio-step-close").click()
    finally:
        page.set_viewport_size({"width": 1400, "height": 900})


def test_2_double_click_adds_a_motion_clip_then_drag_and_resize(page: Page) -> None:
    beats = js(page, "window.__wow.studio.beatTimes()")
    beat = min(beats, key=lambda b: abs(b - 3.5))
    near = beat + 4 / js(page, "window.__wow.studio.pxPerS()")  # 4 px after the beat: inside the snap radius
    p = js(page, f"window.__wow.studio.pointAt('motion', {near})")
    # A dblclick reports whole pixels: click on one, and expect the snap from where it lands.
    x = float(round(p["x"]))
    near += (x - p["x"]) / js(page, "window.__wow.studio.pxPerS()")
    count = previews(page)
    page.mouse.dblclick(x, p["y"])
    wait_preview_after(page, count)
    clips = motion_clips(page)
    assert len(clips) == 1 and clips[0]["type"] == "motion"
    clip = clips[0]
    rhythm = js(page, "window.__wow.studio.rhythmTimes()")
    nearest = min(rhythm, key=lambda t: abs(t - near))
    assert clip["start_s"] != pytest.approx(near, abs=1e-3)
    assert clip["start_s"] == pytest.approx(nearest, abs=1e-4), (
        "a new clip snaps to the rhythm under the click"
    )

    rect = js(page, f"window.__wow.studio.clipRect('{clip['id']}').toJSON()")
    x0, y0 = rect["x"] + rect["width"] / 2, rect["y"] + rect["height"] / 2
    px_per_s = js(page, "window.__wow.studio.pxPerS()")
    page.mouse.move(x0, y0)
    page.mouse.down()
    page.mouse.move(x0 + 2.0 * px_per_s, y0, steps=8)
    page.mouse.up()
    moved = motion_clips(page)[0]
    assert moved["start_s"] == pytest.approx(clip["start_s"] + 2.0, abs=0.3)
    assert moved["duration_s"] == pytest.approx(clip["duration_s"])

    rect = js(page, f"window.__wow.studio.clipRect('{clip['id']}').toJSON()")
    right = rect["x"] + rect["width"] - 2
    page.mouse.move(right, y0)
    page.mouse.down()
    page.mouse.move(right - 4.0 * px_per_s, y0, steps=8)
    page.mouse.up()
    resized = motion_clips(page)[0]
    assert resized["start_s"] == pytest.approx(moved["start_s"])
    assert resized["duration_s"] == pytest.approx(moved["duration_s"] - 4.0, abs=0.3)
    assert saved_project(page)["tracks"]["motion"][0]["duration_s"] == pytest.approx(resized["duration_s"])


def test_3_a_new_shape_in_the_panel_changes_the_3d_preview(page: Page) -> None:
    clip = motion_clips(page)[0]
    js(page, f"window.__wow.studio.seekTo({clip['start_s'] + 4})")
    page.get_by_test_id("top-view").click()
    count = previews(page)
    js(page, "window.__wow.studio.refreshPreview()")
    wait_preview_after(page, count)
    before = viewport_shot(page)
    count = previews(page)
    page.locator("[data-testid=clip-panel] select[data-field='shape.kind']").select_option("line")
    wait_preview_after(page, count)
    after = viewport_shot(page)
    assert shape_kind(page) == "line"
    assert changed_fraction(before, after) > 1e-4, "the vessels moved in the 3D view"
    latencies = js(page, "window.__wow.studio.metrics.editToPreviewMs")
    assert latencies and latencies[-1] < 5000
    pytest.shared_before = before  # type: ignore[attr-defined]


def test_4_undo_restores_the_shape_and_the_preview(page: Page) -> None:
    count = previews(page)
    page.get_by_test_id("timeline").focus()
    page.keyboard.press("Control+z")
    assert shape_kind(page) == "circle"
    wait_preview_after(page, count)
    restored = viewport_shot(page)
    before = pytest.shared_before  # type: ignore[attr-defined]
    assert changed_fraction(before, restored) < 1e-4
    page.keyboard.press("Control+Shift+z")
    assert shape_kind(page) == "line"
    page.keyboard.press("Control+y")  # nothing left to redo: no change
    page.keyboard.press("Control+z")
    assert shape_kind(page) == "circle"


def beat_times(page: Page) -> list[float]:
    return [float(t) for t in js(page, "window.__wow.studio.beatTimes()")]


def change_from(page: Page, at_s: float, bpm: str, meter: str) -> None:
    """The grid bar's tempo and time signature from the bar at at_s [s; show time] on."""
    js(page, f"window.__wow.studio.seekTo({at_s})")
    page.get_by_test_id("grid-bpm").fill(bpm)
    page.get_by_test_id("grid-meter").fill(meter)
    page.get_by_test_id("grid-change").click()


def test_4b_the_artist_corrects_the_beat_grid_and_it_drives_snapping(page: Page) -> None:
    page.get_by_test_id("timeline").focus()
    page.keyboard.press("Escape")  # no clip selected: the floating clip panel is closed
    page.get_by_test_id("grid-toggle").click()
    assert page.get_by_test_id("grid-bar").is_visible()
    assert "analysis" in (page.get_by_test_id("grid-info").text_content() or "")
    analysed = beat_times(page)
    assert len(analysed) > 20
    # Bar 1 where the artist hears it: between two analysed beats.
    bar1 = analysed[4] + 0.2
    js(page, f"window.__wow.studio.seekTo({bar1})")
    page.get_by_test_id("grid-bar1").click()
    grid = doc(page)["audio"]["grid"]
    assert grid["source"] == "manual"
    beats = beat_times(page)
    assert min(abs(b - bar1) for b in beats) < 1e-3
    # Nudge: every beat 10 ms later.
    page.get_by_test_id("grid-nudge-right").click()
    nudged = beat_times(page)
    assert min(abs(b - (bar1 + 0.01)) for b in nudged) < 1e-3
    # From the bar at the playhead on: 100 BPM in 3.
    change_from(page, bar1 + 4.2, "100", "3")
    later = [b for b in beat_times(page) if b > bar1 + 6]
    assert np.allclose(np.diff(later[:6]), 0.6, atol=1e-3)
    assert "3/4" in (page.get_by_test_id("grid-info").text_content() or "")
    # Snapping reads the grid: its beats are snap targets.
    targets = js(page, "window.__wow.studio.rhythmTimes()")
    assert min(abs(t - later[2]) for t in targets) < 1e-6
    # Drag one beat marker in the audio lane: it moves, and one undo puts it back.
    for _ in range(3):
        page.get_by_test_id("zoom-in").click()
    js(page, f"window.__wow.studio.seekTo({later[3]})")
    box = page.get_by_test_id("timeline").bounding_box()
    assert box is not None
    x0 = box["x"] + js(page, f"window.__wow.studio.pointAt('motion', {later[3]}).x")
    dx = 0.12 * float(js(page, "window.__wow.studio.pxPerS()"))
    y = box["y"] + 26 + 30  # the waveform lane under the ruler
    page.mouse.move(x0, y)
    page.mouse.down()
    page.mouse.move(x0 + dx / 2, y)
    page.mouse.move(x0 + dx, y)
    page.mouse.up()
    dragged = beat_times(page)
    assert min(abs(b - (later[3] + 0.12)) for b in dragged) < 0.02
    assert doc(page)["audio"]["grid"]["anchors"]
    page.get_by_test_id("timeline").focus()
    page.keyboard.press("Control+z")
    assert min(abs(b - later[3]) for b in beat_times(page)) < 1e-3
    # Half time and back again: a grid the analysis took at the wrong metrical level, mended in one step.
    page.get_by_test_id("grid-half").click()
    slow = [b for b in beat_times(page) if b > bar1 + 6]
    assert np.allclose(np.diff(slow[:4]), 1.2, atol=1e-3)
    page.get_by_test_id("grid-double").click()
    again = [b for b in beat_times(page) if b > bar1 + 6]
    assert np.allclose(np.diff(again[:6]), 0.6, atol=1e-3)
    # A time signature that is none is refused, and the grid stays; 6/8 beats in dotted quarters.
    before_meter = doc(page)["audio"]["grid"]
    change_from(page, bar1 + 12.1, "60", "4/3")
    assert doc(page)["audio"]["grid"] == before_meter
    change_from(page, bar1 + 12.1, "60", "6/8")
    compound = [b for b in beat_times(page) if b > bar1 + 13]
    assert np.allclose(np.diff(compound[:4]), 1.0, atol=1e-3)
    assert "6/8" in (page.get_by_test_id("grid-info").text_content() or "")
    # The grid is saved with the project and survives a re-analysis; reset brings the analysis back.
    saved = saved_project(page)
    *_, three, six_eight = saved["audio"]["grid"]["segments"]
    assert three["beats_per_bar"] == 3
    assert (six_eight["beats_per_bar"], six_eight["beat_unit"], six_eight["subdivision"]) == (2, 8, 3)
    page.get_by_test_id("grid-reset").click()
    assert doc(page)["audio"].get("grid") is None
    assert np.allclose(beat_times(page)[:10], analysed[:10])
    page.get_by_test_id("grid-toggle").click()
    rect = js(page, f"window.__wow.studio.clipRect('{motion_clips(page)[0]['id']}').toJSON()")
    page.mouse.click(rect["x"] + rect["width"] / 2, rect["y"] + rect["height"] / 2)  # select the clip again
    assert page.get_by_test_id("clip-panel").is_visible()


def test_4c_daw_habits_bars_beats_snap_toggle_grid_and_zoom_about_the_playhead(page: Page) -> None:
    page.get_by_test_id("timeline").focus()
    js(page, "window.__wow.studio.seekTo(10)")
    page.wait_for_function(
        "/^\\d+\\.\\d+\\.\\d$/.test(document.querySelector('[data-testid=bars-beats]').textContent)"
    )
    assert "BPM" in (page.get_by_test_id("tempo").text_content() or "")
    page.keyboard.press("s")
    assert page.get_by_test_id("snap-toggle").text_content() == "Snap off"
    assert js(page, "window.__wow.studio.timeline.snapOn") is False
    page.keyboard.press("s")
    assert js(page, "window.__wow.studio.timeline.snapOn") is True
    page.get_by_test_id("snap-grid").select_option("bar")
    assert js(page, "window.__wow.studio.timeline.grid") == "bar"
    page.get_by_test_id("snap-grid").select_option("all")
    # Keys zoom about the playhead: it stays where it was on screen while the view zooms in.
    where = (
        "(() => { const s = window.__wow.studio.timeline.timeScale; return (10 - s.originS) * s.pxPerS; })()"
    )
    before, scale = js(page, where), js(page, "window.__wow.studio.timeline.timeScale.pxPerS")
    page.get_by_test_id("timeline").focus()
    for _ in range(3):
        page.keyboard.press("+")
    assert js(page, "window.__wow.studio.timeline.timeScale.pxPerS") > 3 * scale  # 1.5³ = 3.4
    assert abs(js(page, where) - before) < 2.0
    for _ in range(3):
        page.keyboard.press("-")


ZONE_COLOURS = {"internal": "#ff2020", "waterline": "#20ff20", "submersible": "#3050ff"}
LIGHTS_JS = """(colours) => {
  const s = window.__wow.studio;
  const d = structuredClone(s.doc);
  const clip = ([zone, color]) => ({id: crypto.randomUUID(), type: 'light', start_s: 0,
    duration_s: d.duration_s, params: {zones: [zone], effect: {kind: 'solid', color}}});
  d.tracks.light = [...(d.tracks.light ?? []), ...Object.entries(colours).map(clip)];
  d.tracks.jet = [...(d.tracks.jet ?? []), {id: crypto.randomUUID(), type: 'jet', start_s: 0,
    duration_s: d.duration_s, params: {mode: 'on', height_m: 5}}];
  s.edit(d, 'three zones, three colours, jets at 5 m');
}"""
BOATS_JS = """() => {
  const r = document.querySelector('[data-testid=viewport]').getBoundingClientRect();
  return window.__wow.studio.vesselsOnScreen().map((v) => ({...v, x: v.x - r.left, y: v.y - r.top,
    jetTop: {x: v.jetTop.x - r.left, y: v.jetTop.y - r.top}}));
}"""


def _hue_pixels(patch: np.ndarray, channel: int) -> int:
    """Pixels where one channel is bright and clearly above the other two (a lit zone, not the water)."""
    c = patch[..., channel]
    others = np.delete(patch, channel, axis=2)
    return int(((c > 150) & (c > others.max(axis=2) + 60)).sum())


def test_4d_every_boat_and_its_three_light_zones_are_visible_at_the_default_camera(page: Page) -> None:
    """The first preview frames the formation; from there each boat is a readable shape on the water, its
    internal, waterline and submersible rings (lit red, green, blue here) can each be seen, and its jet is
    a lit column of its real height."""
    count = previews(page)
    page.evaluate(LIGHTS_JS, ZONE_COLOURS)
    wait_preview_after(page, count)
    page.get_by_test_id("orbit-view").click()  # the default framing, again after the shape edit
    page.wait_for_timeout(1500)
    shot = viewport_shot(page)
    boats = js(page, BOATS_JS)
    assert len(boats) == 4
    water = np.median(shot.reshape(-1, 3), axis=0)
    xy = np.array([[b["x"], b["y"]] for b in boats])
    gaps = np.linalg.norm(xy[:, None] - xy[None], axis=2) + np.eye(len(xy)) * 1e9
    for b, gap in zip(boats, gaps.min(axis=1), strict=True):
        r = int(max(6, min(30, gap / 2)))
        x, y = round(b["x"]), round(b["y"])
        assert r <= x < shot.shape[1] - r and r <= y < shot.shape[0] - r, f"boat at {x},{y} is off screen"
        patch = shot[y - r : y + r, x - r : x + r]
        footprint = int((np.abs(patch - water).sum(axis=2) > 60).sum())
        assert footprint >= 40, f"boat at {x},{y}: only {footprint} px stand out from the water"
        zones = {
            name: _hue_pixels(patch, ch)
            for name, ch in (("internal", 0), ("waterline", 1), ("submersible", 2))
        }
        assert min(zones.values()) >= 3, f"boat at {x},{y}: lit pixels per zone {zones}"
        assert b["jetM"] > 4.5
        assert _column_lit(shot, water, (b["x"], b["y"]), (b["jetTop"]["x"], b["jetTop"]["y"])) > 0.8
    # Leave the project as it was (the next tests make their own edits) and the camera from above.
    count = previews(page)
    js(page, "window.__wow.studio.undo()")
    wait_preview_after(page, count)
    assert not doc(page)["tracks"].get("jet")
    page.get_by_test_id("top-view").click()
    page.wait_for_timeout(1500)


def _column_lit(
    shot: np.ndarray, water: np.ndarray, base: tuple[float, float], top: tuple[float, float]
) -> float:
    """The fraction of points along the jet, from a little above the hull to its top, drawn brighter than
    the water (within a pixel either side)."""
    lit = 0
    points = np.linspace(0.15, 0.95, 24)
    for f in points:
        x, y = round(base[0] + (top[0] - base[0]) * f), round(base[1] + (top[1] - base[1]) * f)
        near = shot[y - 1 : y + 2, x - 1 : x + 2].astype(int)
        lit += int((near.sum(axis=2) - water.sum() > 60).any())
    return lit / len(points)


def test_5_validation_highlights_the_violation(page: Page) -> None:
    clip = motion_clips(page)[0]
    x = page.locator("[data-testid=clip-panel] input[data-field='x_m']")
    x.fill("60")
    x.press("Enter")
    assert motion_clips(page)[0]["params"]["x_m"] == 60
    # The panel's own edit keeps its form, so the artist keeps typing where they were.
    assert js(page, "document.activeElement?.dataset?.field") == "x_m"
    page.get_by_test_id("validate").click()
    page.wait_for_selector("[data-testid=violation]")
    report = js(page, "window.__wow.studio.metrics.lastReport")
    boundary = [v for v in report["violations"] if v["kind"] == "boundary"]
    assert any(v["clip_id"] == clip["id"] for v in boundary), boundary
    assert js(page, f"window.__wow.studio.violatingClipIds().includes('{clip['id']}')")
    page.locator("[data-testid=violation]").first.click()
    page.wait_for_function("window.__wow.studio.flaggedVessels() > 0")
    page.keyboard.press("Escape")
    page.get_by_test_id("timeline").focus()
    page.keyboard.press("Control+z")
    page.get_by_test_id("validate").click()
    page.wait_for_function("window.__wow.studio.metrics.lastReport.ok === true")


def confirm(page: Page, button: str) -> None:
    page.get_by_test_id(button).click()
    page.get_by_test_id("confirm-yes").click()


def flow_status(page: Page, pattern: str, timeout_s: float) -> str:
    page.wait_for_function(
        "p => new RegExp(p).test(document.querySelector('[data-testid=flow-status]').textContent)",
        arg=pattern,
        timeout=timeout_s * 1000,
    )
    return page.get_by_test_id("flow-status").text_content() or ""


def test_6_fly_the_show_on_the_simulated_fleet_and_see_live_positions(page: Page) -> None:
    page.get_by_test_id("live-toggle").click()
    page.wait_for_function(
        "document.querySelectorAll('[data-testid=live-vessel]').length === 4", timeout=60_000
    )
    page.get_by_test_id("flow-upload").click()
    page.get_by_test_id("confirm-no").click()  # cancelled: nothing is sent
    assert (page.get_by_test_id("flow-status").text_content() or "") == ""
    confirm(page, "flow-upload")
    assert "on 4/4" in flow_status(page, "on \\d+/4|failed", 90)
    page.get_by_test_id("sim-scenario").select_option("calm")
    confirm(page, "flow-sim")
    assert "passed" in flow_status(page, "SITL (passed|FAILED)|failed", 400)
    confirm(page, "flow-to-start")
    text = flow_status(page, "arrive in|failed", 60)
    arrive = float(re.search(r"arrive in (\d+) s", text).group(1))  # type: ignore[union-attr]
    page.wait_for_timeout((arrive + 4) * 1000)
    confirm(page, "flow-preflight")
    assert "passed" in flow_status(page, "preflight (passed|failed)", 60)
    confirm(page, "flow-start")
    assert "started: 4" in flow_status(page, "started|failed", 120)
    page.wait_for_function("Number(document.querySelector('.live').dataset.positions) === 4", timeout=30_000)
    page.wait_for_function(
        "[...document.querySelectorAll('[data-testid=live-vessel]')]"
        ".filter(e => e.textContent.includes('running')).length === 4",
        timeout=30_000,
    )
    badges = page.locator("[data-testid=live-vessel] .badge").all_text_contents()
    assert any(b.endswith("cm") for b in badges), badges
    t0 = js(page, "window.__wow.studio.transport.playheadS")
    page.wait_for_timeout(2500)
    assert js(page, "window.__wow.studio.transport.playheadS") > t0, (
        "the playhead follows the fleet's show time"
    )
    page.get_by_test_id("lights-off-vessel-01").click()
    page.get_by_test_id("confirm-yes").click()
    assert "lights_off → vessel-01: 1 of 1 acked" in flow_status(page, "lights_off|failed", 20)
    confirm(page, "flow-abort")
    # Every boat of the fleet answers for itself: four of four, or who did not and why.
    assert re.search(r"abort → the fleet: \d of 4 acked", flow_status(page, "abort|failed", 20))


def log_entries(page: Page) -> list[str]:
    return page.locator("[data-testid=flow-log-entry]").all_text_contents()


def test_7_a_reload_keeps_the_live_state_and_offers_the_way_out_of_the_abort(page: Page) -> None:
    page.wait_for_selector("[data-testid=next-rts]", timeout=20_000)
    page.reload()
    page.wait_for_function("window.__wow && window.__wow.studio")
    page.get_by_test_id("live-toggle").click()
    # The panel asks the operator service: the show, the log of every step and what can be done now.
    page.wait_for_selector("[data-testid=next-rts]", timeout=20_000)
    page.wait_for_selector("[data-testid=next-reupload]")
    steps = " ".join(log_entries(page))
    for done in (
        "upload: show",
        "sim: SITL passed",
        "preflight: preflight passed",
        "start: started",
        "lights_off",
    ):
        assert done in steps, (done, steps)
    assert re.search(r"command: abort → the fleet: \d of 4 acked", steps), steps
    assert len(js(page, "document.querySelector('.live').dataset.contentHash")) == 64
    # Upload again clears the abort (the only way out): the boats are loaded, and the flow goes on.
    page.get_by_test_id("next-reupload").click()
    page.get_by_test_id("confirm-yes").click()
    assert "on 4/4" in flow_status(page, "on \\d+/4|failed", 90)
    page.wait_for_selector("[data-testid=next-to-start]", timeout=20_000)
    assert page.locator("[data-testid=next-rts]").count() == 0


def test_8_the_show_exports_for_skybrush_and_finale(page: Page, tmp_path_factory: Any) -> None:
    import zipfile

    from wow_proto.skyc import loader_problems
    from wow_proto.vviz import VvizShow

    out = tmp_path_factory.mktemp("exports")
    with page.expect_download(timeout=120_000) as skyc_dl:
        page.get_by_test_id("export-format").select_option("skyc")
    skyc = out / skyc_dl.value.suggested_filename
    skyc_dl.value.save_as(skyc)
    assert skyc.suffix == ".skyc" and loader_problems(skyc.read_bytes()) == []
    with zipfile.ZipFile(skyc) as z:
        assert "media/music.mp3" in z.namelist()  # the project's music, as the format wants it
    page.wait_for_function(
        "document.querySelector('[data-testid=status]').textContent.includes('music included')"
    )
    with page.expect_download(timeout=120_000) as vviz_dl:
        page.get_by_test_id("export-format").select_option("vviz")
    vviz = out / vviz_dl.value.suggested_filename
    vviz_dl.value.save_as(vviz)
    assert len(VvizShow.model_validate_json(vviz.read_bytes()).performances) == 4
    EXPORTED["skyc"] = skyc


EXPORTED: dict[str, Path] = {}


def test_9_a_skyc_file_imports_as_a_project_the_studio_previews(page: Page, tmp_path: Path) -> None:
    skyc = EXPORTED.get("skyc")
    assert skyc is not None, "test_8 exports the file this test imports"
    page.evaluate("location.hash = '#/'")
    bad = tmp_path / "boat.csv"
    bad.write_text("t,x,y\n0,0,0\n2,1,0\n1,2,0\n")
    page.get_by_test_id("import-files").set_input_files(str(bad))
    refused = "document.querySelector('[data-testid=import-status]')?.textContent.includes('import refused')"
    page.wait_for_function(refused, timeout=30_000)
    assert "times must increase" in (page.get_by_test_id("import-status").text_content() or "")
    page.get_by_test_id("import-files").set_input_files(str(skyc))
    page.wait_for_selector("[data-testid=import-open]", timeout=60_000)
    assert "imported 4 vessels" in (page.get_by_test_id("import-status").text_content() or "")
    page.get_by_test_id("import-open").click()
    page.wait_for_function("window.__wow?.studio?.metrics?.previewsApplied > 0", timeout=60_000)
    clip = motion_clips(page)[0]
    assert clip["params"]["shape"]["kind"] == "paths" and len(clip["params"]["shape"]["paths"]) == 4
