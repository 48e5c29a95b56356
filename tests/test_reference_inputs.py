"""The published reference data are declared inputs (issue 15): editing one re-plans exactly its dependants,
the provenance manifest lists every one, and the audit flags results made from the old values."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest
import yaml
from conftest import png_figures_only, run_snakemake

from emgsim.config import STUDY_REFERENCE_FILES
from emgsim.report.provenance import audit, read_manifest
from emgsim.resources import reference_path

pytestmark = pytest.mark.workflow

#: Reference file -> the rules that read it (and so must re-run), besides `provenance` (which hashes all).
DEPENDANTS = {
    "table3.csv": {"paper_tables", "paper_audit", "paper_comparison", "notebooks"},
    "table4.csv": {
        "outcomes",
        "paper_tables",
        "paper_audit",
        "paper_comparison",
        "paper_figures",
        "notebooks",
    },
    "literature_tables.yaml": {"paper_tables"},
    "claims.yaml": {"paper_comparison"},
}


def _hash_findings(manifest: Path) -> list:
    """The audit's findings about file contents (changed or missing files). Left out: results the fixture's
    config switch did not re-run, which carry the previous config hash (the audit compares the whole
    config's hash, docs/notes/provenance.md)."""
    stale = ("made with another configuration", "made by another code version")
    return [m for m in audit(manifest) if not m.problem.startswith(stale)]


def _planned_rules(proc: subprocess.CompletedProcess) -> set[str]:
    return set(re.findall(r"^\s*(?:local)?rule (\S+):$", proc.stdout + proc.stderr, flags=re.M))


@pytest.fixture(scope="module")
def own_reference(repo, tiny_study, tmp_path_factory) -> Path:
    """The finished tiny study switched to its own copy of the reference data (config reference_data) and
    brought up to date."""
    work = tmp_path_factory.mktemp("reference") / "study"
    shutil.copytree(tiny_study, work, symlinks=True)
    ref = work / "reference"
    ref.mkdir()
    for name in STUDY_REFERENCE_FILES:
        shutil.copy(reference_path(name), ref / name)
    config_path = work / "config" / "config.yaml"
    config = yaml.safe_load(config_path.read_text())
    config["reference_data"] = "reference"
    config_path.write_text(yaml.safe_dump(config, sort_keys=False))
    png_figures_only(work)
    proc = run_snakemake(repo, work)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return work


def test_the_manifest_lists_every_reference_file(own_reference) -> None:
    manifest = read_manifest(own_reference / "results" / "provenance.json")
    for name in STUDY_REFERENCE_FILES:
        assert f"reference/{name}" in manifest["inputs"], sorted(manifest["inputs"])
    assert _hash_findings(own_reference / "results" / "provenance.json") == []


@pytest.mark.parametrize("name", sorted(DEPENDANTS))
def test_editing_a_reference_file_replans_exactly_its_dependants(repo, own_reference, tmp_path, name) -> None:
    work = tmp_path / "study"
    shutil.copytree(own_reference, work, symlinks=True)
    path = work / "reference" / name
    path.write_text(
        path.read_text() + "\n# an erratum\n"
    )  # a comment line: the content, not the values, changes
    proc = run_snakemake(repo, work, "-n")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert _planned_rules(proc) == DEPENDANTS[name] | {"provenance", "all"}, proc.stdout[-3000:]
    # the results still on disk were made from the old file: the audit says so, naming it
    found = _hash_findings(work / "results" / "provenance.json")
    assert [m.path for m in found if m.fatal] == [f"reference/{name}"], [str(m) for m in found]
