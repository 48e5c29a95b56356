"""Tests of emgsim.biomech.sto.read_sto on real OpenSim files and on hand-made edge cases.

The corpus (tests/fixtures/opensim_sto/, see its README.md) holds files written by OpenSim and its SIMM
predecessors, copied from opensim-org/opensim-models. Each expectation is independent of the reader: the shape
is counted here by plain text splitting, and also pinned to the shape OpenSim 4.6's own ``Storage`` reader
gives (checked once when the corpus was chosen; the ``opensim``-marked test repeats the check with OpenSim's
``TimeSeriesTable``). Synthetic files are written byte by byte into ``tmp_path``.
"""

from __future__ import annotations

import logging
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from emgsim.biomech.columns import Columns
from emgsim.biomech.sto import StoFormatError, read_sto, read_sto_columns, write_sto

ROOT = Path(__file__).resolve().parents[1]
CORPUS = ROOT / "tests" / "fixtures" / "opensim_sto"

# file -> (rows, columns including time), as OpenSim 4.6 ``Storage`` reads it.
EXPECTED_SHAPE = {
    "arm26_states.sto": (309, 17),
    "arm26_controls.sto": (309, 7),
    "arm26_InverseKinematics.mot": (121, 3),
    "crouch2.mot": (101, 18),
    "exoskeleton_actuation_toeoff_13p_r.sto": (93, 2),
    "subject02_running_grf.mot": (601, 42),
    "OptimalJump_IntialStates.sto": (1, 171),
    "subject01_walk1_Actuation_force.sto": (29, 101),
    "subject01_walk1_grf_first200.mot": (200, 19),
}
# file -> header counts that disagree with the data (each must appear in exactly one warning).
EXPECTED_WARNINGS = {
    "crouch2.mot": ["nRows=120"],  # as distributed: the header says 120 rows, the file has 101
    "subject02_running_grf.mot": ["datarows=901"],  # as distributed: 601 rows
    "subject01_walk1_grf_first200.mot": ["datarows=9009"],  # truncated to its first 200 rows for the corpus
}
# file -> (name, in_degrees) from the header.
EXPECTED_ATTRS = {
    "arm26_states.sto": ("arm26_states", False),
    "arm26_InverseKinematics.mot": ("Coordinates", True),
    "crouch2.mot": ("crouch2_gait", True),
    "subject02_running_grf.mot": ("subject02_running.mot", None),  # SIMM header: no inDegrees line
    "OptimalJump_IntialStates.sto": ("initial_states", None),  # old style: no version, no inDegrees
}


def corpus_files() -> list[Path]:
    return sorted(p for p in CORPUS.iterdir() if p.suffix in (".sto", ".mot"))


def count_by_text(path: Path) -> tuple[int, int, list[str]]:
    """(data rows, labels, raw label fields) by plain text splitting, without the reader."""
    lines = path.read_bytes().decode("utf-8").replace("\r\n", "\n").split("\n")
    end = [i for i, line in enumerate(lines) if line.strip().lower() == "endheader"][0]
    rest = [line for line in lines[end + 1 :] if line.strip()]
    label_line = rest[0]
    raw = label_line.split("\t") if "\t" in label_line else label_line.split(" ")
    return len(rest) - 1, len([f for f in raw if f.strip()]), raw


def write(tmp_path: Path, text: str, name: str = "t.sto") -> Path:
    path = tmp_path / name
    path.write_bytes(text.encode("utf-8"))
    return path


HEADER = "x\nversion=1\nnRows=2\nnColumns=3\ninDegrees=no\nendheader\n"


# ----------------------------------------------------------------------------------------------- corpus


def test_corpus_is_the_documented_one():
    names = [p.name for p in corpus_files()]
    assert sorted(names) == sorted(EXPECTED_SHAPE)
    readme = (CORPUS / "README.md").read_text(encoding="utf-8")
    for name in [*names, "unsupported/placement_orientations.sto"]:
        assert f"`{name}`" in readme, name
    assert (CORPUS / "LICENSE.md").is_file()
    assert sum(p.stat().st_size for p in CORPUS.rglob("*") if p.is_file()) < 1_000_000


@pytest.mark.parametrize("path", corpus_files(), ids=lambda p: p.name)
def test_corpus_file_reads(path, caplog):
    with caplog.at_level(logging.WARNING, logger="emgsim"):
        df = read_sto(path)
    n_rows, n_labels, raw_labels = count_by_text(path)
    assert df.shape == (n_rows, n_labels) == EXPECTED_SHAPE[path.name]
    labels = list(df.columns)
    assert all(isinstance(c, str) and c and c == c.strip() for c in labels)
    assert labels == [f.strip() for f in raw_labels if f.strip()]
    assert len(set(labels)) == len(labels)
    assert labels[0] == "time"
    assert df.dtypes.eq(np.float64).all()
    assert np.all(np.diff(df["time"].to_numpy()) > 0)
    expected = EXPECTED_WARNINGS.get(path.name, [])
    warnings = df.attrs["header_warnings"]
    assert len(warnings) == len(expected)
    for key, message in zip(expected, warnings, strict=True):
        assert key in message and str(path) in message
    logged = [r.getMessage() for r in caplog.records if r.name == "emgsim"]
    assert logged == warnings
    if path.name in EXPECTED_ATTRS:
        assert (df.attrs["name"], df.attrs["in_degrees"]) == EXPECTED_ATTRS[path.name]


@pytest.mark.parametrize("name", ["arm26_states.sto", "subject02_running_grf.mot"])
def test_columns_reader_gives_the_frame_readers_table(name):
    """read_sto_columns (no pandas) holds what read_sto's DataFrame holds: labels, values, attrs."""
    path = CORPUS / name
    cols, df = read_sto_columns(path), read_sto(path)
    assert list(cols.names) == list(df.columns) and cols.values.shape == df.shape
    assert np.array_equal(cols.values, df.to_numpy())
    assert cols.attrs == df.attrs
    assert np.array_equal(cols["time"], df["time"].to_numpy()) and "time" in cols
    with pytest.raises(KeyError, match="no_such_column"):
        cols["no_such_column"]


def test_columns_refuse_a_shape_that_does_not_fit_the_names():
    with pytest.raises(ValueError, match="shape"):
        Columns(("time", "q"), np.zeros((3, 3)))
    with pytest.raises(ValueError, match="duplicate"):
        Columns(("q", "q"), np.zeros((3, 2)))
    frame = Columns(("time", "q"), np.arange(6.0).reshape(3, 2), {"name": "x"}).to_frame()
    assert list(frame.columns) == ["time", "q"] and frame["q"].tolist() == [1.0, 3.0, 5.0]
    assert frame.attrs == {"name": "x"}


def test_corpus_values_match_the_text():
    """First and last data rows equal a plain float() of the file's fields (padded, trailing-tab file)."""
    path = CORPUS / "subject01_walk1_grf_first200.mot"
    lines = [line for line in path.read_text(encoding="utf-8").split("\n") if line.strip()]
    first = [float(v) for v in lines[6].split("\t") if v.strip()]
    last = [float(v) for v in lines[-1].split("\t") if v.strip()]
    df = read_sto(path)
    np.testing.assert_array_equal(df.iloc[0].to_numpy(), first)
    np.testing.assert_array_equal(df.iloc[-1].to_numpy(), last)
    assert lines[5].startswith(" ") and lines[5].endswith("\t")  # padded labels and a trailing tab
    assert df.columns[1] == "right_foot_force_vx"


def test_corpus_space_separated_file():
    path = CORPUS / "exoskeleton_actuation_toeoff_13p_r.sto"
    assert "\t" not in path.read_text(encoding="utf-8")
    df = read_sto(path)
    assert list(df.columns) == ["time", "PlantarFlexAssist"]
    assert df["time"].iloc[0] == 0.654092 and df["PlantarFlexAssist"].iloc[1] == 0.404046


def test_corpus_quaternion_table_is_refused_clearly():
    path = CORPUS / "unsupported" / "placement_orientations.sto"
    with pytest.raises(StoFormatError, match=r"DataType=Quaternion is not supported") as info:
        read_sto(path)
    assert str(path) in str(info.value)


@pytest.mark.opensim
def test_corpus_equals_opensim_time_series_table(tmp_path):
    """OpenSim 4.6's ``TimeSeriesTable`` (own process) reads the same labels and values (it refuses
    space-separated files, which read_sto accepts)."""
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", "")}
    for path in corpus_files():
        if path.name == "exoskeleton_actuation_toeoff_13p_r.sto":
            continue
        out = tmp_path / f"{path.stem}.csv"
        cmd = [sys.executable, "-m", "emgsim.biomech.opensim_reference", "read-sto", "--sto", str(path)]
        proc = subprocess.run([*cmd, "--out", str(out)], env=env, capture_output=True, text=True, timeout=600)
        assert proc.returncode == 0, proc.stderr[-2000:]
        theirs = pd.read_csv(out)
        ours = read_sto(path)
        assert list(theirs.columns) == list(ours.columns), path.name
        np.testing.assert_array_equal(theirs.to_numpy(), ours.to_numpy(), err_msg=path.name)


# -------------------------------------------------------------------------------------- synthetic: labels


def test_space_separated_labels_and_data(tmp_path):
    df = read_sto(write(tmp_path, HEADER + "time   a b\n0 1   2\n0.5  3 4\n"))
    assert list(df.columns) == ["time", "a", "b"]
    np.testing.assert_array_equal(df.to_numpy(), [[0, 1, 2], [0.5, 3, 4]])
    assert df.attrs["header_warnings"] == []


def test_trailing_tabs_on_labels_and_data(tmp_path):
    df = read_sto(write(tmp_path, HEADER + "time\ta\tb\t\n0\t1\t2\t\n0.5\t3\t4\t \n"))
    assert list(df.columns) == ["time", "a", "b"]
    np.testing.assert_array_equal(df.to_numpy(), [[0, 1, 2], [0.5, 3, 4]])


def test_padded_labels_and_values_are_stripped(tmp_path):
    text = HEADER + "     time\t   a \t b\n    0\t  1\t2  \n  0.5\t3\t   4\n"
    df = read_sto(write(tmp_path, text))
    assert list(df.columns) == ["time", "a", "b"]
    np.testing.assert_array_equal(df.to_numpy(), [[0, 1, 2], [0.5, 3, 4]])


def test_labels_with_inner_spaces_stay_whole_in_tab_files(tmp_path):
    text = "x\nendheader\ntime\tleft knee\tb\n0\t1\t2\n"
    assert list(read_sto(write(tmp_path, text)).columns) == ["time", "left knee", "b"]


def test_crlf_line_endings(tmp_path):
    text = HEADER.replace("\n", "\r\n") + "time\ta\tb\t\r\n0\t1\t2\t\r\n0.5\t3\t4\r\n"
    path = write(tmp_path, text)
    assert b"\r\n" in path.read_bytes()
    df = read_sto(path)
    assert list(df.columns) == ["time", "a", "b"] and df.attrs["name"] == "x"
    np.testing.assert_array_equal(df.to_numpy(), [[0, 1, 2], [0.5, 3, 4]])
    assert df.attrs["in_degrees"] is False and df.attrs["header_warnings"] == []


def test_utf8_bom_and_blank_lines(tmp_path):
    text = "\ufeffx\nversion=1\n\nendheader\n\ntime\ta\n0\t1\n\n1\t2\n\n"
    df = read_sto(write(tmp_path, text))
    assert df.attrs["name"] == "x" and df.shape == (2, 2)


# -------------------------------------------------------------------------------------- synthetic: header


def test_nrows_mismatch_reads_and_warns(tmp_path, caplog):
    path = write(tmp_path, HEADER.replace("nRows=2", "nRows=5") + "time\ta\tb\n0\t1\t2\n1\t3\t4\n")
    with caplog.at_level(logging.WARNING, logger="emgsim"):
        df = read_sto(path)
    assert df.shape == (2, 3)
    (warning,) = df.attrs["header_warnings"]
    assert "nRows=5" in warning and "2 rows" in warning and str(path) in warning
    assert [r.getMessage() for r in caplog.records if r.name == "emgsim"] == [warning]
    assert all(r.levelno == logging.WARNING for r in caplog.records if r.name == "emgsim")


def test_ncolumns_mismatch_and_bad_counts_read_and_warn(tmp_path):
    text = "x\nversion=1\nnRows=two\nnColumns=4\ninDegrees=maybe\nendheader\ntime\ta\tb\n0\t1\t2\n"
    df = read_sto(write(tmp_path, text))
    assert df.shape == (1, 3) and df.attrs["in_degrees"] is None
    warnings = df.attrs["header_warnings"]
    assert len(warnings) == 3
    assert any("nColumns=4" in w and "3 columns" in w for w in warnings)
    assert any("nRows='two'" in w for w in warnings)
    assert any("inDegrees='maybe'" in w for w in warnings)


def test_header_attrs_and_entries(tmp_path):
    df = read_sto(
        write(tmp_path, HEADER.replace("inDegrees=no", "inDegrees=yes") + "time\ta\tb\n0\t1\t2\n1\t1\t1\n")
    )
    assert df.attrs["name"] == "x" and df.attrs["in_degrees"] is True
    assert df.attrs["header"] == {"version": "1", "nRows": "2", "nColumns": "3", "inDegrees": "yes"}


def test_opensim4_header_without_name_line(tmp_path):
    text = "DataRate=100.000000\nDataType=double\nversion=3\nOpenSimVersion=4.6\nendheader\ntime\ta\n0\t1\n"
    df = read_sto(write(tmp_path, text))
    assert df.attrs["name"] == "" and df.attrs["in_degrees"] is None
    assert df.attrs["header"]["OpenSimVersion"] == "4.6" and df.attrs["header"]["DataType"] == "double"


def test_old_style_header_and_simm_mot_header(tmp_path):
    old = read_sto(
        write(tmp_path, "old name\t\t\nnRows=1\t\t\nnColumns=2\t\t\nendheader\t\t\ntime\ta\t\n0\t1\t\n")
    )
    assert old.attrs["name"] == "old name" and old.attrs["header_warnings"] == []
    simm = "name walk.mot\ndatacolumns 2\ndatarows 3\nrange 0 1\nendheader\ntime\ta\n0\t1\n1\t2\n"
    mot = read_sto(write(tmp_path, simm, "t.mot"))
    assert mot.attrs["name"] == "walk.mot"
    assert mot.attrs["header"]["range"] == "0 1"
    (warning,) = mot.attrs["header_warnings"]
    assert "datarows=3" in warning and "2 rows" in warning


def test_mot_with_storage_and_simm_blocks(tmp_path):
    text = (
        "Coordinates\nversion=1\nnRows=2\nnColumns=2\ninDegrees=yes\n\n# SIMM Motion File Header:\n"
        "name Coordinates\ndatacolumns 2\ndatarows 2\notherdata 1\nrange 0.000000 1.000000\nendheader\n"
        "time\tknee\n0\t10\n1\t20\n"
    )
    df = read_sto(write(tmp_path, text, "c.mot"))
    assert df.attrs["name"] == "Coordinates" and df.attrs["in_degrees"] is True
    assert df.attrs["header_warnings"] == []


def test_repeated_times_are_kept(tmp_path):
    """OpenSim RRA/CMC outputs repeat a time at restarts; the reader keeps the data as written."""
    df = read_sto(write(tmp_path, "x\nendheader\ntime\ta\n0\t1\n0\t2\n1\t3\n"))
    np.testing.assert_array_equal(df["time"], [0, 0, 1])


def test_write_read_round_trip(tmp_path):
    rng = np.random.default_rng(3)
    df = pd.DataFrame({"time_s": np.linspace(0, 1, 7), "/forceset/m/activation": rng.random(7)})
    path = write_sto(tmp_path / "r.sto", df, name="states", in_degrees=True)
    back = read_sto(path)
    assert list(back.columns) == ["time", "/forceset/m/activation"]
    np.testing.assert_array_equal(back.to_numpy(), df.to_numpy())
    assert back.attrs["name"] == "states" and back.attrs["in_degrees"] is True
    assert back.attrs["header_warnings"] == []
    write_sto(tmp_path / "r2.sto", back, name="states", in_degrees=True)
    assert (tmp_path / "r2.sto").read_bytes() == path.read_bytes()


def test_values_are_written_as_17_significant_digits_each(tmp_path):
    """Every value is ``format(v, ".17g")`` (the shortest text that reads back to the same float is not
    required; 17 digits always round-trip), for magnitudes from subnormal to the largest float, signed
    zeros and integers included, whatever way the writer formats a row."""
    rng = np.random.default_rng(11)
    values = rng.normal(size=(40, 5)) * 10.0 ** rng.integers(-300, 300, size=(40, 5))
    values[:, 0] = np.arange(40) * 0.005
    values[0, 1:] = [0.0, -0.0, 5e-324, 1.7976931348623157e308]
    values[1, 1:] = [0.1, -2.5, 3.0, 1e16]
    df = pd.DataFrame(values, columns=["time", "a", "b", "c", "d"])
    path = write_sto(tmp_path / "digits.sto", df, name="digits", in_degrees=False)
    data = path.read_text().splitlines()[7:]
    assert data == ["\t".join(format(float(v), ".17g") for v in row) for row in values]
    np.testing.assert_array_equal(read_sto(path).to_numpy(), values)


# ------------------------------------------------------------------------------------------- bad files


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("x\nversion=1\ntime\ta\n0\t1\n", r"no 'endheader' line"),
        ("x\nendheader\n\n", r"no column-label line after 'endheader' \(line 2\)"),
        ("x\nendheader\ntime\ta\n", r"no data rows after the column labels \(line 3\)"),
        ("x\nendheader\ntime\ta\n\n \n", r"no data rows"),
        ("x\nendheader\ntime\ta\n0\t1\n1\tabc\n", r"line 5: non-numeric value 'abc' in column 'a'"),
        ("x\nendheader\ntime\ta\n0\t1\n1\t\t2\n", r"line 5 has 3 values, expected 2"),
        ("x\nendheader\ntime\ta\n0\t1\n1\n", r"line 5 has 1 values, expected 2"),
        ("x\nendheader\ntime a b\n0 1 2\n1 2 3 4\n", r"line 5 has 4 values, expected 3"),
        ("x\nendheader\ntime\ta\ta\n0\t1\t2\n", r"line 3: duplicate column labels \['a'\]"),
        ("x\nendheader\ntime\t\ta\n0\t1\t2\n", r"line 3: column 2 has an empty label"),
        ("DataType=Vec3\nendheader\ntime\ta\n0\t1,2,3\n", r"DataType=Vec3 is not supported"),
    ],
    ids=[
        "no-endheader",
        "no-labels",
        "no-rows",
        "blank-rows-only",
        "non-numeric",
        "empty-field",
        "short-row",
        "long-row",
        "duplicate-labels",
        "empty-label",
        "non-scalar",
    ],
)
def test_bad_file_raises_naming_file_and_line(tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(StoFormatError, match=message) as info:
        read_sto(path)
    assert str(info.value).startswith(f"{path}: ")


def test_not_utf8_raises(tmp_path):
    path = tmp_path / "latin.sto"
    path.write_bytes("x\nendheader\ntime\tgenou_\xe9\n0\t1\n".encode("latin-1"))
    with pytest.raises(StoFormatError, match=re.escape(f"{path}: not UTF-8 text")):
        read_sto(path)


def test_warning_for_a_single_row(tmp_path):
    df = read_sto(write(tmp_path, "x\nnRows=3\nendheader\ntime\n0\n"))
    assert df.attrs["header_warnings"] == [f"{tmp_path / 't.sto'}: header says nRows=3 but 1 row was read"]
