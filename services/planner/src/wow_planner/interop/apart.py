"""The planner's file conversions as its worker process runs them (`wow_kit.heavy.run_apart`).

Fitting a fleet's curves for .skyc, writing .vviz and reading an imported show are seconds of Python that
hold the GIL. On the service's low-priority threads, a holder the kernel preempts on a busy machine (a SITL
fleet beside it) would stall the event loop, and with it every preview the Studio asks for. In the worker
they share neither the GIL nor the collector, and a file that brings its reader down (out of memory, a
crash in a native library) takes the worker with it (the request gets 503), not the planner.

These take a show file's bytes and return bytes and plain values: a decoded show pickles far slower than
its file. The imports (`import_skyc`, `import_csv`) run there as they are.
"""

from __future__ import annotations

from dataclasses import dataclass

from wow_proto.show_sampler import Show

from wow_planner.interop.skyc_export import ZoneChoice, export_skyc
from wow_planner.interop.vviz_export import export_vviz


@dataclass(frozen=True)
class SkycFile:
    raw: bytes
    """The .skyc file (a ZIP)."""
    max_error_m: float
    """Largest distance between the exported curve and ours [m]."""


def skyc_of_show(
    show_file: bytes,
    zone: ZoneChoice,
    tolerance_m: float,
    audio_mp3: bytes | None,
    audio_filename: str | None,
    audio_start_s: float,
) -> SkycFile:
    """A compiled show file as .skyc, titled with its show id, with the music as MP3 when given."""
    show = Show.from_bytes(show_file)
    done = export_skyc(
        show, zone=zone, tolerance_m=tolerance_m, title=show.header.show_id, audio_mp3=audio_mp3,
        audio_filename=audio_filename, audio_start_s=audio_start_s,
    )  # fmt: skip
    return SkycFile(done.raw, done.max_error_m)


def vviz_of_show(show_file: bytes, zone: ZoneChoice) -> bytes:
    """A compiled show file as .vviz bytes, named with its show id."""
    show = Show.from_bytes(show_file)
    return export_vviz(show, zone=zone, name=show.header.show_id).raw
