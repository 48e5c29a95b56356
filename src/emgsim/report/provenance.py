"""Provenance manifest and audit: where every result file came from, and whether it is still what was made.

``results/provenance.json`` (written by the last rule of the workflow, see ``workflow/rules/provenance.smk``)
records, for every final output file, its SHA-256, size, the rule that made it and the rule's wildcards
(participant, scenario); for every study input (raw trial files, configuration files and every file a config
value points to: participants sheet, scenarios, model, reference tables) its SHA-256; the resolved
configuration and its hash; the code version (package version, git commit and dirty flag, a hash of the
package source); the environment (Python, Snakemake, platform, every installed distribution's version).

Everything except the ``run`` section is deterministic: two clean runs of the same commit on the same
environment give byte-identical manifests apart from ``run`` (which holds the wall-clock timestamp).

:func:`audit` recomputes every hash and names each file that changed or disappeared, each parquet/JSON result
whose embedded config hash or code version disagrees with the manifest, a manifest whose recorded
configuration does not match its recorded config hash, and an output that is not what its rule wrote (its
creation record, :mod:`emgsim.report.records`). :func:`provenance_step` refuses such an output rather than
hash it into a fresh manifest.

Example:
    >>> import tempfile
    >>> root = Path(tempfile.mkdtemp())
    >>> _ = (root / "results").mkdir(), (root / "results" / "a.tsv").write_text("x\\n1\\n")
    >>> _ = (root / "raw.csv").write_text("1,2\\n")
    >>> m = build_manifest(config={"k": 1}, outputs={"results/a.tsv": OutputInfo("r", {})},
    ...                    inputs={"raw.csv": "raw data"}, root=root,
    ...                    code=CodeVersion("0", "unknown", None, "0"), environment={})
    >>> write_manifest(m, root / "results" / "provenance.json")
    >>> audit(root / "results" / "provenance.json", root=root)
    []
    >>> _ = (root / "raw.csv").write_text("1,3\\n")
    >>> [str(x) for x in audit(root / "results" / "provenance.json", root=root)]  # doctest: +ELLIPSIS
    ['raw.csv: changed since the manifest was written (input, raw data): sha256 ... now ...']
"""

from __future__ import annotations

import datetime as _dt
import functools
import hashlib
import html
import importlib.metadata
import json
import os
import platform
import subprocess
import sys
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from emgsim import __version__
from emgsim.datafiles import METADATA_KEY, atomic_path, config_hash, write_json
from emgsim.errors import EmgsimError
from emgsim.report.records import (
    RECORDS_DIR,
    UNRECORDED_RULES,
    check_outputs,
    read_record,
    refuse,
    remedy,
)

__all__ = [
    "MANIFEST_FORMAT",
    "ManifestError",
    "CodeVersion",
    "OutputInfo",
    "Mismatch",
    "sha256_file",
    "git_state",
    "source_tree_sha256",
    "code_version",
    "code_version_string",
    "package_versions",
    "environment_info",
    "config_input_files",
    "relative_posix",
    "build_manifest",
    "write_manifest",
    "read_manifest",
    "deterministic_part",
    "audit",
    "unlisted_results",
    "NOT_RESULTS",
    "render_summary_html",
    "provenance_step",
]

#: Identifies the manifest layout; bump when the layout changes.
MANIFEST_FORMAT = "emgsim-provenance/1"
#: Package folder whose source files make up the code hash (this file's own package).
PACKAGE_DIR = Path(__file__).resolve().parents[1]
#: Files below results/ that are not results and so not in the manifest: Snakemake logs, benchmark timings,
#: the manifest itself and the report built from the results afterwards (with its screenshot).
NOT_RESULTS: tuple[str, ...] = (
    "results/logs/",
    "results/benchmarks/",
    f"{RECORDS_DIR}/",
    "results/provenance.json",
    "results/report.html",
    "results/report.png",
)
_CHUNK_BYTES = 1 << 20
_GIT_TIMEOUT_S = 30.0


class ManifestError(EmgsimError):
    """The provenance manifest cannot be read or is not a manifest of this layout."""


@dataclass(frozen=True)
class CodeVersion:
    """The code that produced a result.

    Attributes:
        package_version: ``emgsim.__version__`` (from ``pyproject.toml``).
        git_commit: Full commit hash of the checkout holding the package, or ``"unknown"`` (not a checkout,
            or git not installed).
        git_dirty: Whether tracked or untracked (non-ignored) files differ from the commit; ``None`` if
            unknown.
        source_sha256: SHA-256 over the package's source files (relative path and content), so the code is
            identified even without git.
    """

    package_version: str
    git_commit: str
    git_dirty: bool | None
    source_sha256: str

    @property
    def version_string(self) -> str:
        """PEP 440 version with a local part: ``0.1.0+g<12 hex>[.dirty]``, or ``0.1.0+src.<12 hex>``."""
        if self.git_commit != "unknown":
            return f"{self.package_version}+g{self.git_commit[:12]}{'.dirty' if self.git_dirty else ''}"
        return f"{self.package_version}+src.{self.source_sha256[:12]}"

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready fields, including ``emgsim_version`` (the :attr:`version_string`)."""
        return {
            "emgsim_version": self.version_string,
            "package_version": self.package_version,
            "git_commit": self.git_commit,
            "git_dirty": self.git_dirty,
            "source_sha256": self.source_sha256,
        }


@dataclass(frozen=True)
class OutputInfo:
    """Which rule made an output file, and with which wildcards (e.g. ``{"participant": "P01"}``)."""

    rule: str
    wildcards: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class Mismatch:
    """One audit finding: the file (relative to the study root), the manifest section and what is wrong.

    ``fatal`` is False for a finding that does not make the results wrong but is worth a reviewer's note: a
    result file made by an earlier code version that Snakemake did not need to rerun (its hash is unchanged).
    """

    path: str
    section: str
    problem: str
    fatal: bool = True

    def __str__(self) -> str:
        return f"{self.path}: {self.problem}"


def sha256_file(path: Path | str) -> str:
    """SHA-256 (hex) of a file's bytes, read in 1 MiB chunks.

    Args:
        path: The file.

    Returns:
        64 lowercase hex digits.

    Raises:
        FileNotFoundError: if the file does not exist.
    """
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(_CHUNK_BYTES), b""):
            digest.update(chunk)
    return digest.hexdigest()


def relative_posix(path: Path | str, *, root: Path | str) -> str:
    """``path`` relative to ``root`` in POSIX form if it lies below ``root``, else absolute POSIX.

    Manifest keys are relative so that the same study run in two folders gives the same manifest. Symbolic
    links are not resolved (``..`` is collapsed lexically), so a linked data folder keeps its study path.
    """
    # Normalise lexically (no symlink resolution): a raw-data folder linked into data/raw/ stays data/raw/...
    base = Path(os.path.abspath(root))
    absolute = Path(os.path.normpath(base / Path(path)))
    try:
        return absolute.relative_to(base).as_posix()
    except ValueError:
        return absolute.as_posix()


def _git(directory: Path, *args: str) -> str | None:
    try:
        proc = subprocess.run(
            ["git", "-C", str(directory), *args],
            capture_output=True,
            text=True,
            timeout=_GIT_TIMEOUT_S,
            check=False,
        )
    except (OSError, subprocess.TimeoutExpired):
        return None
    return proc.stdout if proc.returncode == 0 else None


def git_state(directory: Path | str) -> tuple[str, bool | None]:
    """Commit and dirty flag of the git checkout containing ``directory``.

    Args:
        directory: Any folder inside the checkout (the package folder or the Snakefile's folder).

    Returns:
        ``(commit, dirty)``: the full ``HEAD`` hash and whether ``git status --porcelain`` lists anything
        (modified, staged or untracked non-ignored files); ``("unknown", None)`` when ``directory`` is not in
        a checkout or git is not installed.
    """
    head = _git(Path(directory), "rev-parse", "HEAD")
    if head is None:
        return "unknown", None
    status = _git(Path(directory), "status", "--porcelain")
    return head.strip(), (None if status is None else bool(status.strip()))


def source_tree_sha256(directory: Path | str = PACKAGE_DIR, *, suffixes: Iterable[str] = (".py",)) -> str:
    """SHA-256 over the source files below ``directory``: each file's relative POSIX path and its bytes.

    Files are visited in sorted order; ``__pycache__`` is skipped. The hash changes when any source file is
    added, removed, renamed or edited, and is independent of modification times.
    """
    base = Path(directory)
    wanted = tuple(suffixes)
    digest = hashlib.sha256()
    files = sorted(
        p for p in base.rglob("*") if p.is_file() and p.suffix in wanted and "__pycache__" not in p.parts
    )
    for p in files:
        rel = p.relative_to(base).as_posix().encode()
        digest.update(len(rel).to_bytes(8, "big") + rel)
        digest.update(bytes.fromhex(sha256_file(p)))
    return digest.hexdigest()


@functools.cache
def code_version() -> CodeVersion:
    """The :class:`CodeVersion` of the imported emgsim package (computed once per process)."""
    commit, dirty = git_state(PACKAGE_DIR)
    return CodeVersion(
        package_version=__version__,
        git_commit=commit,
        git_dirty=dirty,
        source_sha256=source_tree_sha256(PACKAGE_DIR),
    )


def code_version_string() -> str:
    """``emgsim_version`` written into every result file: e.g. ``0.1.0+g1a2b3c4d5e6f`` (see CodeVersion)."""
    return code_version().version_string


def package_versions() -> dict[str, str]:
    """Name -> version of every installed distribution, sorted by normalised name.

    When a name is installed twice, the first on ``sys.path`` (the one that is imported) is kept.
    """
    found: dict[str, str] = {}
    for dist in importlib.metadata.distributions():
        name = dist.metadata["Name"]
        if not name:
            continue
        key = name.lower().replace("_", "-").replace(".", "-")
        found.setdefault(key, dist.version)
    return dict(sorted(found.items()))


def environment_info(*, snakemake_version: str | None = None) -> dict[str, Any]:
    """Python, Snakemake, platform and installed package versions (no host names, no paths, no times).

    Args:
        snakemake_version: The running Snakemake's version; looked up in the installed packages if ``None``.
    """
    packages = package_versions()
    return {
        "python": sys.version.split()[0],
        "python_implementation": platform.python_implementation(),
        "snakemake": snakemake_version or packages.get("snakemake", "not installed"),
        "platform": platform.platform(),
        "machine": platform.machine(),
        "packages": packages,
    }


def config_input_files(config: Mapping[str, Any], *, root: Path | str) -> dict[str, str]:
    """Files the configuration points to: every string value that names an existing file below ``root``.

    This finds the participants sheet, the scenario file, the model file and reference tables without a list
    of keys to maintain; directories (e.g. ``raw_root: "."``) are not files and are skipped.

    Args:
        config: The resolved configuration (nested mappings and lists).
        root: The study folder relative paths are resolved against (the Snakemake working directory).

    Returns:
        Relative POSIX path -> ``"config:<dotted key>"`` (the first key naming the file), sorted by path.
    """
    base = Path(root)
    found: dict[str, str] = {}

    def visit(value: Any, key: str) -> None:
        if isinstance(value, Mapping):
            for k in sorted(value, key=str):
                visit(value[k], f"{key}.{k}" if key else str(k))
        elif isinstance(value, list | tuple):
            for i, v in enumerate(value):
                visit(v, f"{key}[{i}]")
        elif isinstance(value, str) and value and "\n" not in value and len(value) < 4096:
            candidate = Path(value) if Path(value).is_absolute() else base / value
            try:
                is_file = candidate.is_file()
            except OSError:
                is_file = False
            if is_file:
                found.setdefault(relative_posix(value, root=base), f"config:{key}")

    visit(config, "")
    return dict(sorted(found.items()))


def build_manifest(
    *,
    config: Mapping[str, Any],
    outputs: Mapping[str, OutputInfo],
    inputs: Mapping[str, str],
    root: Path | str,
    code: CodeVersion | None = None,
    environment: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """The provenance manifest of a study run (a JSON-ready dict).

    Args:
        config: The resolved configuration.
        outputs: Output path (relative to ``root``) -> the rule and wildcards that made it.
        inputs: Input path (relative to ``root``) -> its kind (``"raw data"``, ``"config file"``,
            ``"config:<key>"``).
        root: Study folder (the Snakemake working directory).
        code: The code version (default: :func:`code_version`).
        environment: Environment description (default: :func:`environment_info`).

    Returns:
        A dict with the keys ``format, config, config_sha256, code, environment, outputs, inputs, summary``
        and ``run``; every part but ``run`` is deterministic.

    Raises:
        ManifestError: if a listed file does not exist (named), or a path is listed as output and input.
    """
    base = Path(root)
    both = sorted(set(outputs) & set(inputs))
    if both:
        raise ManifestError(f"listed both as output and as input: {', '.join(both)}")

    def record(rel: str, section: str) -> dict[str, Any]:
        path = base / rel
        if not path.is_file():
            raise ManifestError(f"{rel}: {section} file does not exist (expected it after the run)")
        return {"sha256": sha256_file(path), "bytes": path.stat().st_size}

    out = {
        rel: {**record(rel, "output"), "rule": info.rule, "wildcards": dict(sorted(info.wildcards.items()))}
        for rel, info in sorted(outputs.items())
    }
    inp = {rel: {**record(rel, "input"), "kind": kind} for rel, kind in sorted(inputs.items())}
    rules: dict[str, int] = {}
    for info in out.values():
        rules[info["rule"]] = rules.get(info["rule"], 0) + 1
    code = code or code_version()
    return {
        "format": MANIFEST_FORMAT,
        "config": config,
        "config_sha256": config_hash(config),
        "code": code.to_dict(),
        "environment": dict(environment) if environment is not None else environment_info(),
        "outputs": out,
        "inputs": inp,
        "summary": {
            "n_outputs": len(out),
            "n_inputs": len(inp),
            "output_bytes": sum(r["bytes"] for r in out.values()),
            "input_bytes": sum(r["bytes"] for r in inp.values()),
            "outputs_per_rule": dict(sorted(rules.items())),
        },
        "run": {"written_utc": _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")},
    }


def write_manifest(manifest: Mapping[str, Any], path: Path | str) -> None:
    """Write the manifest as sorted, indented JSON (atomically)."""
    write_json(manifest, path)


def read_manifest(path: Path | str) -> dict[str, Any]:
    """Read a manifest written by :func:`write_manifest`.

    Raises:
        ManifestError: naming the file, if it is missing, not JSON, or not a manifest of this layout.
    """
    p = Path(path)
    try:
        manifest = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ManifestError(
            f"{p}: manifest not found (run the workflow first: snakemake --cores 2)"
        ) from None
    except (UnicodeDecodeError, json.JSONDecodeError) as err:
        raise ManifestError(f"{p}: not a JSON manifest ({err})") from None
    if not isinstance(manifest, dict) or manifest.get("format") != MANIFEST_FORMAT:
        got = manifest.get("format") if isinstance(manifest, dict) else type(manifest).__name__
        raise ManifestError(f"{p}: field 'format': expected {MANIFEST_FORMAT!r}, got {got!r}")
    for key in ("config", "config_sha256", "code", "outputs", "inputs"):
        if key not in manifest:
            raise ManifestError(f"{p}: field {key!r} is missing")
    return manifest


def deterministic_part(manifest: Mapping[str, Any]) -> dict[str, Any]:
    """The manifest without its ``run`` section (what two clean runs must agree on)."""
    return {k: v for k, v in manifest.items() if k != "run"}


def _embedded_metadata(path: Path) -> dict[str, Any] | None:
    """The emgsim metadata a result file carries (parquet key-value, or top-level keys of a JSON object)."""
    if path.suffix == ".parquet":
        import pyarrow.parquet as pq

        try:
            raw = (pq.read_schema(path).metadata or {}).get(METADATA_KEY)
        except Exception as err:  # noqa: BLE001 - any unreadable file is reported by the hash check too
            return {"_unreadable": str(err)}
        return json.loads(raw) if raw else {}
    if path.suffix == ".json":
        try:
            obj = json.loads(path.read_text(encoding="utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as err:
            return {"_unreadable": str(err)}
        return obj if isinstance(obj, dict) else None
    return None


def _check_file(rel: str, record: Mapping[str, Any], base: Path, section: str, what: str) -> Mismatch | None:
    path = base / rel
    if not path.is_file():
        return Mismatch(rel, section, f"missing (recorded in the manifest as {what})")
    actual = sha256_file(path)
    if actual != record.get("sha256"):
        return Mismatch(
            rel,
            section,
            f"changed since the manifest was written ({what}): sha256 {str(record.get('sha256'))[:12]} "
            f"now {actual[:12]}",
        )
    return None


def _check_record(rel: str, rec: Mapping[str, Any], base: Path) -> list[Mismatch]:
    """An output that matches the manifest, compared with its creation record (emgsim.report.records): a
    manifest that hashed an edited file (written by a re-run that laundered the edit) is caught here."""
    record = read_record(rel, root=base)
    rule = rec.get("rule")
    if record is None:
        return [Mismatch(rel, "records", f"no creation record of rule {rule} writing it", fatal=False)]
    if "_unreadable" in record:
        return [Mismatch(rel, "records", f"its creation record is unreadable ({record['_unreadable']})")]
    if record["sha256"] != rec.get("sha256") or record.get("rule") != rule:
        return [
            Mismatch(
                rel,
                "records",
                f"not what rule {record.get('rule')} wrote: sha256 {str(record['sha256'])[:12]} when "
                f"written, {str(rec.get('sha256'))[:12]} in the manifest and now (edited before the manifest "
                f"was written); {remedy(record.get('rule'))}",
            )
        ]
    return []


def audit(manifest_path: Path | str, *, root: Path | str | None = None) -> list[Mismatch]:
    """Recompute every hash in a manifest and check the results' embedded config hash and code version.

    Args:
        manifest_path: ``results/provenance.json``.
        root: Study folder the manifest's paths are relative to; default: the folder above ``results/``.

    Returns:
        One :class:`Mismatch` per problem (empty: the results are exactly what the manifest describes):
        a missing or changed output or input file (a hand-edited table, a changed raw file or config), a
        parquet/JSON result whose embedded ``config_sha256`` differs from the manifest's (a result from
        another configuration), or a manifest whose recorded configuration does not hash to its
        ``config_sha256``, or an output that matches the manifest but not its creation record (the manifest
        was written after the file was edited: :mod:`emgsim.report.records`; an output without a record is a
        note when the study has records). A result whose embedded ``emgsim_version`` differs from the
        manifest's is reported as non-fatal when its hash is unchanged (an up-to-date file Snakemake kept
        from an earlier commit), fatal otherwise; a file below ``results/`` that the manifest does not list
        is a non-fatal note (see :func:`unlisted_results`).

    Raises:
        ManifestError: if the manifest cannot be read.
    """
    mpath = Path(manifest_path)
    manifest = read_manifest(mpath)
    base = Path(root) if root is not None else mpath.resolve().parent.parent
    found: list[Mismatch] = []
    cfg_hash = manifest["config_sha256"]
    if config_hash(manifest["config"]) != cfg_hash:
        found.append(
            Mismatch(
                relative_posix(mpath, root=base),
                "config",
                "the recorded configuration does not hash to the recorded config_sha256 (manifest edited)",
            )
        )
    version = manifest["code"].get("emgsim_version")
    have_records = (base / RECORDS_DIR).is_dir()
    for rel, rec in manifest["outputs"].items():
        problem = _check_file(rel, rec, base, "outputs", f"output of rule {rec.get('rule')}")
        if problem is not None:
            found.append(problem)
        elif have_records and rec.get("rule") not in UNRECORDED_RULES:
            found += _check_record(rel, rec, base)
        meta = _embedded_metadata(base / rel) if (base / rel).is_file() else None
        if meta is None:
            continue
        if "_unreadable" in meta:
            found.append(Mismatch(rel, "outputs", f"cannot read its metadata: {meta['_unreadable']}"))
            continue
        if "config_sha256" in meta and meta["config_sha256"] != cfg_hash:
            found.append(
                Mismatch(
                    rel,
                    "outputs",
                    f"made with another configuration: config_sha256 {str(meta['config_sha256'])[:12]}, "
                    f"manifest {cfg_hash[:12]}",
                )
            )
        if "emgsim_version" in meta and version is not None and meta["emgsim_version"] != version:
            found.append(
                Mismatch(
                    rel,
                    "outputs",
                    f"made by another code version: {meta['emgsim_version']}, manifest {version}",
                    fatal=problem is not None,
                )
            )
    for rel, rec in manifest["inputs"].items():
        problem = _check_file(rel, rec, base, "inputs", f"input, {rec.get('kind')}")
        if problem is not None:
            found.append(problem)
    for rel in unlisted_results(manifest, root=base):
        found.append(
            Mismatch(rel, "unlisted", "in results/ but not in the manifest (made by no rule?)", fatal=False)
        )
    return found


def unlisted_results(manifest: Mapping[str, Any], *, root: Path | str) -> list[str]:
    """Files below ``results/`` that the manifest does not list (besides :data:`NOT_RESULTS`), sorted.

    Such a file was not made by the run the manifest describes: a table copied in by hand, or a leftover of
    a rule that no longer exists. The audit reports them as non-fatal notes.
    """
    base = Path(root)
    folder = base / "results"
    if not folder.is_dir():
        return []
    listed = set(manifest["outputs"])
    found = []
    for p in folder.rglob("*"):
        rel = relative_posix(p, root=base)
        if p.is_file() and rel not in listed and not rel.startswith(NOT_RESULTS):
            found.append(rel)
    return sorted(found)


def render_summary_html(manifest: Mapping[str, Any]) -> str:
    """A self-contained HTML page summarising a manifest (for the Snakemake report): code, environment,
    inputs and outputs with their rule, wildcards and SHA-256. Deterministic: no timestamps.
    """
    e = html.escape
    code = manifest["code"]
    env = manifest.get("environment", {})
    summary = manifest.get("summary", {})

    def table(header: Iterable[str], rows: Iterable[Iterable[Any]]) -> str:
        head = "".join(f"<th>{e(str(h))}</th>" for h in header)
        body = "".join("<tr>" + "".join(f"<td>{e(str(c))}</td>" for c in row) + "</tr>" for row in rows)
        return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"

    facts = [
        ("emgsim version", code.get("emgsim_version")),
        ("git commit", code.get("git_commit")),
        ("uncommitted changes", {True: "yes", False: "no", None: "unknown"}[code.get("git_dirty")]),
        ("package source SHA-256", code.get("source_sha256")),
        ("config SHA-256", manifest["config_sha256"]),
        ("Python", f"{env.get('python_implementation', '')} {env.get('python', '')}"),
        ("Snakemake", env.get("snakemake")),
        ("platform", env.get("platform")),
        ("installed packages", len(env.get("packages", {}))),
        ("outputs (besides this page) / inputs", f"{summary.get('n_outputs')} / {summary.get('n_inputs')}"),
    ]
    outputs = [
        (p, r["rule"], ", ".join(f"{k}={v}" for k, v in r["wildcards"].items()), r["bytes"], r["sha256"])
        for p, r in manifest["outputs"].items()
    ]
    inputs = [(p, r["kind"], r["bytes"], r["sha256"]) for p, r in manifest["inputs"].items()]
    style = (
        "body{font-family:sans-serif;font-size:13px;margin:1em}table{border-collapse:collapse;margin-bottom:1.5em}"
        "td,th{border:1px solid #ccc;padding:2px 6px;text-align:left}td:last-child{font-family:monospace}"
    )
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>emgsim provenance</title>'
        f"<style>{style}</style></head><body>\n<h1>Provenance of this run</h1>\n"
        "<p>Verify with <code>emgsim audit --manifest results/provenance.json</code> "
        "(<code>make audit</code>); "
        "the full record, including the resolved configuration and every package version, is "
        "<code>results/provenance.json</code>.</p>\n"
        + table(("item", "value"), facts)
        + "\n<h2>Outputs</h2>\n"
        + table(("file", "rule", "wildcards", "bytes", "SHA-256"), outputs)
        + "\n<h2>Inputs</h2>\n"
        + table(("file", "kind", "bytes", "SHA-256"), inputs)
        + "\n</body></html>\n"
    )


def provenance_step(
    *,
    config: Mapping[str, Any],
    outputs: Mapping[str, Mapping[str, Any]],
    inputs: Mapping[str, str],
    manifest: Path,
    summary: Path,
    root: Path,
    rule: str = "provenance",
    snakemake_version: str | None = None,
    check_records: bool = True,
) -> dict[str, Any]:
    """Rule ``provenance``: hash every final output and study input, write the summary page and the manifest.

    Args:
        config: The resolved configuration (Snakemake's ``config``).
        outputs: Output path -> ``{"rule": name, "wildcards": {...}}`` (from the Snakefile's rules); a
            directory stands for every file below it.
        inputs: Input path -> kind.
        manifest: Where to write the manifest (``results/provenance.json``).
        summary: Where to write the HTML summary (``results/provenance.html``); it is listed in the manifest
            as an output of ``rule``.
        root: Study folder (the working directory); paths are recorded relative to it.
        rule: Name of the rule writing the summary.
        snakemake_version: The running Snakemake's version (default: the installed one).
        check_records: Refuse an output that contradicts its creation record or has none
            (:mod:`emgsim.report.records`): a result edited after its rule wrote it is never hashed into a
            fresh manifest.

    Returns:
        The manifest written.

    Raises:
        TamperedResultError: (``check_records``) naming the first such output and the rule that wrote it, and
            how many others there are; nothing is written.
    """
    if check_records:
        producers = {p: str(v["rule"]) for p, v in outputs.items()}
        refuse(check_outputs(producers, root=root), what="results not as their rules wrote them")
    infos: dict[str, OutputInfo] = {}
    for p, v in outputs.items():
        info = OutputInfo(str(v["rule"]), {str(k): str(w) for k, w in v["wildcards"].items()})
        path = Path(p) if Path(p).is_absolute() else Path(root) / p
        # A directory() output is recorded file by file, each with the rule that made the directory.
        files = sorted(f for f in path.rglob("*") if f.is_file()) if path.is_dir() else [path]
        for f in files:
            infos[relative_posix(f, root=root)] = info
    rel_inputs = {relative_posix(p, root=root): kind for p, kind in inputs.items()}
    environment = environment_info(snakemake_version=snakemake_version)
    first = build_manifest(
        config=config, outputs=infos, inputs=rel_inputs, root=root, environment=environment
    )
    with atomic_path(summary) as tmp:
        tmp.write_text(render_summary_html(first), encoding="utf-8")
    infos[relative_posix(summary, root=root)] = OutputInfo(rule, {})
    m = build_manifest(config=config, outputs=infos, inputs=rel_inputs, root=root, environment=environment)
    write_manifest(m, manifest)
    return m
