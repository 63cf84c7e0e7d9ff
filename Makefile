# SPDX-License-Identifier: MIT
# Single entry point. Every target sets up .venv itself when it is missing or stale.
#   make venv       set-up only (.venv with Python >= 3.12, the project and its extras)
#   make report     the main job: the verification report into report/ (quick profile)
#   make test       the default test suite (serial on TEST_JOBS workers, then the MPI-marked
#                   tests on 2 ranks)
#   make test-slow  the slow tests too
#   make stability  the whole stability suite (tests/stability, slow cases too) and its
#                   table case x method (report/stability.md)
#   make benchmark  default DCB and MMB, CDBBM and FE: process time, ratio to the yardstick,
#                   split (prints figures; BENCH=--fine adds the MMB at dx = 0.125, long;
#                   BENCH="--np 2" runs every case on two ranks)
#   make benchmark-mmb  the MMB of issue #4 against beam theory, CDBBM and FE (~6 min CPU; prints figures)
#   make docs       the documentation site (demos executed, API pages, the report if
#                   made) into docs/_build/html/
#   make lint       ruff + mypy
SHELL := /bin/bash
VENV ?= .venv
PY := $(VENV)/bin/python
EXTRAS ?= wheel,viz,mesh,test,dev
NP ?= 2
REPORT_DIR ?= report
PYTEST_ARGS ?=
# make test's serial part runs on this many pytest-xdist workers (one test file per worker
# at a time, so a module's fixtures are built once); TEST_JOBS=0 runs it in one process
TEST_JOBS ?= auto
STAMP := $(VENV)/.installed-$(shell echo "$(EXTRAS)" | tr ',' '-')

.PHONY: venv report test test-slow stability benchmark benchmark-mmb docs lint clean
venv: $(STAMP)

$(STAMP): pyproject.toml tools/find_python.sh
	@set -e; \
	if [ ! -x "$(PY)" ]; then \
	  base="$$(tools/find_python.sh)"; \
	  echo "creating $(VENV) with $$base ($$($$base --version))"; \
	  "$$base" -m venv "$(VENV)"; \
	fi; \
	"$(PY)" -m pip install --quiet --upgrade pip; \
	"$(PY)" -m pip install --quiet -e ".[$(EXTRAS)]"; \
	"$(VENV)/bin/cdbbm" --version; \
	touch "$@"

report: venv
	$(VENV)/bin/cdbbm verify --quick --out $(REPORT_DIR)

test: venv
	$(PY) -m pytest -m "not slow" -n $(TEST_JOBS) --dist loadfile $(PYTEST_ARGS)
	$(VENV)/bin/mpiexec -n $(NP) $(PY) -m pytest -m "mpi and not slow" -p no:cacheprovider -q $(PYTEST_ARGS)

test-slow: venv
	$(PY) -m pytest -m slow -n $(TEST_JOBS) --dist loadfile $(PYTEST_ARGS)
	$(VENV)/bin/mpiexec -n $(NP) $(PY) -m pytest -m "mpi and slow" -p no:cacheprovider -q $(PYTEST_ARGS)

STABILITY_RECORDS ?= $(REPORT_DIR)/stability.jsonl
stability: venv
	@mkdir -p $(REPORT_DIR); rm -f $(STABILITY_RECORDS); \
	STABILITY_REPORT=$(abspath $(STABILITY_RECORDS)) $(PY) -m pytest tests/stability -m stability \
	  -q -p no:cacheprovider $(PYTEST_ARGS); status=$$?; \
	$(PY) tests/stability/table.py $(STABILITY_RECORDS) $(REPORT_DIR)/stability.md; exit $$status

benchmark: venv
	$(PY) benchmarks/suite.py $(BENCH)

benchmark-mmb: venv
	$(PY) benchmarks/mmb.py --method both --out out/benchmark-mmb

DOCS_EXTRAS := $(EXTRAS),docs
docs:
	@$(MAKE) --no-print-directory venv EXTRAS=$(DOCS_EXTRAS)
	unset MPLBACKEND; REPORT_DIR=$(abspath $(REPORT_DIR)) PYVISTA_OFF_SCREEN=true \
	  $(PY) -m sphinx -W --keep-going -b html docs docs/_build/html
	@echo "docs: open $(abspath docs/_build/html/index.html) in a browser"

lint: venv
	$(VENV)/bin/ruff check cdbbm_fx reference_fem verification demos tests
	$(VENV)/bin/mypy cdbbm_fx reference_fem verification

clean:
	rm -rf $(VENV) $(REPORT_DIR) .pytest_cache
