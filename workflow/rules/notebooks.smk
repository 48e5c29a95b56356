# Reporting: the notebooks of notebooks/ executed headless on the results, as reproducible outputs (issue 7).
# The executed copies are byte-identical for identical results (emgsim.report.notebooks.execute_notebook).


rule notebooks:
    input:
        notebook=notebook_source,
        data=notebook_data,
    output:
        "results/notebooks/{notebook}.ipynb",
    log:
        "results/logs/notebooks/{notebook}.log",
    benchmark:
        "results/benchmarks/notebooks/{notebook}.tsv"
    wildcard_constraints:
        notebook="|".join(NOTEBOOKS),
    params:
        timeout_s=NOTEBOOK_CELL_TIMEOUT_S,
        # the excitation mode the notebooks show (excitation_mapping.mode; paper if nobody is calibrated)
        mode=SHOWN_MODE,
        # the published reference data the audit notebook reads (config reference_data; "" = bundled)
        reference_dir=config.get("reference_data") or "",
    script:
        "../scripts/run.py"
