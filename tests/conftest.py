"""Shared test settings: a headless plotting backend and a fixed hypothesis profile.

Hash-seed independence is tested in subprocesses (``tests/learner/test_learner_properties.py``):
setting ``PYTHONHASHSEED`` here would do nothing to the interpreter already running.
"""

import matplotlib
from hypothesis import settings

matplotlib.use("Agg")
settings.register_profile("sbl", deadline=None, derandomize=True, max_examples=60)
settings.load_profile("sbl")
