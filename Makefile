# The README's two commands on a fresh machine: `make run` and `make test`.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
# the test suite on every core (pytest-xdist; each test file stays on one worker)
JOBS   ?= $(shell nproc 2>/dev/null || echo 2)

.PHONY: run test fuzz setup clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e '.[test,notebook,lab]'
	touch $(STAMP)

setup: $(STAMP)

run: $(STAMP)
	$(BIN)/gatherlab run --seed 1

test: $(STAMP)
	scripts/system-deps
	$(BIN)/ruff check gatherlab tests scripts benchmarks
	$(BIN)/mypy
	$(BIN)/python -m pytest -n $(JOBS) --dist worksteal --durations=15

# the fuzz tests longer, from a fresh random seed each time (nightly-style; FUZZ_EXAMPLES per test)
FUZZ_EXAMPLES ?= 5000
fuzz: $(STAMP)
	GATHERLAB_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) $(BIN)/python -m pytest -n $(JOBS) tests/property/test_fuzz.py \
		-p no:cacheprovider --hypothesis-show-statistics -q

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache .hypothesis
