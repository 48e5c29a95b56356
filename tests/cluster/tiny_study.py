"""Build the tiny end-to-end study (as the tests' ``make_tiny_study``) in folders, for the Slurm test.

Usage: ``python tests/cluster/tiny_study.py [--participants N] OUT_DIR [OUT_DIR ...]``. Each ``OUT_DIR``
(must not exist yet) receives the same synthetic study: ``N`` digital-twin participants ``T01..TNN``
(default 2; ``emgsim.synth.twin``, the generator of the committed cohort) of one short csv trial with 4 cycles
each (``data/raw``), their sheet and copies of the repository's other config files (``config/``), with 2
calibration cycles (``excitation_mapping.calibration_cycles.n_cycles``). With ``N = 1`` this is the study of
the tests' ``make_tiny_study``; more than one participant lets the Slurm test batch several participants into
one group job. The study is generated once and copied into every folder, so all hold byte-identical inputs.
"""

from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

import yaml

from emgsim.synth import twin

REPO = Path(__file__).resolve().parents[2]


def tiny_twin_config(twin_config: dict, *, n_participants: int) -> dict:
    """The twin config of the tiny study: ``n_participants`` one-trial csv participants, 4 cycles a trial.

    Args:
        twin_config: the repository's ``config/twin.yaml`` (parsed).
        n_participants: number of participants (1-99).

    Returns:
        A modified copy of ``twin_config`` (the input is not changed), its model path made absolute.

    Raises:
        ValueError: when ``n_participants`` is outside 1-99.
    """
    if not 1 <= n_participants <= 99:
        raise ValueError(f"--participants: expected 1-99 participants, got {n_participants}")
    tiny = dict(twin_config)
    tiny["participants"] = [
        {"id": f"T{i:02d}", "sex": "F", "age_years": 22, "n_trials": 1, "format": "csv"}
        for i in range(1, n_participants + 1)
    ]
    tiny["cycles_per_trial"] = [4, 4]
    tiny["model"] = str(REPO / twin_config["model"])
    return tiny


def build(out_dirs: list[Path], *, n_participants: int) -> None:
    """Write the tiny study into every folder of ``out_dirs``.

    Args:
        out_dirs: folders to create; none of them may exist yet.
        n_participants: participants of the tiny study.

    Raises:
        ValueError: when a folder already exists (the study is never written over existing files).
    """
    for out in out_dirs:
        if out.exists():
            raise ValueError(f"{out}: folder already exists; expected a new folder for the tiny study")
    tiny = tiny_twin_config(twin.load_config(REPO / "config" / "twin.yaml"), n_participants=n_participants)
    first = out_dirs[0]
    raw = first / "data" / "raw"
    raw.mkdir(parents=True)
    twin.write_cohort(tiny, raw, repo_root=first)
    # Every config file of the repository (study config, scenarios, model, ...), then the tiny sheet.
    shutil.copytree(REPO / "config", first / "config")
    shutil.copy(raw / "participants.tsv", first / "config" / "participants.tsv")
    config_file = first / "config" / "config.yaml"
    config = yaml.safe_load(config_file.read_text())
    config["excitation_mapping"]["calibration_cycles"]["n_cycles"] = 2
    config_file.write_text(yaml.safe_dump(config, sort_keys=False))
    for out in out_dirs[1:]:
        shutil.copytree(first, out)


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    parser.add_argument("--participants", type=int, default=2, help="participants T01..TNN (default 2)")
    parser.add_argument("out_dirs", nargs="+", type=Path)
    args = parser.parse_args(argv)
    build(args.out_dirs, n_participants=args.participants)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
