"""Byte-for-byte comparison of two ``results/`` trees (a Slurm run against a local run of the same study).

Usage: ``python tests/cluster/compare_results.py RESULTS_A RESULTS_B``. Exit status 0 when both trees hold
the same files with identical bytes, 1 otherwise (every difference is listed). Run records that legitimately
differ between two runs are left out and named in the output: ``logs/`` (tool messages, timings) and
``benchmarks/`` (wall time and memory of each job); ``provenance.json`` is compared without its
``written_utc`` time stamp.
"""

from __future__ import annotations

import hashlib
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

#: Top-level folders of ``results/`` that record how a run went, not what it computed.
RUN_RECORD_DIRS: tuple[str, ...] = ("logs", "benchmarks")
#: JSON files holding a field that records when the run happened: compared with that field (at any depth)
#: left out, every other byte of meaning must agree. ``provenance.json`` stamps ``written_utc``.
RUN_TIME_FIELDS: dict[str, tuple[str, ...]] = {"provenance.json": ("written_utc",)}


@dataclass(frozen=True)
class Comparison:
    """Outcome of comparing two results trees (paths relative to each tree's root, sorted)."""

    identical: tuple[str, ...]
    differing: tuple[str, ...]
    only_in_a: tuple[str, ...]
    only_in_b: tuple[str, ...]
    skipped: tuple[str, ...]  # run records (RUN_RECORD_DIRS), not compared

    @property
    def equal(self) -> bool:
        """True when both trees have the same compared files with identical bytes (and at least one)."""
        return bool(self.identical) and not (self.differing or self.only_in_a or self.only_in_b)


def _files(root: Path) -> dict[str, Path]:
    return {p.relative_to(root).as_posix(): p for p in sorted(root.rglob("*")) if p.is_file()}


def _without(obj: Any, keys: tuple[str, ...]) -> Any:
    if isinstance(obj, dict):
        return {k: _without(v, keys) for k, v in obj.items() if k not in keys}
    if isinstance(obj, list):
        return [_without(v, keys) for v in obj]
    return obj


def same_content(rel: str, a: Path, b: Path) -> bool:
    """True when two files are byte-identical, or (for ``RUN_TIME_FIELDS`` files) equal JSON but for those
    fields."""
    data_a, data_b = a.read_bytes(), b.read_bytes()
    if data_a == data_b:
        return True
    keys = RUN_TIME_FIELDS.get(rel)
    if keys is None:
        return False
    return _without(json.loads(data_a), keys) == _without(json.loads(data_b), keys)


def sha256(path: Path) -> str:
    """Hex SHA-256 digest of a file's bytes."""
    return hashlib.sha256(path.read_bytes()).hexdigest()


def compare_trees(a: Path, b: Path, *, skip_dirs: tuple[str, ...] = RUN_RECORD_DIRS) -> Comparison:
    """Compare every file of two folders byte for byte.

    Args:
        a, b: the two ``results/`` folders.
        skip_dirs: top-level sub-folders left out of the comparison (reported in ``skipped``).

    Returns:
        A ``Comparison``; ``equal`` is False if any file differs, is missing on one side, or if nothing
        was compared at all (two empty trees prove nothing).

    Raises:
        ValueError: when ``a`` or ``b`` is not an existing folder.
    """
    for root in (a, b):
        if not root.is_dir():
            raise ValueError(f"{root}: not a folder; expected a results/ folder of a finished run")
    files_a, files_b = _files(a), _files(b)
    skipped = sorted(k for k in files_a.keys() | files_b.keys() if k.split("/", 1)[0] in skip_dirs)
    keys_a = files_a.keys() - set(skipped)
    keys_b = files_b.keys() - set(skipped)
    common = sorted(keys_a & keys_b)
    differing = [k for k in common if not same_content(k, files_a[k], files_b[k])]
    return Comparison(
        identical=tuple(k for k in common if k not in differing),
        differing=tuple(differing),
        only_in_a=tuple(sorted(keys_a - keys_b)),
        only_in_b=tuple(sorted(keys_b - keys_a)),
        skipped=tuple(skipped),
    )


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    a, b = Path(argv[0]), Path(argv[1])
    result = compare_trees(a, b)
    for key in result.identical:
        print(f"identical  {sha256(a / key)[:16]}  {key}")
    for key in result.differing:
        print(f"DIFFERENT  {sha256(a / key)[:16]} != {sha256(b / key)[:16]}  {key}")
    for key in result.only_in_a:
        print(f"ONLY IN {a}: {key}")
    for key in result.only_in_b:
        print(f"ONLY IN {b}: {key}")
    print(
        f"{len(result.identical)} identical, {len(result.differing)} different, "
        f"{len(result.only_in_a) + len(result.only_in_b)} on one side only; "
        f"{len(result.skipped)} run records not compared ({'/, '.join(RUN_RECORD_DIRS)}/)"
    )
    return 0 if result.equal else 1


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
