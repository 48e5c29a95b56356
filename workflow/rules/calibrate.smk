# Stage 3a: the calibrated excitation mapping of each participant with a recorded angle (issue 13;
# emgsim.study.calibration): bounded least squares of the forward-simulated against the recorded angle on
# the calibration cycles, judged on the held-out cycles. Participants without an angle run paper mode only.


rule calibrate:
    input:
        activations="results/preprocessed/{participant}/activations.parquet",
        model=config["model"],
    output:
        parameters="results/calibration/{participant}/parameters.tsv",
        held_out="results/calibration/{participant}/held_out.tsv",
        report="results/calibration/{participant}/report.json",
        figure=report(
            "results/calibration/{participant}/held_out.png",
            caption="../report/calibration.rst",
            category="3. Calibration",
            labels={"participant": "{participant}"},
        ),
    log:
        "results/logs/calibrate/{participant}.log",
    benchmark:
        "results/benchmarks/calibrate/{participant}.tsv"
    wildcard_constraints:
        participant="|".join(CALIBRATED) if CALIBRATED else "(?!)",  # never matches
    threads: 1
    resources:
        # one participant: 15-24 s wall on this machine (benchmarks/RESULTS.md, "Calibration"); sized with margin
        mem_mb=1500,
        runtime=20,  # minutes
    params:
        # the config section the step reads (but the active mode): a change re-runs the job
        settings=calibration_settings(),
    script:
        "../scripts/run.py"
