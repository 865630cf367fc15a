# Two commands on a fresh machine:  make course   and   make test   (see README).
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
NBVAL  := --nbval-lax --nbval-current-env --nbval-sanitize-with tests/nbval_sanitize.cfg

.PHONY: env course test browser-test lab refresh bench student clean

env: $(STAMP)

$(STAMP): environment.txt pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r environment.txt
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	touch $@

## Build the course: execute every lesson into build/, render HTML and an index, write figures/.
course: $(STAMP)
	$(PY) -m gradelib.course build

## Run every test: unit and property tests, nbval over the lessons (FAST mode), benchmark smoke runs.
test: $(STAMP)
	GRADELIB_FAST=1 GRADELIB_FIGURE_DIR=build/test-figures $(PY) -m pytest tests notebooks $(NBVAL) -q

## The real-browser test alone (JupyterLab + headless Chromium; installs Debian's chromium as root if missing).
browser-test: $(STAMP)
	GRADELIB_FAST=1 $(PY) -m pytest tests/test_browser.py -q

## Open the lessons in JupyterLab, in the course environment.
lab: $(STAMP)
	$(VENV)/bin/jupyter lab notebooks

## Maintainers: re-execute the committed notebooks in place to refresh their stored outputs.
refresh: $(STAMP)
	$(PY) -m gradelib.course refresh

## Student copies: solutions replaced by stubs, outputs cleared, into build/student/.
student: $(STAMP)
	$(PY) -m gradelib.release

## Full benchmarks (minutes); results go to benchmarks/results/.
bench: $(STAMP)
	for b in benchmarks/*.py; do $(PY) $$b || exit 1; done

clean:
	rm -rf build
