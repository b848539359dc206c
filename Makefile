# pgswarm: the two commands for a fresh machine are `make demo` and `make test`.
# Installs are locked: requirements.lock pins every direct and transitive dependency (made by
# `make lock` from pyproject.toml's ranges and lock.in's pins); `make test-latest` checks the
# suite against the newest releases that those ranges admit, in a second venv without the lock.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
LOCK   := requirements.lock
LATEST := .venv-latest

export MUJOCO_GL ?= egl
export OMP_WAIT_POLICY ?= PASSIVE
export OMP_NUM_THREADS ?= 1

.PHONY: demo test test-latest lock lint format typecheck bench startup clean

$(STAMP): pyproject.toml $(LOCK)
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/pip install -q -r $(LOCK)
	$(BIN)/pip install -q --no-deps -e .
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/pgswarm demo --force

test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy
	$(BIN)/python -m pytest -q -n 2

# The lock: every version a fresh machine installs. Regenerate after changing pyproject.toml's
# dependencies (or to move to newer releases), then run `make test`.
lock: $(STAMP)
	$(BIN)/pip-compile --quiet --extra dev --strip-extras --no-emit-index-url \
	    --no-emit-find-links --output-file $(LOCK) pyproject.toml lock.in

# The default suite on the newest releases pyproject.toml admits (torch stays at the machines'
# CPU wheel): a fresh venv each time, so nothing of the lock carries over.
test-latest:
	rm -rf $(LATEST)
	$(PYTHON) -m venv $(LATEST)
	$(LATEST)/bin/pip install -q --upgrade --upgrade-strategy eager -c lock.in -e ".[dev]"
	$(LATEST)/bin/pip list --format=freeze | grep -iE '^(mujoco|mink|dm-control|numpy|opencv|torch|pupil)'
	$(LATEST)/bin/python -m pytest -q -n 2

lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

format: $(STAMP)
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

typecheck: $(STAMP)
	$(BIN)/mypy

bench: $(STAMP)
	for b in benchmarks/bench_*.py; do $(BIN)/python $$b || exit 1; done

startup: $(STAMP)
	$(BIN)/python benchmarks/bench_startup.py

clean:
	rm -rf $(VENV) $(LATEST) .pytest_cache .mypy_cache .ruff_cache
