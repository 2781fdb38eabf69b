# Two commands on a fresh machine:  make run  (the default pipeline)  and  make test.
VENV    ?= .venv
PYTHON  ?= python3
PY      := $(VENV)/bin/python
STAMP   := $(VENV)/.htamp-installed
# The default pipeline; `make run RUN_STAGES=[task]` runs less, RUN_ARGS adds overrides.
RUN_STAGES ?= [motion,task,mission]
RUN_ARGS   ?=

.PHONY: run test lint bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	@# torch first, pinned: pip takes it from the machine's wheelhouse where its
	@# find-links has one (a CPU build of a few hundred MB), else from the package index.
	@# Installed by the project's dependencies alone, a newer CUDA build (GBs) would come.
	$(PY) -m pip install --quiet "torch==2.13.0"
	$(PY) -m pip install --quiet -e ".[dev]"
	touch $(STAMP)

run: $(STAMP)
	$(VENV)/bin/htamp stages=$(RUN_STAGES) $(RUN_ARGS)

test: $(STAMP)
	$(PY) -m pytest

lint: $(STAMP)
	$(VENV)/bin/ruff check htamp tests bench

bench: $(STAMP)
	@for b in bench/bench_*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

clean:
	rm -rf $(VENV) outputs/runs outputs/multirun outputs/mlflow.db outputs/artifacts
