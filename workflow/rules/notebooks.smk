# Reporting: the notebooks of notebooks/ executed headless on the results, as reproducible outputs (issue 7).
# The executed copies are byte-identical for identical results (emgsim.notebooks.execute_notebook).
from pathlib import Path

from emgsim.paper import reference_dir

#: The notebooks in notebooks/ (without .ipynb) that rule `notebooks` executes into results/notebooks/.
NOTEBOOKS = ["explore_results", "paper_audit"]
#: Longest run time of one notebook cell (s). Not a scientific parameter (it changes no result, only when a
#: hung kernel is given up), so it lives here rather than in config.yaml; a cell takes a few seconds.
NOTEBOOK_CELL_TIMEOUT_S = 600


def notebook_outputs():
    """The executed notebooks (targets of `rule all`)."""
    return expand("results/notebooks/{notebook}.ipynb", notebook=NOTEBOOKS)


def notebook_source(wildcards):
    """The source notebook in the repository (next to the Snakefile, so --directory runs find it)."""
    return str(Path(workflow.main_snakefile).parent / "notebooks" / f"{wildcards.notebook}.ipynb")


def notebook_data(wildcards):
    """The result files a notebook reads (rerun when one changes)."""
    common = ["results/screening/representative.txt"] + all_simulations()
    if wildcards.notebook == "explore_results":
        return common + all_excitations() + [
            "results/screening/selected_cycles.tsv",
            "results/outcomes/outcomes.parquet",
            "results/outcomes/mqi.tsv",
        ]
    return common + [
        "results/outcomes/mqi_weight_sensitivity.tsv",
        "results/outcomes/mqi_ranking_stability.tsv",
        str(reference_dir() / "table3.csv"),
        str(reference_dir() / "table4.csv"),
    ]


rule notebooks:
    input:
        notebook=notebook_source,
        data=notebook_data,
    output:
        "results/notebooks/{notebook}.ipynb",
    params:
        results_dir="results",
        timeout_s=NOTEBOOK_CELL_TIMEOUT_S,
    wildcard_constraints:
        notebook="|".join(NOTEBOOKS),
    log:
        "results/logs/notebooks/{notebook}.log",
    benchmark:
        "results/benchmarks/notebooks/{notebook}.tsv"
    script:
        "../scripts/notebooks.py"
