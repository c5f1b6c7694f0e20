# Everything installs itself into .venv in the checkout on first use.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
HOST   ?= 127.0.0.1
PORT   ?= 8000

.PHONY: install run test test-full test-postgres bench load clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

install: $(STAMP)

run: install
	$(BIN)/python -m app --host $(HOST) --port $(PORT)

# The whole suite. The PostgreSQL variants (tests/reliability) run when CATAPULT_TEST_POSTGRES_URL names a server
# (scripts/ci/start-postgres.sh starts one and prints it); they are skipped without it, and fail under CI=true.
test: install
	$(BIN)/python -m pytest -q

# The heavier runs: more fuzzing and generated cases, 8 × 250 load, more crash runs, a larger shared batch.
test-full: install
	$(BIN)/python -m pytest -q -m slow --run-slow

# The API suite again, on PostgreSQL (the database catapult_api that start-postgres.sh recreates empty).
test-postgres: install
	@test -n "$$CATAPULT_TEST_POSTGRES_URL" || { echo "CATAPULT_TEST_POSTGRES_URL is not set (scripts/ci/start-postgres.sh)"; exit 1; }
	CATAPULT_TEST_DATABASE_URL="$${CATAPULT_TEST_POSTGRES_URL%/*}/catapult_api" $(BIN)/python -m pytest -q tests/app/api

bench: install
	$(BIN)/python bench/launch_eval.py
	$(BIN)/python bench/design_latency.py
	$(BIN)/python bench/http_latency.py
	$(BIN)/python bench/sweep_throughput.py
	$(BIN)/python bench/load.py

# Loopback load only: 8 clients × 250 requests against its own server (2 solver processes, SQLite).
load: install
	$(BIN)/python bench/load.py

clean:
	rm -rf $(VENV) .pytest_cache *.egg-info
