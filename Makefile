# Two commands do all the set-up: `make demo` runs the main job (the ATS-D
# microthruster scenario, figures in out/ats_d_thruster), `make test`
# runs the tests.  Each creates (or reuses) the virtual environment .venv.
PYTHON ?= python3.11
VENV := .venv
STAMP := $(VENV)/.installed

.PHONY: demo test test-fast bench clean

$(STAMP): pyproject.toml
	@test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --upgrade pip
	$(VENV)/bin/python -m pip install --quiet -e '.[test]'
	@touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/python scenarios/ats_d_thruster.py --out out/ats_d_thruster

test: $(STAMP)
	$(VENV)/bin/python -m pytest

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
