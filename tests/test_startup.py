"""Start-up and path helpers of issue 17: emgsim's processes skip jsonschema's unused ``rfc3987_syntax``
and SciPy's import-time docstring notes (emgsim.startup), the bundled schemas parse as with
``yaml.safe_load`` (emgsim.yamlio.load_bundled), rule paths are relative to the study folder
(emgsim.config.study_relative), and one simulator runs several scenarios exactly as fresh ones do
(emgsim.biomech.simulate.Simulator.run)."""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pytest
import yaml

from emgsim.config import study_relative
from emgsim.resources import schema_path
from emgsim.yamlio import load_bundled

REPO = Path(__file__).resolve().parents[1]


def _python(code: str) -> subprocess.CompletedProcess:
    env = {**os.environ, "PYTHONPATH": str(REPO / "src")}
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)


def test_skipping_the_format_checker_keeps_config_validation_working() -> None:
    """After the call, jsonschema imports without rfc3987_syntax, and a bad config value is still refused."""
    proc = _python(
        "import sys\n"
        "from emgsim.startup import skip_unused_format_checkers\n"
        "skip_unused_format_checkers()\n"
        "import jsonschema, emgsim.config as c\n"
        "from emgsim.startup import UNUSED_FORMAT_CHECKERS\n"
        "assert all(sys.modules[m] is None for m in UNUSED_FORMAT_CHECKERS)\n"
        "assert 'arrow' not in sys.modules\n"
        "v = jsonschema.Draft202012Validator(c.schema('config'))\n"
        "print(len(list(v.iter_errors({'participants': 3}))) > 0)\n"
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "True"


def test_without_the_call_jsonschema_would_import_them() -> None:
    """The call is what keeps them out: a plain import of emgsim.config loads each that is installed (and
    nothing but jsonschema's format module imports them, so no other library loses one)."""
    from emgsim.startup import UNUSED_FORMAT_CHECKERS

    installed = [m for m in UNUSED_FORMAT_CHECKERS if importlib.util.find_spec(m) is not None]
    if not installed:
        pytest.skip("none of the optional format checkers is installed")
    proc = _python(
        f"import sys, emgsim.config\nprint([m for m in {installed!r} if sys.modules.get(m) is None])"
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"
    site = Path(importlib.util.find_spec("jsonschema").origin).parents[1]
    names = [m.encode() for m in installed]
    statement = re.compile(rb"^\s*(?:import|from)\s+(?:" + b"|".join(names) + rb")\b", re.M)
    importers = set()
    for path in site.rglob("*.py"):
        rel = path.relative_to(site)
        source = path.read_bytes()
        # the substring test first: the multi-line regex alone took 5 of the 6 s over ~8,700 files
        if rel.parts[0] not in installed and any(m in source for m in names) and statement.search(source):
            importers.add(rel.as_posix())
    assert importers == {"jsonschema/_format.py"}, sorted(importers)


def test_scipy_keeps_its_functions_and_skips_only_the_docstring_notes() -> None:
    """After start_process, SciPy's array-API decorator leaves docstrings as written (no "Array API Standard
    Support" note, no numpydoc parsing at import); the functions compute what they compute without it."""
    code = (
        "import sys, json\n"
        "{call}"
        "import numpy as np\n"
        "from scipy import signal, stats\n"
        "sos = signal.butter(4, 6.0, fs=200.0, output='sos')\n"
        "x = np.sin(np.linspace(0, 20, 400)) + np.cos(np.linspace(0, 170, 400))\n"
        "y = signal.sosfiltfilt(sos, x)\n"
        "print(json.dumps({{'note': 'Array API Standard Support' in (signal.butter.__doc__ or ''),\n"
        "  'stats_note': 'Array API Standard Support' in (stats.ttest_ind.__doc__ or ''),\n"
        "  'doc': (signal.butter.__doc__ or '').strip().split(chr(10))[0],\n"
        "  'y': y.tolist(), 'hooks': sum(type(f).__name__ == '_PatchOnImport' for f in sys.meta_path)}}))\n"
    )
    import json

    plain = _python(code.format(call=""))
    lean = _python(
        code.format(call="from emgsim.startup import start_process\nstart_process()\nstart_process()\n")
    )
    assert plain.returncode == 0 and lean.returncode == 0, plain.stderr + lean.stderr
    plain_out, lean_out = json.loads(plain.stdout), json.loads(lean.stdout)
    # the locked SciPy rewrites the docstrings (when a release stops doing so, this workaround can go)
    assert plain_out["note"] and plain_out["stats_note"]
    assert not lean_out["note"] and not lean_out["stats_note"]
    assert lean_out["doc"] == plain_out["doc"] and lean_out["doc"].strip()
    assert lean_out["y"] == plain_out["y"]  # the same floats (JSON keeps float64 exactly)
    assert lean_out["hooks"] == 0  # used once, then gone (and calling twice installed one)


def test_skipping_the_notes_after_scipy_is_imported_patches_the_module() -> None:
    proc = _python(
        "import scipy.signal\n"
        "from emgsim.startup import skip_array_api_docstring_notes, ARRAY_API_MODULE\n"
        "import sys\n"
        "skip_array_api_docstring_notes()\n"
        "deco = sys.modules[ARRAY_API_MODULE].xp_capabilities(cpu_only=True)\n"
        "f = lambda: None\n"
        "f.__doc__ = 'as written'\n"
        "print(deco(f) is f, f.__doc__)\n"
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "True as written"


@pytest.mark.parametrize("entry", ["Snakefile", "workflow/scripts/run.py"])
def test_entry_points_start_the_process_before_anything_imports_jsonschema(entry: str) -> None:
    text = (REPO / entry).read_text()
    call = text.index("start_process()")
    first_emgsim_import = min(
        text.index(m) for m in ("from emgsim.config", "from emgsim.pipeline") if m in text
    )
    assert call < first_emgsim_import


def test_bundled_schemas_parse_as_with_safe_load() -> None:
    folder = schema_path("config").parent
    files = sorted(folder.glob("*.yaml"))
    assert len(files) >= 4
    for f in files:
        text = f.read_text(encoding="utf-8")
        assert load_bundled(text) == yaml.safe_load(text), f.name


def test_study_relative_inside_outside_and_symlinks(tmp_path: Path) -> None:
    study = tmp_path / "study"
    (study / "src").mkdir(parents=True)
    target = tmp_path / "elsewhere" / "python3"
    target.parent.mkdir()
    target.write_text("")
    link = study / ".venv" / "bin" / "python"
    link.parent.mkdir(parents=True)
    link.symlink_to(target)
    assert study_relative(study / "src" / "a.csv", workdir=study) == "src/a.csv"
    # a symbolic link is named as itself, not as its target (the venv's interpreter stays the venv's)
    assert study_relative(link, workdir=study) == ".venv/bin/python"
    assert study_relative(target, workdir=study) == str(target)
    # a sibling whose name starts like the study folder is outside it
    assert study_relative(tmp_path / "study2" / "x", workdir=study) == str(tmp_path / "study2" / "x")
    assert study_relative(study, workdir=study) == "."


def test_relative_paths_are_resolved_against_the_working_directory(tmp_path: Path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    assert study_relative("data/x.csv") == "data/x.csv"
    assert study_relative(tmp_path / "data" / "x.csv") == "data/x.csv"


@pytest.mark.workflow
def test_a_checkout_plans_no_job_with_an_absolute_path_of_its_own(tiny_raw: Path, tmp_path: Path) -> None:
    """Inside a checkout (the study folder holds the Snakefile, the notebooks and the package), no job's
    inputs or shell command name the checkout's absolute path, so a moved checkout re-runs nothing."""
    from conftest import make_tiny_study

    checkout = make_tiny_study(REPO, tiny_raw, tmp_path / "checkout")
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info", ".ipynb_checkpoints")
    for name in ("Snakefile", "workflow", "notebooks", "src"):
        src = REPO / name
        (shutil.copytree(src, checkout / name, ignore=ignore) if src.is_dir() else shutil.copy(src, checkout))
    exe = Path(sys.executable).with_name("snakemake")
    env = {**os.environ, "PYTHONPATH": str(checkout / "src")}
    proc = subprocess.run(
        [str(exe), "-n", "--forceall", "-p", "--cores", "2"],
        cwd=checkout,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    log = proc.stdout + proc.stderr
    plan = log[log.index("Building DAG of jobs") :]  # the jobs (Snakemake's header names the folders)
    assert "rule notebooks" in plan and "rule rulegraph" in plan and "table4.csv" in plan
    assert str(checkout) not in plan, [line for line in plan.splitlines() if str(checkout) in line][:5]


def test_one_simulator_runs_scenarios_as_fresh_simulators_do() -> None:
    from emgsim.biomech.model import load_model
    from emgsim.biomech.simulate import SimulationError, SimulationOptions, Simulator, simulate

    model = load_model(REPO / "config" / "model.yaml")
    options = SimulationOptions.from_model(model, label="family")
    t = np.arange(0, 1.0, 0.005)
    flexion = [0.05 + 0.3 * k * np.sin(np.pi * t) ** 2 for k in (1.0, 0.5)]
    runs = [{"BIClong": f, "BRA": f, "BRD": f, "TRIlong": 0.05 + 0 * t} for f in flexion]
    shared = Simulator(model, options)
    for exc in runs:
        reused = shared.run(time_s=t, excitation=exc, initial_angle_deg=16.0, label="scenario")
        fresh = simulate(model, time_s=t, excitation=exc, initial_angle_deg=16.0, options=options)
        assert reused.equals(fresh)
    # the run's label, not the simulator's, names it in errors
    bad = {"BIClong": t * 0 + 2.0}
    with pytest.raises((ValueError, SimulationError), match="weakness_20"):
        shared.run(time_s=t, excitation=bad, initial_angle_deg=16.0, label="T01 weakness_20 paper")


def test_one_simulation_from_an_sto_file_needs_no_pandas(tmp_path: Path) -> None:
    """A script that reads excitations from a ``.sto`` file and runs one simulation as arrays
    (``read_sto_columns``, ``Simulator.run_columns``) never imports pandas (about 0.3 s of a fresh process,
    emgsim.biomech.columns), and gets what ``read_sto`` and ``Simulator.run`` give as DataFrames."""
    import json

    import pandas as pd

    from emgsim.biomech.model import load_model
    from emgsim.biomech.simulate import SimulationOptions, Simulator
    from emgsim.biomech.sto import read_sto, write_sto

    t = np.arange(0, 0.6, 0.005)
    exc = {"time": t, "BIClong": 0.05 + 0.3 * np.sin(np.pi * t) ** 2, "TRIlong": 0.05 + 0 * t}
    sto = write_sto(tmp_path / "controls.sto", pd.DataFrame(exc), name="controls", in_degrees=False)
    code = f"""
import json, sys
from emgsim.startup import skip_unused_format_checkers
skip_unused_format_checkers()
from emgsim.biomech.model import load_model
from emgsim.biomech.simulate import SimulationOptions, Simulator
from emgsim.biomech.sto import read_sto_columns
model = load_model({str(REPO / "config" / "model.yaml")!r})
table = read_sto_columns({str(sto)!r})
exc = {{m: table[m] for m in ("BIClong", "TRIlong")}}
run = Simulator(model, SimulationOptions.from_model(model)).run_columns(
    time_s=table["time"], excitation=exc, initial_angle_deg=20.0)
print(json.dumps({{"pandas": "pandas" in sys.modules, "names": run.names, "values": run.values.tolist(),
                  "tendon": run.attrs["tendon"]}}))
"""
    proc = _python(code)
    assert proc.returncode == 0, proc.stderr[-3000:]
    child = json.loads(proc.stdout.strip().splitlines()[-1])
    assert child["pandas"] is False
    model = load_model(REPO / "config" / "model.yaml")
    table = read_sto(sto)
    frame = Simulator(model, SimulationOptions.from_model(model)).run(
        time_s=table["time"].to_numpy(),
        excitation={m: table[m].to_numpy() for m in ("BIClong", "TRIlong")},
        initial_angle_deg=20.0,
    )
    assert child["names"] == list(frame.columns)
    assert np.array_equal(np.asarray(child["values"]), frame.to_numpy())  # JSON keeps float64 exactly
    assert child["tendon"] == frame.attrs["tendon"]


def test_the_workflow_definition_does_not_import_scipy_signal() -> None:
    """Every Snakemake invocation (a no-op rerun, ``-n``, ``--report``, the rule graph) parses the Snakefile;
    the emgsim modules it imports load ``scipy.signal`` (1-2 CPU-s) only inside the functions that filter, not
    at import. The imports are taken from the workflow files themselves."""

    lines = []
    for path in [REPO / "Snakefile", *sorted((REPO / "workflow" / "rules").glob("*.smk"))]:
        lines += [
            m.group(0) for m in re.finditer(r"^from emgsim[\w.]* import [^\n(]+$", path.read_text(), re.M)
        ]
    assert any("emgsim.study.screening" in line for line in lines)  # the module that used to pull it in
    proc = _python(
        "\n".join(
            ["import sys", *lines, "print(sorted(m for m in sys.modules if m.startswith('scipy.signal')))"]
        )
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"


def test_the_paper_steps_do_not_import_scipy() -> None:
    """The paper's table, comparison and figure jobs read the outcomes through ``outcomes_wide``; importing
    the modules they use loads neither ``scipy.signal`` nor ``scipy.optimize`` (about 1 CPU-s per job),
    which only computing the outcomes needs."""
    modules = [
        "emgsim.pipeline.paper",
        "emgsim.report.tables",
        "emgsim.report.claims",
        "emgsim.report.figures",
        "emgsim.study.mqi",
        "emgsim.study.outcomes",
    ]
    proc = _python(
        "\n".join(
            [
                "import sys",
                *(f"import {m}" for m in modules),
                "print(sorted(m for m in sys.modules if m.startswith(('scipy.signal', 'scipy.optimize'))))",
            ]
        )
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.strip() == "[]"


def test_cancel_pending_timers_stops_a_timer_before_it_fires() -> None:
    """The Snakefile's onsuccess/onerror call: a pending timer (as Snakemake's scheduler leaves them) is
    cancelled, so it neither fires nor keeps the process alive; a timer that has fired is not counted."""
    from emgsim.startup import cancel_pending_timers

    fired: list[str] = []
    done = threading.Timer(0.0, lambda: fired.append("done"))
    done.start()
    done.join(timeout=30)
    pending = threading.Timer(600.0, lambda: fired.append("pending"))
    pending.start()
    assert cancel_pending_timers() == 1
    pending.join(timeout=30)
    assert not pending.is_alive()
    assert fired == ["done"]


def test_the_snakefile_cancels_the_timers_at_the_end_of_every_run() -> None:
    """Both end handlers call it (a failed run would otherwise also wait for the scheduler's timers), and the
    workflow profile's rate limit is the one the timers' period comes from."""
    text = (REPO / "Snakefile").read_text()
    for handler in ("onsuccess:", "onerror:"):
        body = text.split(handler, 1)[1].split("\n\n", 1)[0]
        assert "cancel_pending_timers()" in body, handler
    profile = yaml.safe_load((REPO / "profiles" / "default" / "config.yaml").read_text())
    count, _timespan = profile["max-jobs-per-timespan"].split("/")
    slurm = yaml.safe_load((REPO / "profiles" / "slurm" / "config.yaml").read_text())
    assert int(count) >= slurm["jobs"]  # no limit on what the cluster profile may queue


def test_end_process_runs_the_exit_handlers_flushes_and_skips_the_teardown(tmp_path) -> None:
    """end_process: atexit handlers and weakref finalizers run, buffered output arrives, exit code 0, and the
    interpreter's module teardown (here: a module-level object's __del__) does not run."""
    code = (
        "import atexit, sys, weakref, tempfile\n"
        "from pathlib import Path\n"
        "from emgsim.startup import end_process\n"
        f"out = Path({str(tmp_path)!r})\n"
        "atexit.register(lambda: (out / 'atexit.txt').write_text('ran'))\n"
        "class Box: pass\n"
        "box = Box()\n"
        "weakref.finalize(box, lambda: (out / 'finalize.txt').write_text('ran'))\n"
        "class Teardown:\n"
        "    def __del__(self): sys.__stderr__.write('teardown ran')\n"
        "keep = Teardown()\n"
        "sys.stdout.write('buffered, no newline')\n"
        "end_process()\n"
        "print('not reached')\n"
    )
    proc = _python(code)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout == "buffered, no newline"
    assert (tmp_path / "atexit.txt").read_text() == "ran"
    assert (tmp_path / "finalize.txt").read_text() == "ran"
    assert "teardown ran" not in proc.stderr
    # without it, the same script's teardown runs the finalizer of the module-level object
    normal = _python(code.replace("end_process()\n", ""))
    assert normal.returncode == 0 and "teardown ran" in normal.stderr, normal.stderr
