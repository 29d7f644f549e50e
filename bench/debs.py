"""A Debian package's files without installing it: `apt-get download` and `dpkg-deb -x` into the cache.
No root is needed, and nothing of the package is kept in the repo."""

from __future__ import annotations

import subprocess
from pathlib import Path

from bench.rhythm_set import CACHE


def unpacked(package: str) -> Path:
    """The root the package's files are unpacked under (fetched and unpacked on first use)."""
    root = CACHE / package
    if root.is_dir():
        return root
    debs = CACHE / "debs"
    debs.mkdir(parents=True, exist_ok=True)
    subprocess.run(["apt-get", "download", package], cwd=debs, check=True, stdout=subprocess.DEVNULL)
    deb = max(debs.glob(f"{package}_*.deb"))
    subprocess.run(["dpkg-deb", "-x", str(deb), str(root)], check=True)
    return root
