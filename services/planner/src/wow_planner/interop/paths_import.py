"""Formations planned in other tools, as projects: a Skybrush .skyc show, or one CSV per vehicle.

Each becomes a project with one Motion clip over the whole show whose shape is ``paths``: vessel k follows
vehicle k's path, so our validation, transitions, SITL gate and fleet flow apply to it unchanged. What
breaks the format is refused with the reason (``PathsImportError``); what does not fit a water show (the
drones' altitude) is dropped and said (``PathsImport.notes``).

Frames. A .skyc show's X axis points ``environment.location.orientation`` degrees clockwise from North, Y
to its left (Skybrush's NWU); without a location the file is taken as drawn, X east and Y north. CSV files
are in our local ENU frame [m] and on show time [s]. Heights (z) are dropped: boats stay on the water.
"""

from __future__ import annotations

import csv
import hashlib
import io
import json
import math
import uuid
import zipfile
from collections.abc import Iterator
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt
from pydantic import ValidationError
from wow_proto.clips import MAX_PATH_KEYS, MotionParams, PathsShape, VesselPath
from wow_proto.geo import LOCAL_EXTENT_M, GeoPoint, Point2, Polygon
from wow_proto.project import FleetConfig, MotionClip, Project, Tracks
from wow_proto.skyc import SHOW_JSON, SkycError, SkycShow, loader_problems
from wow_proto.zips import ZipReadError, open_zip, read_member

F64 = npt.NDArray[np.float64]
KEY_HZ = 5.0
"""Keys per second taken from a .skyc trajectory; the clip's cubic spline rebuilds the curve between them
(a few mm on a boat's curves, see tests/planner/interop) [Hz]."""
MAX_SHOW_S = 7200.0
"""The longest project [s]."""
AREA_PAD_M = 5.0
"""Water kept around the imported paths when the show area is drawn round them [m]."""
MAX_UNPACKED_BYTES = 512 * 2**20
"""The most a .skyc may unpack to (show.json and its assets) [bytes]."""
_NAMESPACE = uuid.UUID("5b0f1c1e-7d1a-4a43-9c55-2f6f5a0e9d21")


class PathsImportError(ValueError):
    """A file that cannot be imported, with the reason (shown to the user as it is)."""


@dataclass
class PathsImport:
    project: Project
    notes: list[str] = field(default_factory=list)
    """What was dropped or assumed, for the user."""
    music: tuple[str, bytes] | None = None
    """The show's music asset (file name, bytes), when the file carries one."""


@dataclass(frozen=True)
class _Vehicle:
    name: str
    t_s: F64
    xy_m: F64
    """(K, 2) [m; local ENU]"""
    heading_rad: F64 | None = None


# ---- .skyc ------------------------------------------------------------------------------------------------
def import_skyc(raw: bytes, filename: str = "show.skyc", *, max_vessels: int | None = None) -> PathsImport:
    _check_unpacked_size(raw, filename)
    problems = loader_problems(raw)
    if problems:
        raise PathsImportError(f"{filename} is not a show Skybrush can load: " + "; ".join(problems[:5]))
    with open_zip(raw) as z:
        spec = json.loads(read_member(z, SHOW_JSON))
        try:
            show = SkycShow.model_validate(spec)
        except (ValidationError, SkycError) as exc:
            raise PathsImportError(f"{filename}: {_first_error(exc)}") from exc
        try:
            music = _music(z, show)
        except ZipReadError as exc:
            raise PathsImportError(f"{filename}: {exc}") from exc
    _check_count(len(show.swarm.drones), max_vessels, filename)
    theta = _orientation_rad(show)
    end = _skyc_end_s(show)
    keys = np.round(np.arange(0.0, end + 1e-9, 1.0 / KEY_HZ), 6)
    if keys[-1] < end - 1e-9:
        keys = np.append(keys, end)
    vehicles, top_m = [], 0.0
    for k, drone in enumerate(show.swarm.drones):
        s = drone.settings
        p = s.trajectory.positions_at(keys)
        top_m = max(top_m, float(np.max(np.abs(p[:, 2]))))
        heading = None
        if s.yaw_control is not None and s.yaw_control.setpoints:
            yaw = np.array(s.yaw_control.setpoints, dtype=np.float64)
            heading = np.radians(np.interp(keys, yaw[:, 0], np.unwrap(yaw[:, 1], period=360.0))) + theta
        vehicles.append(_Vehicle(s.name or f"drone {k + 1}", keys, _to_enu(p[:, :2], theta), heading))
    notes = [f"{len(vehicles)} paths sampled at {KEY_HZ:g} Hz over {end:.1f} s"]
    if top_m > 0.01:
        notes.append(f"heights dropped: the file flies up to {top_m:.1f} m; the boats stay on the water")
    if any(d.settings.lights is not None for d in show.swarm.drones):
        notes.append("light programs not imported: place light clips in the Studio")
    origin = _skyc_origin(show)
    project = _project(vehicles, filename, origin, end)
    return PathsImport(project, notes, music)


def _check_unpacked_size(raw: bytes, filename: str) -> None:
    """A ZIP says how large its members unpack; refuse a bomb before anything is unpacked."""
    try:
        open_zip(raw, MAX_UNPACKED_BYTES).close()
    except ZipReadError as exc:
        raise PathsImportError(f"{filename} is not a .skyc file we read: {exc}") from exc


def _skyc_end_s(show: SkycShow) -> float:
    ends = [1.0]
    for d in show.swarm.drones:
        tr = d.settings.trajectory
        ends.append(float(tr.times_s()[-1]))
        if tr.landing_time is not None:
            ends.append(float(tr.landing_time))
    end = max(ends)
    if end > MAX_SHOW_S:
        raise PathsImportError(f"the show lasts {end:.6g} s; a project holds at most {MAX_SHOW_S:.0f} s")
    return end


def _orientation_rad(show: SkycShow) -> float:
    """Angle of the show's X axis in our frame, counter-clockwise from East [rad]."""
    loc = show.environment.location
    return math.radians(90.0 - loc.orientation) if loc is not None else 0.0


def _to_enu(xy: F64, theta_rad: float) -> F64:
    c, s = math.cos(theta_rad), math.sin(theta_rad)
    return np.column_stack([c * xy[:, 0] - s * xy[:, 1], s * xy[:, 0] + c * xy[:, 1]])


def _skyc_origin(show: SkycShow) -> GeoPoint | None:
    loc = show.environment.location
    if loc is None:
        return None
    try:
        return GeoPoint(lat_deg=loc.origin[0], lon_deg=loc.origin[1])
    except ValidationError as exc:
        raise PathsImportError(f"the show's location is not on Earth: {_first_error(exc)}") from exc


def _music(z: zipfile.ZipFile, show: SkycShow) -> tuple[str, bytes] | None:
    audio = show.media.audio if show.media is not None else None
    if audio is None:
        return None
    name = audio.filename or audio.data.ref.rsplit("/", 1)[-1]
    return name, read_member(z, audio.data.ref)


# ---- CSV ------------------------------------------------------------------------------------------------
def import_csv(files: dict[str, str], *, max_vessels: int | None = None) -> PathsImport:
    """files: file name → text, one vehicle each, rows ``t,x,y[,z]`` [s; show time], [m; local ENU]; an
    optional header row. Vehicles are taken in file-name order."""
    if not files:
        raise PathsImportError("no CSV files: one per vehicle, rows t,x,y[,z]")
    _check_count(len(files), max_vessels, "the CSV set")
    vehicles = [_csv_vehicle(name, files[name]) for name in sorted(files)]
    end = max(1.0, *(float(v.t_s[-1]) for v in vehicles))
    if end > MAX_SHOW_S:
        raise PathsImportError(f"the paths last {end:.0f} s; a project holds at most {MAX_SHOW_S:.0f} s")
    notes = [f"{len(vehicles)} paths from {len(files)} CSV files over {end:.1f} s"]
    return PathsImport(_project(vehicles, f"{len(files)} CSV files", None, end), notes)


_COLUMNS = {"t": ("t", "t_s", "time", "time_s"), "x": ("x", "x_m"), "y": ("y", "y_m"), "z": ("z", "z_m")}
_HEADING = ("heading_rad",)


def _csv_vehicle(name: str, text: str) -> _Vehicle:
    """Without a header the columns are t,x,y[,z]; a header names them (t or t_s, x or x_m, y or y_m, and
    optionally heading_rad, as our own CSV export writes), and other columns are ignored."""
    try:
        return _csv_rows(name, csv.reader(io.StringIO(text, newline="")))
    except csv.Error as exc:  # a field past the csv module's size limit, say
        raise PathsImportError(f"{name}: not a CSV file the reader can split: {exc}") from exc


def _csv_rows(name: str, reader: Iterator[list[str]]) -> _Vehicle:
    rows: list[list[float]] = []
    cols: tuple[int, int, int, int | None] | None = None
    for line_no, row in enumerate(reader, start=1):
        cells = [c.strip() for c in row]
        if not cells or all(not c for c in cells) or cells[0].startswith("#"):
            continue
        if cols is None and not rows and not _numeric(cells[0]):
            cols = _header(name, cells)
            continue
        values = _csv_row(name, line_no, cells, cols)
        if rows and values[0] <= rows[-1][0]:
            raise PathsImportError(
                f"{name}, line {line_no}: time {values[0]:g} s does not come after {rows[-1][0]:g} s "
                "(times must increase)"
            )
        if values[0] < 0:
            raise PathsImportError(f"{name}, line {line_no}: time {values[0]:g} s is before the show starts")
        rows.append(values)
    if not rows:
        raise PathsImportError(f"{name}: no trajectory (no rows t,x,y)")
    if len(rows) > MAX_PATH_KEYS:
        raise PathsImportError(f"{name}: {len(rows)} rows; a path holds at most {MAX_PATH_KEYS}")
    a = np.array(rows)
    heading = a[:, 3] if a.shape[1] > 3 else None
    return _Vehicle(name.rsplit(".", 1)[0], a[:, 0], a[:, 1:3], heading)


def _numeric(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _header(name: str, cells: list[str]) -> tuple[int, int, int, int | None]:
    lower = [c.lower() for c in cells]

    def find(names: tuple[str, ...]) -> int | None:
        return next((i for i, c in enumerate(lower) if c in names), None)

    t, x, y = find(_COLUMNS["t"]), find(_COLUMNS["x"]), find(_COLUMNS["y"])
    if t is None or x is None or y is None:
        raise PathsImportError(f"{name}: the header must name t, x and y columns, got {','.join(cells)[:80]}")
    return t, x, y, find(_HEADING)


def _csv_row(
    name: str, line_no: int, cells: list[str], cols: tuple[int, int, int, int | None] | None
) -> list[float]:
    """[t, x, y] or [t, x, y, heading] from one row."""
    if cols is None:
        if len(cells) not in (3, 4):
            raise PathsImportError(f"{name}, line {line_no}: expected t,x,y[,z], got {len(cells)} columns")
        picked = cells[:3]
    else:
        if len(cells) <= max(c for c in cols if c is not None):
            raise PathsImportError(f"{name}, line {line_no}: fewer columns than the header names")
        picked = [cells[c] for c in cols if c is not None]
    try:
        values = [float(c) for c in picked]
    except ValueError:
        raise PathsImportError(f"{name}, line {line_no}: not numbers: {','.join(cells)[:60]}") from None
    if not all(math.isfinite(v) for v in values):
        raise PathsImportError(f"{name}, line {line_no}: values must be finite numbers")
    return values


# ---- shared ---------------------------------------------------------------------------------------------
def _check_count(n: int, max_vessels: int | None, what: str) -> None:
    if max_vessels is not None and n > max_vessels:
        raise PathsImportError(f"{what} holds {n} vehicles; the fleet has {max_vessels}")
    if n > 2000:
        raise PathsImportError(f"{what} holds {n} vehicles; a fleet has at most 2000")


def _project(vehicles: list[_Vehicle], source: str, origin: GeoPoint | None, end_s: float) -> Project:
    reach = max(float(np.max(np.abs(v.xy_m), initial=0.0)) for v in vehicles)
    if reach > LOCAL_EXTENT_M - AREA_PAD_M:
        raise PathsImportError(
            f"{source}: the paths reach {reach:.3g} m from the origin; a show's local frame spans "
            f"at most ±{LOCAL_EXTENT_M - AREA_PAD_M:.0f} m"
        )
    try:
        return _project_of(vehicles, source, origin, end_s)
    except ValidationError as exc:  # the file's numbers reach past a limit the project model holds
        raise PathsImportError(f"{source}: the paths make no project: {_first_error(exc)}") from exc


def _project_of(vehicles: list[_Vehicle], source: str, origin: GeoPoint | None, end_s: float) -> Project:
    duration = math.ceil(end_s * 10 - 1e-6) / 10
    paths = [
        VesselPath(
            t_s=v.t_s.tolist(),
            x_m=np.round(v.xy_m[:, 0], 4).tolist(),
            y_m=np.round(v.xy_m[:, 1], 4).tolist(),
            heading_rad=None if v.heading_rad is None else np.round(v.heading_rad, 5).tolist(),
        )
        for v in vehicles
    ]
    digest = hashlib.sha256(json.dumps([p.model_dump() for p in paths]).encode()).hexdigest()
    shape = PathsShape(paths=paths, source=source[:255])
    clip = MotionClip(
        id=str(uuid.uuid5(_NAMESPACE, "clip:" + digest)),
        start_s=0.0,
        duration_s=duration,
        label=f"Imported paths ({len(paths)} vessels)",
        params=MotionParams(shape=shape, x_m=0.0, y_m=0.0),
    )
    fleet = FleetConfig(vessel_count=len(paths), area=_area_around(vehicles))
    if origin is not None:
        fleet = fleet.model_copy(update={"origin": origin})
    return Project(
        id=str(uuid.uuid5(_NAMESPACE, "project:" + digest)),
        name=f"Imported from {source}"[:200],
        duration_s=duration,
        fleet=fleet,
        tracks=Tracks(motion=[clip]),
    )


def _area_around(vehicles: list[_Vehicle]) -> Polygon:
    """The default show area, grown to hold every path with AREA_PAD_M of water around it."""
    xy = np.concatenate([v.xy_m for v in vehicles])
    lo = np.minimum(xy.min(axis=0) - AREA_PAD_M, [-30.0, -20.0])
    hi = np.maximum(xy.max(axis=0) + AREA_PAD_M, [30.0, 20.0])
    corners = [(lo[0], lo[1]), (hi[0], lo[1]), (hi[0], hi[1]), (lo[0], hi[1])]
    return Polygon(points=[Point2(x_m=float(x), y_m=float(y)) for x, y in corners])


def _first_error(exc: Exception) -> str:
    if isinstance(exc, ValidationError):
        e = exc.errors()[0]
        where = ".".join(str(p) for p in e["loc"])
        return f"{where}: {e['msg']}" if where else str(e["msg"])
    return str(exc)
