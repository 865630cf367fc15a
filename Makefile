# Two commands on a fresh machine:  make course   and   make test   (see README).
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
# MathJax for the website, from the npm registry at a pinned version and checksum (no CDN at view time)
MATHJAX_VERSION := 3.2.2
MATHJAX_SHA256  := 1b9c0a1c44df864e915690558e72adb9cc5203360daefd385084ced3b6c64c09
MATHJAX := $(VENV)/share/mathjax-$(MATHJAX_VERSION)/es5/tex-chtml.js
# axe-core (accessibility rules for the browser test), from npm at a pinned version and checksum
AXE_VERSION := 4.14.1
AXE_SHA256  := e6b0ce02b84d892e2e33e403485e7f3d6c29e2be6df65daf44d89ba564139745
AXE := $(VENV)/share/axe-core-$(AXE_VERSION)/axe.min.js
NBVAL  := --nbval-lax --nbval-current-env --nbval-sanitize-with tests/nbval_sanitize.cfg
# pytest-xdist workers for make test (auto: one per core); e.g. make test TEST_WORKERS=3
TEST_WORKERS ?= auto

.PHONY: env course test browser-test lab refresh bench student grade clean

env: $(STAMP) $(MATHJAX) $(AXE)

$(STAMP): environment.txt pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r environment.txt
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e .
	touch $@

$(MATHJAX): | $(STAMP)
	rm -rf $(VENV)/share/mathjax-tmp && mkdir -p $(VENV)/share/mathjax-tmp
	cd $(VENV)/share/mathjax-tmp && npm pack --silent mathjax@$(MATHJAX_VERSION) >/dev/null
	echo "$(MATHJAX_SHA256)  $(VENV)/share/mathjax-tmp/mathjax-$(MATHJAX_VERSION).tgz" | sha256sum -c --quiet
	tar -xzf $(VENV)/share/mathjax-tmp/mathjax-$(MATHJAX_VERSION).tgz -C $(VENV)/share/mathjax-tmp
	rm -rf $(VENV)/share/mathjax-$(MATHJAX_VERSION) && mv $(VENV)/share/mathjax-tmp/package $(VENV)/share/mathjax-$(MATHJAX_VERSION)
	rm -rf $(VENV)/share/mathjax-tmp

$(AXE): | $(STAMP)
	rm -rf $(VENV)/share/axe-tmp && mkdir -p $(VENV)/share/axe-tmp
	cd $(VENV)/share/axe-tmp && npm pack --silent axe-core@$(AXE_VERSION) >/dev/null
	echo "$(AXE_SHA256)  $(VENV)/share/axe-tmp/axe-core-$(AXE_VERSION).tgz" | sha256sum -c --quiet
	tar -xzf $(VENV)/share/axe-tmp/axe-core-$(AXE_VERSION).tgz -C $(VENV)/share/axe-tmp
	rm -rf $(VENV)/share/axe-core-$(AXE_VERSION) && mv $(VENV)/share/axe-tmp/package $(VENV)/share/axe-core-$(AXE_VERSION)
	rm -rf $(VENV)/share/axe-tmp

## Build the course: execute every lesson into build/notebooks (one kernel per core), render the site into
## build/html (Sphinx, offline MathJax), write figures/.
course: $(STAMP) $(MATHJAX)
	$(PY) -m gradelib.course build

## Run every test: unit and property tests, nbval over the lessons (FAST mode), benchmark smoke runs, the site
## in a browser; test files in parallel on every core (pytest-xdist), slowest first (tests/conftest.py).
test: $(STAMP) $(MATHJAX) $(AXE)
	GRADELIB_FAST=1 GRADELIB_FIGURE_DIR=build/test-figures $(PY) -m pytest tests notebooks $(NBVAL) -q -n $(TEST_WORKERS) --dist loadgroup --no-loadscope-reorder \
		--durations=15 --junitxml=build/test-report.xml

## The real-browser test alone (JupyterLab + headless Chromium; installs Debian's chromium as root if missing).
browser-test: $(STAMP) $(MATHJAX) $(AXE)
	GRADELIB_FAST=1 $(PY) -m pytest tests/test_browser.py -q

## Open the lessons in JupyterLab, in the course environment.
lab: $(STAMP)
	$(VENV)/bin/jupyter lab notebooks

## Maintainers: re-execute the committed notebooks in place to refresh their stored outputs.
refresh: $(STAMP)
	$(PY) -m gradelib.course refresh

## Student copies with nbgrader (generate_assignment on every lesson, or LESSONS="02 04"): build/nbgrader/release/, copied to build/student/;
## then what students install: build/student-bundle/ (the copies, a gradelib wheel without course tooling, with the data).
student: $(STAMP)
	$(PY) -m gradelib.course.assignments release $(LESSONS)
	$(PY) -m gradelib.course.bundle

## Autograde SUBMISSIONS/<student>/<lesson>.ipynb (or an LMS download) with nbgrader, one submission per core:
## gradebook, export, feedback, per-exercise CSV (and SUBMISSIONS/grades.problems.csv for files not graded).
grade: $(STAMP)
	@test -n "$(SUBMISSIONS)" || (echo "usage: make grade SUBMISSIONS=folder [WORKERS=2]" && exit 2)
	$(PY) -m gradelib.course.assignments grade $(SUBMISSIONS) $(if $(WORKERS),--workers $(WORKERS))

## Full benchmarks (minutes); results go to benchmarks/results/.
bench: $(STAMP)
	for b in benchmarks/*.py; do $(PY) $$b || exit 1; done

clean:
	rm -rf build
