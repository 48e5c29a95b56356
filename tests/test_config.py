"""emgsim.config fills the schema's defaults exactly as Snakemake's own ``snakemake.utils.validate`` does.

The Snakefile takes the filled config from :func:`emgsim.config.check_config_files` (``config.update``)
instead of calling ``snakemake.utils.validate`` after it: every result file records the hash of the filled
config, so the two fills must agree on every config a user can write. Snakemake's is the reference here.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path
from typing import Any

import pytest
import yaml
from snakemake.utils import validate as snakemake_validate

from emgsim.config import check_config_files, validate_config
from emgsim.resources import schema_path

CONFIG = Path(__file__).resolve().parents[1] / "config" / "config.yaml"


def _shipped() -> dict[str, Any]:
    return yaml.safe_load(CONFIG.read_text())


def _minimal() -> dict[str, Any]:
    """Only the schema's required keys: every other value comes from a default."""
    shipped = _shipped()
    return {key: shipped[key] for key in ("participants", "scenarios", "model", "raw_root")}


def _partial_blocks() -> dict[str, Any]:
    """Blocks given with some of their keys (nested defaults inside a given block), one emptied."""
    config = _minimal()
    config["screening"] = {"motion": {}}
    config["excitation_mapping"] = {"mode": "paper"}
    config["preprocess"] = {"resample_dt_s": 1e-3}
    config["io"] = {}
    return config


@pytest.mark.parametrize("make", [_shipped, _minimal, _partial_blocks], ids=["shipped", "minimal", "partial"])
def test_defaults_are_filled_as_snakemake_fills_them(make) -> None:
    ours = validate_config(make())
    theirs = make()
    snakemake_validate(theirs, str(schema_path("config")), set_default=True)
    # equal, and in the same key order: Snakemake's params trigger compares the params' text
    assert json.dumps(ours) == json.dumps(theirs)
    if make is not _shipped:
        assert ours != make()  # these configs did need filling


def test_check_config_files_returns_the_filled_config() -> None:
    minimal = _minimal()
    filled = check_config_files([CONFIG], copy.deepcopy(minimal))
    assert filled == validate_config(minimal)
    assert filled is not None and filled["figure_formats"] == ["png", "pdf"]  # a default
    assert check_config_files([CONFIG]) is None  # the files' syntax only
