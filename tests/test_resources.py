"""Package data (emgsim.resources): the schemas and the reference data are found inside the package."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

import emgsim
from emgsim import resources

PACKAGE = Path(emgsim.__file__).resolve().parent


def test_schemas_are_package_files() -> None:
    expected = ["claims", "config", "model", "participants", "scenarios", "twin"]
    assert resources.schema_names() == expected
    for name in resources.schema_names():
        path = resources.schema_path(name)
        assert path.is_file() and path.resolve().is_relative_to(PACKAGE / "schemas")
        assert isinstance(yaml.safe_load(path.read_text(encoding="utf-8")), dict)


def test_reference_data_are_package_files() -> None:
    names = resources.reference_names()
    assert {"README.md", "arm26.osim", "table3.csv", "table4.csv", "literature_tables.yaml"} <= set(names)
    for name in names:
        path = resources.reference_path(name)
        assert path.is_file() and path.resolve().is_relative_to(PACKAGE / "data" / "reference")


@pytest.mark.parametrize("name", ["nope.csv", "../schemas/config.schema.yaml", ""])
def test_unknown_reference_file_names_the_bundled_ones(name: str) -> None:
    with pytest.raises(FileNotFoundError, match="table4.csv"):
        resources.reference_path(name)


def test_unknown_schema_names_the_bundled_ones() -> None:
    with pytest.raises(FileNotFoundError, match="participants.schema.yaml"):
        resources.schema_path("participant")
