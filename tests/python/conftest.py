"""Shared test fixtures: where the reference data of the paper's published work lives."""

from __future__ import annotations

from pathlib import Path

import pytest

REPO_ROOT = Path(__file__).resolve().parents[2]
SHARED = REPO_ROOT.parent / "shared"
REFERENCE = SHARED / "reference"


@pytest.fixture
def reference_dir() -> Path:
    """../shared/reference beside the repository; tests that need it skip when it is absent."""
    if not REFERENCE.is_dir():
        pytest.skip(
            f"reference data not found at {REFERENCE} (only developers and CI have ../shared)"
        )
    return REFERENCE
