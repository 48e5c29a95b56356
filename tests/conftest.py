"""Shared fixtures: repository paths and the committed synthetic cohort."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def study_config() -> dict:
    return yaml.safe_load((REPO / "config" / "config.yaml").read_text())


@pytest.fixture(scope="session")
def synth_config() -> dict:
    return yaml.safe_load((REPO / "config" / "synth.yaml").read_text())
