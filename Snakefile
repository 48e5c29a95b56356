# emgsim: EMG-driven elbow simulations of virtual impairment scenarios (Cicenas & Daunoraviciene 2026).
# This file only declares; all logic lives in the emgsim package (src/emgsim) and workflow/rules/*.smk.
from snakemake.exceptions import WorkflowError
from snakemake.utils import min_version

from emgsim.startup import cancel_pending_timers, start_process

start_process()  # before jsonschema and SciPy are first imported (emgsim.startup): 2 CPU-s less

from emgsim.config import check_config_files
from emgsim.pipeline.runner import load_or_exit

min_version("9.0")

# config/config.yaml (the `configfile:` directive, written as its call so that a YAML syntax error, which
# Snakemake reports without the file or line, is re-reported by emgsim's reader naming both).
try:
    workflow.configfile("config/config.yaml")
except WorkflowError:
    load_or_exit(check_config_files, ["config/config.yaml"])
    raise
# Snakemake's YAML loader keeps the last of two equal keys and expands aliases: re-read every config file
# with emgsim's strict reader (duplicate keys, anchors, `__use_yte__`, `1e6`-style numbers refused), then
# validate the merged config naming the file, the key and the value (emgsim.config.check_config_files)
# against emgsim's schema (package data: src/emgsim/schemas/config.schema.yaml), and fill in its defaults,
# as snakemake.utils.validate would (the same config, tests/test_config.py; its second pass cost 0.15 s).
config.update(load_or_exit(check_config_files, workflow.configfiles, config))


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/preprocess.smk"
include: "workflow/rules/screening.smk"
include: "workflow/rules/calibrate.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/outcomes.smk"
include: "workflow/rules/paper.smk"
include: "workflow/rules/opensim.smk"
include: "workflow/rules/notebooks.smk"
# last: the manifest hashes the outputs of every rule included above
include: "workflow/rules/provenance.smk"


rule all:
    default_target: True
    input:
        all_outputs(),


# the scheduler's re-evaluation timers (profiles/default/config.yaml) would hold the finished run up to 5 s
onsuccess:
    cancel_pending_timers()


onerror:
    cancel_pending_timers()
