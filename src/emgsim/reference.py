"""The paper's published values and the literature reference data, read from the package's reference data.

Cicenas & Daunoraviciene 2026 (CC BY 4.0): ``table3.csv``, ``table4.csv`` (``#`` lines are comments) and
``literature_tables.yaml`` (Tables 1-2). Paper condition ids (the ``condition`` column of ``table4.csv``) are
the canonical keys: ``healthy``, ``weakness_20/40/60``, ``coactivation_1/2/3``, ``mild/moderate/severe``
(spasticity), ``tremor_20/40/60``.

The files are package data (``src/emgsim/data/reference/``, found by :func:`emgsim.resources.reference_path`).
Owns: loading reference files, with checks that name the file and field. Imports only ``emgsim.errors`` and
``emgsim.resources``: every stage (study, report) may read published values from here.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import pandas as pd

from emgsim.errors import EmgsimError
from emgsim.resources import reference_path
from emgsim.yamlio import read_yaml

#: Families of the paper, in its order, and the conditions of each (Table 4).
FAMILY_CONDITIONS: dict[str, tuple[str, ...]] = {
    "weakness": ("weakness_20", "weakness_40", "weakness_60"),
    "coactivation": ("coactivation_1", "coactivation_2", "coactivation_3"),
    "spasticity": ("mild", "moderate", "severe"),
    "tremor": ("tremor_20", "tremor_40", "tremor_60"),
}
TABLE3_COLUMNS: tuple[str, ...] = ("condition", "peak_flexion_deg", "time_to_peak_s")
TABLE4_COLUMNS: tuple[str, ...] = (
    "family",
    "condition",
    "mqi",
    "kinematic_score",
    "moment_score",
    "stability_score",
    "peak_elbow_moment_nm",
    "oscillation_index",
)


class ReferenceDataError(EmgsimError):
    """A reference data file is missing a column or holds an invalid value (message names file and field)."""


# ----------------------------------------------------------------------------------------------------------
# reference data


def read_reference_csv(path: Path, *, columns: Sequence[str]) -> pd.DataFrame:
    """Read a reference csv, skipping ``#`` comment lines, and check its columns.

    Args:
        path: the csv file.
        columns: required columns (in this order; extra columns are an error).

    Returns:
        The table; every column except ``family``/``condition`` as float64.
    """
    path = Path(path)
    if not path.is_file():
        raise ReferenceDataError(f"{path}: reference table not found")
    table = pd.read_csv(path, comment="#", dtype=str, keep_default_na=False)
    if tuple(table.columns) != tuple(columns):
        raise ReferenceDataError(f"{path}: columns {list(table.columns)}; expected {list(columns)}")
    for c in columns:
        if c in ("family", "condition"):
            continue
        try:
            table[c] = table[c].astype("float64")
        except ValueError as exc:
            raise ReferenceDataError(f"{path}: column {c!r} must be numeric ({exc})") from exc
        if not np.isfinite(table[c]).all():
            raise ReferenceDataError(f"{path}: column {c!r} has a non-finite value")
    return table


def load_table3(path: Path | None = None) -> pd.DataFrame:
    """The paper's Table 3 (peak elbow flexion and time to peak under weakness)."""
    return read_reference_csv(path or reference_path("table3.csv"), columns=TABLE3_COLUMNS)


def load_table4(path: Path | None = None) -> pd.DataFrame:
    """The paper's Table 4 (MQI components per family and condition)."""
    return read_reference_csv(path or reference_path("table4.csv"), columns=TABLE4_COLUMNS)


def load_literature_tables(path: Path | None = None) -> dict:
    """The paper's Tables 1-2 (literature summaries) with their references, from the YAML file."""
    path = Path(path or reference_path("literature_tables.yaml"))
    if not path.is_file():
        raise ReferenceDataError(f"{path}: literature tables not found")
    data = read_yaml(path, what="literature tables", error=ReferenceDataError)
    if not isinstance(data, dict) or "tables" not in data or "references" not in data:
        raise ReferenceDataError(f"{path}: expected top-level keys 'tables' and 'references'")
    for key, table in data["tables"].items():
        for field in ("number", "caption", "columns", "rows"):
            if field not in table:
                raise ReferenceDataError(f"{path}: tables.{key} lacks {field!r}")
        for i, row in enumerate(table["rows"]):
            if len(row) != len(table["columns"]):
                raise ReferenceDataError(
                    f"{path}: tables.{key}.rows[{i}] has {len(row)} cells; expected {len(table['columns'])}"
                )
    return data


def literature_table_frames(data: Mapping) -> dict[str, pd.DataFrame]:
    """Tables 1-2 as DataFrames (key ``table1``, ``table2``), from :func:`load_literature_tables`."""
    return {
        key: pd.DataFrame(table["rows"], columns=table["columns"]) for key, table in data["tables"].items()
    }
