"""Read and write OpenSim ``.sto`` storage files (version 1, tab-separated, ``endheader``).

The writer is deterministic (fixed ``%.17g`` number format, ``\\n`` line ends), so the same table gives
byte-identical files. The first column must be ``time`` (a ``time_s`` column is written as ``time``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd


class StoFormatError(ValueError):
    """A ``.sto`` file or table does not have the expected structure (message names the file)."""


def write_sto(path: Path | str, df: pd.DataFrame, *, name: str, in_degrees: bool) -> Path:
    """Write a table as an OpenSim ``.sto`` file.

    Args:
        path: output file.
        df: table whose first column is ``time`` or ``time_s`` (s, strictly increasing); all columns numeric.
        name: the storage name written on the first line.
        in_degrees: value of the ``inDegrees`` header (whether angles are in degrees).

    Returns:
        The path written.

    Raises:
        StoFormatError: no time column first, non-numeric or non-finite values, or non-increasing time.
    """
    path = Path(path)
    if df.shape[1] == 0 or df.columns[0] not in ("time", "time_s"):
        raise StoFormatError(f"{path}: first column must be 'time' or 'time_s', got {list(df.columns[:1])}")
    if "\n" in name or "\t" in name:
        raise StoFormatError(f"{path}: name must be one line without tabs, got {name!r}")
    values = df.to_numpy(dtype=float)
    if not np.all(np.isfinite(values)):
        raise StoFormatError(f"{path}: table contains non-finite values")
    if values.shape[0] > 1 and not np.all(np.diff(values[:, 0]) > 0):
        raise StoFormatError(f"{path}: time must be strictly increasing")
    columns = ["time", *[str(c) for c in df.columns[1:]]]
    lines = [
        name,
        "version=1",
        f"nRows={values.shape[0]}",
        f"nColumns={values.shape[1]}",
        f"inDegrees={'yes' if in_degrees else 'no'}",
        "endheader",
        "\t".join(columns),
    ]
    lines += ["\t".join(f"{v:.17g}" for v in row) for row in values]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8", newline="\n")
    return path


def read_sto(path: Path | str) -> pd.DataFrame:
    """Read an OpenSim ``.sto`` (or ``.mot``) file.

    Args:
        path: the file.

    Returns:
        Table with the file's columns (first column ``time``); ``attrs`` holds ``name`` and ``in_degrees``
        (``None`` when the header does not say).

    Raises:
        StoFormatError: missing ``endheader``, a row with the wrong number of values, non-numeric values, or
            a row count that disagrees with ``nRows``.
    """
    path = Path(path)
    text = path.read_text(encoding="utf-8").splitlines()
    try:
        end = next(i for i, line in enumerate(text) if line.strip().lower() == "endheader")
    except StopIteration as exc:
        raise StoFormatError(f"{path}: no 'endheader' line") from exc
    header = text[:end]
    meta: dict[str, str] = {}
    for line in header[1:]:
        if "=" in line:
            key, value = line.split("=", 1)
            meta[key.strip()] = value.strip()
    if end + 1 >= len(text):
        raise StoFormatError(f"{path}: no column-label line after 'endheader'")
    columns = text[end + 1].split("\t")
    rows = []
    for k, line in enumerate(text[end + 2 :], start=end + 3):
        if not line.strip():
            continue
        parts = line.split("\t") if "\t" in line else line.split()
        if len(parts) != len(columns):
            raise StoFormatError(f"{path}: line {k} has {len(parts)} values, expected {len(columns)}")
        try:
            rows.append([float(v) for v in parts])
        except ValueError as exc:
            raise StoFormatError(f"{path}: line {k} has a non-numeric value ({exc})") from exc
    if "nRows" in meta and int(meta["nRows"]) != len(rows):
        raise StoFormatError(f"{path}: header says nRows={meta['nRows']} but {len(rows)} rows were read")
    df = pd.DataFrame(np.array(rows, dtype=float).reshape(len(rows), len(columns)), columns=columns)
    in_deg = meta.get("inDegrees")
    df.attrs["name"] = header[0] if header else ""
    df.attrs["in_degrees"] = None if in_deg is None else in_deg.lower() == "yes"
    return df
