"""Tests of emgsim.emg.io: the participants sheet and the raw trial readers.

Every fixture is generated here into ``tmp_path`` from known arrays, so each expectation is independent of the
reader: values written with ``repr`` must come back bit-identical, interpolated samples of a linear ramp must
lie on the ramp, counts of missing samples are the counts the test removed, and C3D values equal the float32
rounding of what was written.
"""

from __future__ import annotations

import doctest
import math
import pickle
from pathlib import Path

import numpy as np
import pytest
from conftest import raises_input_error

import emgsim
import emgsim.errors
from emgsim.emg import gaps, readers
from emgsim.emg import sheet as sheets
from emgsim.errors import ConfigError, EmgsimError, InputError

RATE_HZ = 2000.0
HEADER = ("time", "EMG1", "EMG2", "EMG3", "ANG")


# ----------------------------------------------------------------------------------------------------------
# Fixture helpers
# ----------------------------------------------------------------------------------------------------------
def table(n: int = 400, seed: int = 0) -> np.ndarray:
    """Known samples: column 0 time, 1-3 random EMG, 4 an angle (rad-sized values)."""
    rng = np.random.default_rng(seed)
    data = rng.standard_normal((n, len(HEADER)))
    data[:, 0] = np.arange(n) / RATE_HZ
    data[:, 4] = 0.5 + 0.4 * np.sin(2 * np.pi * np.arange(n) / n)
    return data


def fmt(value: float) -> str:
    return "NaN" if math.isnan(value) else repr(float(value))


def write_text(
    path: Path,
    data: np.ndarray,
    *,
    delimiter: str,
    header: tuple[str, ...] | None,
    newline: str = "\n",
    cells: dict[tuple[int, int], str] | None = None,
) -> Path:
    """Write ``data`` as delimited text; ``cells`` overrides individual (row, column) fields."""
    cells = cells or {}
    lines = [] if header is None else [delimiter.join(header)]
    for i, row in enumerate(data):
        lines.append(delimiter.join(cells.get((i, j), fmt(v)) for j, v in enumerate(row)))
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes((newline.join(lines) + newline).encode())
    return path


def sheet_row(**overrides: str) -> dict[str, str]:
    row = {
        "participant_id": "P01",
        "sex": "M",
        "age_years": "22",
        "trials": "data/raw/P01/trial01.csv",
        "format": "csv",
        "delimiter": "",
        "columns": "",
        "sampling_rate_hz": "2000",
        "channels": "BIClong=EMG1;TRIlong=EMG2;BRD=EMG3",
        "emg_scale_to_mv": "1",
        "angle_channel": "ANG",
        "angle_unit": "deg",
        "angle_sign": "1",
        "segmentation": "angle",
    }
    row.update(overrides)
    return row


def write_sheet(root: Path, rows: list[dict[str, str]], *, name: str = "participants.tsv") -> Path:
    path = root / "config" / name
    path.parent.mkdir(parents=True, exist_ok=True)
    columns = list(dict.fromkeys(c for r in rows for c in r))  # every row's columns, first row's order first
    lines = ["\t".join(columns)] + ["\t".join(r.get(c, "") for c in columns) for r in rows]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.fixture
def csv_trial(tmp_path: Path) -> tuple[Path, np.ndarray]:
    data = table()
    path = write_text(tmp_path / "data/raw/P01/trial01.csv", data, delimiter=",", header=HEADER)
    return path, data


# ----------------------------------------------------------------------------------------------------------
# Readers: good files
# ----------------------------------------------------------------------------------------------------------
def test_csv_with_header_values_scale_and_absent_muscles(csv_trial):
    path, data = csv_trial
    rec = readers.read_trial(sheet_row(emg_scale_to_mv="0.001"), path, max_gap_samples=0)
    assert rec.participant_id == "P01" and rec.trial == "trial01" and rec.sampling_rate_hz == RATE_HZ
    assert list(rec.emg_mv) == ["BIClong", "TRIlong", "BRD"]
    assert rec.absent_muscles == ("BRA",)
    for muscle, column in (("BIClong", 1), ("TRIlong", 2), ("BRD", 3)):
        assert rec.emg_mv[muscle].dtype == np.float64
        np.testing.assert_array_equal(rec.emg_mv[muscle], data[:, column] * 0.001)
    np.testing.assert_array_equal(rec.angle_deg, data[:, 4])
    assert rec.n_samples == len(data) and rec.duration_s == len(data) / RATE_HZ
    assert rec.gaps.missing_samples == 0 and set(rec.gaps.channels) == {"BIClong", "TRIlong", "BRD", "angle"}
    assert not rec.emg_mv["BIClong"].flags.writeable


def test_tsv_with_header_and_sheet_channel_order_does_not_matter(tmp_path):
    data = table(seed=3)
    path = write_text(tmp_path / "t.tsv", data, delimiter="\t", header=HEADER)
    row = sheet_row(format="tsv", channels="BRA=EMG3;BIClong=EMG1")
    rec = readers.read_trial(row, path, max_gap_samples=0)
    assert list(rec.emg_mv) == ["BIClong", "BRA"]  # model order, not sheet order
    assert rec.absent_muscles == ("TRIlong", "BRD")
    np.testing.assert_array_equal(rec.emg_mv["BRA"], data[:, 3])
    np.testing.assert_array_equal(rec.emg_mv["BIClong"], data[:, 1])


def test_headerless_crlf_semicolon_with_gaps_interpolated_exactly(tmp_path):
    n = 300
    data = table(n, seed=5)
    ramp = 0.25 * np.arange(n) - 7.0  # linear: interpolation must reproduce it
    data[:, 2] = ramp
    gaps_emg2 = {(10, 1), (100, 3), (200, 5)}  # (start, length), 9 samples
    cells = {
        (s + k, 2): token
        for (s, length), token in zip(sorted(gaps_emg2), ["", "NaN", "nan"], strict=True)
        for k in range(length)
    }
    cells.update({(50, 4): "NA", (51, 4): "", (150, 1): "NaN"})  # 2 angle samples, 1 EMG1 sample
    path = write_text(
        tmp_path / "raw" / "trial02.txt", data, delimiter=";", header=None, newline="\r\n", cells=cells
    )
    assert b"\r\n" in path.read_bytes()
    row = sheet_row(format="delimited", delimiter=";", columns=",".join(HEADER), trials="raw/trial02.txt")
    rec = readers.read_trial(row, path, max_gap_samples=5)

    report = rec.gaps.channels
    assert report["TRIlong"].missing_samples == 9 and report["TRIlong"].interpolated_samples == 9
    assert report["TRIlong"].gaps == tuple(sorted(gaps_emg2)) and report["TRIlong"].longest_gap_samples == 5
    assert report["BIClong"].missing_samples == 1 and report["angle"].missing_samples == 2
    assert report["BRD"].missing_samples == 0
    assert rec.gaps.missing_samples == 12 and rec.gaps.interpolated_samples == 12
    assert rec.gaps.max_gap_samples == 5
    np.testing.assert_allclose(rec.emg_mv["TRIlong"], ramp, rtol=0, atol=1e-12)
    expected_emg1 = data[:, 1].copy()
    expected_emg1[150] = 0.5 * (data[149, 1] + data[151, 1])
    np.testing.assert_allclose(rec.emg_mv["BIClong"], expected_emg1, rtol=0, atol=1e-12)
    expected_angle = data[:, 4].copy()
    expected_angle[50:52] = data[49, 4] + (data[52, 4] - data[49, 4]) * np.array([1, 2]) / 3
    np.testing.assert_allclose(rec.angle_deg, expected_angle, rtol=0, atol=1e-12)
    records = {r["signal"]: r for r in rec.gaps.to_records()}
    assert records["TRIlong"] == {
        "signal": "TRIlong",
        "channel": "EMG2",
        "missing_samples": 9,
        "interpolated_samples": 9,
        "n_gaps": 3,
        "longest_gap_samples": 5,
    }


@pytest.mark.parametrize(("name", "char"), [(",", ","), ("tab", "\t"), ("space", " ")])
def test_headerless_other_delimiters_and_cr_line_endings(tmp_path, name, char):
    data = table(50, seed=7)
    path = write_text(tmp_path / "t.dat", data, delimiter=char, header=None, newline="\r")
    row = sheet_row(format="delimited", delimiter=name, columns=",".join(HEADER))
    rec = readers.read_trial(row, path, max_gap_samples=0)
    np.testing.assert_array_equal(rec.emg_mv["BRD"], data[:, 3])


def test_bom_quoted_header_and_trailing_blank_lines_are_tolerated(tmp_path):
    data = table(20)
    body = "\n".join(",".join(fmt(v) for v in row) for row in data)
    header = ",".join(f'"{h}"' for h in HEADER)
    path = tmp_path / "t.csv"
    path.write_bytes(b"\xef\xbb\xbf" + f"{header}\n{body}\n\n\n".encode())
    rec = readers.read_trial(sheet_row(), path, max_gap_samples=0)
    assert rec.n_samples == 20
    np.testing.assert_array_equal(rec.emg_mv["BIClong"], data[:, 1])


def test_angle_rad_to_deg_and_sign(csv_trial):
    path, data = csv_trial
    rec = readers.read_trial(sheet_row(angle_unit="rad", angle_sign="-1"), path, max_gap_samples=0)
    np.testing.assert_allclose(rec.angle_deg, -np.degrees(data[:, 4]), rtol=1e-15, atol=0)
    assert rec.angle_deg.max() < 0  # the written angle is positive everywhere


def test_no_angle_channel_means_angle_none(csv_trial):
    path, _ = csv_trial
    rec = readers.read_trial(sheet_row(angle_channel="", segmentation="emg"), path, max_gap_samples=0)
    assert rec.angle_deg is None and "angle" not in rec.gaps.channels


def test_c3d_round_trip(tmp_path):
    n = 1234
    data = table(n, seed=11)
    analogs = {"EMG1": data[:, 1], "EMG2": data[:, 2], "EMG3": data[:, 3], "ANG": data[:, 4]}
    units = {"EMG1": "mV", "EMG2": "mV", "EMG3": "mV", "ANG": "rad"}
    path = tmp_path / "trial03.c3d"
    readers.write_c3d(path, sampling_rate_hz=RATE_HZ, analogs=analogs, units=units)
    copy = tmp_path / "again.c3d"
    readers.write_c3d(copy, sampling_rate_hz=RATE_HZ, analogs=analogs, units=units)
    assert path.read_bytes() == copy.read_bytes()  # deterministic

    rec = readers.read_trial(sheet_row(format="c3d", angle_unit="rad"), path, max_gap_samples=0)
    assert rec.trial == "trial03" and rec.n_samples == n and rec.sampling_rate_hz == RATE_HZ
    for muscle, label in (("BIClong", "EMG1"), ("TRIlong", "EMG2"), ("BRD", "EMG3")):
        np.testing.assert_array_equal(
            rec.emg_mv[muscle], analogs[label].astype(np.float32).astype(np.float64)
        )
        np.testing.assert_allclose(rec.emg_mv[muscle], analogs[label], rtol=2**-23, atol=0)
    np.testing.assert_allclose(rec.angle_deg, np.degrees(data[:, 4]), rtol=2**-22, atol=0)


def test_c3d_with_markers_and_analog_subframes(tmp_path):
    """A motion-capture style C3D (one marker at 100 Hz, analogs at 2000 Hz), written with ezc3d directly."""
    import ezc3d

    n_frames, ratio = 50, 20
    emg = np.random.default_rng(4).standard_normal(n_frames * ratio)
    c3d = ezc3d.c3d()
    del c3d["data"]["rotations"]
    c3d["parameters"]["POINT"]["RATE"]["value"] = [100.0]
    c3d["parameters"]["POINT"]["LABELS"]["value"] = ("MARKER",)
    c3d["parameters"]["ANALOG"]["RATE"]["value"] = [2000.0]
    c3d["parameters"]["ANALOG"]["LABELS"]["value"] = ("Sensor 1 EMG",)
    c3d["parameters"]["ANALOG"]["UNITS"]["value"] = ("V",)
    c3d["data"]["points"] = np.ones((4, 1, n_frames))
    c3d["data"]["analogs"] = emg[np.newaxis, np.newaxis, :]
    path = tmp_path / "mocap.c3d"
    c3d.write(str(path))
    row = sheet_row(
        format="c3d",
        channels="BRD=Sensor 1 EMG",
        emg_scale_to_mv="1000",
        angle_channel="",
        segmentation="emg",
    )
    rec = readers.read_trial(row, path, max_gap_samples=0)
    assert rec.n_samples == n_frames * ratio
    np.testing.assert_allclose(rec.emg_mv["BRD"], emg * 1000, rtol=2**-23, atol=0)


def test_c3d_gaps_are_interpolated(tmp_path):
    ramp = np.linspace(-1.0, 1.0, 101)  # exactly representable steps are not needed: compare to float32 ramp
    emg = ramp.copy()
    emg[[20, 21, 60]] = np.nan
    path = tmp_path / "g.c3d"
    readers.write_c3d(path, sampling_rate_hz=1000.0, analogs={"EMG1": emg}, units={"EMG1": "mV"})
    row = sheet_row(
        format="c3d", sampling_rate_hz="1000", channels="BIClong=EMG1", angle_channel="", segmentation="emg"
    )
    rec = readers.read_trial(row, path, max_gap_samples=2)
    assert rec.gaps.channels["BIClong"].gaps == ((20, 2), (60, 1))
    np.testing.assert_allclose(rec.emg_mv["BIClong"], ramp, rtol=0, atol=1e-6)


# ----------------------------------------------------------------------------------------------------------
# Readers: bad files
# ----------------------------------------------------------------------------------------------------------
def test_wrong_column_count_names_file_and_line(tmp_path):
    data = table(30)
    path = write_text(
        tmp_path / "short.csv", data, delimiter=",", header=HEADER, cells={(6, 4): "1.0,2.0"}
    )  # data row 6 -> line 8 has one field too many
    with raises_input_error("short.csv", "line 8", "expected 5 fields", "found 6"):
        readers.read_trial(sheet_row(), path, max_gap_samples=0)
    lines = path.read_text().splitlines()
    lines[7] = ",".join(lines[7].split(",")[:5])  # repair line 8
    lines[12] = ",".join(lines[12].split(",")[:3])  # a row with 3 fields instead of 5 (line 13)
    path.write_text("\n".join(lines) + "\n")
    with raises_input_error("short.csv", "line 13", "found 3"):
        readers.read_trial(sheet_row(), path, max_gap_samples=0)


def test_blank_line_inside_data_is_a_field_count_error(tmp_path):
    data = table(10)
    path = write_text(tmp_path / "blank.csv", data, delimiter=",", header=HEADER)
    lines = path.read_text().splitlines()
    lines.insert(4, "")
    path.write_text("\n".join(lines) + "\n")
    with raises_input_error("blank.csv", "line 5", "found 1"):
        readers.read_trial(sheet_row(), path, max_gap_samples=0)


def test_text_in_numeric_column_names_file_line_and_column(tmp_path):
    data = table(40)
    path = write_text(
        tmp_path / "text.txt",
        data,
        delimiter=";",
        header=None,
        newline="\r\n",
        cells={(17, 3): "1,23", (30, 1): "abc"},
    )
    row = sheet_row(format="delimited", delimiter=";", columns=",".join(HEADER))
    with raises_input_error("text.txt", "line 18", "column 'EMG3'", "'1,23'"):
        readers.read_trial(row, path, max_gap_samples=0)


@pytest.mark.parametrize("text", ["nAn", "1_000", "µ", "null", "1.5.2"])
def test_other_text_in_numeric_column(tmp_path, text):
    path = write_text(tmp_path / "odd.csv", table(10), delimiter=",", header=HEADER, cells={(5, 1): text})
    with raises_input_error("odd.csv", "line 7", "column 'EMG1'", "expected a number"):
        readers.read_trial(sheet_row(), path, max_gap_samples=0)


def test_all_missing_tokens_are_gaps(tmp_path):
    tokens = sheets.MISSING_TOKENS
    cells = {(10 + 2 * k, 2): token for k, token in enumerate(tokens)}
    path = write_text(tmp_path / "tok.csv", table(40), delimiter=",", header=HEADER, cells=cells)
    rec = readers.read_trial(sheet_row(), path, max_gap_samples=1)
    assert rec.gaps.channels["TRIlong"].missing_samples == len(tokens) == 7


def test_text_in_unused_column_is_ignored(tmp_path):
    data = table(10)
    path = write_text(tmp_path / "t.csv", data, delimiter=",", header=HEADER, cells={(3, 0): "12:00:01"})
    rec = readers.read_trial(sheet_row(), path, max_gap_samples=0)
    np.testing.assert_array_equal(rec.emg_mv["BIClong"], data[:, 1])


def test_infinite_value_is_an_error(tmp_path):
    path = write_text(tmp_path / "inf.csv", table(10), delimiter=",", header=HEADER, cells={(4, 2): "inf"})
    with raises_input_error("inf.csv", "channel 'EMG2'", "sample 4", "line 6", "non-finite"):
        readers.read_trial(sheet_row(), path, max_gap_samples=0)


def test_gap_longer_than_allowed_names_file_channel_and_sample(tmp_path):
    cells = {(100 + k, 3): "" for k in range(6)}
    path = write_text(tmp_path / "gap.csv", table(), delimiter=",", header=HEADER, cells=cells)
    with raises_input_error("gap.csv", "channel 'EMG3'", "sample 100", "gap of 6", "max_gap_samples=5"):
        readers.read_trial(sheet_row(), path, max_gap_samples=5)
    rec = readers.read_trial(sheet_row(), path, max_gap_samples=6)
    assert rec.gaps.channels["BRD"].interpolated_samples == 6


@pytest.mark.parametrize(("rows", "side", "sample"), [((0, 1), "start", 0), ((398, 399), "end", 398)])
def test_gap_at_trial_edge_is_an_error(tmp_path, rows, side, sample):
    path = write_text(
        tmp_path / "edge.csv", table(), delimiter=",", header=HEADER, cells={(r, 1): "NaN" for r in rows}
    )
    with raises_input_error("edge.csv", "channel 'EMG1'", f"sample {sample}", side):
        readers.read_trial(sheet_row(), path, max_gap_samples=10)


def test_missing_channel_in_file(csv_trial):
    path, _ = csv_trial
    with raises_input_error("trial01.csv", "'EMG9'", "missing in the header"):
        readers.read_trial(sheet_row(channels="BIClong=EMG9"), path, max_gap_samples=0)


def test_missing_channel_in_a_garbled_header_lists_an_excerpt(tmp_path):
    """A header of 400 names, one holding a terminal escape sequence: the message lists the first names,
    escaped, and how many it left out, not the whole line."""
    names = [chr(27) + "[2J"] + [f"junk{i}" for i in range(399)]
    path = tmp_path / "garbled.csv"
    path.write_text(",".join(names) + "\n" + ",".join("1" for _ in names) + "\n")
    with pytest.raises(InputError) as info:
        readers.read_trial(sheet_row(channels="BIClong=EMG1"), path, max_gap_samples=0)
    message = str(info.value)
    assert "'EMG1'" in message and "missing in the header" in message
    assert "(388 more)" in message and "junk10" in message and "junk11" not in message
    assert chr(27) not in message and "\\x1b[2J" in message
    assert len(message) < 400


def test_missing_trial_file(tmp_path):
    with raises_input_error("nope.csv", "not found"):
        readers.read_trial(sheet_row(), tmp_path / "nope.csv", max_gap_samples=0)


def test_empty_and_header_only_files(tmp_path):
    (tmp_path / "empty.csv").write_text("")
    with raises_input_error("empty.csv", "empty"):
        readers.read_trial(sheet_row(), tmp_path / "empty.csv", max_gap_samples=0)
    (tmp_path / "head.csv").write_text(",".join(HEADER) + "\r\n")
    with raises_input_error("head.csv", "no data lines"):
        readers.read_trial(sheet_row(), tmp_path / "head.csv", max_gap_samples=0)


def test_c3d_rate_mismatch_and_missing_label(tmp_path):
    path = tmp_path / "rate.c3d"
    readers.write_c3d(path, sampling_rate_hz=1000.0, analogs={"EMG1": np.zeros(10)}, units={"EMG1": "mV"})
    row = sheet_row(format="c3d", channels="BIClong=EMG1", angle_channel="", segmentation="emg")
    with raises_input_error("rate.c3d", "sampling_rate_hz", "1000 Hz", "2000"):
        readers.read_trial(row, path, max_gap_samples=0)
    row["sampling_rate_hz"] = "1000"
    row["channels"] = "BIClong=EMG2"
    with raises_input_error("rate.c3d", "'EMG2'", "missing in the analog labels"):
        readers.read_trial(row, path, max_gap_samples=0)


def test_c3d_declared_angle_unit_must_agree_with_sheet(tmp_path):
    path = tmp_path / "unit.c3d"
    readers.write_c3d(
        path,
        sampling_rate_hz=RATE_HZ,
        analogs={"EMG1": np.ones(5), "ANG": np.ones(5)},
        units={"EMG1": "mV", "ANG": "deg"},
    )
    row = sheet_row(format="c3d", channels="BIClong=EMG1", angle_unit="rad")
    with raises_input_error("unit.c3d", "'ANG'", "angle_unit='rad'"):
        readers.read_trial(row, path, max_gap_samples=0)


def test_not_a_c3d_file(tmp_path):
    path = tmp_path / "fake.c3d"
    path.write_bytes(b"this is not a c3d file at all" * 20)
    with raises_input_error("fake.c3d", "C3D"):
        readers.read_trial(
            sheet_row(format="c3d", channels="BIClong=EMG1", angle_channel="", segmentation="emg"),
            path,
            max_gap_samples=0,
        )


def test_max_gap_samples_must_be_a_non_negative_integer(csv_trial):
    path, _ = csv_trial
    for bad in (-1, 2.5, True):
        with pytest.raises(ConfigError, match="max_gap_samples"):
            readers.read_trial(sheet_row(), path, max_gap_samples=bad)


def test_write_c3d_rejects_bad_arguments(tmp_path):
    good = {"EMG1": np.zeros(4)}
    with pytest.raises(ValueError, match="'.c3d'"):
        readers.write_c3d(tmp_path / "x.txt", sampling_rate_hz=1.0, analogs=good, units={"EMG1": "mV"})
    with pytest.raises(ValueError, match="sampling_rate_hz"):
        readers.write_c3d(tmp_path / "x.c3d", sampling_rate_hz=0.0, analogs=good, units={"EMG1": "mV"})
    with pytest.raises(ValueError, match="units"):
        readers.write_c3d(tmp_path / "x.c3d", sampling_rate_hz=1.0, analogs=good, units={})
    with pytest.raises(ValueError, match="different lengths"):
        readers.write_c3d(
            tmp_path / "x.c3d",
            sampling_rate_hz=1.0,
            analogs={"A": np.zeros(3), "B": np.zeros(4)},
            units={"A": "", "B": ""},
        )
    with pytest.raises(ValueError, match="infinite"):
        readers.write_c3d(
            tmp_path / "x.c3d", sampling_rate_hz=1.0, analogs={"A": np.array([1.0, np.inf])}, units={"A": ""}
        )


# ----------------------------------------------------------------------------------------------------------
# Participants sheet
# ----------------------------------------------------------------------------------------------------------
def test_load_participants_defaults_root_and_read_participant(tmp_path):
    data1, data2 = table(seed=1), table(seed=2)
    write_text(tmp_path / "data/raw/P01/trial01.csv", data1, delimiter=",", header=HEADER)
    write_text(tmp_path / "data/raw/P01/trial02.csv", data2, delimiter=",", header=HEADER)
    write_text(tmp_path / "data/raw/P02/a.txt", data1, delimiter=";", header=None, newline="\r\n")
    rows = [
        sheet_row(
            trials="data/raw/P01/trial01.csv;data/raw/P01/trial02.csv",
            emg_scale_to_mv="",
            angle_unit="",
            angle_sign="",
            segmentation="",
        ),
        sheet_row(
            participant_id="P02",
            sex="F",
            age_years="23",
            trials="data/raw/P02/a.txt",
            format="delimited",
            delimiter=";",
            columns=",".join(HEADER),
            channels="TRIlong=EMG1",
            angle_channel="",
            segmentation="emg",
        ),
    ]
    sheet_path = write_sheet(tmp_path, rows)
    sheet = sheets.load_participants(sheet_path)  # root defaults to tmp_path (the sheet's parent's parent)
    assert list(sheet.index) == ["P01", "P02"] and list(sheet["participant_id"]) == ["P01", "P02"]
    assert all(isinstance(v, str) for v in sheet.to_numpy().ravel())
    p01 = sheet.loc["P01"]
    assert (p01["emg_scale_to_mv"], p01["angle_unit"], p01["angle_sign"], p01["segmentation"]) == (
        "1",
        "deg",
        "1",
        "angle",
    )
    assert sheet.loc["P02", "angle_channel"] == ""

    recs = readers.read_participant(p01, root=tmp_path, max_gap_samples=0)
    assert [r.trial for r in recs] == ["trial01", "trial02"]
    np.testing.assert_array_equal(recs[1].emg_mv["TRIlong"], data2[:, 2])
    (p02,) = readers.read_participant(sheet.loc["P02"], root=tmp_path, max_gap_samples=0)
    assert p02.absent_muscles == ("BIClong", "BRA", "BRD") and p02.angle_deg is None
    np.testing.assert_array_equal(p02.emg_mv["TRIlong"], data1[:, 1])


@pytest.fixture
def sheet_root(tmp_path: Path) -> Path:
    write_text(tmp_path / "data/raw/P01/trial01.csv", table(20), delimiter=",", header=HEADER)
    return tmp_path


@pytest.mark.parametrize(
    ("overrides", "fragments"),
    [
        ({"channels": "BIClong=EMG1;DELT=EMG2"}, ("column 'channels'", "unknown muscle 'DELT'")),
        ({"channels": "BIClong=EMG1;BIClong=EMG2"}, ("column 'channels'", "twice")),
        ({"channels": "BIClong"}, ("column 'channels'", "does not match")),
        ({"format": "xlsx"}, ("column 'format'", "'xlsx' is not one of")),
        ({"sex": "male"}, ("column 'sex'",)),
        ({"participant_id": "P 01"}, ("column 'participant_id'",)),
        ({"age_years": "twenty"}, ("column 'age_years'", "expected an integer", "'twenty'")),
        ({"age_years": "-3"}, ("column 'age_years'", "minimum")),
        (
            {"format": "mat", "delimiter": ";"},
            ("column 'delimiter'", "must be empty unless format is delimited"),
        ),
        (
            {"format": "c3d", "channel_rates": "ANG=50"},
            ("column 'channel_rates'", "not supported for format c3d"),
        ),
        ({"channel_rates": "ANG=fast"}, ("column 'channel_rates'", "'fast'", "auto")),
        ({"channel_rates": "ANG=0"}, ("column 'channel_rates'", "> 0")),
        ({"channel_rates": "ANG=50;ANG=60"}, ("column 'channel_rates'", "twice")),
        ({"channel_rates": "ANG=4000"}, ("column 'channel_rates'", "above sampling_rate_hz=2000")),
        ({"channel_rates": "EMG1=1000"}, ("column 'channel_rates'", "EMG of BIClong", "1000 Hz")),
        ({"channel_rates": "EMG2=auto"}, ("column 'channel_rates'", "EMG of TRIlong", "auto")),
        (
            {
                "format": "delimited",
                "delimiter": ";",
                "columns": ",".join(HEADER),
                "channel_rates": "Aux=200",
            },
            ("column 'channel_rates'", "'Aux' is not one of the columns"),
        ),
        ({"angle_unit": "raw"}, ("column 'angle_calibration'", "raw needs angle_calibration")),
        ({"angle_calibration": "2048=0,3186=100"}, ("column 'angle_unit'", "only for angle_unit raw")),
        (
            {"angle_unit": "rad", "angle_calibration": "2048=0,3186=100"},
            ("column 'angle_unit'", "only for angle_unit raw"),
        ),
        (
            {
                "angle_unit": "raw",
                "angle_calibration": "2048=0,3186=100",
                "angle_channel": "",
                "segmentation": "emg",
            },
            ("column 'angle_channel'", "angle_calibration needs angle_channel"),
        ),
        (
            {"angle_unit": "raw", "angle_calibration": "2048=0"},
            ("column 'angle_calibration'", "does not match"),
        ),
        (
            {"angle_unit": "raw", "angle_calibration": "a=0,b=1"},
            ("column 'angle_calibration'", "'a' is not a number"),
        ),
        (
            {"angle_unit": "raw", "angle_calibration": "2048=0,2048=90"},
            ("column 'angle_calibration'", "different"),
        ),
        (
            {"angle_unit": "raw", "angle_calibration": "scale=0,offset_deg=3"},
            ("column 'angle_calibration'", "0"),
        ),
        (
            {"angle_unit": "raw", "angle_calibration": "scale=1,offset=3"},
            ("column 'angle_calibration'", "expected"),
        ),
        ({"start_angle_deg": "20"}, ("column 'start_angle_deg'", "without a goniometer")),
        (
            {"angle_channel": "", "segmentation": "emg", "start_angle_deg": "200"},
            ("column 'start_angle_deg'",),
        ),
        (
            {"angle_channel": "", "segmentation": "emg", "start_angle_deg": "-31"},
            ("column 'start_angle_deg'",),
        ),
        (
            {"hand_load_kg": "2"},
            ("column 'hand_load_distance_m'", "hand_load_kg > 0 needs hand_load_distance_m"),
        ),
        ({"hand_load_kg": "-1"}, ("column 'hand_load_kg'", "minimum")),
        ({"hand_load_kg": "60", "hand_load_distance_m": "0.3"}, ("column 'hand_load_kg'", "maximum")),
        ({"hand_load_distance_m": "0.3"}, ("column 'hand_load_kg'", "only for a hand load")),
        (
            {"hand_load_kg": "0", "hand_load_distance_m": "0.3"},
            ("column 'hand_load_kg'", "only for a hand load"),
        ),
        ({"hand_load_kg": "2", "hand_load_distance_m": "0"}, ("column 'hand_load_distance_m'",)),
        ({"hand_load_kg": "2", "hand_load_distance_m": "1.5"}, ("column 'hand_load_distance_m'", "maximum")),
        ({"forearm_scale": "0.2"}, ("column 'forearm_scale'", "minimum")),
        ({"humerus_scale": "x"}, ("column 'humerus_scale'",)),
        ({"forearm_mass_kg": "0"}, ("column 'forearm_mass_kg'",)),
        ({"sampling_rate_hz": "0"}, ("column 'sampling_rate_hz'", "less than or equal to the minimum")),
        ({"sampling_rate_hz": "-2000"}, ("column 'sampling_rate_hz'",)),
        ({"sampling_rate_hz": ""}, ("column 'sampling_rate_hz'", "required")),
        ({"emg_scale_to_mv": "0"}, ("column 'emg_scale_to_mv'",)),
        ({"angle_sign": "2"}, ("column 'angle_sign'", "not one of")),
        ({"angle_unit": "grad"}, ("column 'angle_unit'",)),
        ({"format": "delimited", "delimiter": ";"}, ("column 'columns'", "delimiter and columns")),
        ({"format": "delimited", "columns": ",".join(HEADER)}, ("column 'delimiter'",)),
        ({"format": "delimited", "delimiter": "|", "columns": "a"}, ("column 'delimiter'",)),
        ({"format": "delimited", "delimiter": ";", "columns": "EMG1,EMG2"}, ("column 'channels'", "'EMG3'")),
        (
            {"format": "delimited", "delimiter": ";", "columns": "EMG1,EMG1,EMG2,EMG3,ANG"},
            ("column 'columns'", "unique"),
        ),
        ({"delimiter": ";"}, ("column 'delimiter'", "must be empty unless format is delimited")),
        ({"angle_channel": "", "segmentation": "angle"}, ("column 'angle_channel'", "needs angle_channel")),
        ({"angle_channel": "", "segmentation": ""}, ("column 'angle_channel'", "needs angle_channel")),
        ({"angle_channel": "EMG1"}, ("column 'angle_channel'", "also an EMG channel")),
        ({"trials": "data/raw/P01/missing.csv"}, ("column 'trials'", "missing.csv", "not found")),
        ({"trials": "data/raw/P01/trial01.csv;data/raw/P01/trial01.csv"}, ("column 'trials'", "unique")),
    ],
)
def test_bad_sheet_rows_name_sheet_row_participant_and_column(sheet_root, overrides, fragments):
    path = write_sheet(
        sheet_root, [sheet_row(), sheet_row(**{"participant_id": "P02", **overrides})], name="bad.tsv"
    )
    pid = overrides.get("participant_id", "P02")
    with raises_input_error("bad.tsv", "row 2", f"(participant '{pid}')", *fragments):
        sheets.load_participants(path)


def test_duplicate_participant_ids(sheet_root):
    path = write_sheet(sheet_root, [sheet_row(), sheet_row()])
    with raises_input_error("participants.tsv", "row 2", "column 'participant_id'", "first in row 1"):
        sheets.load_participants(path)


def test_sheet_header_problems(sheet_root):
    row = sheet_row()
    row["sampling_rate"] = row.pop("sampling_rate_hz")
    with raises_input_error("participants.tsv", "column 'sampling_rate_hz'", "missing from the header"):
        sheets.load_participants(write_sheet(sheet_root, [row]))
    row = sheet_row()
    row["notes"] = "x"
    with raises_input_error("participants.tsv", "column 'notes'", "unknown column"):
        sheets.load_participants(write_sheet(sheet_root, [row]))
    path = sheet_root / "config" / "dup.tsv"
    path.write_text("participant_id\tsex\tsex\nP01\tM\tF\n")
    with raises_input_error("dup.tsv", "column 'sex'", "twice"):
        sheets.load_participants(path)
    empty = sheet_root / "config" / "empty.tsv"
    empty.write_text("\t".join(sheet_row()) + "\n")
    with raises_input_error("empty.tsv", "no participant rows"):
        sheets.load_participants(empty)
    with raises_input_error("absent.tsv", "not found"):
        sheets.load_participants(sheet_root / "config" / "absent.tsv")


def test_sheet_line_with_wrong_field_count_and_absolute_trial_path(sheet_root):
    path = write_sheet(sheet_root, [sheet_row(), sheet_row(participant_id="P02")])
    lines = path.read_text().splitlines()
    lines[2] = lines[2].rsplit("\t", 1)[0]  # drop the last field of line 3
    path.write_text("\n\n".join(lines) + "\n")  # blank lines between rows are skipped
    with raises_input_error("participants.tsv", "line 5", "expected 14 tab-separated fields", "found 13"):
        sheets.load_participants(path)
    absolute = str(sheet_root / "data/raw/P01/trial01.csv")
    path = write_sheet(sheet_root, [sheet_row(trials=absolute)])
    with raises_input_error("participants.tsv", "row 1", "column 'trials'", "absolute"):
        sheets.load_participants(path)


def test_sheet_with_bom_and_crlf(sheet_root):
    path = write_sheet(sheet_root, [sheet_row()])
    path.write_bytes(b"\xef\xbb\xbf" + path.read_bytes().replace(b"\n", b"\r\n"))
    sheet = sheets.load_participants(path)
    assert list(sheet.columns)[0] == "participant_id" and sheet.loc["P01", "channels"].endswith("EMG3")


def test_sheet_root_argument(tmp_path):
    write_text(tmp_path / "elsewhere/data/raw/P01/trial01.csv", table(10), delimiter=",", header=HEADER)
    path = write_sheet(tmp_path, [sheet_row()])
    with raises_input_error("participants.tsv", "trial01.csv", "not found"):
        sheets.load_participants(path)
    assert list(sheets.load_participants(path, root=tmp_path / "elsewhere").index) == ["P01"]


def test_custom_muscle_set(sheet_root):
    path = write_sheet(sheet_root, [sheet_row(channels="DELT=EMG1")])
    with raises_input_error("column 'channels'", "'DELT'"):
        sheets.load_participants(path)
    sheet = sheets.load_participants(path, muscles=("DELT", "BIClong"))
    (rec,) = readers.read_participant(
        sheet.loc["P01"], root=sheet_root, max_gap_samples=0, muscles=("DELT", "BIClong")
    )
    assert list(rec.emg_mv) == ["DELT"] and rec.absent_muscles == ("BIClong",)
    spec = sheets.participant_spec(sheet.loc["P01"], muscles=("DELT",))
    with raises_input_error("column 'channels'", "'DELT'"):
        readers.read_trial(spec, sheet_root / "data/raw/P01/trial01.csv", max_gap_samples=0)


def test_schema_is_usable_by_snakemake_validate(sheet_root):
    from snakemake.exceptions import WorkflowError
    from snakemake.utils import validate

    good = sheets.load_participants(write_sheet(sheet_root, [sheet_row()]))
    validate(sheets.typed_participants(good), str(sheets.SCHEMA_PATH))
    bad = good.copy()
    bad.loc["P01", "sampling_rate_hz"] = "0"
    with pytest.raises(WorkflowError):
        validate(sheets.typed_participants(bad), str(sheets.SCHEMA_PATH))


def test_schema_documents_every_design_column():
    import yaml

    schema = yaml.safe_load(sheets.SCHEMA_PATH.read_text())
    design_columns = [
        "participant_id",
        "sex",
        "age_years",
        "trials",
        "format",
        "delimiter",
        "columns",
        "sampling_rate_hz",
        "channel_rates",
        "channels",
        "emg_scale_to_mv",
        "angle_channel",
        "angle_unit",
        "angle_calibration",
        "angle_sign",
        "segmentation",
        "start_angle_deg",
        "hand_load_kg",
        "hand_load_distance_m",
        "humerus_scale",
        "forearm_scale",
        "forearm_mass_kg",
    ]
    assert list(schema["properties"]) == design_columns
    for name, prop in schema["properties"].items():
        assert prop.get("description") and prop.get("type"), name


# ----------------------------------------------------------------------------------------------------------
# Small pure functions and errors
# ----------------------------------------------------------------------------------------------------------
def test_parse_channels():
    assert sheets.parse_channels(" BIClong = EMG 1 ;BRD=c3") == {"BIClong": "EMG 1", "BRD": "c3"}
    for bad in ("", "BIClong", "BIClong=EMG1;", "=EMG1", "A=B=C", "A=x;B=x"):
        with pytest.raises(ValueError):
            sheets.parse_channels(bad)


def test_find_gaps_and_interpolate_gaps():
    assert gaps.find_gaps(np.zeros(5, dtype=bool)) == ()
    assert gaps.find_gaps(np.array([1, 1, 0, 0, 1, 0, 1, 1, 1], dtype=bool)) == ((0, 2), (4, 1), (6, 3))
    x = np.array([2.0, np.nan, np.nan, np.nan, 10.0])
    np.testing.assert_array_equal(gaps.interpolate_gaps(x), [2.0, 4.0, 6.0, 8.0, 10.0])
    assert np.isnan(x[1])  # input untouched
    with pytest.raises(ValueError):
        gaps.interpolate_gaps(np.array([np.nan, 1.0]))


def test_input_error_is_value_error_and_pickles():
    err = InputError("bad", file="x.tsv", row=3, participant="P01", column="format")
    assert isinstance(err, EmgsimError) and isinstance(err, ValueError)
    assert str(err) == "x.tsv: row 3 (participant 'P01'), column 'format': bad"
    again = pickle.loads(pickle.dumps(err))
    assert str(again) == str(err) and again.column == "format" and again.row == 3


@pytest.mark.parametrize("module", [gaps, sheets, readers, emgsim.errors])
def test_docstring_examples(module):
    result = doctest.testmod(module, raise_on_error=False)
    assert result.attempted > 0 and result.failed == 0


def test_default_muscles_are_the_model_muscles():
    assert sheets.participant_spec(sheet_row(channels="BRA=EMG1")).channels == {"BRA": "EMG1"}
    assert emgsim.MUSCLES == ("BIClong", "TRIlong", "BRA", "BRD")
