# Reporting: the notebooks of notebooks/ executed headless on the results, as reproducible outputs (issue 7).
# The executed copies are byte-identical for identical results (emgsim.report.notebooks.execute_notebook).


rule notebooks:
    input:
        notebook=notebook_source,
        data=notebook_data,
    output:
        "results/notebooks/{notebook}.ipynb",
    params:
        timeout_s=NOTEBOOK_CELL_TIMEOUT_S,
    wildcard_constraints:
        notebook="|".join(NOTEBOOKS),
    log:
        "results/logs/notebooks/{notebook}.log",
    benchmark:
        "results/benchmarks/notebooks/{notebook}.tsv"
    script:
        "../scripts/run.py"
