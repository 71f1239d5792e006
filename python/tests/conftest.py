"""Shared fixtures: the repository's shipped policies and scenario files."""

import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]

# Learned planners (`ppo-nomap`, ...) load the shipped policies from here.
os.environ.setdefault("TRINAV_POLICIES", str(REPO / "policies"))


@pytest.fixture
def repo() -> Path:
    return REPO


def is_first_obs(o) -> bool:
    """A no-map observation that starts an episode: l, Psi and the ranges at t equal
    their values at t - 1 (the observer's reset copies them)."""
    return bool(o[0] == o[2] and o[1] == o[3] and (o[4:7] == o[7:10]).all())
