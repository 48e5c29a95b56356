"""emgsim.pipeline.runner: a successful job's last log line is its own CPU time and peak memory.

The job runs in a fresh process (as a Snakemake job does), through the real ``run_step`` on a fake job; the
step burns CPU in the process and in a child process and touches a large array. The reference is the test's
own ``getrusage`` of that process tree, measured from outside.
"""

from __future__ import annotations

import os
import re
import resource
import subprocess
import sys
from pathlib import Path

from emgsim.pipeline.runner import RESOURCES_PREFIX

_JOB = """
import subprocess, sys, time
from pathlib import Path
from types import SimpleNamespace as NS
import numpy as np
from emgsim.pipeline.runner import run_step

def step(*, inputs, outputs, params, wildcards, config):
    block = np.ones(400_000_000 // 8)  # 400 MB, touched
    t0 = time.process_time()
    while time.process_time() - t0 < 0.4:
        block[::4096] += 1.0
    burn = "import time\\nt = time.process_time()\\nwhile time.process_time() - t < 0.3: pass"
    subprocess.run([sys.executable, "-c", burn], check=True)  # a child: 0.3 CPU-s
    Path(outputs.out).write_text(f"{time.process_time():.6f}")  # this process's CPU-s so far

job = NS(rule="burn", log=["logs/burn.log"], input=NS(), output=NS(out="out.txt"), params=NS(),
         wildcards=NS(), config={})
Path("logs").mkdir()
run_step(step, job)
"""

LINE = re.compile(
    rf"{RESOURCES_PREFIX} rule burn: ([\d.]+) CPU-s \(user ([\d.]+), system ([\d.]+); this process and its "
    r"ended children, getrusage\), peak memory (\d+) MB"
)


def test_a_successful_job_ends_its_log_with_its_cpu_time_and_peak_memory(tmp_path) -> None:
    src = str(Path(__file__).resolve().parents[1] / "src")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    proc = subprocess.run(
        [sys.executable, "-c", _JOB],
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": src},
        capture_output=True,
        text=True,
        timeout=300,
    )
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    assert proc.returncode == 0, proc.stderr[-3000:]
    last = (tmp_path / "logs" / "burn.log").read_text().splitlines()[-1]
    found = LINE.fullmatch(last)
    assert found, last
    cpu, user, system, peak_mb = (float(g) for g in found.groups())
    assert abs(cpu - (user + system)) <= 0.011
    own = float((tmp_path / "out.txt").read_text())  # the job process's CPU-s before its child's 0.3 s
    tree = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)  # job + child, to exit
    assert own + 0.3 - 0.05 <= cpu <= tree + 0.01, (own, cpu, tree)
    assert peak_mb >= 400, last
