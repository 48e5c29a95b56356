# Workflow profile: Snakemake loads profiles/default/ automatically for every run of this workflow (plain
# `snakemake`, `snakemake --cores 2`, and also on top of `--profile profiles/slurm`, where its keys win per
# key). So it holds what belongs to the rules themselves, the same on every machine: threads and the memory
# and time each rule needs. Site- and executor-specific settings (executor, jobs, account, partition, default
# resources of the scheduler) live in profiles/slurm/ (or your site's copy of it).
# Runtime settings only; scientific parameters live in config/config.yaml (STYLE.md habit 7).
#
# Resources are measured from the rules' benchmark files (results/benchmarks/<rule>/*.tsv: max_rss in MB,
# s = wall seconds) by benchmarks/scaling.py; the numbers are in benchmarks/RESULTS.md ("Scaling"). Rounded
# up generously (memory x3, time >= 20x) so that a slower node or a bigger participant still fits.
cores: 2                      # local: cores used at once. On Slurm: the width (CPUs) of one group job,
                              # whose member jobs then run at most 2 at a time inside the allocation.
rerun-incomplete: true        # redo outputs left incomplete by an interrupted run
printshellcmds: true
show-failed-logs: true        # print the log: file of a failed job
set-threads:                  # every rule is single-threaded (numpy/scipy/CasADi on one core)
  preprocess: 1
  select_cycles: 1
  screening: 1
  simulate_baseline: 1
  simulate_weakness: 1
  simulate_coactivation: 1
  simulate_spasticity: 1
  simulate_tremor: 1
  outcomes: 1
  paper_figures: 1
# Measured max_rss (MB) and s (wall seconds) per job on synthetic cohorts of 5, 20 and 100 participants, whole
# chain (benchmarks/RESULTS.md, "Scaling", and benchmarks/scaling.tsv; 2026-12-13, 2 shared cores). Per-
# participant rules cost the same at every cohort size; the cohort-wide ones (select_cycles, screening,
# outcomes, paper_figures) grow with the cohort, so they are sized for a few hundred participants: re-measure
# (`python benchmarks/scaling.py --sizes ...`) before much larger cohorts. Rules without a benchmark file
# (paper_tables, paper_audit, paper_comparison, rulegraph, provenance; seconds, small tables) and notebooks
# (max_rss 420-446 MB, 8-12 s) get the executor's default-resources.
set-resources:
  preprocess:                 # one participant: max_rss 324-335 MB, 7.5-9.6 s
    mem_mb: 1000
    runtime: 5                # minutes
  select_cycles:              # all participants (the screening benchmarks: max_rss 288-300 MB; 9 s at 5,
    mem_mb: 1000              # 21 s at 20, 66-85 s at 100 participants)
    runtime: 30
  screening:                  # all participants: as select_cycles
    mem_mb: 1000
    runtime: 30
  simulate_baseline:          # one participant x family (simulate_*: max_rss 294-300 MB, 8-16 s)
    mem_mb: 1000
    runtime: 10
  simulate_weakness:
    mem_mb: 1000
    runtime: 10
  simulate_coactivation:
    mem_mb: 1000
    runtime: 10
  simulate_spasticity:
    mem_mb: 1000
    runtime: 10
  simulate_tremor:            # as above in the scaling runs; one job of an earlier study run reached 540 MB
    mem_mb: 1600
    runtime: 10
  outcomes:                   # all participants: max_rss 249 / 296 / 511 MB, 7 / 14 / 51 s at 5 / 20 / 100
    mem_mb: 2000
    runtime: 20
  paper_figures:              # all participants: max_rss 319 / 353 / 542 MB, 27 / 30 / 45 s at 5 / 20 / 100
    mem_mb: 2000
    runtime: 15
