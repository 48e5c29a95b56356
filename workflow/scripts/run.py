"""The one Snakemake script of every rule: run the step of ``snakemake.rule`` (see emgsim.pipeline.rules).

Each step gets the job's named inputs, outputs, params, wildcards and config; its log is the job's log, and
a user's mistake (an EmgsimError) is one line there and exit code 1 (emgsim.pipeline.runner.run_step).
"""

from emgsim.startup import start_process

start_process()  # before anything imports jsonschema or SciPy (emgsim.startup): 2-3 CPU-s less per job

from emgsim.pipeline.runner import run_rule  # noqa: E402
from emgsim.startup import end_process  # noqa: E402

run_rule(globals().get("snakemake"))
end_process()  # done: exit without tearing down the imported modules (emgsim.startup), 0.5-0.9 CPU-s
