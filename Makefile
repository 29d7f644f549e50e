# The two commands the README promises:
#   make up    set everything up and run the whole stack on embedded defaults
#   make test  set everything up and run every check and test
SHELL := /bin/bash
export UV_PYTHON_DOWNLOADS := never
# Two pytest workers: the `realtime` tests (tests/conftest.py) in one, one after another, the rest beside them.
PYTEST_WORKERS ?= 2
UV := $(shell command -v uv 2>/dev/null || echo "python3 -m uv")

.PHONY: up test setup lint typecheck pytest bench

setup:
	@bash deploy/scripts/bootstrap.sh

up: setup
	$(UV) run wow up $(ARGS)

test: setup
	@bash deploy/scripts/system-deps.sh
	$(UV) run ruff check .
	$(UV) run ruff format --check .
	$(UV) run mypy
	cd web && npm run --silent typecheck && npm test --silent
	$(UV) run pytest -n $(PYTEST_WORKERS) --dist loadgroup $(PYTEST_ARGS)

bench: setup
	$(UV) run python -m bench
