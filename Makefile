# ddr-escape: the two commands a newcomer needs are `make demo` and `make test`.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
TEST_STAMP := $(VENV)/.installed-test
DOCS_STAMP := $(VENV)/.installed-docs

.PHONY: install demo test test-fast lint docs clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e .
	@touch $@

$(TEST_STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e '.[test,hji,distributed,progress,rl,rl-baselines,docs,fast]'
	$(BIN)/ddr-escape kernel --build  # fill numba's cache once, not at first use
	@touch $@ $(STAMP)

$(DOCS_STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e '.[docs,hji,distributed,progress,rl,rl-baselines]'
	@touch $@ $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(BIN)/ddr-escape demo

lint: $(TEST_STAMP)
	$(BIN)/ruff check src tests benchmarks

# The explorer's browser tests drive the system's Chromium (Debian's package; CI runs as root).
CHROMIUM := /usr/bin/chromium
$(CHROMIUM):
	apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null

# The whole suite with the fast extra (numba), then the layers that compute without it: the
# tests hide numba (tests/conftest.py), as on a machine without the extra.
# Both run on every core (pytest-xdist, `-n auto`); the tests do not depend on the load.
test: $(TEST_STAMP) $(CHROMIUM)
	$(BIN)/ruff check src tests benchmarks
	$(BIN)/python -m pytest -n auto
	DDR_ESCAPE_TEST_WITHOUT_FAST=1 $(BIN)/python -m pytest -n auto -q -m "not slow" \
		tests/model tests/solution tests/sim tests/cli tests/envs tests/test_package.py

# The quick loop: everything but the tests marked slow. `make test` stays the CI gate.
test-fast: $(TEST_STAMP) $(CHROMIUM)
	$(BIN)/python -m pytest -n auto -q -m "not slow"

# The documentation site: strict (warnings are errors, nitpicky references) and offline; the
# tutorials in docs/tutorials are executed. Open site/index.html.
docs: $(DOCS_STAMP)
	rm -rf site jupyter_execute
	$(BIN)/python -m sphinx -b html -E -W --keep-going -n -q docs site
	grep -q 'id="ddr_escape.game.Game.value"' site/api/generated/ddr_escape.game.html

clean:
	rm -rf $(VENV) build dist src/*.egg-info .pytest_cache .hypothesis site jupyter_execute docs/api/generated docs/_generated .docs-cache
