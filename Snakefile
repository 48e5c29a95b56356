# emgsim: EMG-driven elbow simulations of virtual impairment scenarios (Cicenas & Daunoraviciene 2026).
# This file only declares; all logic lives in the emgsim package (src/emgsim) and workflow/rules/*.smk.
from snakemake.utils import min_version, validate

from emgsim.resources import schema_path

min_version("9.0")


configfile: "config/config.yaml"


# the schemas are package data of emgsim (src/emgsim/schemas/), found wherever the package is installed
validate(config, str(schema_path("config")))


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
