"""Raw trial readers (paper §2.2): text tables and C3D files into :class:`Recording` objects.

Supported trial formats (sheet column ``format``):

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
in :data:`~emgsim.emg.sheet.MISSING_TOKENS` or NaN values in a C3D file; short gaps are interpolated
(:mod:`emgsim.emg.gaps`). Infinite values are an error, not a gap. Columns of the file that no channel refers
to are not parsed and not kept. Each recording holds the EMG of the recorded muscles in millivolts and the
elbow angle in degrees (flexion positive).
"""

from __future__ import annotations

import csv
import io as _stdio
import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from emgsim import MUSCLES
from emgsim.emg.gaps import ANGLE, ChannelGaps, GapReport, _fill_channel
from emgsim.emg.sheet import MISSING_TOKENS, ParticipantSpec, participant_spec
from emgsim.errors import ConfigError, InputError

_HEADER_DELIMITERS = {"csv": ",", "tsv": "\t"}
_RAD_TO_DEG = 180.0 / math.pi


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
