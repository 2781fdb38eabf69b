# Two commands on a fresh machine:  make run  (the default pipeline)  and  make test.
# Both install exactly the tested versions of requirements.lock (the lock) into .venv first.
VENV    ?= .venv
PYTHON  ?= python3
PY      := $(VENV)/bin/python
STAMP   := $(VENV)/.htamp-installed
LOCK    := requirements.lock
# The default pipeline; `make run RUN_STAGES=[task]` runs less, RUN_ARGS adds overrides.
RUN_STAGES ?= [motion,task,mission]
RUN_ARGS   ?=
# `make mlflow-server`: a tracking server for sweeps whose jobs run in parallel or on other
# hosts. The backend is SQLite on one machine; on a cluster point MLFLOW_BACKEND at
# PostgreSQL (postgresql://USER:PASSWORD@HOST:5432/mlflow) and MLFLOW_HOST at 0.0.0.0.
MLFLOW_HOST      ?= 127.0.0.1
MLFLOW_PORT      ?= 5000
MLFLOW_BACKEND   ?= sqlite:///$(CURDIR)/outputs/mlflow-server.db
MLFLOW_ARTIFACTS ?= $(CURDIR)/outputs/mlflow-server-artifacts
MLFLOW_WORKERS   ?= 2
# `make test-latest`: the test suite against the newest releases pyproject.toml admits.
LATEST  ?= .venv-latest
EXTRAS  := dev,cluster,search

.PHONY: run test test-fast test-latest lint format bench lock lock-upgrade mlflow-server clean

# The lock pins pip and setuptools too; htamp itself is installed without dependencies and
# without build isolation, so nothing outside the lock is fetched. torch==2.13.0 is taken
# from the machine's wheelhouse where pip's find-links has its CPU build (a few hundred MB),
# else from the package index.
$(STAMP): pyproject.toml $(LOCK)
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet "$$(grep '^pip==' $(LOCK))"
	$(PY) -m pip install --quiet -r $(LOCK)
	$(PY) -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

run: $(STAMP)
	$(VENV)/bin/htamp stages=$(RUN_STAGES) $(RUN_ARGS)

# Every tier (unit, in-process integration, the htamp command and servers in subprocesses,
# learning to thresholds), the tests spread over the cores and handed out one at a time,
# slow ones first (tests/conftest.py); `make test-fast` (`pytest` over the cores) runs the unit and
# in-process tier between edits.
TEST_WORKERS ?= auto
ALL_TIERS := -m "" -n $(TEST_WORKERS) --dist load --maxschedchunk 1
test: $(STAMP)
	$(PY) -m pytest $(ALL_TIERS)

test-fast: $(STAMP)
	$(PY) -m pytest -n $(TEST_WORKERS)

# No lock: a fresh venv gets the newest release of everything in pyproject.toml's ranges
# (torch stays at 2.13.0, installed first, since it satisfies them).
test-latest:
	rm -rf $(LATEST)
	$(PYTHON) -m venv $(LATEST)
	$(LATEST)/bin/python -m pip install --quiet --upgrade pip
	$(LATEST)/bin/python -m pip install --quiet "torch==2.13.0"
	$(LATEST)/bin/python -m pip install --quiet -e ".[$(EXTRAS)]"
	$(LATEST)/bin/python -m pip freeze --exclude-editable > $(LATEST)/versions.txt
	HTAMP_UNLOCKED=1 $(LATEST)/bin/python -m pytest $(ALL_TIERS)

# Re-resolve the lock after pyproject.toml changed (keeping the pins it can keep);
# lock-upgrade moves every pin to the newest release the ranges admit.
LOCK_CMD = $(VENV)/bin/pip-compile --quiet --extra dev --extra cluster --extra search \
	--strip-extras --allow-unsafe --no-emit-index-url --no-emit-find-links \
	-c requirements/pins.txt -o $(LOCK) pyproject.toml
lock: $(STAMP)
	$(LOCK_CMD)
	sed -i 's/^torch==\([0-9.]*\)+cpu$$/torch==\1/' $(LOCK)

lock-upgrade: $(STAMP)
	$(LOCK_CMD) --upgrade
	sed -i 's/^torch==\([0-9.]*\)+cpu$$/torch==\1/' $(LOCK)

# MLflow's job runner (GenAI evaluation jobs: seven more processes) is not used by htamp.
mlflow-server: $(STAMP)
	mkdir -p outputs
	MLFLOW_SERVER_ENABLE_JOB_EXECUTION=false $(VENV)/bin/mlflow server --backend-store-uri "$(MLFLOW_BACKEND)" \
		--artifacts-destination "$(MLFLOW_ARTIFACTS)" --serve-artifacts \
		--host $(MLFLOW_HOST) --port $(MLFLOW_PORT) --workers $(MLFLOW_WORKERS)

lint: $(STAMP)
	$(VENV)/bin/ruff check htamp tests bench tools
	$(VENV)/bin/ruff format --check htamp tests bench tools
	$(VENV)/bin/mypy

format: $(STAMP)
	$(VENV)/bin/ruff format htamp tests bench tools
	$(VENV)/bin/ruff check --fix htamp tests bench tools

bench: $(STAMP)
	@for b in bench/bench_*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

clean:
	rm -rf $(VENV) $(LATEST) outputs/runs outputs/multirun outputs/mlflow.db outputs/artifacts
