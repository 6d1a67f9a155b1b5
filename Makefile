# Development tasks for seqplan. Everything runs from .venv/bin, no activation needed.
#
# The editable install uses setuptools' strict mode, which links the files that
# exist at install time into build/__editable__.*; a new, removed or renamed
# source file needs a reinstall, an edited one does not. The install stamp
# therefore carries a hash of pyproject.toml and of the sorted list of source
# files, and `make setup` reinstalls only when that hash changes.

SHELL := /bin/bash
.SHELLFLAGS := -euo pipefail -c
.DEFAULT_GOAL := test

PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
SRC_DIRS := seqplan runtime backends smv_templates plant2d tui

SRC_HASH := $(shell { cat pyproject.toml; \
	find $(SRC_DIRS) -type f ! -path '*/__pycache__/*' ! -name '*.py[co]' 2>/dev/null \
	| LC_ALL=C sort; } | sha256sum | cut -c1-16)
STAMP := $(VENV)/.installed-$(SRC_HASH)

.PHONY: setup test lint typecheck demo clean

setup: $(STAMP)

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

$(STAMP): | $(BIN)/python
	rm -f $(VENV)/.installed-*
	$(BIN)/python -m pip install -q -e '.[dev]' --config-settings editable_mode=strict
	touch $@

lint: setup
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

typecheck: setup
	$(BIN)/mypy

# pytest exits 5 when it collects no test; that stays a failure here.
test: lint typecheck
	$(BIN)/pytest

demo: setup
	bash scripts/demo.sh

# build/ holds the strict editable links, so removing it also drops the stamp.
clean:
	rm -rf build dist *.egg-info .mypy_cache .ruff_cache .pytest_cache .hypothesis
	rm -f $(VENV)/.installed-*
	find . -path ./$(VENV) -prune -o -type d -name __pycache__ -prune -exec rm -rf {} +
