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
