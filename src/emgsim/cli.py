"""Command line of emgsim (none of these is part of the study run ``snakemake --cores 2``).

- ``emgsim synth``: regenerate the synthetic cohort in ``data/raw/`` (seeded, byte-identical).
- ``emgsim rulegraph``: canonical (deterministic) form of Snakemake's rule graph, used by the Fig. 1 rule.
- ``emgsim validate``: envelope recovery of the preprocessing against the synthetic cohort's hidden drive.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import yaml


def _synth(args: argparse.Namespace) -> int:
    from emgsim.synth import write_cohort

    cfg = yaml.safe_load(Path(args.config).read_text())
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    sheet = write_cohort(cfg, out, repo_root=Path(args.repo_root))
    print(f"wrote {len(sheet)} synthetic participants to {out} (sheet: {out / 'participants.tsv'})")
    return 0


def _validate(args: argparse.Namespace) -> int:
    from emgsim.tables import write_tsv
    from emgsim.validation import envelope_recovery, preprocess_cohort

    config = yaml.safe_load(Path(args.config).read_text())
    results = preprocess_cohort(config, root=Path("."))
    table = envelope_recovery(results, truth_root=Path(args.truth_root))
    write_tsv(table, Path(args.out))
    print(table.pivot(index="participant_id", columns="muscle", values="pearson_r").to_string())
    print(f"cycles detected: {sum(len(r.cycles) for _, r in results.values())}; written to {args.out}")
    return 0


def _rulegraph(args: argparse.Namespace) -> int:
    from emgsim.figures import canonical_rulegraph

    text = canonical_rulegraph(sys.stdin.read())
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``emgsim`` command."""
    parser = argparse.ArgumentParser(prog="emgsim", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("synth", help="generate the synthetic cohort from a seed")
    p.add_argument("--config", default="config/synth.yaml")
    p.add_argument("--out", default="data/raw")
    p.add_argument("--repo-root", default=".", help="trial paths in the sheet are relative to this folder")
    p.set_defaults(func=_synth)
    v = sub.add_parser("validate", help="envelope recovery against the synthetic cohort's hidden drive")
    v.add_argument("--config", default="config/config.yaml")
    v.add_argument("--truth-root", default="data/raw")
    v.add_argument("--out", default="results/validation/envelope_recovery.tsv")
    v.set_defaults(func=_validate)
    g = sub.add_parser("rulegraph", help="canonical form of `snakemake --rulegraph` DOT (stdin) for Fig. 1")
    g.add_argument("--out", required=True)
    g.set_defaults(func=_rulegraph)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
