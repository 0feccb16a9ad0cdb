# kinwave: `make paper` regenerates every figure and table; `make test` runs the test suite.
# Both create .venv and install the project into it when needed.
PYTHON ?= python3.11
VENV   := .venv
BIN    := $(VENV)/bin
export MPLBACKEND := Agg
export PYTHONHASHSEED := 0
# dvc.yaml's stage commands call plain `python`: the venv comes first on PATH (this also lets
# `dvc exp run --queue` workers, whose temporary copies hold only git-tracked files, find it).
export PATH := $(CURDIR)/$(VENV)/bin:$(PATH)

.PHONY: install paper paper-force test bench clean-venv

$(BIN)/python:
	$(PYTHON) -m venv $(VENV) || python3 -m venv $(VENV)

# Every dependency at the version in requirements.lock (scripts/lock_env.py writes it; README:
# "A pinned environment"), then kinwave itself from this checkout.
$(VENV)/.installed: pyproject.toml requirements.lock | $(BIN)/python
	$(BIN)/python -m pip install --quiet -r requirements.lock -e '.[test]'
	touch $@

install: $(VENV)/.installed

# Stage times (from the stage wrapper's run records) go to the untracked .kinwave/stage_times.md.
paper: install
	$(BIN)/dvc repro
	$(BIN)/python scripts/stage_times.py
	$(BIN)/dvc status

# Rerun every stage, also those whose committed outputs (paper_figures/) are up to date.
paper-force: install
	$(BIN)/dvc repro --force
	$(BIN)/python scripts/stage_times.py
	$(BIN)/dvc status

test: install
	$(BIN)/python -m pytest -q -n 2 --dist loadscope

bench: install
	$(BIN)/kinwave bench interfaces

clean-venv:
	rm -rf $(VENV)
