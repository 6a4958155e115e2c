"""Test-wide settings: headless rendering, non-interactive plots."""

from __future__ import annotations

import os
from hypothesis import settings

# CI runs the property tests with a fixed seed, so a red run is reproducible and a green one is
# not luck; locally hypothesis explores new examples (and replays its saved failures) each run.
settings.register_profile("ci", derandomize=True, database=None, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
