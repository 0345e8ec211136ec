# Two commands do all the set-up: `make demo` runs the main job (the ATS-D
# microthruster scenario, figures in out/ats_d_thruster), `make test`
# runs the tests.  Each creates (or reuses) the virtual environment .venv.
#
# `make test` runs the suite but the tests marked slow (about 10 min on 2
# cores), then the pythonfmu FMU tests again under PYTHONMALLOC=debug
# (`make test-fmu-debug`): the FMUs run Python inside a C binary whose
# reference counting the slaves compensate, and the debug allocator turns a
# use of freed memory into a deterministic crash (exit status 139) instead
# of silent corruption.  `make test-slow` runs the slow ones (long
# validation runs, valgrind, most cases of the per-option hostile-input
# lists) the same two ways; CI (.ci/run) runs both.
PYTHON ?= python3.11
VENV := .venv
STAMP := $(VENV)/.installed
FMU_TESTS := tests/test_fmu.py $(sort $(wildcard tests/test_fmu_*.py))

.PHONY: demo test test-slow test-fmu-debug bench mutate clean

$(STAMP): pyproject.toml
	@test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --upgrade pip
	$(VENV)/bin/python -m pip install --quiet -e '.[test]'
	@touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/python scenarios/ats_d_thruster.py --out out/ats_d_thruster

test: $(STAMP)
	$(VENV)/bin/python -m pytest -m "not slow" --durations=25
	$(MAKE) --no-print-directory test-fmu-debug FMU_DEBUG_MARKS="not slow"

test-slow: $(STAMP)
	$(VENV)/bin/python -m pytest -m slow --durations=25
	$(MAKE) --no-print-directory test-fmu-debug FMU_DEBUG_MARKS=slow

# the valgrind run of the shim starts its own host with PYTHONMALLOC=malloc: the same run as in `make test-slow`
FMU_DEBUG_MARKS ?=
test-fmu-debug: $(STAMP)
	PYTHONMALLOC=debug $(VENV)/bin/python -m pytest $(FMU_TESTS) -m "$(FMU_DEBUG_MARKS)" \
	  --deselect tests/test_fmu_c_host.py::test_the_shim_runs_clean_under_valgrind

bench: $(STAMP)
	$(VENV)/bin/python benchmarks/modes.py
	$(VENV)/bin/python benchmarks/frequency_response.py
	$(VENV)/bin/python benchmarks/closed_loop.py
	$(VENV)/bin/python benchmarks/cosim.py
	$(VENV)/bin/python benchmarks/native_fmu.py
	$(VENV)/bin/python benchmarks/native_fmu.py --satellite examples/four_booms_3d.toml
	$(VENV)/bin/python benchmarks/general_modes.py
	$(VENV)/bin/python benchmarks/batch_modes.py
	$(VENV)/bin/python benchmarks/batch_loop.py
	$(VENV)/bin/python benchmarks/campaign.py
	$(VENV)/bin/python benchmarks/scenarios.py

# `make mutate`: mutation testing (mutmut) of the physics modules, one module
# at a time, against the fast tests of [tool.mutmut] in pyproject.toml; not
# part of `make test` or CI (it takes tens of minutes).  Prints each module's
# score and run time and every surviving mutant (`.venv/bin/mutmut show NAME`
# shows one); docs/mutation.md records what was done about each.  Starts
# afresh (rm -rf mutants).  MUTATE_MODULES="plant discretization" runs some.
MUTATE_MODULES ?= plant discretization mode_shapes modes frequency_equation general_satellite boom_stiffness general_modes general_plant
MUTATE_JOBS ?= 2

mutate: $(STAMP)
	@$(VENV)/bin/python -c "import mutmut" 2>/dev/null || $(VENV)/bin/python -m pip install --quiet -e '.[test,mutate]'
	rm -rf mutants
	@mkdir -p mutants
	@for m in $(MUTATE_MODULES); do \
	  start=$$(date +%s); \
	  OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 \
	    $(VENV)/bin/mutmut run --max-children $(MUTATE_JOBS) "statespace.$$m.*" > mutants/run-$$m.log 2>&1 \
	    || { tail -n 40 mutants/run-$$m.log; exit 1; }; \
	  echo "$$m $$(( $$(date +%s) - start ))" >> mutants/times; \
	  echo "statespace/$$m.py: $$(( $$(date +%s) - start )) s"; \
	done
	@$(VENV)/bin/mutmut results --all true > mutants/results.txt
	@echo; echo "module                 killed  survived  no-tests  other  total  score  time"
	@awk -F': ' 'NR == FNR { secs[$$1] = $$2; next } \
	  { split($$1, p, "."); gsub(/ /, "", p[1]); m = p[2]; if (!(m in secs)) next; total[m]++; \
	    if ($$2 == "killed" || $$2 == "timeout") k[m]++; else if ($$2 == "survived") s[m]++; \
	    else if ($$2 == "no tests") n[m]++; else o[m]++ } \
	  END { split("$(MUTATE_MODULES)", order, " "); \
	    for (i = 1; i in order; i++) { m = order[i]; \
	      printf "%-22s %6d %9d %9d %6d %6d %5.1f%% %4d s\n", m ".py", k[m], s[m], n[m], o[m], total[m], \
	             100 * k[m] / (total[m] ? total[m] : 1), secs[m] } }' \
	  FS=' ' mutants/times FS=': ' mutants/results.txt
	@echo; echo "surviving mutants (and any with no test, or suspicious):"
	@grep -v ': killed$$\|: timeout$$\|: not checked$$' mutants/results.txt || echo "    none"

clean:
	rm -rf $(VENV) build *.egg-info mutants
