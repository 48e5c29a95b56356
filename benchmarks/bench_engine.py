"""Benchmark of the emgsim forward-dynamics engine versus OpenSim 4.6 on the same (exported) model.

Run from the repository root:  ``PYTHONPATH=src python benchmarks/bench_engine.py [--repeats 5]``

Prints a Markdown report (machine, per-setting median wall time of one 3 s simulation, accuracy against a
tight reference solution, RHS evaluations and steps, speed ratio) and the healthy-baseline plausibility
figures of issue 4 §5 for a synthetic, physiologically shaped excitation pattern. Not a test: no timing
is asserted anywhere. OpenSim runs in its own process (``python -m emgsim.biomech.opensim_reference``); its
times are measured inside that process around ``Manager.integrate`` only (model loading excluded).
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

from emgsim.biomech import simulate as sim
from emgsim.biomech.model import load_model, with_muscle_parameters
from emgsim.biomech.osim_export import write_osim
from emgsim.biomech.sto import write_sto

ROOT = Path(__file__).resolve().parents[1]


def flexion_extension(t: np.ndarray) -> dict[str, np.ndarray]:
    """The cross-check flexion-extension pattern (also used in tests/test_opensim_validation.py)."""
    flex = 0.05 + 0.45 * np.sin(np.pi * np.clip(t / 1.3, 0, 1)) ** 2
    tri = 0.05 + 0.3 * np.exp(-(((t - 1.6) / 0.3) ** 2))
    return {"BIClong": flex, "BRA": flex, "BRD": flex, "TRIlong": tri}


def healthy_cycle(t: np.ndarray, *, flexor_peak: float) -> dict[str, np.ndarray]:
    """Synthetic healthy flexion-extension envelopes in the paper's style (2.7 s cycle, normalised).

    Flexors: a concentric burst peaking at ``flexor_peak`` at 0.55 s plus a small eccentric (lowering) burst;
    triceps: a braking burst 0.45 at 1.15 s and an extension burst 0.3 at 1.8 s; floor 0.03.
    """

    def bump(c: float, w: float) -> np.ndarray:
        return np.exp(-0.5 * ((t - c) / w) ** 2)

    flex = np.clip(0.03 + (flexor_peak - 0.03) * bump(0.55, 0.22) + 0.2 * flexor_peak * bump(1.75, 0.3), 0, 1)
    tri = np.clip(0.03 + 0.45 * bump(1.15, 0.15) + 0.3 * bump(1.8, 0.25), 0, 1)
    return {"BIClong": flex, "BRA": flex, "BRD": flex, "TRIlong": tri}


def machine() -> str:
    cpu = platform.processor() or "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    system = f"{platform.system()} {platform.release()}"
    return f"{cpu}, {os.cpu_count()} logical cores, {system}, Python {platform.python_version()}"


def run_opensim(
    osim: Path, controls: Path, q0: float, accuracy: float, repeats: int, work: Path
) -> tuple[float, np.ndarray]:
    out, timing = work / f"osim_{accuracy:g}.csv", work / f"osim_{accuracy:g}.json"
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    subprocess.run(
        [
            sys.executable,
            "-m",
            "emgsim.biomech.opensim_reference",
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
            str(accuracy),
            "--repeats",
            str(repeats),
            "--timing",
            str(timing),
        ],
        env=env,
        check=True,
        capture_output=True,
        text=True,
    )
    seconds = json.loads(timing.read_text())["seconds"]
    return statistics.median(seconds), np.rad2deg(pd.read_csv(out)["angle_rad"].to_numpy())


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument(
        "--cohort",
        type=Path,
        default=None,
        help="results/preprocessed directory: also simulate the first 3 cycles of every participant",
    )
    args = parser.parse_args()
    base = load_model(ROOT / "config" / "model.yaml")
    model = with_muscle_parameters(base, fiber_damping=0.0)  # identical to what OpenSim integrates
    t = np.round(np.arange(0.0, 3.0 + 1e-9, 0.01), 10)
    exc = flexion_extension(t)
    q0 = 20.0
    ref = sim.simulate(
        model,
        time_s=t,
        excitation=exc,
        initial_angle_deg=q0,
        options=sim.SimulationOptions.from_model(model, rtol=1e-12, atol=1e-12),
    )["angle_deg"].to_numpy()
    rows = []
    for engine in ("symbolic", "callback"):
        for tol in (1e-6, 1e-8):
            opts = sim.SimulationOptions.from_model(model, engine=engine, rtol=tol, atol=tol)
            tic = time.perf_counter()
            simulator = sim.Simulator(model, opts)
            build = time.perf_counter() - tic
            times = []
            for _ in range(args.repeats):
                tic = time.perf_counter()
                df = simulator.run(time_s=t, excitation=exc, initial_angle_deg=q0)
                times.append(time.perf_counter() - tic)
            err = float(np.abs(df["angle_deg"].to_numpy() - ref).max())
            stats = simulator.last_stats
            rows.append(
                (
                    f"emgsim {engine}",
                    f"rtol=atol={tol:g}",
                    statistics.median(times),
                    build,
                    err,
                    stats["n_rhs"],
                    stats["n_steps"],
                )
            )
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        osim = write_osim(model, work / "elbow.osim", initial_angle_deg=q0)
        controls = write_sto(
            work / "controls.sto", pd.DataFrame({"time": t, **exc}), name="controls", in_degrees=False
        )
        for acc in (1e-6, 1e-8):
            med, angle = run_opensim(osim, controls, q0, acc, max(1, min(args.repeats, 3)), work)
            rows.append(
                (
                    "OpenSim 4.6 Manager (RK-Merson)",
                    f"accuracy={acc:g}",
                    med,
                    float("nan"),
                    float(np.abs(angle - ref).max()),
                    -1,
                    -1,
                )
            )
    print("## Engine benchmark (issue 4 §4)\n")
    print(
        f"Machine: {machine()}. Shared with other jobs; medians of {args.repeats} runs (OpenSim: "
        f"{max(1, min(args.repeats, 3))}).\n"
    )
    print(
        "3 s flexion-extension simulation (4 muscles, compliant tendon, 100 Hz excitation grid, zero fibre "
        "damping so both integrate the same equations). Error = max |angle - reference| with the reference "
        "= emgsim symbolic at rtol=atol=1e-12.\n"
    )
    print(
        "| engine | setting | median run (s) | graph build (s) | max angle error (deg) | RHS evals | steps |"
    )
    print("|---|---|---|---|---|---|---|")
    for r in rows:
        rhs = "" if r[5] < 0 else str(r[5])
        steps = "" if r[6] < 0 else str(r[6])
        build = "" if np.isnan(r[3]) else f"{r[3]:.3f}"
        print(f"| {r[0]} | {r[1]} | {r[2]:.4f} | {build} | {r[4]:.2e} | {rhs} | {steps} |")
    by = {(r[0], r[1]): r for r in rows}
    osim8 = by[("OpenSim 4.6 Manager (RK-Merson)", "accuracy=1e-08")]
    sym6 = by[("emgsim symbolic", "rtol=atol=1e-06")]
    sym8 = by[("emgsim symbolic", "rtol=atol=1e-08")]
    print(
        f"\nRatio OpenSim (accuracy 1e-8, error {osim8[4]:.1e} deg) / emgsim symbolic "
        f"(1e-8, error {sym8[4]:.1e} deg): **{osim8[2] / sym8[2]:.1f}x** (run only), "
        f"{osim8[2] / (sym8[2] + sym8[3]):.1f}x including graph build."
    )
    osim6 = by[("OpenSim 4.6 Manager (RK-Merson)", "accuracy=1e-06")]
    print(
        f"Ratio OpenSim (1e-6, error {osim6[4]:.1e} deg) / emgsim symbolic (1e-6, error {sym6[4]:.1e} deg): "
        f"**{osim6[2] / sym6[2]:.1f}x**."
    )
    print("\n## Healthy-baseline plausibility (issue 4 §5), default model (fibre damping 0.1)\n")
    print(
        "Synthetic 2.7 s cycle (`healthy_cycle`), start at 10 deg. Criteria: peak flexion 60-140 deg, return "
        "within 20 deg, <= 10 % of samples within 2 deg of (or beyond) a range limit [0, 130] deg.\n"
    )
    print(
        "| flexor peak | peak flexion (deg) | min angle (deg) | return error (deg) | time at/over limit (%) |"
    )
    print("|---|---|---|---|---|")
    th = np.round(np.arange(0.0, 2.7 + 1e-9, 0.01), 10)
    for peak in (1.0, 0.6, 0.4, 0.25):
        df = sim.simulate(
            base,
            time_s=th,
            excitation=healthy_cycle(th, flexor_peak=peak),
            initial_angle_deg=10.0,
            options=sim.SimulationOptions.from_model(base),
        )
        r = sim.cycle_plausibility(df, base)
        print(
            f"| {peak} | {r['peak_flexion_deg']:.1f} | {r['min_angle_deg']:.1f} | "
            f"{r['return_error_deg']:.1f} | "
            f"{100 * r['fraction_at_limit']:.1f} |"
        )

    if args.cohort is not None:
        cohort_report(base, args.cohort)


def cohort_report(model, preprocessed: Path) -> None:
    """Healthy baseline from each participant's normalised envelopes versus the recorded goniometer angle."""
    print("\n## Healthy baseline from preprocessed envelopes (first 3 cycles per participant)\n")
    print(
        "| participant | trial | cycle | recorded peak (deg) | simulated peak (deg) | min (deg) "
        "| return error (deg) | at/over limit (%) | RMS vs goniometer (deg) |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for f in sorted(preprocessed.glob("*/activations.parquet")):
        act = pd.read_parquet(f)
        for (trial, cycle), g in list(act.groupby(["trial", "cycle"]))[:3]:
            t = g["time_s"].to_numpy()
            exc = {m: g[m].to_numpy() for m in model.muscles}
            df = sim.simulate(
                model,
                time_s=t,
                excitation=exc,
                initial_angle_deg=float(g["angle_deg"].iloc[0]),
                options=sim.SimulationOptions.from_model(model, label=f"{f.parent.name} {trial}"),
            )
            r = sim.cycle_plausibility(df, model)
            rms = float(np.sqrt(np.mean((df["angle_deg"].to_numpy() - g["angle_deg"].to_numpy()) ** 2)))
            print(
                f"| {f.parent.name} | {trial} | {cycle} | {g['angle_deg'].max():.1f} "
                f"| {r['peak_flexion_deg']:.1f} | {r['min_angle_deg']:.1f} | {r['return_error_deg']:.1f} "
                f"| {100 * r['fraction_at_limit']:.1f} | {rms:.1f} |"
            )


if __name__ == "__main__":
    main()
