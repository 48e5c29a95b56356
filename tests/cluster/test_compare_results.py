"""The byte-for-byte results comparison used by the real-Slurm test (tests/cluster/run_slurm_test.sh)."""

from __future__ import annotations

from pathlib import Path

import pytest
from compare_results import compare_trees, main


def _tree(root: Path, files: dict[str, bytes]) -> Path:
    for rel, data in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data)
    return root


BASE = {
    "preprocessed/T01/cycles.tsv": b"trial\tcycle\ntrial01\t1\n",
    "preprocessed/T01/activations.parquet": bytes(range(256)),
    "logs/preprocess/T01.log": b"took 3.1 s\n",
    "benchmarks/preprocess/T01.tsv": b"s\tmax_rss\n3.1\t300\n",
}


def test_identical_trees_are_equal_and_run_records_are_skipped(tmp_path) -> None:
    a = _tree(tmp_path / "a", BASE)
    b = _tree(tmp_path / "b", {**BASE, "logs/preprocess/T01.log": b"took 9.9 s\n"})
    result = compare_trees(a, b)
    assert result.equal
    assert result.identical == ("preprocessed/T01/activations.parquet", "preprocessed/T01/cycles.tsv")
    assert result.skipped == ("benchmarks/preprocess/T01.tsv", "logs/preprocess/T01.log")
    assert main([str(a), str(b)]) == 0


def test_one_changed_byte_is_a_difference(tmp_path) -> None:
    changed = bytearray(BASE["preprocessed/T01/activations.parquet"])
    changed[100] ^= 1
    a = _tree(tmp_path / "a", BASE)
    b = _tree(tmp_path / "b", {**BASE, "preprocessed/T01/activations.parquet": bytes(changed)})
    result = compare_trees(a, b)
    assert not result.equal
    assert result.differing == ("preprocessed/T01/activations.parquet",)
    assert main([str(a), str(b)]) == 1


def test_a_file_on_one_side_only_is_a_difference(tmp_path) -> None:
    a = _tree(tmp_path / "a", {**BASE, "preprocessed/T01/report.json": b"{}"})
    b = _tree(tmp_path / "b", BASE)
    result = compare_trees(a, b)
    assert not result.equal
    assert result.only_in_a == ("preprocessed/T01/report.json",) and result.only_in_b == ()


def test_nothing_compared_is_not_equality(tmp_path) -> None:
    only_records = {k: v for k, v in BASE.items() if k.startswith(("logs/", "benchmarks/"))}
    result = compare_trees(_tree(tmp_path / "a", only_records), _tree(tmp_path / "b", only_records))
    assert not result.equal


def test_missing_folder_is_a_clear_error(tmp_path) -> None:
    with pytest.raises(ValueError, match="missing.*not a folder"):
        compare_trees(tmp_path / "missing", _tree(tmp_path / "b", BASE))


def test_provenance_may_differ_only_in_its_time_stamp(tmp_path) -> None:
    doc_a = b'{"outputs": {"x": {"rule": "r"}}, "run": {"written_utc": "2026-12-13T20:09:13Z"}}'
    doc_b = b'{"outputs": {"x": {"rule": "r"}}, "run": {"written_utc": "2026-12-13T20:11:43Z"}}'
    doc_c = b'{"outputs": {"x": {"rule": "other"}}, "run": {"written_utc": "2026-12-13T20:11:43Z"}}'
    a = _tree(tmp_path / "a", {**BASE, "provenance.json": doc_a})
    assert compare_trees(a, _tree(tmp_path / "b", {**BASE, "provenance.json": doc_b})).equal
    result = compare_trees(a, _tree(tmp_path / "c", {**BASE, "provenance.json": doc_c}))
    assert result.differing == ("provenance.json",)
    # the same time-stamp difference anywhere else is a real difference
    d = _tree(tmp_path / "d", {**BASE, "tables/metadata.json": doc_a})
    e = _tree(tmp_path / "e", {**BASE, "tables/metadata.json": doc_b})
    assert compare_trees(d, e).differing == ("tables/metadata.json",)
