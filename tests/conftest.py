"""Test-wide settings: headless rendering, non-interactive plots, the shared/ folder."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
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

SHARED = Path(__file__).resolve().parents[1].parent / "shared"


@pytest.fixture(scope="session")
def shared_dir() -> Path:
    """The shared/ folder beside the repository (the LTL corpus lives there)."""
    if not SHARED.is_dir():
        pytest.fail(f"shared/ folder not found at {SHARED}; CI places it beside the clone")
    return SHARED
