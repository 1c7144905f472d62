"""Shared fixtures: small, fast env settings."""

from __future__ import annotations

import pytest

SMALL = {"sensor": {"width": 32, "height": 32}}


@pytest.fixture
def small_env_kwargs() -> dict:
    """Env keywords for tiny renders."""
    return {"split": "val_unseen", "sensor": {"width": 32, "height": 32}}
