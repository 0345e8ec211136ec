# Two commands do all the set-up: `make demo` runs the main job (the ATS-D
# microthruster scenario, figures in out/ats_d_thruster), `make test`
# runs the tests.  Each creates (or reuses) the virtual environment .venv.
#
# `make test` runs the whole suite, then the pythonfmu FMU tests again under
# PYTHONMALLOC=debug (`make test-fmu-debug`): the FMUs run Python inside a C
# binary whose reference counting the slaves compensate, and the debug
# allocator turns a use of freed memory into a deterministic crash (exit
# status 139) instead of silent corruption.
PYTHON ?= python3.11
VENV := .venv
STAMP := $(VENV)/.installed
FMU_TESTS := tests/test_fmu.py $(sort $(wildcard tests/test_fmu_*.py))

.PHONY: demo test test-fast test-fmu-debug bench clean

$(STAMP): pyproject.toml
	@test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --upgrade pip
	$(VENV)/bin/python -m pip install --quiet -e '.[test]'
	@touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/python scenarios/ats_d_thruster.py --out out/ats_d_thruster

test: $(STAMP)
	$(VENV)/bin/python -m pytest
	$(MAKE) --no-print-directory test-fmu-debug

test-fmu-debug: $(STAMP)
	PYTHONMALLOC=debug $(VENV)/bin/python -m pytest $(FMU_TESTS)

test-fast: $(STAMP)
	$(VENV)/bin/python -m pytest -m "not slow"

bench: $(STAMP)
	$(VENV)/bin/python benchmarks/modes.py
	$(VENV)/bin/python benchmarks/frequency_response.py
	$(VENV)/bin/python benchmarks/closed_loop.py
	$(VENV)/bin/python benchmarks/cosim.py
	$(VENV)/bin/python benchmarks/native_fmu.py

clean:
	rm -rf $(VENV) build *.egg-info
