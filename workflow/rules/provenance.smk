# Last stage: the provenance manifest of the whole run (issue 7). It takes every final output as input, so
# it runs after all other jobs; `emgsim audit` (make audit) later recomputes the hashes it records.


rule provenance:
    input:
        outputs=final_outputs(),
        inputs=provenance_input_files,
    output:
        manifest=report(
            "results/provenance.json",
            caption="../report/provenance_manifest.rst",
            category="9. Provenance",
            labels={"file": "manifest (JSON)"},
        ),
        summary=report(
            "results/provenance.html",
            caption="../report/provenance_summary.rst",
            category="9. Provenance",
            labels={"file": "summary"},
        ),
    log:
        "results/logs/provenance.log",
    params:
        producers=output_producers,
        kinds=provenance_inputs,
    script:
        "../scripts/run.py"
