"""A preview video of a compiled show, for the client: a top view and a three-quarter view side by side, at
night, with each boat's three light rings, the jets as lit columns at their height, their reflections on
the water, a timecode and the music muxed in. Frames are drawn with Pillow and encoded by the ffmpeg that
imageio-ffmpeg ships (H.264 + AAC in MP4), so it runs wherever the planner runs.

What is drawn is the show file itself (the curve the boats fly, the lights and jets after the actuators'
lead), so the video shows what the audience will see. Frame drawing is pure: `FrameSampler` samples the show,
`draw_frame` turns one sample into pixels; `render_video` is the only part that touches ffmpeg.
"""

from __future__ import annotations

import math
import subprocess
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
from PIL import Image, ImageDraw, ImageFont
from wow_proto.lights import lit_rgb
from wow_proto.show_sampler import Show

F64 = npt.NDArray[np.float64]
U8 = npt.NDArray[np.uint8]
ZONES = ("internal", "waterline", "submersible")
"""Light zones in the show file's order; drawn as the inner, outer and middle ring."""
RING_RADII = {"waterline": 1.0, "submersible": 0.72, "internal": 0.44}
"""Each zone's ring, as a fraction of the drawn hull radius [1]."""
MIN_BOAT_PX = 5.0
"""The smallest drawn hull radius, so a boat reads at any zoom [px]."""
WATER_TOP = (6, 14, 30)
WATER_BOTTOM = (2, 6, 14)
JET_RGB = np.array([200, 225, 255], dtype=np.float64)
"""Lit water: bluish white, tinted by the boat's internal light."""


class VideoError(RuntimeError):
    """The encoder failed or the inputs cannot make a video."""


@dataclass(frozen=True)
class VideoSpec:
    width_px: int = 1280
    height_px: int = 720
    fps: float = 25.0
    crf: int = 23
    """H.264 constant rate factor: 18 is near lossless, 28 small [1]."""
    title: str = ""

    def __post_init__(self) -> None:
        if self.width_px < 320 or self.height_px < 180 or self.width_px % 2 or self.height_px % 2:
            raise VideoError("the frame must be at least 320×180 and even in both sides")
        if not 1.0 <= self.fps <= 60.0:
            raise VideoError("fps must be within 1–60")


@dataclass(frozen=True)
class FrameState:
    """The fleet at one show time: positions [m; local ENU], per-zone RGB with intensity applied [0–255],
    jet heights [m] (0 when the valve is shut)."""

    t_s: float
    x_m: F64
    y_m: F64
    rgb: U8
    """(vessels, 3 zones, 3)."""
    jet_m: F64


class FrameSampler:
    """Samples a show at frame times, one vectorised pass per frame for motion."""

    def __init__(self, show: Show) -> None:
        self.show = show
        self.ids = show.vessel_ids

    def at(self, t_s: float) -> FrameState:
        n = len(self.ids)
        x, y, _ = self.show.poses_many(self.ids, np.full(n, t_s))
        rgb = np.zeros((n, 3, 3), dtype=np.uint8)
        jet = np.zeros(n)
        for k, vid in enumerate(self.ids):
            lights, jet_on, jet_h = self.show.payload_at(vid, t_s)
            rgb[k] = lit_rgb(lights)
            jet[k] = jet_h if jet_on else 0.0
        return FrameState(t_s, np.asarray(x), np.asarray(y), rgb, jet)

    def bounds_m(self, samples: int = 200) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) over the whole show [m; local ENU]."""
        t = np.linspace(0.0, self.show.header.duration_s, samples)
        n = len(self.ids)
        ids = [v for v in self.ids for _ in range(samples)]
        x, y, _ = self.show.poses_many(ids, np.tile(t, n))
        return float(np.min(x)), float(np.max(x)), float(np.min(y)), float(np.max(y))


@dataclass(frozen=True)
class Camera:
    """World → pixel for one panel. Top view: orthographic from above. Three-quarter: a perspective view
    from the south-south-west, looking down at `pitch_rad`, framing the whole show."""

    left_px: float
    width_px: float
    height_px: float
    centre_m: tuple[float, float]
    span_m: float
    three_quarter: bool

    def project(self, x: F64, y: F64, z: F64) -> tuple[F64, F64, F64]:
        """(u, v, metres per pixel at that point) for world points [m; local ENU]."""
        cx, cy = self.centre_m
        scale = 0.86 * min(self.width_px, self.height_px) / max(self.span_m, 1.0)  # px per m at the centre
        if not self.three_quarter:
            u = self.left_px + self.width_px / 2 + (x - cx) * scale
            v = self.height_px / 2 - (y - cy) * scale
            return u, v, np.full_like(np.asarray(x, dtype=np.float64), 1.0 / scale)
        yaw, pitch = math.radians(-20.0), math.radians(32.0)
        dx, dy = x - cx, y - cy
        across = dx * math.cos(yaw) + dy * math.sin(yaw)
        along = -dx * math.sin(yaw) + dy * math.cos(yaw)
        distance = 1.6 * max(self.span_m, 1.0)
        depth = distance + along * math.cos(pitch) - z * math.sin(pitch)  # from the camera, along its axis
        up = along * math.sin(pitch) + z * math.cos(pitch)
        focal = scale * distance * 1.1
        u = self.left_px + self.width_px / 2 + focal * across / depth
        v = self.height_px * 0.58 - focal * up / depth
        return u, v, depth / focal


def cameras(spec: VideoSpec, bounds: tuple[float, float, float, float]) -> tuple[Camera, Camera]:
    x0, x1, y0, y1 = bounds
    centre = ((x0 + x1) / 2, (y0 + y1) / 2)
    span = max(x1 - x0, y1 - y0) + 4.0
    half = spec.width_px / 2
    return (
        Camera(0.0, half, spec.height_px, centre, span, three_quarter=False),
        Camera(half, half, spec.height_px, centre, span, three_quarter=True),
    )


def _background(spec: VideoSpec) -> Image.Image:
    ramp = np.linspace(0.0, 1.0, spec.height_px)[:, None, None]
    top, bottom = np.array(WATER_TOP, float), np.array(WATER_BOTTOM, float)
    rows = (top * (1 - ramp) + bottom * ramp).astype(np.uint8)
    img = np.repeat(rows, spec.width_px, axis=1)
    img[:, spec.width_px // 2 - 1 : spec.width_px // 2 + 1] = (40, 52, 70)  # the panels' divider
    return Image.fromarray(img, "RGB").convert("RGBA")  # RGBA throughout: one composite, no conversions


def _font(size: int) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    for name in ("DejaVuSansMono.ttf", "/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf"):
        try:
            return ImageFont.truetype(name, size)
        except OSError:
            continue
    return ImageFont.load_default()


def timecode(t_s: float, fps: float) -> str:
    """mm:ss:ff, the frame count within the second at the video's rate."""
    whole = math.floor(t_s + 1e-9)
    frame = math.floor((t_s - whole) * fps + 1e-6)
    return f"{whole // 60:02d}:{whole % 60:02d}:{frame:02d}"


class FrameDrawer:
    def __init__(self, spec: VideoSpec, bounds: tuple[float, float, float, float], hull_m: float) -> None:
        self.spec = spec
        self.top, self.tq = cameras(spec, bounds)
        self.base = _background(spec)
        self.hull_r_m = hull_m / 2
        self.font = _font(max(12, spec.height_px // 32))
        self.small = _font(max(10, spec.height_px // 48))

    def draw(self, state: FrameState) -> U8:
        img = self.base.copy()
        glow = Image.new("RGBA", img.size, (0, 0, 0, 0))
        g, d = ImageDraw.Draw(glow), ImageDraw.Draw(img)
        self._panel(d, g, state, self.top)
        self._panel(d, g, state, self.tq)
        img = Image.alpha_composite(img, glow)
        self._labels(ImageDraw.Draw(img), state)
        return np.asarray(img, dtype=np.uint8)[:, :, :3]

    def _panel(self, d: ImageDraw.ImageDraw, g: ImageDraw.ImageDraw, s: FrameState, cam: Camera) -> None:
        zeros = np.zeros_like(s.x_m)
        u, v, m_per_px = cam.project(s.x_m, s.y_m, zeros)
        order = np.argsort(-m_per_px) if cam.three_quarter else np.arange(len(u))  # far boats first
        squash = 0.45 if cam.three_quarter else 1.0
        for k in order:
            r = max(self.hull_r_m / m_per_px[k], MIN_BOAT_PX)
            self._boat(d, g, float(u[k]), float(v[k]), r, squash, s.rgb[k], cam.three_quarter)
            if s.jet_m[k] > 0.02:
                self._jet(d, g, cam, s, int(k), r)

    def _boat(
        self,
        d: ImageDraw.ImageDraw,
        g: ImageDraw.ImageDraw,
        u: float,
        v: float,
        r: float,
        squash: float,
        rgb: U8,
        reflect: bool,
    ) -> None:
        brightest = tuple(int(c) for c in rgb.max(axis=0))
        if max(brightest) > 8:
            halo = 2.6 * r
            g.ellipse((u - halo, v - halo * squash, u + halo, v + halo * squash), fill=(*brightest, 70))
            if reflect:  # a light's streak on the water below it
                g.rectangle((u - r * 0.35, v, u + r * 0.35, v + 5 * r), fill=(*brightest, 45))
        d.ellipse((u - r, v - r * squash, u + r, v + r * squash), fill=(18, 22, 28), outline=(70, 80, 95))
        for zone in ("waterline", "submersible", "internal"):
            c = tuple(int(x) for x in rgb[ZONES.index(zone)])
            rr = r * RING_RADII[zone]
            width = max(1, round(r * 0.16))
            d.ellipse((u - rr, v - rr * squash, u + rr, v + rr * squash), outline=c, width=width)

    def _jet(
        self, d: ImageDraw.ImageDraw, g: ImageDraw.ImageDraw, cam: Camera, s: FrameState, k: int, r: float
    ) -> None:
        tint = 0.7 * JET_RGB + 0.3 * s.rgb[k, ZONES.index("internal")].astype(np.float64)
        colour = tuple(int(c) for c in np.clip(tint, 0, 255))
        if not cam.three_quarter:  # from above: the spray where the column falls
            u, v, m_per_px = cam.project(s.x_m[k : k + 1], s.y_m[k : k + 1], np.zeros(1))
            spray = r * 0.5 + s.jet_m[k] * 0.15 / float(m_per_px[0])
            g.ellipse((u[0] - spray, v[0] - spray, u[0] + spray, v[0] + spray), fill=(*colour, 90))
            return
        xs, ys = np.repeat(s.x_m[k], 2), np.repeat(s.y_m[k], 2)
        u, v, m_per_px = cam.project(xs, ys, np.array([0.0, s.jet_m[k]]))
        width = max(2.0, 0.12 / float(m_per_px[1]))
        g.line((u[0], v[0], u[1], v[1]), fill=(*colour, 80), width=int(width * 3))
        d.line((u[0], v[0], u[1], v[1]), fill=colour, width=int(width))
        g.ellipse(
            (u[1] - width * 2, v[1] - width * 2, u[1] + width * 2, v[1] + width * 2), fill=(*colour, 120)
        )

    def _labels(self, d: ImageDraw.ImageDraw, s: FrameState) -> None:
        w, h = self.spec.width_px, self.spec.height_px
        d.text((12, 10), "top view", font=self.small, fill=(150, 165, 185))
        d.text((w // 2 + 12, 10), "three-quarter view", font=self.small, fill=(150, 165, 185))
        if self.spec.title:
            d.text((12, h - 28), self.spec.title, font=self.small, fill=(150, 165, 185))
        d.text((w - 190, h - 36), timecode(s.t_s, self.spec.fps), font=self.font, fill=(235, 240, 250))


def frame_count(show: Show, spec: VideoSpec) -> int:
    """Frame k shows show time k / fps, up to and including the show's end."""
    return math.floor(show.header.duration_s * spec.fps + 1e-9) + 1


def frames(show: Show, spec: VideoSpec) -> Iterator[U8]:
    """Every frame of the show, in order: frame k shows show time k / fps."""
    sampler = FrameSampler(show)
    hull = show.header.limits.vessel.hull_diameter_m if show.header.limits else 0.5
    drawer = FrameDrawer(spec, sampler.bounds_m(), hull)
    for k in range(frame_count(show, spec)):
        yield drawer.draw(sampler.at(k / spec.fps))


def ffmpeg_command(
    out: Path, spec: VideoSpec, audio: Path | None, music_at_s: float, duration_s: float
) -> list[str]:
    """The encoder's command: raw RGB frames on stdin; the music placed so that its start falls at show time
    `music_at_s` (the project's audio offset), cut to the show."""
    import imageio_ffmpeg

    cmd = [imageio_ffmpeg.get_ffmpeg_exe(), "-hide_banner", "-loglevel", "error", "-y"]
    cmd += ["-f", "rawvideo", "-pix_fmt", "rgb24", "-s", f"{spec.width_px}x{spec.height_px}"]
    cmd += ["-r", f"{spec.fps:g}", "-i", "-"]
    if audio is not None:
        if music_at_s > 0:  # the music starts after the show does: delay it
            cmd += ["-itsoffset", f"{music_at_s:.3f}", "-i", str(audio)]
        else:  # the show starts into the music: skip its first seconds
            cmd += ["-ss", f"{-music_at_s:.3f}", "-i", str(audio)]
        cmd += ["-map", "0:v:0", "-map", "1:a:0", "-c:a", "aac", "-b:a", "160k"]
    cmd += ["-c:v", "libx264", "-preset", "veryfast", "-crf", str(spec.crf), "-pix_fmt", "yuv420p"]
    cmd += ["-t", f"{duration_s:.3f}", "-movflags", "+faststart", str(out)]
    return cmd


def render_video(
    show: Show,
    out: Path,
    spec: VideoSpec,
    *,
    audio: Path | None = None,
    music_at_s: float = 0.0,
    on_frame: Callable[[int, int], None] | None = None,
) -> int:
    """Render and encode; returns the frames written. The file appears whole or not at all."""
    if audio is not None and not audio.is_file():
        raise VideoError(f"{audio}: no such audio file")
    count = frame_count(show, spec)
    part = out.with_name(out.name + ".part.mp4")
    cmd = ffmpeg_command(part, spec, audio, music_at_s, show.header.duration_s)
    written = 0
    with subprocess.Popen(cmd, stdin=subprocess.PIPE, stderr=subprocess.PIPE) as proc:
        assert proc.stdin is not None
        assert proc.stderr is not None
        try:
            for frame in frames(show, spec):
                proc.stdin.write(np.ascontiguousarray(frame).tobytes())
                written += 1
                if on_frame is not None:
                    on_frame(written, count)
            proc.stdin.close()
        except BrokenPipeError:
            pass  # the encoder died: its message follows
        err = proc.stderr.read().decode(errors="replace")
        code = proc.wait()
    if code != 0:
        part.unlink(missing_ok=True)
        raise VideoError(f"the encoder failed: {err.strip()[-800:] or 'no message'}")
    part.replace(out)
    return written
