"""Real lab exports in by the participants sheet alone (issue 14): mixed-rate tables, MAT files, raw angles.

The fixtures imitate what lab software writes - a 1000 Hz EMG table with a 50 Hz goniometer in ADC counts
and a 200 Hz auxiliary column whose values stop after their first rows, CRLF line ends, a trailing empty
row; a MATLAB struct of EMG vectors - and are generated here into ``tmp_path`` from known signals, so the
expectations are independent of the reader: the resampled angle is compared with the analytic angle the
counts were made from, trimmed counts with counts computed from the sample times, EMG with the values
written (``repr``). The committed fixtures of ``tests/fixtures/lab_exports`` (for the end-to-end workflow
test) are checked against their generator and the sheet rows of their README.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import math
import re
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
import scipy.io
import yaml
from conftest import raises_input_error

from emgsim.config import config_block
from emgsim.emg import readers
from emgsim.emg import sheet as sheets
from emgsim.errors import ConfigError

REPO = Path(__file__).resolve().parents[1]
FIXTURES = REPO / "tests" / "fixtures" / "lab_exports"
FS_HZ = 1000.0
GONIO_HZ = 50.0
AUX_HZ = 200.0
COLUMNS = ("time_s", "Biceps", "Triceps", "Brachioradialis", "Gonio", "Aux")
COUNTS_AT_0_DEG, COUNTS_PER_DEG = 2048.0, 11.38
TWO_POINT = "2048=0,3186=100"  # 1138 counts per 100 deg = 11.38 counts/deg
LIMITS = {"angle_plausible_deg": (-30.0, 180.0), "emg_plausible_max_mv": 20.0}


def analytic_angle_deg(t_s: np.ndarray) -> np.ndarray:
    """Smooth flexion-extension, 15 -> 80 -> 15 deg every 2.5 s."""
    return 47.5 - 32.5 * np.cos(2 * np.pi * np.asarray(t_s) / 2.5)


def n_slow(n_rows: int, rate_hz: float) -> int:
    """Samples at k / rate_hz up to the last row's time (n_rows - 1) / FS_HZ."""
    return int(np.count_nonzero(np.arange(n_rows) / rate_hz <= (n_rows - 1) / FS_HZ + 1e-12))


def write_mixed_rate(
    path: Path,
    *,
    n_rows: int = 3000,
    seed: int = 0,
    emg_scale: float = 1.0,
    gonio_cells: dict[int, str] | None = None,
    trailing_empty_rows: int = 1,
    newline: str = "\r\n",
) -> dict[str, np.ndarray]:
    """A mixed-rate lab export; returns what was written (EMG per column, goniometer counts, aux)."""
    rng = np.random.default_rng(seed)
    emg = {name: 0.2 * rng.standard_normal(n_rows) * emg_scale for name in COLUMNS[1:4]}
    n_gonio, n_aux = n_slow(n_rows, GONIO_HZ), n_slow(n_rows, AUX_HZ)
    counts = np.round(COUNTS_AT_0_DEG + COUNTS_PER_DEG * analytic_angle_deg(np.arange(n_gonio) / GONIO_HZ))
    aux = 0.5 + 0.1 * np.sin(np.arange(n_aux) / AUX_HZ)
    cells = {i: f"{c:.0f}" for i, c in enumerate(counts)} | (gonio_cells or {})
    lines = [",".join(COLUMNS)]
    for i in range(n_rows):
        fields = [f"{i / FS_HZ:.3f}", *(repr(float(emg[name][i])) for name in COLUMNS[1:4])]
        fields += [cells.get(i, ""), f"{aux[i]:.4f}" if i < n_aux else ""]
        lines.append(",".join(fields))
    lines += ["," * (len(COLUMNS) - 1)] * trailing_empty_rows
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes((newline.join(lines) + newline).encode())
    return {**emg, "Gonio": counts, "Aux": aux}


def mixed_row(**overrides: str) -> dict[str, str]:
    row = {
        "participant_id": "LAB01",
        "sex": "F",
        "age_years": "",
        "trials": "data/raw/LAB01/trial01.csv",
        "format": "csv",
        "sampling_rate_hz": "1000",
        "channel_rates": "Gonio=50;Aux=200",
        "channels": "BIClong=Biceps;TRIlong=Triceps;BRD=Brachioradialis",
        "angle_channel": "Gonio",
        "angle_unit": "raw",
        "angle_calibration": TWO_POINT,
    }
    row.update(overrides)
    return row


def read(row: dict[str, str], path: Path, **kwargs) -> readers.Recording:
    return readers.read_trial(row, path, max_gap_samples=kwargs.pop("max_gap_samples", 2), **LIMITS, **kwargs)


@pytest.fixture
def mixed(tmp_path: Path) -> tuple[Path, dict[str, np.ndarray]]:
    path = tmp_path / "data/raw/LAB01/trial01.csv"
    return path, write_mixed_rate(path)


# ----------------------------------------------------------------------------------------------------------
# Mixed-rate text tables
# ----------------------------------------------------------------------------------------------------------
def test_mixed_rate_export_is_read_resampled_and_trimmed(mixed):
    path, written = mixed
    assert path.read_bytes().endswith(b"\r\n,,,,,\r\n")
    rec = read(mixed_row(), path)

    # the last goniometer sample is at (150 - 1) / 50 = 2.98 s: EMG samples after it (2.981 ... 2.999 s) go
    n_gonio = n_slow(3000, GONIO_HZ)
    assert n_gonio == 150
    kept = np.arange(3000) / FS_HZ <= (n_gonio - 1) / GONIO_HZ + 1e-12
    assert rec.trimmed_end_samples == int(np.count_nonzero(~kept)) == 19
    assert rec.trailing_empty_rows == 1
    assert rec.n_samples == 2981 and rec.angle_deg is not None and rec.angle_deg.size == 2981
    for muscle, column in (("BIClong", "Biceps"), ("TRIlong", "Triceps"), ("BRD", "Brachioradialis")):
        np.testing.assert_array_equal(rec.emg_mv[muscle], written[column][kept])

    # the resampled angle follows the analytic angle the counts were made from: ADC rounding is
    # 0.5 / 11.38 = 0.044 deg, the cubic spline of a 2.5 s sinusoid sampled at 50 Hz adds far less
    error = rec.angle_deg - analytic_angle_deg(np.arange(rec.n_samples) / FS_HZ)
    assert np.max(np.abs(error)) < 0.06
    # at the goniometer's own sample times the spline reproduces the calibrated counts exactly
    on_gonio = np.arange(0, rec.n_samples, 20)
    np.testing.assert_allclose(
        rec.angle_deg[on_gonio], (written["Gonio"] - COUNTS_AT_0_DEG) * 100 / 1138, rtol=0, atol=1e-9
    )

    gonio, aux = rec.slow_channels["Gonio"], rec.slow_channels["Aux"]
    assert (gonio.signal, gonio.rate_hz, gonio.rate_inferred, gonio.n_samples) == ("angle", 50.0, False, 150)
    assert gonio.n_empty_after == 3000 - 150 and gonio.resampling == readers.SPLINE_METHOD
    assert (aux.signal, aux.rate_hz, aux.n_samples, aux.n_empty_after, aux.resampling) == (
        None,
        200.0,
        600,
        2400,
        "none",
    )
    assert rec.gaps.channels["angle"].missing_samples == 0


def test_angle_sign_is_applied_after_the_calibration(mixed):
    path, written = mixed
    rec = read(mixed_row(angle_calibration="2048=0,910=100", angle_sign="-1"), path)  # counts fall in flexion
    expected = -((written["Gonio"] - 2048.0) * 100 / (910.0 - 2048.0))
    np.testing.assert_allclose(rec.angle_deg[::20], expected, rtol=0, atol=1e-9)


def test_scale_offset_calibration_form(tmp_path):
    path = tmp_path / "t.csv"
    written = write_mixed_rate(path)
    scale = 1 / COUNTS_PER_DEG
    rec = read(mixed_row(angle_calibration=f"scale={scale!r},offset_deg={-COUNTS_AT_0_DEG * scale!r}"), path)
    np.testing.assert_allclose(rec.angle_deg[::20], (written["Gonio"] - 2048.0) / 11.38, rtol=0, atol=1e-9)


def test_auto_rate_is_inferred_and_recorded(mixed):
    path, _ = mixed
    rec = read(mixed_row(channel_rates="Gonio=auto;Aux=auto"), path)
    assert rec.slow_channels["Gonio"].rate_hz == 50.0 and rec.slow_channels["Gonio"].rate_inferred
    assert rec.slow_channels["Aux"].rate_hz == 200.0
    assert rec.slow_channels["Gonio"].to_record()["rate_source"] == "inferred (auto)"
    assert rec.trimmed_end_samples == 19


def test_gap_inside_the_slow_block_is_interpolated_at_the_slow_rate(tmp_path):
    path = tmp_path / "g.csv"
    written = write_mixed_rate(path, gonio_cells={40: "", 41: "NaN"})
    rec = read(mixed_row(), path)
    gaps = rec.gaps.channels["angle"]
    assert gaps.gaps == ((40, 2),) and gaps.interpolated_samples == 2  # indices of the 50 Hz samples
    error = rec.angle_deg - analytic_angle_deg(np.arange(rec.n_samples) / FS_HZ)
    assert np.max(np.abs(error)) < 0.2  # two 20 ms samples filled linearly, then the spline
    with raises_input_error("channel 'Gonio'", "sample 40", "line 42", "gap of 2", "max_gap_samples=1"):
        read(mixed_row(), path, max_gap_samples=1)
    assert written["Gonio"].size == 150


def test_wrong_declared_rate_says_the_count_found_and_the_rate_it_implies(mixed):
    path, _ = mixed
    with raises_input_error(
        "trial01.csv", "channel 'Gonio'", "has 150 values", "declared 100 Hz", "300 +/- 1", "about 50 Hz"
    ):
        read(mixed_row(channel_rates="Gonio=100;Aux=200"), path)
    with raises_input_error("channel 'Aux'", "has 600 values", "declared 250 Hz", "about 200 Hz"):
        read(
            mixed_row(channel_rates="Gonio=50;Aux=250"), path
        )  # a declared channel no signal uses: checked too
    with raises_input_error("channel 'Gonio'", "has 150 values", "declared 40 Hz", "120 +/- 1"):
        read(mixed_row(channel_rates="Gonio=40"), path)


def test_one_sample_more_or_less_than_the_rate_implies_is_accepted(tmp_path):
    path = tmp_path / "t.csv"
    write_mixed_rate(path, gonio_cells={150: "3000"})  # 151 values: one sample past the last one at 50 Hz
    rec = read(mixed_row(), path)
    assert rec.slow_channels["Gonio"].n_samples == 151 and rec.trimmed_end_samples == 0
    path.write_bytes(path.read_bytes().replace(b",3000,", b",,"))  # 150 again
    assert read(mixed_row(), path).slow_channels["Gonio"].n_samples == 150


def test_values_after_the_slow_block_are_an_error(tmp_path):
    path = tmp_path / "stray.csv"
    write_mixed_rate(path, gonio_cells={700: "2500"})
    with raises_input_error(
        "stray.csv",
        "channel 'Gonio'",
        "sample 700",
        "line 702",
        "value 2500 after the channel's empty block",
        "150 +/- 1",
    ):
        read(mixed_row(), path)


def test_raw_counts_without_calibration_fail_the_plausibility_check(mixed):
    path, _ = mixed
    with raises_input_error(
        "channel 'Gonio'",
        "line 2",
        "sample 0",
        "elbow angle 2219 deg",
        "outside io.angle_plausible_deg [-30, 180]",
        "150 of 150 samples",
        "angle_unit raw and give angle_calibration",
    ):
        read(mixed_row(angle_unit="deg", angle_calibration=""), path)
    with raises_input_error("column 'angle_calibration'", "angle_unit raw needs angle_calibration"):
        read(mixed_row(angle_calibration=""), path)  # raw without a calibration: the sheet already says no


def test_reversed_sign_and_a_wrong_calibration_fail_the_plausibility_check(mixed):
    path, _ = mixed
    # flexion negative: the first sample below -30 deg is the 21st (the angle passes 30 deg after 0.4 s)
    first = int(np.flatnonzero(analytic_angle_deg(np.arange(150) / GONIO_HZ) > 30.0)[0])
    with raises_input_error(f"sample {first}", "elbow angle -30.05", "opposite sign", "angle_sign -1"):
        read(mixed_row(angle_sign="-1"), path)
    with raises_input_error("angle_calibration '2048=0,2105=100'", "outside io.angle_plausible_deg"):
        read(mixed_row(angle_calibration="2048=0,2105=100"), path)  # 0.57 counts/deg: angles up to 1300 deg


def test_microvolt_emg_declared_as_millivolts_fails(tmp_path):
    path = tmp_path / "uv.csv"
    written = write_mixed_rate(path, emg_scale=1000.0)  # the EMG written in microvolts
    peak = int(np.argmax(np.abs(written["Biceps"][:2981])))
    with raises_input_error(
        "uv.csv",
        "channel 'Biceps'",
        f"sample {peak}",
        f"line {peak + 2}",
        "|EMG| reaches",
        "above io.emg_plausible_max_mv=20 mV",
        "emg_scale_to_mv",
        "0.001",
    ):
        read(mixed_row(), path)
    rec = read(mixed_row(emg_scale_to_mv="0.001"), path)
    np.testing.assert_allclose(rec.emg_mv["BIClong"], written["Biceps"][:2981] * 0.001, rtol=1e-15)


def test_emg_channel_with_a_slow_rate_is_an_error(mixed):
    path, _ = mixed
    with raises_input_error("column 'channel_rates'", "'Biceps' is the EMG of BIClong", "50 Hz", "1000 Hz"):
        read(mixed_row(channel_rates="Gonio=50;Biceps=50"), path)
    rec = read(mixed_row(channel_rates="Gonio=50;Biceps=1000"), path)  # at the EMG clock: allowed, no-op
    assert rec.slow_channels["Biceps"].resampling == "none" and rec.slow_channels["Biceps"].n_samples == 3000


def test_slow_channel_not_declared_suggests_channel_rates(mixed):
    path, _ = mixed
    with raises_input_error(
        "channel 'Gonio'", "sample 150", "at the end of the trial", "channel_rates", "Gonio=50"
    ):
        read(mixed_row(channel_rates=""), path)


def test_slow_channel_missing_from_the_header(mixed):
    path, _ = mixed
    with raises_input_error("column 'Trigger'", "missing in the header"):
        read(mixed_row(channel_rates="Gonio=50;Trigger=100"), path)


def test_trailing_empty_rows_are_trimmed_and_counted(tmp_path):
    path = tmp_path / "plain.csv"
    rng = np.random.default_rng(3)
    data = rng.standard_normal((50, 3))
    body = "".join(f"{float(a)!r},{float(b)!r},{30 + float(c)!r}\n" for a, b, c in data)
    path.write_text("EMG1,EMG2,ANG\n" + body + ",,\n , ,\n,,\n\n")
    row = {
        **mixed_row(),
        "channel_rates": "",
        "channels": "BIClong=EMG1;TRIlong=EMG2",
        "angle_channel": "ANG",
    }
    row.update(angle_unit="deg", angle_calibration="")
    rec = read(row, path)
    assert rec.trailing_empty_rows == 3 and rec.trimmed_end_samples == 0 and rec.n_samples == 50
    np.testing.assert_array_equal(rec.emg_mv["TRIlong"], data[:, 1])
    assert rec.slow_channels == {}
    # an empty row inside the data is still a gap, and an empty row with a field missing a field-count error
    path.write_text("EMG1,EMG2,ANG\n" + body + ",\n")
    with raises_input_error("plain.csv", "line 52", "expected 3 fields", "found 2"):
        read(row, path)
    path.write_text("EMG1,EMG2,ANG\n,,\n,,\n")
    with raises_input_error("plain.csv", "no data lines, only 2 empty row(s)"):
        read(row, path)


def test_headerless_tab_delimited_mixed_rate(tmp_path):
    path = tmp_path / "t.txt"
    write_mixed_rate(path, newline="\n")
    lines = path.read_text().splitlines()[1:]  # no header
    path.write_text("\n".join(line.replace(",", "\t") for line in lines) + "\n")
    row = mixed_row(format="delimited", delimiter="tab", columns=",".join(COLUMNS), trials="t.txt")
    rec = read(row, path)
    assert rec.trailing_empty_rows == 1 and rec.trimmed_end_samples == 19
    lines = path.read_text().splitlines()
    fields = lines[700].split("\t")
    assert fields[0] == "0.700" and fields[4] == ""
    fields[4] = "2500"  # a stray goniometer value after the slow block, data row 700 = line 701
    lines[700] = "\t".join(fields)
    path.write_text("\n".join(lines) + "\n")
    with raises_input_error("t.txt", "line 701", "sample 700", "after the channel's empty block"):
        read(row, path)


# ----------------------------------------------------------------------------------------------------------
# MAT files
# ----------------------------------------------------------------------------------------------------------
def emg_struct(n: int = 4000, seed: int = 1) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {"Biceps": 0.3 * rng.standard_normal(n), "Triceps": 0.2 * rng.standard_normal(n)}


def mat_row(**overrides: str) -> dict[str, str]:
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
    return row


def test_mat_struct_with_emg_only_is_read_end_to_end(tmp_path):
    emg = emg_struct()
    path = tmp_path / "data/raw/LAB02/trial01.mat"
    path.parent.mkdir(parents=True)
    # column vectors, single precision, plus the scalars and text a lab script saves beside them
    data = {name: v.astype(np.float32)[:, np.newaxis] for name, v in emg.items()} | {
        "fs": 2000.0,
        "units": "mV",
    }
    scipy.io.savemat(path, {"data": data, "subject": "LAB02"}, do_compression=True)
    sheet_path = tmp_path / "config/participants.tsv"
    sheet_path.parent.mkdir()
    row = mat_row(age_years="", start_angle_deg="15")
    sheet_path.write_text("\t".join(row) + "\n" + "\t".join(row.values()) + "\n")
    sheet = sheets.load_participants(sheet_path)
    assert sheet.loc["LAB02", "age_years"] == "" and sheet.loc["LAB02", "hand_load_kg"] == "0"
    spec = sheets.participant_spec(sheet.loc["LAB02"])
    assert spec.age_years is None and spec.start_angle_deg == 15.0 and spec.hand_load_kg == 0.0
    (rec,) = readers.read_participant(sheet.loc["LAB02"], root=tmp_path, max_gap_samples=0, **LIMITS)
    assert rec.trial == "trial01" and rec.n_samples == 4000 and rec.angle_deg is None
    assert list(rec.emg_mv) == ["BIClong", "TRIlong"] and rec.absent_muscles == ("BRA", "BRD")
    assert rec.trailing_empty_rows == 0 and rec.trimmed_end_samples == 0 and rec.slow_channels == {}
    for muscle, name in (("BIClong", "Biceps"), ("TRIlong", "Triceps")):
        assert rec.emg_mv[muscle].dtype == np.float64
        np.testing.assert_array_equal(rec.emg_mv[muscle], emg[name].astype(np.float32).astype(np.float64))
    assert set(rec.gaps.channels) == {"BIClong", "TRIlong"}


def test_mat_top_level_vectors_with_a_slow_angle_and_nan_gaps(tmp_path):
    n = 4001
    rng = np.random.default_rng(5)
    emg = 0.1 * rng.standard_normal(n)
    emg_with_gap = emg.copy()
    emg_with_gap[[100, 101]] = np.nan
    n_angle = n_slow(n, 100.0 * FS_HZ / 2000.0)  # a 100 Hz goniometer beside 2000 Hz EMG: 201 samples
    angle_rad = np.radians(analytic_angle_deg(np.arange(n_angle) / 100.0))
    path = tmp_path / "v.mat"
    scipy.io.savemat(path, {"EMG_BB": emg_with_gap, "elbow": angle_rad})
    row = mat_row(channels="BIClong=EMG_BB", angle_channel="elbow", angle_unit="rad", segmentation="angle")
    with raises_input_error(
        "v.mat", "channel 'elbow'", "has 201 samples but the EMG channels have 4001", "elbow=50"
    ):
        read(row, path)
    rec = read({**row, "channel_rates": "elbow=100"}, path)
    assert (
        rec.n_samples == 4001
        and rec.trimmed_end_samples == 0
        and rec.gaps.channels["BIClong"].gaps == ((100, 2),)
    )
    error = rec.angle_deg - analytic_angle_deg(np.arange(n) / 2000.0)
    assert np.max(np.abs(error)) < 1e-3  # no ADC rounding here: the spline error alone
    np.testing.assert_array_equal(rec.emg_mv["BIClong"][:100], emg[:100])


def test_mat_missing_variable_lists_the_variables_found(tmp_path):
    path = tmp_path / "m.mat"
    scipy.io.savemat(path, {"data": emg_struct() | {"fs": 2000.0}, "note": "pilot"})
    with raises_input_error(
        "m.mat",
        "column 'data.Bicep'",
        "variable 'data.Bicep' not found",
        "data.Biceps (4000 values); data.Triceps (4000 values); data.fs (numeric scalar); note (text)",
    ):
        read(mat_row(channels="BIClong=data.Bicep"), path)
    with raises_input_error("variable 'Biceps' not found", "data.Biceps"):
        read(mat_row(channels="BIClong=Biceps"), path)  # the field, not a top-level variable


@pytest.mark.parametrize(
    ("variables", "channel", "fragment"),
    [
        (
            {"data": emg_struct()},
            "data",
            "is a struct with fields Biceps, Triceps; expected a 1-D numeric vector",
        ),
        ({"emg": np.ones((100, 2))}, "emg", "is a 100x2 array; expected a 1-D numeric vector"),
        ({"emg": np.ones(10) * (1 + 1j)}, "emg", "complex"),
        ({"emg": "text"}, "emg", "is a text"),
        ({"emg": 3.0}, "emg", "numeric scalar"),
    ],
)
def test_mat_variable_that_is_not_a_vector(tmp_path, variables, channel, fragment):
    path = tmp_path / "bad.mat"
    scipy.io.savemat(path, variables)
    with raises_input_error("bad.mat", f"variable {channel!r}", fragment):
        read(mat_row(channels=f"BIClong={channel}"), path)


def test_mat_emg_vectors_of_different_lengths(tmp_path):
    path = tmp_path / "len.mat"
    scipy.io.savemat(path, {"data": {"Biceps": np.zeros(100), "Triceps": np.zeros(90)}})
    with raises_input_error(
        "len.mat", "EMG channels have different lengths", "data.Biceps 100", "data.Triceps 90"
    ):
        read(mat_row(), path)


def test_mat_v73_hdf5_file_gives_advice(tmp_path):
    # what MATLAB's save(f, '-v7.3') writes: a 512-byte MAT header, then an HDF5 file
    header = (
        b"MATLAB 7.3 MAT-file, Platform: GLNXA64, Created on: Mon Mar  3 10:00:00 2025 HDF5 schema 1.00 ."
    )
    path = tmp_path / "v73.mat"
    path.write_bytes(
        header.ljust(116, b" ") + bytes(8) + b"\x00\x02IM" + bytes(384) + b"\x89HDF\r\n\x1a\n" + bytes(64)
    )
    with raises_input_error("v73.mat", "v7.3 MAT-file (HDF5-based)", "save(f, '-v7')", "csv"):
        read(mat_row(), path)
    bare = tmp_path / "h5.mat"  # an HDF5 file written without MATLAB's header (e.g. by h5py)
    bare.write_bytes(b"\x89HDF\r\n\x1a\n" + bytes(600))
    with raises_input_error("h5.mat", "v7.3"):
        read(mat_row(), bare)


def test_not_a_mat_file(tmp_path):
    path = tmp_path / "junk.mat"
    path.write_bytes(b"time,EMG\n0,1\n" * 20)
    with raises_input_error("junk.mat", "cannot be read as a MATLAB MAT-file"):
        read(mat_row(), path)


# ----------------------------------------------------------------------------------------------------------
# Settings, report, sheet
# ----------------------------------------------------------------------------------------------------------
def test_reader_options_take_the_schema_defaults():
    options = readers.reader_options(config_block({}, "io"))
    assert options == {
        "max_gap_samples": 10,
        "angle_plausible_deg": (-30.0, 180.0),
        "emg_plausible_max_mv": 20.0,
    }
    shipped_config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    shipped = readers.reader_options(config_block(shipped_config, "io"))
    assert shipped == options


@pytest.mark.parametrize(
    ("kwargs", "fragment"),
    [
        ({"angle_plausible_deg": (180.0, -30.0)}, "angle_plausible_deg"),
        ({"angle_plausible_deg": (0.0,)}, "angle_plausible_deg"),
        ({"angle_plausible_deg": (0.0, math.inf)}, "angle_plausible_deg"),
        ({"emg_plausible_max_mv": 0.0}, "emg_plausible_max_mv"),
        ({"emg_plausible_max_mv": True}, "emg_plausible_max_mv"),
    ],
)
def test_bad_plausibility_limits_are_config_errors(mixed, kwargs, fragment):
    path, _ = mixed
    with pytest.raises(ConfigError, match=fragment):
        readers.read_trial(mixed_row(), path, max_gap_samples=0, **kwargs)


def test_c3d_rejects_channel_rates_in_a_spec(tmp_path):
    path = tmp_path / "t.c3d"
    readers.write_c3d(path, sampling_rate_hz=1000.0, analogs={"EMG1": np.zeros(10)}, units={"EMG1": "mV"})
    spec = sheets.participant_spec(
        {
            **mat_row(format="csv", channels="BIClong=EMG1"),
            "sampling_rate_hz": "1000",
            "channel_rates": "X=50",
        }
    )
    spec = dataclasses.replace(spec, format="c3d")  # a spec not made by participant_spec
    with raises_input_error("t.c3d", "channel_rates is not supported for format c3d"):
        readers.read_trial(spec, path, max_gap_samples=0)


def test_report_json_lists_trimmed_rows_and_slow_channels(mixed):
    from emgsim.pipeline.preprocess import _report_info

    path, _ = mixed
    rec = read(mixed_row(), path)
    result = SimpleNamespace(
        participant_id="LAB01",
        absent_muscles=("BRA",),
        normalisers_mv={"BIClong": 1.0},
        negative_envelope_samples={"BIClong": 0},
        negative_envelope_min={"BIClong": 0.0},
        cycles=pd.DataFrame(
            {
                "trial": ["trial01", "trial01"],
                "cycle": [1, 2],
                "plausible": [True, True],
                "implausible_reason": ["", ""],
            }
        ),
    )
    (trial,) = _report_info(result, [rec])["trials"]  # type: ignore[arg-type]
    assert trial["trailing_empty_rows"] == 1 and trial["trimmed_end_samples"] == 19
    assert trial["n_samples"] == 2981 and trial["n_cycles"] == 2
    assert [c["channel"] for c in trial["slow_channels"]] == ["Gonio", "Aux"]
    assert trial["slow_channels"][0] == {
        "channel": "Gonio",
        "signal": "angle",
        "rate_hz": 50.0,
        "rate_source": "participants sheet",
        "n_samples": 150,
        "n_empty_after": 2850,
        "resampling": readers.SPLINE_METHOD,
    }


def test_new_sheet_columns_reach_the_participant_spec():
    spec = sheets.participant_spec(
        mat_row(age_years="31", start_angle_deg="-5.5", hand_load_kg="2.5", hand_load_distance_m="0.33")
    )
    assert (spec.age_years, spec.start_angle_deg, spec.hand_load_kg, spec.hand_load_distance_m) == (
        31,
        -5.5,
        2.5,
        0.33,
    )
    assert spec.channel_rates == {} and spec.angle_calibration is None
    spec = sheets.participant_spec(mixed_row(channel_rates="Gonio=auto; Aux=200"))
    assert spec.channel_rates == {"Gonio": None, "Aux": 200.0} and spec.age_years is None
    assert spec.start_angle_deg is None and spec.hand_load_kg == 0.0 and spec.hand_load_distance_m is None
    cal = spec.angle_calibration
    assert cal is not None and cal.text == TWO_POINT
    assert cal.to_deg(2048.0) == 0.0 and cal.to_deg(3186.0) == pytest.approx(100.0, abs=1e-12)


# ----------------------------------------------------------------------------------------------------------
# The committed fixtures (tests/fixtures/lab_exports), used by the end-to-end workflow test
# ----------------------------------------------------------------------------------------------------------
def _generator():
    spec = importlib.util.spec_from_file_location("make_fixtures", FIXTURES / "make_fixtures.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _readme_rows() -> pd.DataFrame:
    """The sheet rows of the fixtures' README (the tab-separated block after 'participant_id')."""
    text = (FIXTURES / "README.md").read_text()
    block = re.search(r"```tsv\n(participant_id\t.*?)```", text, flags=re.S)
    assert block is not None, "README.md must hold a ```tsv block with the sheet rows"
    lines = block.group(1).strip("\n").split("\n")
    header = lines[0].split("\t")
    return pd.DataFrame([line.split("\t") for line in lines[1:]], columns=header, dtype=str)


def test_committed_fixtures_are_small_and_reproducible(tmp_path):
    make = _generator()
    make.main(tmp_path)
    for name in ("mixed_rate.csv", "emg_only.mat"):
        committed = (FIXTURES / name).read_bytes()
        assert len(committed) < 300 * 1024, name
        assert (tmp_path / name).read_bytes() == committed, f"{name} differs from make_fixtures.py's output"


def test_committed_fixtures_read_with_the_readme_rows(tmp_path):
    make = _generator()
    rows = _readme_rows()
    sheet_path = tmp_path / "config" / "participants.tsv"
    sheet_path.parent.mkdir()
    rows.to_csv(sheet_path, sep="\t", index=False)
    sheet = sheets.load_participants(sheet_path, root=REPO)
    io_options = readers.reader_options(config_block({}, "io"))

    (mixed,) = readers.read_participant(sheet.loc["LAB01"], root=REPO, **io_options)
    n_rows = round(make.DURATION_S * make.CSV_EMG_RATE_HZ)
    n_gonio = make.n_slow_samples(n_rows, make.GONIO_RATE_HZ, make.CSV_EMG_RATE_HZ)
    assert (n_rows, n_gonio) == (10000, 500)
    assert mixed.trailing_empty_rows == 1 and mixed.trimmed_end_samples == n_rows - ((n_gonio - 1) * 20 + 1)
    error = mixed.angle_deg - make.angle_deg(np.arange(mixed.n_samples) / make.CSV_EMG_RATE_HZ)
    assert np.max(np.abs(error)) < 0.25  # ADC rounding 0.044 deg + the spline at the rest-to-movement joins
    assert 1.0 < max(float(np.max(np.abs(v))) for v in mixed.emg_mv.values()) < 5.0  # bursts of ~1.5 mV

    (emg_only,) = readers.read_participant(sheet.loc["LAB02"], root=REPO, **io_options)
    assert emg_only.angle_deg is None and emg_only.n_samples == round(make.DURATION_S * make.MAT_EMG_RATE_HZ)
    assert list(emg_only.emg_mv) == ["BIClong", "TRIlong"]
    spec = sheets.participant_spec(sheet.loc["LAB02"])
    assert spec.start_angle_deg == make.LOW_DEG and spec.age_years is None
