"""Raw trial readers (paper §2.2): text tables, C3D and MAT files into :class:`Recording` objects.

Supported trial formats (sheet column ``format``, :data:`~emgsim.emg.sheet.FORMATS`):

``csv`` / ``tsv``
    A header line with channel names, then one sample per line, comma / tab separated.
``delimited``
    No header line; the sheet gives the ``delimiter`` (``;``, ``,``, ``tab``, ``space`` = one space character)
    and the ``columns`` (all column names in file order).
``c3d``
    The analog channels of a C3D file (read with ``ezc3d``); channel labels are the names and the file's
    ``ANALOG:RATE`` must equal the sheet's ``sampling_rate_hz``.
``mat``
    A MATLAB MAT-file, v4 to v7 (read with ``scipy.io.loadmat``, ``squeeze_me`` and ``simplify_cells``); the
    channel names are top-level variables or ``struct.field`` paths (e.g. ``data.Biceps``), each a 1-D
    numeric vector. A v7.3 (HDF5) file is rejected with advice to re-save it with ``save(f, '-v7')``.

Text files may use LF, CRLF or CR line endings and may start with a UTF-8 byte-order mark; blank lines at the
very end are ignored, and rows at the very end whose every field is empty are trimmed and counted
(:attr:`Recording.trailing_empty_rows`). Data fields are not quoted (the header may be). Missing samples are
the fields listed in :data:`~emgsim.emg.sheet.MISSING_TOKENS` or NaN values in a C3D or MAT file; short gaps
are interpolated (:mod:`emgsim.emg.gaps`). Infinite values are an error, not a gap. Columns of the file that
no channel refers to are not parsed and not kept.

Channels logged slower than the EMG (sheet column ``channel_rates``, e.g. a 50 Hz goniometer beside 1000 Hz
EMG) hold values only in their first rows of a text table (or a shorter vector in a MAT file): the count of
those values must be the one the rate implies (+/- 1 sample) and everything after them empty; the angle is
then put on the EMG clock by a not-a-knot cubic spline (:class:`scipy.interpolate.CubicSpline`, slow sample
``k`` at ``k / rate``, EMG sample ``i`` at ``i / sampling_rate_hz``) and EMG samples after the last slow
sample are trimmed and counted (:attr:`Recording.trimmed_end_samples`). Gaps of a slow channel are found and
interpolated at its own rate (sample indices of that rate). Each recording holds the EMG of the recorded
muscles in millivolts and the elbow angle in degrees (flexion positive); optional plausibility limits
(:func:`reader_options`, config ``io``) reject an angle or an EMG amplitude that betrays a wrong unit in the
participants sheet.
"""

from __future__ import annotations

import csv
import io as _stdio
import math
import numbers
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from emgsim import MUSCLES
from emgsim.emg.gaps import ANGLE, ChannelGaps, GapReport, _fill_channel
from emgsim.emg.sheet import AUTO_RATE, MISSING_TOKENS, ParticipantSpec, participant_spec
from emgsim.errors import ConfigError, InputError, excerpt, names_excerpt

_HEADER_DELIMITERS = {"csv": ",", "tsv": "\t"}
_RAD_TO_DEG = 180.0 / math.pi
_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"
#: How a slow angle channel is put on the EMG clock (recorded in :class:`SlowChannel`).
SPLINE_METHOD = "cubic spline (scipy.interpolate.CubicSpline, not-a-knot)"
#: Largest relative difference between the rate a file states (its time column, a MAT rate variable) and the
#: sheet's ``sampling_rate_hz`` (1 %): a wrong rate is off by far more (a factor 2 between common rates), a
#: crystal by far less (< 0.01 %).
RATE_TOLERANCE = 0.01
#: A column (or MAT variable) is a time column when its name, case-folded, is ``time`` or ``t`` followed by
#: an optional unit ``s``/``sec``/``seconds``/``ms``, separated by nothing, ``_``, a space or written in
#: brackets: ``time``, ``t``, ``time_s``, ``Time (s)``, ``time[ms]``, ``t_ms``, ``TIME``.
_TIME_NAME = re.compile(
    r"^(?:time|t)(?:[\s_]*(?:\(\s*(?P<u1>s|sec|secs|seconds|ms)\s*\)|\[\s*(?P<u2>s|sec|secs|seconds|ms)\s*\]"
    r"|_?(?P<u3>s|sec|secs|seconds|ms)))?$",
    re.IGNORECASE,
)
#: MAT-file variables (top level, or fields of the struct that holds a channel) that state the sampling rate
#: in Hz, compared case-insensitively.
MAT_RATE_NAMES = ("fs", "fsamp", "srate", "samplerate", "sample_rate", "sampling_rate", "sampling_rate_hz")


@dataclass(frozen=True)
class SlowChannel:
    """A channel of the sheet's ``channel_rates``: logged at its own rate beside the EMG.

    Attributes:
        channel: Channel name in the file.
        signal: :data:`~emgsim.emg.gaps.ANGLE` for the goniometer, ``None`` for a declared channel no signal
            uses (then only its length is checked).
        rate_hz: Its sampling rate in Hz, as declared or inferred.
        rate_inferred: ``True`` when the sheet said ``auto`` (rate = ``sampling_rate_hz * n_samples /
            n_rows``, rounded to a whole Hz).
        n_samples: Its samples: the values before its trailing empty block.
        n_empty_after: Empty fields (NaN) after them, i.e. the length of its trailing empty block.
        resampling: How it was put on the EMG clock (:data:`SPLINE_METHOD`), or ``"none"`` when it was not
            (unused, or already at ``sampling_rate_hz``).
    """

    channel: str
    signal: str | None
    rate_hz: float
    rate_inferred: bool
    n_samples: int
    n_empty_after: int
    resampling: str

    def to_record(self) -> dict[str, object]:
        """A JSON-ready row (for ``report.json``)."""
        return {
            "channel": self.channel,
            "signal": self.signal,
            "rate_hz": self.rate_hz,
            "rate_source": "inferred (auto)" if self.rate_inferred else "participants sheet",
            "n_samples": self.n_samples,
            "n_empty_after": self.n_empty_after,
            "resampling": self.resampling,
        }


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
        angle_deg: Elbow flexion angle in degrees (flexion positive), or ``None`` if not recorded; on the EMG
            clock (resampled when the goniometer was logged at its own rate).
        absent_muscles: Model muscles without a channel (driven with zero activation, paper §2.1).
        trailing_empty_rows: Rows at the end of a text table whose every field was empty, trimmed (0 for C3D
            and MAT files).
        trimmed_end_samples: EMG samples after the last sample of a slower channel in use (the goniometer of
            ``channel_rates``), trimmed because no angle exists for them (0 without slow channels).
        slow_channels: Channel -> :class:`SlowChannel`, for every channel of the sheet's ``channel_rates``.
        gaps: Missing samples found / interpolated per signal (a slow channel's at its own rate).
        time_column: The file's time column checked against ``sampling_rate_hz`` (:func:`time_unit`), or
            ``None`` when it has none (text and MAT files; a C3D file states its rate in ``ANALOG:RATE``).
        time_column_rate_hz: The rate that time column implies (1 / its median step), or ``None``.
    """

    participant_id: str
    trial: str
    path: Path
    sampling_rate_hz: float
    emg_mv: Mapping[str, np.ndarray]
    angle_deg: np.ndarray | None
    absent_muscles: tuple[str, ...]
    trailing_empty_rows: int
    trimmed_end_samples: int
    slow_channels: Mapping[str, SlowChannel]
    gaps: GapReport = field(repr=False)
    time_column: str | None = None
    time_column_rate_hz: float | None = None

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
# The rate a file states
# ----------------------------------------------------------------------------------------------------------
def time_unit(name: str) -> float | None:
    """Seconds per unit of a column named like a time column, ``None`` for any other name.

    >>> time_unit("time_s"), time_unit("Time (s)"), time_unit("t"), time_unit("time[ms]"), time_unit("Biceps")
    (1.0, 1.0, 1.0, 0.001, None)
    """
    match = _TIME_NAME.match(name.strip())
    if match is None:
        return None
    unit = (match.group("u1") or match.group("u2") or match.group("u3") or "s").lower()
    return 0.001 if unit == "ms" else 1.0


def _check_time_column(
    seconds: np.ndarray, *, name: str, n_rows: int, spec: ParticipantSpec, file: Path
) -> float | None:
    """Check a time column against ``sampling_rate_hz``; returns the rate it implies, ``None`` if it is no
    time column (not numeric and non-decreasing with a positive span where present, or of another length).

    The implied rate is ``1 / median step`` (robust to a jump, e.g. a paused recording); a coarsely rounded
    time column (0.0002, 0.0003, ... for 4000 Hz at 4 decimals, or repeated values) is still accepted when its
    mean step over the whole trial agrees. Missing fields are skipped (the step is taken over the rows between
    them).

    Raises:
        InputError: both disagree with the sheet's rate by more than :data:`RATE_TOLERANCE`.
    """
    if seconds.size != n_rows:
        return None
    rows = np.flatnonzero(np.isfinite(seconds))
    if rows.size < 2 or rows.size < 0.5 * n_rows:
        return None
    steps = np.diff(seconds[rows]) / np.diff(rows)
    span = float(seconds[rows[-1]] - seconds[rows[0]])
    if not (np.all(steps >= 0) and span > 0):
        return None
    fs = spec.sampling_rate_hz
    mean_rate = float(rows[-1] - rows[0]) / span
    median_step = float(np.median(steps))
    median_rate = 1.0 / median_step if median_step > 0 else mean_rate
    if abs(median_rate - fs) <= RATE_TOLERANCE * fs:
        return median_rate
    if abs(mean_rate - fs) <= RATE_TOLERANCE * fs:
        return mean_rate
    raise InputError(
        f"the time column implies {median_rate:.6g} Hz (median step {1.0 / median_rate:.6g} s, mean "
        f"{mean_rate:.6g} Hz over the trial) but the participants sheet says sampling_rate_hz={fs:g} "
        f"(differs by {100.0 * abs(median_rate - fs) / fs:.3g} %, tolerance {100.0 * RATE_TOLERANCE:g} %): "
        f"correct sampling_rate_hz in the sheet",
        file=file,
        participant=spec.participant_id,
        column=name,
    )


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


def _trim_trailing_empty_rows(body: bytes, *, delimiter: str, n_fields: int) -> tuple[bytes, int]:
    """Remove the rows at the end of ``body`` whose every field is empty (or blank); returns the rest and the
    number removed. A row counts only with the right number of fields (else it is a field-count error)."""
    sep = delimiter.encode()
    end, count = len(body), 0
    while end > 0:
        start = body.rfind(b"\n", 0, end - 1) + 1
        line = body[start : end - 1]
        if line.count(sep) != n_fields - 1 or line.replace(sep, b"").strip(b" \t"):
            break
        count += 1
        end = start
    return body[:end], count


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
        f"expected a number or a missing field, got {excerpt(cell)}",
        file=file,
        line=first_line + i,
        column=names[usecols[position]],
    )


def _read_text_table(
    path: Path,
    *,
    delimiter: str,
    names: Sequence[str] | None,
    wanted: Sequence[str],
    time_candidates: dict[str, np.ndarray] | None = None,
) -> tuple[dict[str, np.ndarray], int, int]:
    """Read the ``wanted`` columns of a delimited text file as float64 (NaN = missing).

    Args:
        path: The file.
        delimiter: Field delimiter character.
        names: Column names in file order, or ``None`` when the first line is a header.
        wanted: Column names to parse.
        time_candidates: If given, filled with the columns named like a time column (:func:`time_unit`) that
            are not ``wanted``, parsed leniently (a field that is not a number is NaN; such a column is then
            no time column, see :func:`_check_time_column`), in seconds.

    Returns:
        Name -> values, the 1-based line number of the first data line, and the number of trailing empty
        rows trimmed.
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
                f"channel {problem} {where}; columns are: {names_excerpt(names)}", file=path, column=name
            )
    if not body:
        raise InputError("file has no data lines", file=path)
    body, trailing_empty_rows = _trim_trailing_empty_rows(body, delimiter=delimiter, n_fields=len(names))
    if not body:
        raise InputError(f"file has no data lines, only {trailing_empty_rows} empty row(s)", file=path)
    _check_field_counts(body, delimiter=delimiter, n_fields=len(names), file=path, first_line=first_line)
    usecols = [list(names).index(name) for name in wanted]
    time_cols = {
        i: name
        for i, name in enumerate(names)
        if time_candidates is not None
        and name not in wanted
        and time_unit(name) is not None
        and list(names).count(name) == 1
    }
    try:
        table = pd.read_csv(
            _stdio.BytesIO(body),
            sep=delimiter,
            header=None,
            names=list(range(len(names))),
            usecols=usecols + list(time_cols),
            dtype={i: (str if i in time_cols else np.float64) for i in usecols + list(time_cols)},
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
    values = {
        name: table[index].to_numpy(dtype=np.float64) for name, index in zip(wanted, usecols, strict=True)
    }
    if time_candidates is not None:
        for index, name in time_cols.items():
            seconds = pd.to_numeric(table[index], errors="coerce").to_numpy(dtype=np.float64)
            time_candidates[name] = seconds * (time_unit(name) or 1.0)
    return values, first_line, trailing_empty_rows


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


def _c3d_parameters(raw: bytes) -> dict[tuple[str, str], float]:
    """The numeric scalar parameters (``(group, name) -> value``) as the file stores them, read from the raw
    parameter section: ezc3d replaces ``POINT:FRAMES`` by the number of frames it could read, so a truncated
    file looks complete through it. Empty if the section cannot be parsed."""
    if len(raw) < 512 or raw[1] != 0x50:
        return {}
    start = (raw[0] - 1) * 512
    if start < 512 or len(raw) < start + 4:
        return {}
    processor = raw[start + 3]
    endian = ">" if processor == 86 else "<"  # 84 Intel, 85 DEC (little-endian integers), 86 MIPS

    def as_float(b: bytes) -> float:
        if processor == 85:  # DEC (VAX F): swap the 16-bit words, then IEEE / 4
            return float(np.frombuffer(b[2:4] + b[0:2], dtype="<f4")[0]) / 4.0
        return float(np.frombuffer(b, dtype=f"{endian}f4")[0])

    groups: dict[int, str] = {}
    params: list[tuple[int, str, int, bytes]] = []
    pos = start + 4
    end = min(len(raw), start + 512 * max(1, raw[start + 2]))
    try:
        while pos + 4 <= end:
            n_chars, group_id = abs(_int8(raw[pos])), _int8(raw[pos + 1])
            if n_chars == 0 or group_id == 0:
                break
            name = raw[pos + 2 : pos + 2 + n_chars].decode("ascii", errors="replace").upper()
            q = pos + 2 + n_chars
            offset = int(np.frombuffer(raw[q : q + 2], dtype=f"{endian}i2")[0])
            if group_id < 0:
                groups[-group_id] = name
            else:
                kind, n_dims = _int8(raw[q + 2]), raw[q + 3]
                if n_dims == 0 and kind in (1, 2, 4):
                    params.append((group_id, name, kind, raw[q + 4 : q + 4 + kind]))
            if offset <= 0:
                break
            pos = q + offset
    except (IndexError, ValueError):
        return {}
    out: dict[tuple[str, str], float] = {}
    for group_id, name, kind, data in params:
        if group_id not in groups or len(data) != kind:
            continue
        if kind == 4:
            value = as_float(data)
        elif kind == 2:  # FRAMES > 32767 is stored unsigned
            value = float(np.frombuffer(data, dtype=f"{endian}u2")[0])
        else:
            value = float(data[0])
        out[(groups[group_id], name)] = value
    return out


def _int8(byte: int) -> int:
    return byte - 256 if byte > 127 else byte


def _c3d_truncation(path: Path, *, n_frames_read: int) -> str | None:
    """Why a C3D file holds fewer frames than it declares, or ``None``.

    Declared: ``POINT:LONG_FRAMES`` if present, else ``POINT:FRAMES`` (a 16-bit count: 65535 means "at least
    65535" for longer recordings, as ezc3d writes them). Besides, a data section that ends inside a frame (not
    on a 512-byte block boundary, where padding may follow) is cut.
    """
    raw = path.read_bytes()
    params = _c3d_parameters(raw[: 512 * 256])
    declared = params.get(("POINT", "LONG_FRAMES")) or params.get(("POINT", "FRAMES"))
    if declared is not None and math.isfinite(declared) and declared > 0:
        n_declared = int(round(declared))
        at_least = n_declared == 65535 and ("POINT", "LONG_FRAMES") not in params
        if n_frames_read < n_declared:
            return (
                f"the file declares {'at least ' if at_least else ''}{n_declared} frames (POINT:FRAMES) but "
                f"holds {n_frames_read} ({100.0 * n_frames_read / n_declared:.3g} %)"
            )
    scale = params.get(("POINT", "SCALE"))
    start = params.get(("POINT", "DATA_START"))
    n_points = params.get(("POINT", "USED"), 0.0)
    n_analog = params.get(("ANALOG", "USED"), 0.0)
    point_rate, analog_rate = params.get(("POINT", "RATE")), params.get(("ANALOG", "RATE"))
    if None in (scale, start, point_rate, analog_rate) or not point_rate:
        return None
    assert scale is not None and start is not None and point_rate and analog_rate is not None
    per_frame = max(1, int(round(analog_rate / point_rate))) if n_analog else 0
    frame_bytes = (4 * int(n_points) + per_frame * int(n_analog)) * (4 if scale < 0 else 2)
    data_bytes = len(raw) - (int(start) - 1) * 512
    if frame_bytes > 0 and data_bytes % frame_bytes and len(raw) % 512:
        return (
            f"the data section ends inside a frame ({data_bytes % frame_bytes} of {frame_bytes} bytes of the "
            f"frame after frame {data_bytes // frame_bytes}): the file was cut"
        )
    return None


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
                f"channel {problem} in the analog labels; labels are: {names_excerpt(labels)}",
                file=path,
                column=name,
            )
    if data.shape[1] == 0:
        raise InputError("has no analog samples", file=path)
    point_rate = float(np.asarray(c3d["parameters"]["POINT"]["RATE"]["value"]).ravel()[0])
    per_frame = max(1, int(round(rate / point_rate))) if point_rate > 0 else 1
    truncated = _c3d_truncation(path, n_frames_read=data.shape[1] // per_frame)
    if truncated is not None:
        raise InputError(f"truncated C3D file: {truncated}; re-export the complete recording", file=path)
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


# ----------------------------------------------------------------------------------------------------------
# MATLAB MAT-files
# ----------------------------------------------------------------------------------------------------------
_V73_ADVICE = (
    "is a MATLAB v7.3 MAT-file (HDF5-based), which emgsim cannot read (it needs h5py, not installed); "
    "re-save it in MATLAB as a v7 file, e.g. save(f, '-v7') or save(f, 'data', '-v7') (v7 holds vectors "
    "of up to 2 GB), or export the channels as a csv table (format csv)"
)


def _mat_describe(value: object) -> str:
    """A short description of a loaded MAT variable, for error messages and the list of variables."""
    if isinstance(value, dict):
        return f"struct with fields {', '.join(map(str, value)) or '(none)'}"
    if isinstance(value, str):
        return "text"
    if isinstance(value, list):
        return f"cell array or struct array of {len(value)} elements"
    if isinstance(value, np.ndarray):
        if value.dtype.kind in "iuf":
            if value.ndim == 0:
                return "numeric scalar"
            if value.ndim == 1:
                return f"{value.size} values"
            return f"{'x'.join(map(str, value.shape))} array"
        if value.dtype.kind == "c":
            return f"complex {'x'.join(map(str, value.shape))} array"
        if value.dtype.kind == "b":
            return f"logical {'x'.join(map(str, value.shape))} array"
        return f"{value.dtype} array"
    if isinstance(value, bool):
        return "logical scalar"
    if isinstance(value, numbers.Number):
        return "numeric scalar"
    return f"MATLAB object of type {type(value).__name__} (e.g. a table or timetable)"


def _mat_variables(variables: Mapping[str, object], prefix: str = "") -> list[str]:
    """Every variable and struct field as ``path (description)``, depth first."""
    found: list[str] = []
    for name, value in variables.items():
        path = f"{prefix}{name}"
        if isinstance(value, dict) and value:
            found.extend(_mat_variables(value, prefix=f"{path}."))
        else:
            found.append(f"{path} ({_mat_describe(value)})")
    return found


def _mat_lookup(variables: Mapping[str, object], name: str) -> tuple[bool, object]:
    """``(True, value)`` of the variable or ``struct.field`` path ``name``, ``(False, None)`` if absent."""
    node: object = variables
    for part in name.split("."):
        if not isinstance(node, dict) or part not in node:
            return False, None
        node = node[part]
    return True, node


def _mat_stated_rates(
    variables: Mapping[str, object], wanted: Sequence[str]
) -> tuple[dict[str, float], dict[str, np.ndarray]]:
    """The rate variables (:data:`MAT_RATE_NAMES`, numeric scalars) and time vectors (:func:`time_unit`
    names, 1-D numeric, in seconds) at the top level and in every struct that holds a ``wanted`` channel."""
    places = {""} | {name.rsplit(".", 1)[0] + "." for name in wanted if "." in name}
    rates: dict[str, float] = {}
    times: dict[str, np.ndarray] = {}
    for place in sorted(places):
        present, node = (True, variables) if not place else _mat_lookup(variables, place[:-1])
        if not (present and isinstance(node, dict)):
            continue
        for key, value in node.items():
            name = f"{place}{key}"
            if name in wanted or not isinstance(key, str):
                continue
            if key.lower() in MAT_RATE_NAMES:
                if isinstance(value, numbers.Real) and not isinstance(value, bool):
                    rates[name] = float(value)
                elif isinstance(value, np.ndarray) and value.dtype.kind in "iuf" and value.size == 1:
                    rates[name] = float(value.ravel()[0])
            elif (unit := time_unit(key)) is not None:
                if isinstance(value, np.ndarray) and value.dtype.kind in "iuf" and value.ndim == 1:
                    times[name] = np.asarray(value, dtype=np.float64) * unit
    return rates, times


def _read_mat(
    path: Path,
    *,
    wanted: Sequence[str],
    stated: tuple[dict[str, float], dict[str, np.ndarray]] | None = None,
) -> dict[str, np.ndarray]:
    """Read the ``wanted`` variables / ``struct.field`` paths of a MAT-file (v4-v7) as float64 vectors;
    ``stated`` (if given) is filled with the file's rate variables and time vectors
    (:func:`_mat_stated_rates`)."""
    import scipy.io

    with path.open("rb") as handle:
        head = handle.read(520)
    if head.startswith(_HDF5_SIGNATURE) or head[512:520] == _HDF5_SIGNATURE or head[:10] == b"MATLAB 7.3":
        raise InputError(_V73_ADVICE, file=path)
    try:
        contents = scipy.io.loadmat(str(path), squeeze_me=True, simplify_cells=True)
    except NotImplementedError:  # scipy: "Please use HDF reader for matlab v7.3 files"
        raise InputError(_V73_ADVICE, file=path) from None
    except Exception as exc:  # scipy raises ValueError, TypeError, IndexError ... on a damaged file
        raise InputError(f"cannot be read as a MATLAB MAT-file (v4 to v7): {exc}", file=path) from None
    variables = {k: v for k, v in contents.items() if not k.startswith("__")}
    out: dict[str, np.ndarray] = {}
    for name in wanted:
        present, value = _mat_lookup(variables, name)
        if not present:
            listing = "; ".join(_mat_variables(variables)) or "no variables"
            raise InputError(
                f"variable {name!r} not found (a top-level variable or a struct.field path is expected); "
                f"the file holds: {listing}",
                file=path,
                column=name,
            )
        if not (isinstance(value, np.ndarray) and value.dtype.kind in "iuf" and value.ndim == 1):
            raise InputError(
                f"variable {name!r} is a {_mat_describe(value)}; expected a 1-D numeric vector (one channel "
                f"per variable or struct field)",
                file=path,
                column=name,
            )
        if value.size == 0:
            raise InputError(f"variable {name!r} is empty", file=path, column=name)
        out[name] = np.asarray(value, dtype=np.float64).copy()
    if stated is not None:
        rates, times = _mat_stated_rates(variables, wanted)
        stated[0].update(rates)
        stated[1].update(times)
    return out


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


def _check_limits(
    angle_plausible_deg: Sequence[float] | None, emg_plausible_max_mv: float | None
) -> tuple[tuple[float, float] | None, float | None]:
    """Validate the plausibility limits (``None``: not checked)."""
    angle_limits = None
    if angle_plausible_deg is not None:
        bounds = list(angle_plausible_deg)
        if not (
            len(bounds) == 2
            and all(
                isinstance(b, numbers.Real) and not isinstance(b, bool) and math.isfinite(b) for b in bounds
            )
            and bounds[0] < bounds[1]
        ):
            raise ConfigError(
                f"angle_plausible_deg must be two finite numbers [low, high] with low < high, got "
                f"{angle_plausible_deg!r}"
            )
        angle_limits = (float(bounds[0]), float(bounds[1]))
    if emg_plausible_max_mv is not None and not (
        isinstance(emg_plausible_max_mv, numbers.Real)
        and not isinstance(emg_plausible_max_mv, bool)
        and math.isfinite(emg_plausible_max_mv)
        and emg_plausible_max_mv > 0
    ):
        raise ConfigError(f"emg_plausible_max_mv must be a finite number > 0, got {emg_plausible_max_mv!r}")
    return angle_limits, None if emg_plausible_max_mv is None else float(emg_plausible_max_mv)


def reader_options(io: Mapping[str, Any]) -> dict[str, Any]:
    """The keyword arguments of :func:`read_trial` / :func:`read_participant` from the config's ``io`` block.

    Args:
        io: ``config_block(config, "io")`` (every default filled in from the config schema).

    Returns:
        ``max_gap_samples``, ``angle_plausible_deg`` and ``emg_plausible_max_mv``.
    """
    return {
        "max_gap_samples": int(io["max_gap_samples"]),
        "angle_plausible_deg": tuple(float(v) for v in io["angle_plausible_deg"]),
        "emg_plausible_max_mv": float(io["emg_plausible_max_mv"]),
    }


def _line_of(first_line: int | None, sample: int) -> int | None:
    return None if first_line is None else first_line + sample


def _slow_prefix(
    values: np.ndarray,
    *,
    channel: str,
    declared_hz: float | None,
    spec: ParticipantSpec,
    n_rows: int,
    file: Path,
    first_line: int | None,
) -> tuple[np.ndarray, float]:
    """The values of a slower channel before its trailing empty block, checked against the rate; and the
    rate (inferred for ``auto``)."""
    fs = spec.sampling_rate_hz
    present = ~np.isnan(values)
    if not present.any():
        raise InputError(
            "is listed in channel_rates but holds no values (every field is empty or NaN)",
            file=file,
            channel=channel,
        )
    n_found = int(np.flatnonzero(present)[-1]) + 1
    if declared_hz is None:
        rate = float(round(fs * n_found / n_rows))
        if rate <= 0:
            raise InputError(
                f"channel_rates says {AUTO_RATE}, but {n_found} value(s) beside {n_rows} rows at {fs:g} Hz "
                f"imply a rate below 0.5 Hz; give the rate in Hz",
                file=file,
                channel=channel,
            )
    else:
        rate = declared_hz
    expected = int(math.floor((n_rows - 1) * rate / fs + 1e-9)) + 1
    how = "inferred" if declared_hz is None else "declared"
    what = f"at the {how} {rate:g} Hz beside {n_rows} rows at sampling_rate_hz={fs:g} Hz"
    if abs(n_found - expected) <= 1:
        return values[:n_found], rate
    if n_found > expected + 1:
        window = np.flatnonzero(~present[expected - 1 : expected + 2])
        if window.size:  # the empty block starts where the rate says the channel ends: stray values after it
            block = expected - 1 + int(window[0])
            stray = block + int(np.flatnonzero(present[block:])[0])
            raise InputError(
                f"value {float(values[stray]):g} after the channel's empty block: {what} the channel holds "
                f"{expected} +/- 1 values in its first rows (its empty block starts at sample {block}) and "
                f"must be empty after them",
                file=file,
                channel=channel,
                sample=stray,
                line=_line_of(first_line, stray),
            )
    implied = fs * n_found / n_rows
    raise InputError(
        f"has {n_found} values before its trailing empty block, but {what} it should have {expected} +/- 1; "
        f"{n_found} values imply about {implied:.4g} Hz: check channel_rates (and sampling_rate_hz)",
        file=file,
        channel=channel,
    )


def _to_emg_clock(values: np.ndarray, *, rate_hz: float, sampling_rate_hz: float, n_keep: int) -> np.ndarray:
    """A smooth slow signal (samples at ``k / rate_hz``) at ``i / sampling_rate_hz``, ``i < n_keep``."""
    from scipy.interpolate import CubicSpline  # imported here: only mixed-rate trials need it

    t_slow = np.arange(values.size) / rate_hz
    t = np.minimum(np.arange(n_keep) / sampling_rate_hz, t_slow[-1])  # never extrapolate by rounding
    return np.asarray(CubicSpline(t_slow, values)(t), dtype=np.float64)


def _angle_to_deg(values: np.ndarray, spec: ParticipantSpec, *, file: Path) -> np.ndarray:
    """Recorded angle values in degrees with flexion positive (unit or calibration, then ``angle_sign``)."""
    if spec.angle_unit == "rad":
        in_deg = values * _RAD_TO_DEG
    elif spec.angle_unit == "raw":
        if spec.angle_calibration is None:
            raise InputError(
                "angle_unit raw needs angle_calibration", file=file, participant=spec.participant_id
            )
        in_deg = spec.angle_calibration.to_deg(values)
    else:
        in_deg = values
    return in_deg * float(spec.angle_sign)


def _check_angle(
    deg: np.ndarray,
    raw: np.ndarray,
    *,
    limits: tuple[float, float],
    spec: ParticipantSpec,
    channel: str,
    rate_hz: float,
    file: Path,
    first_line: int | None,
) -> None:
    """The angle in degrees must lie within ``limits`` (elbow anatomy): else a wrong unit in the sheet."""
    low, high = limits
    outside = np.flatnonzero((deg < low) | (deg > high))
    if not outside.size:
        return
    i = int(outside[0])
    unit = f"angle_unit {spec.angle_unit}"
    if spec.angle_calibration is not None:
        cal = spec.angle_calibration
        unit += (
            f", angle_calibration {cal.text!r} (deg = {cal.scale_deg_per_unit:.6g} x value "
            f"{cal.offset_deg:+.6g})"
        )
    hints = []
    if spec.angle_unit != "raw" and float(np.max(np.abs(raw))) > 2 * max(abs(low), abs(high)):
        hints.append(
            "values this large look like raw ADC counts or volts: "
            "set angle_unit raw and give angle_calibration"
        )
    if low <= -float(np.max(deg)) and -float(np.min(deg)) <= high:
        hints.append("the angle would be plausible with the opposite sign: is angle_sign wrong?")
    at_rate = (
        "" if rate_hz == spec.sampling_rate_hz else f"; sample {i} of the channel's {rate_hz:g} Hz samples"
    )
    raise InputError(
        f"elbow angle {deg[i]:.6g} deg (file value {raw[i]:.6g}; {unit}, angle_sign {spec.angle_sign}"
        f"{at_rate}) is outside io.angle_plausible_deg [{low:g}, {high:g}]; {outside.size} of "
        f"{deg.size} samples are outside, the angle ranges {np.min(deg):.6g} to {np.max(deg):.6g} deg. "
        f"Check angle_unit, angle_calibration and angle_sign in the participants sheet"
        + "".join(f"; {h}" for h in hints),
        file=file,
        channel=channel,
        sample=i,
        line=_line_of(first_line, i),
    )


def _check_emg(
    mv: np.ndarray,
    *,
    limit_mv: float,
    spec: ParticipantSpec,
    channel: str,
    file: Path,
    first_line: int | None,
) -> None:
    """The EMG in mV must stay within +/- ``limit_mv``: else ``emg_scale_to_mv`` is wrong."""
    magnitude = np.abs(mv)
    i = int(np.argmax(magnitude))
    if magnitude[i] <= limit_mv:
        return
    n_above = int(np.count_nonzero(magnitude > limit_mv))
    raise InputError(
        f"|EMG| reaches {magnitude[i]:.6g} mV (file value {mv[i] / spec.emg_scale_to_mv:.6g} x "
        f"emg_scale_to_mv {spec.emg_scale_to_mv:g}), above io.emg_plausible_max_mv={limit_mv:g} mV in "
        f"{n_above} of {mv.size} samples; surface EMG rarely exceeds ~5 mV (De Luca 1997). Check "
        f"emg_scale_to_mv in the participants sheet: a file in microvolts needs 0.001, ADC counts need the "
        f"millivolts per count",
        file=file,
        channel=channel,
        sample=i,
        line=_line_of(first_line, i),
    )


def _read_columns(
    spec: ParticipantSpec, path: Path, wanted: Sequence[str]
) -> tuple[dict[str, np.ndarray], int | None, int, dict[str, float], dict[str, np.ndarray]]:
    """The ``wanted`` channels of a trial file, the text line of sample 0, the trailing empty rows, and the
    rates the file states: rate variables (MAT) and time columns (text, MAT) in seconds."""
    rates: dict[str, float] = {}
    times: dict[str, np.ndarray] = {}
    if spec.format == "c3d":
        angle = None if spec.angle_channel is None else (spec.angle_channel, spec.angle_unit)
        columns = _read_c3d(path, sampling_rate_hz=spec.sampling_rate_hz, wanted=wanted, angle=angle)
        return columns, None, 0, rates, times
    if spec.format == "mat":
        return _read_mat(path, wanted=wanted, stated=(rates, times)), None, 0, rates, times
    if spec.format == "delimited":
        assert spec.delimiter is not None and spec.columns is not None  # guaranteed by participant_spec
        delimiter, names = spec.delimiter, spec.columns
    else:
        delimiter, names = _HEADER_DELIMITERS[spec.format], None
    columns, first_line, trailing = _read_text_table(
        path, delimiter=delimiter, names=names, wanted=wanted, time_candidates=times
    )
    return columns, first_line, trailing, rates, times


def _check_stated_rates(
    rates: Mapping[str, float],
    times: Mapping[str, np.ndarray],
    *,
    n_rows: int,
    spec: ParticipantSpec,
    file: Path,
) -> tuple[str | None, float | None]:
    """Check every rate the file states against the sheet's ``sampling_rate_hz``: MAT rate variables (within
    :data:`RATE_TOLERANCE`) and time columns (:func:`_check_time_column`). Returns the first time column
    used and the rate it implies, or ``(None, None)``."""
    fs = spec.sampling_rate_hz
    for name, rate in rates.items():
        if not (math.isfinite(rate) and abs(rate - fs) <= RATE_TOLERANCE * fs):
            raise InputError(
                f"the file states a sampling rate of {rate:g} Hz but the participants sheet says "
                f"sampling_rate_hz={fs:g} (tolerance {100.0 * RATE_TOLERANCE:g} %): correct "
                f"sampling_rate_hz in the sheet",
                file=file,
                participant=spec.participant_id,
                column=name,
            )
    used: tuple[str | None, float | None] = (None, None)
    for name, seconds in times.items():
        implied = _check_time_column(seconds, name=name, n_rows=n_rows, spec=spec, file=file)
        if implied is not None and used[0] is None:
            used = (name, implied)
    return used


def _rate_hint(values: np.ndarray, channel: str, spec: ParticipantSpec) -> str:
    """Advice for a non-EMG channel ending in a long empty block: it may be a slower channel."""
    if (
        spec.format not in ("csv", "tsv", "delimited", "mat")
        or channel in spec.channels.values()
        or values.size < 4
        or not np.isnan(values[-2:]).all()
    ):
        return ""
    return (
        f"; if {channel!r} was logged at a lower rate than sampling_rate_hz (values only in its first rows), "
        f"declare its rate in the sheet's channel_rates, e.g. '{channel}=50'"
    )


def read_trial(
    row: Mapping[str, object] | ParticipantSpec,
    path: Path,
    *,
    max_gap_samples: int,
    muscles: Sequence[str] = MUSCLES,
    angle_plausible_deg: Sequence[float] | None = None,
    emg_plausible_max_mv: float | None = None,
) -> Recording:
    """Read one raw trial file of a participant.

    Args:
        row: The participant's sheet row (text cells; validated here) or its :class:`ParticipantSpec`.
        path: The trial file.
        max_gap_samples: Longest run of missing samples (samples of the channel's own rate) that is linearly
            interpolated.
        muscles: Model muscles; those without a channel are reported in ``absent_muscles``.
        angle_plausible_deg: ``[low, high]``: every angle sample after the conversion to degrees must lie in
            it (config ``io.angle_plausible_deg``); ``None``: not checked.
        emg_plausible_max_mv: Largest plausible ``|EMG|`` in mV after ``emg_scale_to_mv`` (config
            ``io.emg_plausible_max_mv``); ``None``: not checked. :func:`reader_options` gives all three
            settings from the config.

    Returns:
        The recording: EMG multiplied by ``emg_scale_to_mv`` (mV), the angle converted to degrees (unit or
        calibration) and multiplied by ``angle_sign`` (flexion positive), slower channels checked and put on
        the EMG clock, gaps filled; trimmed rows and samples counted.

    Raises:
        InputError: missing file, wrong field count, text in a numeric column, missing channel or variable,
            gap too long or at the trial's edge, a slow channel whose length disagrees with its rate or with
            values after its empty block, an implausible angle or EMG amplitude, a time column or MAT rate
            variable that disagrees with ``sampling_rate_hz`` (:data:`RATE_TOLERANCE`), C3D rate mismatch, a
            truncated C3D file, MAT v7.3, ... naming the file and the line/channel/sample.
        ConfigError: ``max_gap_samples`` is not an integer >= 0, or a plausibility limit is invalid.
    """
    _check_max_gap(max_gap_samples)
    angle_limits, emg_limit = _check_limits(angle_plausible_deg, emg_plausible_max_mv)
    spec = _as_spec(row, muscles=muscles)
    path = Path(path)
    if not path.is_file():
        raise InputError(f"trial file not found (participant {spec.participant_id})", file=path)
    if spec.format == "c3d" and spec.channel_rates:
        raise InputError(
            "channel_rates is not supported for format c3d (its analog channels share one ANALOG:RATE)",
            file=path,
            participant=spec.participant_id,
            column="channel_rates",
        )
    used = list(spec.channels.values()) + ([spec.angle_channel] if spec.angle_channel else [])
    wanted = list(dict.fromkeys(used + list(spec.channel_rates)))
    columns, first_line, trailing_empty_rows, stated_rates, time_columns = _read_columns(spec, path, wanted)
    fs = spec.sampling_rate_hz

    lengths = {channel: columns[channel].size for channel in spec.channels.values()}
    if len(set(lengths.values())) > 1:
        listing = ", ".join(f"{channel} {n}" for channel, n in lengths.items())
        raise InputError(
            f"the EMG channels have different lengths ({listing} samples); every EMG channel is at "
            f"sampling_rate_hz={fs:g} Hz and must have the same number of samples",
            file=path,
        )
    n_rows = next(iter(lengths.values()))
    if n_rows < 2:
        raise InputError("trial has fewer than 2 samples", file=path)
    time_column, time_rate = _check_stated_rates(
        stated_rates, time_columns, n_rows=n_rows, spec=spec, file=path
    )

    # Slower channels (sheet channel_rates): check their length, remember their samples.
    slow: dict[str, tuple[np.ndarray, float]] = {}
    slow_channels: dict[str, SlowChannel] = {}
    n_keep = n_rows
    for channel, declared in spec.channel_rates.items():
        values = columns[channel]
        signal = ANGLE if channel == spec.angle_channel else None
        if declared is not None and math.isclose(declared, fs, rel_tol=1e-9):
            prefix, rate = values, fs
        else:
            prefix, rate = _slow_prefix(
                values,
                channel=channel,
                declared_hz=declared,
                spec=spec,
                n_rows=n_rows,
                file=path,
                first_line=first_line,
            )
        at_clock = math.isclose(rate, fs, rel_tol=1e-9)
        if signal is not None and not at_clock:
            slow[channel] = (prefix, rate)
            if prefix.size < 2:
                raise InputError(
                    f"slow channel has {prefix.size} sample; at least 2 are needed",
                    file=path,
                    channel=channel,
                )
            n_keep = min(n_keep, int(math.floor((prefix.size - 1) * fs / rate + 1e-9)) + 1)
        slow_channels[channel] = SlowChannel(
            channel=channel,
            signal=signal,
            rate_hz=rate,
            rate_inferred=declared is None,
            n_samples=int(prefix.size),
            n_empty_after=int(values.size - prefix.size),
            resampling=SPLINE_METHOD if signal is not None and not at_clock else "none",
        )
    if spec.angle_channel is not None and spec.angle_channel not in slow:
        size = columns[spec.angle_channel].size
        if size != n_rows:
            raise InputError(
                f"has {size} samples but the EMG channels have {n_rows}; channels of different lengths need "
                f"their rate in the sheet's channel_rates (e.g. '{spec.angle_channel}=50')",
                file=path,
                channel=spec.angle_channel,
            )

    def fill(values: np.ndarray, channel: str) -> tuple[np.ndarray, ChannelGaps]:
        return _fill_channel(
            values,
            channel=channel,
            file=path,
            max_gap_samples=max_gap_samples,
            first_line=first_line,
            end_hint=_rate_hint(values, channel, spec),
        )

    gap_channels: dict[str, ChannelGaps] = {}
    emg_mv: dict[str, np.ndarray] = {}
    for muscle, channel in spec.channels.items():
        filled, gaps = fill(columns[channel][:n_keep], channel)
        mv = filled * spec.emg_scale_to_mv
        if emg_limit is not None:
            _check_emg(mv, limit_mv=emg_limit, spec=spec, channel=channel, file=path, first_line=first_line)
        emg_mv[muscle] = _read_only(mv)
        gap_channels[muscle] = gaps
    angle_deg = None
    if spec.angle_channel is not None:
        channel = spec.angle_channel
        raw, rate = slow.get(channel, (columns[channel][:n_keep], fs))
        filled, gaps = fill(raw, channel)
        deg = _angle_to_deg(filled, spec, file=path)
        if angle_limits is not None:
            _check_angle(
                deg,
                filled,
                limits=angle_limits,
                spec=spec,
                channel=channel,
                rate_hz=rate,
                file=path,
                first_line=first_line,
            )
        if channel in slow:
            deg = _to_emg_clock(deg, rate_hz=rate, sampling_rate_hz=fs, n_keep=n_keep)
        angle_deg = _read_only(deg)
        gap_channels[ANGLE] = gaps
    return Recording(
        participant_id=spec.participant_id,
        trial=path.stem,
        path=path,
        sampling_rate_hz=fs,
        emg_mv=emg_mv,
        angle_deg=angle_deg,
        absent_muscles=tuple(m for m in muscles if m not in spec.channels),
        trailing_empty_rows=int(trailing_empty_rows),
        trimmed_end_samples=int(n_rows - n_keep),
        slow_channels=slow_channels,
        gaps=GapReport(max_gap_samples=int(max_gap_samples), channels=gap_channels),
        time_column=time_column,
        time_column_rate_hz=time_rate,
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
    angle_plausible_deg: Sequence[float] | None = None,
    emg_plausible_max_mv: float | None = None,
) -> list[Recording]:
    """Read every trial of one participant, in the order of the sheet's ``trials`` column.

    Args:
        row: The participant's sheet row or :class:`ParticipantSpec`.
        root: Directory the trial paths are relative to (the repository root).
        max_gap_samples: Longest run of missing samples (samples) that is linearly interpolated.
        muscles: Model muscles.
        angle_plausible_deg: Plausible angle range in degrees, or ``None`` (see :func:`read_trial`).
        emg_plausible_max_mv: Largest plausible ``|EMG|`` in mV, or ``None`` (see :func:`read_trial`).

    Returns:
        One :class:`Recording` per trial.

    Raises:
        InputError, ConfigError: as :func:`read_trial`.
    """
    spec = _as_spec(row, muscles=muscles)
    return [
        read_trial(
            spec,
            Path(root) / trial,
            max_gap_samples=max_gap_samples,
            muscles=muscles,
            angle_plausible_deg=angle_plausible_deg,
            emg_plausible_max_mv=emg_plausible_max_mv,
        )
        for trial in spec.trials
    ]
