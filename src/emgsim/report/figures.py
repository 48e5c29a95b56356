"""Figures of the pipeline: preprocessing QC and the paper's figures 1-13 (§3) with cohort-spread variants.

Every figure is a function from data to a :class:`matplotlib.figure.Figure` (no file I/O inside); the
workflow saves it with :func:`save_figure`. All figures use the non-interactive Agg backend and are saved
with fixed metadata, so the same data give byte-identical PNG and PDF files.
"""

from __future__ import annotations

import textwrap
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.layout_engine import PlaceHolderLayoutEngine  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import FancyArrowPatch, Patch  # noqa: E402

from emgsim import MUSCLES  # noqa: E402
from emgsim.datafiles import atomic_path  # noqa: E402
from emgsim.emg.preprocess import FilterSpec, TrialEnvelopes, band_pass, remove_offset  # noqa: E402
from emgsim.errors import EmgsimError  # noqa: E402
from emgsim.report import pdf_fonts  # noqa: E402
from emgsim.report.rulegraph import parse_rulegraph, rulegraph_layers  # noqa: E402

matplotlib.rcParams.update(
    {
        "svg.hashsalt": "emgsim",
        "pdf.fonttype": 42,
        "figure.dpi": 100,
        "font.size": 9,
        "axes.spines.top": False,
        "axes.spines.right": False,
    }
)

#: Colours of the four model muscles, used in every figure.
MUSCLE_COLOURS = {"BIClong": "#1f77b4", "TRIlong": "#d62728", "BRA": "#2ca02c", "BRD": "#9467bd"}


def save_figure(fig: plt.Figure, path: Path | str, *, close: bool = True) -> None:
    """Save ``fig`` with metadata stripped of dates and versions (deterministic files), then close it.

    Pass ``close=False`` to save the same figure in several formats before closing it.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    suffix = path.suffix.lower()
    metadata = {
        "png": {"Software": None},
        "pdf": {"Creator": None, "Producer": None, "CreationDate": None},
        "svg": {"Date": None, "Creator": None},
    }.get(suffix.lstrip("."), {})
    # A figure laid out once (``tight_layout``) keeps a placeholder layout engine, for which savefig draws
    # the whole figure once more before the real draw; without it: one draw, the same bytes (test_figures).
    # (None would mean an rc-configured engine, which would lay the figure out anew: not here.)
    if isinstance(fig.get_layout_engine(), PlaceHolderLayoutEngine):
        with matplotlib.rc_context({"figure.autolayout": False, "figure.constrained_layout.use": False}):
            fig.set_layout_engine(None)
    if suffix in (".pdf", ".ps", ".eps"):
        pdf_fonts.install()  # the same font subsets, from a pre-subset (emgsim.report.pdf_fonts)
    # atomically (a failure leaves no partial figure); the format is named, the temporary file's is .tmp
    with atomic_path(path) as tmp:
        fig.savefig(tmp, format=suffix.lstrip("."), metadata=metadata, dpi=150 if suffix == ".png" else None)
    if close:
        plt.close(fig)


#: Artist ids (``Artist.get_gid``) of the cycle marks of :func:`qc_preprocessing`: one of each per cycle and
#: axes of the bottom row.
QC_CYCLE_GIDS = {"span": "cycle_span", "onset": "cycle_onset", "offset": "cycle_offset"}
#: Shades of the cycle spans, alternating so that adjacent cycles stay apart; implausible cycles in red.
QC_SPAN_COLOURS = ("0.88", "0.95")
QC_IMPLAUSIBLE_COLOUR = "#f4c7c3"
QC_ONSET_STYLE = {"color": "#2ca02c", "ls": "-", "lw": 1.0, "ymin": 0.0, "ymax": 0.55}
QC_OFFSET_STYLE = {"color": "0.2", "ls": "--", "lw": 1.0, "ymin": 0.45, "ymax": 1.0}


def _mark_cycles(ax: Axes, cycles: pd.DataFrame) -> None:
    """Every cycle of ``cycles`` on ``ax``: a shaded span (alternating shades, implausible ones red) and its
    onset (solid, lower part of the axes) and offset (dashed, upper part) lines. Adjacent cycles share a
    boundary sample, so the two lines coincide there but stay visible: they cover different heights."""
    plausible = cycles["plausible"] if "plausible" in cycles.columns else pd.Series(True, index=cycles.index)
    for k, (c, ok) in enumerate(zip(cycles.itertuples(index=False), plausible, strict=True)):
        colour = QC_SPAN_COLOURS[k % 2] if bool(ok) else QC_IMPLAUSIBLE_COLOUR
        ax.axvspan(c.start_s, c.end_s, color=colour, zorder=0, gid=QC_CYCLE_GIDS["span"])
        ax.axvline(c.start_s, zorder=1, gid=QC_CYCLE_GIDS["onset"], **QC_ONSET_STYLE)
        ax.axvline(c.end_s, zorder=1, gid=QC_CYCLE_GIDS["offset"], **QC_OFFSET_STYLE)


def qc_preprocessing(
    *,
    raw_emg_mv: dict[str, np.ndarray],
    trial: TrialEnvelopes,
    spec: FilterSpec,
    muscles: Sequence[str],
    title: str,
) -> plt.Figure:
    """QC figure of one trial: raw, band-passed, envelope and normalised EMG per muscle, with cycle bounds.

    One column per recorded muscle; rows: raw EMG (mV), band-passed EMG (mV), linear envelope (mV), normalised
    activation with every detected cycle (:func:`_mark_cycles`: a shaded span per cycle, alternating shades,
    implausible cycles red; onsets solid green, offsets dashed dark, so that a boundary two adjacent cycles
    share shows both) and (if recorded) the elbow angle on a twin axis.
    """
    recorded = [m for m in muscles if m in raw_emg_mv]
    fs = trial.sampling_rate_hz
    fig, axes = plt.subplots(4, len(recorded), figsize=(3.2 * len(recorded), 8), sharex=True, squeeze=False)
    for j, m in enumerate(recorded):
        raw = raw_emg_mv[m]
        t = np.arange(len(raw)) / fs
        colour = MUSCLE_COLOURS.get(m, "k")
        axes[0, j].plot(t, raw, lw=0.3, color=colour)
        axes[0, j].set_title(m)
        axes[1, j].plot(
            t, band_pass(remove_offset(raw), sampling_rate_hz=fs, spec=spec), lw=0.3, color=colour
        )
        axes[2, j].plot(t, trial.envelopes_mv[m], lw=0.8, color=colour)
        axes[3, j].plot(t, trial.normalised[m], lw=0.8, color=colour)
        _mark_cycles(axes[3, j], trial.cycles)
        if trial.angle_deg is not None:
            twin = axes[3, j].twinx()
            twin.plot(t, trial.angle_deg, lw=0.6, color="0.4")
            twin.set_ylabel("elbow angle (deg)" if j == len(recorded) - 1 else "")
        axes[3, j].set_xlabel("time (s)")
    axes[0, 0].set_ylabel("raw EMG (mV)")
    axes[1, 0].set_ylabel(f"band-pass {spec.bandpass_low_hz:g}-{spec.bandpass_high_hz:g} Hz (mV)")
    axes[2, 0].set_ylabel(f"envelope {spec.envelope_cutoff_hz:g} Hz (mV)")
    axes[3, 0].set_ylabel("normalised (-), cycles shaded")
    handles = [
        Patch(color=QC_SPAN_COLOURS[0], label="cycle (shades alternate)"),
        Line2D([], [], color=QC_ONSET_STYLE["color"], ls=QC_ONSET_STYLE["ls"], label="onset"),
        Line2D([], [], color=QC_OFFSET_STYLE["color"], ls=QC_OFFSET_STYLE["ls"], label="offset"),
    ]
    n_bad = int((~trial.cycles["plausible"].astype(bool)).sum()) if "plausible" in trial.cycles else 0
    if n_bad:
        handles.append(Patch(color=QC_IMPLAUSIBLE_COLOUR, label=f"implausible cycle ({n_bad})"))
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=7, frameon=False)
    fig.suptitle(title)
    fig.tight_layout(rect=(0.0, 0.03, 1.0, 1.0))
    return fig


# --------------------------------------------------------------------------------------------------------
# The paper's figures 1-13 (§3) and their cohort-spread variants
# --------------------------------------------------------------------------------------------------------
#
# Every figure below is a pure function from data to a ``matplotlib.figure.Figure`` (built without pyplot, so
# nothing is registered globally and nothing is written); the workflow saves it with :func:`save_figure`.
# One style helper (:func:`scenario_style`, :func:`style_cycle_axes`) gives every figure the same colours,
# labels and axis titles.

#: Axis labels with units, shared by every figure.
ANGLE_LABEL = "elbow flexion angle (deg)"
MOMENT_LABEL = "net elbow moment (N·m)"
CYCLE_LABEL = "movement cycle (%)"
EXCITATION_LABEL = "excitation (-)"
MQI_LABEL = "MQI (0-100)"

#: Colour ramp (matplotlib colormap) per impairment family; Fig. 13 caption of the paper: weakness orange,
#: co-activation green, spasticity red, tremor blue. A family not listed here (config/scenarios.yaml may add
#: families) gets :data:`FALLBACK_COLOURMAP`.
FAMILY_COLOURMAPS: dict[str, str] = {
    "weakness": "Oranges",
    "coactivation": "Greens",
    "spasticity": "Reds",
    "tremor": "Blues",
}
FALLBACK_COLOURMAP = "Purples"
#: Colour of the healthy baseline in every line figure.
HEALTHY_COLOUR = "#000000"
#: Position on the colormap of the mildest and the most severe level (0 = white, 1 = darkest); the family's
#: representative colour (Fig. 13 bars, legends) is taken at :data:`FAMILY_COLOUR_POSITION`.
RAMP_RANGE = (0.45, 0.95)
FAMILY_COLOUR_POSITION = 0.75
#: Human-readable family names (paper §2.4 headings).
FAMILY_TITLES: dict[str, str] = {
    "weakness": "muscle weakness",
    "coactivation": "antagonist co-activation",
    "spasticity": "spasticity-like activation",
    "tremor": "tremor",
}
#: Anatomical names of the model muscles (paper §2.3; OpenSim Arm26 names).
MUSCLE_NAMES: dict[str, str] = {
    "BIClong": "biceps brachii (long head)",
    "TRIlong": "triceps brachii (long head)",
    "BRA": "brachialis",
    "BRD": "brachioradialis",
}

#: The paper's figure captions (shared/paper/cicenas2026_medicina.txt, list of figures).
PAPER_CAPTIONS: dict[int, str] = {
    1: "Workflow of the proposed EMG-driven virtual clinical simulation framework for neuromuscular "
    "impairment analysis.",
    2: "Muscle activation profiles of the elbow flexor and extensor muscles under simulated muscle weakness "
    "conditions.",
    3: "Time-normalized elbow flexion–extension kinematics illustrating the effect of simulated muscle "
    "weakness on achievable joint range of motion (ROM).",
    4: "Net elbow flexion moment during EMG-driven forward dynamics under virtual muscle weakness scenarios.",
    5: "Simulated antagonist co-activation effects on EMG-driven elbow muscle activation patterns.",
    6: "Time-normalized elbow flexion–extension kinematics under virtual antagonist muscle co-activation.",
    7: "Net elbow flexion moment profiles under increasing antagonist co-activation.",
    8: "Time-normalized elbow flexion angle across the motion cycle under increasing levels of "
    "spasticity-like activation.",
    9: "Net elbow flexion moment profiles under increasing levels of spasticity-like activation.",
    10: "Tremor-related EMG activation patterns across increasing tremor levels.",
    11: "Time-normalized elbow flexion–extension kinematics under increasing tremor levels.",
    12: "Net elbow flexion moment profiles under increasing tremor levels.",
    13: "MQI across all clinical scenarios. Colors indicate different impairment mechanisms: muscle weakness "
    "(orange), antagonist co-activation (green), spasticity (red), and tremor (blue).",
}
#: What each paper figure shows: (kind, family). Paper §3: Figs. 2-4 weakness, 5-7 co-activation, 8-9
#: spasticity (no activation figure), 10-12 tremor, 13 MQI, 1 the workflow.
PAPER_FIGURES: dict[int, tuple[str, str | None]] = {
    1: ("workflow", None),
    2: ("activation", "weakness"),
    3: ("kinematics", "weakness"),
    4: ("moment", "weakness"),
    5: ("activation", "coactivation"),
    6: ("kinematics", "coactivation"),
    7: ("moment", "coactivation"),
    8: ("kinematics", "spasticity"),
    9: ("moment", "spasticity"),
    10: ("activation", "tremor"),
    11: ("kinematics", "tremor"),
    12: ("moment", "tremor"),
    13: ("mqi", None),
}

#: Workflow stages of the paper's Fig. 1 (§2.1: four stages) and the rules that belong to them. A rule
#: belongs to the first stage one of whose names equals the rule name or is a prefix of it followed by "_";
#: other rules (e.g. ``all``) are drawn in the "targets" colour.
WORKFLOW_STAGES: tuple[tuple[str, str, tuple[str, ...]], ...] = (
    ("(i) data and EMG preprocessing", "#9ecae1", ("synth", "preprocess", "select_cycle", "screening")),
    ("(ii) EMG-driven model", "#c7e9c0", ("model", "calibrate")),
    ("(iii) impairment scenarios and simulation", "#fdd0a2", ("scenarios", "simulate")),
    ("(iv) outcome assessment", "#fcbba1", ("outcomes", "mqi", "paper", "tables", "figures", "figure")),
    ("reporting and provenance", "#dadaeb", ("provenance", "report", "notebooks", "rulegraph")),
)
TARGET_STAGE = ("targets", "#f0f0f0")


class FigureInputError(EmgsimError):
    """The data handed to a figure function do not fit its contract (missing column, bad time axis, ...)."""


# ---- shared style ---------------------------------------------------------------------------------------


def family_colour(family: str) -> str:
    """The representative colour of an impairment family (hex), e.g. orange for ``weakness`` (Fig. 13).

    Args:
        family: family name (``config/scenarios.yaml`` key).

    Returns:
        ``#rrggbb``; families without a configured colormap get :data:`FALLBACK_COLOURMAP`.
    """
    cmap = matplotlib.colormaps[FAMILY_COLOURMAPS.get(family, FALLBACK_COLOURMAP)]
    return matplotlib.colors.to_hex(cmap(FAMILY_COLOUR_POSITION))


def scenario_style(
    scenario_name: str,
    family: str,
    level_index: int,
    *,
    n_levels: int = 3,
    label: str | None = None,
) -> dict[str, object]:
    """Line style of one scenario, the same in every figure: healthy black, levels a family-colour ramp.

    Args:
        scenario_name: scenario name (used as the label when ``label`` is None).
        family: impairment family; picks the colour ramp (:data:`FAMILY_COLOURMAPS`).
        level_index: 0 for the healthy baseline, 1..``n_levels`` for the levels from mild to severe.
        n_levels: number of levels of the family (sets the spacing of the ramp).
        label: legend label (e.g. the scenario's ``level_label`` from ``config/scenarios.yaml``).

    Returns:
        Keyword arguments for ``Axes.plot``: ``color`` (hex), ``label``, ``linestyle``, ``linewidth``,
        ``zorder``. Darker means more severe.

    Raises:
        FigureInputError: ``level_index`` outside 0..``n_levels`` or ``n_levels`` < 1.
    """
    if n_levels < 1:
        raise FigureInputError(f"scenario_style: n_levels must be >= 1, got {n_levels}")
    if not 0 <= level_index <= n_levels:
        raise FigureInputError(
            f"scenario_style: level_index of {scenario_name!r} must be in 0..{n_levels}, got {level_index}"
        )
    text = scenario_name if label is None else label
    if level_index == 0:
        # Drawn below the levels and wider, so a level that coincides with it stays visible on top.
        return {"color": HEALTHY_COLOUR, "label": text, "linestyle": "-", "linewidth": 2.2, "zorder": 2}
    lo, hi = RAMP_RANGE
    position = 0.5 * (lo + hi) if n_levels == 1 else lo + (hi - lo) * (level_index - 1) / (n_levels - 1)
    cmap = matplotlib.colormaps[FAMILY_COLOURMAPS.get(family, FALLBACK_COLOURMAP)]
    return {
        "color": matplotlib.colors.to_hex(cmap(position)),
        "label": text,
        "linestyle": "-",
        "linewidth": 1.3,
        "zorder": 3,
    }


def style_cycle_axes(ax: Axes, *, ylabel: str, xlabel: str = CYCLE_LABEL, title: str | None = None) -> None:
    """Give an axes over the movement cycle the common look: labels with units, 0-100 % range, light grid."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_xlim(0.0, 100.0)
    ax.grid(True, color="0.9", linewidth=0.6)
    if title is not None:
        ax.set_title(title)


def _new_figure(width_in: float, height_in: float) -> Figure:
    """A figure outside pyplot's registry (pure: nothing global), constrained layout."""
    return Figure(figsize=(width_in, height_in), layout="constrained")


def _set_title(fig: Figure, title: str | None) -> None:
    """Suptitle wrapped to the figure width (about 13 characters per inch at 9 pt)."""
    if title:
        width = max(40, int(13 * fig.get_figwidth()))
        fig.suptitle("\n".join(textwrap.wrap(title, width=width)), fontsize=9)


def scenario_order(
    names: Iterable[str], *, baseline: str = "healthy", order: Sequence[str] | None = None
) -> tuple[str, ...]:
    """Scenario names in figure order: the baseline first, then the levels in the given order.

    Args:
        names: scenario names present in the data (their order is the level order unless ``order`` is given).
        baseline: name of the healthy baseline.
        order: explicit order of all names (must list exactly the names present).

    Returns:
        Tuple of names.

    Raises:
        FigureInputError: ``order`` does not list exactly the names present.
    """
    present = list(dict.fromkeys(names))
    if order is not None:
        if sorted(order) != sorted(present) or len(set(order)) != len(order):
            raise FigureInputError(f"order {list(order)} must list each of the scenarios {present} once")
        present = list(order)
    return tuple([n for n in present if n == baseline] + [n for n in present if n != baseline])


def _styles(
    names: Sequence[str], *, family: str, baseline: str, labels: Mapping[str, str] | None
) -> dict[str, dict[str, object]]:
    """Styles of the scenarios of one figure (``names`` in figure order)."""
    levels = [n for n in names if n != baseline]
    out: dict[str, dict[str, object]] = {}
    for name in names:
        index = 0 if name == baseline else levels.index(name) + 1
        out[name] = scenario_style(
            name,
            family,
            index,
            n_levels=max(len(levels), 1),
            label=None if labels is None else labels.get(name),
        )
    return out


def _check_family(family: str) -> None:
    if not isinstance(family, str) or not family:
        raise FigureInputError(f"family must be a non-empty string, got {family!r}")


# ---- input checks ---------------------------------------------------------------------------------------


def _check_table(table: object, *, name: str, columns: Sequence[str]) -> pd.DataFrame:
    """``table`` is a DataFrame with ``columns``, at least two rows and finite values in them."""
    if not isinstance(table, pd.DataFrame):
        raise FigureInputError(f"{name}: expected a pandas DataFrame, got {type(table).__name__}")
    missing = [c for c in columns if c not in table.columns]
    if missing:
        raise FigureInputError(f"{name}: missing column(s) {missing}; expected {list(columns)}")
    if len(table) < 2:
        raise FigureInputError(f"{name}: expected at least 2 rows (one movement cycle), got {len(table)}")
    for c in columns:
        values = pd.to_numeric(table[c], errors="coerce").to_numpy(dtype=float)
        bad = np.flatnonzero(~np.isfinite(values))
        if bad.size:
            raise FigureInputError(
                f"{name}: column {c!r} has {bad.size} non-finite or non-numeric value(s), "
                f"first at row {bad[0]}"
            )
    return table


def cycle_phase_pct(table: pd.DataFrame, *, name: str = "simulation") -> np.ndarray:
    """Time-normalise one movement cycle: ``phase = 100 * time_s / time_s[-1]`` (%).

    Args:
        table: a table with ``time_s`` (s) starting at 0 and strictly increasing (one cycle, docs/DESIGN.md).
        name: what the table is, for error messages (e.g. ``"P01/weakness_20"``).

    Returns:
        Phase of every row in % of the cycle, 0 at the first row and 100 at the last.

    Raises:
        FigureInputError: no ``time_s``, not starting at 0 s, or not strictly increasing.
    """
    _check_table(table, name=name, columns=["time_s"])
    t = table["time_s"].to_numpy(dtype=float)
    if abs(t[0]) > 1e-9:
        raise FigureInputError(
            f"{name}: column 'time_s' must start at 0 s (one cycle from onset), got {t[0]}"
        )
    steps = np.diff(t)
    if np.any(steps <= 0.0):
        raise FigureInputError(
            f"{name}: column 'time_s' must be strictly increasing; first violation at row "
            f"{int(np.flatnonzero(steps <= 0.0)[0]) + 1}"
        )
    return 100.0 * t / t[-1]


def _excitation_phase(table: pd.DataFrame, *, name: str) -> np.ndarray:
    """The ``phase_pct`` column of an excitation table, checked: from 0, strictly increasing, at most 100 %.

    The last sample may lie below 100 %: the simulation grid (``preprocess.resample_dt_s``) need not hit the
    cycle's end exactly (``emgsim.emg.preprocess.resample_cycle``).
    """
    _check_table(table, name=name, columns=["time_s", "phase_pct"])
    phase = table["phase_pct"].to_numpy(dtype=float)
    if abs(phase[0]) > 1e-9 or phase[-1] > 100.0 + 1e-9 or np.any(np.diff(phase) <= 0.0):
        raise FigureInputError(
            f"{name}: column 'phase_pct' must rise strictly from 0 % to at most 100 %, "
            f"got {phase[0]:g}..{phase[-1]:g}"
        )
    return phase


def _non_empty(mapping: object, *, name: str) -> Mapping[str, pd.DataFrame]:
    if not isinstance(mapping, Mapping) or not mapping:
        raise FigureInputError(f"{name}: expected a non-empty mapping scenario name -> table")
    return mapping


def _outcome_rows(
    outcomes: pd.DataFrame, names: Sequence[str], *, columns: Sequence[str]
) -> dict[str, pd.Series]:
    """One row of the (wide, one-participant) outcomes table per plotted scenario."""
    if not isinstance(outcomes, pd.DataFrame):
        raise FigureInputError(f"outcomes: expected a pandas DataFrame, got {type(outcomes).__name__}")
    missing = [c for c in ("scenario", *columns) if c not in outcomes.columns]
    if missing:
        raise FigureInputError(
            f"outcomes: missing column(s) {missing}; expected the wide outcomes table of one participant"
        )
    if "participant_id" in outcomes.columns and outcomes["participant_id"].nunique() > 1:
        raise FigureInputError(
            f"outcomes: expected one participant, got {sorted(outcomes['participant_id'].unique())}"
        )
    rows: dict[str, pd.Series] = {}
    for name in names:
        sel = outcomes[outcomes["scenario"] == name]
        if sel.empty:
            raise FigureInputError(f"outcomes: no row for scenario {name!r}")
        # The healthy baseline appears once per family in the outcomes; its values are the same in each.
        first = sel.iloc[0]
        for c in columns:
            if not np.allclose(sel[c].to_numpy(dtype=float), float(first[c]), equal_nan=True):
                raise FigureInputError(
                    f"outcomes: scenario {name!r} has different values of {c!r} in its rows"
                )
        rows[name] = first
    return rows


# ---- Figs. 2, 5, 10: excitations ------------------------------------------------------------------------


def activation_figure(
    excitations: Mapping[str, pd.DataFrame],
    *,
    family: str,
    muscles: Sequence[str] = MUSCLES,
    labels: Mapping[str, str] | None = None,
    order: Sequence[str] | None = None,
    baseline: str = "healthy",
    windows_pct: Sequence[Sequence[float]] | None = None,
    title: str | None = None,
) -> Figure:
    """Excitation of each muscle over the movement cycle, one line per scenario (paper Figs. 2, 5, 10).

    Args:
        excitations: scenario name -> excitation table (``time_s``, ``phase_pct`` (0-100 %), one column per
            muscle, excitation in [0, 1]) of ONE participant.
        family: impairment family (colour ramp).
        muscles: muscles to draw, one axes each (2 per row).
        labels: scenario name -> legend label (e.g. ``level_label``); default the scenario names.
        order: scenario order (default: baseline first, then the mapping's order).
        baseline: name of the healthy baseline.
        windows_pct: cycle windows (%) to shade, e.g. the tremor episodes.
        title: figure title (suptitle).

    Returns:
        The figure: ``len(muscles)`` axes, each with one line per scenario (x = ``phase_pct``, y = the
        muscle's excitation, exactly the input values); the legend is on the first axes. A muscle that is
        exactly zero in every scenario (an absent muscle, docs/DESIGN.md) says so in its title.

    Raises:
        FigureInputError: a table lacks a column, has non-finite values or a bad ``phase_pct``.
    """
    _check_family(family)
    excitations = _non_empty(excitations, name="excitations")
    if not muscles:
        raise FigureInputError("activation_figure: muscles must not be empty")
    names = scenario_order(excitations, baseline=baseline, order=order)
    styles = _styles(names, family=family, baseline=baseline, labels=labels)
    phases = {}
    for n in names:
        phases[n] = _excitation_phase(excitations[n], name=f"excitations[{n!r}]")
        _check_table(excitations[n], name=f"excitations[{n!r}]", columns=list(muscles))
    top = max(float(excitations[n][m].max()) for n in names for m in muscles)
    ylim = (0.0, 1.05 * top if top > 0.0 else 1.0)  # one scale for all muscles, so amplitudes compare
    ncols = 1 if len(muscles) == 1 else 2
    nrows = -(-len(muscles) // ncols)
    fig = _new_figure(3.6 * ncols, 2.6 * nrows + 0.6)
    for k, m in enumerate(muscles):
        ax = fig.add_subplot(nrows, ncols, k + 1)
        for n in names:
            ax.plot(phases[n], excitations[n][m].to_numpy(dtype=float), **styles[n])
        all_zero = all(not np.any(excitations[n][m].to_numpy(dtype=float)) for n in names)
        muscle_title = f"{m}: {MUSCLE_NAMES.get(m, m)}" + (" (all zero: absent)" if all_zero else "")
        style_cycle_axes(ax, ylabel=EXCITATION_LABEL, title=muscle_title)
        ax.set_ylim(*ylim)
        _shade_windows(ax, windows_pct)
        if k == 0:
            ax.legend(title=FAMILY_TITLES.get(family, family), fontsize=7, title_fontsize=7)
    _set_title(
        fig, title if title is not None else f"{FAMILY_TITLES.get(family, family)}: muscle excitations"
    )
    return fig


def _shade_windows(ax: Axes, windows_pct: Sequence[Sequence[float]] | None) -> None:
    """Shade cycle windows (e.g. tremor episodes, %) as light spans behind the lines."""
    if windows_pct is None:
        return
    for w in windows_pct:
        if len(w) != 2 or not 0.0 <= float(w[0]) < float(w[1]) <= 100.0:
            raise FigureInputError(
                f"windows_pct: expected [start, end] with 0 <= start < end <= 100, got {w}"
            )
        ax.axvspan(float(w[0]), float(w[1]), color="0.93", zorder=0, linewidth=0, gid="window")


# ---- Figs. 3, 6, 8, 11 and 4, 7, 9, 12: kinematics and net moment ---------------------------------------


def _cycle_figure(
    simulations: Mapping[str, pd.DataFrame],
    *,
    family: str,
    column: str,
    ylabel: str,
    what: str,
    labels: Mapping[str, str] | None,
    order: Sequence[str] | None,
    baseline: str,
    windows_pct: Sequence[Sequence[float]] | None,
    title: str | None,
    width_in: float,
) -> tuple[Figure, Axes, tuple[str, ...], dict[str, np.ndarray], dict[str, dict[str, object]]]:
    """One axes with ``column`` over the time-normalised cycle, one line per scenario."""
    _check_family(family)
    simulations = _non_empty(simulations, name="simulations")
    names = scenario_order(simulations, baseline=baseline, order=order)
    styles = _styles(names, family=family, baseline=baseline, labels=labels)
    phases = {}
    for n in names:
        phases[n] = cycle_phase_pct(simulations[n], name=f"simulations[{n!r}]")
        _check_table(simulations[n], name=f"simulations[{n!r}]", columns=[column])
    fig = _new_figure(width_in, 3.8)
    ax = fig.add_subplot(1, 1, 1)
    for n in names:
        ax.plot(phases[n], simulations[n][column].to_numpy(dtype=float), **styles[n])
    style_cycle_axes(ax, ylabel=ylabel)
    _shade_windows(ax, windows_pct)
    ax.legend(title=FAMILY_TITLES.get(family, family), fontsize=7, title_fontsize=7)
    _set_title(fig, title if title is not None else f"{FAMILY_TITLES.get(family, family)}: {what}")
    return fig, ax, names, phases, styles


def _annotate_peaks(
    ax: Axes,
    *,
    simulations: Mapping[str, pd.DataFrame],
    outcomes: pd.DataFrame,
    names: Sequence[str],
    styles: Mapping[str, Mapping[str, object]],
    peak_column: str,
    time_column: str,
    unit: str,
    extra: tuple[str, str] | None = None,
) -> None:
    """Mark each scenario's peak (from the outcomes table) and list the values in a text box."""
    columns = [peak_column, time_column] + ([extra[0]] if extra else [])
    rows = _outcome_rows(outcomes, names, columns=columns)
    lines = []
    for n in names:
        duration_s = float(simulations[n]["time_s"].iloc[-1])
        t_peak = float(rows[n][time_column])
        peak = float(rows[n][peak_column])
        ax.scatter(
            [100.0 * t_peak / duration_s], [peak], s=18, marker="o", color=styles[n]["color"], zorder=4
        )
        text = f"{styles[n]['label']}: peak {peak:.1f} {unit} at {t_peak:.2f} s"
        if extra:
            text += f", {extra[1]} {float(rows[n][extra[0]]):.1f} {unit}"
        lines.append(text)
    ax.text(
        1.03,
        0.0,
        "\n".join(lines),
        transform=ax.transAxes,
        ha="left",
        va="bottom",
        fontsize=6,
        bbox={"boxstyle": "round", "facecolor": "white", "edgecolor": "0.8", "alpha": 0.9},
        gid="outcomes",
    )


def kinematics_figure(
    simulations: Mapping[str, pd.DataFrame],
    *,
    family: str,
    outcomes: pd.DataFrame | None = None,
    labels: Mapping[str, str] | None = None,
    order: Sequence[str] | None = None,
    baseline: str = "healthy",
    windows_pct: Sequence[Sequence[float]] | None = None,
    title: str | None = None,
) -> Figure:
    """Time-normalised elbow flexion angle, one line per scenario (paper Figs. 3, 6, 8, 11).

    Args:
        simulations: scenario name -> simulation table of ONE participant (``time_s`` from 0 over one cycle,
            ``angle_deg``; docs/DESIGN.md).
        family: impairment family (colour ramp).
        outcomes: optional wide outcomes table of the same participant (``scenario``, ``rom_deg``,
            ``peak_flexion_deg``, ``time_to_peak_flexion_s``; ``emgsim.study.outcomes.outcomes_wide``); each
            scenario's peak is then marked and peak, time and ROM are listed.
        labels, order, baseline, windows_pct, title: as in :func:`activation_figure`.

    Returns:
        One axes; one line per scenario with x = ``100 * time_s / time_s[-1]`` (%), y = ``angle_deg`` (deg).

    Raises:
        FigureInputError: missing columns, non-finite values, a bad time axis, or no outcome row for a
            plotted scenario.
    """
    fig, ax, names, _, styles = _cycle_figure(
        simulations,
        family=family,
        column="angle_deg",
        ylabel=ANGLE_LABEL,
        what="time-normalised elbow kinematics",
        labels=labels,
        order=order,
        baseline=baseline,
        windows_pct=windows_pct,
        title=title,
        width_in=5.2 if outcomes is None else 8.0,
    )
    if outcomes is not None:
        _annotate_peaks(
            ax,
            simulations=simulations,
            outcomes=outcomes,
            names=names,
            styles=styles,
            peak_column="peak_flexion_deg",
            time_column="time_to_peak_flexion_s",
            unit="deg",
            extra=("rom_deg", "ROM"),
        )
    return fig


def moment_figure(
    simulations: Mapping[str, pd.DataFrame],
    *,
    family: str,
    outcomes: pd.DataFrame | None = None,
    labels: Mapping[str, str] | None = None,
    order: Sequence[str] | None = None,
    baseline: str = "healthy",
    windows_pct: Sequence[Sequence[float]] | None = None,
    title: str | None = None,
) -> Figure:
    """Net elbow moment over the time-normalised cycle, one line per scenario (paper Figs. 4, 7, 9, 12).

    Args:
        simulations: scenario name -> simulation table of ONE participant (``time_s`` from 0,
            ``net_moment_nm``; flexion positive).
        family: impairment family (colour ramp).
        outcomes: optional wide outcomes table (``scenario``, ``peak_moment_nm``, ``time_to_peak_moment_s``);
            each scenario's peak net flexion moment is then marked and listed.
        labels, order, baseline, windows_pct, title: as in :func:`activation_figure`.

    Returns:
        One axes; one line per scenario with x = ``100 * time_s / time_s[-1]`` (%), y = ``net_moment_nm``.

    Raises:
        FigureInputError: as :func:`kinematics_figure`.
    """
    fig, ax, names, _, styles = _cycle_figure(
        simulations,
        family=family,
        column="net_moment_nm",
        ylabel=MOMENT_LABEL,
        what="net elbow moment",
        labels=labels,
        order=order,
        baseline=baseline,
        windows_pct=windows_pct,
        title=title,
        width_in=5.2 if outcomes is None else 8.0,
    )
    if outcomes is not None:
        _annotate_peaks(
            ax,
            simulations=simulations,
            outcomes=outcomes,
            names=names,
            styles=styles,
            peak_column="peak_moment_nm",
            time_column="time_to_peak_moment_s",
            unit="N·m",
        )
    return fig


# ---- cohort spread --------------------------------------------------------------------------------------


def cohort_mean_sd(
    simulations_by_participant: Mapping[str, Mapping[str, pd.DataFrame]],
    *,
    scenario: str,
    column: str,
    n_points: int = 101,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean and SD across participants of one column on a common 0-100 % cycle grid.

    Each participant's cycle is time-normalised (:func:`cycle_phase_pct`) and linearly interpolated onto
    ``n_points`` equally spaced phases.

    Args:
        simulations_by_participant: participant -> scenario -> simulation table.
        scenario: scenario name (every participant must have it).
        column: column to average, e.g. ``angle_deg``.
        n_points: grid points (>= 2); 101 gives 1 % steps.

    Returns:
        ``(phase_pct, mean, sd)``; ``sd`` is the sample SD (ddof = 1), NaN everywhere with one participant.

    Raises:
        FigureInputError: a participant lacks the scenario or the column, or a bad time axis.
    """
    if n_points < 2:
        raise FigureInputError(f"n_points must be >= 2, got {n_points}")
    grid = np.linspace(0.0, 100.0, n_points)
    curves = []
    for p, sims in simulations_by_participant.items():
        if scenario not in sims:
            raise FigureInputError(f"participant {p!r}: no simulation of scenario {scenario!r}")
        name = f"{p}/{scenario}"
        phase = cycle_phase_pct(sims[scenario], name=name)
        _check_table(sims[scenario], name=name, columns=[column])
        curves.append(np.interp(grid, phase, sims[scenario][column].to_numpy(dtype=float)))
    stack = np.vstack(curves)
    sd = stack.std(axis=0, ddof=1) if len(curves) > 1 else np.full(n_points, np.nan)
    return grid, stack.mean(axis=0), sd


def _cohort_figure(
    simulations_by_participant: Mapping[str, Mapping[str, pd.DataFrame]],
    *,
    family: str,
    column: str,
    ylabel: str,
    what: str,
    n_points: int,
    labels: Mapping[str, str] | None,
    order: Sequence[str] | None,
    baseline: str,
    title: str | None,
) -> Figure:
    _check_family(family)
    if not isinstance(simulations_by_participant, Mapping) or not simulations_by_participant:
        raise FigureInputError("simulations_by_participant: expected a non-empty mapping participant -> runs")
    participants = list(simulations_by_participant)
    first = _non_empty(simulations_by_participant[participants[0]], name=f"simulations[{participants[0]!r}]")
    names = scenario_order(first, baseline=baseline, order=order)
    for p in participants[1:]:
        sims = _non_empty(simulations_by_participant[p], name=f"simulations[{p!r}]")
        if set(sims) != set(names):
            raise FigureInputError(
                f"participant {p!r} has scenarios {sorted(sims)}, expected the same as "
                f"{participants[0]!r}: {sorted(names)}"
            )
    styles = _styles(names, family=family, baseline=baseline, labels=labels)
    fig = _new_figure(5.2, 3.8)
    ax = fig.add_subplot(1, 1, 1)
    for n in names:
        grid, mean, sd = cohort_mean_sd(
            simulations_by_participant, scenario=n, column=column, n_points=n_points
        )
        ax.plot(grid, mean, **styles[n])
        if len(participants) > 1:
            ax.fill_between(grid, mean - sd, mean + sd, color=styles[n]["color"], alpha=0.15, linewidth=0)
    style_cycle_axes(ax, ylabel=ylabel)
    ax.legend(title=FAMILY_TITLES.get(family, family), fontsize=7, title_fontsize=7)
    spread = "mean ± SD" if len(participants) > 1 else "single participant, no SD"
    default = (
        f"{FAMILY_TITLES.get(family, family)}: {what}, {spread} over n = {len(participants)} participants"
    )
    _set_title(fig, title if title is not None else default)
    return fig


def cohort_kinematics_figure(
    simulations_by_participant: Mapping[str, Mapping[str, pd.DataFrame]],
    *,
    family: str,
    n_points: int = 101,
    labels: Mapping[str, str] | None = None,
    order: Sequence[str] | None = None,
    baseline: str = "healthy",
    title: str | None = None,
) -> Figure:
    """Cohort spread of the time-normalised elbow angle: mean line ± SD band per scenario (Figs. 3/6/8/11).

    Args:
        simulations_by_participant: participant -> scenario name -> simulation table; every participant must
            have the same scenarios.
        family: impairment family (colour ramp).
        n_points: points of the common 0-100 % grid.
        labels, order, baseline, title: as in :func:`activation_figure`.

    Returns:
        One axes: per scenario a line (the mean, :func:`cohort_mean_sd`) and, with more than one
        participant, a band mean ± SD.
    """
    return _cohort_figure(
        simulations_by_participant,
        family=family,
        column="angle_deg",
        ylabel=ANGLE_LABEL,
        what="elbow kinematics",
        n_points=n_points,
        labels=labels,
        order=order,
        baseline=baseline,
        title=title,
    )


def cohort_moment_figure(
    simulations_by_participant: Mapping[str, Mapping[str, pd.DataFrame]],
    *,
    family: str,
    n_points: int = 101,
    labels: Mapping[str, str] | None = None,
    order: Sequence[str] | None = None,
    baseline: str = "healthy",
    title: str | None = None,
) -> Figure:
    """Cohort spread of the net elbow moment: mean line ± SD band per scenario (Figs. 4/7/9/12).

    Args and returns as :func:`cohort_kinematics_figure`, for ``net_moment_nm`` (N·m).
    """
    return _cohort_figure(
        simulations_by_participant,
        family=family,
        column="net_moment_nm",
        ylabel=MOMENT_LABEL,
        what="net elbow moment",
        n_points=n_points,
        labels=labels,
        order=order,
        baseline=baseline,
        title=title,
    )


# ---- Fig. 13: MQI ---------------------------------------------------------------------------------------


def label_family_groups(
    ax: Axes,
    *,
    positions: Sequence[float],
    ticks: Sequence[str],
    centres: Sequence[float],
    families: Sequence[str],
) -> None:
    """Scenario tick labels under bars grouped by family, with each family's title above its group."""
    ax.set_xticks(positions, ticks, rotation=60, ha="right", fontsize=7)
    for centre, family in zip(centres, families, strict=True):
        ax.text(
            centre,
            1.02,
            FAMILY_TITLES.get(family, family),
            transform=ax.get_xaxis_transform(),
            ha="center",
            va="bottom",
            fontsize=7,
        )


def mqi_figure(
    mqi: pd.DataFrame,
    *,
    labels: Mapping[str, str] | None = None,
    baseline: str = "healthy",
    title: str | None = None,
) -> Figure:
    """MQI of every scenario as bars grouped by family, coloured by mechanism (paper Fig. 13).

    Args:
        mqi: one row per family x scenario with ``family``, ``scenario``, ``mqi`` (0-100), optionally
            ``paper_mqi`` (the published Table 4 value, drawn as a black diamond; NaN = no published value).
            The healthy baseline appears in each family (its MQI depends on the family, paper Table 4).
            Families and scenarios are drawn in the table's row order.
        labels: scenario name -> tick label (e.g. ``level_label``); default the scenario names.
        baseline: name of the healthy baseline (its bars are hatched).
        title: figure title.

    Returns:
        One axes with one bar per row (height = ``mqi``, colour = :func:`family_colour` of the row's family)
        and a legend of the families (plus "paper (Table 4)" when ``paper_mqi`` is given). A non-finite MQI
        gets no bar but an "n/a" label, so a failed scenario is visible.

    Raises:
        FigureInputError: missing columns, duplicate family x scenario, or a non-numeric value.
    """
    if not isinstance(mqi, pd.DataFrame):
        raise FigureInputError(f"mqi: expected a pandas DataFrame, got {type(mqi).__name__}")
    missing = [c for c in ("family", "scenario", "mqi") if c not in mqi.columns]
    if missing:
        raise FigureInputError(f"mqi: missing column(s) {missing}; expected family, scenario, mqi")
    if mqi.empty:
        raise FigureInputError("mqi: the table has no rows")
    dup = mqi.duplicated(["family", "scenario"])
    if dup.any():
        row = mqi[dup].iloc[0]
        raise FigureInputError(
            f"mqi: family {row['family']!r}, scenario {row['scenario']!r} occurs more than once "
            "(expected one participant)"
        )
    values = {}
    for c in ("mqi", "paper_mqi"):
        if c in mqi.columns:
            v = pd.to_numeric(mqi[c], errors="coerce")
            if (v.isna() & mqi[c].notna()).any():
                raise FigureInputError(f"mqi: column {c!r} has non-numeric values")
            values[c] = v.to_numpy(dtype=float)
    families = list(dict.fromkeys(mqi["family"]))
    fig = _new_figure(max(6.0, 0.42 * len(mqi) + 1.5), 3.8)
    ax = fig.add_subplot(1, 1, 1)
    x_positions, ticks, group_centres = [], [], []
    x = 0.0
    for family in families:
        idx = np.flatnonzero(mqi["family"].to_numpy() == family)
        start = x
        for i in idx:
            scenario = str(mqi["scenario"].iloc[i])
            height = values["mqi"][i]
            is_base = scenario == baseline
            if np.isfinite(height):
                ax.bar(
                    x,
                    height,
                    width=0.8,
                    color=family_colour(family),
                    edgecolor="black" if is_base else family_colour(family),
                    hatch="///" if is_base else None,
                    linewidth=0.6,
                    gid=f"bar:{family}:{scenario}",
                )
            else:
                ax.text(x, 1.0, "n/a", ha="center", va="bottom", fontsize=7, rotation=90)
            x_positions.append(x)
            ticks.append(scenario if labels is None else labels.get(scenario, scenario))
            x += 1.0
        group_centres.append((start + x - 1.0) / 2.0)
        x += 0.8
    if "paper_mqi" in values:
        ax.scatter(
            x_positions,
            values["paper_mqi"],
            marker="D",
            s=16,
            color="black",
            zorder=4,
            label="paper (Table 4)",
        )
    label_family_groups(ax, positions=x_positions, ticks=ticks, centres=group_centres, families=families)
    ax.set_ylabel(MQI_LABEL)
    ax.set_xlabel("scenario")
    top = np.nanmax(np.concatenate([v for v in values.values()] + [np.array([100.0])]))
    ax.set_ylim(0.0, max(100.0, float(top)) * 1.08)
    ax.grid(True, axis="y", color="0.9", linewidth=0.6)
    handles = [
        Patch(facecolor=family_colour(f), edgecolor=family_colour(f), label=FAMILY_TITLES.get(f, f))
        for f in families
    ]
    if "paper_mqi" in values:
        handles.append(
            Line2D([], [], marker="D", linestyle="none", color="black", markersize=4, label="paper (Table 4)")
        )
    ax.legend(handles=handles, fontsize=7, loc="upper right", ncols=2)
    _set_title(fig, title if title is not None else "Movement Quality Index across all scenarios")
    return fig


def rule_stage(rule: str) -> tuple[str, str]:
    """The workflow stage (paper §2.1, Fig. 1) of a rule and its colour, from :data:`WORKFLOW_STAGES`."""
    for stage, colour, names in WORKFLOW_STAGES:
        if any(rule == n or rule.startswith(f"{n}_") for n in names):
            return stage, colour
    return TARGET_STAGE


def figure01_workflow(rulegraph_dot: str, *, title: str | None = None) -> Figure:
    """Paper Fig. 1: the workflow, drawn from Snakemake's rule graph (``snakemake --rulegraph``).

    Rules are laid out in layers left to right (:func:`rulegraph_layers`), each a rounded box labelled with
    the rule name and coloured by its stage (:func:`rule_stage`); each DOT edge is an arrow.

    Args:
        rulegraph_dot: DOT text of the rule graph.
        title: figure title.

    Returns:
        One axes; one text artist per rule (``gid = "node:<label>"``) and one arrow patch per edge
        (``gid = "edge:<source label>-><target label>"``); a legend of the stages present.

    Raises:
        FigureInputError: as :func:`parse_rulegraph` and :func:`rulegraph_layers`.
    """
    graph = parse_rulegraph(rulegraph_dot)
    if not graph.labels:
        raise FigureInputError("rule graph: the graph has no rules")
    layers = rulegraph_layers(graph)
    depth = max(len(layer) for layer in layers)
    xy: dict[str, tuple[float, float]] = {}
    for k, layer in enumerate(layers):
        for i, n in enumerate(layer):
            xy[n] = (float(k), (len(layer) - 1) / 2.0 - i)  # layers centred on y = 0
    fig = _new_figure(max(4.0, 1.9 * len(layers) + 1.0), max(2.5, 0.8 * depth + 1.4))
    ax = fig.add_subplot(1, 1, 1)
    stages: dict[str, str] = {}
    texts = {}
    for n, label in graph.labels.items():
        stage, colour = rule_stage(label.split("\n")[0])
        stages.setdefault(stage, colour)
        texts[n] = ax.text(
            *xy[n],
            label,
            ha="center",
            va="center",
            fontsize=8,
            zorder=3,
            gid=f"node:{label}",
            bbox={"boxstyle": "round,pad=0.4", "facecolor": colour, "edgecolor": "0.3", "linewidth": 0.8},
        )
    for a, b in graph.edges:
        arrow = FancyArrowPatch(
            posA=xy[a],
            posB=xy[b],
            arrowstyle="-|>",
            mutation_scale=10,
            color="0.35",
            linewidth=0.9,
            shrinkA=0,
            shrinkB=0,
            patchA=texts[a].get_bbox_patch(),
            patchB=texts[b].get_bbox_patch(),
            connectionstyle="arc3,rad=0.0",
            zorder=2,
            gid=f"edge:{graph.labels[a]}->{graph.labels[b]}",
        )
        ax.add_patch(arrow)
    ax.set_xlim(-0.7, len(layers) - 0.3)
    ys = [p[1] for p in xy.values()]
    ax.set_ylim(min(ys) - 0.8, max(ys) + 0.8)
    ax.set_axis_off()
    order = [s for s, _, _ in WORKFLOW_STAGES] + [TARGET_STAGE[0]]
    handles = [Patch(facecolor=stages[s], edgecolor="0.3", label=s) for s in sorted(stages, key=order.index)]
    ax.legend(handles=handles, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.02), ncols=2)
    _set_title(fig, title if title is not None else "Workflow (Snakemake rule graph)")
    return fig


# ---- dispatch by paper figure number --------------------------------------------------------------------


def paper_figure(number: int, **data: object) -> Figure:
    """Build the paper's figure ``number`` (1-13) with its family and caption.

    Args:
        number: the paper's figure number (:data:`PAPER_FIGURES`).
        **data: the arguments of the figure function, without ``family``: Fig. 1 ``rulegraph_dot``;
            Figs. 2, 5, 10 ``excitations`` (+ optional ``muscles``, ``labels``, ``windows_pct``, ...);
            Figs. 3, 6, 8, 11 and 4, 7, 9, 12 ``simulations`` (+ optional ``outcomes``, ``labels``, ...);
            Fig. 13 ``mqi`` (+ optional ``labels``).

    Returns:
        The figure; its suptitle is "Figure N. <the paper's caption>", also kept as attributes
        ``paper_number`` and ``paper_caption`` of the returned figure.

    Raises:
        FigureInputError: ``number`` not in 1..13, or ``family``/``title`` passed (they are fixed here).
    """
    if number not in PAPER_FIGURES:
        raise FigureInputError(f"paper_figure: number must be one of 1..13, got {number!r}")
    for fixed in ("family", "title"):
        if fixed in data:
            raise FigureInputError(f"paper_figure: {fixed!r} is fixed by the paper's figure {number}")
    kind, family = PAPER_FIGURES[number]
    caption = PAPER_CAPTIONS[number]
    title = f"Figure {number}. {caption}"
    builders: dict[str, Callable[..., Figure]] = {
        "activation": activation_figure,
        "kinematics": kinematics_figure,
        "moment": moment_figure,
    }
    if kind == "workflow":
        fig = figure01_workflow(title=title, **data)  # type: ignore[arg-type]
    elif kind == "mqi":
        fig = mqi_figure(title=title, **data)  # type: ignore[arg-type]
    else:
        fig = builders[kind](family=family, title=title, **data)
    fig.paper_number = number  # type: ignore[attr-defined]
    fig.paper_caption = caption  # type: ignore[attr-defined]
    return fig
