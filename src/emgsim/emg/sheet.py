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

from emgsim import MUSCLES
from emgsim.errors import ConfigError, InputError
from emgsim.resources import schema_path
from emgsim.yamlio import load_bundled

#: JSON Schema of one participants-sheet row (package data ``emgsim/schemas/participants.schema.yaml``).
SCHEMA_PATH: Path = schema_path("participants")
#: Trial file formats (column ``format``).
FORMATS: tuple[str, ...] = ("csv", "tsv", "delimited", "c3d", "mat")
#: Names allowed in the ``delimiter`` column and the character each stands for.
DELIMITERS: Mapping[str, str] = {";": ";", ",": ",", "tab": "\t", "space": " "}
#: Text fields that mean "missing sample" (matched exactly, case-sensitive).
MISSING_TOKENS: tuple[str, ...] = ("", "NaN", "nan", "NAN", "-nan", "-NaN", "NA")
#: Units of the angle channel (column ``angle_unit``); ``raw`` needs ``angle_calibration``.
ANGLE_UNITS: tuple[str, ...] = ("deg", "rad", "raw")
#: The ``channel_rates`` value asking for the rate to be inferred from the channel's length.
AUTO_RATE: str = "auto"


# ----------------------------------------------------------------------------------------------------------
# Data classes
# ----------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class AngleCalibration:
    """Linear conversion of a raw goniometer value (ADC counts, volts) to degrees: ``deg = s * value + o``.

    Attributes:
        scale_deg_per_unit: ``s``, degrees per raw unit (non-zero).
        offset_deg: ``o``, the angle in degrees at raw value 0.
        text: The ``angle_calibration`` cell it was parsed from.
    """

    scale_deg_per_unit: float
    offset_deg: float
    text: str

    def to_deg(self, values: Any) -> Any:
        """Raw values (array or number) in degrees, before ``angle_sign``."""
        return self.scale_deg_per_unit * values + self.offset_deg


@dataclass(frozen=True)
class ParticipantSpec:
    """One validated row of the participants sheet (see docs/DESIGN.md for the columns).

    Attributes:
        participant_id: Participant identifier, e.g. ``"P01"``.
        sex: ``"M"``, ``"F"``, ``"X"`` or ``"NA"``.
        age_years: Age in years, or ``None`` when unknown (empty cell).
        trials: Trial files as written in the sheet (relative to the repository root).
        format: One of :data:`FORMATS`.
        delimiter: Field delimiter character for ``delimited`` (e.g. ``"\\t"``), else ``None``.
        columns: All column names in file order for ``delimited``, else ``None``.
        sampling_rate_hz: Sampling rate in Hz of the EMG (the EMG clock every signal is put on).
        channel_rates: File channel -> its own sampling rate in Hz (``None``: ``auto``, inferred from the
            channel's length), for the channels of column ``channel_rates``; the others are at
            ``sampling_rate_hz``. Never a muscle's channel at another rate than ``sampling_rate_hz``.
        channels: Model muscle -> file channel, for the recorded muscles only.
        emg_scale_to_mv: Factor from raw EMG units to millivolts.
        angle_channel: Goniometer channel, or ``None`` when no angle was recorded.
        angle_unit: ``"deg"``, ``"rad"`` or ``"raw"``.
        angle_calibration: Raw value -> degrees, exactly when ``angle_unit`` is ``"raw"``, else ``None``.
        angle_sign: ``1`` or ``-1``; multiplying by it (after the conversion to degrees) makes elbow flexion
            positive.
        segmentation: ``"angle"`` or ``"emg"``.
        start_angle_deg: Elbow angle (deg) a simulation starts from for a participant without a goniometer,
            or ``None``.
        hand_load_kg: Mass held in the hand (kg), 0 without a load.
        hand_load_distance_m: Distance of the hand load from the elbow along the forearm (m); given exactly
            when ``hand_load_kg > 0``, else ``None``.
        humerus_scale, forearm_scale: Uniform segment scale factors (1: the model's segment).
        forearm_mass_kg: The participant's forearm + hand mass (kg), or ``None`` (scaled with the volume).
    """

    participant_id: str
    sex: str
    age_years: int | None
    trials: tuple[str, ...]
    format: str
    delimiter: str | None
    columns: tuple[str, ...] | None
    sampling_rate_hz: float
    channel_rates: Mapping[str, float | None]
    channels: Mapping[str, str]
    emg_scale_to_mv: float
    angle_channel: str | None
    angle_unit: str
    angle_calibration: AngleCalibration | None
    angle_sign: int
    segmentation: str
    start_angle_deg: float | None
    hand_load_kg: float
    hand_load_distance_m: float | None
    humerus_scale: float = 1.0
    forearm_scale: float = 1.0
    forearm_mass_kg: float | None = None


# ----------------------------------------------------------------------------------------------------------
# Participants sheet
# ----------------------------------------------------------------------------------------------------------
@lru_cache(maxsize=4)
def _load_schema(path: Path) -> dict[str, Any]:
    """Load and check a JSON Schema written in YAML."""
    try:
        schema = load_bundled(path.read_text(encoding="utf-8"))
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


def parse_channel_rates(text: str) -> dict[str, float | None]:
    """Parse a ``channel_rates`` cell, ``channel=rate`` pairs separated by ``;`` (rate in Hz, or ``auto``).

    Whitespace around names and rates is ignored. Whether the channels exist and the rates fit the sampling
    rate is not checked here (see :func:`participant_spec`).

    Args:
        text: e.g. ``"Goniometer=50;Aux=200"``.

    Returns:
        Channel -> rate in Hz, ``None`` for ``auto`` (inferred by the reader), in the order written.

    Raises:
        ValueError: a pair without exactly one ``=``, an empty name, a channel given twice, a rate that is
            neither a finite number > 0 nor ``auto``.

    Example:
        >>> parse_channel_rates("Goniometer=50; Aux = 200;Trigger=auto")
        {'Goniometer': 50.0, 'Aux': 200.0, 'Trigger': None}
    """
    if not isinstance(text, str) or not text.strip():
        raise ValueError(f"expected ';'-separated channel=rate pairs, got {text!r}")
    rates: dict[str, float | None] = {}
    for pair in text.split(";"):
        parts = pair.split("=")
        if len(parts) != 2 or not parts[0].strip() or not parts[1].strip():
            raise ValueError(f"expected channel=rate (rate in Hz or {AUTO_RATE!r}), got {pair!r} in {text!r}")
        channel, rate_text = parts[0].strip(), parts[1].strip()
        if channel in rates:
            raise ValueError(f"channel {channel!r} is given twice in {text!r}")
        if rate_text == AUTO_RATE:
            rates[channel] = None
            continue
        try:
            rate = float(rate_text)
        except ValueError:
            rate = math.nan
        if not (math.isfinite(rate) and rate > 0):
            raise ValueError(
                f"rate of channel {channel!r} must be a number of Hz > 0 or {AUTO_RATE!r}, got {rate_text!r}"
            )
        rates[channel] = rate
    return rates


def parse_angle_calibration(text: str) -> AngleCalibration:
    """Parse an ``angle_calibration`` cell: ``scale=<s>,offset_deg=<o>`` or ``<v1>=<deg1>,<v2>=<deg2>``.

    The first form gives ``deg = s * value + o`` directly; the second gives two raw values (e.g. ADC counts)
    read at two known angles (degrees), from which ``s`` and ``o`` follow. Whitespace is ignored.

    Args:
        text: e.g. ``"scale=0.0879,offset_deg=-180"`` or ``"2048=0,3186=100"``.

    Returns:
        The calibration.

    Raises:
        ValueError: neither form, a number that is not finite, a zero scale, two equal raw values or two
            equal angles.

    Example:
        >>> c = parse_angle_calibration("2048=0, 3186=100")
        >>> round(c.scale_deg_per_unit, 6), round(c.offset_deg, 3), float(c.to_deg(2617.0))
        (0.087873, -179.965, 50.0)
        >>> parse_angle_calibration("scale=0.5,offset_deg=-10").to_deg(100.0)
        40.0
    """
    expected = "expected 'scale=<s>,offset_deg=<o>' or '<value1>=<deg1>,<value2>=<deg2>'"
    pairs = [pair.split("=") for pair in str(text).split(",")]
    if len(pairs) != 2 or any(len(p) != 2 or not p[0].strip() or not p[1].strip() for p in pairs):
        raise ValueError(f"{expected}, got {text!r}")
    named = {p[0].strip(): p[1].strip() for p in pairs}

    def number(cell: str) -> float:
        try:
            value = float(cell)
        except ValueError:
            raise ValueError(f"{expected}; {cell!r} is not a number (in {text!r})") from None
        if not math.isfinite(value):
            raise ValueError(f"{expected}; {cell!r} is not a finite number (in {text!r})")
        return value

    if set(named) == {"scale", "offset_deg"}:
        scale, offset = number(named["scale"]), number(named["offset_deg"])
        if scale == 0:
            raise ValueError(f"scale must not be 0 (every raw value would be the same angle), got {text!r}")
        return AngleCalibration(scale_deg_per_unit=scale, offset_deg=offset, text=str(text).strip())
    if any(p[0].strip() in ("scale", "offset_deg") for p in pairs):
        raise ValueError(f"{expected}, got {text!r}")
    (v1, d1), (v2, d2) = ((number(p[0]), number(p[1])) for p in pairs)
    if v1 == v2 or d1 == d2:
        raise ValueError(
            f"the two calibration points need different raw values and different angles, got {text!r}"
        )
    scale = (d2 - d1) / (v2 - v1)
    return AngleCalibration(scale_deg_per_unit=scale, offset_deg=d1 - scale * v1, text=str(text).strip())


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


def _forbidden_columns(rule: Mapping[str, Any]) -> list[str]:
    """The columns a ``then: {not: ...}`` rule forbids (``required`` directly or in ``anyOf``)."""
    negated = rule.get("then", {}).get("not", {})
    names = list(negated.get("required", []))
    for alternative in negated.get("anyOf", []):
        names.extend(alternative.get("required", []))
    return names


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
        forbidden = _forbidden_columns(schema["allOf"][error.schema_path[1]])
        offending = [name for name in forbidden if name in error.instance]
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

    Checks the schema (types, enums, bounds, required and format-specific columns, the rules between
    columns) and the semantics: muscle names in ``channels`` are model muscles, the angle channel is not also
    an EMG channel, ``channel_rates`` gives no EMG channel a rate other than ``sampling_rate_hz`` and no rate
    above it, ``angle_calibration`` parses, for ``delimited`` every channel is one of ``columns`` and the
    column names are unique, trial labels (file stems) are unique. Empty optional cells take the schema
    defaults. File existence is checked by :func:`load_participants` and the readers.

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

    sampling_rate_hz = float(rec["sampling_rate_hz"])  # type: ignore[arg-type]
    channel_rates: dict[str, float | None] = {}
    if "channel_rates" in rec:
        try:
            channel_rates = parse_channel_rates(str(rec["channel_rates"]))
        except ValueError as exc:
            raise InputError(str(exc), column="channel_rates", **where) from None
    muscle_of = {channel: muscle for muscle, channel in channels.items()}
    for channel, rate in channel_rates.items():
        if channel in muscle_of and (rate is None or not math.isclose(rate, sampling_rate_hz, rel_tol=1e-9)):
            declared = f"as {AUTO_RATE!r}" if rate is None else f"at {rate:g} Hz"
            raise InputError(
                f"channel {channel!r} is the EMG of {muscle_of[channel]}, declared {declared}; EMG "
                f"channels are the recording's clock and must be at sampling_rate_hz={sampling_rate_hz:g} Hz "
                f"(give the EMG's rate in sampling_rate_hz and only slower channels, such as a goniometer, "
                f"here)",
                column="channel_rates",
                **where,
            )
        if rate is not None and rate > sampling_rate_hz * (1 + 1e-9):
            raise InputError(
                f"channel {channel!r} is declared at {rate:g} Hz, above sampling_rate_hz="
                f"{sampling_rate_hz:g} Hz; only channels slower than the EMG clock are supported",
                column="channel_rates",
                **where,
            )
    angle_calibration = None
    if "angle_calibration" in rec:
        try:
            angle_calibration = parse_angle_calibration(str(rec["angle_calibration"]))
        except ValueError as exc:
            raise InputError(str(exc), column="angle_calibration", **where) from None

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
        needed = [(c, "channels") for c in channels.values()]
        needed += [(str(angle_channel), "angle_channel")] if angle_channel else []
        needed += [(c, "channel_rates") for c in channel_rates]
        for channel, column in needed:
            if channel not in columns:
                raise InputError(
                    f"channel {channel!r} is not one of the columns {', '.join(columns)}",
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
        age_years=_optional_int(rec.get("age_years")),
        trials=trials,
        format=fmt,
        delimiter=delimiter,
        columns=columns,
        sampling_rate_hz=sampling_rate_hz,
        channel_rates=channel_rates,
        channels=ordered,
        emg_scale_to_mv=float(rec["emg_scale_to_mv"]),  # type: ignore[arg-type]
        angle_channel=None if angle_channel is None else str(angle_channel),
        angle_unit=str(rec["angle_unit"]),
        angle_calibration=angle_calibration,
        angle_sign=int(rec["angle_sign"]),  # type: ignore[arg-type]
        segmentation=str(rec["segmentation"]),
        start_angle_deg=_optional_float(rec.get("start_angle_deg")),
        hand_load_kg=float(rec["hand_load_kg"]),  # type: ignore[arg-type]
        hand_load_distance_m=_optional_float(rec.get("hand_load_distance_m")),
        humerus_scale=float(rec["humerus_scale"]),  # type: ignore[arg-type]
        forearm_scale=float(rec["forearm_scale"]),  # type: ignore[arg-type]
        forearm_mass_kg=_optional_float(rec.get("forearm_mass_kg")),
    )


def _optional_int(value: object) -> int | None:
    return None if value is None else int(value)  # type: ignore[call-overload]


def _optional_float(value: object) -> float | None:
    return None if value is None else float(value)  # type: ignore[arg-type]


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
    every trial file must exist below ``root``: its path resolved (``realpath``: ``..`` and symlinks followed)
    must lie inside ``root`` resolved, so that no trial path reads a file outside the study's data root.

    Args:
        path: The tab-separated sheet.
        muscles: Model muscle names allowed in ``channels``.
        root: Directory the trial paths are relative to; default the sheet's parent's parent (the repository
            root for ``config/participants.tsv``).

    Returns:
        One row per participant, indexed by ``participant_id`` (also kept as a column), every column of the
        schema in schema order, all cells text (``dtype=str``), empty optional cells replaced by the schema
        default (``emg_scale_to_mv`` "1", ``angle_unit`` "deg", ``angle_sign`` "1", ``segmentation`` "angle",
        ``hand_load_kg`` "0", ``humerus_scale`` and ``forearm_scale`` "1") or left empty (``age_years``,
        ``delimiter``, ``columns``, ``channel_rates``, ``angle_channel``, ``angle_calibration``,
        ``start_angle_deg``, ``hand_load_distance_m``, ``forearm_mass_kg``).

    Raises:
        InputError: naming the sheet, the row (participant id), the column and what was expected.
    """
    path = Path(path)
    root = path.resolve().parent.parent if root is None else Path(root)
    real_root = root.resolve()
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
            resolved = (root / trial).resolve()  # realpath: '..' and symlinks followed
            if not resolved.is_relative_to(real_root):
                raise InputError(
                    f"trial path {trial!r} resolves to {resolved}, outside the data root {real_root} "
                    "(config raw_root); trial files must lie inside it",
                    file=path,
                    row=number,
                    participant=spec.participant_id,
                    column="trials",
                )
            if not resolved.is_file():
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
