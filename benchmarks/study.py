"""Paired benchmark of the whole study: two code versions run side by side from clean on the same cohort.

    python benchmarks/study.py --before REV --after REV [--cores 2] [--repeats 1]

Each revision is exported with ``git archive`` into a fresh folder (a clean checkout without results) and
runs ``snakemake --cores N`` there with this interpreter (its own ``src`` first on ``PYTHONPATH``, as the
tests do), alternating before/after ``--repeats`` times. For every run it records:

* wall seconds and CPU seconds of the whole process tree (``resource.getrusage(RUSAGE_CHILDREN)``: Snakemake
  and every job it waited for; not Snakemake's sampled ``cpu_time``), and of the Snakemake process alone (its
  scheduler: ``RUSAGE_SELF`` at its exit), the number of jobs, the load average;
* the CPU-s by rule, from each job's own last log line (``emgsim.pipeline.runner.resources_line``);
* then a no-op rerun (``snakemake --cores N`` again): wall, CPU-s and the jobs it ran;
* then a moved checkout (the folder renamed, results and ``.snakemake`` with it) and a re-cloned one (a fresh
  export with ``results/`` copied in): the jobs ``snakemake -n`` plans in each.

Finally it compares the two revisions' result files: byte-identical, identical data apart from the recorded
code version (Parquet frames equal, JSON without its version keys or text without its version lines equal),
identical data apart from the code version and the recorded config hash (when the revisions' configs differ:
the section names the keys of ``config/config.yaml`` that do), or different. It writes the section
``## Whole study, paired`` of ``benchmarks/RESULTS.md`` (other sections kept). Not a test: nothing is
asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pandas as pd
from machine import machine  # benchmarks/machine.py (this script's folder is on sys.path)

from emgsim.pipeline.runner import RESOURCES_PREFIX

REPO = Path(__file__).resolve().parents[1]
RESULTS_MD = REPO / "benchmarks" / "RESULTS.md"
SECTION = "## Whole study, paired"
#: Result folders that hold run bookkeeping, not study results (logs, timings, creation records).
BOOKKEEPING = ("results/logs/", "results/benchmarks/", "results/.hashes/")
#: Keys of a result's recorded metadata that name the code version (they differ between revisions).
VERSION_KEYS = ("code_version", "code_version_string", "emgsim_version", "source_tree_sha256", "git_state")
#: The recorded hash of the resolved config: it differs when the revisions' configs do (the section names the
#: keys), and a result that differs in nothing else is counted apart from one whose data differ.
CONFIG_KEYS = ("config_sha256",)


@dataclass(frozen=True)
class Run:
    """One snakemake invocation: wall and CPU seconds of its process tree, the jobs it ran, the load."""

    wall_s: float
    cpu_s: float
    #: CPU seconds of the Snakemake process itself (DAG, scheduler, bookkeeping), without its jobs.
    snakemake_cpu_s: float
    jobs: int
    load_before: float
    load_after: float


def export(rev: str, where: Path) -> Path:
    """A clean copy of revision ``rev`` (``git archive``) in ``where``."""
    where.mkdir(parents=True)
    archive = subprocess.run(["git", "-C", str(REPO), "archive", rev], check=True, capture_output=True).stdout
    subprocess.run(["tar", "-x", "-C", str(where)], input=archive, check=True)
    return where


#: ``python -c`` program that is the ``snakemake`` command, and writes its own CPU seconds (user + system,
#: without its children) to the file named by ``$EMGSIM_BENCH_OWN_CPU`` when it exits.
SNAKEMAKE_MEASURED = (
    "import atexit, os, resource, sys\n"
    "def _own():\n"
    "    r = resource.getrusage(resource.RUSAGE_SELF)\n"
    "    with open(os.environ['EMGSIM_BENCH_OWN_CPU'], 'w') as f:\n"
    "        f.write(repr(r.ru_utime + r.ru_stime))\n"
    "atexit.register(_own)\n"
    "sys.argv[0] = 'snakemake'\n"
    "from snakemake.cli import main\n"
    "main()\n"
)


def snakemake(checkout: Path, cores: int, *args: str) -> tuple[Run, str]:
    """Run Snakemake in ``checkout`` with its own package; return the measured run and its stderr."""
    with tempfile.TemporaryDirectory() as tmp:
        own = Path(tmp) / "own_cpu_s"
        env = dict(os.environ, PYTHONPATH=str(checkout / "src"), EMGSIM_BENCH_OWN_CPU=str(own))
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        load0 = os.getloadavg()[0]
        t0 = time.perf_counter()
        proc = subprocess.run(
            [sys.executable, "-c", SNAKEMAKE_MEASURED, "--cores", str(cores), *args],
            cwd=checkout,
            env=env,
            capture_output=True,
            text=True,
        )
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if proc.returncode != 0:
            raise SystemExit(f"snakemake {' '.join(args)} failed in {checkout}:\n{proc.stderr[-3000:]}")
        own_cpu = float(own.read_text())
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    jobs = jobs_of(proc.stderr + proc.stdout)
    return Run(wall, cpu, own_cpu, jobs, load0, os.getloadavg()[0]), proc.stderr


#: A job's own resource line at the end of its log (``emgsim.pipeline.runner.resources_line``).
RESOURCES_LINE = re.compile(
    rf"^{re.escape(RESOURCES_PREFIX)} rule (\S+): ([\d.]+) CPU-s ", flags=re.MULTILINE
)


def cpu_by_rule(results: Path) -> dict[str, tuple[int, float]]:
    """Rule -> (jobs, CPU-s) summed from the jobs' own ``resources:`` log lines under ``results/logs``
    (empty for a revision whose jobs do not write them)."""
    out: dict[str, tuple[int, float]] = {}
    for log in sorted((results / "logs").rglob("*.log")):
        for rule, cpu in RESOURCES_LINE.findall(log.read_text(errors="replace")):
            jobs, total = out.get(rule, (0, 0.0))
            out[rule] = (jobs + 1, total + float(cpu))
    return out


def rule_table(runs: list[tuple[str, dict[str, tuple[int, float]]]]) -> list[str]:
    """Markdown rows: CPU-s by rule (most first), one column per run; a run without the lines: a dash."""
    rules = sorted(
        {r for _, by in runs for r in by}, key=lambda r: -max(by.get(r, (0, 0.0))[1] for _, by in runs)
    )
    lines = [
        "| rule | jobs | " + " | ".join(name for name, _ in runs) + " |",
        "|---|---|" + "---|" * len(runs),
    ]
    for rule in rules:
        jobs = max(by.get(rule, (0, 0.0))[0] for _, by in runs)
        cells = [f"{by[rule][1]:.1f}" if rule in by else "-" for _, by in runs]
        lines.append(f"| {rule} | {jobs} | " + " | ".join(cells) + " |")
    totals = [f"{sum(c for _, c in by.values()):.1f}" if by else "-" for _, by in runs]
    lines.append("| all jobs | | " + " | ".join(totals) + " |")
    return lines


def jobs_of(log: str) -> int:
    """The job total of Snakemake's "Job stats" table (0 when there was nothing to be done)."""
    totals = re.findall(r"^total\s+(\d+)\s*$", log, flags=re.MULTILINE)
    return int(totals[0]) if totals else 0


def planned(checkout: Path, cores: int) -> int:
    """The jobs ``snakemake -n`` plans in ``checkout``."""
    return snakemake(checkout, cores, "-n")[0].jobs


def _without_versions(value: object, keys: tuple[str, ...] = VERSION_KEYS) -> object:
    if isinstance(value, dict):
        return {k: _without_versions(v, keys) for k, v in value.items() if k not in keys}
    if isinstance(value, list):
        return [_without_versions(v, keys) for v in value]
    return value


def _parquet_meta(path: Path, keys: tuple[str, ...] = VERSION_KEYS) -> object:
    import pyarrow.parquet as pq

    meta = pq.read_schema(path).metadata or {}
    decoded = {}
    for k, v in meta.items():
        try:
            decoded[k.decode()] = json.loads(v)
        except ValueError:
            decoded[k.decode()] = v.decode(errors="replace")
    decoded.pop("pandas", None)
    return _without_versions(decoded, keys)


def _agreement(pa: Path, pb: Path) -> str:
    """How two result files that are not byte-identical agree: a key of compare_results. Each file is read
    once; its recorded metadata is compared without the version keys, then without the config hash too."""
    name = pa.name
    if name.endswith(".parquet"):
        if not pd.read_parquet(pa).equals(pd.read_parquet(pb)):
            return "different"
        a, b = _parquet_meta(pa, ()), _parquet_meta(pb, ())
    elif name.endswith((".txt", ".md", ".tsv")):
        a, b = pa.read_text().splitlines(), pb.read_text().splitlines()
    elif name.endswith(".json"):
        try:
            a, b = json.loads(pa.read_text()), json.loads(pb.read_text())
        except ValueError:
            return "different"
    else:
        return "different"
    text = name.endswith((".txt", ".md", ".tsv"))

    def without(value: Any, keys: tuple[str, ...]) -> object:
        if text:  # the lines that record none of the keys
            return [line for line in value if not any(k in line for k in keys)]
        return _without_versions(value, keys)

    if without(a, VERSION_KEYS) == without(b, VERSION_KEYS):
        return "same data apart from the code version"
    if without(a, VERSION_KEYS + CONFIG_KEYS) == without(b, VERSION_KEYS + CONFIG_KEYS):
        return "same data apart from the code version and the config hash"
    return "different"


def config_changes(a: Path, b: Path) -> list[str]:
    """The top-level keys of ``config/config.yaml`` added, removed or changed from export ``a`` to ``b``."""
    import yaml

    ca, cb = (yaml.safe_load((root / "config" / "config.yaml").read_text()) or {} for root in (a, b))
    return [
        f"{k} ({'added' if k not in ca else 'removed' if k not in cb else 'changed'})"
        for k in sorted(set(ca) | set(cb))
        if ca.get(k) != cb.get(k)
    ]


def compare_results(a: Path, b: Path) -> dict[str, list[str]]:
    """Result files of two runs, by kind of agreement (bookkeeping folders and the manifest left out)."""

    def files(root: Path) -> set[str]:
        return {
            p.relative_to(root).as_posix()
            for p in (root / "results").rglob("*")
            if p.is_file() and not p.relative_to(root).as_posix().startswith(BOOKKEEPING)
        }

    fa, fb = files(a), files(b)
    out: dict[str, list[str]] = {
        "identical": [],
        "same data apart from the code version": [],
        "same data apart from the code version and the config hash": [],
        "different": [],
        "only in one": [],
    }
    out["only in one"] = sorted(fa ^ fb)
    for name in sorted(fa & fb):
        pa, pb = a / name, b / name
        if pa.read_bytes() == pb.read_bytes():
            out["identical"].append(name)
        else:
            out[_agreement(pa, pb)].append(name)
    return out


def _numeric_frame(path: Path) -> pd.DataFrame | None:
    """A tabular result as a frame (Parquet, TSV, CSV), or None for other files."""
    try:
        if path.suffix == ".parquet":
            return pd.read_parquet(path)
        if path.suffix in (".tsv", ".csv"):
            return pd.read_csv(path, sep="\t" if path.suffix == ".tsv" else ",")
    except (ValueError, OSError):
        return None
    return None


def numeric_differences(a: Path, b: Path, names: list[str]) -> list[tuple[str, str, str, float, str]]:
    """For differing tabular results, per result folder: the largest absolute difference of a numeric column.

    Returns rows ``(folder, files, column, max |difference|, file)``; files whose tables do not line up (other
    columns, other lengths) or are not tables are counted under column ``"(not comparable)"``.
    """
    worst: dict[str, tuple[float, str, str]] = {}
    counts: dict[str, int] = {}
    other: dict[str, int] = {}
    for name in names:
        folder = "/".join(name.split("/")[:2])
        fa, fb = _numeric_frame(a / name), _numeric_frame(b / name)
        if fa is None or fb is None or list(fa.columns) != list(fb.columns) or len(fa) != len(fb):
            other[folder] = other.get(folder, 0) + 1
            continue
        counts[folder] = counts.get(folder, 0) + 1
        worst.setdefault(folder, (0.0, "-", ""))
        for col in fa.columns:
            if not (pd.api.types.is_numeric_dtype(fa[col]) and pd.api.types.is_numeric_dtype(fb[col])):
                continue
            diff = float((fa[col].astype(float) - fb[col].astype(float)).abs().max(skipna=True) or 0.0)
            if diff == diff and diff > worst[folder][0]:
                worst[folder] = (diff, str(col), name)
    rows = [
        (folder, str(counts[folder]), worst[folder][1], worst[folder][0], worst[folder][2])
        for folder in sorted(counts)
    ]
    rows += [(folder, str(n), "(not comparable)", float("nan"), "") for folder, n in sorted(other.items())]
    return rows


def write_section(text: str) -> None:
    old = RESULTS_MD.read_text() if RESULTS_MD.exists() else "# Benchmark results\n"
    start = old.find(SECTION)
    if start == -1:
        new = old.rstrip("\n") + "\n\n" + text
    else:
        nxt = old.find("\n## ", start + len(SECTION))
        new = old[:start] + text + ("\n" + old[nxt + 1 :] if nxt != -1 else "")  # a blank line before it
    RESULTS_MD.write_text(new.rstrip("\n") + "\n")


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--before", required=True, help="git revision before the change")
    parser.add_argument("--after", required=True, help="git revision after the change")
    parser.add_argument("--cores", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--keep", type=Path, help="keep the run folders here (default: a temporary folder)")
    args = parser.parse_args()

    revs = {"before": args.before, "after": args.after}
    commits = {
        k: subprocess.run(
            ["git", "-C", str(REPO), "rev-parse", "--short", r], check=True, capture_output=True, text=True
        ).stdout.strip()
        for k, r in revs.items()
    }
    base = args.keep or Path(tempfile.mkdtemp(prefix="emgsim-study-bench-"))
    rows = []
    by_rule: list[tuple[str, dict[str, tuple[int, float]]]] = []
    last: dict[str, Path] = {}
    for i in range(args.repeats):
        for label, rev in revs.items():
            checkout = export(rev, base / f"{label}{i}" / "repo")
            clean, _ = snakemake(checkout, args.cores)
            noop, _ = snakemake(checkout, args.cores)
            moved = checkout.parent / "moved"
            checkout.rename(moved)
            moved_jobs = planned(moved, args.cores)
            recloned = export(rev, checkout.parent / "recloned")
            shutil.copytree(moved / "results", recloned / "results")
            recloned_jobs = planned(recloned, args.cores)
            rows.append((label, commits[label], i, clean, noop, moved_jobs, recloned_jobs))
            by_rule.append((f"{label} {i + 1}", cpu_by_rule(moved / "results")))
            last[label] = moved
            print(
                f"{label} {commits[label]} #{i}: {clean} no-op {noop} moved {moved_jobs} "
                f"re-cloned {recloned_jobs}",
                flush=True,
            )
    agreement = compare_results(last["before"], last["after"])

    lines = [
        SECTION,
        "",
        f"<!-- produced by `python benchmarks/study.py --before {args.before} --after {args.after} --cores "
        f"{args.cores} --repeats {args.repeats}`; {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())} -->",
        "",
        f"Machine: {machine()}; shared, so wall time follows the load (1-min load average shown); "
        "CPU-s is the whole process tree's user + system time (`getrusage(RUSAGE_CHILDREN)`). "
        "Each revision is a clean `git archive` export running `snakemake --cores "
        f"{args.cores}` on the committed cohort, before and after alternating.",
        "",
        "| revision | run | clean: jobs | wall (s) | CPU-s | of which Snakemake itself | load | no-op: jobs "
        "| wall (s) | CPU-s | moved checkout: jobs planned | re-cloned + results copied: jobs planned |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for label, commit, i, clean, noop, moved_jobs, recloned_jobs in rows:
        lines.append(
            f"| {label} ({commit}) | {i + 1} | {clean.jobs} | {clean.wall_s:.1f} | {clean.cpu_s:.1f} | "
            f"{clean.snakemake_cpu_s:.1f} | "
            f"{clean.load_before:.1f}-{clean.load_after:.1f} | {noop.jobs} | {noop.wall_s:.1f} | "
            f"{noop.cpu_s:.1f} | "
            f"{moved_jobs} | {recloned_jobs} |"
        )
    lines += [
        "",
        "CPU-s by rule of the clean runs, from each job's own last log line (`getrusage` of the job process, "
        "from its start to the end of its step, and of its ended children; "
        "`emgsim.pipeline.runner.resources_line`; a revision whose jobs do not write it: -); the rest of a "
        "run's CPU-s is Snakemake itself, the jobs' exits and rule `rulegraph` (a shell command, no such "
        "line):",
        "",
        *rule_table(by_rule),
    ]
    lines += [
        "",
        "Result files of the last before and after runs (bookkeeping folders `"
        + "`, `".join(BOOKKEEPING)
        + "` left out):",
        "",
    ]
    for kind, names in agreement.items():
        shown = ", ".join(f"`{n}`" for n in names[:12]) + (
            f" and {len(names) - 12} more" if len(names) > 12 else ""
        )
        lines.append(f"- {kind}: {len(names)}" + (f" ({shown})" if names and kind != "identical" else ""))
    changed = config_changes(last["before"], last["after"])
    lines += ["", f"`config/config.yaml` keys that differ: {', '.join(changed) if changed else 'none'}."]
    differing = numeric_differences(last["before"], last["after"], agreement["different"])
    if differing:
        lines += [
            "",
            "Differing tables, by folder: the largest absolute difference of any numeric column (figures, "
            "HTML and other non-tables: not comparable):",
            "",
            "| folder | files | column | max abs difference | in |",
            "|---|---|---|---|---|",
        ]
        lines += [
            f"| `{folder}` | {n} | {col} | {diff:.3g} | {f'`{where}`' if where else ''} |"
            for folder, n, col, diff, where in differing
        ]
    write_section("\n".join(lines) + "\n")
    print("\n".join(lines))
    if not args.keep:
        shutil.rmtree(base, ignore_errors=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
