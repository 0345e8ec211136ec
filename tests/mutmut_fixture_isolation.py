"""pytest plugin for `make mutate` only: loaded by [tool.mutmut] in pyproject.toml, inert elsewhere.

mutmut runs the selected tests once ("stats") to record which test calls
which function, and later runs each mutant against only those tests.  A
module- or session-scoped fixture (a plant, a set of modes, the
finite-element reference) is computed in the first test that uses it and
reused by the others, so without this plugin only that first test is
recorded as calling the plant's functions and every later test of the
fixture is left out of the mutants' runs: tests/test_plant_outputs.py's
finite-element comparison, for one, would never run against a mutant of
`_output_rows`.  During the stats run only, this tears every fixture down
after each test (as if it were the last test of the session), so each
test computes its fixtures again and is recorded with what they call.
The mutants' own runs keep the usual fixture caching.
"""

import os

import pytest
from _pytest.runner import runtestprotocol


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_protocol(item, nextitem):
    if os.environ.get("MUTANT_UNDER_TEST") != "stats":
        return None
    item.ihook.pytest_runtest_logstart(nodeid=item.nodeid, location=item.location)
    runtestprotocol(item, nextitem=None, log=True)
    item.ihook.pytest_runtest_logfinish(nodeid=item.nodeid, location=item.location)
    return True
