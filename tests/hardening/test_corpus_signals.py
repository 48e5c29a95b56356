"""Bad-input corpus, signal part (issue 16, items 2, 3 and the signal part of 6).

Every case works on a tmp copy of a committed trial (``data/raw``) or lab fixture (``tests/fixtures``), made
defective in one way, and runs only the stage that must judge it, in process:
:func:`emgsim.emg.readers.read_trial` for the reader's cases,
:func:`emgsim.pipeline.preprocess.preprocess_step` (the rule ``preprocess``; its QC figure, two thirds of its
time and no part of any check here, is stubbed) for the rest. Each case has one of the issue's two classes:

``error``
    "clear error, nothing trusted wrongly": an :class:`~emgsim.errors.EmgsimError` (never a traceback of
    another type) whose message names the file and the field (column, channel, muscle or config key), and
    nothing is written.
``accepted``
    "accepted and correct": the input is read (and preprocessed) and a check of the result holds, e.g. a
    2x wrong rate without a time column is accepted but every cycle is flagged and the trial fails screening.

The kinds that held up before issue 16 (empty, header only, ragged rows, non-numeric, NaN/Inf, binary, UTF-16,
Latin-1, duplicate columns, broken C3D) are kept here on a real trial; their finer variants on constructed
tables stay in ``tests/test_io.py`` (e.g. ``test_other_text_in_numeric_column``,
``test_gap_at_trial_edge_is_an_error``, ``test_c3d_rate_mismatch_and_missing_label``) and
``tests/test_lab_exports.py`` (mixed rates, MAT files).
"""

from __future__ import annotations

import copy
import csv
import json
import re
import shutil
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pytest
import yaml

from emgsim import MUSCLES
from emgsim.config import config_block
from emgsim.datafiles import read_parquet
from emgsim.emg import readers
from emgsim.errors import ConfigError, EmgsimError, InputError, PreprocessingError
from emgsim.pipeline.preprocess import preprocess_step
from emgsim.study import screening as sc

REPO = Path(__file__).resolve().parents[2]
P01_TRIAL = REPO / "data" / "raw" / "P01" / "trial01.csv"
P05_TRIAL = REPO / "data" / "raw" / "P05" / "trial01.c3d"
LAB_MAT = REPO / "tests" / "fixtures" / "lab_exports" / "emg_only.mat"
SHORT_ROWS = 4000  # 2 s of P01 trial01: enough for every reader case


# ----------------------------------------------------------------------------------------------------------
# Helpers (this module's own: the other corpus modules keep theirs)
# ----------------------------------------------------------------------------------------------------------
def _sheet() -> dict[str, dict[str, str]]:
    with (REPO / "config" / "participants.tsv").open(newline="") as handle:
        return {row["participant_id"]: dict(row) for row in csv.DictReader(handle, delimiter="\t")}


SHEET = _sheet()
CONFIG: dict[str, Any] = yaml.safe_load((REPO / "config" / "config.yaml").read_text())


@dataclass
class Case:
    """One corpus case: ``make(tmp) -> (row, file)`` builds the input; ``stage`` is ``read`` or
    ``preprocess``; an ``error`` case lists fragments its message must hold (file name always), an
    ``accepted`` case has a ``check(result)``."""

    id: str
    kind: str  # what is wrong with the input (the words)
    make: Callable[[Path], tuple[dict[str, str], Path]]
    stage: str = "read"
    expect: str = "error"
    error: type[EmgsimError] = EmgsimError
    fragments: tuple[str, ...] = ()
    check: Callable[[Any], None] | None = None
    config: Callable[[dict[str, Any]], None] | None = None
    read_kwargs: dict[str, Any] = field(default_factory=dict)


_P01: dict[str, pd.DataFrame] = {}


def _p01_table() -> pd.DataFrame:
    """P01 trial01 as written (every column as text, so a copy keeps the committed digits), read once."""
    if "t" not in _P01:
        _P01["t"] = pd.read_csv(P01_TRIAL, dtype=str, keep_default_na=False)
    return _P01["t"].copy()


def _csv(tmp: Path, table: pd.DataFrame, *, name: str = "trial01.csv") -> Path:
    path = tmp / "data" / "raw" / "P01" / name
    path.parent.mkdir(parents=True, exist_ok=True)
    table.to_csv(path, index=False)
    return path


def _p01_row(path: Path, **overrides: str) -> dict[str, str]:
    row = dict(SHEET["P01"], trials=path.relative_to(path.parents[3]).as_posix())
    row.update(overrides)
    return row


def p01_copy(
    edit: Callable[[pd.DataFrame], pd.DataFrame] | None = None, *, short: bool = True, **overrides: str
) -> Callable[[Path], tuple[dict[str, str], Path]]:
    """A maker: P01 trial01 (its first :data:`SHORT_ROWS` rows, or all), edited, with sheet overrides."""

    def make(tmp: Path) -> tuple[dict[str, str], Path]:
        table = _p01_table()
        if short:
            table = table.iloc[:SHORT_ROWS].copy()
        if edit is not None:
            table = edit(table)
        path = _csv(tmp, table)
        return _p01_row(path, **overrides), path

    return make


def p01_bytes(
    transform: Callable[[bytes], bytes], **overrides: str
) -> Callable[[Path], tuple[dict[str, str], Path]]:
    """A maker: the bytes of P01 trial01's first rows, transformed (encodings, garbage, cuts)."""

    def make(tmp: Path) -> tuple[dict[str, str], Path]:
        lines = P01_TRIAL.read_bytes().split(b"\n")[: SHORT_ROWS + 1]
        path = tmp / "data" / "raw" / "P01" / "trial01.csv"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(transform(b"\n".join(lines) + b"\n"))
        return _p01_row(path, **overrides), path

    return make


def _second_row_biceps(replacement: bytes) -> Callable[[bytes], bytes]:
    """A transform: the Biceps cell of P01 trial01's second data row (line 3, time 0.0005 s) and its comma
    replaced by ``replacement`` (``b""`` drops the field), whatever value the committed cohort holds there."""

    def transform(b: bytes) -> bytes:
        out, n = re.subn(rb"\n0\.0005,[^,\n]*,", b"\n0.0005," + replacement, b, count=1)
        assert n == 1, "P01 trial01 has no data row at 0.0005 s"
        return out

    return transform


def c3d_copy(cut: Callable[[bytes], bytes] | None = None) -> Callable[[Path], tuple[dict[str, str], Path]]:
    """A maker: P05 trial01 (a real C3D file), cut by ``cut``."""

    def make(tmp: Path) -> tuple[dict[str, str], Path]:
        path = tmp / "data" / "raw" / "P05" / "trial01.c3d"
        path.parent.mkdir(parents=True)
        raw = P05_TRIAL.read_bytes()
        path.write_bytes(raw if cut is None else cut(raw))
        return dict(SHEET["P05"], trials="data/raw/P05/trial01.c3d"), path

    return make


def mat_copy(**overrides: str) -> Callable[[Path], tuple[dict[str, str], Path]]:
    """A maker: the EMG-only lab MAT fixture (struct ``data`` with ``data.fs = 2000``)."""

    def make(tmp: Path) -> tuple[dict[str, str], Path]:
        path = tmp / "data" / "raw" / "LAB02" / "trial01.mat"
        path.parent.mkdir(parents=True)
        shutil.copy(LAB_MAT, path)
        row = {
            "participant_id": "LAB02",
            "sex": "M",
            "trials": "data/raw/LAB02/trial01.mat",
            "format": "mat",
            "sampling_rate_hz": "2000",
            "channels": "BIClong=data.Biceps;TRIlong=data.Triceps",
            "segmentation": "emg",
        }
        row.update(overrides)
        return row, path

    return make


def _set(column: str, row: int, value: str) -> Callable[[pd.DataFrame], pd.DataFrame]:
    def edit(t: pd.DataFrame) -> pd.DataFrame:
        t.loc[row, column] = value
        return t

    return edit


def _time_in_ms(t: pd.DataFrame) -> pd.DataFrame:
    t["time_s"] = [f"{1000.0 * float(v):.1f}" for v in t["time_s"]]
    return t.rename(columns={"time_s": "Time (ms)"})


def _time_rounded(t: pd.DataFrame) -> pd.DataFrame:
    t["time_s"] = [f"{float(v):.3f}" for v in t["time_s"]]  # 2000 Hz at 1 ms resolution: repeated stamps
    return t.rename(columns={"time_s": "t"})


def _shuffled_time(t: pd.DataFrame) -> pd.DataFrame:
    t["time_s"] = list(np.random.default_rng(0).permutation(t["time_s"].to_numpy()))
    return t


def _without_time(t: pd.DataFrame) -> pd.DataFrame:
    return t.drop(columns=["time_s"])


def _constant(column: str, value: str) -> Callable[[pd.DataFrame], pd.DataFrame]:
    def edit(t: pd.DataFrame) -> pd.DataFrame:
        t[column] = value
        return t.drop(columns=["time_s"]) if column == "time_s" else t

    return edit


def _duplicate_column(t: pd.DataFrame) -> pd.DataFrame:
    t.insert(2, "Biceps_EMG ", t["Biceps_EMG"])  # pandas keeps the trailing blank; the reader strips it
    return t


# ----------------------------------------------------------------------------------------------------------
# Checks of accepted cases
# ----------------------------------------------------------------------------------------------------------
def _time_column_is(name: str) -> Callable[[readers.Recording], None]:
    def check(rec: readers.Recording) -> None:
        assert rec.time_column == name
        assert rec.time_column_rate_hz == pytest.approx(2000.0, rel=1e-3)

    return check


def _no_time_column(rec: readers.Recording) -> None:
    assert rec.time_column is None and rec.sampling_rate_hz == 2000.0


def _interpolated(n: int) -> Callable[[readers.Recording], None]:
    """The committed trial's own dropped samples (empty fields of the used channels) plus ``n``."""

    def check(rec: readers.Recording) -> None:
        table = _p01_table().iloc[:SHORT_ROWS].drop(columns=["time_s"])
        committed = int((table == "").to_numpy().sum())
        assert rec.gaps.interpolated_samples == committed + n

    return check


def _assessed(result: dict[str, Any]) -> pd.DataFrame:
    spec = sc.spec_from_config(config_block(CONFIG, "screening"), joint_range_deg=None)
    return pd.DataFrame(sc.assess_metrics(sc.read_metrics(result["metrics"]), spec=spec))


def _all_cycles_flagged(result: dict[str, Any]) -> None:
    cycles = pd.read_csv(result["cycles"], sep="\t", keep_default_na=False)
    assert len(cycles) >= 8 and not cycles["plausible"].any(), cycles[["duration_s", "plausible"]]
    assert cycles["implausible_reason"].str.contains("outside [1.5, 4] s", regex=False).all()
    table = _assessed(result)
    row = table[table["criterion"] == "implausible_cycle_frac"].iloc[0]
    assert (row["value"], row["status"]) == (1.0, "fail")


def _activations_in_unit_interval(result: dict[str, Any]) -> dict[str, Any]:
    act = read_parquet(result["activations"])[0]
    values = act[list(MUSCLES)].to_numpy()
    assert values.min() >= 0.0 and values.max() <= 1.0
    return json.loads(Path(result["report"]).read_text())


def _spike_fails_outlier_criterion(result: dict[str, Any]) -> None:
    report = _activations_in_unit_interval(result)
    assert report["negative_envelope_samples"]["BRA"] > 0  # undershoot next to the spike: clipped, counted
    assert report["negative_envelope_min"]["BRA"] < 0
    table = _assessed(result)
    failed = table[table["status"] == "fail"]
    assert set(zip(failed["muscle"], failed["criterion"], strict=True)) == {("BRA", "outlier_ratio")}
    note = failed["note"].iloc[0]
    assert "mV at sample 17000" in note, note


def _clean_is_in_unit_interval(result: dict[str, Any]) -> None:
    report = _activations_in_unit_interval(result)
    assert report["trials"][0]["time_column"] == "time_s"
    table = _assessed(result)
    assert not (table["status"] == "fail").any(), table[table["status"] == "fail"]
    outlier = table[table["criterion"] == "outlier_ratio"]["value"]
    assert outlier.max() < 0.5 * CONFIG["screening"]["outlier"]["max_outlier_ratio"]


def _loosest_limit(cfg: dict[str, Any]) -> None:
    cfg["io"]["emg_plausible_max_mv"] = 1000.0  # the loosest the schema allows (no config switches it off)


def _preprocess(key: str, value: float) -> Callable[[dict[str, Any]], None]:
    def edit(cfg: dict[str, Any]) -> None:
        cfg["preprocess"][key] = value

    return edit


def _cut_bytes(fraction: float) -> Callable[[bytes], bytes]:
    return lambda raw: raw[: int(len(raw) * fraction)]


def _cut_frames(fraction: float) -> Callable[[bytes], bytes]:
    """Cut P05 trial01 on a frame boundary (data from block 4, 5 float32 analog values per frame)."""
    start, frame = 3 * 512, 20
    return lambda raw: raw[: start + frame * int((len(raw) - start) // frame * fraction)]


# ----------------------------------------------------------------------------------------------------------
# The corpus
# ----------------------------------------------------------------------------------------------------------
CASES: list[Case] = [
    # --- kept: what held up before issue 16, on a real trial --------------------------------------------
    Case("empty_file", "empty file", p01_bytes(lambda b: b""), fragments=("file is empty",)),
    Case(
        "header_only",
        "header line only",
        p01_bytes(lambda b: b.split(b"\n")[0] + b"\n"),
        fragments=("no data lines",),
    ),
    Case(
        "ragged_row",
        "a row with a field missing",
        p01_bytes(_second_row_biceps(b"")),
        fragments=("line 3", "expected 6 fields", "found 5"),
    ),
    Case(
        "non_numeric",
        "text in a numeric column",
        p01_copy(_set("Triceps_EMG", 99, "n/a")),
        fragments=("line 101", "column 'Triceps_EMG'", "'n/a'"),
    ),
    Case(
        "nan_short_gap",
        "NaN: 3 missing samples (interpolated)",
        p01_copy(lambda t: t.assign(Biceps_EMG=t["Biceps_EMG"].where(~t.index.isin([50, 51, 52]), "NaN"))),
        expect="accepted",
        check=_interpolated(3),
    ),
    Case(
        "nan_long_gap",
        "NaN: a gap longer than io.max_gap_samples",
        p01_copy(lambda t: t.assign(Biceps_EMG=t["Biceps_EMG"].where(~t.index.isin(range(100, 130)), "NaN"))),
        fragments=("channel 'Biceps_EMG'", "sample 100", "max_gap_samples"),
    ),
    Case(
        "inf_value",
        "an infinite value",
        p01_copy(_set("Brachialis_EMG", 10, "inf")),
        fragments=("line 12", "channel 'Brachialis_EMG'", "non-finite value inf"),
    ),
    Case(
        "binary",
        "binary garbage after the header",
        p01_bytes(lambda b: b.split(b"\n")[0] + b"\n" + bytes(range(256)) * 8),
        fragments=("line",),
    ),
    Case(
        "utf16",
        "UTF-16 text",
        p01_bytes(lambda b: b.decode("ascii").encode("utf-16")),
        fragments=("line 1", "not UTF-8"),
    ),
    Case(
        "latin1_header",
        "a Latin-1 header",
        p01_bytes(lambda b: b.replace(b"Goniometer", "Goniomètre".encode("latin-1"), 1)),
        fragments=("line 1", "not UTF-8"),
    ),
    Case(
        "latin1_cell",
        "a Latin-1 byte in a numeric cell",
        p01_bytes(_second_row_biceps("0.01µ,".encode("latin-1"))),
        fragments=("line 3", "column 'Biceps_EMG'", "expected a number"),
    ),
    Case(
        "duplicate_columns",
        "a channel's column twice",
        p01_copy(_duplicate_column),
        fragments=("column 'Biceps_EMG'", "appears 2 times"),
    ),
    Case(
        "broken_c3d",
        "not a C3D file",
        c3d_copy(lambda raw: b"\x00garbage" * 64),
        fragments=("trial01.c3d", "C3D"),
    ),
    # --- item 2: a wrong sampling rate -------------------------------------------------------------------
    Case(
        "rate_2x_high_time_column",
        "sheet 4000 Hz for 2000 Hz data with a time column",
        p01_copy(sampling_rate_hz="4000"),
        error=InputError,
        fragments=("participant 'P01'", "column 'time_s'", "implies 2000 Hz", "sampling_rate_hz=4000"),
    ),
    Case(
        "rate_2x_low_time_column",
        "sheet 1000 Hz for 2000 Hz data with a time column",
        p01_copy(sampling_rate_hz="1000"),
        error=InputError,
        fragments=("column 'time_s'", "implies 2000 Hz", "sampling_rate_hz=1000"),
    ),
    Case(
        "rate_2pct_off_time_column",
        "sheet 2040 Hz (2 %) for 2000 Hz data",
        p01_copy(sampling_rate_hz="2040"),
        error=InputError,
        fragments=("column 'time_s'", "tolerance 1 %"),
    ),
    Case(
        "rate_delimited_time_column",
        "headerless ';' file whose sheet columns name time_s, sheet 4000 Hz",
        lambda tmp: _delimited(tmp, rate="4000"),
        error=InputError,
        fragments=("trial01.txt", "column 'time_s'", "sampling_rate_hz=4000"),
    ),
    Case(
        "time_column_ms",
        "time column 'Time (ms)' in milliseconds",
        p01_copy(_time_in_ms),
        expect="accepted",
        check=_time_column_is("Time (ms)"),
    ),
    Case(
        "time_column_rounded",
        "time column 't' rounded to 1 ms at 2000 Hz (repeated stamps)",
        p01_copy(_time_rounded),
        expect="accepted",
        check=_time_column_is("t"),
    ),
    Case(
        "time_column_not_monotonic",
        "a column named time_s that is not a clock (shuffled): no time column",
        p01_copy(_shuffled_time),
        expect="accepted",
        check=_no_time_column,
    ),
    Case(
        "mat_fs_mismatch",
        "MAT file with data.fs = 2000, sheet 4000 Hz",
        mat_copy(sampling_rate_hz="4000"),
        error=InputError,
        fragments=("trial01.mat", "column 'data.fs'", "2000 Hz", "sampling_rate_hz=4000"),
    ),
    Case(
        "mat_fs_agrees",
        "MAT file with data.fs = 2000, sheet 2000 Hz",
        mat_copy(),
        expect="accepted",
        check=lambda rec: rec.n_samples == 20000,
    ),
    Case(
        "rate_2x_high_no_time_column",
        "sheet 4000 Hz for 2000 Hz data without a time column: cycle plausibility",
        p01_copy(_without_time, short=False, sampling_rate_hz="4000"),
        stage="preprocess",
        expect="accepted",
        check=_all_cycles_flagged,
    ),
    Case(
        "rate_2x_low_no_time_column",
        "sheet 1000 Hz for 2000 Hz data without a time column: cycle plausibility",
        p01_copy(_without_time, short=False, sampling_rate_hz="1000"),
        stage="preprocess",
        expect="accepted",
        check=_all_cycles_flagged,
    ),
    # --- item 3: truncated and defective recordings ------------------------------------------------------
    Case(
        "c3d_truncated_42pct",
        "C3D cut to 42 % of its bytes",
        c3d_copy(_cut_bytes(0.42)),
        error=InputError,
        fragments=("trial01.c3d", "truncated", "65535 frames", "holds 27507"),
    ),
    Case(
        "c3d_truncated_on_frame",
        "C3D cut on a frame boundary at 42 % of its frames",
        c3d_copy(_cut_frames(0.42)),
        error=InputError,
        fragments=("trial01.c3d", "truncated", "POINT:FRAMES"),
    ),
    Case(
        "c3d_truncated_mid_frame_beyond_16bit",
        "C3D (65601 frames) cut inside its last frames, beyond the 16-bit frame count",
        c3d_copy(lambda raw: raw[:-30]),
        error=InputError,
        fragments=("trial01.c3d", "truncated", "ends inside a frame"),
    ),
    Case(
        "c3d_complete",
        "the committed C3D file",
        c3d_copy(),
        expect="accepted",
        check=lambda rec: rec.n_samples == 65601 and rec.time_column is None,
    ),
    Case(
        "spike_1e12",
        "a single 1e12 sample",
        p01_copy(_set("Biceps_EMG", 1000, "1e12")),
        error=InputError,
        fragments=("line 1002", "channel 'Biceps_EMG'", "sample 1000", "io.emg_plausible_max_mv"),
    ),
    Case(
        "spike_1e300",
        "a single 1e300 sample",
        p01_copy(_set("Biceps_EMG", 1000, "1e300")),
        error=InputError,
        fragments=("channel 'Biceps_EMG'", "sample 1000", "io.emg_plausible_max_mv"),
    ),
    Case(
        "spike_1e300_angle",
        "a single 1e300 sample in the goniometer",
        p01_copy(_set("Goniometer", 1000, "1e300")),
        error=InputError,
        fragments=("channel 'Goniometer'", "sample 1000", "io.angle_plausible_deg"),
    ),
    Case(
        "spike_1e300_time_column",
        "a single 1e300 in the time column: no clock, so no time column (the rate is right)",
        p01_copy(_set("time_s", 1000, "1e300")),
        expect="accepted",
        check=_no_time_column,
    ),
    Case(
        "spike_1e300_loosest_reader_limit",
        "a single 1e300 sample, io.emg_plausible_max_mv at the schema's maximum (1000 mV)",
        p01_copy(_set("Biceps_EMG", 20000, "1e300"), short=False),
        stage="preprocess",
        config=_loosest_limit,
        error=InputError,
        fragments=("channel 'Biceps_EMG'", "sample 20000", "io.emg_plausible_max_mv=1000"),
    ),
    Case(
        "spike_15mv",
        "a single 15 mV sample (below io.emg_plausible_max_mv): outlier criterion, activations in [0, 1]",
        p01_copy(_set("Brachialis_EMG", 17000, "15"), short=False),
        stage="preprocess",
        expect="accepted",
        check=_spike_fails_outlier_criterion,
    ),
    Case(
        "clean_trial",
        "the committed trial: passes every per-trial criterion, activations in [0, 1]",
        p01_copy(short=False),
        stage="preprocess",
        expect="accepted",
        check=_clean_is_in_unit_interval,
    ),
    # --- item 6 (signal part): messages name the participant and the file ------------------------------
    Case(
        "zero_channel",
        "an EMG channel of zeros",
        p01_copy(_constant("Brachialis_EMG", "0.0"), short=False),
        stage="preprocess",
        error=PreprocessingError,
        fragments=("participant 'P01'", "muscle BRA", "constant (0 mV"),
    ),
    Case(
        "constant_channel",
        "an EMG channel stuck at 0.25 mV",
        p01_copy(_constant("Triceps_EMG", "0.25"), short=False),
        stage="preprocess",
        error=PreprocessingError,
        fragments=("participant 'P01'", "muscle TRIlong", "constant (0.25 mV"),
    ),
    Case(
        "rate_too_low",
        "sheet 800 Hz (no time column): below twice the 450 Hz band edge",
        p01_copy(_without_time, short=False, sampling_rate_hz="800"),
        stage="preprocess",
        error=PreprocessingError,
        fragments=("participant 'P01'", "Nyquist", "sampling_rate_hz=800"),
    ),
    Case(
        "bandpass_above_nyquist",
        "preprocess.bandpass_high_hz 1200 Hz at 2000 Hz",
        p01_copy(short=False),
        stage="preprocess",
        config=_preprocess("bandpass_high_hz", 1200.0),
        error=PreprocessingError,
        fragments=("participant 'P01'", "Nyquist", "bandpass_high_hz=1200"),
    ),
    Case(
        "envelope_cutoff_above_nyquist",
        "preprocess.envelope_cutoff_hz 1500 Hz at 2000 Hz",
        p01_copy(short=False),
        stage="preprocess",
        config=_preprocess("envelope_cutoff_hz", 1500.0),
        error=ConfigError,  # the schema bounds it (<= 100 Hz), before any data are read
        fragments=("preprocess.envelope_cutoff_hz", "1500", "maximum"),
    ),
]


def _delimited(tmp: Path, *, rate: str) -> tuple[dict[str, str], Path]:
    """P04's headerless ';' format (time_s named by the sheet's columns) made from P01's first rows."""
    table = _p01_table().iloc[:SHORT_ROWS]
    path = tmp / "data" / "raw" / "P04" / "trial01.txt"
    path.parent.mkdir(parents=True)
    path.write_text("\n".join(";".join(r) for r in table.itertuples(index=False)) + "\n")
    row = dict(
        SHEET["P04"],
        trials="data/raw/P04/trial01.txt",
        columns=",".join(table.columns),
        angle_unit="deg",
        angle_sign="1",
        sampling_rate_hz=rate,
    )
    return row, path


def _run(case: Case, tmp: Path, row: dict[str, str], path: Path) -> Any:
    config = copy.deepcopy(CONFIG)
    if case.config is not None:
        case.config(config)
    if case.stage == "read":
        options = readers.reader_options(config_block(config, "io")) | case.read_kwargs
        return readers.read_trial(row, path, muscles=MUSCLES, **options)
    out = tmp / "results"
    outputs = {
        "activations": out / "activations.parquet",
        "cycles": out / "cycles.tsv",
        "qc": out / "qc.png",
        "report": out / "report.json",
        "metrics": out / "screening_metrics.tsv",
    }
    preprocess_step(row=row, config=config, root=tmp, **outputs)
    return outputs


def _stub_qc_figure(monkeypatch: pytest.MonkeyPatch) -> None:
    import emgsim.report.figures as figures

    monkeypatch.setattr(figures, "qc_preprocessing", lambda **kwargs: None)
    monkeypatch.setattr(figures, "save_figure", lambda fig, path: Path(path).write_bytes(b""))


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_corpus_case(case: Case, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    _stub_qc_figure(monkeypatch)
    row, path = case.make(tmp_path)
    if case.expect == "accepted":
        result = _run(case, tmp_path, row, path)
        assert case.check is not None
        case.check(result)
        return
    with pytest.raises(case.error) as info:
        _run(case, tmp_path, row, path)
    message = str(info.value)
    if case.error is not ConfigError:  # a config value is named by its key, not by a data file
        assert path.name in message, message
    for fragment in case.fragments:
        assert fragment in message, f"{fragment!r} not in {message!r}"
    assert not (tmp_path / "results").exists() or not any((tmp_path / "results").iterdir()), "wrote output"


def test_corpus_covers_both_classes_and_every_item() -> None:
    ids = {c.id for c in CASES}
    assert len(ids) == len(CASES)
    assert {c.expect for c in CASES} == {"error", "accepted"}
    for required in ("rate_2x_high_time_column", "rate_2x_high_no_time_column", "c3d_truncated_42pct"):
        assert required in ids
