"""The participants sheet (``config/participants.tsv``): one validated row per participant.

The sheet is validated against the bundled ``participants`` schema (``src/emgsim/schemas/``) plus semantic
checks (muscle names, duplicate ids, files that must exist); every problem names the file, the row and the
column. A row becomes a :class:`ParticipantSpec`. Imports only ``emgsim.errors`` and ``emgsim.resources``.
"""

from __future__ import annotations

import csv
import io as _stdio
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Any

import jsonschema
import pandas as pd
import yaml

from emgsim import MUSCLES
from emgsim.errors import ConfigError, InputError
from emgsim.resources import schema_path

#: JSON Schema of one participants-sheet row (package data ``emgsim/schemas/participants.schema.yaml``).
SCHEMA_PATH: Path = schema_path("participants")
#: Trial file formats (column ``format``).
FORMATS: tuple[str, ...] = ("csv", "tsv", "delimited", "c3d")
#: Names allowed in the ``delimiter`` column and the character each stands for.
DELIMITERS: Mapping[str, str] = {";": ";", ",": ",", "tab": "\t", "space": " "}
#: Text fields that mean "missing sample" (matched exactly, case-sensitive).
MISSING_TOKENS: tuple[str, ...] = ("", "NaN", "nan", "NAN", "-nan", "-NaN", "NA")


# ----------------------------------------------------------------------------------------------------------
# Data classes
# ----------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class ParticipantSpec:
    """One validated row of the participants sheet (see docs/DESIGN.md for the columns).

    Attributes:
        participant_id: Participant identifier, e.g. ``"P01"``.
        sex: ``"M"``, ``"F"``, ``"X"`` or ``"NA"``.
        age_years: Age in years.
        trials: Trial files as written in the sheet (relative to the repository root).
        format: One of :data:`FORMATS`.
        delimiter: Field delimiter character for ``delimited`` (e.g. ``"\\t"``), else ``None``.
        columns: All column names in file order for ``delimited``, else ``None``.
        sampling_rate_hz: Sampling rate in Hz.
        channels: Model muscle -> file channel, for the recorded muscles only.
        emg_scale_to_mv: Factor from raw EMG units to millivolts.
        angle_channel: Goniometer channel, or ``None`` when no angle was recorded.
        angle_unit: ``"deg"`` or ``"rad"``.
        angle_sign: ``1`` or ``-1``; multiplying by it makes elbow flexion positive.
        segmentation: ``"angle"`` or ``"emg"``.
    """

    participant_id: str
    sex: str
    age_years: int
    trials: tuple[str, ...]
    format: str
    delimiter: str | None
    columns: tuple[str, ...] | None
    sampling_rate_hz: float
    channels: Mapping[str, str]
    emg_scale_to_mv: float
    angle_channel: str | None
    angle_unit: str
    angle_sign: int
    segmentation: str


# ----------------------------------------------------------------------------------------------------------
# Participants sheet
# ----------------------------------------------------------------------------------------------------------
@lru_cache(maxsize=4)
def _load_schema(path: Path) -> dict[str, Any]:
    """Load and check a JSON Schema written in YAML."""
    try:
        schema = yaml.safe_load(path.read_text(encoding="utf-8"))
    except FileNotFoundError as exc:
        raise ConfigError(f"{path}: participants schema not found") from exc
    jsonschema.Draft202012Validator.check_schema(schema)
    return schema


def parse_channels(text: str) -> dict[str, str]:
    """Parse a ``channels`` cell, ``MUSCLE=channel`` pairs separated by ``;``.

    Whitespace around names is ignored. The muscle names are not checked here (see :func:`participant_spec`).

    Args:
        text: e.g. ``"BIClong=EMG1;TRIlong=EMG2"``.

    Returns:
        Muscle -> channel, in the order written.

    Raises:
        ValueError: a pair without exactly one ``=``, an empty name, a muscle or a channel given twice.

    Example:
        >>> parse_channels("BIClong=EMG1; TRIlong = EMG2")
        {'BIClong': 'EMG1', 'TRIlong': 'EMG2'}
    """
    if not isinstance(text, str) or not text.strip():
        raise ValueError(f"expected ';'-separated MUSCLE=channel pairs, got {text!r}")
    mapping: dict[str, str] = {}
    for pair in text.split(";"):
        parts = pair.split("=")
        if len(parts) != 2 or not parts[0].strip() or not parts[1].strip():
            raise ValueError(f"expected MUSCLE=channel, got {pair!r} in {text!r}")
        muscle, channel = parts[0].strip(), parts[1].strip()
        if muscle in mapping:
            raise ValueError(f"muscle {muscle!r} is given twice in {text!r}")
        if channel in mapping.values():
            raise ValueError(f"channel {channel!r} is mapped to two muscles in {text!r}")
        mapping[muscle] = channel
    return mapping


def _coerce(value: str, json_type: str) -> object:
    """Convert a text cell to the JSON type of its schema property (raises ValueError)."""
    if json_type == "integer":
        return int(value)
    if json_type == "number":
        number = float(value)
        if not math.isfinite(number):
            raise ValueError("not finite")
        return number
    return value


def _typed_record(row: Mapping[str, str], schema: Mapping[str, Any], *, where: dict[str, Any]) -> dict:
    """Text row -> record for the schema: stripped, empty cells left out, numbers converted."""
    properties = schema["properties"]
    record: dict[str, object] = {}
    for column, raw in row.items():
        value = _cell_text(raw)
        if value == "":
            continue
        json_type = properties.get(column, {}).get("type", "string")
        try:
            record[column] = _coerce(value, json_type)
        except ValueError:
            article = "an" if json_type == "integer" else "a"
            problem = f"expected {article} {json_type}, got {value!r}"
            raise InputError(problem, column=column, **where) from None
    return record


def _cell_text(raw: object) -> str:
    """A sheet cell as stripped text; ``None`` and float NaN (from pandas) count as empty."""
    if raw is None or (isinstance(raw, float) and math.isnan(raw)):
        return ""
    return str(raw).strip()


def _schema_error(error: jsonschema.ValidationError, schema: Mapping[str, Any], *, where: dict) -> InputError:
    """Translate a jsonschema error into an InputError naming the column and the expectation."""
    column = str(error.path[0]) if error.path else None
    rule = None
    if error.schema_path and error.schema_path[0] == "allOf":
        rule = schema["allOf"][error.schema_path[1]].get("description")
    if error.validator == "required" and column is None:
        missing = [name for name in error.validator_value if name not in error.instance]
        column = missing[0] if missing else None
        problem = f"empty or missing, but {rule}" if rule else "required, but empty or missing"
    elif rule is not None:
        offending = [name for name in ("delimiter", "columns") if name in error.instance]
        column = column or (offending[0] if offending else None)
        problem = f"violates the rule: {rule}"
    else:
        description = schema["properties"].get(column, {}).get("description", "") if column else ""
        problem = error.message + (f" (column meaning: {description.strip()})" if description else "")
    return InputError(problem, column=column, **where)


def participant_spec(
    row: Mapping[str, object],
    *,
    muscles: Sequence[str] = MUSCLES,
    source: str | Path = "<participants row>",
    row_number: int | None = None,
) -> ParticipantSpec:
    """Validate one participants-sheet row (text cells) and return it typed.

    Checks the schema (types, enums, bounds, required and format-specific columns) and the semantics:
    muscle names in ``channels`` are model muscles, the angle channel is not also an EMG channel, for
    ``delimited`` every channel is one of ``columns`` and the column names are unique, trial labels (file
    stems) are unique. Empty optional cells take the schema defaults. File existence is checked by
    :func:`load_participants` and the readers.

    Args:
        row: Column -> cell text (a dict or a pandas Series); ``None``/NaN cells count as empty.
        muscles: Model muscle names allowed in ``channels``.
        source: The sheet's path, used in error messages.
        row_number: 1-based data-row number in the sheet, used in error messages.

    Returns:
        The typed row.

    Raises:
        InputError: naming the sheet, the row / participant, the column and what was expected.
    """
    schema = _load_schema(SCHEMA_PATH)
    cells = {str(k): v for k, v in row.items()}
    pid = _cell_text(cells.get("participant_id")) or None
    where: dict[str, Any] = {"file": source, "participant": pid, "row": row_number}
    unknown = [c for c in cells if c not in schema["properties"]]
    if unknown:
        raise InputError(
            f"unknown column (expected columns: {', '.join(schema['properties'])})",
            column=unknown[0],
            **where,
        )
    record = _typed_record(cells, schema, where=where)
    validator = jsonschema.Draft202012Validator(schema)
    order = list(schema["properties"])
    errors = sorted(
        validator.iter_errors(record),
        key=lambda e: (order.index(e.path[0]) if e.path and e.path[0] in order else len(order), e.message),
    )
    if errors:
        raise _schema_error(errors[0], schema, where=where)
    defaults = {k: p["default"] for k, p in schema["properties"].items() if "default" in p}
    rec = {**defaults, **record}

    try:
        channels = parse_channels(str(rec["channels"]))
    except ValueError as exc:
        raise InputError(str(exc), column="channels", **where) from None
    unknown_muscles = [m for m in channels if m not in muscles]
    if unknown_muscles:
        raise InputError(
            f"unknown muscle {unknown_muscles[0]!r}; expected model muscles {', '.join(muscles)}",
            column="channels",
            **where,
        )
    angle_channel = rec.get("angle_channel")
    if angle_channel is not None and angle_channel in channels.values():
        raise InputError(
            f"channel {angle_channel!r} is also an EMG channel in 'channels'", column="angle_channel", **where
        )

    fmt = str(rec["format"])
    delimiter = columns = None
    if fmt == "delimited":
        delimiter = DELIMITERS[str(rec["delimiter"])]
        columns = tuple(name.strip() for name in str(rec["columns"]).split(","))
        duplicates = sorted({c for c in columns if columns.count(c) > 1})
        if duplicates or "" in columns:
            raise InputError(
                f"column names must be unique and non-empty, got duplicates {duplicates}",
                column="columns",
                **where,
            )
        needed = list(channels.values()) + ([angle_channel] if angle_channel else [])
        not_listed = [c for c in needed if c not in columns]
        if not_listed:
            column = "angle_channel" if not_listed[0] == angle_channel else "channels"
            raise InputError(
                f"channel {not_listed[0]!r} is not one of the columns {', '.join(columns)}",
                column=column,
                **where,
            )

    trials = tuple(t.strip() for t in str(rec["trials"]).split(";"))
    absolute = [t for t in trials if Path(t).is_absolute()]
    if absolute:
        raise InputError(
            f"trial path {absolute[0]!r} is absolute; expected a path relative to the repository root",
            column="trials",
            **where,
        )
    stems = [Path(t).stem for t in trials]
    repeated = sorted({s for s in stems if stems.count(s) > 1})
    if repeated or "" in trials:
        raise InputError(
            f"trial labels (file stems) must be unique and non-empty, repeated: {repeated}",
            column="trials",
            **where,
        )

    # Channels in model-muscle order, so that outputs do not depend on the order written in the sheet.
    ordered = {m: channels[m] for m in muscles if m in channels}
    return ParticipantSpec(
        participant_id=str(rec["participant_id"]),
        sex=str(rec["sex"]),
        age_years=int(rec["age_years"]),  # type: ignore[arg-type]
        trials=trials,
        format=fmt,
        delimiter=delimiter,
        columns=columns,
        sampling_rate_hz=float(rec["sampling_rate_hz"]),  # type: ignore[arg-type]
        channels=ordered,
        emg_scale_to_mv=float(rec["emg_scale_to_mv"]),  # type: ignore[arg-type]
        angle_channel=None if angle_channel is None else str(angle_channel),
        angle_unit=str(rec["angle_unit"]),
        angle_sign=int(rec["angle_sign"]),  # type: ignore[arg-type]
        segmentation=str(rec["segmentation"]),
    )


def _read_sheet_text(path: Path) -> pd.DataFrame:
    """Read a tab-separated sheet with every cell as stripped text (no NA conversion, blank lines skipped).

    The sheet is small, so it is parsed with :mod:`csv` to check the field count of every line exactly.
    """
    if not path.is_file():
        raise InputError("participants sheet not found", file=path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError:
        raise InputError("is not UTF-8 text", file=path) from None
    reader = csv.reader(_stdio.StringIO(text, newline=""), delimiter="\t")
    header: list[str] | None = None
    rows: list[list[str]] = []
    for fields in reader:
        if not any(field.strip() for field in fields):
            continue
        cells = [field.strip() for field in fields]
        if header is None:
            header = cells
            repeated = [name for name in header if header.count(name) > 1]
            if repeated:
                raise InputError("column given twice in the header", file=path, column=repeated[0])
            continue
        if len(cells) != len(header):
            raise InputError(
                f"expected {len(header)} tab-separated fields (as in the header), found {len(cells)}",
                file=path,
                line=reader.line_num,
            )
        rows.append(cells)
    if header is None:
        raise InputError("is empty; expected a header line and one row per participant", file=path)
    return pd.DataFrame(rows, columns=header, dtype=str)


def load_participants(
    path: Path | str,
    *,
    muscles: Sequence[str] = MUSCLES,
    root: Path | None = None,
) -> pd.DataFrame:
    """Read and validate the participants sheet (``config/participants.tsv``).

    Every row is checked as in :func:`participant_spec`; in addition participant ids must be unique and
    every trial file must exist below ``root``.

    Args:
        path: The tab-separated sheet.
        muscles: Model muscle names allowed in ``channels``.
        root: Directory the trial paths are relative to; default the sheet's parent's parent (the repository
            root for ``config/participants.tsv``).

    Returns:
        One row per participant, indexed by ``participant_id`` (also kept as a column), every column of the
        schema in schema order, all cells text (``dtype=str``), empty optional cells replaced by the schema
        default (``emg_scale_to_mv`` "1", ``angle_unit`` "deg", ``angle_sign`` "1", ``segmentation`` "angle")
        or left empty (``delimiter``, ``columns``, ``angle_channel``).

    Raises:
        InputError: naming the sheet, the row (participant id), the column and what was expected.
    """
    path = Path(path)
    root = path.resolve().parent.parent if root is None else Path(root)
    schema = _load_schema(SCHEMA_PATH)
    sheet = _read_sheet_text(path)
    if sheet.empty:
        raise InputError("has no participant rows", file=path)
    missing = [c for c in schema["required"] if c not in sheet.columns]
    if missing:
        raise InputError("required column is missing from the header", file=path, column=missing[0])
    unknown = [c for c in sheet.columns if c not in schema["properties"]]
    if unknown:
        expected = ", ".join(schema["properties"])
        raise InputError(
            f"unknown column in the header (expected columns: {expected})", file=path, column=unknown[0]
        )

    seen: dict[str, int] = {}
    rows: list[dict[str, str]] = []
    for number, cells in enumerate(sheet.to_dict("records"), start=1):
        spec = participant_spec(cells, muscles=muscles, source=path, row_number=number)
        if spec.participant_id in seen:
            raise InputError(
                f"duplicate participant id (first in row {seen[spec.participant_id]})",
                file=path,
                row=number,
                participant=spec.participant_id,
                column="participant_id",
            )
        seen[spec.participant_id] = number
        for trial in spec.trials:
            if not (root / trial).is_file():
                raise InputError(
                    f"trial file {trial!r} not found under {root}",
                    file=path,
                    row=number,
                    participant=spec.participant_id,
                    column="trials",
                )
        filled = {column: cells.get(column, "") for column in schema["properties"]}
        for column, prop in schema["properties"].items():
            if filled[column] == "" and "default" in prop:
                filled[column] = str(prop["default"])
        rows.append(filled)
    table = pd.DataFrame(rows, columns=list(schema["properties"]), dtype=str)
    return table.set_index("participant_id", drop=False)


def typed_participants(sheet: pd.DataFrame) -> pd.DataFrame:
    """The text sheet with numbers as numbers and empty cells as ``None``, for snakemake's ``validate``.

    ``snakemake.utils.validate(typed_participants(sheet), str(emgsim.resources.schema_path("participants")))``
    checks the same schema as :func:`load_participants` (snakemake leaves ``None`` cells out of each record).

    Args:
        sheet: Text sheet, e.g. from :func:`load_participants` or ``pd.read_csv(..., dtype=str,
            keep_default_na=False)``.

    Returns:
        A new object-dtype frame, same index and columns.

    Raises:
        InputError: a cell of an integer/number column is not a number.
    """
    schema = _load_schema(SCHEMA_PATH)
    records = []
    for number, cells in enumerate(sheet.to_dict("records"), start=1):
        where = {
            "file": "<participants sheet>",
            "row": number,
            "participant": _cell_text(cells.get("participant_id")) or None,
        }
        typed = _typed_record(cells, schema, where=where)
        records.append({c: typed.get(c) for c in sheet.columns})
    return pd.DataFrame(records, index=sheet.index, columns=sheet.columns, dtype=object)
