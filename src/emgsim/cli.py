"""Command line of emgsim (none of these is part of the study run ``snakemake --cores 2``).

- ``emgsim synth``: regenerate the synthetic cohort in ``data/raw/`` (seeded, byte-identical).
- ``emgsim twin``: generate the digital-twin cohort (motion consistent with the model; seeded).
- ``emgsim rulegraph``: canonical (deterministic) form of Snakemake's rule graph, used by the Fig. 1 rule.
- ``emgsim validate``: envelope recovery of the preprocessing against the synthetic cohort's hidden drive.
- ``emgsim audit``: re-verify a run's results against its provenance manifest (``make audit``).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _output_inside_root(out: Path, repo_root: Path) -> None:
    """Exit with a clear message unless ``out`` lies inside ``repo_root`` (the participants sheet's trial
    paths are written relative to it), before any (long) generation starts."""
    if not out.resolve().is_relative_to(repo_root.resolve()):
        raise SystemExit(
            f"emgsim: --out {out} is not inside --repo-root {repo_root}: the participants sheet's trial "
            "paths "
            "are written relative to the repository root; pass an --out inside it, or --repo-root a folder "
            "that contains it"
        )


def _synth(args: argparse.Namespace) -> int:
    from emgsim.synth.cohort import write_cohort
    from emgsim.yamlio import read_yaml

    cfg = read_yaml(args.config, what="synthetic cohort config")
    out = Path(args.out)
    _output_inside_root(out, Path(args.repo_root))
    out.mkdir(parents=True, exist_ok=True)
    sheet = write_cohort(cfg, out, repo_root=Path(args.repo_root))
    print(f"wrote {len(sheet)} synthetic participants to {out} (sheet: {out / 'participants.tsv'})")
    return 0


def _twin(args: argparse.Namespace) -> int:
    import time

    from emgsim.synth.twin import load_config, write_cohort

    start = time.perf_counter()
    out = Path(args.out)
    _output_inside_root(out, Path(args.repo_root))
    out.mkdir(parents=True, exist_ok=True)
    sheet, report = write_cohort(load_config(args.config), out, repo_root=Path(args.repo_root), log=print)
    times = report["solve_time_s"]
    print(
        f"wrote {len(sheet)} digital-twin participants ({len(report)} cycles) to {out} in "
        f"{time.perf_counter() - start:.0f} s; solve time per cycle {times.median():.1f} s median, "
        f"{times.max():.1f} s max; replay RMS max {report['replay_rms_deg'].max():.2e} deg"
    )
    return 0


def _validate(args: argparse.Namespace) -> int:
    from emgsim.datafiles import write_tsv
    from emgsim.synth.validation import envelope_recovery, preprocess_cohort
    from emgsim.yamlio import read_yaml

    config = read_yaml(args.config, what="study config")
    results = preprocess_cohort(config, root=Path("."))
    table = envelope_recovery(results, truth_root=Path(args.truth_root))
    write_tsv(table, Path(args.out))
    print(table.pivot(index="participant_id", columns="muscle", values="pearson_r").to_string())
    print(f"cycles detected: {sum(len(r.cycles) for _, r in results.values())}; written to {args.out}")
    return 0


def _rulegraph(args: argparse.Namespace) -> int:
    from emgsim.datafiles import write_text
    from emgsim.report.records import remove_outputs, write_records
    from emgsim.report.rulegraph import canonical_rulegraph

    out = Path(args.out)
    try:
        write_text(canonical_rulegraph(sys.stdin.read()), out)
        if args.record:  # the creation record of a workflow output (emgsim.report.records)
            write_records(args.record, {}, [out], root=Path.cwd())
    except OSError as err:
        from emgsim.pipeline.runner import describe_os_error

        remove_outputs([out], root=Path.cwd())
        print(f"error: {describe_os_error(err)}", file=sys.stderr)
        return 1
    return 0


def _audit(args: argparse.Namespace) -> int:
    import time

    from emgsim.errors import EmgsimError
    from emgsim.report.provenance import audit, read_manifest

    start = time.perf_counter()
    try:
        manifest = read_manifest(args.manifest)
        found = audit(args.manifest, root=args.root)
    except EmgsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    elapsed_s = time.perf_counter() - start
    n_out, n_in = len(manifest["outputs"]), len(manifest["inputs"])
    fatal = [m for m in found if m.fatal or args.strict]
    for mismatch in found:
        print(f"{'MISMATCH' if mismatch in fatal else 'NOTE'} {mismatch}")
    verdict = f"{len(fatal)} mismatch(es)" if fatal else "OK"
    notes = len(found) - len(fatal)
    print(
        f"audit {verdict}{f' ({notes} note(s))' if notes else ''}: {n_out} outputs and {n_in} inputs of "
        f"{args.manifest} checked in {elapsed_s:.2f} s (code {manifest['code'].get('emgsim_version')}, "
        f"config {manifest['config_sha256'][:12]})"
    )
    return 1 if fatal else 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``emgsim`` command."""
    from emgsim.startup import start_process

    start_process()
    parser = argparse.ArgumentParser(
        prog="emgsim",
        description=__doc__,
        epilog="Relative paths, the defaults included, are resolved against the working directory (the study "
        "folder, where config/ and data/raw/ are).",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("synth", help="generate the synthetic cohort from a seed")
    p.add_argument("--config", default="config/synth.yaml")
    p.add_argument("--out", default="data/raw")
    p.add_argument("--repo-root", default=".", help="trial paths in the sheet are relative to this folder")
    p.set_defaults(func=_synth)
    t = sub.add_parser("twin", help="generate the digital-twin cohort (motion consistent with the model)")
    t.add_argument("--config", default="config/twin.yaml")
    t.add_argument("--out", required=True)
    t.add_argument(
        "--repo-root", default=".", help="the sheet's trial paths and the model path are relative to it"
    )
    t.set_defaults(func=_twin)
    v = sub.add_parser("validate", help="envelope recovery against the synthetic cohort's hidden drive")
    v.add_argument("--config", default="config/config.yaml")
    v.add_argument("--truth-root", default="data/raw")
    v.add_argument("--out", default="results/validation/envelope_recovery.tsv")
    v.set_defaults(func=_validate)
    g = sub.add_parser("rulegraph", help="canonical form of `snakemake --rulegraph` DOT (stdin) for Fig. 1")
    g.add_argument("--out", required=True)
    g.add_argument("--record", metavar="RULE", help="write the output's creation record as made by RULE")
    g.set_defaults(func=_rulegraph)
    a = sub.add_parser("audit", help="recompute every hash in the provenance manifest and report mismatches")
    a.add_argument("--manifest", default="results/provenance.json", help="the run's provenance manifest")
    a.add_argument(
        "--root",
        default=None,
        help="folder the manifest's paths are relative to (default: the folder containing results/)",
    )
    a.add_argument(
        "--strict",
        action="store_true",
        help="also fail on notes (an unchanged result of an earlier code version, a file the manifest lacks)",
    )
    a.set_defaults(func=_audit)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
