"""Checks of scalar parameters, with messages that name the quantity, its value and the accepted range."""

__all__ = ["positive_number", "count_at_least"]

import math
import numbers


def positive_number(name, value, allow_zero=False, unit=""):
    """`value` as a float if it is a finite real number > 0 (>= 0 with `allow_zero`).

    Raises
    ------
    ValueError
        Naming `name`, the value and the accepted range.
    """
    unit = f" {unit}" if unit else ""
    accepted = "[0, inf)" if allow_zero else "(0, inf)"
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(f"{name} must be a real number in {accepted}{unit}, got {value!r}")
    try:
        value = float(value)
    except OverflowError:                   # an int beyond floating point, e.g. 10**400 from TOML
        digits = len(str(abs(int(value))))
        raise ValueError(f"{name} = an integer of {digits} digits{unit} is out of range: accepted range is "
                         f"{accepted}{unit}, finite") from None
    if not math.isfinite(value) or value < 0 or (value == 0 and not allow_zero):
        raise ValueError(f"{name} = {value!r}{unit} is out of range: accepted range is {accepted}{unit}, finite")
    return value


def count_at_least(name, value, minimum=1, what="", maximum=None):
    """`value` as an int if it is an integer >= `minimum` (and <= `maximum`; bools are refused).

    Raises
    ------
    ValueError
        Naming `name`, the value and the accepted range.
    """
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < minimum \
            or (maximum is not None and value > maximum):
        detail = f" ({what})" if what else ""
        accepted = f">= {minimum}" if maximum is None else f"in [{minimum}, {maximum}]"
        raise ValueError(f"{name} must be an integer {accepted}{detail}, got {value!r}")
    return int(value)
