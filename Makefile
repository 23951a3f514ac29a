# Quick start: `make run` and `make test` set up .venv themselves on a fresh machine.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: run test lint bench experiment mutate clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

run: $(STAMP)
	$(BIN)/hypograph run

test: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/mypy
	$(BIN)/python -m pytest

bench: $(STAMP)
	$(BIN)/python bench/worldmodel.py --quick
	$(BIN)/python bench/association.py --quick
	$(BIN)/python bench/episode.py --quick
	$(BIN)/python bench/ik.py --quick
	$(BIN)/python bench/row_http.py --quick
	$(BIN)/python bench/fleet.py --quick

experiment: $(STAMP)
	$(BIN)/hypograph experiment --jobs 2 --out results

# Every rule load-bearing: each mutant of a rule must fail a test (tools/rule_mutation.py).
mutate: $(STAMP)
	$(BIN)/python tools/rule_mutation.py --jobs 2

clean:
	rm -rf $(VENV) build dist *.egg-info .pytest_cache .mypy_cache .ruff_cache
