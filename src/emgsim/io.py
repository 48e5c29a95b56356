"""Raw-data readers and the participants sheet (paper §2.2; contract in docs/DESIGN.md).

The participants sheet ``config/participants.tsv`` has one row per participant; it is validated against
``workflow/schemas/participants.schema.yaml`` (JSON Schema) plus semantic checks (muscle names, duplicate ids,
files that must exist). Each raw trial file is read into a :class:`Recording`: the EMG of the recorded muscles
in millivolts and the elbow angle in degrees (flexion positive), with a :class:`GapReport` of the missing
samples that were found and linearly interpolated.

Supported trial formats (column ``format``):

``csv`` / ``tsv``
    A header line with channel names, then one sample per line, comma / tab separated.
``delimited``
    No header line; the sheet gives the ``delimiter`` (``;``, ``,``, ``tab``, ``space`` = one space character)
    and the ``columns`` (all column names in file order).
``c3d``
    The analog channels of a C3D file (read with ``ezc3d``); channel labels are the names and the file's
    ``ANALOG:RATE`` must equal the sheet's ``sampling_rate_hz``.

Text files may use LF, CRLF or CR line endings and may start with a UTF-8 byte-order mark; blank lines at the
very end are ignored. Data fields are not quoted (the header may be). Missing samples are the fields listed
in :data:`MISSING_TOKENS` (an empty field, ``NaN``, ``nan``, ``NA``) or NaN values in a C3D file. A run of
missing samples (a *gap*) of at most ``max_gap_samples`` samples between two recorded samples is filled by
linear interpolation and counted in the :class:`GapReport`. A longer gap, and any gap that touches the first
or the last sample of the trial, is an :class:`~emgsim.errors.InputError` naming the file, the channel and
the sample index: a gap at an edge has a recorded sample on one side only, so filling it would mean
extrapolating (inventing) data; trim the recording instead. Infinite values are an error, not a gap.
Columns of the file that no channel refers to are not parsed and not kept.
"""

from __future__ import annotations

import csv
import io as _stdio
import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import pandas as pd
import yaml

from emgsim import MUSCLES
from emgsim.errors import ConfigError, InputError

__all__ = [
    "ANGLE",
    "DELIMITERS",
    "FORMATS",
    "MISSING_TOKENS",
    "SCHEMA_PATH",
    "ChannelGaps",
    "GapReport",
    "ParticipantSpec",
    "Recording",
    "find_gaps",
    "interpolate_gaps",
    "load_participants",
    "parse_channels",
    "participant_spec",
    "read_participant",
    "read_trial",
    "typed_participants",
    "write_c3d",
]

#: JSON Schema of one participants-sheet row (``workflow/schemas/participants.schema.yaml``).
SCHEMA_PATH: Path = Path(__file__).resolve().parents[2] / "workflow" / "schemas" / "participants.schema.yaml"
#: Trial file formats (column ``format``).
FORMATS: tuple[str, ...] = ("csv", "tsv", "delimited", "c3d")
#: Names allowed in the ``delimiter`` column and the character each stands for.
DELIMITERS: Mapping[str, str] = {";": ";", ",": ",", "tab": "\t", "space": " "}
#: Text fields that mean "missing sample" (matched exactly, case-sensitive).
MISSING_TOKENS: tuple[str, ...] = ("", "NaN", "nan", "NAN", "-nan", "-NaN", "NA")
#: Key of the elbow-angle channel in a :class:`GapReport`.
ANGLE: str = "angle"

_HEADER_DELIMITERS = {"csv": ",", "tsv": "\t"}
_RAD_TO_DEG = 180.0 / math.pi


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


@dataclass(frozen=True)
class ChannelGaps:
    """Missing samples of one channel of one trial.

    Attributes:
        channel: Channel name in the file.
        missing_samples: Number of missing samples found.
        interpolated_samples: Number of samples filled by linear interpolation (equals ``missing_samples``,
            since a trial with a gap that cannot be filled is rejected).
        gaps: ``(first_sample, length_samples)`` of every gap, 0-based sample indices, in order.
    """

    channel: str
    missing_samples: int
    interpolated_samples: int
    gaps: tuple[tuple[int, int], ...]

    @property
    def longest_gap_samples(self) -> int:
        """Length of the longest gap in samples (0 when there is none)."""
        return max((length for _, length in self.gaps), default=0)


@dataclass(frozen=True)
class GapReport:
    """Missing samples found and interpolated in one trial, per signal.

    Attributes:
        max_gap_samples: Longest gap (samples) that was allowed to be interpolated.
        channels: Signal -> :class:`ChannelGaps`; signals are the recorded muscles (model names) and
            :data:`ANGLE` for the elbow angle. Every read signal is listed, also those without gaps.
    """

    max_gap_samples: int
    channels: Mapping[str, ChannelGaps]

    @property
    def missing_samples(self) -> int:
        """Total number of missing samples over all signals."""
        return sum(c.missing_samples for c in self.channels.values())

    @property
    def interpolated_samples(self) -> int:
        """Total number of interpolated samples over all signals."""
        return sum(c.interpolated_samples for c in self.channels.values())

    def to_records(self) -> list[dict[str, object]]:
        """Rows for a table (one per signal): ``signal, channel, missing_samples, interpolated_samples,
        n_gaps, longest_gap_samples``."""
        return [
            {
                "signal": signal,
                "channel": gaps.channel,
                "missing_samples": gaps.missing_samples,
                "interpolated_samples": gaps.interpolated_samples,
                "n_gaps": len(gaps.gaps),
                "longest_gap_samples": gaps.longest_gap_samples,
            }
            for signal, gaps in self.channels.items()
        ]


@dataclass(frozen=True, eq=False)
class Recording:
    """One raw trial of one participant, in physical units (docs/DESIGN.md).

    The arrays are float64 and read-only (copy before modifying). ``eq=False``: recordings compare by
    identity, since element-wise array equality has no single truth value.

    Attributes:
        participant_id: Participant identifier.
        trial: Trial label (the file stem, e.g. ``"trial01"``).
        path: The file that was read.
        sampling_rate_hz: Sampling rate in Hz.
        emg_mv: Recorded muscle (model name, in model order) -> EMG in millivolts.
        angle_deg: Elbow flexion angle in degrees (flexion positive), or ``None`` if not recorded.
        absent_muscles: Model muscles without a channel (driven with zero activation, paper §2.1).
        gaps: Missing samples found / interpolated per signal.
    """

    participant_id: str
    trial: str
    path: Path
    sampling_rate_hz: float
    emg_mv: Mapping[str, np.ndarray]
    angle_deg: np.ndarray | None
    absent_muscles: tuple[str, ...]
    gaps: GapReport = field(repr=False)

    @property
    def n_samples(self) -> int:
        """Number of samples of every channel."""
        arrays = list(self.emg_mv.values()) + ([] if self.angle_deg is None else [self.angle_deg])
        return int(arrays[0].size)

    @property
    def duration_s(self) -> float:
        """Duration in seconds, ``n_samples / sampling_rate_hz``."""
        return self.n_samples / self.sampling_rate_hz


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

    ``snakemake.utils.validate(typed_participants(sheet), "workflow/schemas/participants.schema.yaml")``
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


# ----------------------------------------------------------------------------------------------------------
# Gaps
# ----------------------------------------------------------------------------------------------------------
def find_gaps(missing: np.ndarray) -> tuple[tuple[int, int], ...]:
    """Runs of ``True`` in a boolean mask.

    Args:
        missing: 1-D boolean mask, ``True`` where a sample is missing.

    Returns:
        ``(first_index, length)`` of every run, in order.

    Example:
        >>> find_gaps(np.array([False, True, True, False, True]))
        ((1, 2), (4, 1))
    """
    mask = np.asarray(missing, dtype=bool)
    if mask.ndim != 1:
        raise ValueError(f"expected a 1-D mask, got shape {mask.shape}")
    edges = np.diff(np.concatenate(([0], mask.view(np.int8), [0])))
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1)
    return tuple((int(s), int(e - s)) for s, e in zip(starts, ends, strict=True))


def interpolate_gaps(values: np.ndarray) -> np.ndarray:
    """Fill NaN samples by linear interpolation between the neighbouring recorded samples.

    Args:
        values: 1-D float array; NaN marks missing samples. The first and last samples must be present.

    Returns:
        A new float64 array without NaN.

    Raises:
        ValueError: the first or the last sample is missing (no neighbour to interpolate from).

    Example:
        >>> interpolate_gaps(np.array([0.0, np.nan, np.nan, 3.0]))
        array([0., 1., 2., 3.])
    """
    x = np.array(values, dtype=np.float64)
    missing = np.isnan(x)
    if not missing.any():
        return x
    if missing[0] or missing[-1]:
        raise ValueError("the first or last sample is missing; it cannot be interpolated")
    index = np.arange(x.size)
    x[missing] = np.interp(index[missing], index[~missing], x[~missing])
    return x


def _fill_channel(
    values: np.ndarray,
    *,
    channel: str,
    file: Path,
    max_gap_samples: int,
    first_line: int | None,
) -> tuple[np.ndarray, ChannelGaps]:
    """Check and fill the gaps of one channel; ``first_line`` is the text line of sample 0 (or None)."""

    def at(sample: int) -> dict[str, Any]:
        line = None if first_line is None else first_line + sample
        return {"file": file, "channel": channel, "sample": sample, "line": line}

    infinite = np.flatnonzero(np.isinf(values))
    if infinite.size:
        i = int(infinite[0])
        raise InputError(
            f"non-finite value {values[i]!r}; expected a finite number or a missing field", **at(i)
        )
    gaps = find_gaps(np.isnan(values))
    n = values.size
    for start, length in gaps:
        if start == 0 or start + length == n:
            side = "start" if start == 0 else "end"
            raise InputError(
                f"{length} missing sample(s) at the {side} of the trial cannot be interpolated "
                f"(a recorded sample is needed on both sides); trim the recording",
                **at(start),
            )
        if length > max_gap_samples:
            raise InputError(
                f"gap of {length} missing samples (samples {start}-{start + length - 1}) is longer than "
                f"max_gap_samples={max_gap_samples}",
                **at(start),
            )
    missing = sum(length for _, length in gaps)
    filled = interpolate_gaps(values) if gaps else np.array(values, dtype=np.float64)
    report = ChannelGaps(channel=channel, missing_samples=missing, interpolated_samples=missing, gaps=gaps)
    return filled, report


# ----------------------------------------------------------------------------------------------------------
# Text readers
# ----------------------------------------------------------------------------------------------------------
def _delimiter_name(delimiter: str) -> str:
    return {"\t": "tab", " ": "space"}.get(delimiter, repr(delimiter))


def _normalised_bytes(path: Path) -> bytes:
    """File bytes without BOM, with LF line endings and exactly one final LF."""
    raw = path.read_bytes()
    if raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]
    raw = raw.replace(b"\r\n", b"\n").replace(b"\r", b"\n").rstrip(b"\n")
    if not raw:
        raise InputError("file is empty", file=path)
    return raw + b"\n"


def _check_field_counts(body: bytes, *, delimiter: str, n_fields: int, file: Path, first_line: int) -> int:
    """Check every line of ``body`` has ``n_fields`` fields; returns the number of lines (vectorised)."""
    buf = np.frombuffer(body, dtype=np.uint8)
    line_ends = np.flatnonzero(buf == ord("\n"))
    n_lines = int(line_ends.size)
    delimiter_positions = np.flatnonzero(buf == ord(delimiter))
    per_line = np.bincount(np.searchsorted(line_ends, delimiter_positions), minlength=n_lines)
    bad = np.flatnonzero(per_line != n_fields - 1)
    if bad.size:
        i = int(bad[0])
        raise InputError(
            f"expected {n_fields} fields separated by {_delimiter_name(delimiter)}, found {per_line[i] + 1}",
            file=file,
            line=first_line + i,
        )
    return n_lines


def _is_number_text(cell: str) -> bool:
    """True if pandas' float parser accepts ``cell`` as a number (NaN spellings other than the missing tokens
    and Python-only forms such as ``1_000`` are rejected by pandas, so they are rejected here too)."""
    try:
        value = float(cell)
    except ValueError:
        return False
    return not math.isnan(value) and "_" not in cell


def _locate_bad_cell(
    body: bytes,
    *,
    delimiter: str,
    names: Sequence[str],
    usecols: Sequence[int],
    file: Path,
    first_line: int,
    parser_message: str,
) -> InputError:
    """Find the first cell that is neither a number nor a missing token (slow path, errors only)."""
    text = pd.read_csv(
        _stdio.BytesIO(body),
        sep=delimiter,
        header=None,
        names=list(range(len(names))),
        usecols=list(usecols),
        dtype=str,
        keep_default_na=False,
        na_filter=False,
        skip_blank_lines=False,
        engine="c",
        encoding="latin-1",  # numbers are ASCII; any other byte is reported as text in a numeric column
    )
    best: tuple[int, int, str] | None = None
    for position, col in enumerate(usecols):
        for i, cell in enumerate(text[col].tolist()):
            if best is not None and i >= best[0]:
                break
            if cell in MISSING_TOKENS:
                continue
            if not _is_number_text(cell):
                if best is None or (i, position) < best[:2]:
                    best = (i, position, cell)
                break
    if best is None:
        return InputError(f"cannot parse the numbers: {parser_message}", file=file)
    i, position, cell = best
    return InputError(
        f"expected a number or a missing field, got {cell!r}",
        file=file,
        line=first_line + i,
        column=names[usecols[position]],
    )


def _read_text_table(
    path: Path, *, delimiter: str, names: Sequence[str] | None, wanted: Sequence[str]
) -> tuple[dict[str, np.ndarray], int]:
    """Read the ``wanted`` columns of a delimited text file as float64 (NaN = missing).

    Args:
        path: The file.
        delimiter: Field delimiter character.
        names: Column names in file order, or ``None`` when the first line is a header.
        wanted: Column names to parse.

    Returns:
        Name -> values, and the 1-based line number of the first data line.
    """
    raw = _normalised_bytes(path)
    if names is None:
        header_end = raw.index(b"\n")
        try:
            header_text = raw[:header_end].decode("utf-8")
        except UnicodeDecodeError:
            raise InputError("header line is not UTF-8 text", file=path, line=1) from None
        names = [name.strip() for name in next(csv.reader([header_text], delimiter=delimiter))]
        body, first_line = raw[header_end + 1 :], 2
        where = "in the header line"
    else:
        body, first_line = raw, 1
        where = "in the sheet's 'columns'"
    for name in wanted:
        count = list(names).count(name)
        if count != 1:
            problem = "is missing" if count == 0 else f"appears {count} times"
            raise InputError(
                f"channel {problem} {where}; columns are: {', '.join(names)}", file=path, column=name
            )
    if not body:
        raise InputError("file has no data lines", file=path)
    _check_field_counts(body, delimiter=delimiter, n_fields=len(names), file=path, first_line=first_line)
    usecols = [list(names).index(name) for name in wanted]
    try:
        table = pd.read_csv(
            _stdio.BytesIO(body),
            sep=delimiter,
            header=None,
            names=list(range(len(names))),
            usecols=usecols,
            dtype=np.float64,
            na_values=list(MISSING_TOKENS),
            keep_default_na=False,
            skip_blank_lines=False,
            engine="c",
            encoding="latin-1",  # see _locate_bad_cell
        )
    except ValueError as exc:  # includes pandas ParserError
        raise _locate_bad_cell(
            body,
            delimiter=delimiter,
            names=names,
            usecols=usecols,
            file=path,
            first_line=first_line,
            parser_message=str(exc),
        ) from None
    return {
        name: table[index].to_numpy(dtype=np.float64) for name, index in zip(wanted, usecols, strict=True)
    }, first_line


# ----------------------------------------------------------------------------------------------------------
# C3D
# ----------------------------------------------------------------------------------------------------------
def _c3d_labels(group: Mapping[str, Any]) -> list[str]:
    """ANALOG labels, including the LABELS2, LABELS3 ... continuation parameters of long label lists."""
    labels = list(group["LABELS"]["value"])
    k = 2
    while f"LABELS{k}" in group:
        labels.extend(group[f"LABELS{k}"]["value"])
        k += 1
    return [str(label).strip() for label in labels]


def _read_c3d(
    path: Path, *, sampling_rate_hz: float, wanted: Sequence[str], angle: tuple[str, str] | None
) -> dict[str, np.ndarray]:
    """Read the ``wanted`` analog channels of a C3D file as float64, checking the analog rate."""
    import ezc3d  # imported here: only C3D users need it

    try:
        c3d = ezc3d.c3d(str(path))
    except Exception as exc:  # ezc3d raises plain RuntimeError/IOError with its own text
        raise InputError(f"cannot be read as a C3D file: {exc}", file=path) from None
    analog = c3d["parameters"]["ANALOG"]
    rate = float(np.asarray(analog["RATE"]["value"]).ravel()[0])
    if not math.isclose(rate, sampling_rate_hz, rel_tol=1e-6):
        raise InputError(
            f"the file's analog rate is {rate:g} Hz but the participants sheet says "
            f"sampling_rate_hz={sampling_rate_hz:g}",
            file=path,
            column="sampling_rate_hz",
        )
    labels = _c3d_labels(analog)
    data = np.asarray(c3d["data"]["analogs"], dtype=np.float64)[0]
    if data.shape[0] != len(labels):
        raise InputError(f"has {data.shape[0]} analog channels but {len(labels)} labels", file=path)
    for name in wanted:
        count = labels.count(name)
        if count != 1:
            problem = "is missing" if count == 0 else f"appears {count} times"
            raise InputError(
                f"channel {problem} in the analog labels; labels are: {', '.join(labels)}",
                file=path,
                column=name,
            )
    if data.shape[1] == 0:
        raise InputError("has no analog samples", file=path)
    if angle is not None and "UNITS" in analog and len(analog["UNITS"]["value"]) == len(labels):
        channel, unit = angle
        declared = str(analog["UNITS"]["value"][labels.index(channel)]).strip().lower()
        known = {
            "deg": "deg",
            "degree": "deg",
            "degrees": "deg",
            "rad": "rad",
            "radian": "rad",
            "radians": "rad",
        }
        if declared in known and known[declared] != unit:
            raise InputError(
                f"the file declares the unit {declared!r} but the participants sheet says "
                f"angle_unit={unit!r}",
                file=path,
                column=channel,
            )
    return {name: data[labels.index(name)].copy() for name in wanted}


def write_c3d(
    path: Path | str,
    *,
    sampling_rate_hz: float,
    analogs: Mapping[str, np.ndarray],
    units: Mapping[str, str],
) -> None:
    """Write analog channels to a C3D file (no 3-D points), readable by :func:`read_trial`.

    Values are stored as 32-bit floats (C3D float format); NaN is kept (a missing sample). The point rate is
    set equal to the analog rate (one analog sample per frame). Writing the same data twice gives
    byte-identical files.

    Args:
        path: Output file; must end in ``.c3d``.
        sampling_rate_hz: Analog sampling rate in Hz (> 0).
        analogs: Channel label -> 1-D samples; all of the same length >= 1, no infinite values. Labels are
            non-empty, unique and without surrounding whitespace.
        units: Channel label -> unit text (e.g. ``"mV"``, ``"deg"``), the same labels as ``analogs``.

    Raises:
        ValueError: invalid arguments, naming the argument and the channel.
    """
    import ezc3d  # imported here: only C3D users need it

    path = Path(path)
    if path.suffix != ".c3d":
        raise ValueError(f"write_c3d: path must end in '.c3d', got {str(path)!r}")
    if not (
        isinstance(sampling_rate_hz, numbers.Real)
        and not isinstance(sampling_rate_hz, bool)
        and math.isfinite(sampling_rate_hz)
        and sampling_rate_hz > 0
    ):
        raise ValueError(f"write_c3d: sampling_rate_hz must be a finite number > 0, got {sampling_rate_hz!r}")
    if not analogs:
        raise ValueError("write_c3d: analogs is empty; expected at least one channel")
    if set(units) != set(analogs):
        raise ValueError(
            f"write_c3d: units must name exactly the analog channels {list(analogs)}, got {list(units)}"
        )
    arrays = []
    for label, values in analogs.items():
        if not isinstance(label, str) or not label or label != label.strip():
            raise ValueError(
                f"write_c3d: channel label {label!r} must be non-empty text without surrounding whitespace"
            )
        array = np.asarray(values, dtype=np.float64)
        if array.ndim != 1 or array.size == 0:
            raise ValueError(
                f"write_c3d: channel {label!r} must be 1-D and non-empty, got shape {array.shape}"
            )
        if np.isinf(array).any():
            raise ValueError(f"write_c3d: channel {label!r} has infinite values")
        arrays.append(array)
    lengths = {a.size for a in arrays}
    if len(lengths) != 1:
        raise ValueError(f"write_c3d: channels have different lengths {sorted(lengths)}")
    n_frames = arrays[0].size

    c3d = ezc3d.c3d()
    del c3d["data"]["rotations"]  # no rotations; ezc3d cannot write an empty rotation block
    c3d["parameters"]["POINT"]["RATE"]["value"] = [float(sampling_rate_hz)]
    c3d["parameters"]["ANALOG"]["RATE"]["value"] = [float(sampling_rate_hz)]
    c3d["parameters"]["ANALOG"]["LABELS"]["value"] = tuple(analogs)
    c3d["parameters"]["ANALOG"]["UNITS"]["value"] = tuple(str(units[label]) for label in analogs)
    c3d["data"]["points"] = np.zeros((4, 0, n_frames))  # zero points, but n_frames frames
    c3d["data"]["analogs"] = np.stack(arrays)[np.newaxis, :, :]
    path.parent.mkdir(parents=True, exist_ok=True)
    c3d.write(str(path))


# ----------------------------------------------------------------------------------------------------------
# Trials
# ----------------------------------------------------------------------------------------------------------
def _as_spec(row: Mapping[str, object] | ParticipantSpec, *, muscles: Sequence[str]) -> ParticipantSpec:
    if isinstance(row, ParticipantSpec):
        unknown = [m for m in row.channels if m not in muscles]
        if unknown:
            raise InputError(
                f"unknown muscle {unknown[0]!r}; expected model muscles {', '.join(muscles)}",
                participant=row.participant_id,
                column="channels",
            )
        return row
    if not hasattr(row, "items"):
        raise TypeError(f"expected a participants-sheet row (mapping) or ParticipantSpec, got {type(row)}")
    return participant_spec(row, muscles=muscles)


def _check_max_gap(max_gap_samples: int) -> None:
    if (
        isinstance(max_gap_samples, bool)
        or not isinstance(max_gap_samples, int | np.integer)
        or max_gap_samples < 0
    ):
        raise ConfigError(f"max_gap_samples must be an integer >= 0, got {max_gap_samples!r}")


def read_trial(
    row: Mapping[str, object] | ParticipantSpec,
    path: Path,
    *,
    max_gap_samples: int,
    muscles: Sequence[str] = MUSCLES,
) -> Recording:
    """Read one raw trial file of a participant.

    Args:
        row: The participant's sheet row (text cells; validated here) or its :class:`ParticipantSpec`.
        path: The trial file.
        max_gap_samples: Longest run of missing samples (samples) that is linearly interpolated.
        muscles: Model muscles; those without a channel are reported in ``absent_muscles``.

    Returns:
        The recording: EMG multiplied by ``emg_scale_to_mv`` (mV), the angle converted to degrees and
        multiplied by ``angle_sign`` (flexion positive), gaps filled and reported.

    Raises:
        InputError: missing file, wrong field count, text in a numeric column, missing channel, gap too long
            or at the trial's edge, C3D rate mismatch, ... naming the file and the line/channel/sample.
        ConfigError: ``max_gap_samples`` is not an integer >= 0.
    """
    _check_max_gap(max_gap_samples)
    spec = _as_spec(row, muscles=muscles)
    path = Path(path)
    if not path.is_file():
        raise InputError(f"trial file not found (participant {spec.participant_id})", file=path)
    wanted = list(spec.channels.values()) + ([spec.angle_channel] if spec.angle_channel else [])
    first_line: int | None
    if spec.format == "c3d":
        angle = None if spec.angle_channel is None else (spec.angle_channel, spec.angle_unit)
        columns = _read_c3d(path, sampling_rate_hz=spec.sampling_rate_hz, wanted=wanted, angle=angle)
        first_line = None
    elif spec.format == "delimited":
        assert spec.delimiter is not None and spec.columns is not None  # guaranteed by participant_spec
        columns, first_line = _read_text_table(
            path, delimiter=spec.delimiter, names=spec.columns, wanted=wanted
        )
    else:
        columns, first_line = _read_text_table(
            path, delimiter=_HEADER_DELIMITERS[spec.format], names=None, wanted=wanted
        )

    if next(iter(columns.values())).size < 2:
        raise InputError("trial has fewer than 2 samples", file=path)
    gap_channels: dict[str, ChannelGaps] = {}
    emg_mv: dict[str, np.ndarray] = {}
    for muscle, channel in spec.channels.items():
        filled, gaps = _fill_channel(
            columns[channel],
            channel=channel,
            file=path,
            max_gap_samples=max_gap_samples,
            first_line=first_line,
        )
        emg_mv[muscle] = _read_only(filled * spec.emg_scale_to_mv)
        gap_channels[muscle] = gaps
    angle_deg = None
    if spec.angle_channel is not None:
        filled, gaps = _fill_channel(
            columns[spec.angle_channel],
            channel=spec.angle_channel,
            file=path,
            max_gap_samples=max_gap_samples,
            first_line=first_line,
        )
        in_deg = filled * _RAD_TO_DEG if spec.angle_unit == "rad" else filled
        angle_deg = _read_only(in_deg * float(spec.angle_sign))
        gap_channels[ANGLE] = gaps
    return Recording(
        participant_id=spec.participant_id,
        trial=path.stem,
        path=path,
        sampling_rate_hz=spec.sampling_rate_hz,
        emg_mv=emg_mv,
        angle_deg=angle_deg,
        absent_muscles=tuple(m for m in muscles if m not in spec.channels),
        gaps=GapReport(max_gap_samples=int(max_gap_samples), channels=gap_channels),
    )


def _read_only(array: np.ndarray) -> np.ndarray:
    array = np.ascontiguousarray(array, dtype=np.float64)
    array.setflags(write=False)
    return array


def read_participant(
    row: Mapping[str, object] | ParticipantSpec,
    *,
    root: Path,
    max_gap_samples: int,
    muscles: Sequence[str] = MUSCLES,
) -> list[Recording]:
    """Read every trial of one participant, in the order of the sheet's ``trials`` column.

    Args:
        row: The participant's sheet row or :class:`ParticipantSpec`.
        root: Directory the trial paths are relative to (the repository root).
        max_gap_samples: Longest run of missing samples (samples) that is linearly interpolated.
        muscles: Model muscles.

    Returns:
        One :class:`Recording` per trial.

    Raises:
        InputError, ConfigError: as :func:`read_trial`.
    """
    spec = _as_spec(row, muscles=muscles)
    return [
        read_trial(spec, Path(root) / trial, max_gap_samples=max_gap_samples, muscles=muscles)
        for trial in spec.trials
    ]
