"""OpenSim 4.6 reference computations in their own process: ``python -m emgsim.biomech.opensim_reference``.

This is the ONLY module of emgsim that imports ``opensim``; it imports neither ``casadi`` nor any emgsim
module that does (the ``opensim`` wheel bundles its own CasADi libraries, and both in one process fail
with undefined symbols). Everything is exchanged through files:

* ``curves --out curves.csv``: OpenSim's own DeGrooteFregly2016Muscle curve functions on fixed grids.
* ``geometry --osim M --out g.csv [--angles-deg a,b,...]``: musculotendon length and moment arm of every
  muscle versus elbow angle (``GeometryPath.getLength``, ``computeMomentArm``).
* ``scale --osim M --out scaled.osim --table t.csv --factor BODY=F [...] [--mass BODY=KG ...]``: OpenSim's
  own scaling (``Model::scale`` with uniform ``Scale`` factors, mass distribution not preserved, at the
  model's default pose, as the ScaleTool's manual scaling; then ``Body::scaleMass`` to each given mass); the
  scaled model and a table ``kind, name, property, value`` of its bodies and muscles.
* ``read-sto --sto f.sto --out f.csv``: OpenSim's ``TimeSeriesTable`` reading of a ``.sto`` file.
* ``forward --osim M --controls c.sto --initial-angle-deg A --out states.csv [--accuracy 1e-8]
  [--repeats N] [--timing timing.json]``: forward dynamics (``Manager``, RK-Merson with the given
  accuracy) driven by piecewise-linear excitations from ``c.sto``; one configuration per process (OpenSim
  keeps the activation time constants of the first muscle evaluated).
* ``roundtrip --root results/opensim [--select all|one-per-family] [--modes paper,calibrated]
  [--participants P01,...] [--accuracy 1e-8] [--max-rms-deg 0.5] [--out table.tsv]``: the OpenSim round
  trip of the study's runs from ``results/opensim/`` alone (its ``runs.tsv`` index): per run, the
  participant's ``model.osim`` driven by ``{scenario}_controls.sto`` (``PrescribedController`` reading the
  file, linear between samples) from the first row of ``{scenario}_states.sto``
  (``StatesTrajectory.createFromStatesTable``: the file must hold exactly the model's state variables), then
  the elbow angle compared with the rest of that file (emgsim's simulation). Prints one row per run and the
  worst per family, participant and mode; exit status 1 when a run fails or its angle RMS difference exceeds
  ``--max-rms-deg``. ``one-per-family``: the baseline and the last (strongest) level of every family.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np


def _opensim():
    import opensim  # noqa: PLC0415 - only here, never at emgsim import time

    # No opensim.log files next to models or in the working directory; warnings go to stderr.
    opensim.Logger.removeFileSink()
    opensim.Logger.setLevelString("warn")
    return opensim


def _read_sto(path: Path) -> tuple[list[str], np.ndarray]:
    """Minimal .sto reader (kept local so this module imports nothing else from emgsim)."""
    lines = path.read_text(encoding="utf-8").splitlines()
    end = next(i for i, line in enumerate(lines) if line.strip().lower() == "endheader")
    columns = lines[end + 1].split("\t")
    rows = [[float(v) for v in line.split("\t")] for line in lines[end + 2 :] if line.strip()]
    return columns, np.array(rows, dtype=float)


def curves(out: Path) -> None:
    """Write OpenSim's curve values on fixed grids: columns ``curve, x, value``."""
    osim = _opensim()
    m = osim.DeGrooteFregly2016Muscle()
    m.finalizeFromProperties()
    grids = {
        "active_force_length": np.linspace(0.2, 1.8, 161),
        "passive_force_length": np.linspace(0.2, 1.8, 161),
        "force_velocity": np.linspace(-1.0, 1.0, 201),
        "force_velocity_inverse": np.linspace(0.01, 1.79, 179),
        "tendon_force_length": np.linspace(0.98, 1.06, 161),
        "tendon_force_length_inverse": np.linspace(0.0, 1.6, 161),
    }
    funcs = {
        "active_force_length": m.calcActiveForceLengthMultiplier,
        "passive_force_length": m.calcPassiveForceMultiplier,
        "force_velocity": m.calcForceVelocityMultiplier,
        "force_velocity_inverse": m.calcForceVelocityInverseCurve,
        "tendon_force_length": m.calcTendonForceMultiplier,
        "tendon_force_length_inverse": m.calcTendonForceLengthInverseCurve,
    }
    lines = ["curve,x,value"]
    for name, grid in grids.items():
        for x in grid:
            lines.append(f"{name},{float(x)!r},{float(funcs[name](float(x)))!r}")
    out.write_text("\n".join(lines) + "\n", encoding="utf-8")


def geometry(osim_path: Path, out: Path, angles_deg: list[float], coordinate: str = "r_elbow_flex") -> None:
    """Write ``angle_deg, {m}_length_m, {m}_moment_arm_m`` for every muscle (other coordinates at default)."""
    osim = _opensim()
    model = osim.Model(str(osim_path))
    state = model.initSystem()
    coord = model.getCoordinateSet().get(coordinate)
    muscles = model.getMuscles()
    names = [muscles.get(i).getName() for i in range(muscles.getSize())]
    header = ["angle_deg"] + [f"{n}_length_m" for n in names] + [f"{n}_moment_arm_m" for n in names]
    lines = [",".join(header)]
    for a in angles_deg:
        coord.setValue(state, float(np.deg2rad(a)))
        model.realizePosition(state)
        lengths = [muscles.get(i).getGeometryPath().getLength(state) for i in range(len(names))]
        arms = [muscles.get(i).getGeometryPath().computeMomentArm(state, coord) for i in range(len(names))]
        lines.append(",".join(repr(float(v)) for v in [a, *lengths, *arms]))
    out.write_text("\n".join(lines) + "\n", encoding="utf-8")


def scale(
    osim_path: Path, out: Path, table: Path, factors: dict[str, float], masses: dict[str, float]
) -> None:
    """Scale a model with OpenSim (module docstring, ``scale``) and write it and its properties' table."""
    osim = _opensim()
    model = osim.Model(str(osim_path))
    state = model.initSystem()
    scale_set = osim.ScaleSet()
    for body, f in factors.items():
        sc = osim.Scale()
        sc.setSegmentName(body)
        sc.setScaleFactors(osim.Vec3(f, f, f))
        sc.setApply(True)
        scale_set.cloneAndAppend(sc)
    if not model.scale(state, scale_set, False, -1.0):
        raise RuntimeError(f"{osim_path}: OpenSim Model::scale failed")
    bodies = model.updBodySet()
    for body, mass in masses.items():
        b = bodies.get(body)
        b.scaleMass(mass / b.getMass())
    model.finalizeConnections()
    model.printToXML(str(out))
    lines = ["kind,name,property,value"]
    for i in range(bodies.getSize()):
        b = bodies.get(i)
        com, inertia = b.getMassCenter(), b.getInertia().getMoments()
        lines.append(f"body,{b.getName()},mass_kg,{b.getMass()!r}")
        lines += [f"body,{b.getName()},com_m_{k},{com.get(k)!r}" for k in range(3)]
        lines += [f"body,{b.getName()},inertia_kgm2_{k},{inertia.get(k)!r}" for k in range(3)]
    muscles = model.getMuscles()
    for i in range(muscles.getSize()):
        m = muscles.get(i)
        lines.append(f"muscle,{m.getName()},optimal_fiber_length_m,{m.getOptimalFiberLength()!r}")
        lines.append(f"muscle,{m.getName()},tendon_slack_length_m,{m.getTendonSlackLength()!r}")
        lines.append(f"muscle,{m.getName()},max_isometric_force_n,{m.getMaxIsometricForce()!r}")
    table.write_text("\n".join(lines) + "\n", encoding="utf-8")


def _assignments(items: list[str], flag: str) -> dict[str, float]:
    out = {}
    for item in items:
        name, sep, value = item.partition("=")
        if not sep:
            raise SystemExit(f"{flag} expects BODY=VALUE, got {item!r}")
        out[name] = float(value)
    return out


def forward(
    osim_path: Path,
    controls: Path,
    initial_angle_deg: float,
    out: Path,
    *,
    accuracy: float,
    repeats: int,
    timing: Path | None,
) -> None:
    """Forward simulation; writes time, angle, speed and per-muscle activation, tendon force and moment.

    ``timing`` (JSON): per repeat the wall (``seconds``) and CPU (``cpu_seconds``, ``time.process_time``) time
    of the stepping loop (``Manager.integrate`` to every sample time; repeat 0 also reads the outputs), and
    the wall time of importing ``opensim`` (``import_seconds``) and of building the model with its
    controller (``load_seconds``).
    """
    tic0 = time.perf_counter()
    osim = _opensim()
    import_seconds = time.perf_counter() - tic0
    tic0 = time.perf_counter()
    columns, values = _read_sto(controls)
    t = values[:, 0]
    model = osim.Model(str(osim_path))
    muscles = model.getMuscles()
    names = [muscles.get(i).getName() for i in range(muscles.getSize())]
    controller = osim.PrescribedController()
    controller.setName("excitations")
    for name in names:
        if name not in columns:
            raise SystemExit(f"{controls}: no column for muscle {name}")
        fn = osim.PiecewiseLinearFunction()
        col = values[:, columns.index(name)]
        for ti, ei in zip(t, col, strict=True):
            fn.addPoint(float(ti), float(ei))
        controller.addActuator(muscles.get(name))
        controller.prescribeControlForActuator(name, fn)
    model.addController(controller)
    model.finalizeConnections()
    coord_name = model.getCoordinateSet().get(0).getName()
    load_seconds = time.perf_counter() - tic0
    elapsed = []
    cpu = []
    rows = []
    for rep in range(max(1, repeats)):
        state = model.initSystem()
        coord = model.getCoordinateSet().get(coord_name)
        coord.setValue(state, float(np.deg2rad(initial_angle_deg)))
        coord.setSpeedValue(state, 0.0)
        for name in names:
            muscles.get(name).setActivation(state, float(values[0, columns.index(name)]))
        state.setTime(float(t[0]))
        model.equilibrateMuscles(state)
        manager = osim.Manager(model)
        manager.setIntegratorMethod(osim.Manager.IntegratorMethod_RungeKuttaMerson)
        manager.setIntegratorAccuracy(accuracy)
        manager.initialize(state)
        record = rep == 0
        tic, cpu0 = time.perf_counter(), time.process_time()
        out_rows = []
        for k, tk in enumerate(t):
            if k > 0:
                state = manager.integrate(float(tk))
            if record:
                model.realizeDynamics(state)
                row = [float(tk), coord.getValue(state), coord.getSpeedValue(state)]
                net = 0.0
                for name in names:
                    mu = muscles.get(name)
                    force = mu.getTendonForce(state)
                    arm = mu.getGeometryPath().computeMomentArm(state, coord)
                    net += force * arm
                    row += [mu.getActivation(state), force, force * arm, mu.getFiberLength(state)]
                row.append(net)
                out_rows.append(row)
        elapsed.append(time.perf_counter() - tic)
        cpu.append(time.process_time() - cpu0)
        if record:
            rows = out_rows
    header = ["time_s", "angle_rad", "speed_rad_s"]
    for name in names:
        header += [f"{name}_activation", f"{name}_force_n", f"{name}_moment_nm", f"{name}_fiber_length_m"]
    header.append("net_muscle_moment_nm")
    lines = [",".join(header)] + [",".join(repr(float(v)) for v in r) for r in rows]
    out.write_text("\n".join(lines) + "\n", encoding="utf-8")
    if timing is not None:
        timing.write_text(
            json.dumps(
                {
                    "seconds": elapsed,
                    "cpu_seconds": cpu,
                    "import_seconds": import_seconds,
                    "load_seconds": load_seconds,
                    "accuracy": accuracy,
                    "opensim": osim.__version__,
                }
            ),
            encoding="utf-8",
        )


def _read_index(root: Path) -> list[dict[str, str]]:
    """The rows of ``root/runs.tsv`` (written by rule ``opensim_index``)."""
    path = root / "runs.tsv"
    if not path.is_file():
        raise SystemExit(f"{path}: not found (the index of results/opensim/, written by rule opensim_index)")
    lines = path.read_text(encoding="utf-8").splitlines()
    header = lines[0].split("\t")
    return [dict(zip(header, line.split("\t"), strict=True)) for line in lines[1:] if line.strip()]


def select_runs(rows: list[dict[str, str]], select: str) -> list[dict[str, str]]:
    """``all`` rows, or ``one-per-family``: per mode x participant the baseline and each family's last."""
    if select == "all":
        return rows
    if select != "one-per-family":
        raise SystemExit(f"--select: expected 'all' or 'one-per-family', got {select!r}")
    last: dict[tuple[str, str, str], dict[str, str]] = {}
    for r in rows:  # the index lists a family's levels in config order: the last one wins
        last[(r["mode"], r["participant_id"], r["family"])] = r
    keep = {id(r) for r in last.values()}
    return [r for r in rows if id(r) in keep]


def _time_constants(model) -> tuple[float, float]:
    """The activation and deactivation time constants shared by every muscle of ``model``."""
    osim = _opensim()
    muscles = model.getMuscles()
    values = set()
    for i in range(muscles.getSize()):
        mu = osim.DeGrooteFregly2016Muscle.safeDownCast(muscles.get(i))
        values.add((mu.get_activation_time_constant(), mu.get_deactivation_time_constant()))
    if len(values) != 1:
        raise SystemExit(
            f"muscles with different activation time constants {sorted(values)}: OpenSim 4.6 keeps "
            "the first muscle's (static) in its activation dynamics; run one muscle set per process"
        )
    return values.pop()


def roundtrip_run(root: Path, row: dict[str, str], *, accuracy: float) -> dict[str, float | str]:
    """Re-simulate one run from its files in ``root`` and compare the elbow angle with the states file."""
    osim = _opensim()
    model = osim.Model(str(root / row["model"]))
    model.addController(osim.PrescribedController(str(root / row["controls"])))
    state = model.initSystem()
    table = osim.TimeSeriesTable(str(root / row["states"]))
    trajectory = osim.StatesTrajectory.createFromStatesTable(model, table)
    coord = model.getCoordinateSet().get(0)
    name = f"{coord.getAbsolutePathString()}/value"
    times = np.array(table.getIndependentColumn(), dtype=float)
    ours = table.getDependentColumn(name).to_numpy()
    state = osim.State(trajectory.get(0))
    manager = osim.Manager(model)
    manager.setIntegratorMethod(osim.Manager.IntegratorMethod_RungeKuttaMerson)
    manager.setIntegratorAccuracy(accuracy)
    manager.initialize(state)
    tic = time.perf_counter()
    angle = [coord.getValue(state)]
    for tk in times[1:]:
        angle.append(coord.getValue(manager.integrate(float(tk))))
    seconds = time.perf_counter() - tic
    theirs_deg, ours_deg = np.rad2deg(np.array(angle)), np.rad2deg(ours)
    diff = theirs_deg - ours_deg
    lo, hi = np.rad2deg(coord.getRangeMin()), np.rad2deg(coord.getRangeMax())
    return {
        **{k: row[k] for k in ("mode", "participant_id", "scenario", "family")},
        "n_samples": int(times.size),
        "rms_deg": float(np.sqrt(np.mean(diff**2))),
        "max_abs_deg": float(np.abs(diff).max()),
        "peak_emgsim_deg": float(ours_deg.max()),
        "peak_opensim_deg": float(theirs_deg.max()),
        "min_emgsim_deg": float(ours_deg.min()),
        # share of samples past the coordinate's range, where the stiff exponential limit moment acts
        "beyond_range_fraction": float(np.mean((ours_deg < lo) | (ours_deg > hi))),
        "seconds": seconds,
    }


def _summary(results: list[dict], key: str) -> list[str]:
    worst: dict[str, dict] = {}
    for r in results:
        if key not in r or "rms_deg" not in r:
            continue
        if r[key] not in worst or r["rms_deg"] > worst[r[key]]["rms_deg"]:
            worst[r[key]] = r
    return [
        f"worst by {key}: {k}: {w['rms_deg']:.4g} deg RMS ({w['mode']} {w['participant_id']} {w['scenario']})"
        for k, w in worst.items()
    ]


def roundtrip(
    root: Path,
    *,
    select: str,
    modes: list[str],
    participants: list[str],
    accuracy: float,
    max_rms_deg: float,
    out: Path | None,
) -> int:
    """The round trip of the selected runs of ``root`` (module docstring); returns the exit status."""
    rows = select_runs(_read_index(root), select)
    rows = [r for r in rows if (not modes or r["mode"] in modes)]
    rows = [r for r in rows if (not participants or r["participant_id"] in participants)]
    if not rows:
        raise SystemExit(f"{root}: no run selected")
    results: list[dict] = []
    constants: tuple[float, float] | None = None
    columns = [
        "mode",
        "participant_id",
        "scenario",
        "family",
        "n_samples",
        "rms_deg",
        "max_abs_deg",
        "peak_emgsim_deg",
        "peak_opensim_deg",
        "min_emgsim_deg",
        "beyond_range_fraction",
        "seconds",
    ]
    print("\t".join([*columns, "status"]), flush=True)
    status = 0
    for row in rows:
        osim = _opensim()
        tc = _time_constants(osim.Model(str(root / row["model"])))
        if constants is None:
            constants = tc
        elif tc != constants:
            raise SystemExit(
                f"{row['model']}: activation time constants {tc} differ from {constants}: OpenSim "
                "4.6 keeps the first model's; run one muscle set per process"
            )
        try:
            result = roundtrip_run(root, row, accuracy=accuracy)
        except Exception as err:  # noqa: BLE001 - any OpenSim failure is a failed run, reported
            result = {
                **{k: row[k] for k in ("mode", "participant_id", "scenario", "family")},
                "error": str(err),
            }
        ok = "error" not in result and float(result["rms_deg"]) <= max_rms_deg
        status = status or (0 if ok else 1)
        values = [result.get(c, "") for c in columns]
        text = [f"{v:.6g}" if isinstance(v, float) else str(v) for v in values]
        print("\t".join([*text, "ok" if ok else f"FAIL {result.get('error', '')}".strip()]), flush=True)
        results.append(result)
    for key in ("family", "participant_id", "mode"):
        for line in _summary(results, key):
            print(line)
    done = [r for r in results if "rms_deg" in r]
    if done:
        w = max(done, key=lambda r: r["rms_deg"])
        print(
            f"worst: {w['rms_deg']:.4g} deg RMS ({w['mode']} {w['participant_id']} {w['scenario']}); "
            f"{len(done)} of {len(results)} runs simulated, limit {max_rms_deg} deg, accuracy {accuracy:g}"
        )
    if out is not None:
        lines = ["\t".join([*columns, "error"])]
        for r in results:
            values = [r.get(c, "") for c in columns]
            text = [repr(v) if isinstance(v, float) else str(v) for v in values]
            lines.append("\t".join([*text, str(r.get("error", ""))]))
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return status


def read_sto_with_opensim(sto: Path, out: Path) -> None:
    """Load a ``.sto`` with OpenSim's ``TimeSeriesTable`` and write it back as CSV (``time`` + labels)."""
    osim = _opensim()
    table = osim.TimeSeriesTable(str(sto))
    labels = list(table.getColumnLabels())
    times = list(table.getIndependentColumn())
    lines = [",".join(["time", *labels])]
    for i, t in enumerate(times):
        row = table.getRowAtIndex(i)
        lines.append(",".join(repr(float(v)) for v in [t, *[row[j] for j in range(len(labels))]]))
    in_degrees = table.getTableMetaDataAsString("inDegrees") if table.hasTableMetaDataKey("inDegrees") else ""
    out.write_text("\n".join(lines) + "\n", encoding="utf-8")
    out.with_suffix(".meta.json").write_text(json.dumps({"inDegrees": in_degrees}), encoding="utf-8")


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point (see module docstring)."""
    parser = argparse.ArgumentParser(
        prog="python -m emgsim.biomech.opensim_reference", description=__doc__.split("\n")[0]
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p_curves = sub.add_parser("curves")
    p_curves.add_argument("--out", type=Path, required=True)
    p_geo = sub.add_parser("geometry")
    p_geo.add_argument("--osim", type=Path, required=True)
    p_geo.add_argument("--out", type=Path, required=True)
    p_geo.add_argument("--angles-deg", default=",".join(str(a) for a in range(0, 131, 5)))
    p_geo.add_argument("--coordinate", default="r_elbow_flex")
    p_scale = sub.add_parser("scale")
    p_scale.add_argument("--osim", type=Path, required=True)
    p_scale.add_argument("--out", type=Path, required=True)
    p_scale.add_argument("--table", type=Path, required=True)
    p_scale.add_argument("--factor", action="append", default=[])
    p_scale.add_argument("--mass", action="append", default=[])
    p_sto = sub.add_parser("read-sto")
    p_sto.add_argument("--sto", type=Path, required=True)
    p_sto.add_argument("--out", type=Path, required=True)
    p_fwd = sub.add_parser("forward")
    p_fwd.add_argument("--osim", type=Path, required=True)
    p_fwd.add_argument("--controls", type=Path, required=True)
    p_fwd.add_argument("--initial-angle-deg", type=float, required=True)
    p_fwd.add_argument("--out", type=Path, required=True)
    p_fwd.add_argument("--accuracy", type=float, default=1e-8)
    p_fwd.add_argument("--repeats", type=int, default=1)
    p_fwd.add_argument("--timing", type=Path, default=None)
    p_rt = sub.add_parser("roundtrip")
    p_rt.add_argument("--root", type=Path, required=True)
    p_rt.add_argument("--select", default="all", choices=["all", "one-per-family"])
    p_rt.add_argument("--modes", default="")
    p_rt.add_argument("--participants", default="")
    p_rt.add_argument("--accuracy", type=float, default=1e-8)
    p_rt.add_argument("--max-rms-deg", type=float, default=0.5)
    p_rt.add_argument("--out", type=Path, default=None)
    args = parser.parse_args(argv)
    if args.command == "roundtrip":
        return roundtrip(
            args.root,
            select=args.select,
            modes=[m for m in args.modes.split(",") if m],
            participants=[p for p in args.participants.split(",") if p],
            accuracy=args.accuracy,
            max_rms_deg=args.max_rms_deg,
            out=args.out,
        )
    if args.command == "curves":
        curves(args.out)
    elif args.command == "scale":
        scale(
            args.osim,
            args.out,
            args.table,
            _assignments(args.factor, "--factor"),
            _assignments(args.mass, "--mass"),
        )
    elif args.command == "read-sto":
        read_sto_with_opensim(args.sto, args.out)
    elif args.command == "geometry":
        geometry(args.osim, args.out, [float(a) for a in args.angles_deg.split(",")], args.coordinate)
    else:
        forward(
            args.osim,
            args.controls,
            args.initial_angle_deg,
            args.out,
            accuracy=args.accuracy,
            repeats=args.repeats,
            timing=args.timing,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
