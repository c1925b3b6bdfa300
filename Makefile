# Two commands do all the set-up: `make run` (the paper study) and `make test` (the suite).
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
OUT    ?= out/paper

.PHONY: run test test-slow docs lint typecheck venv bench mutation clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(VENV)/.installed: $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e .
	touch $@

$(VENV)/.installed-test: $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(VENV)/.installed $@

$(VENV)/.installed-docs: $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e ".[docs]"
	touch $(VENV)/.installed $@

venv: $(VENV)/.installed

run: $(VENV)/.installed
	$(BIN)/cargoride study paper -o $(OUT) --overwrite

lint: $(VENV)/.installed-test
	$(BIN)/ruff check src tests benchmarks tools
	$(BIN)/ruff format --check src tests benchmarks tools
	$(BIN)/lint-imports

typecheck: $(VENV)/.installed-test
	$(BIN)/mypy src

# The suite and the doctests of every module under src/ (the CLI's __main__ runs the CLI).
test: $(VENV)/.installed-test lint typecheck
	$(BIN)/python -m pytest -q -m "not slow" --doctest-modules \
		--ignore=src/cargoride/cli/__main__.py tests src

test-slow: $(VENV)/.installed-test
	$(BIN)/python -m pytest -q -m slow || [ $$? -eq 5 ]

# The documentation site, gallery examples executed, warnings as errors: docs/_build/html.
docs: $(VENV)/.installed-docs
	MPLBACKEND=Agg $(BIN)/python -m sphinx -W --keep-going -b html docs docs/_build/html

bench: $(VENV)/.installed-test
	$(BIN)/python benchmarks/bench_single.py

# Mutation testing of the physics modules (docs/reliability.md §9); report in out/mutation.
$(VENV)/.installed-mutation: $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e ".[test,mutation]"
	touch $(VENV)/.installed $(VENV)/.installed-test $@

mutation: $(VENV)/.installed-mutation
	$(BIN)/python tools/mutation.py --jobs 2

clean:
	rm -rf $(VENV) out .pytest_cache .mypy_cache .ruff_cache
	rm -rf docs/_build docs/generated docs/gallery docs/reference/_generated
	rm -f docs/api.rst docs/guide/_optional_toc.md docs/sg_execution_times.rst
