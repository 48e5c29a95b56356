"""Tests of emgsim.report.figures: the paper's figures 1-13 as matplotlib objects.

Each figure is built from synthetic inputs whose content is known (sinusoidal angle and moment with a known
peak, the paper's own Table 4 MQI values, hand-written and Snakemake-written rule graphs) and the returned
Figure is inspected: number of axes, lines per axes, the plotted data, labels with units, legend texts,
colours per family. Saving twice must give identical bytes (PNG and PDF).
"""

from __future__ import annotations

import colorsys
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import matplotlib.colors as mcolors
import numpy as np
import pandas as pd
import pytest
from matplotlib.collections import PathCollection, PolyCollection
from matplotlib.patches import FancyArrowPatch

from emgsim import MUSCLES
from emgsim.errors import EmgsimError
from emgsim.report import figures as fg
from emgsim.report import rulegraph

REPO = Path(__file__).resolve().parents[1]

# ---- synthetic inputs -----------------------------------------------------------------------------------

# Scenario -> (peak angle deg, peak moment N·m, cycle duration s, samples). Different durations and sample
# counts per scenario, so time normalisation is exercised; values echo the paper's Table 3/4 weakness rows.
WEAKNESS = {
    "healthy": (85.18, 74.41, 3.0, 301),
    "weakness_20": (64.83, 44.43, 2.8, 281),
    "weakness_40": (53.67, 30.07, 2.6, 131),
    "weakness_60": (43.69, 17.38, 2.5, 251),
}
LABELS = {"healthy": "healthy", "weakness_20": "-20 %", "weakness_40": "-40 %", "weakness_60": "-60 %"}


def _sim(peak_deg: float, peak_nm: float, duration_s: float, n: int, *, scale: float = 1.0) -> pd.DataFrame:
    """One cycle: angle = peak sin^2(pi t/T) (peak at 50 %), moment = peak sin(2 pi t/T) (peak at 25 %)."""
    t = np.linspace(0.0, duration_s, n)
    return pd.DataFrame(
        {
            "time_s": t,
            "angle_deg": scale * peak_deg * np.sin(np.pi * t / duration_s) ** 2,
            "velocity_deg_s": np.gradient(scale * peak_deg * np.sin(np.pi * t / duration_s) ** 2, t),
            "net_moment_nm": scale * peak_nm * np.sin(2.0 * np.pi * t / duration_s),
        }
    )


def _simulations(scale: float = 1.0) -> dict[str, pd.DataFrame]:
    return {name: _sim(*spec, scale=scale) for name, spec in WEAKNESS.items()}


def _excitations(family_factors: dict[str, float], *, extensor: float = 0.2) -> dict[str, pd.DataFrame]:
    """Flexors = factor * sin^2 over the cycle, TRIlong constant; 0-100 % phase."""
    out = {}
    for name, factor in family_factors.items():
        t = np.linspace(0.0, 3.0, 151)
        phase = 100.0 * t / 3.0
        bell = np.sin(np.pi * t / 3.0) ** 2
        out[name] = pd.DataFrame(
            {
                "time_s": t,
                "phase_pct": phase,
                "BIClong": factor * bell,
                "TRIlong": np.full_like(t, extensor),
                "BRA": factor * 0.8 * bell,
                "BRD": factor * 0.6 * bell,
            }
        )
    return out


def _outcomes(sims: dict[str, pd.DataFrame]) -> pd.DataFrame:
    """Analytic outcomes of :func:`_sim`: peak angle at T/2, peak moment at T/4, ROM = peak angle."""
    rows = []
    for name, (peak_deg, peak_nm, duration_s, _) in WEAKNESS.items():
        if name in sims:
            rows.append(
                {
                    "participant_id": "P01",
                    "family": "weakness",
                    "scenario": name,
                    "rom_deg": peak_deg,
                    "peak_flexion_deg": peak_deg,
                    "time_to_peak_flexion_s": duration_s / 2.0,
                    "peak_moment_nm": peak_nm,
                    "time_to_peak_moment_s": duration_s / 4.0,
                }
            )
    return pd.DataFrame(rows)


# The paper's Table 4 (shared/paper/table4.csv): family, condition, MQI.
PAPER_TABLE4 = [
    ("weakness", "healthy", 79.14),
    ("weakness", "weakness_20", 54.71),
    ("weakness", "weakness_40", 43.67),
    ("weakness", "weakness_60", 33.59),
    ("coactivation", "healthy", 76.64),
    ("coactivation", "coactivation_1", 69.35),
    ("coactivation", "coactivation_2", 58.18),
    ("coactivation", "coactivation_3", 51.80),
    ("spasticity", "healthy", 76.38),
    ("spasticity", "mild", 68.56),
    ("spasticity", "moderate", 54.66),
    ("spasticity", "severe", 32.66),
    ("tremor", "healthy", 75.54),
    ("tremor", "tremor_20", 74.48),
    ("tremor", "tremor_40", 70.76),
    ("tremor", "tremor_60", 66.30),
]

# `snakemake --rulegraph` of the main workflow when this branch started (aabafb4), verbatim.
MAIN_RULEGRAPH = """digraph snakemake_dag {
    graph[bgcolor=white, margin=0];
    node[shape=box, style=rounded, fontname=sans,                 fontsize=10, penwidth=2];
    edge[penwidth=2, color=grey];
\t0[label = "all", color = "0.00 0.6 0.85", style="rounded"];
\t1[label = "preprocess", color = "0.33 0.6 0.85", style="rounded"];
\t1 -> 0
}            """

# The planned full pipeline (docs/DESIGN.md stages), by hand; node ids deliberately not in layer order.
FULL_RULEGRAPH = """digraph snakemake_dag {
    graph[bgcolor=white, margin=0];
    node[shape=box, style=rounded, fontname=sans, fontsize=10, penwidth=2];
    edge[penwidth=2, color=grey];
    // a comment line
    7[label = "all", color = "0.00 0.6 0.85", style="rounded"];
    3[label = "preprocess", color = "0.10 0.6 0.85", style="rounded"];
    0[label = "screening", color = "0.20 0.6 0.85", style="rounded"];
    5[label = "scenarios", color = "0.30 0.6 0.85", style="rounded"];
    2[label = "simulate", color = "0.40 0.6 0.85", style="rounded"];
    6[label = "outcomes", color = "0.50 0.6 0.85", style="rounded"];
    1[label = "paper", color = "0.60 0.6 0.85", style="rounded"];
    4[label = "provenance", color = "0.60 0.6 0.85", style="rounded"];
    3 -> 0
    3 -> 5
    0 -> 5
    5 -> 2 -> 6
    6 -> 1;
    1 -> 7
    4 -> 7
    6 -> 4
    6 -> 1
}
"""
FULL_EDGES = {
    ("preprocess", "screening"),
    ("preprocess", "scenarios"),
    ("screening", "scenarios"),
    ("scenarios", "simulate"),
    ("simulate", "outcomes"),
    ("outcomes", "paper"),
    ("paper", "all"),
    ("provenance", "all"),
    ("outcomes", "provenance"),
}


def _legend_texts(ax) -> list[str]:
    legend = ax.get_legend()
    assert legend is not None, "axes has no legend"
    return [t.get_text() for t in legend.get_texts()]


def _hue_deg(colour: str) -> float:
    r, g, b = mcolors.to_rgb(colour)
    return 360.0 * colorsys.rgb_to_hsv(r, g, b)[0]


def _luminance(colour: str) -> float:
    r, g, b = mcolors.to_rgb(colour)
    return 0.2126 * r + 0.7152 * g + 0.0722 * b


# ---- style ----------------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("family", "hue_range"),
    [("weakness", (15.0, 40.0)), ("coactivation", (90.0, 160.0)), ("tremor", (195.0, 235.0))],
)
def test_scenario_style_ramps_the_paper_family_colour_and_darkens_with_severity(family, hue_range):
    healthy = fg.scenario_style("healthy", family, 0)
    assert healthy["color"] == "#000000"
    assert healthy["label"] == "healthy"
    levels = [fg.scenario_style(f"{family}_{k}", family, k, n_levels=3) for k in (1, 2, 3)]
    for style in levels:
        assert hue_range[0] <= _hue_deg(style["color"]) <= hue_range[1], style["color"]
    lum = [_luminance(s["color"]) for s in levels]
    assert lum[0] > lum[1] > lum[2] > 0.0
    assert fg.scenario_style("x", family, 2, label="-40 %")["label"] == "-40 %"
    assert _hue_deg(fg.family_colour(family)) == pytest.approx(np.mean(hue_range), abs=40.0)


def test_spasticity_is_red():
    lum = []
    for k in (1, 2, 3):
        colour = fg.scenario_style("s", "spasticity", k)["color"]
        hue = _hue_deg(colour)
        assert hue <= 15.0 or hue >= 345.0, colour
        lum.append(_luminance(colour))
    assert lum == sorted(lum, reverse=True)


def test_scenario_style_rejects_bad_level_index():
    with pytest.raises(fg.FigureInputError, match="level_index"):
        fg.scenario_style("weakness_80", "weakness", 4, n_levels=3)
    with pytest.raises(ValueError, match="n_levels"):
        fg.scenario_style("weakness_80", "weakness", 1, n_levels=0)


def test_unknown_family_gets_the_fallback_ramp():
    import matplotlib

    expected = mcolors.to_hex(matplotlib.colormaps[fg.FALLBACK_COLOURMAP](fg.FAMILY_COLOUR_POSITION))
    assert fg.family_colour("dystonia") == expected


# ---- kinematics and moment ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("builder", "column", "ylabel"),
    [
        (fg.kinematics_figure, "angle_deg", "elbow flexion angle (deg)"),
        (fg.moment_figure, "net_moment_nm", "net elbow moment (N·m)"),
    ],
)
def test_cycle_figure_plots_each_scenario_time_normalised(builder, column, ylabel):
    sims = _simulations()
    # Mapping order with healthy last: the figure must still draw it first.
    shuffled = {k: sims[k] for k in ("weakness_20", "weakness_40", "weakness_60", "healthy")}
    fig = builder(shuffled, family="weakness", labels=LABELS)
    assert len(fig.axes) == 1
    ax = fig.axes[0]
    assert ax.get_xlabel() == "movement cycle (%)"
    assert ax.get_ylabel() == ylabel
    order = ["healthy", "weakness_20", "weakness_40", "weakness_60"]
    assert len(ax.lines) == 4
    assert _legend_texts(ax) == [LABELS[n] for n in order]
    for k, (line, name) in enumerate(zip(ax.lines, order, strict=True)):
        table = sims[name]
        duration = WEAKNESS[name][2]
        np.testing.assert_allclose(
            line.get_xdata(), 100.0 * table["time_s"].to_numpy() / duration, atol=1e-12
        )
        np.testing.assert_array_equal(line.get_ydata(), table[column].to_numpy())
        assert line.get_xdata()[0] == 0.0 and line.get_xdata()[-1] == pytest.approx(100.0)
        expected = fg.scenario_style(name, "weakness", k, n_levels=3)["color"]
        assert mcolors.to_hex(line.get_color()) == expected
    assert ax.get_xlim() == (0.0, 100.0)


def test_kinematics_figure_marks_rom_and_peak_from_the_outcomes():
    sims = _simulations()
    fig = fg.kinematics_figure(sims, family="weakness", outcomes=_outcomes(sims), labels=LABELS)
    ax = fig.axes[0]
    assert len(ax.lines) == 4  # markers are a scatter, not extra lines
    markers = [c for c in ax.collections if isinstance(c, PathCollection)]
    assert len(markers) == 4
    for marker, name in zip(markers, ["healthy", "weakness_20", "weakness_40", "weakness_60"], strict=True):
        # Analytic: the angle peaks at half the cycle, i.e. 50 %.
        np.testing.assert_allclose(marker.get_offsets(), [[50.0, WEAKNESS[name][0]]], atol=1e-9)
    box = next(t for t in ax.texts if t.get_gid() == "outcomes").get_text()
    assert "healthy: peak 85.2 deg at 1.50 s, ROM 85.2 deg" in box
    assert "-60 %: peak 43.7 deg at 1.25 s, ROM 43.7 deg" in box


def test_moment_figure_marks_the_peak_net_flexion_moment():
    sims = _simulations()
    fig = fg.moment_figure(sims, family="weakness", outcomes=_outcomes(sims), labels=LABELS)
    markers = [c for c in fig.axes[0].collections if isinstance(c, PathCollection)]
    np.testing.assert_allclose(markers[1].get_offsets(), [[25.0, 44.43]], atol=1e-9)
    box = next(t for t in fig.axes[0].texts if t.get_gid() == "outcomes").get_text()
    assert "-20 %: peak 44.4 N·m at 0.70 s" in box


def test_outcomes_must_cover_every_plotted_scenario():
    sims = _simulations()
    outcomes = _outcomes(sims)
    with pytest.raises(fg.FigureInputError, match="no row for scenario 'weakness_60'"):
        fg.kinematics_figure(sims, family="weakness", outcomes=outcomes.iloc[:3])
    with pytest.raises(fg.FigureInputError, match="missing column"):
        fg.moment_figure(sims, family="weakness", outcomes=outcomes.drop(columns="peak_moment_nm"))
    two = pd.concat([outcomes, outcomes.assign(participant_id="P02")])
    with pytest.raises(fg.FigureInputError, match="one participant"):
        fg.kinematics_figure(sims, family="weakness", outcomes=two)


def test_cycle_figure_rejects_bad_time_axis_and_values():
    sims = _simulations()
    late = sims["healthy"].assign(time_s=sims["healthy"]["time_s"] + 0.5)
    with pytest.raises(fg.FigureInputError, match=r"simulations\['healthy'\].*start at 0 s"):
        fg.kinematics_figure({**sims, "healthy": late}, family="weakness")
    backwards = sims["healthy"].copy()
    backwards.loc[10, "time_s"] = backwards.loc[9, "time_s"]
    with pytest.raises(fg.FigureInputError, match="strictly increasing; first violation at row 10"):
        fg.kinematics_figure({**sims, "healthy": backwards}, family="weakness")
    nan = sims["weakness_40"].copy()
    nan.loc[5, "net_moment_nm"] = np.nan
    with pytest.raises(EmgsimError, match=r"weakness_40.*'net_moment_nm' has 1 non-finite"):
        fg.moment_figure({**sims, "weakness_40": nan}, family="weakness")
    with pytest.raises(ValueError, match="missing column"):
        fg.kinematics_figure({"healthy": sims["healthy"].drop(columns="angle_deg")}, family="weakness")
    with pytest.raises(fg.FigureInputError, match="non-empty mapping"):
        fg.moment_figure({}, family="weakness")


def test_explicit_order_must_list_the_scenarios_present():
    sims = _simulations()
    order = ["healthy", "weakness_60", "weakness_40", "weakness_20"]
    fig = fg.kinematics_figure(sims, family="weakness", order=order)
    assert _legend_texts(fig.axes[0]) == order
    with pytest.raises(fg.FigureInputError, match="order"):
        fg.kinematics_figure(sims, family="weakness", order=order[:3])


def test_tremor_windows_are_shaded():
    sims = _simulations()
    fig = fg.moment_figure(sims, family="tremor", windows_pct=[[20.0, 60.0], [60.0, 85.0]])
    spans = [c for c in fig.axes[0].get_children() if c.get_gid() == "window"]
    assert len(spans) == 2
    assert len(fig.axes[0].lines) == 4
    with pytest.raises(fg.FigureInputError, match="windows_pct"):
        fg.moment_figure(sims, family="tremor", windows_pct=[[60.0, 20.0]])


# ---- activations ----------------------------------------------------------------------------------------


def test_activation_figure_one_axes_per_muscle_one_line_per_scenario():
    exc = _excitations({"healthy": 1.0, "weakness_20": 0.8, "weakness_40": 0.6, "weakness_60": 0.4})
    fig = fg.activation_figure(exc, family="weakness", muscles=MUSCLES, labels=LABELS)
    assert len(fig.axes) == len(MUSCLES)
    for ax, muscle in zip(fig.axes, MUSCLES, strict=True):
        assert ax.get_title().startswith(f"{muscle}: ")
        assert ax.get_ylabel() == "excitation (-)"
        assert ax.get_xlabel() == "movement cycle (%)"
        assert len(ax.lines) == 4
        for line, name in zip(ax.lines, exc, strict=True):
            np.testing.assert_array_equal(line.get_xdata(), exc[name]["phase_pct"].to_numpy())
            np.testing.assert_array_equal(line.get_ydata(), exc[name][muscle].to_numpy())
        # one y scale over all muscles
        assert ax.get_ylim() == pytest.approx((0.0, 1.05))
    assert _legend_texts(fig.axes[0]) == list(LABELS.values())
    assert all(ax.get_legend() is None for ax in fig.axes[1:])
    # the antagonist is unchanged by weakness: every TRIlong line equals the healthy one
    tri = fig.axes[MUSCLES.index("TRIlong")]
    for line in tri.lines:
        np.testing.assert_array_equal(line.get_ydata(), tri.lines[0].get_ydata())


def test_activation_figure_flags_an_absent_muscle_and_subsets_muscles():
    exc = _excitations({"healthy": 1.0, "tremor_20": 1.0}, extensor=0.0)
    fig = fg.activation_figure(exc, family="tremor", muscles=("BIClong", "TRIlong", "BRD"))
    assert len(fig.axes) == 3
    assert "absent" in fig.axes[1].get_title()
    assert "absent" not in fig.axes[0].get_title()


def test_activation_figure_rejects_bad_tables():
    exc = _excitations({"healthy": 1.0, "weakness_20": 0.8})
    with pytest.raises(
        fg.FigureInputError, match=r"excitations\['weakness_20'\]: missing column\(s\) \['BRA'\]"
    ):
        fg.activation_figure(
            {**exc, "weakness_20": exc["weakness_20"].drop(columns="BRA")}, family="weakness"
        )
    for bad_phase in (exc["healthy"]["phase_pct"] * 1.01, exc["healthy"]["phase_pct"] + 1.0):
        bad = exc["healthy"].assign(phase_pct=bad_phase)
        with pytest.raises(fg.FigureInputError, match=r"excitations\['healthy'\]: column 'phase_pct'"):
            fg.activation_figure({**exc, "healthy": bad}, family="weakness")
    flat = exc["healthy"].copy()
    flat.loc[3, "phase_pct"] = flat.loc[2, "phase_pct"]
    with pytest.raises(fg.FigureInputError, match="strictly"):
        fg.activation_figure({**exc, "healthy": flat}, family="weakness")


def test_activation_figure_accepts_a_grid_that_ends_before_100_pct():
    # emgsim.emg.preprocess.resample_cycle: grid 0, dt, 2 dt, ... of a 3.007 s cycle ends at 3.00 s (99.77 %)
    t = np.arange(0.0, 3.007, 0.01)
    table = pd.DataFrame({"time_s": t, "phase_pct": 100.0 * t / 3.007, **{m: 0.5 + 0 * t for m in MUSCLES}})
    fig = fg.activation_figure({"healthy": table}, family="weakness")
    np.testing.assert_array_equal(fig.axes[0].lines[0].get_xdata(), table["phase_pct"].to_numpy())


# ---- cohort spread --------------------------------------------------------------------------------------


def test_cohort_mean_sd_on_analytic_cycles():
    # Three participants scaled 0.9, 1.0, 1.1 with different durations and sampling: on the 0-100 % grid the
    # angle is s * A * sin^2(pi phase / 100), so mean = A sin^2 and SD (ddof 1) = 0.1 A sin^2.
    cohort = {
        "P01": {"healthy": _sim(80.0, 70.0, 3.0, 601, scale=0.9)},
        "P02": {"healthy": _sim(80.0, 70.0, 2.0, 401, scale=1.0)},
        "P03": {"healthy": _sim(80.0, 70.0, 4.0, 801, scale=1.1)},
    }
    grid, mean, sd = fg.cohort_mean_sd(cohort, scenario="healthy", column="angle_deg", n_points=101)
    np.testing.assert_array_equal(grid, np.linspace(0.0, 100.0, 101))
    bell = 80.0 * np.sin(np.pi * grid / 100.0) ** 2
    np.testing.assert_allclose(mean, bell, atol=5e-3)
    np.testing.assert_allclose(sd, 0.1 * bell, atol=5e-3)
    _, _, sd1 = fg.cohort_mean_sd({"P01": cohort["P01"]}, scenario="healthy", column="angle_deg")
    assert np.all(np.isnan(sd1))


@pytest.mark.parametrize(
    ("builder", "column", "ylabel"),
    [
        (fg.cohort_kinematics_figure, "angle_deg", "elbow flexion angle (deg)"),
        (fg.cohort_moment_figure, "net_moment_nm", "net elbow moment (N·m)"),
    ],
)
def test_cohort_figures_draw_mean_lines_and_sd_bands(builder, column, ylabel):
    cohort = {p: _simulations(scale=s) for p, s in (("P01", 0.9), ("P02", 1.0), ("P03", 1.1))}
    fig = builder(cohort, family="weakness", labels=LABELS)
    assert len(fig.axes) == 1
    ax = fig.axes[0]
    assert ax.get_ylabel() == ylabel and ax.get_xlabel() == "movement cycle (%)"
    assert len(ax.lines) == 4
    bands = [c for c in ax.collections if isinstance(c, PolyCollection)]
    assert len(bands) == 4
    assert _legend_texts(ax) == list(LABELS.values())
    for line, name in zip(ax.lines, LABELS, strict=True):
        _, mean, _ = fg.cohort_mean_sd(cohort, scenario=name, column=column)
        np.testing.assert_array_equal(line.get_ydata(), mean)
        # the mean of 0.9, 1.0, 1.1 times the same curve is the curve of participant P02
        grid = np.asarray(line.get_xdata())
        phase = fg.cycle_phase_pct(cohort["P02"][name])
        expected = np.interp(grid, phase, cohort["P02"][name][column].to_numpy())
        np.testing.assert_allclose(line.get_ydata(), expected, atol=1e-9)
    assert "n = 3 participants" in fig.get_suptitle().replace("\n", " ")


def test_cohort_figure_requires_the_same_scenarios_for_everyone():
    cohort = {"P01": _simulations(), "P02": {k: v for k, v in _simulations().items() if k != "weakness_60"}}
    with pytest.raises(fg.FigureInputError, match="participant 'P02' has scenarios"):
        fg.cohort_kinematics_figure(cohort, family="weakness")


def test_cohort_figure_with_one_participant_has_no_band():
    fig = fg.cohort_moment_figure({"P01": _simulations()}, family="weakness")
    assert not [c for c in fig.axes[0].collections if isinstance(c, PolyCollection)]
    assert "no SD" in fig.get_suptitle().replace("\n", " ")


# ---- MQI ------------------------------------------------------------------------------------------------


def _mqi_table(with_paper: bool = True) -> pd.DataFrame:
    table = pd.DataFrame(PAPER_TABLE4, columns=["family", "scenario", "paper_mqi"])
    # "our" MQI: the paper's minus 3 points, so bars and markers are distinguishable
    table["mqi"] = table["paper_mqi"] - 3.0
    return table if with_paper else table.drop(columns="paper_mqi")


def test_mqi_figure_bars_grouped_and_coloured_by_family():
    table = _mqi_table()
    fig = fg.mqi_figure(table)
    assert len(fig.axes) == 1
    ax = fig.axes[0]
    bars = [p for p in ax.patches if (p.get_gid() or "").startswith("bar:")]
    assert len(bars) == len(table)
    for bar, row in zip(bars, table.itertuples(index=False), strict=True):
        assert bar.get_gid() == f"bar:{row.family}:{row.scenario}"
        assert bar.get_height() == pytest.approx(row.mqi)
        assert mcolors.to_hex(bar.get_facecolor()) == fg.family_colour(row.family)
        assert (bar.get_hatch() is not None) == (row.scenario == "healthy")
    # families in separate groups: a gap between the last bar of one family and the first of the next
    xs = [b.get_x() + b.get_width() / 2.0 for b in bars]
    assert np.diff(xs)[3] > np.diff(xs)[0]
    hues = {f: _hue_deg(fg.family_colour(f)) for f in ("weakness", "coactivation", "spasticity", "tremor")}
    assert 15 <= hues["weakness"] <= 40 and 90 <= hues["coactivation"] <= 160
    assert hues["spasticity"] <= 10 or hues["spasticity"] >= 345
    assert 195 <= hues["tremor"] <= 235
    markers = [c for c in ax.collections if isinstance(c, PathCollection)]
    assert len(markers) == 1
    np.testing.assert_allclose(markers[0].get_offsets()[:, 1], table["paper_mqi"])
    np.testing.assert_allclose(markers[0].get_offsets()[:, 0], xs, atol=1e-12)
    assert _legend_texts(ax) == [
        "muscle weakness",
        "antagonist co-activation",
        "spasticity-like activation",
        "tremor",
        "paper (Table 4)",
    ]
    assert ax.get_ylabel() == "MQI (0-100)"
    assert [t.get_text() for t in ax.get_xticklabels()] == list(table["scenario"])


def test_mqi_figure_without_paper_values_labels_and_nan():
    table = _mqi_table(with_paper=False)
    table.loc[5, "mqi"] = np.nan
    fig = fg.mqi_figure(table, labels={"coactivation_1": "+20 %"})
    ax = fig.axes[0]
    bars = [p for p in ax.patches if (p.get_gid() or "").startswith("bar:")]
    assert len(bars) == len(table) - 1
    assert any(t.get_text() == "n/a" for t in ax.texts)
    assert "paper (Table 4)" not in _legend_texts(ax)
    assert [t.get_text() for t in ax.get_xticklabels()][5] == "+20 %"


def test_mqi_figure_rejects_duplicates_and_missing_columns():
    table = _mqi_table()
    with pytest.raises(fg.FigureInputError, match="'weakness', scenario 'healthy' occurs more than once"):
        fg.mqi_figure(pd.concat([table, table.iloc[[0]]]))
    with pytest.raises(fg.FigureInputError, match=r"missing column\(s\) \['mqi'\]"):
        fg.mqi_figure(table.drop(columns="mqi"))
    with pytest.raises(fg.FigureInputError, match="non-numeric"):
        fg.mqi_figure(table.assign(mqi=["x"] * len(table)))


# ---- Fig. 1: rule graph ---------------------------------------------------------------------------------


def test_parse_rulegraph_of_main_and_hand_written():
    main = rulegraph.parse_rulegraph(MAIN_RULEGRAPH)
    assert main.labels == {"0": "all", "1": "preprocess"}
    assert main.edges == (("1", "0"),)
    full = rulegraph.parse_rulegraph(FULL_RULEGRAPH)
    assert sorted(full.labels.values()) == sorted(
        ["all", "preprocess", "screening", "scenarios", "simulate", "outcomes", "paper", "provenance"]
    )
    named = {(full.labels[a], full.labels[b]) for a, b in full.edges}
    assert named == FULL_EDGES
    assert len(full.edges) == len(FULL_EDGES)  # the repeated 6 -> 1 is one edge


@pytest.mark.parametrize(
    ("dot", "message"),
    [
        ("", "no complete 'digraph"),
        ("graph g {\n a -- b\n}", "line 1: expected 'digraph"),
        ('digraph g {\n 0[label = "a"];\n 0 -> 1\n}', "undeclared node '1'"),
        ('digraph g {\n 0[label = "a"];\n 0[label = "b"];\n}', "line 3: node '0' declared twice"),
        ('digraph g {\n 0[label = "a"];\n subgraph x {\n}', "line 3: not a node, edge or attribute"),
        ('digraph g {\n 0[label = "a"];\n', "missing closing brace"),
        ('digraph g {\n 0[label = "a"];\n}\n}', "after the closing brace"),
    ],
)
def test_parse_rulegraph_rejects_malformed_dot(dot, message):
    with pytest.raises(rulegraph.RuleGraphError, match=message):
        rulegraph.parse_rulegraph(dot)


def test_rulegraph_layers_follow_the_longest_path_and_reject_cycles():
    graph = rulegraph.parse_rulegraph(FULL_RULEGRAPH)
    layers = [[graph.labels[n] for n in layer] for layer in rulegraph.rulegraph_layers(graph)]
    assert layers == [
        ["preprocess"],
        ["screening"],
        ["scenarios"],
        ["simulate"],
        ["outcomes"],
        ["paper", "provenance"],
        ["all"],
    ]
    cyclic = rulegraph.parse_rulegraph(
        'digraph g {\n 0[label="a"];\n 1[label="b"];\n 2[label="c"];\n 0 -> 1 -> 0\n}'
    )
    with pytest.raises(rulegraph.RuleGraphError, match=r"\['a', 'b'\] form a cycle"):
        rulegraph.rulegraph_layers(cyclic)


def _workflow_artists(fig):
    ax = fig.axes[0]
    nodes = {t.get_gid()[5:]: t for t in ax.texts if (t.get_gid() or "").startswith("node:")}
    edges = {
        tuple(p.get_gid()[5:].split("->")): p
        for p in ax.patches
        if isinstance(p, FancyArrowPatch) and (p.get_gid() or "").startswith("edge:")
    }
    return nodes, edges


@pytest.mark.parametrize(
    ("dot", "edges"), [(MAIN_RULEGRAPH, {("preprocess", "all")}), (FULL_RULEGRAPH, FULL_EDGES)]
)
def test_figure01_has_one_node_per_rule_and_the_edges_of_the_dot(dot, edges):
    fig = fg.figure01_workflow(dot)
    assert len(fig.axes) == 1
    nodes, arrows = _workflow_artists(fig)
    expected_nodes = set(re.findall(r'label = "([^"]+)"', dot))
    assert set(nodes) == expected_nodes and len(nodes) == len(expected_nodes)
    assert set(arrows) == edges and len(arrows) == len(edges)
    for a, b in edges:  # every arrow goes left to right, from the source's box to the target's
        assert nodes[a].get_position()[0] < nodes[b].get_position()[0]
        assert arrows[(a, b)]._posA_posB == [nodes[a].get_position(), nodes[b].get_position()]
    # coloured by stage
    face = mcolors.to_hex(nodes["preprocess"].get_bbox_patch().get_facecolor())
    assert face == fg.rule_stage("preprocess")[1] == "#9ecae1"
    assert fg.rule_stage("all")[0] == "targets"
    assert fg.rule_stage("paper_tables")[0] == "(iv) outcome assessment"
    assert fg.rule_stage("papers")[0] == "targets"  # prefix only with "_"


def test_figure01_from_the_current_workflow_rulegraph():
    snakemake = Path(sys.executable).with_name("snakemake")
    if not snakemake.exists():
        snakemake = shutil.which("snakemake")
    if snakemake is None:
        pytest.skip("snakemake executable not found")
    proc = subprocess.run(
        [str(snakemake), "--rulegraph", "--quiet", "all"],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=180,
        env={**os.environ, "PYTHONPATH": str(REPO / "src")},
    )
    assert proc.returncode == 0, proc.stderr
    dot = proc.stdout
    declared = set()
    for smk in [REPO / "Snakefile", *sorted((REPO / "workflow" / "rules").glob("*.smk"))]:
        declared |= set(re.findall(r"^rule (\w+):", smk.read_text(), flags=re.MULTILINE))
    nodes, arrows = _workflow_artists(fg.figure01_workflow(dot))
    assert "all" in nodes and "preprocess" in nodes
    assert set(nodes) <= declared
    assert len(arrows) == len(re.findall(r"^\s*\d+ -> \d+\s*$", dot, flags=re.MULTILINE))


# ---- paper_figure dispatch ------------------------------------------------------------------------------


def _data_for(number: int) -> dict[str, object]:
    kind, family = fg.PAPER_FIGURES[number]
    if kind == "workflow":
        return {"rulegraph_dot": FULL_RULEGRAPH}
    if kind == "mqi":
        return {"mqi": _mqi_table()}
    if kind == "activation":
        return {"excitations": _excitations({"healthy": 1.0, f"{family}_a": 0.8, f"{family}_b": 0.6})}
    sims = _simulations()
    return {"simulations": {"healthy": sims["healthy"], f"{family}_a": sims["weakness_20"]}}


@pytest.mark.parametrize("number", range(1, 14))
def test_paper_figure_dispatches_with_family_and_caption(number):
    fig = fg.paper_figure(number, **_data_for(number))
    kind, family = fg.PAPER_FIGURES[number]
    assert fig.paper_number == number
    assert fig.paper_caption == fg.PAPER_CAPTIONS[number]
    suptitle = fig.get_suptitle().replace("\n", " ")
    assert suptitle == f"Figure {number}. {fg.PAPER_CAPTIONS[number]}"
    expected_axes = {"workflow": 1, "mqi": 1, "activation": 4, "kinematics": 1, "moment": 1}[kind]
    assert len(fig.axes) == expected_axes
    if family is not None:
        n_levels = len(fig.axes[0].lines) - 1
        for k, line in enumerate(fig.axes[0].lines):
            expected = fg.scenario_style("x", family, k, n_levels=n_levels)["color"]
            assert mcolors.to_hex(line.get_color()) == expected
        expected_ylabel = {
            "activation": "excitation (-)",
            "kinematics": "elbow flexion angle (deg)",
            "moment": "net elbow moment (N·m)",
        }[kind]
        assert fig.axes[0].get_ylabel() == expected_ylabel


def test_paper_figure_families_follow_the_paper():
    families = {n: fg.PAPER_FIGURES[n][1] for n in range(2, 13)}
    assert [families[n] for n in (2, 3, 4)] == ["weakness"] * 3
    assert [families[n] for n in (5, 6, 7)] == ["coactivation"] * 3
    assert [families[n] for n in (8, 9)] == ["spasticity"] * 2
    assert [families[n] for n in (10, 11, 12)] == ["tremor"] * 3
    assert "orange" in fg.PAPER_CAPTIONS[13] and "(blue)" in fg.PAPER_CAPTIONS[13]


def test_paper_figure_rejects_bad_numbers_and_fixed_arguments():
    for bad in (0, 14):
        with pytest.raises(fg.FigureInputError, match="1..13"):
            fg.paper_figure(bad)
    with pytest.raises(fg.FigureInputError, match="'family' is fixed"):
        fg.paper_figure(3, simulations=_simulations(), family="tremor")


# ---- determinism ----------------------------------------------------------------------------------------


@pytest.mark.parametrize("number", [1, 2, 4, 13])
@pytest.mark.parametrize("suffix", [".png", ".pdf"])
def test_saving_the_same_figure_twice_gives_identical_bytes(tmp_path, number, suffix):
    first, second = tmp_path / f"a{suffix}", tmp_path / f"b{suffix}"
    fg.save_figure(fg.paper_figure(number, **_data_for(number)), first)
    fg.save_figure(fg.paper_figure(number, **_data_for(number)), second)
    data = first.read_bytes()
    assert len(data) > 1000
    assert data == second.read_bytes()
    assert (data[:4] == b"\x89PNG") if suffix == ".png" else data.startswith(b"%PDF")


def _laid_out_once() -> fg.Figure:
    """A 2 x 2 figure with long tick labels, laid out once by ``tight_layout`` (as the QC and calibration
    figures are)."""
    fig = fg.Figure(figsize=(5, 4))
    t = np.linspace(0.0, 2.0, 400)
    for k, ax in enumerate(fig.subplots(2, 2).ravel()):
        ax.plot(t, np.sin(2 * np.pi * (k + 1) * t), label=f"trace {k}")
        ax.set_ylabel("elbow angle (deg)")
        ax.legend(loc="best")
    fig.tight_layout()
    return fig


@pytest.mark.parametrize("autolayout", [False, True])
@pytest.mark.parametrize("suffix", [".png", ".pdf"])
def test_a_figure_laid_out_once_is_drawn_once_with_matplotlibs_bytes(
    tmp_path, suffix, autolayout, monkeypatch
):
    """matplotlib keeps a placeholder layout engine after ``tight_layout``, and ``savefig`` then draws the
    whole figure once more before the real draw; ``save_figure`` drops the placeholder. The file is what
    ``savefig`` writes with the placeholder in place, also where the rc settings ask for a layout engine
    (which would lay the figure out anew)."""
    monkeypatch.setitem(fg.matplotlib.rcParams, "figure.autolayout", autolayout)
    metadata = {".png": {"Software": None}, ".pdf": {"Creator": None, "Producer": None, "CreationDate": None}}
    reference = tmp_path / f"reference{suffix}"
    _laid_out_once().savefig(
        reference, format=suffix[1:], metadata=metadata[suffix], dpi=150 if suffix == ".png" else None
    )
    draws = []
    original = fg.Figure.draw
    monkeypatch.setattr(fg.Figure, "draw", lambda self, renderer: draws.append(1) or original(self, renderer))
    fg.save_figure(_laid_out_once(), tmp_path / f"saved{suffix}")
    assert len(draws) == 1
    assert (tmp_path / f"saved{suffix}").read_bytes() == reference.read_bytes()


# ---- with the configured scenarios (emgsim.study.scenarios, config/scenarios.yaml) -------------------------


def test_activation_figures_of_the_configured_scenarios():
    from emgsim.study.scenarios import apply_scenario, load_scenarios

    scenarios = load_scenarios(REPO / "config" / "scenarios.yaml")
    t = np.arange(0.0, 3.0, 0.01)
    phase = 100.0 * t / 3.0
    bell = np.sin(np.pi * t / 3.0) ** 2
    cycle = pd.DataFrame(
        {
            "time_s": t,
            "phase_pct": phase,
            "BIClong": 0.5 * bell,
            "TRIlong": 0.1 + 0.2 * bell,
            "BRA": 0.4 * bell,
        }
    ).assign(BRD=0.3 * bell)
    for family, factors in (
        ("weakness", (0.8, 0.6, 0.4)),
        ("coactivation", (1.2, 1.4, 1.6)),
        ("tremor", None),
    ):
        members = scenarios.family(family)
        excitations = {s.name: apply_scenario(cycle, s)[0] for s in members}
        labels = {s.name: s.level_label for s in members}
        fig = fg.activation_figure(excitations, family=family, labels=labels)
        assert _legend_texts(fig.axes[0]) == [s.level_label for s in members]
        by_muscle = {m: fig.axes[k].lines for k, m in enumerate(MUSCLES)}
        healthy = {m: np.asarray(lines[0].get_ydata()) for m, lines in by_muscle.items()}
        for k in (1, 2, 3):
            y = {m: np.asarray(lines[k].get_ydata()) for m, lines in by_muscle.items()}
            if family == "weakness":  # flexors scaled, antagonist unchanged (§2.4.1, §3.1)
                for m in ("BIClong", "BRA", "BRD"):
                    np.testing.assert_allclose(y[m], factors[k - 1] * healthy[m], atol=1e-12)
                np.testing.assert_array_equal(y["TRIlong"], healthy["TRIlong"])
            elif family == "coactivation":  # only TRIlong raised; flexor lines overlap (§3.2, Fig. 5)
                np.testing.assert_allclose(y["TRIlong"], factors[k - 1] * healthy["TRIlong"], atol=1e-12)
                for m in ("BIClong", "BRA", "BRD"):
                    np.testing.assert_array_equal(y[m], healthy[m])
            else:  # tremor only inside its 20-85 % episode (config/scenarios.yaml)
                outside = (phase < 20.0) | (phase > 85.0)
                for m in MUSCLES:
                    np.testing.assert_allclose(y[m][outside], healthy[m][outside], atol=1e-12)
                assert np.ptp(y["TRIlong"] - healthy["TRIlong"]) > 0.0


# ---- preprocessing QC: every cycle boundary visible ----------------------------------------------------


def _qc_trial(bounds_s: list[tuple[float, float]], plausible: list[bool], *, fs: float = 200.0):
    from emgsim.emg.preprocess import TrialEnvelopes

    n = int(20 * fs)
    t = np.arange(n) / fs
    env = 0.1 + 0.05 * np.sin(2 * np.pi * 0.4 * t) ** 2
    cycles = pd.DataFrame(
        {
            "cycle": range(1, len(bounds_s) + 1),
            "start_sample": [int(round(a * fs)) for a, _ in bounds_s],
            "end_sample": [int(round(b * fs)) for _, b in bounds_s],
        }
    )
    cycles["start_s"] = cycles["start_sample"] / fs
    cycles["end_s"] = cycles["end_sample"] / fs
    cycles["duration_s"] = cycles["end_s"] - cycles["start_s"]
    cycles["plausible"] = plausible
    trial = TrialEnvelopes(
        trial="t1",
        sampling_rate_hz=fs,
        envelopes_mv={"BIClong": env, "TRIlong": env},
        normalised={"BIClong": env / env.max(), "TRIlong": env / env.max()},
        angle_deg=10 + 70 * np.sin(np.pi * t / 2.5) ** 2,
        cycles=cycles,
    )
    raw = {m: np.random.default_rng(0).standard_normal(n) for m in ("BIClong", "TRIlong")}
    return raw, trial


def test_qc_figure_draws_every_cycle_boundary_even_where_adjacent_cycles_meet() -> None:
    from emgsim.emg.preprocess import FilterSpec

    fs = 2000.0
    # EMG segmentation: each cycle ends one sample before the next begins (one shared boundary each)
    starts = [2.0, 4.5, 7.0, 9.5]
    bounds = [(a, b - 1 / fs) for a, b in zip(starts, [*starts[1:], 12.0], strict=True)]
    raw, trial = _qc_trial(bounds, [True, True, False, True], fs=fs)
    spec = FilterSpec(20.0, 450.0, 4, 5.0, 4, "per_pass")
    fig = fg.qc_preprocessing(raw_emg_mv=raw, trial=trial, spec=spec, muscles=MUSCLES, title="QC")
    bottom = [ax for ax in fig.axes if ax.get_xlabel() == "time (s)"]
    assert len(bottom) == 2  # one per recorded muscle
    for ax in bottom:
        onsets = [ln for ln in ax.lines if ln.get_gid() == fg.QC_CYCLE_GIDS["onset"]]
        offsets = [ln for ln in ax.lines if ln.get_gid() == fg.QC_CYCLE_GIDS["offset"]]
        spans = [p for p in ax.patches if p.get_gid() == fg.QC_CYCLE_GIDS["span"]]
        assert len(onsets) == len(offsets) == len(spans) == len(bounds)
        np.testing.assert_allclose([ln.get_xdata()[0] for ln in onsets], trial.cycles["start_s"])
        np.testing.assert_allclose([ln.get_xdata()[0] for ln in offsets], trial.cycles["end_s"])
        # distinct: colour and style differ, and they cover different heights, so a shared boundary shows both
        assert onsets[0].get_linestyle() != offsets[0].get_linestyle()
        assert onsets[0].get_color() != offsets[0].get_color()
        assert max(onsets[0].get_ydata()) < max(offsets[0].get_ydata())
        assert min(onsets[0].get_ydata()) < min(offsets[0].get_ydata())
        # adjacent spans alternate in shade; the implausible cycle is marked
        colours = [mcolors.to_hex(p.get_facecolor()) for p in spans]
        assert all(a != b for a, b in zip(colours, colours[1:], strict=False))
        assert colours[2] == mcolors.to_hex(fg.QC_IMPLAUSIBLE_COLOUR)
    legend = [t.get_text() for t in fig.legends[0].get_texts()]
    assert legend == ["cycle (shades alternate)", "onset", "offset", "implausible cycle (1)"]
    import matplotlib.pyplot as plt

    plt.close(fig)
