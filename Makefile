# roughnav: the single entry point. `make help` lists the targets.
SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := help

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
LOCK_HASH := $(shell sha256sum environment.lock | cut -c1-16)
STAMP := $(VENV)/.lock-$(LOCK_HASH)
EDITABLE := $(VENV)/.editable

PROFILE ?= quick
PAPERS ?=
SEEDS ?=
FORCE ?=
PYTEST_ARGS ?=
# pytest-xdist processes of `make test` (the notebooks share one; see tests/conftest.py)
TEST_JOBS ?= 2
# make sweep: PAPER=id and GRID='seed=0..1 gamma=0.9,0.99' or NAME= (a sweep of its sweep file)
PAPER ?=
GRID ?=
NAME ?=
BACKEND ?=
ADDRESS ?=
JOBS ?=

# pip's global config here lists extra local indexes; their "ignored location" notes are noise.
QUIET_PIP := { grep -v -e '^WARNING: Location' -e '^$$' || true; }

.PHONY: help venv reproduce sweep test lab book bench lock lint format sync clean

help: ## list the targets
	@grep -E '^[a-z-]+:.*## ' $(MAKEFILE_LIST) | awk -F':.*## ' '{printf "  make %-10s %s\n", $$1, $$2}'
	@echo "  variables: PROFILE=smoke|quick|paper (default quick), PAPERS='id ...', SEEDS=0,1,2, FORCE=1"
	@echo "  sweep: PAPER=id GRID='seed=0..1 gamma=0.9,0.99' or NAME=name, BACKEND=local|ray, JOBS=N, ADDRESS=head:6379"

$(STAMP): environment.lock
	@echo "creating $(VENV) from environment.lock ($(LOCK_HASH))"
	rm -rf $(VENV)
	$(PYTHON) -c 'import sys; assert sys.version_info[:2] == (3, 11), "roughnav needs Python 3.11"'
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet -r environment.lock 2>&1 | $(QUIET_PIP)
	touch $@

$(EDITABLE): $(STAMP) pyproject.toml
	$(BIN)/pip install --quiet --no-deps --no-build-isolation -e . 2>&1 | $(QUIET_PIP)
	touch $@

venv: $(EDITABLE) ## create or refresh .venv when environment.lock changed

reproduce: venv ## run every notebook at PROFILE through papermill into results/
	$(BIN)/roughnav reproduce --profile $(PROFILE) $(if $(PAPERS),--papers "$(PAPERS)") \
		$(if $(SEEDS),--seeds $(SEEDS)) $(if $(FORCE),--force)

sweep: venv ## run PAPER's notebook over GRID (or sweep NAME of its sweep file), resumable, merged
	$(if $(PAPER),,$(error give PAPER=<paper_id>, e.g. make sweep PAPER=ddpg_mapless NAME=gamma))
	$(BIN)/roughnav sweep $(PAPER) $(foreach g,$(GRID),--grid '$(g)') $(if $(NAME),--name $(NAME)) \
		$(if $(filter command line environment,$(origin PROFILE)),--profile $(PROFILE)) \
		$(if $(BACKEND),--backend $(BACKEND)) $(if $(ADDRESS),--address $(ADDRESS)) \
		$(if $(JOBS),--jobs $(JOBS)) $(if $(FORCE),--force)

# pytest exits 5 when a selection holds no test (PYTEST_ARGS naming files without serial tests)
test: venv ## unit tests and every notebook at the smoke profile (serial tests, then -n 2)
	$(BIN)/python -m pytest -m serial $(PYTEST_ARGS) || [ $$? -eq 5 ]
	$(BIN)/python -m pytest -m "not serial" -n $(TEST_JOBS) --dist loadgroup $(PYTEST_ARGS)

book: venv ## the static HTML book from results/ into build/book/ (open build/book/index.html)
	$(BIN)/roughnav book

lab: venv ## JupyterLab on 127.0.0.1 with a token
	$(BIN)/jupyter lab --ip=127.0.0.1 --no-browser --ServerApp.root_dir=$(CURDIR) \
		$(if $(filter 0,$(shell id -u)),--allow-root)

bench: venv ## steps/s of every env against the floor of its primitives
	$(BIN)/roughnav bench

lock: venv ## regenerate environment.lock from pyproject.toml (pip-compile)
	$(BIN)/pip-compile --quiet --extra dev --extra cluster --strip-extras --allow-unsafe \
		--no-emit-index-url --no-emit-find-links --output-file environment.lock pyproject.toml \
		2>&1 | $(QUIET_PIP)

lint: venv ## ruff format check, ruff check, the import-layer contracts, notebook/pair check
	$(BIN)/ruff format --check .
	$(BIN)/ruff check .
	$(BIN)/lint-imports
	$(BIN)/roughnav check-notebooks

format: venv ## ruff format and fix
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

sync: venv ## regenerate stripped notebooks/*.ipynb from their .py pairs
	$(BIN)/roughnav sync-notebooks

clean: ## remove .venv, caches and interrupted results
	rm -rf $(VENV) .pytest_cache .ruff_cache build *.egg-info
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
	find results -mindepth 2 -maxdepth 2 -name '.*' -type d -prune -exec rm -rf {} + 2>/dev/null || true
