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
	@# A CPU build of torch from the local wheelhouse when the machine has one (pip's
	@# configured find-links); elsewhere the ordinary torch from the package index.
	$(PY) -m pip install --quiet --no-index "torch==2.13.0" 2>/dev/null \
		|| echo "no local torch 2.13.0 wheel: torch comes from the package index"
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
