# Each target sets itself up: the first run creates .venv and installs what it needs.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
BASE   := $(VENV)/.posekit-base
STAMP  := $(VENV)/.posekit-installed

.PHONY: tour figures test lint bench bench-smoke clean

# posekit itself, with its optional pictures and progress bars (all `make tour` needs)
$(BASE): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e ".[plot,cli]"
	touch $(BASE)

# plus the test tools and the peer libraries for cross-checks and benchmarks
$(STAMP): $(BASE) requirements/test.txt requirements/bench.txt
	$(BIN)/python -m pip install -q -e . -r requirements/test.txt -r requirements/bench.txt
	touch $(STAMP)

tour: $(BASE)             ## the guided tour through the lecture
	$(BIN)/posekit tour

figures: $(BASE)          ## regenerate the tour's figures shown in the README (docs/figures)
	$(BIN)/posekit tour --out docs/figures > /dev/null

test: $(STAMP)            ## the whole test suite
	$(BIN)/python -m pytest

lint: $(STAMP)            ## ruff on src, tests, benchmarks; strict mypy on src
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/ruff format --check src tests benchmarks
	$(BIN)/mypy

bench: $(STAMP)           ## posekit vs the peers, ratios printed
	$(BIN)/python -m benchmarks

bench-smoke: $(STAMP)     ## a tiny run so the benchmarks never rot
	$(BIN)/python -m benchmarks --smoke

clean:
	rm -rf $(VENV) .pytest_cache .mypy_cache .ruff_cache .hypothesis
