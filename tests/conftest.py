"""Shared fixtures: the real data sets live outside the repo, in ``<repo>/../shared/data``."""

from __future__ import annotations

import os
from pathlib import Path

# before any test module imports mujoco: it binds its GL backend at import
os.environ.setdefault("MUJOCO_GL", "egl")

import pytest

REPO = Path(__file__).resolve().parents[1]
SHARED_DATA = REPO.parent / "shared" / "data"


@pytest.fixture(scope="session")
def shared_data() -> Path:
    """Path of the shared real data sets; skips the test when they are not there."""
    if not SHARED_DATA.is_dir():
        pytest.skip(f"shared data not found at {SHARED_DATA}")
    return SHARED_DATA
