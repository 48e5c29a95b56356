"""Provenance manifest, audit and report: unit tests and checks on a tiny end-to-end workflow run."""

from __future__ import annotations

import hashlib
import importlib.util
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest

from emgsim import cli
from emgsim.datafiles import config_hash, write_parquet, write_tsv
from emgsim.report import provenance as prov

# Independent expectation: SHA-256 test vector of FIPS 180-2 (appendix B.1).
SHA256_ABC = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
NO_CODE = prov.CodeVersion("0.1.0", "unknown", None, "0" * 64)


# ---------------------------------------------------------------------------------------------------------
# Unit tests
# ---------------------------------------------------------------------------------------------------------


def test_sha256_file_matches_the_fips_test_vector_and_hashlib(tmp_path) -> None:
    (tmp_path / "abc").write_bytes(b"abc")
    assert prov.sha256_file(tmp_path / "abc") == SHA256_ABC
    big = np.random.default_rng(1).bytes(3 * (1 << 20) + 17)  # crosses the 1 MiB chunk boundary
    (tmp_path / "big").write_bytes(big)
    assert prov.sha256_file(tmp_path / "big") == hashlib.sha256(big).hexdigest()


def test_relative_posix_inside_and_outside_the_root(tmp_path) -> None:
    (tmp_path / "a").mkdir()
    assert prov.relative_posix("a/../a/b.txt", root=tmp_path) == "a/b.txt"
    assert prov.relative_posix(tmp_path / "a" / "b.txt", root=tmp_path) == "a/b.txt"
    outside = tmp_path.parent / "elsewhere.txt"
    assert prov.relative_posix(outside, root=tmp_path) == outside.as_posix()
    assert prov.relative_posix("../elsewhere.txt", root=tmp_path) == outside.as_posix()
    # a data folder that is a symbolic link to another disk keeps its path inside the study
    (tmp_path.parent / "disk").mkdir(exist_ok=True)
    (tmp_path / "data").symlink_to(tmp_path.parent / "disk", target_is_directory=True)
    assert prov.relative_posix(tmp_path / "data" / "P01" / "t.csv", root=tmp_path) == "data/P01/t.csv"


def test_config_input_files_finds_files_named_by_config_values(tmp_path) -> None:
    (tmp_path / "config").mkdir()
    for name in ("participants.tsv", "scenarios.yaml", "ref.csv"):
        (tmp_path / "config" / name).write_text("x\n")
    config = {
        "participants": "config/participants.tsv",
        "raw_root": ".",  # a folder, not a file
        "scenarios": {"file": "config/scenarios.yaml", "label": "not a path"},
        "paper": {"tables": ["config/ref.csv", "config/missing.csv"]},
        "n": 3,
    }
    assert prov.config_input_files(config, root=tmp_path) == {
        "config/participants.tsv": "config:participants",
        "config/ref.csv": "config:paper.tables[0]",
        "config/scenarios.yaml": "config:scenarios.file",
    }


def _git(repo: Path, *args: str) -> str:
    return subprocess.run(
        ["git", "-C", str(repo), *args], check=True, capture_output=True, text=True
    ).stdout.strip()


@pytest.mark.skipif(shutil.which("git") is None, reason="git is not installed")
def test_git_state_reports_commit_and_dirty_flag(tmp_path) -> None:
    repo = tmp_path / "repo"
    repo.mkdir()
    _git(repo, "init", "-q")
    (repo / "f.py").write_text("x = 1\n")
    (repo / ".gitignore").write_text("results/\n")
    _git(repo, "add", ".")
    _git(repo, "-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "c")
    head = _git(repo, "rev-parse", "HEAD")
    assert prov.git_state(repo) == (head, False)
    (repo / "results").mkdir()
    (repo / "results" / "out.tsv").write_text("ignored\n")
    assert prov.git_state(repo) == (head, False), "ignored files do not make the tree dirty"
    (repo / "f.py").write_text("x = 2\n")
    assert prov.git_state(repo) == (head, True)
    assert prov.git_state(tmp_path / "not-a-repo-dir") == ("unknown", None)


def test_version_string_carries_commit_and_dirty_flag() -> None:
    commit = "1a2b3c4d5e6f" + "0" * 28
    assert prov.CodeVersion("0.1.0", commit, False, "f" * 64).version_string == "0.1.0+g1a2b3c4d5e6f"
    assert prov.CodeVersion("0.1.0", commit, True, "f" * 64).version_string == "0.1.0+g1a2b3c4d5e6f.dirty"
    assert (
        prov.CodeVersion("0.1.0", "unknown", None, "abcdef" * 11).version_string == "0.1.0+src.abcdefabcdef"
    )


def test_emgsim_version_in_metadata_is_the_code_version() -> None:
    from emgsim.pipeline.common import provenance_metadata

    meta = provenance_metadata({"a": 1}, participant_id="P01")
    assert meta == {
        "participant_id": "P01",
        "config_sha256": config_hash({"a": 1}),
        "emgsim_version": prov.code_version().version_string,
    }
    commit, _ = prov.git_state(prov.PACKAGE_DIR)
    if commit != "unknown":
        assert commit[:12] in meta["emgsim_version"]


def test_source_tree_hash_tracks_content_and_names_not_times(tmp_path) -> None:
    pkg = tmp_path / "pkg"
    (pkg / "__pycache__").mkdir(parents=True)
    (pkg / "a.py").write_text("a = 1\n")
    first = prov.source_tree_sha256(pkg)
    (pkg / "__pycache__" / "a.cpython-311.pyc").write_bytes(b"\0")
    (pkg / "notes.txt").write_text("not source\n")
    os.utime(pkg / "a.py", (0, 0))
    assert prov.source_tree_sha256(pkg) == first
    (pkg / "a.py").write_text("a = 2\n")
    assert prov.source_tree_sha256(pkg) != first
    (pkg / "a.py").write_text("a = 1\n")
    (pkg / "a.py").rename(pkg / "b.py")
    assert prov.source_tree_sha256(pkg) != first


def test_package_versions_are_sorted_and_match_the_imported_packages() -> None:
    import pyarrow
    import yaml

    versions = prov.package_versions()
    assert list(versions) == sorted(versions)
    assert versions["numpy"] == np.__version__
    assert versions["pandas"] == pd.__version__
    assert versions["pyarrow"] == pyarrow.__version__
    assert versions["pyyaml"] == yaml.__version__
    env = prov.environment_info(snakemake_version="9.9.9")
    assert env["snakemake"] == "9.9.9" and env["packages"] == versions


def _study(tmp_path: Path) -> tuple[Path, dict]:
    """A study folder with a parquet, a TSV and a JSON result, a raw file and a config file."""
    config = {"participants": "config/participants.tsv", "preprocess": {"cutoff_hz": 5.0}}
    (tmp_path / "config").mkdir()
    (tmp_path / "config" / "participants.tsv").write_text("participant_id\nP01\n")
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "trial01.csv").write_text("t,emg\n0,1\n")
    meta = {
        "participant_id": "P01",
        "config_sha256": config_hash(config),
        "emgsim_version": NO_CODE.version_string,
    }
    write_parquet(pd.DataFrame({"x": [1.0, 2.0]}), tmp_path / "results" / "P01" / "a.parquet", metadata=meta)
    write_tsv(pd.DataFrame({"x": [1.5]}), tmp_path / "results" / "P01" / "cycles.tsv")
    (tmp_path / "results" / "P01" / "report.json").write_text(json.dumps(meta))
    return tmp_path, config


def _manifest(root: Path, config: dict) -> Path:
    outputs = {
        f"results/P01/{n}": prov.OutputInfo("preprocess", {"participant": "P01"})
        for n in ("a.parquet", "cycles.tsv", "report.json")
    }
    inputs = {"data/trial01.csv": "raw data", "config/participants.tsv": "config:participants"}
    m = prov.build_manifest(
        config=config, outputs=outputs, inputs=inputs, root=root, code=NO_CODE, environment={"python": "3"}
    )
    path = root / "results" / "provenance.json"
    prov.write_manifest(m, path)
    return path


def test_manifest_records_hashes_rules_and_summary(tmp_path) -> None:
    root, config = _study(tmp_path)
    m = json.loads(_manifest(root, config).read_text())
    assert m["format"] == prov.MANIFEST_FORMAT
    assert m["config"] == config and m["config_sha256"] == config_hash(config)
    rec = m["outputs"]["results/P01/cycles.tsv"]
    data = (root / "results" / "P01" / "cycles.tsv").read_bytes()
    assert rec == {
        "sha256": hashlib.sha256(data).hexdigest(),
        "bytes": len(data),
        "rule": "preprocess",
        "wildcards": {"participant": "P01"},
    }
    assert m["inputs"]["data/trial01.csv"]["kind"] == "raw data"
    assert m["summary"]["n_outputs"] == 3 and m["summary"]["outputs_per_rule"] == {"preprocess": 3}
    assert set(m["run"]) == {"written_utc"}


def test_manifest_is_deterministic_apart_from_the_run_section(tmp_path) -> None:
    root, config = _study(tmp_path)
    first = json.loads(_manifest(root, config).read_text())
    second = json.loads(_manifest(root, config).read_text())
    assert prov.deterministic_part(first) == prov.deterministic_part(second)
    assert "run" not in prov.deterministic_part(first)


def test_manifest_refuses_missing_files_and_double_listing(tmp_path) -> None:
    with pytest.raises(prov.ManifestError, match="results/none.tsv: output file does not exist"):
        prov.build_manifest(
            config={}, outputs={"results/none.tsv": prov.OutputInfo("r")}, inputs={}, root=tmp_path,
            code=NO_CODE, environment={},
        )  # fmt: skip
    (tmp_path / "f").write_text("x")
    with pytest.raises(prov.ManifestError, match="both as output and as input: f"):
        prov.build_manifest(
            config={}, outputs={"f": prov.OutputInfo("r")}, inputs={"f": "raw data"}, root=tmp_path,
            code=NO_CODE, environment={},
        )  # fmt: skip


def test_audit_passes_on_untouched_results(tmp_path) -> None:
    root, config = _study(tmp_path)
    assert prov.audit(_manifest(root, config)) == []


def test_audit_names_a_hand_edited_table(tmp_path) -> None:
    root, config = _study(tmp_path)
    manifest = _manifest(root, config)
    table = root / "results" / "P01" / "cycles.tsv"
    table.write_text(table.read_text().replace("1.5", "1.6"))
    found = prov.audit(manifest)
    assert [(f.path, f.section) for f in found] == [("results/P01/cycles.tsv", "outputs")]
    assert "changed" in found[0].problem and "rule preprocess" in found[0].problem


def test_audit_names_a_changed_raw_file_and_a_missing_result(tmp_path) -> None:
    root, config = _study(tmp_path)
    manifest = _manifest(root, config)
    (root / "data" / "trial01.csv").write_text("t,emg\n0,2\n")
    (root / "results" / "P01" / "report.json").unlink()
    found = {f.path: f for f in prov.audit(manifest)}
    assert set(found) == {"data/trial01.csv", "results/P01/report.json"}
    assert "raw data" in found["data/trial01.csv"].problem
    assert found["results/P01/report.json"].problem.startswith("missing")


def test_audit_names_a_result_from_another_config(tmp_path) -> None:
    root, config = _study(tmp_path)
    manifest = _manifest(root, config)
    other = {**config, "preprocess": {"cutoff_hz": 6.0}}
    meta = {
        "participant_id": "P01",
        "config_sha256": config_hash(other),
        "emgsim_version": NO_CODE.version_string,
    }
    write_parquet(pd.DataFrame({"x": [1.0, 2.0]}), root / "results" / "P01" / "a.parquet", metadata=meta)
    found = [f for f in prov.audit(manifest) if f.path == "results/P01/a.parquet"]
    problems = " | ".join(f.problem for f in found)
    assert "changed" in problems and "another configuration" in problems
    assert config_hash(other)[:12] in problems


def test_audit_names_an_edited_manifest_config(tmp_path) -> None:
    root, config = _study(tmp_path)
    manifest = _manifest(root, config)
    m = json.loads(manifest.read_text())
    m["config"]["preprocess"]["cutoff_hz"] = 6.0
    manifest.write_text(json.dumps(m))
    found = prov.audit(manifest)
    assert any(f.section == "config" and "manifest edited" in f.problem for f in found)
    # config_sha256 was left as written, so the results still match it: only the manifest is flagged.
    assert {f.path for f in found} == {"results/provenance.json"}


def test_audit_notes_an_unchanged_result_from_an_earlier_code_version(tmp_path, capsys) -> None:
    root, config = _study(tmp_path)
    newer = prov.CodeVersion("0.1.0", "f" * 40, False, "0" * 64)
    outputs = {"results/P01/a.parquet": prov.OutputInfo("preprocess", {"participant": "P01"})}
    m = prov.build_manifest(config=config, outputs=outputs, inputs={}, root=root, code=newer, environment={})
    path = root / "results" / "provenance.json"
    prov.write_manifest(m, path)
    found = [f for f in prov.audit(path) if f.section != "unlisted"]  # cycles.tsv, report.json: not listed
    assert [(f.path, f.fatal) for f in found] == [("results/P01/a.parquet", False)]
    assert NO_CODE.version_string in found[0].problem and newer.version_string in found[0].problem
    assert cli.main(["audit", "--manifest", str(path)]) == 0
    assert "NOTE results/P01/a.parquet: made by another code version" in capsys.readouterr().out
    assert cli.main(["audit", "--manifest", str(path), "--strict"]) == 1


def test_provenance_step_records_directory_outputs_file_by_file_and_the_summary(tmp_path) -> None:
    root, config = _study(tmp_path)
    nb = root / "results" / "notebooks"
    nb.mkdir()
    (nb / "b.ipynb").write_text("{}")
    (nb / "a.ipynb").write_text("[]")
    m = prov.provenance_step(
        config=config,
        outputs={
            "results/notebooks": {"rule": "notebooks", "wildcards": {}},
            str(root / "results" / "P01" / "cycles.tsv"): {
                "rule": "preprocess",
                "wildcards": {"participant": "P01"},
            },
        },
        inputs={"data/trial01.csv": "raw data"},
        manifest=root / "results" / "provenance.json",
        summary=root / "results" / "provenance.html",
        root=root,
        check_records=False,  # files written by hand here, without creation records (tests/hardening)
    )
    assert list(m["outputs"]) == [
        "results/P01/cycles.tsv",
        "results/notebooks/a.ipynb",
        "results/notebooks/b.ipynb",
        "results/provenance.html",
    ]
    assert m["outputs"]["results/notebooks/a.ipynb"]["rule"] == "notebooks"
    assert m["outputs"]["results/provenance.html"]["rule"] == "provenance"
    assert json.loads((root / "results" / "provenance.json").read_text()) == m
    found = prov.audit(root / "results" / "provenance.json")
    assert [(f.path, f.section) for f in found] == [
        ("results/P01/a.parquet", "unlisted"),
        ("results/P01/report.json", "unlisted"),
    ]


def test_audit_notes_a_file_in_results_that_the_manifest_does_not_list(tmp_path, capsys) -> None:
    root, config = _study(tmp_path)
    manifest = _manifest(root, config)
    (root / "results" / "logs").mkdir()
    (root / "results" / "logs" / "x.log").write_text("not a result\n")
    (root / "results" / "report.html").write_text("<html></html>\n")
    assert prov.audit(manifest) == []
    (root / "results" / "P01" / "by_hand.tsv").write_text("x\n1\n")
    found = prov.audit(manifest)
    assert [(f.path, f.section, f.fatal) for f in found] == [("results/P01/by_hand.tsv", "unlisted", False)]
    assert cli.main(["audit", "--manifest", str(manifest)]) == 0
    assert "NOTE results/P01/by_hand.tsv: in results/ but not in the manifest" in capsys.readouterr().out
    assert cli.main(["audit", "--manifest", str(manifest), "--strict"]) == 1


def test_read_manifest_errors_name_the_file(tmp_path) -> None:
    with pytest.raises(prov.ManifestError, match="none.json: manifest not found"):
        prov.read_manifest(tmp_path / "none.json")
    (tmp_path / "bad.json").write_text("{not json")
    with pytest.raises(prov.ManifestError, match="bad.json: not a JSON manifest"):
        prov.read_manifest(tmp_path / "bad.json")
    (tmp_path / "other.json").write_text('{"format": "something/2"}')
    with pytest.raises(
        prov.ManifestError, match="other.json: field 'format': expected 'emgsim-provenance/1'"
    ):
        prov.read_manifest(tmp_path / "other.json")


def test_summary_html_lists_every_file_and_escapes_names(tmp_path) -> None:
    root, config = _study(tmp_path)
    m = json.loads(_manifest(root, config).read_text())
    m["outputs"]["results/<b>.tsv"] = {"sha256": "0" * 64, "bytes": 1, "rule": "r", "wildcards": {}}
    page = prov.render_summary_html(m)
    for path, rec in {**m["outputs"], **m["inputs"]}.items():
        assert rec["sha256"] in page, path
    assert "results/&lt;b&gt;.tsv" in page and "<b>" not in page


def test_cli_audit_exit_codes_and_messages(tmp_path, capsys) -> None:
    root, config = _study(tmp_path)
    manifest = _manifest(root, config)
    assert cli.main(["audit", "--manifest", str(manifest)]) == 0
    assert "audit OK: 3 outputs and 2 inputs" in capsys.readouterr().out
    (root / "data" / "trial01.csv").write_text("tampered\n")
    assert cli.main(["audit", "--manifest", str(manifest)]) == 1
    out = capsys.readouterr().out
    assert "MISMATCH data/trial01.csv: changed" in out and "1 mismatch(es)" in out
    assert cli.main(["audit", "--manifest", str(tmp_path / "none.json")]) == 2
    assert "manifest not found" in capsys.readouterr().err


# ---------------------------------------------------------------------------------------------------------
# The tiny end-to-end run: manifest completeness, metadata of every data file, audit, report
# ---------------------------------------------------------------------------------------------------------

#: Files under results/ that are not study results (logs, benchmark timings, the report built afterwards).
#: Not results: logs, timings, the report and the creation records of the outputs (emgsim.report.records).
NOT_RESULTS = (
    "results/logs/",
    "results/benchmarks/",
    "results/report.html",
    "results/report.png",
    "results/.hashes/",
)
#: Wildcard of a rule -> the metadata field a data file made with it must carry.
WILDCARD_FIELDS = {"participant": "participant_id", "scenario": "scenario", "mode": "excitation_mode"}


def _result_files(workdir: Path) -> set[str]:
    return {
        p.relative_to(workdir).as_posix()
        for p in (workdir / "results").rglob("*")
        if p.is_file() and not p.relative_to(workdir).as_posix().startswith(NOT_RESULTS)
    }


@pytest.fixture(scope="module")
def tiny(tiny_study) -> Path:
    return tiny_study


@pytest.mark.workflow
def test_manifest_lists_every_result_with_its_rule(tiny) -> None:
    m = prov.read_manifest(tiny / "results" / "provenance.json")
    assert set(m["outputs"]) | {"results/provenance.json"} == _result_files(tiny)
    for path, rec in m["outputs"].items():
        assert rec["sha256"] == hashlib.sha256((tiny / path).read_bytes()).hexdigest(), path
        assert rec["bytes"] == (tiny / path).stat().st_size
    assert m["outputs"]["results/preprocessed/T01/qc.png"]["rule"] == "preprocess"
    assert m["outputs"]["results/preprocessed/T01/qc.png"]["wildcards"] == {"participant": "T01"}
    assert m["outputs"]["results/provenance.html"]["rule"] == "provenance"
    assert m["inputs"]["data/raw/T01/trial01.csv"]["kind"] == "raw data"
    assert m["inputs"]["config/config.yaml"]["kind"] == "config file"
    assert m["inputs"]["config/participants.tsv"]["kind"] == "config:participants"
    for path, rec in m["inputs"].items():
        assert rec["sha256"] == hashlib.sha256((tiny / path).read_bytes()).hexdigest(), path
    import yaml

    assert m["config"] == yaml.safe_load((tiny / "config" / "config.yaml").read_text())
    assert m["code"]["emgsim_version"] == prov.code_version().version_string
    assert m["environment"]["packages"]["numpy"] == np.__version__


@pytest.mark.workflow
def test_no_absolute_path_of_the_run_folder_in_results(tiny) -> None:
    for rel in _result_files(tiny):
        data = (tiny / rel).read_bytes()
        assert str(tiny).encode() not in data, f"{rel} contains the run folder's absolute path"


@pytest.mark.workflow
def test_every_data_file_carries_participant_scenario_config_and_code_version(tiny) -> None:
    m = prov.read_manifest(tiny / "results" / "provenance.json")
    parquets = [p for p in m["outputs"] if p.endswith(".parquet")]
    assert parquets, "the tiny run wrote no parquet file"
    assert set(parquets) == {p for p in _result_files(tiny) if p.endswith(".parquet")}
    for path in parquets:
        raw = (pq.read_schema(tiny / path).metadata or {}).get(b"emgsim")
        assert raw is not None, f"{path}: no emgsim key-value metadata"
        meta = json.loads(raw)
        assert meta["config_sha256"] == m["config_sha256"], path
        assert meta["emgsim_version"] == m["code"]["emgsim_version"], path
        for wildcard, value in m["outputs"][path]["wildcards"].items():
            field = WILDCARD_FIELDS.get(wildcard, wildcard)
            assert meta.get(field) == value, f"{path}: metadata {field!r} should be {value!r}"
    json_results = [p for p, r in m["outputs"].items() if p.endswith(".json") and r["rule"] != "provenance"]
    assert json_results, "the tiny run wrote no JSON result"
    for path in json_results:
        meta = json.loads((tiny / path).read_text())
        assert meta["config_sha256"] == m["config_sha256"], path
        assert meta["emgsim_version"] == m["code"]["emgsim_version"], path
        for wildcard, value in m["outputs"][path]["wildcards"].items():
            field = WILDCARD_FIELDS.get(wildcard, wildcard)
            assert meta.get(field) == value, f"{path}: field {field!r} should be {value!r}"
    # TSV and PNG results carry no metadata of their own: the manifest is their sidecar (rule, wildcards,
    # and the run's config hash and code version).
    for path, rec in m["outputs"].items():
        if path.startswith("results/preprocessed/"):
            assert rec["wildcards"].get("participant") == path.split("/")[2], path


@pytest.mark.workflow
def test_audit_passes_fresh_and_names_a_tampered_result_and_raw_file(tiny, tmp_path) -> None:
    assert cli.main(["audit", "--manifest", str(tiny / "results" / "provenance.json")]) == 0

    copy = tmp_path / "tampered"
    shutil.copytree(tiny, copy, ignore=shutil.ignore_patterns(".snakemake"))
    table = copy / "results" / "preprocessed" / "T01" / "cycles.tsv"
    lines = table.read_text().splitlines()
    lines[1] = lines[1].replace("\t", "\t9", 1)  # hand-edit one value of the first data row
    table.write_text("\n".join(lines) + "\n")
    raw = copy / "data" / "raw" / "T01" / "trial01.csv"
    with open(raw, "r+b") as fh:
        fh.seek(-4, 2)
        last = fh.read(4)
        fh.seek(-4, 2)
        fh.write(last[:-2] + (b"7\n" if last[-2:] != b"7\n" else b"8\n"))
    found = prov.audit(copy / "results" / "provenance.json")
    assert {f.path for f in found} == {
        "results/preprocessed/T01/cycles.tsv",
        "data/raw/T01/trial01.csv",
    }
    proc = subprocess.run(
        [sys.executable, "-m", "emgsim.cli", "audit"],
        cwd=copy,
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(Path(prov.__file__).parents[2])},
        check=False,
    )
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert "MISMATCH results/preprocessed/T01/cycles.tsv: changed" in proc.stdout
    assert "MISMATCH data/raw/T01/trial01.csv: changed" in proc.stdout


def _load_screenshot_script(repo: Path):
    spec = importlib.util.spec_from_file_location(
        "report_screenshot", repo / "scripts" / "report_screenshot.py"
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_blank_detector_tells_a_blank_page_from_a_rendered_one(repo, tmp_path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shot = _load_screenshot_script(repo)
    white = np.ones((90, 128, 3))
    plt.imsave(tmp_path / "white.png", white)
    assert shot.content_stats(tmp_path / "white.png") == (0.0, 1)
    assert shot.is_blank(tmp_path / "white.png")
    boxed = white.copy()
    boxed[:, :26] = 0.35  # a solid side bar, 20 % of the page, but no text: too few colours
    plt.imsave(tmp_path / "box.png", boxed)
    assert shot.content_stats(tmp_path / "box.png")[0] == pytest.approx(26 / 128)
    assert shot.is_blank(tmp_path / "box.png")
    fig = plt.figure(figsize=(4, 3), dpi=100)
    fig.patches.append(plt.Rectangle((0, 0), 0.2, 1, transform=fig.transFigure, color="0.35"))
    fig.text(0.25, 0.5, "Snakemake Report: emgsim methods", fontsize=14)
    fig.savefig(tmp_path / "page.png")
    plt.close(fig)
    assert not shot.is_blank(tmp_path / "page.png")


@pytest.mark.workflow
def test_report_builds_with_captions_and_renders_in_chromium(repo, tiny, tmp_path) -> None:
    from conftest import run_snakemake

    report = tmp_path / "report.html"  # outside the shared run's results/, which other tests compare
    proc = run_snakemake(repo, tiny, "--report", str(report))
    assert proc.returncode == 0, proc.stderr[-4000:]
    page = report.read_text(encoding="utf-8")
    for text in ("Preprocessing QC of participant", "Provenance manifest of this run", "Methods."):
        assert text in page, text
    assert "9. Provenance" in page and "1. Preprocessing" in page
    shot = _load_screenshot_script(repo)
    chromium = shot.find_chromium()
    if chromium is None:
        pytest.skip("no Chromium on PATH (apt-get install chromium) - the report was built but not rendered")
    png = tmp_path / "report.png"
    done = shot.screenshot(report, png, chromium=chromium)
    assert done.returncode == 0 and png.is_file(), done.stderr[-2000:]
    fraction, n_colours = shot.content_stats(png)
    assert not shot.is_blank(png), f"blank screenshot: {fraction:.1%} content, {n_colours} colours"


def test_module_docstring_example_runs() -> None:
    import doctest

    result = doctest.testmod(prov, optionflags=doctest.ELLIPSIS)
    assert result.attempted >= 8 and result.failed == 0, result
