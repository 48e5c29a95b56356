"""Acceptance table of the calibrated excitation mode (emgsim.study.calibration) per participant.

    PYTHONPATH=src python benchmarks/calibration.py run DIR [--truth DIR/truth.json] [--out table.tsv]
        [--figures FIGDIR] [--max-held-out N] [--participants P01,P02]
    PYTHONPATH=src python benchmarks/calibration.py construct DIR [--n 3]
    PYTHONPATH=src python benchmarks/calibration.py acceptance [--out table.tsv]

``acceptance``: issue 13's acceptance figures on the committed digital-twin cohort (data/raw, preprocessed in
memory with config/config.yaml) against its hidden truth (``<participant>/truth/parameters.yaml``), by
:func:`emgsim.synth.validation.calibration_acceptance` (the same function tests/test_acceptance.py asserts
the thresholds with): held-out RMS and r beside what the true mapping achieves, net flexor drive, flexor and
triceps excitation ratios, delay error, weakness peak-flexion ratios, calibration wall and CPU time.

``run``: for every ``DIR/<participant>/activations.parquet`` (the preprocessing output), calibrate on the
calibration cycles (config defaults: first 3 cycles of the first trial), simulate the held-out cycles with the
study's integrator options, and evaluate the dynamic-consistency criterion on all cycles. Prints (and with
``--out`` writes) one row per participant: held-out median RMS / median and minimum r / median |peak error|,
fitted gains, A and delay, calibration wall time, consistency median r and status; with ``--truth`` also the
recovered / true net flexor drive and excitation and triceps excitation (ratios of held-out means, both
mappings applied to the same recorded envelopes) and the delay error, and the held-out median RMS the true
mapping achieves. A participant without an angle is reported as not calibratable.

``--truth``: JSON ``{participant: {"gains": {muscle: g}, "shape_a": A, "delay_s": d}}`` (the fields of
:class:`emgsim.study.excitation.ExcitationMapping`).

``construct``: write ``n`` dynamically consistent constructed participants (emgsim.synth.consistent:
the engine's own simulations, known mapping, 1 % envelope and 0.3 deg angle noise) and their truth.json.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "src"))

from emgsim.biomech.model import load_model  # noqa: E402
from emgsim.biomech.simulate import SimulationOptions  # noqa: E402
from emgsim.config import config_block  # noqa: E402
from emgsim.datafiles import read_parquet, write_parquet, write_tsv  # noqa: E402
from emgsim.study import calibration as cal  # noqa: E402
from emgsim.study import consistency as cs  # noqa: E402
from emgsim.study import screening as sc  # noqa: E402
from emgsim.study.excitation import ExcitationMapping  # noqa: E402

FLEXORS = ("BIClong", "BRA", "BRD")

#: Constructed participants: (seed, A, d (s), flexor scale, triceps scale). Scales act on the feed-forward
#: design (1 = just enough flexor drive; a triceps scale > 1 = more co-contraction, made up by the design).
CONSTRUCTED = (
    (11, -1.0, 0.040, 1.0, 1.0),
    (12, -2.0, 0.025, 1.0, 2.0),
    (13, -0.5, 0.060, 1.0, 0.6),
    (14, -1.5, 0.080, 1.0, 1.5),
    (15, -2.5, 0.015, 1.0, 1.0),
)


def construct(directory: Path, n: int) -> None:
    from emgsim.synth.consistent import make_consistent_data

    model = load_model(REPO / "config" / "model.yaml")
    truth = {}
    for k, (seed, a, d, fs, ts) in enumerate(CONSTRUCTED[:n], start=1):
        pid = f"C{k:02d}"
        start = time.perf_counter()
        data = make_consistent_data(
            model,
            shape_a=a,
            delay_s=d,
            flexor_scale=fs,
            triceps_scale=ts,
            n_trials=2,
            cycles_per_trial=4,
            seed=seed,
            envelope_noise=0.01,
            angle_noise_deg=0.3,
            options=SimulationOptions.from_model(model, rtol=1e-6, atol=1e-6),
        )
        write_parquet(
            data.activations,
            directory / pid / "activations.parquet",
            metadata={"participant_id": pid, "absent_muscles": []},
        )
        truth[pid] = {
            "gains": dict(data.truth.gains),
            "shape_a": data.truth.shape_a,
            "delay_s": data.truth.delay_s,
        }
        print(f"{pid}: constructed in {time.perf_counter() - start:.1f} s, truth {truth[pid]}", flush=True)
    (directory / "truth.json").write_text(json.dumps(truth, indent=2, sort_keys=True) + "\n")


def _ratio(cycles, mapping, truth, members, quantity, spec, absent):
    fun = cal.group_drive if quantity == "drive" else cal.group_excitation
    got = want = 0.0
    for c in cycles:
        env = cal.simulation_envelopes(c, spec=spec, absent_muscles=absent)
        got += float(np.sum(fun(c.time_s, env, mapping, members)))
        want += float(np.sum(fun(c.time_s, env, truth, members)))
    return got / want if want > 0 else math.nan


def run_participant(model, path: Path, *, spec, truth, max_held_out, figures, min_moment_correlation) -> dict:
    act, meta = read_parquet(path)
    pid = str(meta.get("participant_id", path.parent.name))
    absent = tuple(meta.get("absent_muscles", ()))
    cycles = cal.cycles_from_activations(act, muscles=model.muscles, source=str(path))
    row: dict = {"participant_id": pid, "n_cycles": len(cycles), "absent_muscles": ",".join(absent)}
    try:
        corr = cs.cycle_correlations(model, act, spec=spec, absent_muscles=absent, label=str(path))
        # the screening criterion at the study's threshold (config/config.yaml, screening.consistency)
        consistency = sc.check_dynamic_consistency(corr, min_moment_correlation=min_moment_correlation)
        row["consistency_r_median"], row["consistency_status"] = consistency.value, consistency.status
        row["consistency_r_min"] = float(corr["moment_corr"].min())
        row["consistency_r_max"] = float(corr["moment_corr"].max())
        res = cal.calibrate(model, cycles, spec=spec, absent_muscles=absent, label=str(path))
    except cal.NoAngleError as err:
        row["status"] = f"not calibratable: {err}"
        return row
    row.update(
        status="calibrated",
        calib_wall_time_s=res.wall_time_s,
        calib_cpu_time_s=res.cpu_time_s,
        n_simulations=res.n_simulations,
        **{f"gain_{g}": v for g, v in res.group_gains.items()},
        shape_a=res.shape_a,
        delay_s=res.delay_s,
        calib_rms_deg=res.calibration_rms_deg,
        optimizer=res.optimizer_message,
    )
    held = [c for c in cycles if c.key in set(res.held_out_cycles)][: max_held_out or None]
    evaluate = [c for c in cycles if c.key in set(res.calibration_cycles)] + held
    start = time.perf_counter()
    evals = cal.evaluate_cycles(
        model,
        evaluate,
        res.mapping,
        spec=spec,
        absent_muscles=absent,
        calibration_keys=res.calibration_cycles,
        label=str(path),
    )
    row["eval_wall_time_s"] = time.perf_counter() - start
    table = cal.evaluation_table(evals)
    s = cal.summarise(table, role="held_out")
    row.update({f"held_out_{k}": v for k, v in s.items()})
    ref_evals = None
    if truth is not None and pid in truth:
        t = truth[pid]
        true_map = ExcitationMapping(
            gains=t["gains"], shape_a=float(t["shape_a"]), delay_s=float(t["delay_s"])
        )
        row["true_shape_a"], row["true_delay_s"] = true_map.shape_a, true_map.delay_s
        row["delay_error_ms"] = 1e3 * (res.delay_s - true_map.delay_s)
        row["flexor_drive_ratio"] = _ratio(held, res.mapping, true_map, FLEXORS, "drive", spec, absent)
        row["flexor_excitation_ratio"] = _ratio(
            held, res.mapping, true_map, FLEXORS, "excitation", spec, absent
        )
        row["triceps_excitation_ratio"] = _ratio(
            held, res.mapping, true_map, ("TRIlong",), "excitation", spec, absent
        )
        ref_evals = cal.evaluate_cycles(
            model,
            evaluate,
            true_map,
            spec=spec,
            absent_muscles=absent,
            calibration_keys=res.calibration_cycles,
            label=f"{path} (truth)",
        )
        row["truth_held_out_rms_deg_median"] = cal.summarise(cal.evaluation_table(ref_evals))[
            "rms_deg_median"
        ]
    if figures is not None:
        from emgsim.report.calibration_figure import calibration_figure
        from emgsim.report.figures import save_figure

        gains = ", ".join(f"{g} {v:.3f}" for g, v in res.group_gains.items())
        fig = calibration_figure(
            evals,
            title=f"{pid}: g = {gains}; A = {res.shape_a:.2f}; d = {1e3 * res.delay_s:.0f} ms",
            reference=ref_evals,
            reference_label="true mapping",
        )
        save_figure(fig, Path(figures) / f"{pid}_calibration.png")
    return row


def acceptance(out: Path | None) -> int:
    from emgsim.synth.validation import cohort_acceptance

    study_config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    table = cohort_acceptance(
        study_config, root=REPO, log=lambda row: print(json.dumps(row, default=float), flush=True)
    )
    with pd.option_context("display.width", 250, "display.max_columns", 60):
        print(table.to_string(float_format=lambda v: f"{v:.4g}"))
    if out:
        write_tsv(table.reset_index(), out)
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="calibrate and evaluate every participant of a folder")
    r.add_argument("directory", type=Path)
    r.add_argument("--truth", type=Path)
    r.add_argument("--out", type=Path)
    r.add_argument("--figures", type=Path)
    r.add_argument("--max-held-out", type=int, default=0, help="evaluate at most this many held-out cycles")
    r.add_argument("--participants", default="", help="comma-separated ids (default: all)")
    acc = sub.add_parser("acceptance", help="issue 13's acceptance figures on the committed twin cohort")
    acc.add_argument("--out", type=Path)
    c = sub.add_parser("construct", help="write constructed consistent participants and their truth")
    c.add_argument("directory", type=Path)
    c.add_argument("--n", type=int, default=3)
    args = parser.parse_args(argv)
    if args.command == "construct":
        construct(args.directory, args.n)
        return 0
    if args.command == "acceptance":
        return acceptance(args.out)
    model = load_model(REPO / "config" / "model.yaml")
    study_config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    spec = cal.spec_from_config(study_config["excitation_mapping"], muscles=model.muscles)
    threshold = float(config_block(study_config, "screening")["consistency"]["min_moment_correlation"])
    truth = json.loads(args.truth.read_text()) if args.truth else None
    wanted = {p for p in args.participants.split(",") if p}
    paths = sorted(
        p for p in args.directory.glob("*/activations.parquet") if not wanted or p.parent.name in wanted
    )
    if not paths:
        parser.error(f"{args.directory}: no */activations.parquet")
    rows = []
    for path in paths:
        row = run_participant(
            model,
            path,
            spec=spec,
            truth=truth,
            max_held_out=args.max_held_out,
            figures=args.figures,
            min_moment_correlation=threshold,
        )
        rows.append(row)
        print(json.dumps(row, default=float), flush=True)
    table = pd.DataFrame(rows)
    with pd.option_context("display.width", 250, "display.max_columns", 60):
        print(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    if args.out:
        write_tsv(table, args.out)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
