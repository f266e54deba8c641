# The two commands of the README: `make demo` (set up + main job) and `make test` (set up + tests).
VENV ?= .venv
export VENV
# Nothing may download from a model hub at run time; keep caches inside the project's cache root.
export HF_HUB_OFFLINE := 1
export ROBOASSIST_HOME ?= $(HOME)/.cache/roboassist
export HF_HOME := $(ROBOASSIST_HOME)/hf
export TORCH_HOME := $(ROBOASSIST_HOME)/torch
PY := $(VENV)/bin/python

.PHONY: setup demo test lint bench-render bench-control bench-scene bench-planner bench-safety clean

setup:
	@bash scripts/bootstrap.sh

demo: setup
	$(VENV)/bin/roboassist demo

test: setup
	$(PY) -m pytest -q

lint: setup
	$(VENV)/bin/ruff check . && $(VENV)/bin/ruff format --check .

bench-render: setup
	$(PY) bench/render.py

bench-control: setup
	$(PY) bench/control.py

bench-scene: setup
	$(PY) bench/scene.py

bench-planner: setup
	$(PY) bench/planner.py

bench-safety: setup
	$(PY) bench/safety.py

clean:
	rm -rf outputs .pytest_cache
