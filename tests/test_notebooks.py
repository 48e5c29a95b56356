"""Executed notebooks: reproducible headless execution (emgsim.report.notebooks), both notebooks on a tiny
workflow run, and the MQI weight-sensitivity figure (emgsim.report.sensitivity_figures)."""

from __future__ import annotations

import base64
import json
import sys
from pathlib import Path

import matplotlib.colors as mcolors
import nbformat
import numpy as np
import pandas as pd
import pytest

from emgsim import reference
from emgsim.datafiles import read_parquet, write_parquet
from emgsim.report import audit as paper_audit
from emgsim.report.figures import FigureInputError, family_colour
from emgsim.report.notebooks import (
    KERNELSPEC,
    RESULTS_ENV,
    NotebookError,
    canonical_notebook,
    execute_notebook,
    family_runs,
    kernel_spec,
    simulation_index,
)
from emgsim.report.sensitivity_figures import mqi_range_figure
from emgsim.study.mqi import fit_table4_weights
from emgsim.study.scenarios import load_scenarios

NOTEBOOKS = ("explore_results", "paper_audit")
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


# ----------------------------------------------------------------------------------------------------------
# helpers


def _notebook(path: Path, *sources: str) -> Path:
    """Write a notebook with one code cell per source (fixed cell ids)."""
    cells = [nbformat.v4.new_code_cell(s, id=f"cell-{i}") for i, s in enumerate(sources)]
    metadata = {"kernelspec": {"name": "other", "display_name": "x"}}
    nb = nbformat.v4.new_notebook(cells=cells, metadata=metadata)
    path.write_text(nbformat.writes(nb))
    return path


def _outputs(nb: dict, kind: str | None = None) -> list[dict]:
    return [
        o
        for c in nb["cells"]
        if c["cell_type"] == "code"
        for o in c["outputs"]
        if kind is None or o["output_type"] == kind
    ]


def _text(output: dict, mime: str) -> str:
    value = output.get("data", {}).get(mime, "")
    return "".join(value) if isinstance(value, list) else value


def _pngs(nb: dict) -> list[bytes]:
    return [base64.b64decode(_text(o, "image/png")) for o in _outputs(nb) if "image/png" in o.get("data", {})]


def _cell(nb: dict, cell_id: str) -> dict:
    return next(c for c in nb["cells"] if c.get("id") == cell_id)


# ----------------------------------------------------------------------------------------------------------
# the source notebooks


@pytest.mark.parametrize("name", NOTEBOOKS)
def test_source_notebooks_are_clean_and_parameterised(repo, name) -> None:
    nb = json.loads((repo / "notebooks" / f"{name}.ipynb").read_text())
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    assert all(not c["outputs"] and c["execution_count"] is None for c in code), "outputs committed"
    ids = [c["id"] for c in nb["cells"]]
    assert len(set(ids)) == len(ids) and all(i.startswith(name) for i in ids), "cell ids must be fixed"
    parameters = [c for c in code if "parameters" in c["metadata"].get("tags", [])]
    assert len(parameters) == 1 and RESULTS_ENV in "".join(parameters[0]["source"])
    assert nb["metadata"]["kernelspec"] == KERNELSPEC
    assert not any("execution" in c["metadata"] for c in nb["cells"])


# ----------------------------------------------------------------------------------------------------------
# canonical form and kernel


def test_kernel_spec_runs_the_given_interpreter() -> None:
    spec = kernel_spec("/opt/py/bin/python3.11")
    assert spec["argv"] == ["/opt/py/bin/python3.11", "-m", "emgsim.report.kernel", "-f", "{connection_file}"]
    assert spec["language"] == "python"


def _executed(model_ids: tuple[str, str], stamp: str) -> dict:
    """An executed notebook as nbclient leaves it: random widget ids, execution timestamps."""
    outer, inner = model_ids
    return {
        "nbformat": 4,
        "nbformat_minor": 5,
        "metadata": {
            "kernelspec": {"name": "venv-kernel", "display_name": "whatever", "language": "python"},
            "widgets": {
                "application/vnd.jupyter.widget-state+json": {
                    "state": {
                        inner: {"model_name": "LayoutModel", "state": {}},
                        outer: {"model_name": "DropdownModel", "state": {"layout": f"IPY_MODEL_{inner}"}},
                    },
                    "version_major": 2,
                    "version_minor": 0,
                }
            },
        },
        "cells": [
            {
                "cell_type": "code",
                "id": "c1",
                "execution_count": 1,
                "metadata": {"execution": {"iopub.execute_input": stamp}, "tags": ["keep"]},
                "source": "menu",
                "outputs": [
                    {
                        "output_type": "display_data",
                        "metadata": {},
                        "data": {
                            "application/vnd.jupyter.widget-view+json": {"model_id": outer},
                            "text/plain": "Dropdown()",
                        },
                    }
                ],
            }
        ],
    }


def test_canonical_notebook_removes_what_varies_between_runs() -> None:
    a = canonical_notebook(_executed(("9f" * 16, "a1" * 16), "2026-01-01T10:00:00Z"))
    b = canonical_notebook(_executed(("0c" * 16, "77" * 16), "2026-06-30T23:59:59Z"))
    assert a == b
    state = a["metadata"]["widgets"]["application/vnd.jupyter.widget-state+json"]["state"]
    # numbered in order of creation (the state's order), references renamed alike
    assert list(state) == ["emgsim-widget-0001", "emgsim-widget-0002"]
    assert state["emgsim-widget-0002"]["state"]["layout"] == "IPY_MODEL_emgsim-widget-0001"
    view = a["cells"][0]["outputs"][0]["data"]["application/vnd.jupyter.widget-view+json"]
    assert view["model_id"] == "emgsim-widget-0002"
    assert a["cells"][0]["metadata"] == {"tags": ["keep"]}
    assert a["metadata"]["kernelspec"] == KERNELSPEC
    assert a["cells"][0]["outputs"][0]["data"]["text/plain"] == "Dropdown()"


@pytest.fixture(scope="module")
def hostile_jupyter(tmp_path_factory) -> Path:
    """A Jupyter data dir whose 'python3' kernel would run a non-existent interpreter."""
    root = tmp_path_factory.mktemp("jupyter")
    spec = root / "kernels" / "python3"
    spec.mkdir(parents=True)
    (spec / "kernel.json").write_text(
        json.dumps(
            {
                "argv": ["/nonexistent/python", "-m", "ipykernel_launcher", "-f", "{connection_file}"],
                "display_name": "broken",
                "language": "python",
            }
        )
    )
    return root


def test_execute_notebook_uses_this_interpreter_and_is_byte_identical(tmp_path, hostile_jupyter, monkeypatch):
    # A user-installed 'python3' kernel must not be used: the kernel is sys.executable.
    monkeypatch.setenv("JUPYTER_PATH", str(hostile_jupyter))
    monkeypatch.setenv("JUPYTER_DATA_DIR", str(hostile_jupyter))
    results = tmp_path / "results"
    results.mkdir()
    src = _notebook(
        tmp_path / "probe.ipynb",
        "import os, sys\nprint(sys.executable)\nprint(os.environ['EMGSIM_RESULTS_DIR'])\n"
        "print(os.environ['PYTHONHASHSEED'])\n"
        # the kernel starts as emgsim's processes do: jsonschema without its unused rfc3987 grammars
        "import jsonschema\nprint(sorted(n for n in ('jsonschema', 'rfc3987_syntax') if sys.modules.get(n)))",
        "%matplotlib inline\nimport matplotlib\nfrom IPython.display import display\n"
        "from matplotlib.figure import Figure\n"
        "from matplotlib_inline.backend_inline import set_matplotlib_formats\n"
        "set_matplotlib_formats('png', bbox_inches='tight', metadata={'Software': None})\n"
        "fig = Figure(figsize=(2, 2), dpi=100)\nfig.add_subplot().plot([0, 1], [1, 0])\ndisplay(fig)",
        "import ipywidgets\nipywidgets.VBox([ipywidgets.Dropdown(options=['a', 'b'])])",
    )
    first = execute_notebook(src, tmp_path / "out1" / "probe.ipynb", results_dir=results, timeout_s=120)
    second = execute_notebook(src, tmp_path / "out2" / "probe.ipynb", results_dir=results, timeout_s=120)
    assert first.read_bytes() == second.read_bytes()
    nb = json.loads(first.read_text())
    printed = "".join(_outputs(nb, "stream")[0]["text"]).splitlines()
    assert printed == [sys.executable, str(results.resolve()), "0", "['jsonschema']"]
    pngs = _pngs(nb)
    assert len(pngs) == 1 and pngs[0].startswith(PNG_SIGNATURE) and b"Software" not in pngs[0]
    assert nb["metadata"]["kernelspec"] == KERNELSPEC
    assert not any("execution" in c["metadata"] for c in nb["cells"])
    state = nb["metadata"]["widgets"]["application/vnd.jupyter.widget-state+json"]["state"]
    assert state and all(k.startswith("emgsim-widget-") for k in state)


def test_execute_notebook_reports_a_failing_cell(tmp_path) -> None:
    (tmp_path / "results").mkdir()
    src = _notebook(tmp_path / "bad.ipynb", "x = 1", "raise ValueError('no such participant: P99')")
    dst = tmp_path / "out" / "bad.ipynb"
    with pytest.raises(NotebookError, match=r"bad\.ipynb.*(?s:.*)no such participant: P99") as err:
        execute_notebook(src, dst, results_dir=tmp_path / "results", timeout_s=60)
    assert "\x1b[" not in str(err.value)
    assert not dst.exists()


def test_execute_notebook_rejects_bad_arguments(tmp_path) -> None:
    src = _notebook(tmp_path / "ok.ipynb", "1")
    (tmp_path / "results").mkdir()
    with pytest.raises(NotebookError, match="missing.ipynb: notebook not found"):
        execute_notebook(tmp_path / "missing.ipynb", tmp_path / "o.ipynb", results_dir=tmp_path, timeout_s=1)
    with pytest.raises(NotebookError, match="results folder .* does not exist"):
        execute_notebook(src, tmp_path / "o.ipynb", results_dir=tmp_path / "nope", timeout_s=1)
    with pytest.raises(NotebookError, match="timeout_s must be a positive"):
        execute_notebook(src, tmp_path / "o.ipynb", results_dir=tmp_path / "results", timeout_s=0)


# ----------------------------------------------------------------------------------------------------------
# loaders


def test_simulation_index_checks_the_files(tmp_path) -> None:
    with pytest.raises(NotebookError, match="no simulation tables"):
        simulation_index(tmp_path, mode="paper")
    table = pd.DataFrame({"time_s": [0.0, 0.1], "angle_deg": [1.0, 2.0]})
    meta = {"participant_id": "P01", "scenario": "healthy", "family": "baseline"}
    write_parquet(table, tmp_path / "simulations" / "paper" / "P01" / "healthy.parquet", metadata=meta)
    with pytest.raises(NotebookError, match="no simulation tables"):
        simulation_index(tmp_path, mode="calibrated")  # one mode's folder is not the other's
    index = simulation_index(tmp_path, mode="paper")
    columns = ["participant_id", "scenario", "family", "level_label", "paper_condition"]
    assert index[columns].values.tolist() == [["P01", "healthy", "baseline", "healthy", "healthy"]]
    with pytest.raises(NotebookError, match=r"P01: no simulation of \['weakness_20'\] \(family 'weakness'\)"):
        family_runs(
            tmp_path, participant_id="P01", family="weakness", order=["healthy", "weakness_20"], mode="paper"
        )
    write_parquet(table, tmp_path / "simulations" / "paper" / "P01" / "weakness_20.parquet", metadata=meta)
    with pytest.raises(NotebookError, match="weakness_20.parquet: metadata says .* scenario 'healthy'"):
        simulation_index(tmp_path, mode="paper")


# ----------------------------------------------------------------------------------------------------------
# MQI weight-sensitivity figure


def _sensitivity() -> pd.DataFrame:
    rows = [
        ("P01", "weakness", "healthy", 80.0, 79.0, 70.0, 90.0),
        ("P01", "weakness", "weakness_20", 60.0, 58.0, 50.0, 66.0),
        ("P01", "tremor", "healthy", 75.0, 70.0, 40.0, 95.0),
        ("P01", "tremor", "tremor_20", 72.0, 71.0, 45.0, 92.0),
        ("P02", "weakness", "healthy", 1.0, 1.0, 1.0, 1.0),
    ]
    cols = ["participant_id", "family", "scenario", "mqi_reference", "mqi_mean", "mqi_p05", "mqi_p95"]
    return pd.DataFrame(rows, columns=cols)


def _line(fig, gid: str):
    lines = [ln for ln in fig.axes[0].lines if ln.get_gid() == gid]
    assert len(lines) == 1, gid
    return lines[0]


def test_mqi_range_figure_draws_the_table_values() -> None:
    table = _sensitivity()
    fig = mqi_range_figure(table, participant_id="P01", paper_mqi={("weakness", "weakness_20"): 55.0})
    mine = table[table["participant_id"] == "P01"]
    xs = []
    for r in mine.itertuples(index=False):
        key = f"{r.family}:{r.scenario}"
        rng = _line(fig, f"range:{key}")
        assert list(rng.get_ydata()) == [r.mqi_p05, r.mqi_p95]
        assert mcolors.to_hex(rng.get_color()) == family_colour(r.family)
        assert list(_line(fig, f"reference:{key}").get_ydata()) == [r.mqi_reference]
        assert list(_line(fig, f"mean:{key}").get_ydata()) == [r.mqi_mean, r.mqi_mean]
        xs.append(rng.get_xdata()[0])
    # one slot per scenario in table order, a 0.8 gap between the families
    assert np.allclose(xs, [0.0, 1.0, 2.8, 3.8])
    assert list(_line(fig, "paper:weakness:weakness_20").get_ydata()) == [55.0]
    assert [ln.get_gid() for ln in fig.axes[0].lines if str(ln.get_gid()).startswith("paper:")] == [
        "paper:weakness:weakness_20"
    ]
    assert [t.get_text() for t in fig.axes[0].get_xticklabels()] == list(mine["scenario"])
    assert fig.axes[0].get_ylim()[1] >= 100.0


@pytest.mark.parametrize(
    ("change", "message"),
    [
        (lambda t: t.drop(columns="mqi_p95"), r"missing column\(s\) \['mqi_p95'\]"),
        (lambda t: t.assign(mqi_p05=t["mqi_p95"] + 1.0), "mqi_p05 > mqi_p95 at family 'weakness'"),
        (lambda t: t.assign(mqi_mean=np.nan), "'mqi_mean' has a non-finite"),
        (lambda t: pd.concat([t, t.iloc[[0]]]), "'healthy' occurs more than once"),
        (lambda t: t.iloc[0:0], "no rows"),
    ],
)
def test_mqi_range_figure_rejects_bad_tables(change, message) -> None:
    table = _sensitivity()
    table = table[table["participant_id"] == "P01"].drop(columns="participant_id")
    with pytest.raises(FigureInputError, match=message):
        mqi_range_figure(change(table))


def test_mqi_range_figure_needs_the_participant_when_several() -> None:
    with pytest.raises(FigureInputError, match=r"holds participants \['P01', 'P02'\]; pass participant_id"):
        mqi_range_figure(_sensitivity())
    with pytest.raises(FigureInputError, match="no rows of participant 'P09'"):
        mqi_range_figure(_sensitivity(), participant_id="P09")
    with pytest.raises(FigureInputError, match="expected a pandas DataFrame"):
        mqi_range_figure({"family": []})  # type: ignore[arg-type]


# ----------------------------------------------------------------------------------------------------------
# both notebooks executed by the workflow on the tiny study


@pytest.fixture(scope="module")
def tiny_notebooks(tiny_study) -> Path:
    """The shared tiny study (tests/conftest.py): `rule all` includes the executed notebooks."""
    return tiny_study


def _executed_nb(workdir: Path, name: str) -> dict:
    return json.loads((workdir / "results" / "notebooks" / f"{name}.ipynb").read_text())


@pytest.mark.workflow
@pytest.mark.parametrize("name", NOTEBOOKS)
def test_rule_executes_the_notebook_cleanly(tiny_notebooks, name) -> None:
    path = tiny_notebooks / "results" / "notebooks" / f"{name}.ipynb"
    nb = json.loads(path.read_text())
    code = [c for c in nb["cells"] if c["cell_type"] == "code"]
    assert [c["execution_count"] for c in code] == list(range(1, len(code) + 1))
    assert not _outputs(nb, "error")
    assert not [o for o in _outputs(nb, "stream") if o["name"] == "stderr"], "warnings in the notebook"
    assert nb["metadata"]["kernelspec"] == KERNELSPEC
    assert not any("execution" in c["metadata"] for c in nb["cells"])
    # nothing machine-specific: the results folder's absolute path does not leak into the copy
    assert str(tiny_notebooks) not in path.read_text()
    assert (tiny_notebooks / "results" / "logs" / "notebooks" / f"{name}.log").is_file()


@pytest.mark.workflow
def test_executed_notebooks_are_byte_identical_on_re_execution(repo, tiny_notebooks, tmp_path) -> None:
    for name in NOTEBOOKS:
        again = execute_notebook(
            repo / "notebooks" / f"{name}.ipynb",
            tmp_path / f"{name}.ipynb",
            results_dir=tiny_notebooks / "results",
            timeout_s=600,
        )
        assert again.read_bytes() == (tiny_notebooks / "results" / "notebooks" / f"{name}.ipynb").read_bytes()


@pytest.mark.workflow
def test_explore_results_shows_the_default_selection(tiny_notebooks) -> None:
    results = tiny_notebooks / "results"
    nb = _executed_nb(tiny_notebooks, "explore_results")
    scenarios = load_scenarios(tiny_notebooks / "config" / "scenarios.yaml")
    families = list(scenarios.families)
    summary = _text(_cell(nb, "explore_results-04")["outputs"][0], "text/markdown")
    expected = f"**1 participant(s)** (T01), **{len(scenarios)} scenarios** in {len(families)} families"
    assert expected in summary
    assert "Representative participant (screening): **T01**. Excitation mode: **calibrated**" in summary
    # the outcome values shown are those of results/outcomes (healthy ROM, 3 decimals)
    outcomes, _ = read_parquet(results / "outcomes" / "calibrated" / "outcomes.parquet")
    rom = outcomes.query("scenario == 'healthy' and measure == 'rom_deg'")["value"].iloc[0]
    assert f"{rom:.3f}" in _text(_cell(nb, "explore_results-06")["outputs"][1], "text/plain")
    # the default selection: kinematics, moment and excitations of the first family as PNG
    plotted = _cell(nb, "explore_results-10")["outputs"]
    assert len(plotted) == 3 and all(o["data"]["image/png"] for o in plotted)
    assert all(base64.b64decode(_text(o, "image/png")).startswith(PNG_SIGNATURE) for o in plotted)
    # the interactive menus: options are the participants and the configured families
    state = nb["metadata"]["widgets"]["application/vnd.jupyter.widget-state+json"]["state"]
    menus = {
        s["state"]["description"]: s["state"]["_options_labels"]
        for s in state.values()
        if s["model_name"] == "DropdownModel"
    }
    assert menus == {"participant": ["T01"], "family": families}
    assert "application/vnd.jupyter.widget-view+json" in _cell(nb, "explore_results-12")["outputs"][0]["data"]


@pytest.mark.workflow
def test_paper_audit_reports_the_audit_and_the_sensitivity(tiny_notebooks) -> None:
    results = tiny_notebooks / "results"
    nb = _executed_nb(tiny_notebooks, "paper_audit")
    table4 = reference.load_table4()
    audit = paper_audit.audit_table4(table4)
    equal = audit[audit["quantity"] == "mqi_equal_weights"]
    sentence = _text(_cell(nb, "paper_audit-05")["outputs"][0], "text/markdown")
    assert f"{int(equal['consistent'].sum())} of {len(table4)} rows agree within rounding" in sentence
    assert f"(mean {equal['difference'].mean():.1f})" in sentence
    weights = _text(_cell(nb, "paper_audit-07")["outputs"][0], "text/plain")
    fit = fit_table4_weights(table4, constrained=True)
    assert all(f"{fit.weights[c]:.4f}" in weights for c in ("kinematic", "moment", "stability"))
    assert f"{fit.rmse_mqi:.4f}" in weights
    best = paper_audit.kinematic_candidates(reference.load_table3(), table4).query("condition == 'rmse'")
    best_name = best.sort_values("difference")["candidate"].iloc[0]
    assert _text(_cell(nb, "paper_audit-09")["outputs"][0], "text/plain").split("\n")[2].startswith(best_name)
    assert len(_pngs(nb)) == 1  # the MQI range figure
    stability = pd.read_csv(results / "outcomes" / "calibrated" / "mqi_ranking_stability.tsv", sep="\t")
    shown = _text(_cell(nb, "paper_audit-14")["outputs"][0], "text/plain")
    assert all(order in shown for order in stability["reference_order"].str.slice(0, 20))


def test_execute_notebook_is_reproducible_for_notebooks_without_cell_ids(tmp_path) -> None:
    # nbformat 4.4 has no cell ids: none may be invented (randomly) on the way.
    (tmp_path / "results").mkdir()
    old = {
        "nbformat": 4,
        "nbformat_minor": 4,
        "metadata": {},
        "cells": [
            {"cell_type": "code", "metadata": {}, "source": "1 + 1", "outputs": [], "execution_count": None}
        ],
    }
    src = tmp_path / "old.ipynb"
    src.write_text(json.dumps(old))
    one = execute_notebook(src, tmp_path / "a.ipynb", results_dir=tmp_path / "results", timeout_s=60)
    two = execute_notebook(src, tmp_path / "b.ipynb", results_dir=tmp_path / "results", timeout_s=60)
    assert one.read_bytes() == two.read_bytes()
    nb = json.loads(one.read_text())
    assert "id" not in nb["cells"][0] and nb["nbformat_minor"] == 4
    assert _text(nb["cells"][0]["outputs"][0], "text/plain") == "2"
