"""Which cases of the long per-option lists `make test` runs, and which only CI (`make test-slow`).

`make test` keeps under about ten minutes on two cores by running a
representative few of each list of hostile options (each case is a
subprocess of a second or more); the others carry the `slow` marker,
which CI runs after `make test`, so every case still runs on every change.
"""

import pytest


def slow_except(cases, fast_ids):
    """`cases` (pytest params) with every case whose id is not in `fast_ids` marked slow.

    Raises
    ------
    ValueError
        If a name in `fast_ids` is no case's id (a renamed case would
        otherwise leave the list with no fast case, silently).
    """
    fast_ids = set(fast_ids)
    unknown = fast_ids - {case.id for case in cases}
    if unknown:
        raise ValueError(f"fast_ids name no case: {sorted(unknown)}")
    return [case if case.id in fast_ids else pytest.param(*case.values, id=case.id,
                                                          marks=(*case.marks, pytest.mark.slow))
            for case in cases]


def first_of_each(cases, key):
    """The ids of the first case of each group, grouped by `key(case)`."""
    seen = {}
    for case in cases:
        seen.setdefault(key(case), case.id)
    return set(seen.values())
