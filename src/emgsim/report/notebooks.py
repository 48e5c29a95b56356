"""Executed notebooks as reproducible outputs, and the small loaders the notebooks use.

:func:`execute_notebook` runs a notebook of ``notebooks/`` headless with nbclient and writes the executed copy
so that two executions on the same results give byte-identical files:

* the kernel is the running interpreter (``sys.executable``) through a kernel spec written into a temporary
  folder, so neither a user-installed ``python3`` kernel nor a missing one changes what runs;
* the kernel gets the results folder in ``EMGSIM_RESULTS_DIR`` and the excitation mode to show in
  ``EMGSIM_MODE`` (the notebooks' parameter cell reads both),
  ``PYTHONHASHSEED=0``, an empty temporary ``IPYTHONDIR`` (no user startup files) and the folder this
  ``emgsim`` package was imported from in front of ``PYTHONPATH`` (the kernel imports the same code);
* nbclient's execution timestamps are not recorded (and any left in the source are removed), the kernel spec
  of the notebook's metadata is fixed to :data:`KERNELSPEC`, and the random ids of ipywidgets models are
  replaced by ids numbered in order of creation (:func:`canonical_notebook`);
* figures are PNGs rendered by the notebooks with the Agg renderer at a fixed dpi and without the
  ``Software`` PNG text chunk (the notebooks' setup cell), which makes the images byte-identical.

The loaders (:func:`simulation_index`, :func:`family_runs`) read what the workflow wrote under
``results/simulations/{mode}`` and ``results/scenarios/{mode}`` so that the notebooks stay short.
"""

from __future__ import annotations

import json
import os
import re
import sys
import tempfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd

import emgsim
from emgsim.datafiles import atomic_path, read_parquet
from emgsim.errors import EmgsimError

__all__ = [
    "KERNELSPEC",
    "RESULTS_ENV",
    "FamilyRuns",
    "NotebookError",
    "canonical_notebook",
    "execute_notebook",
    "family_runs",
    "kernel_spec",
    "simulation_index",
]

#: Environment variable holding the results folder the notebooks read (their parameter cell).
RESULTS_ENV = "EMGSIM_RESULTS_DIR"
#: Environment variable of the excitation mode the notebooks show (``paper`` or ``calibrated``).
MODE_ENV = "EMGSIM_MODE"
#: Environment variable with the folder of the published reference data (config ``reference_data``), unset
#: for the copy bundled with emgsim.
REFERENCE_ENV = "EMGSIM_REFERENCE_DIR"
#: Kernel spec recorded in every executed notebook (fixed: it must not depend on the machine).
KERNELSPEC: dict[str, str] = {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"}
#: MIME type of a widget view output and key of the widget state in the notebook metadata (nbformat).
_WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
_WIDGET_STATE = "application/vnd.jupyter.widget-state+json"
#: ANSI colour codes of IPython tracebacks (removed from error messages).
_ANSI = re.compile(r"\x1b\[[0-9;]*m")


class NotebookError(EmgsimError):
    """A notebook cannot be executed: missing file, bad argument, or a cell that raised (message names it)."""


# ----------------------------------------------------------------------------------------------------------
# execution


def kernel_spec(python: str | os.PathLike[str]) -> dict[str, Any]:
    """The ``kernel.json`` content of an ipykernel kernel that runs ``python``.

    Args:
        python: the interpreter (absolute path), normally ``sys.executable``.

    Returns:
        A kernel spec dict: ``argv`` = ``[python, "-m", "emgsim.report.kernel", "-f", "{connection_file}"]``
        (ipykernel's launcher, started as emgsim's processes start: :mod:`emgsim.report.kernel`),
        ``display_name`` and ``language`` of :data:`KERNELSPEC`.
    """
    return {
        "argv": [str(python), "-m", "emgsim.report.kernel", "-f", "{connection_file}"],
        "display_name": KERNELSPEC["display_name"],
        "language": KERNELSPEC["language"],
        "metadata": {"debugger": False},
    }


def _widget_model_ids(nb: Mapping[str, Any]) -> list[str]:
    """Widget model ids in order of creation: the saved widget state first, then any view output."""
    ids: list[str] = []
    state = nb.get("metadata", {}).get("widgets", {}).get(_WIDGET_STATE, {}).get("state", {})
    ids.extend(state)
    for cell in nb.get("cells", []):
        for output in cell.get("outputs", []):
            model = output.get("data", {}).get(_WIDGET_VIEW, {}).get("model_id")
            if model and model not in ids:
                ids.append(model)
    return ids


def canonical_notebook(nb: Mapping[str, Any]) -> dict[str, Any]:
    """A copy of an executed notebook without the parts that vary between executions.

    Removes the ``execution`` timestamps of every cell's metadata, sets ``metadata.kernelspec`` to
    :data:`KERNELSPEC`, and renames ipywidgets model ids (random UUIDs) to ``emgsim-widget-0001``, ... in
    order of creation, in the widget state and in every output and reference (``IPY_MODEL_<id>``) alike.

    Args:
        nb: an nbformat v4 notebook (``NotebookNode`` or plain dict).

    Returns:
        A plain dict (write it with ``nbformat.writes``, which sorts the keys).
    """
    out = json.loads(json.dumps(nb))
    for cell in out.get("cells", []):
        cell.get("metadata", {}).pop("execution", None)
    out.setdefault("metadata", {})["kernelspec"] = dict(KERNELSPEC)
    ids = _widget_model_ids(out)
    if ids:
        text = json.dumps(out)
        for i, model in enumerate(ids, start=1):
            text = text.replace(model, f"emgsim-widget-{i:04d}")
        out = json.loads(text)
    return out


def _notebook_text(nb: Mapping[str, Any]) -> str:
    """nbformat's on-disk form (sorted keys, one-space indent) with a final newline."""
    import nbformat

    node = nbformat.from_dict(nb)
    text = nbformat.writes(node, version=4)
    return text if text.endswith("\n") else text + "\n"


def _kernel_env(
    results_dir: Path, ipython_dir: Path, mode: str, reference_dir: Path | None = None
) -> dict[str, str]:
    """The kernel's environment: ours plus the results folder, the excitation mode, the reference-data
    folder (if configured), a fixed hash seed and an empty IPython dir."""
    package_root = str(Path(emgsim.__file__).resolve().parents[1])
    env = dict(os.environ)
    path = env.get("PYTHONPATH", "")
    env["PYTHONPATH"] = package_root + (os.pathsep + path if path else "")
    env[RESULTS_ENV] = str(results_dir)
    env[MODE_ENV] = mode
    env.pop(REFERENCE_ENV, None)
    if reference_dir is not None:
        env[REFERENCE_ENV] = str(Path(reference_dir).resolve())
    env["PYTHONHASHSEED"] = "0"
    env["IPYTHONDIR"] = str(ipython_dir)
    env.pop("MPLBACKEND", None)  # the notebooks select the inline backend themselves
    return env


def _file_stream(stream: Any) -> Any:
    """``stream`` if it is backed by a file descriptor (a rule's log file), else None (inherit fd 2)."""
    try:
        stream.fileno()
    except (AttributeError, OSError, ValueError):
        return None
    return stream


def execute_notebook(
    src: Path | str,
    dst: Path | str,
    *,
    results_dir: Path | str,
    timeout_s: float,
    mode: str = "calibrated",
    cwd: Path | str | None = None,
    reference_dir: Path | str | None = None,
) -> Path:
    """Execute a notebook headless on a results folder and write the reproducible executed copy.

    Args:
        src: the notebook (``notebooks/*.ipynb``; outputs it may hold are replaced).
        dst: the executed copy to write (e.g. ``results/notebooks/explore_results.ipynb``); written
            atomically, parent folders created.
        results_dir: the results folder the notebook reads (passed as ``EMGSIM_RESULTS_DIR``); must exist.
        timeout_s: longest run time of one cell (s, > 0).
        mode: the excitation mode the notebook shows (passed as ``EMGSIM_MODE``).
        cwd: working directory of the kernel; default the folder of ``src``.
        reference_dir: folder of the published reference data (config ``reference_data``, passed as
            ``EMGSIM_REFERENCE_DIR``); ``None`` = the bundled copy.

    The kernel's own stderr (start-up warnings, a crash) goes to ``sys.stderr`` when that is a file (the
    rule's log, ``emgsim.pipeline.runner.run_step``).

    Returns:
        ``dst``.

    Raises:
        NotebookError: ``src`` or ``results_dir`` missing, ``timeout_s`` not positive, or a cell raised an
            error or timed out (the message names the notebook, the cell and the error).
    """
    import nbformat
    from jupyter_client.kernelspec import KernelSpecManager
    from jupyter_client.manager import AsyncKernelManager
    from nbclient import NotebookClient
    from nbclient.exceptions import CellExecutionError, CellTimeoutError, DeadKernelError

    src, dst, results_dir = Path(src), Path(dst), Path(results_dir).resolve()
    if not src.is_file():
        raise NotebookError(f"{src}: notebook not found")
    if not results_dir.is_dir():
        raise NotebookError(f"{src}: results folder {results_dir} does not exist (run the workflow first)")
    if not (isinstance(timeout_s, int | float) and timeout_s > 0):
        raise NotebookError(f"{src}: timeout_s must be a positive number of seconds, got {timeout_s!r}")
    try:
        nb = nbformat.read(src, as_version=4)
    except (OSError, ValueError) as exc:
        raise NotebookError(f"{src}: not a readable notebook ({exc})") from exc
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = [], None
        cell.metadata.pop("execution", None)
    nb.metadata["kernelspec"] = dict(KERNELSPEC)
    work_dir = Path(cwd).resolve() if cwd is not None else src.resolve().parent
    with tempfile.TemporaryDirectory(prefix="emgsim-kernel-") as tmp:
        kernels = Path(tmp) / "kernels"
        (kernels / KERNELSPEC["name"]).mkdir(parents=True)
        (kernels / KERNELSPEC["name"] / "kernel.json").write_text(json.dumps(kernel_spec(sys.executable)))
        (Path(tmp) / "ipython").mkdir()
        km = AsyncKernelManager(
            kernel_name=KERNELSPEC["name"], kernel_spec_manager=KernelSpecManager(kernel_dirs=[str(kernels)])
        )
        client = NotebookClient(
            nb,
            km=km,
            kernel_name=KERNELSPEC["name"],
            timeout=timeout_s,
            record_timing=False,
            store_widget_state=True,
            allow_errors=False,
        )
        try:
            client.execute(
                cleanup_kc=True,
                cwd=str(work_dir),
                env=_kernel_env(
                    results_dir,
                    Path(tmp) / "ipython",
                    mode,
                    None if reference_dir is None else Path(reference_dir),
                ),
                stderr=_file_stream(sys.stderr),
            )
        except CellTimeoutError as exc:
            raise NotebookError(f"{src}: a cell ran longer than timeout_s = {timeout_s} s ({exc})") from exc
        except CellExecutionError as exc:
            raise NotebookError(f"{src}: a cell raised an error:\n{_ANSI.sub('', str(exc))}") from exc
        except DeadKernelError as exc:
            raise NotebookError(f"{src}: the kernel died ({exc})") from exc
    text = _notebook_text(canonical_notebook(nb))
    with atomic_path(dst) as tmp_dst:
        tmp_dst.write_text(text, encoding="utf-8")
    return dst


# ----------------------------------------------------------------------------------------------------------
# loaders for the notebooks


def simulation_index(results_dir: Path | str, *, mode: str) -> pd.DataFrame:
    """Every simulation of one excitation mode, from the metadata of
    ``results/simulations/{mode}/{p}/{s}.parquet``.

    Args:
        results_dir: the results folder.
        mode: the excitation mode (``paper`` or ``calibrated``).

    Returns:
        One row per simulation, sorted by participant and scenario: ``participant_id, scenario, family,
        level_label, paper_condition`` (the paper's condition id, Table 4; the scenario name when none is
        recorded), ``simulation, excitation`` (the two file paths; ``excitation`` is
        ``results/scenarios/{mode}/{p}/{s}.parquet``).

    Raises:
        NotebookError: no simulation found, or a file whose metadata lacks ``participant_id``, ``scenario`` or
            ``family`` or does not match its path.
    """
    root = Path(results_dir) / "simulations" / mode
    files = sorted(root.glob("*/*.parquet"))
    if not files:
        raise NotebookError(f"{root}: no simulation tables (run the workflow first)")
    rows = []
    for path in files:
        meta = _parquet_metadata(path)
        missing = [k for k in ("participant_id", "scenario", "family") if k not in meta]
        if missing:
            raise NotebookError(f"{path}: metadata lacks {missing}")
        if (meta["participant_id"], meta["scenario"]) != (path.parent.name, path.stem):
            raise NotebookError(
                f"{path}: metadata says participant {meta['participant_id']!r}, scenario {meta['scenario']!r}"
            )
        scenario_meta = meta.get("scenario_metadata", {})
        rows.append(
            {
                "participant_id": meta["participant_id"],
                "scenario": meta["scenario"],
                "family": meta["family"],
                "level_label": scenario_meta.get("level_label", meta["scenario"]),
                "paper_condition": scenario_meta.get("paper_condition") or meta["scenario"],
                "simulation": path,
                "excitation": Path(results_dir) / "scenarios" / mode / path.parent.name / path.name,
            }
        )
    return pd.DataFrame(rows)


def _parquet_metadata(path: Path) -> dict[str, Any]:
    """The ``emgsim`` key-value metadata of a parquet file, without reading its data."""
    import pyarrow.parquet as pq

    from emgsim.datafiles import METADATA_KEY

    raw = (pq.read_schema(path).metadata or {}).get(METADATA_KEY)
    return json.loads(raw) if raw else {}


@dataclass(frozen=True)
class FamilyRuns:
    """The runs of one participant x impairment family, ready for ``emgsim.report.figures``.

    Attributes:
        participant_id: the participant.
        family: the impairment family.
        order: scenario names, healthy baseline first, then the levels mild to severe.
        simulations: scenario -> simulation table.
        excitations: scenario -> excitation table.
        labels: scenario -> level label (``config/scenarios.yaml`` ``level_label``).
        windows_pct: the tremor episode windows (% cycle) of the family, or None.
    """

    participant_id: str
    family: str
    order: tuple[str, ...]
    simulations: dict[str, pd.DataFrame]
    excitations: dict[str, pd.DataFrame]
    labels: dict[str, str]
    windows_pct: tuple[tuple[float, float], ...] | None


def family_runs(
    results_dir: Path | str,
    *,
    participant_id: str,
    family: str,
    order: Sequence[str],
    mode: str,
    baseline: str = "healthy",
) -> FamilyRuns:
    """Read the simulation and excitation tables of one participant x family.

    Args:
        results_dir: the results folder.
        participant_id: the participant.
        family: the impairment family (``config/scenarios.yaml``).
        order: the family's scenarios in figure order (e.g. from ``results/outcomes/mqi.tsv``, which lists the
            healthy baseline and the levels of each family in config order).
        mode: the excitation mode (``paper`` or ``calibrated``).
        baseline: name of the healthy baseline (simulated once, shared by every family).

    Returns:
        The :class:`FamilyRuns`; the tremor windows are the ``merged_windows_pct`` recorded by the scenario
        stage.

    Raises:
        NotebookError: ``order`` empty, or a scenario of ``order`` not simulated for the participant.
    """
    if not order:
        raise NotebookError(f"family_runs: no scenarios given for family {family!r}")
    index = simulation_index(results_dir, mode=mode)
    runs = index[index["participant_id"] == participant_id].set_index("scenario")
    missing = [s for s in order if s not in runs.index]
    if missing:
        raise NotebookError(
            f"{Path(results_dir) / 'simulations' / mode / participant_id}: no simulation of {missing} "
            f"(family {family!r})"
        )
    sims: dict[str, pd.DataFrame] = {}
    excs: dict[str, pd.DataFrame] = {}
    windows: tuple[tuple[float, float], ...] | None = None
    for name in order:
        sims[name], meta = read_parquet(runs.loc[name, "simulation"])
        excs[name] = read_parquet(runs.loc[name, "excitation"])[0]
        for params in meta.get("scenario_metadata", {}).get("parameters", []):
            merged = params.get("merged_windows_pct") if isinstance(params, Mapping) else None
            if merged and windows is None:
                windows = tuple((float(a), float(b)) for a, b in merged)
    labels = {s: ("healthy" if s == baseline else str(runs.loc[s, "level_label"])) for s in order}
    return FamilyRuns(
        participant_id=participant_id,
        family=family,
        order=tuple(order),
        simulations=sims,
        excitations=excs,
        labels=labels,
        windows_pct=windows,
    )
