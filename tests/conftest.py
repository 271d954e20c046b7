"""Shared test settings: a headless plotting backend and a fixed hypothesis profile."""

import os

import matplotlib
from hypothesis import settings

os.environ.setdefault("PYTHONHASHSEED", "0")
matplotlib.use("Agg")
settings.register_profile("sbl", deadline=None, derandomize=True, max_examples=60)
settings.load_profile("sbl")
