"""Cross-checks against OpenSim 4.6 on an identical (exported) model; OpenSim runs in a subprocess.

``emgsim.biomech.opensim_reference`` is the only module importing ``opensim``; it cannot share a process with
``casadi`` (bundled CasADi libraries clash), so everything goes through files.
"""

from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
from pathlib import Path
from types import MappingProxyType

import casadi as ca
import numpy as np
import pandas as pd
import pytest

from emgsim.biomech import muscle as mus
from emgsim.biomech import simulate as sim
from emgsim.biomech.model import (
    load_model,
    moment_arm_m,
    musculotendon_length_m,
    with_muscle_parameters,
    with_segment_scaling,
)
from emgsim.biomech.osim_export import write_osim
from emgsim.biomech.sto import write_sto
from emgsim.resources import reference_path

pytestmark = pytest.mark.opensim

ROOT = Path(__file__).resolve().parents[1]


def run_reference(*args: str) -> None:
    """Run ``python -m emgsim.biomech.opensim_reference`` with this worktree's ``src`` first on the path."""
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src") + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.run(
        [sys.executable, "-m", "emgsim.biomech.opensim_reference", *args],
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    if proc.returncode != 0:
        raise AssertionError(f"opensim_reference {args[0]} failed:\n{proc.stderr[-3000:]}")


def _with_tendon(model, tendon: str):
    return dataclasses.replace(model, simulation=MappingProxyType({**model.simulation, "tendon": tendon}))


@pytest.fixture(scope="module")
def study_model():
    """The study's model as config/model.yaml defines it (rigid tendon, fibre damping 0.1, min excitation)."""
    return load_model(ROOT / "config" / "model.yaml")


@pytest.fixture(scope="module")
def model(study_model):
    """The compliant-tendon formulation, with zero fibre damping: OpenSim 4.6's explicit compliant mode drops
    damping (known behaviour), so this is the compliant model OpenSim can integrate."""
    return _with_tendon(with_muscle_parameters(study_model, fiber_damping=0.0), "compliant")


def test_opensim_process_does_not_import_casadi():
    code = "import sys, emgsim.biomech.opensim_reference as r; print('casadi' in sys.modules)"
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_curves_equal_opensim(tmp_path):
    out = tmp_path / "curves.csv"
    run_reference("curves", "--out", str(out))
    table = pd.read_csv(out)
    fns = mus.curve_functions()
    for name, group in table.groupby("curve"):
        ours = np.asarray(fns[name](group["x"].to_numpy().reshape(1, -1))).ravel()
        err = np.abs(ours - group["value"].to_numpy()).max()
        assert err <= 1e-9, (name, err)


def test_geometry_equals_opensim_on_exported_model(model, tmp_path):
    osim = write_osim(model, tmp_path / "elbow.osim")
    angles = np.arange(0.0, 130.1, 5.0)
    out = tmp_path / "geometry.csv"
    run_reference(
        "geometry", "--osim", str(osim), "--out", str(out), "--angles-deg", ",".join(map(str, angles))
    )
    ref = pd.read_csv(out)
    lengths = musculotendon_length_m(model, angles)
    arms = moment_arm_m(model, angles)
    for m in model.muscles:
        assert np.abs(lengths[m] - ref[f"{m}_length_m"]).max() <= 1e-4, m
        rel = np.abs(arms[m] - ref[f"{m}_moment_arm_m"]) / np.abs(ref[f"{m}_moment_arm_m"]).max()
        assert rel.max() <= 0.01, m
        # Far tighter in fact: same geometry, no wrapping.
        assert np.abs(arms[m] - ref[f"{m}_moment_arm_m"]).max() < 1e-6, m


PATTERNS = {
    "flexion_extension": lambda t: {
        "BIClong": 0.05 + 0.45 * np.sin(np.pi * np.clip(t / 1.3, 0, 1)) ** 2,
        "BRA": 0.05 + 0.45 * np.sin(np.pi * np.clip(t / 1.3, 0, 1)) ** 2,
        "BRD": 0.05 + 0.45 * np.sin(np.pi * np.clip(t / 1.3, 0, 1)) ** 2,
        "TRIlong": 0.05 + 0.3 * np.exp(-(((t - 1.6) / 0.3) ** 2)),
    },
    "co_contraction": lambda t: {
        "BIClong": 0.3 + 0.2 * np.sin(2 * np.pi * t / 3.0) ** 2,
        "BRA": 0.3 + 0.2 * np.sin(2 * np.pi * t / 3.0) ** 2,
        "BRD": 0.25 + 0.1 * np.sin(2 * np.pi * t / 1.5) ** 2,
        "TRIlong": 0.35 + 0.25 * np.sin(2 * np.pi * t / 3.0 + 0.5) ** 2,
    },
}


@pytest.mark.parametrize("pattern", sorted(PATTERNS))
def test_forward_dynamics_equals_opensim(model, tmp_path, pattern):
    t = np.round(np.arange(0.0, 3.0 + 1e-9, 0.01), 10)
    exc = PATTERNS[pattern](t)
    q0 = 20.0
    opts = sim.SimulationOptions.from_model(model, label=pattern)  # the study's integrator (dopri5)
    ours = sim.simulate(model, time_s=t, excitation=exc, initial_angle_deg=q0, options=opts)
    osim = write_osim(model, tmp_path / "elbow.osim", initial_angle_deg=q0)
    controls = write_sto(
        tmp_path / "controls.sto", pd.DataFrame({"time": t, **exc}), name="controls", in_degrees=False
    )
    out = tmp_path / "states.csv"
    run_reference(
        "forward",
        "--osim",
        str(osim),
        "--controls",
        str(controls),
        "--initial-angle-deg",
        str(q0),
        "--out",
        str(out),
        "--accuracy",
        "1e-8",
    )
    ref = pd.read_csv(out)
    rms = float(np.sqrt(np.mean((np.rad2deg(ref["angle_rad"]) - ours["angle_deg"]) ** 2)))
    peak = np.abs(ours["net_muscle_moment_nm"]).max()
    moment_err = float(np.abs(ref["net_muscle_moment_nm"] - ours["net_muscle_moment_nm"]).max() / peak)
    print(
        f"{pattern}: angle RMS {rms:.4f} deg, "
        f"max net muscle moment difference {100 * moment_err:.3f} % of peak"
    )
    assert rms <= 0.5
    assert moment_err <= 0.02
    for m in model.muscles:
        np.testing.assert_allclose(ref[f"{m}_activation"], ours[f"{m}_activation"], atol=1e-6)
    assert ca is not None  # casadi is loaded in this process, OpenSim was not


def test_opensim_reads_our_sto_files(model, tmp_path):
    t = np.linspace(0.0, 1.0, 51)
    exc = PATTERNS["flexion_extension"](t)
    df = sim.simulate(
        model,
        time_s=t,
        excitation=exc,
        initial_angle_deg=15.0,
        options=sim.SimulationOptions.from_model(model),
    )
    paths = sim.write_outputs(df, model, tmp_path, stem="check")
    for kind in ("states", "controls"):
        out = tmp_path / f"{kind}.csv"
        run_reference("read-sto", "--sto", str(paths[kind]), "--out", str(out))
        back = pd.read_csv(out)
        expected = sim.states_table(df, model) if kind == "states" else sim.controls_table(df, model)
        assert list(back.columns) == list(expected.columns)
        np.testing.assert_allclose(back.to_numpy(), expected.to_numpy(), rtol=1e-15, atol=0)


def test_rigid_tendon_forward_equals_opensim(model, tmp_path):
    t = np.round(np.arange(0.0, 1.5 + 1e-9, 0.01), 10)
    exc = PATTERNS["flexion_extension"](t)
    ours = sim.simulate(
        model,
        time_s=t,
        excitation=exc,
        initial_angle_deg=20.0,
        options=sim.SimulationOptions.from_model(model, tendon="rigid"),
    )
    osim = write_osim(model, tmp_path / "rigid.osim", tendon="rigid", initial_angle_deg=20.0)
    controls = write_sto(
        tmp_path / "c.sto", pd.DataFrame({"time": t, **exc}), name="controls", in_degrees=False
    )
    run_reference(
        "forward",
        "--osim",
        str(osim),
        "--controls",
        str(controls),
        "--initial-angle-deg",
        "20",
        "--out",
        str(tmp_path / "o.csv"),
        "--accuracy",
        "1e-8",
    )
    ref = pd.read_csv(tmp_path / "o.csv")
    rms = float(np.sqrt(np.mean((np.rad2deg(ref["angle_rad"]) - ours["angle_deg"]) ** 2)))
    print(f"rigid tendon: angle RMS {rms:.4f} deg")
    assert rms <= 0.5


def test_export_is_deterministic(model, tmp_path):
    a = write_osim(model, tmp_path / "a.osim").read_bytes()
    b = write_osim(model, tmp_path / "b.osim").read_bytes()
    assert a == b


def test_paths_versus_opensim_arm26_wrapped_paths(model, tmp_path):
    """Our via-point paths against OpenSim's wrapped Arm26 paths (deviations in docs/notes/engine.md)."""
    angles = np.arange(0.0, 130.1, 5.0)
    out = tmp_path / "arm26.csv"
    run_reference(
        "geometry",
        "--osim",
        str(reference_path("arm26.osim")),
        "--out",
        str(out),
        "--angles-deg",
        ",".join(map(str, angles)),
        "--coordinate",
        "r_elbow_flex",
    )
    arm26 = pd.read_csv(out)
    lengths = musculotendon_length_m(model, angles)
    arms = moment_arm_m(model, angles)
    # BIClong: shoulder wrap omitted -> constant offset, identical moment arm.
    offset = lengths["BIClong"] - arm26["BIClong_length_m"]
    assert np.ptp(offset) < 1e-6 and -0.004 < offset.mean() < -0.003
    np.testing.assert_allclose(arms["BIClong"], arm26["BIClong_moment_arm_m"], atol=1e-6)
    # TRIlong: elbow wrap not approximated -> exact while unwrapped, at most 6.1 mm shorter when wrapped.
    low = angles <= 70
    np.testing.assert_allclose(lengths["TRIlong"][low], arm26["TRIlong_length_m"][low], atol=1e-6)
    assert np.abs(lengths["TRIlong"] - arm26["TRIlong_length_m"]).max() < 0.0062
    # BRA: fitted via point -> within 2.2 mm of the wrapped length everywhere.
    assert np.abs(lengths["BRA"] - arm26["BRA_length_m"]).max() < 0.0022


def test_study_model_forward_equals_opensim(study_model, tmp_path):
    """The study's own model (rigid tendon, fibre damping 0.1, excitation floor) against OpenSim, with an
    unrecorded muscle (excitation 0, raised to the floor) and a triceps below the floor."""
    assert study_model.simulation["tendon"] == "rigid"
    assert study_model.parameters["BIClong"].fiber_damping == 0.1
    t = np.round(np.arange(0.0, 2.0 + 1e-9, 0.005), 10)
    exc = PATTERNS["flexion_extension"](t)
    del exc["BRA"]
    exc["TRIlong"] = np.where(t < 1.0, 0.003, exc["TRIlong"])
    ours = sim.simulate(
        study_model,
        time_s=t,
        excitation=exc,
        initial_angle_deg=16.0,
        options=sim.SimulationOptions.from_model(study_model),
    )
    osim = write_osim(study_model, tmp_path / "study.osim", initial_angle_deg=16.0)
    assert "<ignore_tendon_compliance>true</ignore_tendon_compliance>" in osim.read_text()
    assert "<min_control>0.01</min_control>" in osim.read_text()
    controls = write_sto(
        tmp_path / "c.sto", sim.controls_table(ours, study_model), name="c", in_degrees=False
    )
    run_reference(
        "forward",
        "--osim",
        str(osim),
        "--controls",
        str(controls),
        "--initial-angle-deg",
        "16",
        "--out",
        str(tmp_path / "o.csv"),
        "--accuracy",
        "1e-8",
        "--repeats",
        "2",
        "--timing",
        str(tmp_path / "timing.json"),
    )
    # the timings benchmarks/bench_engine.py reads (values not asserted: no timing is a test)
    timing = json.loads((tmp_path / "timing.json").read_text())
    assert len(timing["seconds"]) == len(timing["cpu_seconds"]) == 2
    assert {"import_seconds", "load_seconds", "accuracy", "opensim"} <= set(timing)
    ref = pd.read_csv(tmp_path / "o.csv")
    rms = float(np.sqrt(np.mean((np.rad2deg(ref["angle_rad"]) - ours["angle_deg"]) ** 2)))
    print(f"study model (rigid, damping 0.1, floor 0.01): angle RMS {rms:.5f} deg")
    assert rms <= 0.01
    np.testing.assert_allclose(ref["BRA_activation"], 0.01, atol=1e-9)
    for m in study_model.muscles:
        np.testing.assert_allclose(ref[f"{m}_activation"], ours[f"{m}_activation"], atol=1e-6)


def test_export_refuses_what_opensim_would_integrate_differently(study_model, tmp_path):
    damped_compliant = _with_tendon(study_model, "compliant")
    with pytest.raises(ValueError, match="fiber_damping = 0.1 with a compliant tendon"):
        write_osim(damped_compliant, tmp_path / "x.osim")
    # on request (e.g. to look at it in the GUI), and the study's rigid model without complaint
    assert write_osim(damped_compliant, tmp_path / "x.osim", allow_differences=True).is_file()
    assert write_osim(study_model, tmp_path / "y.osim").is_file()


@pytest.mark.parametrize(
    ("humerus", "forearm", "forearm_mass_kg", "compared"),
    [
        (1.0, 0.9, 1.3, ("BIClong", "TRIlong", "BRA", "BRD")),
        # OpenSim scales the exported humerus-frame copies of the scapula points too; we keep them (the
        # scapula is not scaled), so the humerus factor is compared on the humerus-forearm muscles only
        (1.08, 1.05, None, ("BRA", "BRD")),
    ],
)
def test_segment_scaling_equals_opensim_scaling(
    study_model, tmp_path, humerus, forearm, forearm_mass_kg, compared
):
    """with_segment_scaling against OpenSim's own Model::scale (+ Body::scaleMass) of the exported model at
    the reference pose: bodies, fibre and tendon slack lengths, musculotendon lengths and moment arms."""
    ref_angle = study_model.scaling_reference_angle_deg
    osim = write_osim(study_model, tmp_path / "elbow.osim", initial_angle_deg=ref_angle)
    args = ["--factor", f"r_humerus={humerus}", "--factor", f"r_ulna_radius_hand={forearm}"]
    if forearm_mass_kg is not None:
        args += ["--mass", f"r_ulna_radius_hand={forearm_mass_kg}"]
    scaled_osim, table = tmp_path / "scaled.osim", tmp_path / "scaled.csv"
    run_reference("scale", "--osim", str(osim), "--out", str(scaled_osim), "--table", str(table), *args)
    props = pd.read_csv(table).set_index(["kind", "name", "property"])["value"]
    ours = with_segment_scaling(
        study_model, humerus_scale=humerus, forearm_scale=forearm, forearm_mass_kg=forearm_mass_kg
    )
    for body, name in ((ours.humerus, "r_humerus"), (ours.forearm, "r_ulna_radius_hand")):
        assert body.mass_kg == pytest.approx(props["body", name, "mass_kg"], rel=1e-12)
        for k in range(3):
            assert body.com_m[k] == pytest.approx(props["body", name, f"com_m_{k}"], abs=1e-12)
            assert body.inertia_kgm2[k] == pytest.approx(props["body", name, f"inertia_kgm2_{k}"], rel=1e-12)
    for m in compared:
        p = ours.parameters[m]
        assert p.optimal_fiber_length_m == pytest.approx(
            props["muscle", m, "optimal_fiber_length_m"], rel=1e-9
        )
        assert p.tendon_slack_length_m == pytest.approx(props["muscle", m, "tendon_slack_length_m"], rel=1e-9)
        assert p.max_isometric_force_n == props["muscle", m, "max_isometric_force_n"]
    angles = np.arange(0.0, 130.1, 10.0)
    out = tmp_path / "geometry.csv"
    run_reference(
        "geometry", "--osim", str(scaled_osim), "--out", str(out), "--angles-deg", ",".join(map(str, angles))
    )
    geo = pd.read_csv(out)
    lengths, arms = musculotendon_length_m(ours, angles), moment_arm_m(ours, angles)
    for m in compared:
        assert np.abs(lengths[m] - geo[f"{m}_length_m"]).max() < 1e-5, m
        assert np.abs(arms[m] - geo[f"{m}_moment_arm_m"]).max() < 1e-5, m
    # our own export of the scaled model is what OpenSim's scaling wrote (same check through the file)
    run_reference("geometry", "--osim", str(write_osim(ours, tmp_path / "ours.osim")), "--out", str(out))
    mine = pd.read_csv(out)
    for m in ours.muscles:
        np.testing.assert_allclose(
            mine[f"{m}_length_m"], musculotendon_length_m(ours, mine["angle_deg"])[m], atol=1e-9
        )
    assert "r_ulna_radius_hand x" in (tmp_path / "ours.osim").read_text(encoding="utf-8")
