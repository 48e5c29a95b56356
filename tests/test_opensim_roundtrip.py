"""results/opensim/ (rules opensim_model, simulate, opensim_index) and the OpenSim round trip of the
study's own runs (issue 15): the tiny study's healthy run and one scenario of every family, re-simulated in an
OpenSim 4.6 subprocess from results/opensim/ alone, agree with emgsim's states to <= 0.5 deg RMS.

The OpenSim tests are marked ``opensim`` (``pytest -m "not opensim"`` skips them); OpenSim runs in its own
process (``python -m emgsim.biomech.opensim_reference``), as in tests/test_opensim_validation.py.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from emgsim.biomech.model import load_model
from emgsim.biomech.simulate import driving_excitation
from emgsim.biomech.sto import read_sto
from emgsim.datafiles import read_parquet
from emgsim.errors import ConfigError

ROOT = Path(__file__).resolve().parents[1]
FAMILIES = ("baseline", "weakness", "coactivation", "spasticity", "tremor")


def run_opensim(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess:
    """``python -m emgsim.biomech.opensim_reference ...`` with this checkout's ``src`` first on the path."""
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", "")}
    return subprocess.run(
        [sys.executable, "-m", "emgsim.biomech.opensim_reference", *args],
        env=env,
        capture_output=True,
        text=True,
        timeout=1200,
        cwd=cwd,
    )


@pytest.fixture(scope="module")
def opensim_dir(tiny_study) -> Path:
    return tiny_study / "results" / "opensim"


def test_layout_index_and_readme(tiny_study, opensim_dir) -> None:
    index = pd.read_csv(opensim_dir / "runs.tsv", sep="\t", dtype=str)
    assert list(index.columns) == [
        "mode",
        "participant_id",
        "scenario",
        "family",
        "model",
        "controls",
        "states",
    ]
    assert set(index["mode"]) == {"paper", "calibrated"} and set(index["participant_id"]) == {"T01"}
    assert set(index["family"]) == set(FAMILIES)
    assert len(index) == 2 * 13
    for row in index.itertuples():
        for name in (row.model, row.controls, row.states):
            assert (opensim_dir / name).is_file(), name
    readme = (opensim_dir / "README.md").read_text()
    for needle in ("OpenSim GUI", "opensim-cmd run-tool", "PrescribedController", "make opensim-check"):
        assert needle in readme, needle
    osim = (opensim_dir / "T01" / "model.osim").read_text()
    assert "<ignore_tendon_compliance>true</ignore_tendon_compliance>" in osim
    assert "<fiber_damping>0.1</fiber_damping>" in osim and "<min_control>0.01</min_control>" in osim
    # the provenance manifest hashes every file of results/opensim/
    manifest = json.loads((tiny_study / "results" / "provenance.json").read_text())
    listed = {Path(p).as_posix() for p in manifest["outputs"]}
    made = {p.relative_to(tiny_study).as_posix() for p in opensim_dir.rglob("*") if p.is_file()}
    assert made <= listed, sorted(made - listed)


def test_controls_and_states_are_the_simulation_in_opensim_conventions(tiny_study, opensim_dir) -> None:
    model = load_model(tiny_study / "config" / "model.yaml")
    for mode in ("paper", "calibrated"):
        sim, meta = read_parquet(tiny_study / "results" / "simulations" / mode / "T01" / "healthy.parquet")
        recorded = meta["muscle_model"]
        assert recorded["tendon"] == "rigid"
        assert recorded["min_excitation"] == dict.fromkeys(model.muscles, 0.01)
        assert set(recorded["raised_to_min_excitation"]) == set(model.muscles)
        # how it was integrated: model.yaml's dopri5, 1 step per 5 ms sample unless the estimate asks for more
        solver = meta["solver"]
        assert solver["integrator"] == "dopri5" and "fallback" not in solver
        assert solver["n_steps"] == solver["steps_per_interval"] * (len(sim) - 1)
        assert 0 < solver["max_local_error"] <= model.simulation["max_local_error"]
        controls = read_sto(opensim_dir / mode / "T01" / "healthy_controls.sto")
        drive, _ = driving_excitation(model, np.vstack([sim[f"{m}_excitation"] for m in model.muscles]))
        np.testing.assert_array_equal(controls["time"], sim["time_s"])
        for i, m in enumerate(model.muscles):
            np.testing.assert_array_equal(controls[m], drive[i])
        states = read_sto(opensim_dir / mode / "T01" / "healthy_states.sto")
        assert states.attrs["in_degrees"] is False
        assert list(states.columns) == [
            "time",
            "/jointset/r_elbow/r_elbow_flex/value",
            "/jointset/r_elbow/r_elbow_flex/speed",
            *[f"/forceset/{m}/activation" for m in model.muscles],
        ]
        np.testing.assert_allclose(
            states["/jointset/r_elbow/r_elbow_flex/value"], np.deg2rad(sim["angle_deg"])
        )


def test_a_model_opensim_cannot_represent_is_refused(tmp_path) -> None:
    import yaml

    from emgsim.pipeline.opensim import check_representable, participant_model

    config = yaml.safe_load((ROOT / "config" / "model.yaml").read_text())
    config["simulation"]["tendon"] = "compliant"  # with fiber_damping 0.1: OpenSim would drop the damping
    path = tmp_path / "model.yaml"
    path.write_text(yaml.safe_dump(config))
    with pytest.raises(ConfigError, match="not exactly representable in OpenSim.*fiber_damping"):
        check_representable(participant_model(path, {}), where=str(path))


@pytest.mark.opensim
def test_opensim_round_trip_of_the_tiny_study(opensim_dir, tmp_path) -> None:
    """Healthy + the strongest level of every family, both modes: OpenSim from results/opensim/ alone."""
    out = tmp_path / "roundtrip.tsv"
    proc = run_opensim(
        "roundtrip", "--root", str(opensim_dir), "--select", "one-per-family", "--out", str(out)
    )
    print(proc.stdout)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    table = pd.read_csv(out, sep="\t", keep_default_na=False)
    assert len(table) == 2 * len(FAMILIES)
    assert set(table["family"]) == set(FAMILIES) and not table["error"].astype(bool).any()
    assert (table["rms_deg"] <= 0.5).all(), table
    worst = table.groupby("family")["rms_deg"].max()
    print("worst RMS per family (deg):", worst.to_dict())


@pytest.mark.opensim
def test_roundtrip_fails_on_a_tampered_state(opensim_dir, tmp_path) -> None:
    """The check can fail: a states file whose angles are off by 1 deg after its first row."""
    copy = tmp_path / "opensim"
    shutil.copytree(opensim_dir, copy)
    states = copy / "paper" / "T01" / "healthy_states.sto"
    lines = states.read_text().splitlines()
    start = lines.index("endheader") + 2
    for i in range(start + 1, len(lines)):
        values = lines[i].split("\t")
        values[1] = repr(float(values[1]) + np.deg2rad(1.0))
        lines[i] = "\t".join(values)
    states.write_text("\n".join(lines) + "\n")
    proc = run_opensim("roundtrip", "--root", str(copy), "--modes", "paper", "--select", "one-per-family")
    assert proc.returncode == 1, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert re.search(r"healthy\t.*FAIL", proc.stdout), proc.stdout


@pytest.mark.opensim
def test_the_readme_forward_tool_setup_runs(opensim_dir, tmp_path) -> None:
    """README.md's ForwardTool setup (opensim-cmd run-tool) runs as written and reproduces the states."""
    copy = tmp_path / "opensim"
    shutil.copytree(opensim_dir, copy)
    readme = (copy / "README.md").read_text()
    xml = re.search(r"<!-- forward-setup -->\n```xml\n(.*?)```\n<!-- /forward-setup -->", readme, re.S)
    assert xml, "README.md has no forward-setup block"
    (copy / "forward_example.xml").write_text(xml.group(1))
    states = re.search(r"<states_file>(.*?)</states_file>", xml.group(1)).group(1)
    code = (
        "import opensim as o; o.Logger.setLevelString('warn'); "
        "assert o.ForwardTool('forward_example.xml').run()"
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    proc = subprocess.run(
        [sys.executable, "-c", code], cwd=copy, env=env, capture_output=True, text=True, timeout=600
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    theirs = read_sto(copy / "forward_results" / "emgsim_forward_states.sto")
    ours = read_sto(copy / states)
    coord = "/jointset/r_elbow/r_elbow_flex/value"
    # ForwardTool writes every integrator step with 8 significant digits: compare on its own time points
    expected = np.interp(theirs["time"], ours["time"], ours[coord])
    rms = float(np.rad2deg(np.sqrt(np.mean((theirs[coord] - expected) ** 2))))
    print(f"ForwardTool (opensim-cmd run-tool) angle RMS {rms:.4f} deg")
    assert theirs["time"].iloc[-1] == pytest.approx(ours["time"].iloc[-1])
    assert rms <= 0.5
