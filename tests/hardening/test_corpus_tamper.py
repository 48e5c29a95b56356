"""Bad-input corpus, tamper evidence and write faults (issue 16, items 1 and 7).

Every case is one of two classes (``CLEAR_ERROR``: a clear one-line error naming the file, and nothing wrong
trusted; ``ACCEPTED``: accepted, and the result is correct). The unit cases run a job's step in-process
through the real runner (``emgsim.pipeline.runner.run_step``) on a fake job; the end-to-end cases work on a
copy of the shared tiny study (``tiny_study`` in tests/conftest.py, run once per session) and re-run only the
stage a case needs.

Items covered:

- item 1, a re-run launders a tampered result: every job records its outputs' hashes when it writes them
  (``results/.hashes/``, :mod:`emgsim.report.records`); a job refuses an input that contradicts its record,
  rule ``provenance`` refuses an output that does or has none, ``emgsim audit`` flags a manifest written after
  an edit;
- item 7, a full disk: an ``OSError`` while a job writes is one line in its log (file and errno) and on the
  terminal, exit code 1, and none of the job's outputs (nor a ``.tmp`` or a record) is left behind.

The helpers of this module are its own (the other corpus modules keep theirs).
"""

from __future__ import annotations

import errno
import json
import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path
from types import SimpleNamespace as NS

import matplotlib.pyplot as plt
import pandas as pd
import pyarrow.parquet as pq
import pytest

from emgsim import cli
from emgsim.datafiles import read_parquet, write_json, write_parquet, write_text, write_tsv
from emgsim.pipeline.runner import run_step
from emgsim.report import provenance as prov
from emgsim.report import records
from emgsim.report.figures import save_figure

CLEAR_ERROR = "clear error, nothing trusted wrongly"
ACCEPTED = "accepted and correct"
SRC = Path(prov.__file__).resolve().parents[2]
#: The one line of a full disk, after the file's name.
NO_SPACE = "No space left on device (errno 28 ENOSPC); free disk space, then re-run"


# ---------------------------------------------------------------------------------------------------------
# Helpers: a fake job run through the real runner
# ---------------------------------------------------------------------------------------------------------


def _job(rule: str, *, inputs: dict | None = None, outputs: dict, wildcards: dict | None = None) -> NS:
    """A Snakemake-like job (the attributes run_step reads), its log in results/logs/<rule>.log."""
    return NS(
        rule=rule,
        log=[f"results/logs/{rule}.log"],
        input=NS(**(inputs or {})),
        output=NS(**outputs),
        params=NS(),
        wildcards=NS(**(wildcards or {})),
        config={},
    )


def _run(step, job: NS) -> int:
    """Run ``step`` as ``job`` through run_step in the current folder; the exit code (0 when it returns)."""
    Path(job.log[0]).parent.mkdir(parents=True, exist_ok=True)
    try:
        run_step(step, job)
    except SystemExit as exc:
        return int(exc.code or 0)
    return 0


def _log(job: NS) -> list[str]:
    return Path(job.log[0]).read_text().splitlines()


def _files(root: Path) -> list[str]:
    """Every file below root/results except the logs, relative to root."""
    return sorted(
        p.relative_to(root).as_posix()
        for p in (root / "results").rglob("*")
        if p.is_file() and "logs" not in p.relative_to(root).parts
    )


def _make_tables(*, inputs, outputs, params, wildcards, config) -> None:
    """A two-output step: a TSV, then a parquet (the step of the fake rule ``make``)."""
    write_tsv(pd.DataFrame({"x": [1.0, 2.0]}), outputs.table)
    write_parquet(pd.DataFrame({"y": [3.0]}), outputs.data, metadata={"participant_id": "P01"})


def _use_table(*, inputs, outputs, params, wildcards, config) -> None:
    """A downstream step (fake rule ``use``): reads the table, writes its sum."""
    total = pd.read_csv(inputs.table, sep="\t")["x"].sum()
    write_text(f"sum\t{total}", outputs.total)


MAKE = {"table": "results/P01/table.tsv", "data": "results/P01/data.parquet"}


@pytest.fixture
def study(tmp_path, monkeypatch) -> Path:
    """An empty study folder as the working directory (run_step records paths relative to it)."""
    monkeypatch.chdir(tmp_path)
    yield tmp_path
    plt.close("all")


def _made(study: Path) -> NS:
    job = _job("make", outputs=MAKE, wildcards={"participant": "P01"})
    assert _run(_make_tables, job) == 0, _log(job)
    return job


def _enospc(*args, **kwargs):
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


def _partial_then_enospc(table, where, **kwargs):
    """pyarrow's write_table on a full disk: some bytes reach the file, then the write fails."""
    Path(where).write_bytes(b"PAR1 partial row group")
    raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))


# ---------------------------------------------------------------------------------------------------------
# Unit cases (in-process, fake jobs through the real runner)
# ---------------------------------------------------------------------------------------------------------


def test_u01_a_job_records_the_hash_of_each_output_it_writes(study) -> None:
    """u01 | a job writes two outputs | ACCEPTED: one deterministic record per output (rule, wildcards)."""
    _made(study)
    rec = json.loads((study / "results/.hashes/P01/table.tsv.json").read_text())
    assert rec == {
        "format": records.RECORD_FORMAT,
        "path": "results/P01/table.tsv",
        "rule": "make",
        "wildcards": {"participant": "P01"},
        "sha256": prov.sha256_file(study / MAKE["table"]),
        "bytes": (study / MAKE["table"]).stat().st_size,
    }
    assert (study / "results/.hashes/P01/data.parquet.json").is_file()
    first = (study / "results/.hashes/P01/table.tsv.json").read_bytes()
    _made(study)  # the same job again: byte-identical record (no time stamp)
    assert (study / "results/.hashes/P01/table.tsv.json").read_bytes() == first


def test_u02_an_untouched_input_is_accepted(study) -> None:
    """u02 | downstream job on an untouched recorded input | ACCEPTED: runs, its output is recorded."""
    _made(study)
    job = _job("use", inputs={"table": MAKE["table"]}, outputs={"total": "results/P01/total.txt"})
    assert _run(_use_table, job) == 0, _log(job)
    assert (study / "results/P01/total.txt").read_text() == "sum\t3\n"
    assert records.check_outputs({"results/P01/total.txt": "use"}, root=study) == []


def test_u03_a_job_refuses_an_input_edited_since_its_rule_wrote_it(study, capfd) -> None:
    """u03 | edited intermediate TSV, then a downstream job | CLEAR_ERROR: one line naming the file and the
    rule that wrote it; nothing computed from it."""
    _made(study)
    table = study / MAKE["table"]
    table.write_text(table.read_text().replace("2", "7"))
    job = _job("use", inputs={"table": MAKE["table"]}, outputs={"total": "results/P01/total.txt"})
    assert _run(_use_table, job) == 1
    [line] = _log(job)
    assert line.startswith("error: results/P01/table.tsv: changed since rule make wrote it"), line
    assert "--forcerun make" in line and "delete the file" in line
    assert f"error in rule use: {line[len('error: ') :]}" in capfd.readouterr().err
    assert not (study / "results/P01/total.txt").exists()
    assert not (study / "results/.hashes/P01/total.txt.json").exists()


def test_u04_provenance_refuses_an_edited_output_naming_file_and_rule(study) -> None:
    """u04 | final output edited, then rule provenance | CLEAR_ERROR: names the file, the rule, the remedy;
    no manifest written."""
    _made(study)
    frame, meta = read_parquet(study / MAKE["data"])
    write_parquet(frame.assign(y=frame["y"] * 2), study / MAKE["data"], metadata=meta)  # a plausible edit
    with pytest.raises(records.TamperedResultError) as info:
        prov.provenance_step(
            config={},
            outputs={p: {"rule": "make", "wildcards": {"participant": "P01"}} for p in MAKE.values()},
            inputs={},
            manifest=study / "results/provenance.json",
            summary=study / "results/provenance.html",
            root=study,
        )
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith("results/P01/data.parquet: changed since rule make wrote it"), message
    assert "snakemake --cores 2 --forcerun make" in message
    assert not (study / "results/provenance.json").exists()
    assert not (study / "results/provenance.html").exists()


def test_u05_provenance_refuses_an_output_without_a_creation_record(study) -> None:
    """u05 | a result copied in by hand (no record) | CLEAR_ERROR: names the file and the rule making it."""
    _made(study)
    (study / "results/.hashes/P01/table.tsv.json").unlink()
    expected = r"^results/P01/table.tsv: no record of rule make"
    with pytest.raises(records.TamperedResultError, match=expected) as e:
        prov.provenance_step(
            config={},
            outputs={MAKE["table"]: {"rule": "make", "wildcards": {}}},
            inputs={},
            manifest=study / "results/provenance.json",
            summary=study / "results/provenance.html",
            root=study,
        )
    assert "--forcerun make" in str(e.value)


def test_u06_a_corrupt_or_foreign_record_is_refused(study) -> None:
    """u06 | record truncated / record naming another rule | CLEAR_ERROR (never trusted as a match)."""
    _made(study)
    record = study / "results/.hashes/P01/table.tsv.json"
    record.write_text('{"format": "emgsim-out')
    [problem] = records.check_outputs({MAKE["table"]: "make"}, root=study)
    assert "creation record is unreadable" in problem.problem and "--forcerun make" in problem.problem
    _made(study)
    rec = json.loads(record.read_text())
    write_json({**rec, "rule": "other"}, record)
    [problem] = records.check_outputs({MAKE["table"]: "make"}, root=study)
    assert "recorded as written by rule other, but rule make makes it" in problem.problem


def test_u07_several_changed_results_are_one_line_with_a_count(study) -> None:
    """u07 | two outputs edited | CLEAR_ERROR: one line, the first in full, then 'and 1 more'."""
    _made(study)
    for rel in MAKE.values():
        with open(study / rel, "ab") as fh:
            fh.write(b"\n")
    with pytest.raises(records.TamperedResultError) as info:
        records.refuse(records.check_outputs({p: "make" for p in MAKE.values()}, root=study), what="changed")
    message = str(info.value)
    assert "\n" not in message and "(and 1 more changed: results/P01/data.parquet)" in message, message


def test_u08_audit_flags_a_manifest_written_after_an_edit(study, capsys) -> None:
    """u08 | table edited, manifest re-hashed as before the fix (the laundering) | CLEAR_ERROR: the audit
    names the file, the rule and both hashes; exit 1."""
    _made(study)
    table = study / MAKE["table"]
    table.write_text(table.read_text().replace("2", "7"))
    prov.provenance_step(
        config={},
        outputs={p: {"rule": "make", "wildcards": {"participant": "P01"}} for p in MAKE.values()},
        inputs={},
        manifest=study / "results/provenance.json",
        summary=study / "results/provenance.html",
        root=study,
        check_records=False,  # what the provenance rule did before issue 16
    )
    found = [m for m in prov.audit(study / "results/provenance.json") if m.fatal]
    assert [(m.path, m.section) for m in found] == [("results/P01/table.tsv", "records")]
    assert "not what rule make wrote" in found[0].problem and "--forcerun make" in found[0].problem
    assert cli.main(["audit", "--manifest", str(study / "results/provenance.json")]) == 1
    assert "MISMATCH results/P01/table.tsv: not what rule make wrote" in capsys.readouterr().out


def test_u09_enospc_while_writing_a_parquet_one_line_and_no_partial_output(study, monkeypatch, capfd) -> None:
    """u09 | disk full in the middle of a job's second output | CLEAR_ERROR: one log line naming the file and
    errno, exit 1; neither output (the complete first one included), nor a .tmp, nor a record is left."""
    monkeypatch.setattr(pq, "write_table", _partial_then_enospc)
    job = _job("make", outputs=MAKE, wildcards={"participant": "P01"})
    assert _run(_make_tables, job) == 1
    assert _log(job) == [f"error: results/P01/data.parquet: {NO_SPACE}"]
    assert "error in rule make: results/P01/data.parquet: No space left" in capfd.readouterr().err
    assert _files(study) == []


def test_u10_enospc_replacing_an_existing_output_keeps_no_stale_or_partial_file(study, monkeypatch) -> None:
    """u10 | disk full while a re-run rewrites outputs | CLEAR_ERROR: old outputs and records are removed
    too (Snakemake re-runs the job), never left beside a new partial one."""
    _made(study)
    monkeypatch.setattr(pq, "write_table", _partial_then_enospc)
    job = _job("make", outputs=MAKE, wildcards={"participant": "P01"})
    assert _run(_make_tables, job) == 1
    assert _files(study) == []


def test_u11_enospc_while_writing_the_creation_record(study, monkeypatch) -> None:
    """u11 | disk full when the step is done and its record is written | CLEAR_ERROR: one line naming the
    record, no outputs left (an output without its record would be refused later anyway)."""
    real = Path.write_text

    def full_for_records(self, *args, **kwargs):
        if ".hashes" in self.parts:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        return real(self, *args, **kwargs)

    monkeypatch.setattr(Path, "write_text", full_for_records)
    job = _job("make", outputs=MAKE, wildcards={"participant": "P01"})
    assert _run(_make_tables, job) == 1
    [line] = _log(job)
    assert line.startswith("error: results/.hashes/P01/") and "(errno 28 ENOSPC)" in line, line
    assert _files(study) == []


@pytest.mark.parametrize(
    ("code", "name"),
    [(errno.EACCES, "EACCES"), (errno.EROFS, "EROFS"), (errno.EDQUOT, "EDQUOT"), (errno.EIO, "EIO")],
)
def test_u12_any_oserror_while_writing_is_one_line_with_its_errno(study, monkeypatch, code, name) -> None:
    """u12 | permission denied, read-only file system, quota, I/O error on a TSV | CLEAR_ERROR: one line
    with file and errno name; no partial output."""

    def fail(*args, **kwargs):
        raise OSError(code, os.strerror(code))

    monkeypatch.setattr(pd.DataFrame, "to_csv", fail)
    job = _job("make", outputs=MAKE, wildcards={"participant": "P01"})
    assert _run(_make_tables, job) == 1
    [line] = _log(job)
    assert line.startswith("error: results/P01/table.tsv: ") and f"(errno {code} {name})" in line, line
    assert "Traceback" not in line
    assert _files(study) == []


def test_u13_enospc_while_saving_a_figure_leaves_no_partial_figure(study, monkeypatch) -> None:
    """u13 | disk full while a PNG is written | CLEAR_ERROR: the figure file and its .tmp are gone."""
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1])
    real = fig.savefig

    def half_written(target, **kwargs):
        Path(target).write_bytes(b"\x89PNG partial")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(fig, "savefig", half_written)

    def draw(*, inputs, outputs, params, wildcards, config):
        save_figure(fig, outputs.png)

    job = _job("figures", outputs={"png": "results/figures/f.png"})
    assert _run(draw, job) == 1
    [line] = _log(job)
    assert line == f"error: results/figures/f.png: {NO_SPACE}"
    assert _files(study) == []
    monkeypatch.setattr(fig, "savefig", real)
    assert _run(draw, job) == 0  # space again: the re-run writes it
    assert (study / "results/figures/f.png").read_bytes()[:4] == b"\x89PNG"


def test_u14_a_failed_rewrite_keeps_the_previous_file_whole(tmp_path, monkeypatch) -> None:
    """u14 | the writers alone (outside a job): a failed write_tsv/write_text | ACCEPTED: the previous file
    is intact, no .tmp; the OSError names the destination."""
    out = tmp_path / "a.tsv"
    write_tsv(pd.DataFrame({"x": [1]}), out)
    before = out.read_bytes()

    def half(self, target, *args, **kwargs):
        Path(target).write_text("x\n")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(pd.DataFrame, "to_csv", half)
    with pytest.raises(OSError) as info:
        write_tsv(pd.DataFrame({"x": [2]}), out)
    assert info.value.errno == errno.ENOSPC and info.value.filename == str(out)
    assert out.read_bytes() == before and sorted(p.name for p in tmp_path.iterdir()) == ["a.tsv"]


def test_u15_rulegraph_shell_rule_records_its_output_and_fails_cleanly(study, monkeypatch, capsys) -> None:
    """u15 | rule rulegraph (a shell rule: `emgsim rulegraph --record rulegraph`) | ACCEPTED with a record;
    on a full disk CLEAR_ERROR: one stderr line (the rule appends it to its log), rc 1, no output."""
    dot = 'digraph snakemake_dag {\n0[label = "all"];\n}\n'
    monkeypatch.setattr(sys, "stdin", NS(read=lambda: dot))
    assert cli.main(["rulegraph", "--out", "results/paper/rulegraph.dot", "--record", "rulegraph"]) == 0
    assert records.check_outputs({"results/paper/rulegraph.dot": "rulegraph"}, root=study) == []
    monkeypatch.setattr(Path, "write_text", _enospc)
    assert cli.main(["rulegraph", "--out", "results/paper/rulegraph.dot", "--record", "rulegraph"]) == 1
    err = capsys.readouterr().err.splitlines()
    assert err == [f"error: results/paper/rulegraph.dot: {NO_SPACE}"]
    assert _files(study) == []


_FULL_LOG_JOB = textwrap.dedent(
    """
    import errno, os, sys
    from types import SimpleNamespace as NS
    from emgsim.pipeline.runner import run_step

    def step(**kwargs):
        print("INFO something", file=sys.stderr)
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), "results/out.parquet")

    job = NS(rule="make", log=["/dev/full"], input=NS(), output=NS(out="results/out.parquet"), params=NS(),
             wildcards=NS(), config={})
    run_step(step, job)
    """
)


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full (Linux)")
def test_u16_a_job_whose_log_is_on_the_full_disk_exits_1_not_120(tmp_path) -> None:
    """u16 | the log itself cannot be written (/dev/full: every write is ENOSPC) | CLEAR_ERROR: exit 1 and
    the one line on the terminal (before: exit 120, nothing anywhere)."""
    proc = subprocess.run(
        [sys.executable, "-c", _FULL_LOG_JOB],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(SRC)},
        timeout=120,
        check=False,
    )
    assert proc.returncode == 1, (proc.returncode, proc.stderr)
    assert proc.stderr.splitlines() == [f"error in rule make: results/out.parquet: {NO_SPACE}"], proc.stderr


# ---------------------------------------------------------------------------------------------------------
# End-to-end cases on a copy of the tiny study (re-running only what a case needs)
# ---------------------------------------------------------------------------------------------------------

TABLE = "results/tables/paper/table4.csv"
ACTIVATIONS = "results/preprocessed/T01/activations.parquet"


def _copy(tiny_study: Path, where: Path) -> Path:
    shutil.copytree(tiny_study, where, symlinks=True)
    return where


def _snakemake(repo: Path, workdir: Path, *args: str) -> subprocess.CompletedProcess:
    """Snakemake on ``workdir`` with this checkout's package (as tests/conftest.py's run_snakemake; own copy,
    so this module does not depend on which conftest ``import conftest`` finds)."""
    env = {
        **os.environ,
        "PYTHONPATH": os.pathsep.join(filter(None, [str(SRC), os.environ.get("PYTHONPATH")])),
    }
    return subprocess.run(
        [str(Path(sys.executable).with_name("snakemake")), "-s", str(repo / "Snakefile"), "--directory",
         str(workdir), "--cores", "2", *args],
        capture_output=True,
        text=True,
        timeout=900,
        env=env,
        check=False,
    )  # fmt: skip


def _audit(workdir: Path) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "emgsim.cli", "audit"],
        cwd=workdir,
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONPATH": str(SRC)},
        timeout=300,
        check=False,
    )


def _error_lines(proc: subprocess.CompletedProcess) -> list[str]:
    return [line for line in proc.stderr.splitlines() if line.startswith("error in rule ")]


@pytest.mark.workflow
def test_e01_every_output_of_the_tiny_run_has_a_matching_record(tiny_study) -> None:
    """e01 | the shared tiny run | ACCEPTED: every final output (rulegraph and notebooks included) has a
    record that matches; the manifest lists no record; the audit is clean."""
    m = prov.read_manifest(tiny_study / "results" / "provenance.json")
    producers = {p: r["rule"] for p, r in m["outputs"].items() if r["rule"] != "provenance"}
    assert {"rulegraph", "notebooks", "preprocess", "paper_tables"} <= set(producers.values())
    assert records.check_outputs(producers, root=tiny_study) == []
    assert not any(p.startswith(records.RECORDS_DIR) for p in m["outputs"])
    assert prov.audit(tiny_study / "results" / "provenance.json") == []


@pytest.mark.workflow
def test_e02_untouched_rerun_is_a_no_op_and_accepted(repo, tiny_study, tmp_path) -> None:
    """e02 | `snakemake --cores 2` again on an untouched run | ACCEPTED: nothing to be done, audit OK."""
    work = _copy(tiny_study, tmp_path / "untouched")
    proc = _snakemake(repo, work)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Nothing to be done" in proc.stdout + proc.stderr
    audit = _audit(work)
    assert audit.returncode == 0 and "audit OK" in audit.stdout, audit.stdout + audit.stderr


@pytest.mark.workflow
def test_e03_edited_table_rerun_refused_naming_file_and_rule_then_forcerun_repairs(
    repo, tiny_study, tmp_path
) -> None:
    """e03 | edit table4.csv, `snakemake --cores 2` (before: only provenance re-ran and re-hashed the edit,
    audit OK) | CLEAR_ERROR: provenance refuses in one line naming the file and rule paper_tables, no
    manifest, the audit fails; the suggested `--forcerun paper_tables` restores the table and is accepted."""
    work = _copy(tiny_study, tmp_path / "edited_table")
    table = work / TABLE
    original = table.read_text()
    lines = original.splitlines()
    lines[1] = lines[1][:-1] + ("9" if lines[1][-1] != "9" else "8")  # one digit of the first row
    table.write_text("\n".join(lines) + "\n")
    proc = _snakemake(repo, work)
    assert proc.returncode != 0
    [line] = _error_lines(proc)
    assert line.startswith(f"error in rule provenance: {TABLE}: changed since rule paper_tables wrote"), line
    assert "--forcerun paper_tables" in line
    assert "Traceback" not in proc.stderr
    log = (work / "results/logs/provenance.log").read_text().splitlines()
    assert log == [line.replace("error in rule provenance: ", "error: ")]
    assert not (work / "results/provenance.json").exists()  # no laundered manifest
    audit = _audit(work)
    assert audit.returncode != 0 and "manifest not found" in audit.stderr, audit.stdout + audit.stderr

    proc = _snakemake(repo, work, "--forcerun", "paper_tables")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert table.read_text() == original
    audit = _audit(work)
    assert audit.returncode == 0 and "audit OK" in audit.stdout, audit.stdout + audit.stderr


@pytest.mark.workflow
def test_e04_edited_parquet_is_refused_by_the_first_job_that_reads_it(repo, tiny_study, tmp_path) -> None:
    """e04 | activations.parquet rewritten with doubled values and its metadata kept | CLEAR_ERROR: the
    first downstream job refuses it naming the file and rule preprocess (nothing is computed from it, no new
    manifest); the audit names it."""
    work = _copy(tiny_study, tmp_path / "edited_parquet")
    frame, meta = read_parquet(work / ACTIVATIONS)
    numeric = frame.select_dtypes("float").columns
    frame[numeric] = frame[numeric] * 2
    write_parquet(frame, work / ACTIVATIONS, metadata=meta)
    proc = _snakemake(repo, work)
    assert proc.returncode != 0
    lines = _error_lines(proc)
    assert lines, proc.stderr[-3000:]
    for line in lines:
        assert f"{ACTIVATIONS}: changed since rule preprocess wrote it" in line, line
        assert "--forcerun preprocess" in line
    assert "Traceback" not in proc.stderr
    # provenance never ran: the manifest is the previous run's, and the audit names the edited file
    audit = _audit(work)
    assert audit.returncode == 1 and f"MISMATCH {ACTIVATIONS}: changed" in audit.stdout, audit.stdout


@pytest.mark.workflow
def test_e05_deleted_output_is_regenerated_and_accepted(repo, tiny_study, tmp_path) -> None:
    """e05 | table4.csv deleted, `snakemake --cores 2` | ACCEPTED: paper_tables re-makes it (the same bytes),
    provenance accepts, audit OK."""
    work = _copy(tiny_study, tmp_path / "deleted")
    original = (work / TABLE).read_bytes()
    (work / TABLE).unlink()
    proc = _snakemake(repo, work)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (work / TABLE).read_bytes() == original
    audit = _audit(work)
    assert audit.returncode == 0 and "audit OK" in audit.stdout, audit.stdout + audit.stderr


@pytest.mark.workflow
def test_e06_laundered_manifest_of_an_edited_table_fails_the_audit(tiny_study, tmp_path) -> None:
    """e06 | table4.csv edited and the manifest re-hashed as the old provenance rule did | CLEAR_ERROR:
    `emgsim audit` exits 1 naming the table and rule paper_tables."""
    work = tmp_path / "laundered"
    shutil.copytree(tiny_study, work, ignore=shutil.ignore_patterns(".snakemake"))
    table = work / TABLE
    table.write_text(table.read_text().replace("\n", "\n ", 1))
    m = prov.read_manifest(work / "results/provenance.json")
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(work)
        prov.provenance_step(
            config=m["config"],
            outputs={p: r for p, r in m["outputs"].items() if r["rule"] != "provenance"},
            inputs={p: r["kind"] for p, r in m["inputs"].items()},
            manifest=work / "results/provenance.json",
            summary=work / "results/provenance.html",
            root=work,
            check_records=False,
        )
    audit = _audit(work)
    assert audit.returncode == 1, audit.stdout + audit.stderr
    assert f"MISMATCH {TABLE}: not what rule paper_tables wrote" in audit.stdout, audit.stdout


@pytest.mark.parametrize(
    "module", [records, sys.modules["emgsim.pipeline.runner"], sys.modules["emgsim.datafiles"]]
)
def test_u17_docstring_examples_run(module) -> None:
    """u17 | the examples in the docstrings of the records, the runner and the writers | ACCEPTED."""
    import doctest

    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.attempted >= 1 and result.failed == 0, result


@pytest.mark.workflow
@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full (Linux)")
def test_e07_a_real_enospc_in_a_snakemake_job_is_one_log_line_and_no_partial_output(
    repo, tiny_study, tmp_path
) -> None:
    """e07 | rule paper_audit re-run while its output's temporary file is on a full device (a symlink to
    /dev/full: the kernel's own ENOSPC, no monkeypatching) | CLEAR_ERROR: exit 1 (not 120), the one line in
    the job's log and on the terminal, no audit.md, .tmp or record left; the next run (disk free) is
    accepted."""
    work = _copy(tiny_study, tmp_path / "full_disk")
    out = work / "results/paper/audit.md"
    original = out.read_bytes()
    (work / "results/paper/audit.md.tmp").symlink_to("/dev/full")
    proc = _snakemake(repo, work, "--forcerun", "paper_audit")
    assert proc.returncode != 0
    expected = f"results/paper/audit.md: {NO_SPACE}"
    assert (work / "results/logs/paper_audit.log").read_text().splitlines() == [f"error: {expected}"]
    assert _error_lines(proc) == [f"error in rule paper_audit: {expected}"], proc.stderr[-3000:]
    assert "Traceback" not in proc.stderr
    leftovers = [p.name for p in out.parent.iterdir() if p.name.startswith("audit.md")]
    assert leftovers == [] and not (work / "results/.hashes/paper/audit.md.json").exists(), leftovers

    proc = _snakemake(repo, work)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert out.read_bytes() == original
    audit = _audit(work)
    assert audit.returncode == 0 and "audit OK" in audit.stdout, audit.stdout + audit.stderr
