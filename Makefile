# Every target does its own set-up on a fresh machine: it creates .venv and installs ridelab.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
DOCS_STAMP := $(VENV)/.installed-docs
AGREEMENT := $(CURDIR)/docs/_build/agreement

.PHONY: setup demo test test-all bench lint typecheck docs docs-fast clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

$(DOCS_STAMP): $(STAMP) pyproject.toml
	$(BIN)/python -m pip install --quiet -e ".[test,docs]"
	touch $(DOCS_STAMP)

setup: $(STAMP)

demo: $(STAMP)
	$(BIN)/ridelab demo -o out/demo

test: $(STAMP)
	$(BIN)/python -m pytest -m "not slow" -q tests src/ridelab --doctest-modules --durations=30

test-all: $(STAMP)
	$(BIN)/python -m pytest -q tests src/ridelab --doctest-modules

bench: $(STAMP)
	$(BIN)/python -m pytest benchmarks -q --benchmark-only

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks

typecheck: $(STAMP)
	$(BIN)/mypy src/ridelab

# The site, offline: the validation tests record the agreement they achieve (tests/_agreement.py)
# for the validation matrix, then Sphinx builds with warnings as errors; the gallery runs. The
# run is recorded in docs/validation_record/ (commit it) for docs-fast.
VALIDATION_RECORD := $(CURDIR)/docs/validation_record

docs: $(DOCS_STAMP)
	rm -rf $(AGREEMENT)
	RIDELAB_AGREEMENT_DIR=$(AGREEMENT) $(BIN)/python -m pytest tests/validation -q -p no:cacheprovider
	$(BIN)/python docs/record_validation.py $(AGREEMENT) $(VALIDATION_RECORD)
	RIDELAB_AGREEMENT_DIR=$(AGREEMENT) $(BIN)/sphinx-build -W --keep-going -b html docs docs/_build/html
	@echo "documentation: docs/_build/html/index.html"

# The site without the validation run (about 2 min instead of 13): the validation matrix comes
# from the run `make docs` last recorded (docs/validation_record/, the page names its date and
# commit); the gallery still runs.
docs-fast: $(DOCS_STAMP)
	RIDELAB_AGREEMENT_DIR=$(VALIDATION_RECORD) $(BIN)/sphinx-build -W --keep-going -b html docs docs/_build/html
	@echo "documentation: docs/_build/html/index.html (validation matrix: docs/validation_record/run.json)"

clean:
	rm -rf $(VENV) out .pytest_cache docs/_build docs/auto_gallery docs/api/generated docs/sg_execution_times.rst
