"""Determinism: two clean runs give byte-identical results, and the file writers are byte-stable.

The end-to-end test runs the tiny workflow twice, in two fresh folders and with different hash seeds (so that
neither the folder's path nor set/dict iteration order can leak into a result), and compares the SHA-256 of
every result file: tables, data files, figures and the provenance manifest (apart from its ``run`` section,
the only place a wall-clock time is allowed). The unit tests write the same figure (PNG, PDF, SVG) and the
same tables in two separate Python processes and compare the bytes.
"""

from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from emgsim.report import provenance as prov

#: Not results: Snakemake's logs and benchmark timings (run times are data, but not deterministic data).
NOT_RESULTS = ("results/logs/", "results/benchmarks/", "results/report.html")
MANIFEST = "results/provenance.json"
#: The outputs' creation records (emgsim.report.records): deterministic, but not results.
RECORDS = "results/.hashes/"


def _hashes(workdir: Path) -> dict[str, str]:
    out = {}
    for p in sorted((workdir / "results").rglob("*")):
        rel = p.relative_to(workdir).as_posix()
        if p.is_file() and not rel.startswith(NOT_RESULTS) and rel != MANIFEST:
            out[rel] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


@pytest.fixture(scope="module")
def two_runs(repo, tiny_raw, tiny_study, tmp_path_factory) -> tuple[Path, Path]:
    """The shared tiny run (PYTHONHASHSEED=1) and a second clean run elsewhere with PYTHONHASHSEED=2."""
    from conftest import make_tiny_study, run_snakemake

    workdir = make_tiny_study(repo, tiny_raw, tmp_path_factory.mktemp("determinism2"))
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("PYTHONHASHSEED", "2")
        proc = run_snakemake(repo, workdir)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return tiny_study, workdir


@pytest.mark.workflow
def test_two_clean_runs_give_identical_result_files(two_runs) -> None:
    a, b = two_runs
    ha, hb = _hashes(a), _hashes(b)
    assert set(ha) == set(hb), set(ha) ^ set(hb)
    kinds = {Path(p).suffix for p in ha}
    assert {".parquet", ".tsv", ".json", ".png"} <= kinds, (
        f"the tiny run should cover every file kind: {kinds}"
    )
    differ = sorted(p for p in ha if ha[p] != hb[p])
    assert not differ, f"not byte-identical between two clean runs: {differ}"


@pytest.mark.workflow
def test_two_clean_runs_give_the_same_manifest_apart_from_the_run_section(two_runs) -> None:
    a, b = two_runs
    ma, mb = (json.loads((w / MANIFEST).read_text()) for w in (a, b))
    assert prov.deterministic_part(ma) == prov.deterministic_part(mb)
    # every result file but the creation records (results/.hashes/, compared byte for byte above, not results)
    results = {p: h for p, h in _hashes(a).items() if not p.startswith(RECORDS)}
    assert set(ma["outputs"]) == set(results), "the manifest lists every result file"
    # The manifest's own hashes agree with the files (the comparison above is not between two wrong lists).
    assert {p: r["sha256"] for p, r in ma["outputs"].items()} == results


# ---------------------------------------------------------------------------------------------------------
# The writers, in two separate processes (fresh font caches, fresh hash seeds, fresh matplotlib ids)
# ---------------------------------------------------------------------------------------------------------

_WRITE_FIGURES = """
import sys
from pathlib import Path
import numpy as np
from emgsim.report.figures import save_figure
import matplotlib.pyplot as plt

out = Path(sys.argv[1])
for suffix in ("png", "pdf", "svg"):
    fig, ax = plt.subplots(1, 2, figsize=(4, 2))
    t = np.linspace(0, 1, 200)
    ax[0].plot(t, np.sin(2 * np.pi * 3 * t), label="BIClong")
    ax[0].fill_between(t, 0, np.cos(t), alpha=0.3)
    ax[1].imshow(np.outer(t, t), cmap="viridis")
    ax[0].legend()
    ax[0].set_title("elbow angle (deg)")
    save_figure(fig, out / f"figure.{suffix}")
"""

_WRITE_TABLES = """
import sys
from pathlib import Path
import numpy as np
import pandas as pd
from emgsim.datafiles import write_json, write_parquet, write_tsv

out = Path(sys.argv[1])
rng = np.random.default_rng(7)
df = pd.DataFrame({"trial": ["trial01"] * 50, "cycle": np.arange(50), "BIClong": rng.random(50)})
meta = {"participant_id": "P01", "scenario": "healthy", "set": sorted({"b", "a", "c"})}
write_parquet(df, out / "table.parquet", metadata=meta)
write_tsv(df, out / "table.tsv")
write_json({"z": 1, "a": [0.1, 1 / 3], "m": {"y": 2, "b": 1}}, out / "table.json")
"""


def _run_in_fresh_process(code: str, out: Path, *, seed: str) -> None:
    out.mkdir(parents=True)
    src = str(Path(prov.__file__).resolve().parents[2])
    env = {**os.environ, "PYTHONHASHSEED": seed, "PYTHONPATH": src, "MPLBACKEND": "Agg"}
    proc = subprocess.run(
        [sys.executable, "-c", code, str(out)], capture_output=True, text=True, env=env, check=False
    )
    assert proc.returncode == 0, proc.stderr[-3000:]


@pytest.fixture(scope="module")
def written_twice(tmp_path_factory) -> dict[str, tuple[Path, Path]]:
    """Each writer script run in two fresh processes with different hash seeds: name -> (folder a, b)."""
    out = {}
    for name, script in (("figures", _WRITE_FIGURES), ("tables", _WRITE_TABLES)):
        base = tmp_path_factory.mktemp(f"writers-{name}")
        _run_in_fresh_process(script, base / "a", seed="1")
        _run_in_fresh_process(script, base / "b", seed="2")
        out[name] = (base / "a", base / "b")
    return out


@pytest.mark.parametrize("name", ["figures", "tables"])
def test_writers_are_byte_identical_across_processes(written_twice, name) -> None:
    a, b = written_twice[name]
    names = sorted(p.name for p in a.iterdir())
    assert names == sorted(p.name for p in b.iterdir()) and names
    differ = [n for n in names if (a / n).read_bytes() != (b / n).read_bytes()]
    assert not differ, f"differ between two processes: {differ}"


def test_figure_files_carry_no_date_or_version(written_twice) -> None:
    import matplotlib

    folder = written_twice["figures"][0]
    pdf = (folder / "figure.pdf").read_bytes()
    svg = (folder / "figure.svg").read_text()
    png = (folder / "figure.png").read_bytes()
    assert b"/CreationDate" not in pdf and b"/Producer" not in pdf
    assert "<dc:date>" not in svg and matplotlib.__version__ not in svg
    assert matplotlib.__version__.encode() not in png and b"Software" not in png
