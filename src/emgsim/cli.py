"""Command line: ``emgsim synth`` regenerates the synthetic cohort (not part of the study run)."""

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


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``emgsim`` command."""
    parser = argparse.ArgumentParser(prog="emgsim", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("synth", help="generate the synthetic cohort from a seed")
    p.add_argument("--config", default="config/synth.yaml")
    p.add_argument("--out", default="data/raw")
    p.add_argument("--repo-root", default=".", help="trial paths in the sheet are relative to this folder")
    p.set_defaults(func=_synth)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
