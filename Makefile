# Everything installs itself into .venv in the checkout on first use.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
HOST   ?= 127.0.0.1
PORT   ?= 8000

.PHONY: install run test test-full test-postgres bench bench-memory bench-work-units load clean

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

# Speed, side by side in one run, each figure with its target beside it: the paper's figures and the simulator's
# cost, in-process sizing over the seeded request family (feasible and infeasible apart, with the brute-force
# ratio), the same family through HTTP with the checks' share and where the HTTP extra goes (on a server running
# open, then on one with an API key that every request sends), a whole-catalogue sweep through the batch API, and a
# fifth client's small design while four others attack the service.
bench: install
	$(BIN)/python bench/launch_eval.py
	$(BIN)/python bench/design_family.py --passes 3
	$(BIN)/python bench/http_latency.py
	$(BIN)/python bench/http_latency.py --with-key
	$(BIN)/python bench/read_latency.py
	$(BIN)/python bench/sweep_throughput.py
	$(BIN)/python bench/batch_acceptance.py
	$(BIN)/python bench/load.py --starvation --samples 30
	$(BIN)/python bench/load.py

# The CPU cost of each unit of work the search's time limit counts (solver/work.py), refitted on this machine.
bench-work-units: install
	$(BIN)/python bench/work_unit_costs.py

# A worker's memory over 1 000 designs and 100 user cords of up to 1 000 points (several minutes).
bench-memory: install
	$(BIN)/python bench/memory.py

# Loopback load only: 8 clients × 250 requests against its own server (2 solver processes, SQLite).
load: install
	$(BIN)/python bench/load.py

clean:
	rm -rf $(VENV) .pytest_cache *.egg-info
