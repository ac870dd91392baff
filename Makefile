# Every target creates the virtual environment it needs; a fresh clone needs nothing else.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: install test test-fast test-heavy lint demo bench clean

install: $(STAMP)

# requirements.lock pins every package once (one OCP distribution, see README "Dependencies");
# --no-deps keeps pip from adding build123d's cadquery-ocp-novtk beside cadquery's cadquery-ocp.
$(STAMP): pyproject.toml requirements.lock
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet --no-deps -r requirements.lock
	$(PY) -m pip install --quiet --no-deps -e .
	$(PY) tools/check_env.py
	touch $(STAMP)

# everything: analytic, kernel, export, CLI, gallery, arris reader, headless browser
test: $(STAMP)
	$(PY) -m pytest -q

# the fast loop: everything but the gallery, arris and browser tests (marked slow)
test-fast: $(STAMP)
	$(PY) -m pytest -q -m "not slow"

# test plus the heavy tests (arris reading every fitted part in full: add tens of minutes)
test-heavy: $(STAMP)
	$(PY) -m pytest -q --heavy

lint: $(STAMP)
	$(VENV)/bin/ruff check src tests examples benchmarks tools
	$(VENV)/bin/mypy
	$(PY) tools/longfuncs.py src 60 --fail

demo: $(STAMP)
	$(VENV)/bin/parasurf gallery -o out

bench: $(STAMP)
	$(PY) benchmarks/run.py

clean:
	rm -rf $(VENV) out .pytest_cache
