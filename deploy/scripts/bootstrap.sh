#!/usr/bin/env bash
# Set up everything the repo needs from its own files: uv, the locked Python workspace, the Studio build.
set -euo pipefail
cd "$(dirname "$0")/../.."
export UV_PYTHON_DOWNLOADS=never

if ! command -v uv >/dev/null 2>&1 && ! python3 -m uv --version >/dev/null 2>&1; then
  echo "bootstrap: installing uv from PyPI" >&2
  python3 -m pip install --quiet --disable-pip-version-check uv || python3 -m pip install --quiet --user uv
fi
uv() { if command -v uv >/dev/null 2>&1; then command uv "$@"; else python3 -m uv "$@"; fi; }

uv sync --all-packages --frozen --quiet
# Bytecode compiled once per lock, as the service image does (deploy/Dockerfile.service). uv installs
# without .pyc files, and where PYTHONDONTWRITEBYTECODE is set (as on our CI machines) Python never writes
# them: every process, each service, CLI call and SITL boat, compiled numpy, scipy, pydantic and FastAPI
# from source again (6.0 s against 2.1 s of imports on a slow 2-core machine).
bytecode_stamp=.venv/.wow-bytecode.sha256
bytecode_key=$(sha256sum uv.lock | cut -d' ' -f1)
if [ ! -f "$bytecode_stamp" ] || [ "$(cat "$bytecode_stamp")" != "$bytecode_key" ]; then
  echo "bootstrap: compiling the environment's bytecode (once per lock) …" >&2
  uv sync --all-packages --frozen --quiet --compile-bytecode
  echo "$bytecode_key" > "$bytecode_stamp"
fi
# The workspace's own packages are editable installs, outside the environment: compiled here, only what
# changed since the last run. A module that does not compile fails the setup here, by name.
uv run --no-sync python -m compileall -q -j 0 proto/src services/*/src vessel-agent/src >/dev/null
# numba's kernels compiled once, by one process, before anything runs in parallel (wow_audio.kernels).
kernels_stamp=.venv/.wow-kernels.sha256
kernels_key=$(cat uv.lock services/audio/src/wow_audio/rhythm/beats.py | sha256sum | cut -d' ' -f1)
if [ ! -f "$kernels_stamp" ] || [ "$(cat "$kernels_stamp")" != "$kernels_key" ]; then
  echo "bootstrap: compiling the audio pipeline's numba kernels …" >&2
  uv run --no-sync python -m wow_audio.kernels
  echo "$kernels_key" > "$kernels_stamp"
fi

if command -v npm >/dev/null 2>&1; then
  if [ ! -d web/node_modules ] || [ web/package-lock.json -nt web/node_modules/.package-lock.json ]; then
    (cd web && npm ci --no-audit --no-fund --loglevel=error)
  fi
  # The build takes minutes on a small machine: skip it when nothing it reads has changed since the last one.
  stamp=web/dist/.sources.sha256
  sources=$( (cd web && find src index.html package.json package-lock.json tsconfig.json vite.config.ts \
    -type f -not -path 'src/api/gen/*' -print0 | sort -z | xargs -0 sha256sum) | sha256sum | cut -d' ' -f1)
  if [ -f web/dist/index.html ] && [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$sources" ]; then
    echo "bootstrap: the Studio is up to date (web/dist)" >&2
  else
    echo "bootstrap: building the Studio (web/dist); this takes a minute or two …" >&2
    (cd web && npm run --silent build >/dev/null)
    echo "$sources" > "$stamp"
  fi
else
  echo "bootstrap: npm not found; the Studio will not be built (the gateway serves a landing page)" >&2
fi
