"""The one Snakemake script of every rule: run the step of ``snakemake.rule`` (see emgsim.pipeline.rules).

Each step gets the job's named inputs, outputs, params, wildcards and config; its log is the job's log, and
a user's mistake (an EmgsimError) is one line there and exit code 1 (emgsim.pipeline.runner.run_step).
"""

from emgsim.startup import skip_unused_format_checkers

skip_unused_format_checkers()  # before anything imports jsonschema: 2 CPU-s less per job

from emgsim.pipeline.runner import run_rule  # noqa: E402

run_rule(globals().get("snakemake"))
