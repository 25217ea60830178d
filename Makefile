# eomgen — the two commands a new user needs are `make demo` and `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
SYSTEMS := $(sort $(wildcard systems/*.yaml))
FIRST_ORDER := $(sort $(wildcard systems/first_order/*.yaml))  # x_dot = f(x) given directly
DEMO := systems/sleigh.yaml

.PHONY: demo test lint generate check-generated bench example clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

# Reinstall whenever the project metadata changes.
$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

demo: $(STAMP)  ## derive Chaplygin's sleigh in every form, emit, check against the closed forms, plot
	$(BIN)/eomgen derive --form all $(DEMO) -o generated
	$(BIN)/eomgen check $(DEMO) --plot build/plots

test: $(STAMP)  ## the whole test suite
	$(BIN)/python -m pytest -n auto --dist worksteal  # one worker per core

lint: $(STAMP)
	$(BIN)/ruff check eomgen tests benchmarks
	$(BIN)/ruff format --check eomgen tests benchmarks
	$(BIN)/mypy

generate: $(STAMP)  ## regenerate every file in generated/, the analysis and linearisation reports too
	$(BIN)/eomgen derive --form all $(SYSTEMS) $(FIRST_ORDER) -o generated
	for f in $(SYSTEMS) $(FIRST_ORDER); do $(BIN)/eomgen analyse $$f -o generated/analysis/$$(basename $$f .yaml).md; done
	for f in $(SYSTEMS) $(FIRST_ORDER); do $(BIN)/eomgen linearize $$f -o generated/linear/$$(basename $$f .yaml).md; done

check-generated: $(STAMP)
	$(BIN)/eomgen derive --check --form all $(SYSTEMS) $(FIRST_ORDER) -o generated

bench: $(STAMP)  ## measure derivation, emission and evaluation speed against peers
	$(BIN)/python -m pip install --quiet -e '.[dev,bench]'
	$(BIN)/python benchmarks/run.py --output benchmarks/RESULTS.md

example: $(STAMP)  ## build and run the C example that integrates an emitted header, then the CasADi swing-up
	$(MAKE) -C examples run
	$(BIN)/python examples/cart_pole_swing_up.py

clean:
	rm -rf build *.egg-info .pytest_cache .mypy_cache .ruff_cache examples/rk4_spring_pendulum
