"""Benchmark of the emgsim forward-dynamics engine versus OpenSim 4.6 on the study's own model and inputs.

Run from the repository root (a checkout whose ``results/`` holds a study run, e.g. the main checkout's)::

    PYTHONPATH=src python benchmarks/bench_engine.py --results /path/to/results [--repeats 5]

What is compared (issue 17):

* **The study's model and settings**: ``config/model.yaml`` loaded as rule ``simulate`` loads it
  (``load_model`` + the participant's ``model_overrides`` from
  ``results/preprocessed/{p}/activations.parquet``; rigid tendon, fibre damping 0.1, ``min_excitation``
  0.01), ``SimulationOptions.from_model`` and ``Simulator.run`` (the entry points of
  ``emgsim.pipeline.simulate``), exported with ``write_osim`` as rule ``opensim_model`` exports it.
* **The study's excitations**: a real healthy run, ``results/scenarios/{mode}/{p}/healthy.sto`` (the
  excitations the study's simulation was driven by, before the floor) from its selected cycle
  (``results/screening/selected_cycles.tsv``: the initial angle). OpenSim gets ``controls_table`` of them
  (``max(excitation, min_excitation)``, what emgsim integrates), as rule ``simulate`` exports them.
* **Matched achieved accuracy**: each tool against its own tight reference (emgsim: CVODES at rtol = atol =
  1e-12; OpenSim accuracy 1e-12), max |angle error| in degrees, over a sweep of each: OpenSim's accuracy and
  CVODES's tolerance (1e-4 to 1e-10), and emgsim's fixed-step dopri5 step (5 ms to 0.625 ms, no step halving)
  on CasADi's virtual machine and compiled (``EMGSIM_COMPILE``); the speed ratio at given achieved errors is
  interpolated log-log between the sweep points that bracket it. The study's own settings (model.yaml,
  step halving on) are timed too.
* **Paired, alternating runs**: in every repeat, each sweep level runs once, emgsim's and OpenSim's
  interleaved, so all see the same machine load; medians; wall and CPU seconds. emgsim runs in this process
  (the graph and the integrator or the compiled step built once per setting, outside the timing); OpenSim
  runs in its own process per run (``python -m emgsim.biomech.opensim_reference forward``), which times its
  stepping loop inside (model building excluded) and reports its CPU seconds; the child's whole CPU time is
  taken from ``getrusage(RUSAGE_CHILDREN)``.
* **Whole process**: a fresh interpreter that imports emgsim, loads the model, builds and runs one study
  simulation as arrays (``read_sto_columns``, ``Simulator.run_columns``: no pandas; three ways: a plain
  script; as emgsim's job processes start, with ``emgsim.startup.start_process()``; and that
  with the compiled step cached), against a fresh interpreter that loads the ``.osim`` and runs one OpenSim
  forward simulation; alternating, medians, wall and CPU seconds, and emgsim's breakdown (import, model,
  graph, step, integration).
* **Imports and CVODES JIT**: the import-time breakdown (``python -X importtime``) and CVODES with its
  right-hand side JIT-compiled by CasADi (``jit: True``) and its compile time (``--no-jit`` skips it).

Prints a Markdown report. Not a test: no timing is asserted anywhere. ``--plausibility`` and ``--cohort``
print the healthy-baseline plausibility sections of issue 4 §5 instead (unchanged).
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from machine import machine  # benchmarks/machine.py (this script's folder is on sys.path)

from emgsim import MUSCLES
from emgsim.biomech import simulate as sim
from emgsim.biomech.model import ElbowModel, load_model, with_overrides
from emgsim.biomech.osim_export import opensim_differences, write_osim
from emgsim.biomech.sto import read_sto, write_sto
from emgsim.datafiles import read_parquet

ROOT = Path(__file__).resolve().parents[1]
MODEL_FILE = ROOT / "config" / "model.yaml"
SWEEP = (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
DOPRI5_SWEEP = (0.005, 0.0025, 0.00125, 0.000625)
TARGETS_DEG = (1e-4, 1e-6)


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


def load_text() -> str:
    one, five, fifteen = os.getloadavg()
    return f"{one:.2f} / {five:.2f} / {fifteen:.2f}"


def children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


# --- the study's case -----------------------------------------------------------------------------------


@dataclass
class StudyCase:
    """One study run's inputs: the participant's model, its excitations (before the floor), initial angle."""

    label: str
    model: ElbowModel
    overrides: dict
    time_s: np.ndarray
    excitation: dict[str, np.ndarray]  # the recorded muscles, as the study passes them (absent: floor only)
    initial_angle_deg: float
    source: str
    sto: Path


def study_case(results: Path, *, mode: str, participant: str, scenario: str = "healthy") -> StudyCase:
    """The inputs of one of the study's runs, as ``pipeline.simulate.simulate_step`` has them."""
    sto = results / "scenarios" / mode / participant / f"{scenario}.sto"
    activations = results / "preprocessed" / participant / "activations.parquet"
    selected = results / "screening" / "selected_cycles.tsv"
    for path in (sto, activations, selected):
        if not path.is_file():
            raise SystemExit(f"{path}: not found (--results must be a study run's results/ directory)")
    _, meta = read_parquet(activations)
    overrides = dict(meta.get("model_overrides") or {})
    absent = tuple(meta.get("absent_muscles", ()))
    model = with_overrides(load_model(MODEL_FILE), overrides)
    table = read_sto(sto)
    rows = pd.read_csv(selected, sep="\t", dtype={"participant_id": str, "trial": str})
    row = rows[rows["participant_id"] == participant].iloc[0]
    return StudyCase(
        label=f"{participant} {scenario} {mode}",
        model=model,
        overrides=overrides,
        time_s=table["time"].to_numpy(),
        excitation={m: table[m].to_numpy() for m in MUSCLES if m not in absent},
        initial_angle_deg=float(row["initial_angle_deg"]),
        source=f"`{sto}` (trial {row['trial']} cycle {row['cycle']}, initial angle "
        f"{row['initial_angle_deg']} deg)",
        sto=sto,
    )


def write_opensim_inputs(case: StudyCase, work: Path) -> tuple[Path, Path]:
    """The ``.osim`` (as rule ``opensim_model``) and the controls (as rule ``simulate`` exports them) of the
    case."""
    model = case.model
    differences = opensim_differences(model, tendon=str(model.simulation["tendon"]))
    if differences:
        raise SystemExit(f"the study's model is not exactly representable in OpenSim: {differences}")
    floor = min(model.parameters[m].min_excitation for m in model.muscles)
    osim = write_osim(
        model,
        work / "model.osim",
        initial_angle_deg=case.initial_angle_deg,
        default_activation=floor if floor > 0 else 0.05,
    )
    prescribed = pd.DataFrame(
        {
            "time_s": case.time_s,
            **{f"{m}_excitation": case.excitation.get(m, 0.0 * case.time_s) for m in model.muscles},
        }
    )
    controls = write_sto(
        work / "controls.sto", sim.controls_table(prescribed, model), name="controls", in_degrees=False
    )
    return osim, controls


# --- the two tools --------------------------------------------------------------------------------------


@dataclass
class Level:
    """One tolerance setting of one tool: its samples (wall, CPU) and achieved error."""

    tool: str
    tolerance: float
    wall: list[float] = field(default_factory=list)
    cpu: list[float] = field(default_factory=list)
    process_wall: list[float] = field(default_factory=list)  # OpenSim: the whole child process
    process_cpu: list[float] = field(default_factory=list)
    angle_deg: np.ndarray | None = None
    error_deg: float = float("nan")
    stats: dict = field(default_factory=dict)

    @property
    def wall_median(self) -> float:
        return statistics.median(self.wall)

    @property
    def cpu_median(self) -> float:
        return statistics.median(self.cpu)


class EmgsimRunner:
    """The study's ``Simulator`` at one setting; graph and integrator built once (outside the timing).

    ``integrator="cvodes"``: ``setting`` is rtol = atol. ``"dopri5"``: ``setting`` is ``max_step_s``, with no
    step halving (``max_local_error`` infinite), so each setting is one fixed step size. ``"study"``:
    model.yaml's own settings (``setting`` unused). ``compile``: the dopri5 step as compiled C (built or
    loaded from the cache before the timing).
    """

    def __init__(
        self, case: StudyCase, setting: float, integrator: str = "cvodes", compile: bool = False
    ) -> None:
        self.case = case
        if integrator == "cvodes":
            opts = sim.SimulationOptions.from_model(
                case.model, integrator="cvodes", rtol=setting, atol=setting, label=case.label
            )
        elif integrator == "study":
            opts = sim.SimulationOptions.from_model(case.model, compile=compile, label=case.label)
        else:
            opts = sim.SimulationOptions.from_model(
                case.model,
                integrator="dopri5",
                max_step_s=setting,
                max_local_error=math.inf,
                compile=compile,
                label=case.label,
            )
        tic = time.perf_counter()
        self.simulator = sim.Simulator(case.model, opts)
        self.build_s = time.perf_counter() - tic
        tic = time.perf_counter()
        if opts.integrator == "cvodes":
            self.simulator._integrator(np.asarray(case.time_s, dtype=float))  # noqa: SLF001 - timed apart
        else:
            self.simulator._dopri5_step()  # noqa: SLF001 - timed apart (compiles when asked)
        self.integrator_s = time.perf_counter() - tic

    def run(self, level: Level) -> None:
        c = self.case
        tic, cpu0 = time.perf_counter(), time.process_time()
        df = self.simulator.run(
            time_s=c.time_s, excitation=c.excitation, initial_angle_deg=c.initial_angle_deg
        )
        level.wall.append(time.perf_counter() - tic)
        level.cpu.append(time.process_time() - cpu0)
        if level.angle_deg is None:
            level.angle_deg = df["angle_deg"].to_numpy()
            level.stats = dict(self.simulator.last_stats)


def opensim_forward(
    osim: Path, controls: Path, q0: float, accuracy: float, work: Path
) -> tuple[dict, np.ndarray, float, float]:
    """One OpenSim forward simulation in its own process.

    Returns the child's timing JSON, the angle (deg), the child's wall and CPU seconds.
    """
    out, timing = work / "osim_out.csv", work / "osim_timing.json"
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    cmd = [
        sys.executable,
        "-m",
        "emgsim.biomech.opensim_reference",
        "forward",
        "--osim",
        str(osim),
        "--controls",
        str(controls),
        "--initial-angle-deg",
        repr(q0),
        "--out",
        str(out),
        "--accuracy",
        repr(accuracy),
        "--repeats",
        "1",
        "--timing",
        str(timing),
    ]
    cpu0, tic = children_cpu(), time.perf_counter()
    subprocess.run(cmd, env=env, check=True, capture_output=True, text=True)
    wall, cpu = time.perf_counter() - tic, children_cpu() - cpu0
    angle = np.rad2deg(pd.read_csv(out)["angle_rad"].to_numpy())
    return json.loads(timing.read_text()), angle, wall, cpu


def run_opensim_level(level: Level, osim: Path, controls: Path, q0: float, work: Path) -> None:
    info, angle, wall, cpu = opensim_forward(osim, controls, q0, level.tolerance, work)
    level.wall.append(info["seconds"][0])
    level.cpu.append(info["cpu_seconds"][0])
    level.process_wall.append(wall)
    level.process_cpu.append(cpu)
    if level.angle_deg is None:
        level.angle_deg = angle
        level.stats = {
            "import_s": info["import_seconds"],
            "load_s": info["load_seconds"],
            "version": info["opensim"],
        }


# --- matching the achieved accuracy ---------------------------------------------------------------------


def seconds_at_error(levels: list[Level], target: float, *, cpu: bool = False) -> tuple[float, str]:
    """Time at an achieved error of ``target`` deg: log-log interpolation between the bracketing sweep points.

    ``levels`` in sweep order (loose to tight). Returns (seconds, how); NaN when no pair brackets the target.
    When even the loosest level is more accurate than ``target``, its time is returned (the tool cannot be
    made cheaper by the sweep), marked as such.
    """
    pts = [(lv.error_deg, lv.cpu_median if cpu else lv.wall_median, lv.tolerance) for lv in levels]
    if pts and pts[0][0] <= target:
        return pts[0][1], f"its loosest setting {pts[0][2]:g} already reaches {pts[0][0]:.1e} deg"
    for (e1, s1, t1), (e2, s2, t2) in zip(pts, pts[1:], strict=False):
        if e1 >= target >= e2 and e1 > e2 > 0:
            w = (math.log(e1) - math.log(target)) / (math.log(e1) - math.log(e2))
            seconds = math.exp((1 - w) * math.log(s1) + w * math.log(s2))
            return seconds, f"interpolated between {t1:g} ({e1:.1e} deg) and {t2:g} ({e2:.1e} deg)"
    return float("nan"), "not bracketed by the sweep"


# --- whole process --------------------------------------------------------------------------------------

EMGSIM_PROCESS = r"""
import json, sys
args = json.loads(sys.argv[1])
import time
w0, c0 = time.perf_counter(), time.process_time()
if args["startup"]:
    from emgsim.startup import start_process
    start_process()  # as emgsim's job processes and its command start
from emgsim import MUSCLES
from emgsim.biomech import simulate as sim
from emgsim.biomech.model import load_model, with_overrides
from emgsim.biomech.sto import read_sto_columns
w1, c1 = time.perf_counter(), time.process_time()
model = with_overrides(load_model(args["model"]), args["overrides"])
table = read_sto_columns(args["sto"])
t = table["time"]
exc = {m: table[m] for m in MUSCLES if m in args["muscles"]}
w2, c2 = time.perf_counter(), time.process_time()
simulator = sim.Simulator(model, sim.SimulationOptions.from_model(model, label="bench"))
w3, c3 = time.perf_counter(), time.process_time()
if simulator.options.integrator == "dopri5":
    simulator._dopri5_step()
else:
    simulator._integrator(t)
w4, c4 = time.perf_counter(), time.process_time()
run = simulator.run_columns(time_s=t, excitation=exc, initial_angle_deg=args["q0"])
w5, c5 = time.perf_counter(), time.process_time()
walls, cpus = [w0, w1, w2, w3, w4, w5], [c0, c1, c2, c3, c4, c5]
names = ["import", "model", "graph", "integrator", "run"]
print(json.dumps({
    "wall": {n: walls[i + 1] - walls[i] for i, n in enumerate(names)},
    "cpu": {n: cpus[i + 1] - cpus[i] for i, n in enumerate(names)},
    "cpu_before_main": c0,
    "angle_deg": run["angle_deg"].tolist(),
    "pandas_imported": "pandas" in sys.modules,
    "stats": simulator.last_stats,
}))
"""


def emgsim_process(
    case: StudyCase, *, startup: bool = False, compile: bool = False
) -> tuple[dict, float, float]:
    """One fresh interpreter: import, build and run the study simulation. Returns its report, wall, CPU.

    ``startup``: first call ``emgsim.startup.start_process`` as emgsim's job processes do;
    ``compile``: ``EMGSIM_COMPILE=1`` (the compiled step, from the cache once it is there)."""
    args = {
        "model": str(MODEL_FILE),
        "overrides": case.overrides,
        "sto": str(case.sto),
        "muscles": sorted(case.excitation),
        "q0": case.initial_angle_deg,
        "startup": startup,
    }
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src"), "EMGSIM_COMPILE": "1" if compile else "0"}
    cpu0, tic = children_cpu(), time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-c", EMGSIM_PROCESS, json.dumps(args)],
        env=env,
        check=True,
        capture_output=True,
        text=True,
    )
    wall, cpu = time.perf_counter() - tic, children_cpu() - cpu0
    return json.loads(proc.stdout.strip().splitlines()[-1]), wall, cpu


def import_breakdown() -> list[tuple[str, float]]:
    """``python -X importtime -c 'import emgsim.biomech.simulate'``: the largest cumulative imports (s)."""
    env = {**os.environ, "PYTHONPATH": str(ROOT / "src")}
    proc = subprocess.run(
        [sys.executable, "-X", "importtime", "-c", "import emgsim.biomech.simulate"],
        env=env,
        check=True,
        capture_output=True,
        text=True,
    )
    cumulative: dict[str, float] = {}
    for line in proc.stderr.splitlines():
        if not line.startswith("import time:") or "cumulative" in line:
            continue
        _, cum, name = (p.strip() for p in line[len("import time:") :].split("|"))
        cumulative[name] = int(cum) / 1e6
    wanted = [
        "emgsim.biomech.simulate",
        "emgsim.biomech.model_config",
        "jsonschema",
        "rfc3987_syntax",
        "emgsim.biomech.muscle",
        "scipy.optimize",
        "pandas",
        "casadi",
        "pinocchio",
        "numpy",
    ]
    return [(n, cumulative[n]) for n in wanted if n in cumulative]


# --- code generation ------------------------------------------------------------------------------------


def jit_measurement(case: StudyCase, repeats: int) -> dict:
    """emgsim's run with the right-hand side JIT-compiled by CasADi (``jit: True``, system C compiler, -O2).

    The study's ``elbow_ode`` (SX) is wrapped in a jitted ``Function``; CVODES then evaluates compiled C for
    it and for its Jacobian. CasADi 3.8 compiles when the function and the integrator are created, in every
    process (no cache between processes). (``common_options: {jit: True}`` on the integrator itself fails in
    CasADi 3.8: its Jacobian factory rejects the ``compiler`` option.)
    """
    ca = sim.ca
    c = case
    t = np.asarray(c.time_s, dtype=float)
    tol = float(c.model.simulation["rtol"])  # CVODES at the model's tolerance
    plain = EmgsimRunner(c, tol)
    jitted = EmgsimRunner(c, tol)
    sm = jitted.simulator
    built = sm._built  # noqa: SLF001 - the benchmark swaps the right-hand side
    n = len(c.model.muscles)
    xs, es = ca.SX.sym("x", built.n_state), ca.SX.sym("e", n)
    jit_opts = {"jit": True, "compiler": "shell", "jit_options": {"flags": ["-O2"]}}
    tic = time.perf_counter()
    ode = ca.Function("elbow_ode_jit", [xs, es], [built.ode(xs, es)], ["x", "excitation"], ["xdot"], jit_opts)
    compile_ode = time.perf_counter() - tic
    x, u, tt = ca.MX.sym("x", built.n_state), ca.MX.sym("u", 2 * n + 1), ca.MX.sym("t")
    e = u[:n] + u[n : 2 * n] * (tt - u[2 * n])
    sm._dae = {"x": x, "u": u, "t": tt, "ode": ode(x, e)}  # noqa: SLF001
    sm._integrators = {}  # noqa: SLF001
    tic = time.perf_counter()
    sm._integrator(t)  # noqa: SLF001
    create = time.perf_counter() - tic
    lv_plain, lv_jit = Level("plain", tol), Level("jit", tol)
    for _ in range(repeats):
        plain.run(lv_plain)
        jitted.run(lv_jit)
    assert lv_plain.angle_deg is not None and lv_jit.angle_deg is not None
    return {
        "plain_wall": lv_plain.wall_median,
        "plain_cpu": lv_plain.cpu_median,
        "jit_wall": lv_jit.wall_median,
        "jit_cpu": lv_jit.cpu_median,
        "compile_ode_s": compile_ode,
        "jit_create_s": create,
        "plain_create_s": plain.integrator_s,
        "tol": tol,
        "max_diff_deg": float(np.abs(lv_jit.angle_deg - lv_plain.angle_deg).max()),
        "plain_steps": lv_plain.stats["n_steps"],
        "jit_steps": lv_jit.stats["n_steps"],
    }


# --- the report -----------------------------------------------------------------------------------------


def _median(values: list[float]) -> float:
    return statistics.median(values)


def _alternate(
    pairs: list[tuple[EmgsimRunner, Level]],
    ops: list[Level],
    osim: Path,
    controls: Path,
    q0: float,
    work: Path,
    repeats: int,
) -> None:
    """Every repeat runs every level once, emgsim levels and OpenSim levels interleaved (the same load)."""
    for _ in range(repeats):
        for k in range(max(len(pairs), len(ops))):
            if k < len(pairs):
                runner, level = pairs[k]
                runner.run(level)
            if k < len(ops):
                run_opensim_level(ops[k], osim, controls, q0, work)


def _errors(levels: list[Level], reference: np.ndarray) -> None:
    for lv in levels:
        assert lv.angle_deg is not None
        lv.error_deg = float(np.abs(lv.angle_deg - reference).max())


def engine_report(args: argparse.Namespace) -> None:
    load_start = load_text()
    started = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    case = study_case(args.results, mode=args.mode, participant=args.participant)
    sweep_e = [float(x) for x in args.emgsim_sweep.split(",")]
    sweep_d = [float(x) for x in args.dopri5_sweep.split(",")]
    sweep_o = [float(x) for x in args.opensim_sweep.split(",")]
    repeats = args.repeats
    study_opts = sim.SimulationOptions.from_model(case.model)
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        osim, controls = write_opensim_inputs(case, work)
        q0 = case.initial_angle_deg

        # each tool's own tight reference (emgsim: CVODES; dopri5 converges to the same solution)
        ref_e = Level("emgsim", args.emgsim_reference)
        EmgsimRunner(case, args.emgsim_reference).run(ref_e)
        ref_o = Level("OpenSim", args.opensim_reference)
        run_opensim_level(ref_o, osim, controls, q0, work)
        assert ref_e.angle_deg is not None and ref_o.angle_deg is not None

        # the paired, alternating sweeps: CVODES, dopri5 (CasADi's virtual machine), dopri5 compiled
        cvodes = [(EmgsimRunner(case, tol), Level("CVODES", tol)) for tol in sweep_e]
        dopri = [(EmgsimRunner(case, h, "dopri5"), Level("dopri5", h)) for h in sweep_d]
        compiled = [
            (EmgsimRunner(case, h, "dopri5", compile=True), Level("dopri5 compiled", h)) for h in sweep_d
        ]
        compile_status = compiled[0][0].simulator.compile_status if compiled else ""
        compile_s = compiled[0][0].integrator_s if compiled else float("nan")
        ops = [Level("OpenSim", tol) for tol in sweep_o]
        # interleaved: a CVODES level, a dopri5 level, a compiled one, ... (the sweeps differ in length)
        emg_pairs = [p for group in itertools.zip_longest(cvodes, dopri, compiled) for p in group if p]
        _alternate(emg_pairs, ops, osim, controls, q0, work, repeats)
        emg = [lv for _, lv in cvodes]
        dp = [lv for _, lv in dopri]
        dpc = [lv for _, lv in compiled]
        _errors(emg + dp + dpc, ref_e.angle_deg)
        _errors(ops, ref_o.angle_deg)
        load_sweep = load_text()

        # the study's own settings (model.yaml, step halving on) in this process, VM and compiled
        study_levels = {}
        for key, compile_flag in (("vm", False), ("compiled", True)):
            runner = EmgsimRunner(case, 0.0, "study", compile=compile_flag)
            lv = Level(f"study {key}", 0.0)
            for _ in range(repeats):
                runner.run(lv)
            study_levels[key] = lv
        _errors(list(study_levels.values()), ref_e.angle_deg)

        # whole process: emgsim as the study runs it vs OpenSim at the loosest sweep accuracy at least as
        # accurate; emgsim as its job processes start (start_process), and compiled (warm cache)
        study_err = study_levels["vm"].error_deg
        ok = [lv for lv in ops if lv.error_deg <= study_err]
        whole = ok[0] if ok else ops[-1]
        emgsim_process(case, startup=True, compile=True)  # fill the cache (untimed)
        variants = {"plain": (False, False), "startup": (True, False), "startup+compiled": (True, True)}
        whole_e: dict[str, list[tuple[dict, float, float]]] = {k: [] for k in variants}
        whole_o: list[tuple[dict, float, float]] = []
        for _ in range(args.process_repeats):
            for key, (startup, compile_flag) in variants.items():
                whole_e[key].append(emgsim_process(case, startup=startup, compile=compile_flag))
            info, _, wall, cpu = opensim_forward(osim, controls, q0, whole.tolerance, work)
            whole_o.append((info, wall, cpu))
        load_whole = load_text()
        first = np.asarray(whole_e["plain"][0][0]["angle_deg"])
        same = [
            np.array_equal(np.asarray(r["angle_deg"]), first) for runs in whole_e.values() for r, _, _ in runs
        ]

        jit = jit_measurement(case, repeats) if not args.no_jit else None
        imports = import_breakdown()
    load_end = load_text()
    muscle0 = case.model.parameters[case.model.muscles[0]]

    print("## Engine benchmark (issue 17: the study's model and run, matched accuracy, paired runs)\n")
    print(
        f"Measured {started}: `PYTHONPATH=src python benchmarks/bench_engine.py --results {args.results} "
        f"--repeats {repeats} --process-repeats {args.process_repeats}`. Machine: {machine()}, shared with "
        f"other jobs. Load average (1/5/15 min): start {load_start}; after the sweep {load_sweep}; after the "
        f"whole-process runs {load_whole}; end {load_end}. OpenSim {ref_o.stats['version']} (its own "
        f"process), CasADi {sim.ca.CasadiMeta.version()}.\n"
    )
    print(
        f"- **Input**: the study's run {case.label}, {case.source}: {case.time_s.size} samples "
        f"({case.time_s[-1] - case.time_s[0]:.3f} s on the 5 ms grid), recorded muscles "
        f"{', '.join(sorted(case.excitation))}."
    )
    print(
        "- **Model**: `config/model.yaml` as the study loads it (`load_model` + the participant's "
        f"`model_overrides`: {case.overrides or 'none'}): tendon {case.model.simulation['tendon']}, fibre "
        f"damping {muscle0.fiber_damping}, min_excitation {muscle0.min_excitation}; the study integrates "
        f"with {study_opts.integrator} (max_step_s {study_opts.max_step_s:g}, max_local_error "
        f"{study_opts.max_local_error:g}). emgsim: `SimulationOptions.from_model` + `Simulator.run` (the "
        "calls of `emgsim.pipeline.simulate`). OpenSim: `write_osim` (as rule `opensim_model`), "
        "`controls_table` (as rule `simulate` exports them), `Manager` RK-Merson stepping to every sample "
        "time (as `make opensim-check`)."
    )
    agree = ref_e.angle_deg - ref_o.angle_deg
    print(
        f"- **References**: emgsim CVODES at rtol = atol = {args.emgsim_reference:g} ({ref_e.wall[0]:.2f} s, "
        f"{ref_e.stats['n_steps']} steps); OpenSim accuracy {args.opensim_reference:g} ({ref_o.wall[0]:.2f} "
        f"s). The two references differ by {np.abs(agree).max():.1e} deg max, "
        f"{np.sqrt(np.mean(agree**2)):.1e} deg RMS (the model difference: the Chebyshev length surrogate "
        "against OpenSim's exact path). **Error** = max |angle - the tool's own reference| over all "
        f"{case.time_s.size} samples (emgsim's integrators against the one emgsim reference)."
    )
    print(
        f"- **Timing**: {repeats} repeats; in each, every sweep level runs once, emgsim's (CVODES, dopri5, "
        "dopri5 compiled) interleaved with OpenSim's, so all see the same load; medians. emgsim: "
        "`Simulator.run` in this process (integration + outputs; the graph and the integrator, or the "
        "compiled step, are built before, once per setting). OpenSim: its stepping loop (`Manager.integrate` "
        "to each sample, reading the outputs) timed inside its process, wall and `process_time`; and that "
        "whole child process (wall; CPU from `getrusage(RUSAGE_CHILDREN)`).\n"
    )
    print(
        "| tolerance | emgsim CVODES error (deg) | wall / CPU (s) | steps | OpenSim error (deg) "
        "| OpenSim wall / CPU (s) | OpenSim whole process wall / CPU (s) |"
    )
    print("|---|---|---|---|---|---|---|")
    by_e = {lv.tolerance: lv for lv in emg}
    by_o = {lv.tolerance: lv for lv in ops}
    for tol in sorted(set(by_e) | set(by_o), reverse=True):
        cells = ["", "", ""]
        if tol in by_e:
            e = by_e[tol]
            cells = [
                f"{e.error_deg:.2e}",
                f"{e.wall_median:.4f} / {e.cpu_median:.4f}",
                str(e.stats["n_steps"]),
            ]
        cells_o = ["", "", ""]
        if tol in by_o:
            o = by_o[tol]
            cells_o = [
                f"{o.error_deg:.2e}",
                f"{o.wall_median:.3f} / {o.cpu_median:.3f}",
                f"{_median(o.process_wall):.2f} / {_median(o.process_cpu):.2f}",
            ]
        print(f"| {tol:g} | " + " | ".join(cells + cells_o) + " |")
    print(
        "\nemgsim's fixed-step Dormand-Prince 5(4) (`integrator: dopri5`), one step size per row (no step "
        "halving), on CasADi's virtual machine and as compiled C "
        f"(`EMGSIM_COMPILE=1`; {compile_status}: {compile_s:.2f} s to generate, compile and load it, once "
        "per model, then cached across processes; the same bits as the virtual machine):\n"
    )
    print(
        "| max_step_s | steps | error (deg) | VM wall / CPU (s) | compiled wall / CPU (s) "
        "| compiled error (deg) |"
    )
    print("|---|---|---|---|---|---|")
    for a, b in zip(dp, dpc, strict=True):
        print(
            f"| {a.tolerance:g} | {a.stats['n_steps']} | {a.error_deg:.2e} | {a.wall_median:.4f} / "
            f"{a.cpu_median:.4f} | {b.wall_median:.4f} / {b.cpu_median:.4f} | {b.error_deg:.2e} |"
        )
    sv, sc = study_levels["vm"], study_levels["compiled"]
    print(
        f"\nThe study's own settings (model.yaml: step halving on): error {sv.error_deg:.2e} deg, "
        f"{sv.stats['steps_per_interval']} step(s) per sample, largest local error estimate "
        f"{sv.stats['max_local_error']:.1e}; {sv.wall_median:.4f} s wall on the VM, {sc.wall_median:.4f} s "
        "compiled.\n"
    )
    groups = {"CVODES": emg, "dopri5 (VM)": dp, "dopri5 compiled": dpc}
    spread = {
        name: max(max(lv.wall) / min(lv.wall) for lv in lvs)
        for name, lvs in {**groups, "OpenSim": ops}.items()
    }
    print(
        f"Largest max/min ratio of one level's {repeats} repeats: "
        + ", ".join(f"{k} {v:.2f}" for k, v in spread.items())
        + ".\n"
    )
    targets = [*TARGETS_DEG, ops[0].error_deg]
    print(
        "**At matched achieved accuracy**: each tool's time at that error, log-log interpolated between "
        "the two sweep levels whose errors bracket it (or, when even the tool's loosest level is more "
        "accurate, that level's time: the sweep cannot make it cheaper). Ratio = OpenSim / emgsim, wall "
        "(CPU in brackets).\n"
    )
    print(
        "| achieved error (deg) | OpenSim wall (s) | "
        + " | ".join(f"emgsim {k}: wall (s), ratio" for k in groups)
        + " | how (OpenSim; dopri5 compiled) |"
    )
    print("|---|---|" + "---|" * len(groups) + "---|")
    for i, target in enumerate(targets):
        wo, how_o = seconds_at_error(ops, target)
        co, _ = seconds_at_error(ops, target, cpu=True)
        cells = []
        how_d = ""
        for name, lvs in groups.items():
            we, how = seconds_at_error(lvs, target)
            ce, _ = seconds_at_error(lvs, target, cpu=True)
            cells.append(f"{we:.4f}, **{wo / we:.1f}x** ({co / ce:.1f}x)")
            if name == "dopri5 compiled":
                how_d = how.replace("setting", "step").replace("interpolated between", "between steps")
        label = f"{target:.0e}" if i < len(TARGETS_DEG) else f"{target:.1e} (OpenSim's loosest)"
        print(f"| {label} | {wo:.3f} | " + " | ".join(cells) + f" | {how_o}; {how_d} |")

    pw = {k: _median([w for _, w, _ in v]) for k, v in whole_e.items()}
    pc = {k: _median([c for _, _, c in v]) for k, v in whole_e.items()}
    pw_o, pc_o = _median([w for _, w, _ in whole_o]), _median([c for _, _, c in whole_o])
    print(
        f"\n**Whole process, one simulation** ({args.process_repeats} alternating rounds, medians): a fresh "
        "`python -c` that imports emgsim, loads `config/model.yaml` and the run's excitations, builds and "
        f"runs the study's simulation (model.yaml's settings: error {study_err:.1e} deg), against a fresh "
        "`python -m emgsim.biomech.opensim_reference forward` that imports opensim, loads the `.osim` and "
        f"the controls, and runs one forward simulation at accuracy {whole.tolerance:g} (the loosest sweep "
        f"accuracy at least as accurate: {whole.error_deg:.1e} deg) and writes its outputs. emgsim three "
        "ways: a plain script; as emgsim's job processes start "
        "(`emgsim.startup.start_process()` first: jsonschema then skips the `rfc3987_syntax` grammar its "
        "`iri` format checker would compile, which no emgsim schema uses, and SciPy's array-API decorator "
        "leaves docstrings alone); and that with "
        "`EMGSIM_COMPILE=1` and the compiled step already in the "
        f"cache. Angle identical in all: {all(same)}. The excitations are read and the simulation returned "
        "as arrays (`read_sto_columns`, `Simulator.run_columns`), so pandas is not imported (imported in any "
        f"run: {any(r['pandas_imported'] for v in whole_e.values() for r, _, _ in v)}). CPU = "
        "`getrusage(RUSAGE_CHILDREN)` of each child.\n"
    )
    print("| process | wall (s) | CPU (s) | ratio OpenSim / it, wall (CPU) |")
    print("|---|---|---|---|")
    names = {
        "plain": "emgsim, plain script",
        "startup": "emgsim, as its jobs start",
        "startup+compiled": "emgsim, as its jobs start, compiled step cached",
    }
    for key, text in names.items():
        print(
            f"| {text} | {pw[key]:.2f} | {pc[key]:.2f} | **{pw_o / pw[key]:.2f}x** ({pc_o / pc[key]:.2f}x) |"
        )
    print(f"| OpenSim (forward simulation) | {pw_o:.2f} | {pc_o:.2f} | |")
    print("\nemgsim's whole process by phase (medians, wall s; OpenSim's from its own timers):\n")
    print("| phase | " + " | ".join(names.values()) + " |")
    print("|---|" + "---|" * len(names))
    phases = {
        "import": "import emgsim.biomech.simulate, .model, .sto",
        "model": "load_model (YAML, schema, Pinocchio, Chebyshev fits) + read the excitations",
        "graph": "`Simulator`: the CasADi graph",
        "integrator": "the dopri5 step (compiled: loaded from the cache)",
        "run": "`Simulator.run_columns`: integration + outputs",
    }
    inner = dict.fromkeys(names, 0.0)
    for key, text in phases.items():
        row = []
        for variant in names:
            w = _median([r["wall"][key] for r, _, _ in whole_e[variant]])
            inner[variant] += w
            row.append(f"{w:.3f}")
        print(f"| {text} | " + " | ".join(row) + " |")
    print(
        "| interpreter start-up and exit (the rest) | "
        + " | ".join(f"{pw[v] - inner[v]:.3f}" for v in names)
        + " |"
    )
    o_imp = _median([i["import_seconds"] for i, _, _ in whole_o])
    o_load = _median([i["load_seconds"] for i, _, _ in whole_o])
    o_run = _median([i["seconds"][0] for i, _, _ in whole_o])
    o_cpu = _median([i["cpu_seconds"][0] for i, _, _ in whole_o])
    print(
        f"\nOpenSim's process: import opensim {o_imp:.3f} s, model + controller {o_load:.3f} s, stepping "
        f"loop {o_run:.3f} s wall / {o_cpu:.3f} s CPU; the rest (interpreter, `initSystem`, writing the "
        f"outputs) {pw_o - o_imp - o_load - o_run:.3f} s.\n"
    )
    print("Imports (`python -X importtime -c 'import emgsim.biomech.simulate'`, cumulative s, one run):\n")
    print("| module | s |")
    print("|---|---|")
    for name, sec in imports:
        print(f"| {name} | {sec:.3f} |")
    if jit is not None:
        print(
            "\n**CVODES with a JIT-compiled right-hand side** (the study's right-hand side as a CasADi "
            f"`Function` with `jit: True`, system gcc -O2; CVODES at rtol {jit['tol']:g}; {repeats} "
            f"alternating repeats, medians): `Simulator.run` {jit['plain_wall']:.4f} -> "
            f"{jit['jit_wall']:.4f} s wall "
            f"({jit['plain_cpu']:.4f} -> {jit['jit_cpu']:.4f} s CPU); the compile costs "
            f"{jit['compile_ode_s']:.2f} s (function) + {jit['jit_create_s']:.2f} s (integrator with its "
            f"Jacobian; plain: {jit['plain_create_s']:.3f} s) in every process; angle difference "
            f"{jit['max_diff_deg']:.1e} deg; steps {jit['plain_steps']} vs {jit['jit_steps']}."
        )


def plausibility_report() -> None:
    base = load_model(MODEL_FILE)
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


def cohort_report(model: ElbowModel, preprocessed: Path) -> None:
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--results", type=Path, default=ROOT / "results", help="a study run's results/")
    parser.add_argument("--mode", default="calibrated", choices=["calibrated", "paper"])
    parser.add_argument("--participant", default="P01")
    parser.add_argument("--repeats", type=int, default=5, help="paired repeats of the sweep")
    parser.add_argument("--process-repeats", type=int, default=5, help="alternating whole-process pairs")
    sweep = ",".join(f"{x:g}" for x in SWEEP)
    parser.add_argument("--emgsim-sweep", default=sweep, help="emgsim rtol = atol values, loose to tight")
    parser.add_argument("--opensim-sweep", default=sweep, help="OpenSim accuracies, loose to tight")
    parser.add_argument(
        "--dopri5-sweep",
        default=",".join(f"{x:g}" for x in DOPRI5_SWEEP),
        help="emgsim dopri5 max_step_s values, long to short",
    )
    parser.add_argument("--emgsim-reference", type=float, default=1e-12)
    parser.add_argument("--opensim-reference", type=float, default=1e-12)
    parser.add_argument("--no-jit", action="store_true", help="skip the JIT measurement")
    parser.add_argument("--plausibility", action="store_true", help="the issue 4 §5 sections instead")
    parser.add_argument("--cohort", type=Path, default=None, help="with --plausibility: results/preprocessed")
    args = parser.parse_args()
    if args.plausibility:
        plausibility_report()
        if args.cohort is not None:
            cohort_report(load_model(MODEL_FILE), args.cohort)
        return
    engine_report(args)


if __name__ == "__main__":
    main()
