"""Read and write OpenSim ``.sto`` storage files (version 1, tab-separated, ``endheader``).

The writer is deterministic (fixed ``%.17g`` number format, ``\\n`` line ends), so the same table gives
byte-identical files. The first column must be ``time`` (a ``time_s`` column is written as ``time``).

The reader accepts what OpenSim and its predecessors write: ``version=1`` storage headers (``nRows``,
``nColumns``, ``inDegrees``, OpenSim 4 ``DataType`` / ``OpenSimVersion``), old-style headers whose first line
is the name, SIMM ``.mot`` headers (``name``, ``datarows``, ``datacolumns``, ``range``), tab- or
space-separated labels padded with blanks, trailing tabs, and ``\\r\\n`` line ends.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from emgsim.biomech.columns import Columns
from emgsim.errors import EmgsimError

if TYPE_CHECKING:
    import pandas as pd  # read_sto's frame: imported by Columns.to_frame, only when a frame is made

log = logging.getLogger("emgsim")

# SIMM motion-file header lines of the form ``keyword value``.
_SIMM_KEYS = ("name", "datarows", "datacolumns", "range", "otherdata")
# Header counts checked against the data: header key -> what it counts.
_COUNT_KEYS = {"nRows": "rows", "datarows": "rows", "nColumns": "columns", "datacolumns": "columns"}


class StoFormatError(EmgsimError):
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
    # one %-format per row (the same text as f"{v:.17g}" per value, twice as fast: tests/test_sto.py)
    row_format = "\t".join(["%.17g"] * values.shape[1])
    lines += [row_format % tuple(row) for row in values.tolist()]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("\n".join(lines) + "\n", encoding="utf-8", newline="\n")
    return path


def _fields(line: str) -> list[str]:
    """Split a label or data line: on tabs when it has one, else on runs of whitespace.

    Every field is stripped, and empty trailing fields (from trailing tabs) are dropped.
    """
    parts = [p.strip() for p in line.split("\t")] if "\t" in line else line.split()
    while parts and not parts[-1]:
        parts.pop()
    return parts


def _parse_header(lines: list[str]) -> tuple[str, dict[str, str]]:
    """Name and entries of the header lines (those before ``endheader``).

    ``key=value`` lines (``version``, ``nRows``, ``nColumns``, ``inDegrees``, ``DataType``,
    ``OpenSimVersion``, ...) and the SIMM lines ``name X``, ``datarows N``, ``datacolumns N``, ``range a b``,
    ``otherdata N`` become entries; blank lines, ``#`` comments and other text are skipped. The name is the
    first line when it is not an entry (old-style storage files), else the SIMM ``name``, else ``""``.
    """
    name: str | None = None
    meta: dict[str, str] = {}
    for i, raw in enumerate(lines):
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        if "=" in line:
            key, value = line.split("=", 1)
            meta[key.strip()] = value.strip()
            continue
        words = line.split(None, 1)
        if words[0] in _SIMM_KEYS and (i > 0 or words[0] == "name"):
            meta[words[0]] = words[1].strip() if len(words) > 1 else ""
        elif i == 0:
            name = line
    if name is None:
        name = meta.get("name", "")
    return name, meta


def _header_warnings(path: Path, meta: dict[str, str], n_rows: int, n_cols: int) -> list[str]:
    """Disagreements between the header's row/column counts (or ``inDegrees``) and the data read."""
    warnings = []
    actual = {"rows": n_rows, "columns": n_cols}
    for key, what in _COUNT_KEYS.items():
        if key not in meta:
            continue
        try:
            declared = int(meta[key])
        except ValueError:
            warnings.append(f"{path}: header {key}={meta[key]!r} is not an integer (ignored)")
            continue
        if declared != actual[what]:
            n = actual[what]
            read = f"{n} {what} were" if n != 1 else f"1 {what[:-1]} was"
            warnings.append(f"{path}: header says {key}={declared} but {read} read")
    in_deg = meta.get("inDegrees")
    if in_deg is not None and in_deg.lower() not in ("yes", "no"):
        warnings.append(f"{path}: header inDegrees={in_deg!r} is neither 'yes' nor 'no' (ignored)")
    return warnings


def read_sto(path: Path | str) -> pd.DataFrame:
    """Read an OpenSim ``.sto`` (or ``.mot``) file of scalar columns: :func:`read_sto_columns` as a
    ``pandas.DataFrame`` (the same columns, values and ``attrs``).

    Args:
        path: the file.

    Returns:
        Table with the file's columns in file order (OpenSim writes ``time`` first); ``attrs`` as
        :func:`read_sto_columns` describes them.

    Raises:
        StoFormatError: see :func:`read_sto_columns`.
    """
    return read_sto_columns(path).to_frame()


def read_sto_columns(path: Path | str) -> Columns:
    """Read an OpenSim ``.sto`` (or ``.mot``) file of scalar columns, without pandas.

    Labels and values are split on tabs when their line has one, else on runs of whitespace; they are
    stripped, and trailing tabs are ignored. A header row or column count (``nRows``/``nColumns``, SIMM
    ``datarows``/``datacolumns``) that disagrees with the data does not fail: the data are kept as read, and
    the disagreement is logged (logger ``emgsim``) and listed in ``attrs["header_warnings"]``.

    Args:
        path: the file.

    Returns:
        The file's columns in file order (OpenSim writes ``time`` first). ``attrs`` holds ``name``
        (the storage name, ``""`` when the header has none), ``in_degrees`` (``None`` when the header does not
        say), ``header`` (the header entries, ``{key: value}`` strings) and ``header_warnings`` (list of
        messages, empty when the header agrees with the data).

    Raises:
        StoFormatError: (message names the file and, where it applies, the line) not UTF-8 text, no
            ``endheader`` line, no column labels, an empty or duplicate label, a non-scalar ``DataType``
            (e.g. OpenSim 4 ``Quaternion`` tables), a row with the wrong number of values, a non-numeric
            value, or no data rows.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise StoFormatError(f"{path}: not UTF-8 text ({exc})") from exc
    lines = text.split("\n")  # read_text already turned \r\n and \r into \n; line k is lines[k - 1]
    try:
        end = next(i for i, line in enumerate(lines) if line.strip().lower() == "endheader")
    except StopIteration as exc:
        raise StoFormatError(f"{path}: no 'endheader' line") from exc
    name, meta = _parse_header(lines[:end])
    data_type = meta.get("DataType")
    if data_type is not None and data_type.lower() != "double":
        raise StoFormatError(
            f"{path}: DataType={data_type} is not supported (only scalar columns, DataType=double)"
        )
    label_at = next((i for i in range(end + 1, len(lines)) if lines[i].strip()), None)
    if label_at is None:
        raise StoFormatError(f"{path}: no column-label line after 'endheader' (line {end + 1})")
    columns = _fields(lines[label_at])
    for j, label in enumerate(columns):
        if not label:
            raise StoFormatError(f"{path}: line {label_at + 1}: column {j + 1} has an empty label")
    duplicates = sorted({c for c in columns if columns.count(c) > 1})
    if duplicates:
        raise StoFormatError(f"{path}: line {label_at + 1}: duplicate column labels {duplicates}")
    rows = []
    for k in range(label_at + 1, len(lines)):
        if not lines[k].strip():
            continue
        parts = _fields(lines[k])
        if len(parts) != len(columns):
            raise StoFormatError(
                f"{path}: line {k + 1} has {len(parts)} values, expected {len(columns)} (one per label)"
            )
        try:
            rows.append([float(v) for v in parts])
        except ValueError:
            j = next(j for j, v in enumerate(parts) if not _is_number(v))
            raise StoFormatError(
                f"{path}: line {k + 1}: non-numeric value {parts[j]!r} in column {columns[j]!r}"
            ) from None
    if not rows:
        raise StoFormatError(f"{path}: no data rows after the column labels (line {label_at + 1})")
    warnings = _header_warnings(path, meta, len(rows), len(columns))
    for message in warnings:
        log.warning("%s", message)
    in_deg = meta.get("inDegrees", "").lower()
    attrs = {
        "name": name,
        "in_degrees": {"yes": True, "no": False}.get(in_deg),
        "header": meta,
        "header_warnings": warnings,
    }
    return Columns(tuple(columns), np.array(rows, dtype=float), attrs)


def _is_number(value: str) -> bool:
    try:
        float(value)
    except ValueError:
        return False
    return True
