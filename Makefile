# Development tasks for seqplan. Everything runs from .venv/bin, no activation needed.
#
# The editable install uses setuptools' strict mode, which links the files that
# exist at install time into build/__editable__.*; a new, removed or renamed
# source file needs a reinstall, an edited one does not. The install stamp
# therefore carries a hash of pyproject.toml and of the sorted list of source
# files, and `make setup` reinstalls only when that hash changes.
#
# pynusmv (NuSMV as a library) and the NuSMV executable come from
# scripts/install_nusmv.sh, which builds them once per machine into a cache
# outside the repo (~/.cache/seqplan/nusmv, or $SEQPLAN_CACHE) and otherwise
# installs from it in seconds. Its stamp carries a hash of the script, so a
# change to the script reruns it; `make nusmv` reruns it anyway.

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
NUSMV_HASH := $(shell sha256sum scripts/install_nusmv.sh | cut -c1-16)
NUSMV_STAMP := $(VENV)/.nusmv-$(NUSMV_HASH)

.PHONY: setup test lint typecheck demo clean nusmv fuzz mosquitto

# Byte-code for the project's own modules, beside the editable install's links (pip compiles
# the dependencies' at install time): where PYTHONDONTWRITEBYTECODE is set, as on these
# machines, every command would otherwise compile them anew, 0.1-0.15 s of each start-up.
# Incremental: only changed files are compiled again.
setup: $(NUSMV_STAMP) $(STAMP) mosquitto
	$(BIN)/python -m compileall -q -j 0 build/__editable__.*/seqplan

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

# pynusmv goes in first, so the project's install finds it there.
$(NUSMV_STAMP): | $(BIN)/python
	rm -f $(VENV)/.nusmv-*
	bash scripts/install_nusmv.sh $(VENV)
	touch $@

nusmv: | $(BIN)/python
	rm -f $(VENV)/.nusmv-*
	bash scripts/install_nusmv.sh $(VENV)
	touch $(NUSMV_STAMP)

$(STAMP): | $(BIN)/python $(NUSMV_STAMP)
	rm -f $(VENV)/.installed-*
	$(BIN)/python -m pip install -q -e '.[dev]' --config-settings editable_mode=strict
	touch $@

# Mosquitto, the MQTT broker the network tests start on loopback, and its clients
# (mosquitto_sub reads what the engine publishes): Debian's packages.
mosquitto:
	@{ command -v mosquitto >/dev/null || test -x /usr/sbin/mosquitto; } \
		&& command -v mosquitto_sub >/dev/null || { \
		echo "installing Mosquitto and its clients (Debian's packages) for the MQTT tests"; \
		apt-get update -qq && DEBIAN_FRONTEND=noninteractive \
		apt-get install -y -qq mosquitto mosquitto-clients >/dev/null; }

lint: setup
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

typecheck: setup
	$(BIN)/mypy

# pytest exits 5 when it collects no test; that stays a failure here.
test: lint typecheck
	$(BIN)/pytest

# The fuzz tests of model files, of fault and command scripts and of plant2d layouts and
# fault scripts, with many more cases than `make test` runs (300, 400, 150 and 150);
# FUZZ_CASES (each) and FUZZ_SEED choose how many and which sequence.
FUZZ_CASES ?= 5000
FUZZ_SEED ?= 1
fuzz: setup
	SEQPLAN_FUZZ_CASES=$(FUZZ_CASES) SEQPLAN_FUZZ_SEED=$(FUZZ_SEED) \
		$(BIN)/pytest -q -p no:cacheprovider tests/test_fuzz_models.py tests/test_fuzz_scripts.py \
		"tests/test_plant2d_layout.py::test_mutated_layouts_never_crash_and_every_error_is_located" \
		"tests/test_plant2d_layout.py::test_mutated_plant_fault_scripts_never_crash_and_every_error_is_located"

demo: setup
	bash scripts/demo.sh

# build/ holds the strict editable links, so removing it also drops the stamp.
clean:
	rm -rf build dist *.egg-info .mypy_cache .ruff_cache .pytest_cache .hypothesis
	rm -f $(VENV)/.installed-*
	find . -path ./$(VENV) -prune -o -type d -name __pycache__ -prune -exec rm -rf {} +
