"""The scaling benchmark's helpers (benchmarks/scaling.py): cohort, parsing, growth, report (made-up runs)."""

from __future__ import annotations

import importlib.util
import math
import sys
from pathlib import Path

import pandas as pd
import pytest

REPO = Path(__file__).resolve().parents[1]
_spec = importlib.util.spec_from_file_location("scaling", REPO / "benchmarks" / "scaling.py")
scaling = importlib.util.module_from_spec(_spec)
sys.modules["scaling"] = scaling  # its dataclass looks its module up there
_spec.loader.exec_module(scaling)


def test_scaling_exponent_recovers_a_power_law():
    n = [5, 20, 100]
    for b in (0.8, 1.0, 1.3):
        assert scaling.scaling_exponent(n, [3.0 * x**b for x in n]) == pytest.approx(b, abs=1e-12)
    with pytest.raises(ValueError, match="two distinct"):
        scaling.scaling_exponent([5, 5], [1.0, 2.0])


def test_cohort_config_cycles_the_committed_participants(synth_config):
    cfg = scaling.cohort_config(synth_config, n_participants=7)
    template = synth_config["participants"]
    ids = [p["id"] for p in cfg["participants"]]
    assert ids == [f"S{i:03d}" for i in range(1, 8)]
    for i, p in enumerate(cfg["participants"]):
        src = template[i % len(template)]
        assert (p["sex"], p["age_years"], p["n_trials"], p["format"]) == (
            src["sex"],
            src["age_years"],
            src["n_trials"],
            "csv",
        )
    assert synth_config["participants"] == template  # the input is not changed
    assert cfg["seed"] == synth_config["seed"]
    with pytest.raises(ValueError, match="1-999"):
        scaling.cohort_config(synth_config, n_participants=0)


def test_job_count_reads_snakemake_job_stats():
    out = (
        "Job stats:\njob           count\n----------  -------\n"
        "all               1\npreprocess        5\ntotal            42\n"
    )
    assert scaling.job_count(out) == 42
    with pytest.raises(ValueError, match="Job stats"):
        scaling.job_count("Nothing to be done.")


def test_read_benchmarks_names_rules_by_folder(tmp_path):
    bench = tmp_path / "benchmarks"
    (bench / "simulate").mkdir(parents=True)
    header = "s\th:m:s\tmax_rss\tmax_vms\n"
    (bench / "simulate" / "P01_tremor.tsv").write_text(header + "8.5\t0:00:08\t296.1\t900\n")
    (bench / "outcomes.tsv").write_text(header + "6.9\t0:00:06\t249.0\t800\n")
    table = scaling.read_benchmarks(tmp_path)
    assert table.set_index("job")["rule"].to_dict() == {
        "outcomes": "outcomes",
        "simulate/P01_tremor": "simulate",
    }
    (bench / "outcomes.tsv").write_text("s\n6.9\n")
    with pytest.raises(ValueError, match="max_rss"):
        scaling.read_benchmarks(tmp_path)


def test_replace_section_keeps_the_other_sections():
    text = "# Benchmarks\n\n## Engine\nA\n\n## Scaling\nold\n\n## Later\nB\n"
    new = scaling.replace_section(text, "## Scaling\nnew\n")
    assert new == "# Benchmarks\n\n## Engine\nA\n\n## Scaling\nnew\n\n## Later\nB\n"
    assert scaling.replace_section("# Benchmarks\n\n## Engine\nA\n", "## Scaling\nnew\n").endswith(
        "## Engine\nA\n\n## Scaling\nnew\n"
    )


def _table(sizes: list[int], wall_per_participant_s: float) -> pd.DataFrame:
    """Made-up runs: ``simulate``, 5 jobs of 8 s a participant; ``outcomes``, one job of 2 s + 0.1 s each."""
    rows = []
    for n in sizes:
        for rule, jobs, s_sum in (("simulate", 5 * n, 40.0 * n), ("outcomes", 1, 2.0 + 0.1 * n)):
            rows.append(
                {
                    "participants": n,
                    "wall_s": wall_per_participant_s * n,
                    "wall_s_per_participant": wall_per_participant_s,
                    "snakemake_jobs": 6 * n + 2,
                    "parallel_efficiency": 0.9,
                    "rule": rule,
                    "jobs": jobs,
                    "max_rss_mb_median": 300.0,
                    "max_rss_mb_max": 310.0,
                    "job_s_median": s_sum / jobs,
                    "job_s_max": s_sum / jobs,
                    "job_s_sum": s_sum,
                }
            )
    return pd.DataFrame(rows)


def test_growth_summary_separates_per_participant_and_cohort_rules():
    text = "\n".join(scaling.growth_summary(_table([5, 20], 21.0), exponent=1.0))
    assert "linear (slope within 0.05 of 1)" in text
    assert "Per-participant rules (`simulate`): job seconds per participant `simulate` 40.0 / 40.0 s" in text
    assert "Cohort-wide rules (`outcomes`" in text and "`outcomes` 2.5 / 4.0 s" in text
    assert "WORSE than linear" in "\n".join(scaling.growth_summary(_table([5, 20], 21.0), exponent=1.2))
    one = "\n".join(scaling.growth_summary(_table([5], 21.0), exponent=math.nan))
    assert "not measured (one cohort size)" in one and "Per-participant" not in one


def test_scaling_section_lists_every_size_and_rule():
    section = scaling.scaling_section(_table([5, 20], 21.0), cores=2, machine="M", exponent=1.0)
    assert section.startswith("## Scaling\n") and "Measured on: M." in section
    assert "| 20 | 420.0 | 21.00 | 122 | 0.90 |" in section
    assert "| 20 | `simulate` | 100 | 300 | 310 | 8.0 | 8.0 | 40.00 |" in section
