"""Scaling benchmark: the whole workflow (``rule all``) on synthetic cohorts of growing size, run locally.

    python benchmarks/scaling.py [--sizes 5 20 100] [--cores 2]      (or `make benchmark-scaling`)

One synthetic cohort of ``max(sizes)`` participants is generated into a temporary folder with
``emgsim.synth.cohort.write_cohort`` from a modified copy of ``config/synth.yaml``: participant ``i`` copies
the sex, age and number of trials of the committed participant ``i mod 5`` (so every size has the same mix:
2.4 trials a participant on average), all in csv. Participant ``i`` draws from the seed stream ``(seed, i)``,
so the cohort of size ``n`` is exactly the first ``n`` participants of the largest one and is read from the
same files. For each size, a fresh working directory with that many rows of the sheet runs ``snakemake --cores
N`` (the workflow profile ``profiles/default`` applies), and we record:

* wall time of the whole run and time per participant;
* the number of jobs Snakemake ran (its "Job stats" total, ``rule all`` included);
* per rule, from the ``benchmark:`` files (``results/benchmarks/<rule>/*.tsv``): jobs, peak memory
  (``max_rss``, MB: median and maximum over jobs) and wall seconds per job (``s``: median and maximum);
* the parallel efficiency: summed job seconds / (wall time x cores).

It writes ``benchmarks/scaling.tsv`` (one row per size and rule), ``benchmarks/scaling.png`` and the section
``## Scaling`` of ``benchmarks/RESULTS.md`` (other sections of that file are kept). Timings depend on the
machine and on its load; the machine, its load average and the git commit are recorded beside the numbers.
"""

from __future__ import annotations

import argparse
import io
import math
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

REPO = Path(__file__).resolve().parents[1]
BENCH = REPO / "benchmarks"
# This checkout's package, whatever else is installed: here and in every job (jobs run in other folders).
SRC = str(REPO / "src")
sys.path.insert(0, SRC)


@dataclass(frozen=True)
class RunResult:
    """One workflow run on a cohort of ``participants`` participants."""

    participants: int
    wall_s: float
    jobs: int  # Snakemake's job count (``rule all`` included)
    per_rule: pd.DataFrame  # one row per rule: jobs, max_rss_mb_median/max, job_s_median/max, job_s_sum


def cohort_config(synth_config: dict, *, n_participants: int) -> dict:
    """A copy of the synthetic-cohort config with ``n_participants`` csv participants ``S001, S002, ...``.

    Participant ``i`` (0-based) takes sex, age and number of trials from participant ``i mod k`` of the
    ``k`` committed participants; everything else (signals, variability, seed) is unchanged.

    Args:
        synth_config: parsed ``config/synth.yaml``.
        n_participants: cohort size, 1-999.

    Returns:
        The modified copy (the input is not changed).

    Raises:
        ValueError: for a size outside 1-999 or a config without participants.
    """
    if not 1 <= n_participants <= 999:
        raise ValueError(f"--sizes: expected cohort sizes of 1-999 participants, got {n_participants}")
    template = synth_config.get("participants") or []
    if not template:
        raise ValueError("config/synth.yaml: 'participants' is empty; expected at least one participant")
    cfg = dict(synth_config)
    cfg["participants"] = [
        {
            "id": f"S{i + 1:03d}",
            "sex": template[i % len(template)]["sex"],
            "age_years": template[i % len(template)]["age_years"],
            "n_trials": template[i % len(template)]["n_trials"],
            "format": "csv",
        }
        for i in range(n_participants)
    ]
    return cfg


def job_count(snakemake_output: str) -> int:
    """Total number of jobs from Snakemake's "Job stats" table (``total  N``).

    Raises:
        ValueError: when the output has no job-stats total.
    """
    match = re.search(r"^total\s+(\d+)\s*$", snakemake_output, flags=re.MULTILINE)
    if match is None:
        raise ValueError("snakemake output: no 'Job stats' table with a 'total' row; expected one per run")
    return int(match.group(1))


def read_benchmarks(results: Path) -> pd.DataFrame:
    """All benchmark files of a run: one row per job with ``rule``, ``job``, ``s`` and ``max_rss`` (MB).

    Args:
        results: the run's ``results/`` folder. A benchmark file is ``benchmarks/<rule>/<job>.tsv`` (the rule
            is the folder; deeper folders are part of the job name) or ``benchmarks/<rule>.tsv`` (one job).

    Raises:
        ValueError: when there is no benchmark file, or one lacks the ``s`` or ``max_rss`` column.
    """
    rows = []
    root = results / "benchmarks"
    for path in sorted(root.rglob("*.tsv")):
        rel = path.relative_to(root)
        table = pd.read_csv(path, sep="\t")
        missing = {"s", "max_rss"} - set(table.columns)
        if missing or table.empty:
            raise ValueError(
                f"{path}: missing column(s) {sorted(missing)} or no row; expected a Snakemake benchmark"
            )
        rows.append(
            {
                "rule": rel.parts[0] if len(rel.parts) > 1 else rel.stem,
                "job": rel.with_suffix("").as_posix(),
                "s": float(table["s"].iloc[0]),
                "max_rss": float(table["max_rss"].iloc[0]),
            }
        )
    if not rows:
        raise ValueError(f"{root}: no benchmark files; expected results/benchmarks/<rule>/*.tsv")
    return pd.DataFrame(rows)


def summarise_rules(benchmarks: pd.DataFrame) -> pd.DataFrame:
    """Per rule: jobs, median/max peak RSS (MB), median/max/summed wall seconds per job."""
    grouped = benchmarks.groupby("rule", sort=True)
    return pd.DataFrame(
        {
            "jobs": grouped.size(),
            "max_rss_mb_median": grouped["max_rss"].median(),
            "max_rss_mb_max": grouped["max_rss"].max(),
            "job_s_median": grouped["s"].median(),
            "job_s_max": grouped["s"].max(),
            "job_s_sum": grouped["s"].sum(),
        }
    ).reset_index()


def scaling_exponent(participants: list[int], wall_s: list[float]) -> float:
    """Least-squares slope ``b`` of ``log(wall) = a + b log(participants)``: 1 = linear, < 1 = sublinear.

    Raises:
        ValueError: with fewer than two distinct sizes.
    """
    if len(set(participants)) < 2:
        raise ValueError("scaling exponent: expected at least two distinct cohort sizes")
    b, _ = np.polyfit(np.log(participants), np.log(wall_s), 1)
    return float(b)


def make_cohort(root: Path, *, n_participants: int) -> pd.DataFrame:
    """Generate the benchmark cohort into ``root/data/raw``; returns its participants sheet."""
    from emgsim.synth.cohort import write_cohort

    synth_config = yaml.safe_load((REPO / "config" / "synth.yaml").read_text())
    raw = root / "data" / "raw"
    raw.mkdir(parents=True)
    return write_cohort(cohort_config(synth_config, n_participants=n_participants), raw, repo_root=root)


def run_size(cohort: Path, sheet: pd.DataFrame, work: Path, *, n_participants: int, cores: int) -> RunResult:
    """Run the workflow on the first ``n_participants`` rows of the cohort in a fresh folder ``work``."""
    (work / "config").mkdir(parents=True)
    (work / "data").symlink_to(cohort / "data", target_is_directory=True)
    sheet.iloc[:n_participants].to_csv(work / "config" / "participants.tsv", sep="\t", index=False)
    config = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    shutil.copy(REPO / "config" / "config.yaml", work / "config" / "config.yaml")
    for key in ("scenarios", "model"):  # the study's other config files (paths relative to the work folder)
        shutil.copy(REPO / config[key], work / config[key])
    exe = Path(sys.executable).with_name("snakemake")
    cmd = [str(exe), "-s", str(REPO / "Snakefile"), "--directory", str(work), "--cores", str(cores)]
    start = time.perf_counter()
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(p for p in (SRC, os.environ.get("PYTHONPATH")) if p)}
    proc = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, env=env)
    wall_s = time.perf_counter() - start
    (work / "snakemake.log").write_text(proc.stdout + proc.stderr)
    if proc.returncode != 0:
        raise RuntimeError(
            f"snakemake failed on {n_participants} participants (log: {work / 'snakemake.log'}):\n"
            + proc.stderr[-3000:]
        )
    per_rule = summarise_rules(read_benchmarks(work / "results"))
    return RunResult(n_participants, wall_s, job_count(proc.stdout + proc.stderr), per_rule)


def results_table(runs: list[RunResult], *, cores: int) -> pd.DataFrame:
    """One row per size and rule: the numbers of benchmarks/scaling.tsv."""
    frames = []
    for run in runs:
        f = run.per_rule.copy()
        f.insert(0, "participants", run.participants)
        f.insert(1, "wall_s", round(run.wall_s, 1))
        f.insert(2, "wall_s_per_participant", round(run.wall_s / run.participants, 2))
        f.insert(3, "snakemake_jobs", run.jobs)
        f.insert(4, "parallel_efficiency", round(run.per_rule["job_s_sum"].sum() / (run.wall_s * cores), 2))
        frames.append(f)
    return pd.concat(frames, ignore_index=True)


def plot(table: pd.DataFrame, path: Path) -> None:
    """Wall time and time per participant against cohort size, and peak memory per job (PNG)."""
    import matplotlib

    matplotlib.use("agg")
    import matplotlib.pyplot as plt
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    runs = table.drop_duplicates("participants")
    n = runs["participants"].to_numpy()
    fig, axes = plt.subplots(1, 3, figsize=(14.5, 3.8))
    ax = axes[0]
    ax.loglog(n, runs["wall_s"], "o-", label="measured")
    ax.loglog(n, runs["wall_s"].iloc[0] * n / n[0], "k--", lw=1, label="linear from smallest")
    ax.set(ylabel="wall time (s)", title="Whole workflow, local")
    ax.legend()
    ax = axes[1]
    ax.semilogx(n, runs["wall_s_per_participant"], "o-")
    ax.set(ylabel="wall s per participant", ylim=(0, None), title="Cost per participant")
    ax = axes[2]
    for i, (rule, rows) in enumerate(table.groupby("rule")):  # one colour per rule: max solid, median dotted
        colour = plt.get_cmap("tab10")(i % 10)
        ax.semilogx(rows["participants"], rows["max_rss_mb_max"], "o-", color=colour, label=rule)
        ax.semilogx(rows["participants"], rows["max_rss_mb_median"], ":", color=colour)
    ax.set(ylabel="peak RSS per job (MB)", ylim=(0, None), title="Peak memory per job (max; median dotted)")
    ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.02, 0.5))
    for ax in axes:
        ax.set_xticks(n)
        ax.xaxis.set_major_formatter(ScalarFormatter())
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set_xlabel("participants")
    axes[0].yaxis.set_major_formatter(ScalarFormatter())
    fig.tight_layout()
    fig.savefig(path, dpi=110, metadata={"Software": None})
    plt.close(fig)


def machine_summary(cores: int, load_before: tuple[float, float, float]) -> str:
    """One line on where and when the numbers were measured.

    Call it before the runs: the commit is the checkout's HEAD at that time (``+dirty`` when tracked files
    differ from it), which is the code every job of the runs imports.
    """

    def git(*args: str) -> str:
        return subprocess.run(["git", "-C", str(REPO), *args], capture_output=True, text=True).stdout.strip()

    commit = git("rev-parse", "--short", "HEAD") or "unknown"
    if git("status", "--porcelain", "--untracked-files=no"):
        commit += "+dirty"
    cpu = next(
        (
            line.split(":", 1)[1].strip()
            for line in Path("/proc/cpuinfo").read_text().splitlines()
            if line.startswith("model name")
        ),
        platform.processor() or "unknown CPU",
    )
    mem_gb = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 1e9
    return (
        f"{os.cpu_count()} CPUs ({cpu}), {mem_gb:.0f} GB RAM, `--cores {cores}`; load average before "
        f"the runs {load_before[0]:.2f} (shared machine); commit `{commit}`; "
        f"started {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}"
    )


def growth_summary(table: pd.DataFrame, *, exponent: float) -> list[str]:
    """The paragraphs of the ``## Scaling`` section that read the numbers (growth, rules by kind).

    A rule whose job count grows with the cohort runs once per participant (or participant x family); its
    job seconds per participant should stay flat. A rule with as many jobs at every size runs once over the
    whole cohort; its time grows with the cohort, and the paragraph says by how much.
    """
    runs = table.drop_duplicates("participants")
    sizes = runs["participants"].tolist()
    first, last = runs.iloc[0], runs.iloc[-1]
    if math.isnan(exponent):
        verdict = "not measured (one cohort size)"
    elif abs(exponent - 1) <= 0.05:
        verdict = "linear (slope within 0.05 of 1)"
    else:
        verdict = "better than linear" if exponent < 1 else "WORSE than linear"
    out = [
        f"Growth: wall time ~ participants^{exponent:.2f} (least-squares slope on log-log axes over "
        f"{', '.join(str(n) for n in sizes)} participants): {verdict}. Wall time per participant "
        f"{first.wall_s_per_participant:.2f} s at {first.participants} and "
        f"{last.wall_s_per_participant:.2f} s at {last.participants} participants. Parallel efficiency = "
        "summed job seconds / (wall x cores); "
        "below 1 when fewer jobs than cores are ready (the cohort-wide steps run one at a time) and because "
        "of Snakemake's fixed start-up (DAG, sheet validation).",
    ]
    jobs = table.pivot(index="rule", columns="participants", values="jobs")
    seconds = table.pivot(index="rule", columns="participants", values="job_s_sum")
    per_participant = seconds.div(seconds.columns.to_series(), axis=1)
    if len(sizes) > 1:
        scaled = sorted(jobs.index[jobs[sizes[-1]] > jobs[sizes[0]]])
        cohort = sorted(set(jobs.index) - set(scaled))
        if scaled:
            out += [
                "",
                "Per-participant rules (" + ", ".join(f"`{r}`" for r in scaled) + "): job seconds per "
                "participant "
                + "; ".join(
                    f"`{r}` " + " / ".join(f"{per_participant.at[r, n]:.1f}" for n in sizes) for r in scaled
                )
                + f" s at {' / '.join(str(n) for n in sizes)} participants.",
            ]
        if cohort:
            out += [
                "",
                "Cohort-wide rules ("
                + ", ".join(f"`{r}`" for r in cohort)
                + ": the same jobs at every size, "
                "each reading every participant): summed job seconds "
                + "; ".join(f"`{r}` " + " / ".join(f"{seconds.at[r, n]:.1f}" for n in sizes) for r in cohort)
                + f" s at {' / '.join(str(n) for n in sizes)} participants.",
            ]
    out += [
        "",
        "Timings depend on the load of the shared machine during each run (other users' jobs); the load "
        'average before the runs is in the "Measured on" line.',
    ]
    return out


def scaling_section(table: pd.DataFrame, *, cores: int, machine: str, exponent: float) -> str:
    """The ``## Scaling`` section of benchmarks/RESULTS.md (markdown)."""
    runs = table.drop_duplicates("participants")
    lines = [
        "## Scaling",
        "",
        "Made by `make benchmark-scaling` (`benchmarks/scaling.py`; raw numbers in",
        "`benchmarks/scaling.tsv`). The whole workflow (`rule all`) on synthetic cohorts",
        "(`emgsim.synth.cohort.write_cohort`, csv, 2.4 trials",
        f"per participant on average), run locally with `--cores {cores}`. Measured on: {machine}.",
        "",
        "| participants | wall (s) | wall s / participant | Snakemake jobs | parallel efficiency |",
        "|---:|---:|---:|---:|---:|",
    ]
    for _, r in runs.iterrows():
        lines.append(
            f"| {r.participants} | {r.wall_s:.1f} | {r.wall_s_per_participant:.2f} | "
            f"{r.snakemake_jobs} | {r.parallel_efficiency:.2f} |"
        )
    lines += [
        "",
        "Per rule, from the `benchmark:` files (`results/benchmarks/<rule>/*.tsv`; `max_rss` = peak resident",
        "memory of the job in MB, `s` = its wall seconds):",
        "",
        "| participants | rule | jobs | peak RSS median (MB) | peak RSS max (MB) | s/job median "
        "| s/job max | job s / participant |",
        "|---:|---|---:|---:|---:|---:|---:|---:|",
    ]
    for _, r in table.iterrows():
        lines.append(
            f"| {r.participants} | `{r.rule}` | {r.jobs} | {r.max_rss_mb_median:.0f} | "
            f"{r.max_rss_mb_max:.0f} | {r.job_s_median:.1f} | {r.job_s_max:.1f} | "
            f"{r.job_s_sum / r.participants:.2f} |"
        )
    lines += ["", *growth_summary(table, exponent=exponent), "", "![scaling](scaling.png)", ""]
    return "\n".join(lines)


def replace_section(text: str, section: str, *, heading: str = "## Scaling") -> str:
    """``text`` with the markdown section starting at ``heading`` replaced (or appended) by ``section``.

    The section ends at the next ``## `` heading or at the end of the text; other sections are kept.
    """
    if not text.strip():
        return "# Benchmarks\n\n" + section
    lines = text.splitlines(keepends=True)
    starts = [i for i, line in enumerate(lines) if line.rstrip("\n") == heading]
    if not starts:
        return text.rstrip("\n") + "\n\n" + section
    start = starts[0]
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("## ")), len(lines))
    tail = "".join(lines[end:])
    return "".join(lines[:start]) + section + ("\n" + tail if tail else "")


def write_results(runs: list[RunResult], *, out: Path, cores: int, machine: str) -> None:
    """Write scaling.tsv, scaling.png and the ``## Scaling`` section of RESULTS.md for ``runs``."""
    table = results_table(runs, cores=cores)
    out.mkdir(parents=True, exist_ok=True)
    buffer = io.StringIO()
    table.to_csv(buffer, sep="\t", index=False, float_format="%.2f")
    (out / "scaling.tsv").write_text(buffer.getvalue())
    plot(table, out / "scaling.png")
    exponent = (
        scaling_exponent([r.participants for r in runs], [r.wall_s for r in runs])
        if len(runs) > 1
        else math.nan
    )
    section = scaling_section(table, cores=cores, machine=machine, exponent=exponent)
    results_md = out / "RESULTS.md"
    old = results_md.read_text() if results_md.exists() else ""
    results_md.write_text(replace_section(old, section))


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    parser.add_argument("--sizes", type=int, nargs="+", default=[5, 20, 100], help="cohort sizes")
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--out", type=Path, default=BENCH, help="folder of RESULTS.md, scaling.tsv/.png")
    parser.add_argument("--keep", action="store_true", help="keep the temporary folder")
    parser.add_argument("--replot", action="store_true", help="only redraw scaling.png from scaling.tsv")
    args = parser.parse_args(argv)
    if args.replot:
        plot(pd.read_csv(args.out / "scaling.tsv", sep="\t"), args.out / "scaling.png")
        return 0
    sizes = sorted(set(args.sizes))
    machine = machine_summary(args.cores, os.getloadavg())
    tmp = Path(tempfile.mkdtemp(prefix="emgsim-scaling-"))
    try:
        t0 = time.perf_counter()
        sheet = make_cohort(tmp / "cohort", n_participants=sizes[-1])
        print(f"generated {sizes[-1]} participants in {time.perf_counter() - t0:.0f} s ({tmp})", flush=True)
        runs = []
        for n in sizes:
            run = run_size(tmp / "cohort", sheet, tmp / f"run{n:03d}", n_participants=n, cores=args.cores)
            print(f"{n:4d} participants: {run.wall_s:7.1f} s, {run.jobs} jobs", flush=True)
            runs.append(run)
            # Written after every size, so a long run cut short still leaves the sizes it finished.
            write_results(runs, out=args.out, cores=args.cores, machine=machine)
    finally:
        if args.keep:
            print(f"kept {tmp}")
        else:
            shutil.rmtree(tmp, ignore_errors=True)
    print((args.out / "RESULTS.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
