"""emgsim as an installed package: the wheel built from this checkout, installed into a fresh virtual
environment outside the checkout, runs the tiny study from a study folder that holds only the workflow, the
configuration and the raw data (no ``src/``, no ``PYTHONPATH``).

The new environment gets the dependencies of the project's own environment without reinstalling them: a
``.pth`` file puts the project environment's site-packages after its own (and replays that environment's
``.pth`` files, e.g. cmeel's for Pinocchio, except emgsim's editable install). emgsim itself is imported
from the wheel, which the test asserts (``emgsim.__file__`` inside the new environment).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import sysconfig
import zipfile
from email.parser import Parser
from pathlib import Path

import pytest
from conftest import make_tiny_study, png_figures_only
from packaging.requirements import Requirement

import emgsim
from emgsim.report.provenance import source_tree_sha256
from emgsim.resources import reference_names, schema_names

pytestmark = pytest.mark.workflow

#: Distributions the wheel must require (runtime imports of src/ and the workflow), by normalised name.
RUNTIME = {
    "numpy",
    "scipy",
    "pandas",
    "pyarrow",
    "matplotlib",
    "casadi",
    "pin",
    "pyyaml",
    "jsonschema",
    "ezc3d",
    "snakemake",
}
#: The notebooks rule's stack: an extra, not a runtime requirement.
NOTEBOOKS = {
    "nbclient",
    "nbformat",
    "jupyter-client",
    "ipykernel",
    "ipython",
    "matplotlib-inline",
    "ipywidgets",
}
#: What the study folder needs besides config/ and data/raw/ (the workflow is not package data).
WORKFLOW_FILES = ("Snakefile", "workflow", "notebooks")
_IGNORE = shutil.ignore_patterns("__pycache__", "*.egg-info", ".ipynb_checkpoints")


def _run(cmd: list[str], *, cwd: Path, env: dict[str, str], timeout: float) -> subprocess.CompletedProcess:
    proc = subprocess.run(cmd, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, f"{cmd} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-5000:]}"
    return proc


def _clean_env(**extra: str) -> dict[str, str]:
    """The environment without anything that would import emgsim from the checkout."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME", "VIRTUAL_ENV")}
    env.update(extra)
    return env


@pytest.fixture(scope="module")
def wheel_source(repo: Path, tmp_path_factory) -> Path:
    """A copy of what the wheel is built from, so the build leaves nothing (build/, *.egg-info) in the
    checkout."""
    source = tmp_path_factory.mktemp("wheel-source")
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(repo / name, source / name)
    shutil.copytree(repo / "src", source / "src", ignore=_IGNORE)
    return source


@pytest.fixture(scope="module")
def wheel(wheel_source: Path, tmp_path_factory) -> Path:
    """The wheel, built offline (no build isolation: setuptools comes from the locked environment)."""
    source = wheel_source
    dist = tmp_path_factory.mktemp("dist")
    offline = ["--no-deps", "--no-build-isolation", "--no-index"]
    _run(
        [sys.executable, "-m", "pip", "wheel", *offline, "-w", str(dist), "."],
        cwd=source,
        env=_clean_env(),
        timeout=600,
    )
    (built,) = dist.glob("emgsim-*.whl")
    return built


@pytest.fixture(scope="module")
def venv_python(wheel: Path, repo: Path, tmp_path_factory) -> Path:
    """A fresh virtual environment outside the checkout with the wheel installed; returns its python."""
    venv = tmp_path_factory.mktemp("venv")
    assert not venv.resolve().is_relative_to(repo.resolve())
    # --without-pip: pip (like every dependency) comes from the project environment through the .pth below
    _run([sys.executable, "-m", "venv", "--without-pip", str(venv)], cwd=venv, env=_clean_env(), timeout=300)
    python = venv / "bin" / "python"
    scheme = {"base": str(venv), "platbase": str(venv)}
    site = Path(sysconfig.get_path("purelib", vars=scheme))
    ours = [Path(sysconfig.get_path(k)) for k in ("purelib", "platlib")]
    lines = list(dict.fromkeys(str(p) for p in ours))
    # "00-" sorts first: the project site-packages is on sys.path before the replayed .pth files run
    (site / "00-project-environment.pth").write_text("\n".join(lines) + "\n")
    for folder in dict.fromkeys(ours):
        for pth in sorted(folder.glob("*.pth")):
            if "emgsim" not in pth.name:  # not the editable install of the checkout
                shutil.copy(pth, site / pth.name)
    _run(
        [str(python), "-m", "pip", "install", "--no-deps", "--no-index", "--ignore-installed", str(wheel)],
        cwd=venv,
        env=_clean_env(),
        timeout=600,
    )
    return python


def test_wheel_declares_dependencies_and_ships_package_data(wheel: Path) -> None:
    with zipfile.ZipFile(wheel) as zf:
        names = set(zf.namelist())
        (metadata,) = [n for n in names if n.endswith(".dist-info/METADATA")]
        meta = Parser().parsestr(zf.read(metadata).decode())
    requires = [Requirement(r) for r in meta.get_all("Requires-Dist")]
    runtime = {r.name.lower() for r in requires if r.marker is None}
    assert runtime == RUNTIME
    for r in requires:  # every requirement is a range: a lower and an upper bound (or an exact pin)
        if r.name == "emgsim":  # an extra that includes another (emgsim[notebooks])
            continue
        ops = {s.operator for s in r.specifier}
        assert ops == {">=", "<"} or ops == {"=="}, r
    extras = set(meta.get_all("Provides-Extra"))
    assert {"notebooks", "test"} <= extras
    notebooks = {r.name.lower() for r in requires if r.marker and r.marker.evaluate({"extra": "notebooks"})}
    assert NOTEBOOKS <= notebooks
    assert not NOTEBOOKS & runtime
    for name in schema_names():
        assert f"emgsim/schemas/{name}.schema.yaml" in names
    assert {"config", "model", "participants", "scenarios"} <= set(schema_names())
    for name in reference_names():
        assert f"emgsim/data/reference/{name}" in names
    assert {"table3.csv", "table4.csv", "literature_tables.yaml", "arm26.osim", "README.md"} <= set(
        reference_names()
    )
    assert "emgsim/py.typed" in names


def test_installed_package_does_not_need_the_checkout(venv_python: Path, tmp_path: Path) -> None:
    code = (
        "import emgsim, emgsim.resources as r, emgsim.reference as ref;"
        "print(emgsim.__file__); print(r.schema_path('config')); print(r.reference_path('table4.csv'));"
        "print(len(ref.load_table4()))"
    )
    proc = _run([str(venv_python), "-c", code], cwd=tmp_path, env=_clean_env(), timeout=300)
    package, schema, table4, rows = proc.stdout.split()
    venv = venv_python.parents[1]
    for path in (package, schema, table4):
        assert Path(path).is_relative_to(venv), path
    assert Path(schema).is_file() and Path(table4).is_file() and int(rows) > 0


def test_tiny_study_runs_with_the_installed_wheel(
    venv_python: Path, wheel_source: Path, repo: Path, tiny_raw: Path, tmp_path: Path
) -> None:
    study = make_tiny_study(repo, tiny_raw, tmp_path / "study")
    png_figures_only(study)
    assert not study.resolve().is_relative_to(repo.resolve())
    for name in WORKFLOW_FILES:
        if (repo / name).is_dir():
            shutil.copytree(repo / name, study / name, ignore=_IGNORE)
        else:
            shutil.copy(repo / name, study / name)
    _run(
        [str(venv_python), "-m", "snakemake", "--cores", "2"],
        cwd=study,
        env=_clean_env(PYTHONHASHSEED="1"),
        timeout=1800,
    )
    made = (
        "calibration/T01/parameters.tsv",
        "outcomes/calibrated/outcomes.parquet",
        "outcomes/paper/mqi.tsv",
        "paper/audit.md",
        "notebooks/paper_audit.ipynb",
    )
    for name in made:
        assert (study / "results" / name).is_file(), name
    manifest = json.loads((study / "results" / "provenance.json").read_text())
    code = manifest["code"]
    # the run used the wheel: no git checkout around the package, and exactly the source files it was built of
    assert code["git_commit"] == "unknown"
    assert code["source_sha256"] == source_tree_sha256(wheel_source / "src" / "emgsim")
    assert code["emgsim_version"] == f"{emgsim.__version__}+src.{code['source_sha256'][:12]}"
