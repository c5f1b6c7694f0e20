# Everything installs itself into .venv in the checkout on first use.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp
HOST   ?= 127.0.0.1
PORT   ?= 8000

.PHONY: install run test test-full bench clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

install: $(STAMP)

run: install
	$(BIN)/python -m app --host $(HOST) --port $(PORT)

test: install
	$(BIN)/python -m pytest -q

test-full: install
	$(BIN)/python -m pytest -q -m slow --run-slow

bench: install
	$(BIN)/python bench/launch_eval.py

clean:
	rm -rf $(VENV) .pytest_cache *.egg-info
