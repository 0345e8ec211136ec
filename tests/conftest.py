"""Shared test configuration.

HYPOTHESIS_PROFILE=thorough runs the property-based tests with fresh random
examples, ten times as many (see the SCALE of each test module); the default
is derandomized, so CI is reproducible.
"""

import os

from hypothesis import settings

settings.register_profile("default", derandomize=True)
settings.register_profile("thorough", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))
