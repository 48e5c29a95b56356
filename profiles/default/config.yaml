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
# Measured max_rss (MB) and s (wall seconds) per job: preprocess on 5-100 synthetic participants
# (benchmarks/RESULTS.md, "Scaling"); the other rules from the 5-participant study run on main
# (results/benchmarks/, 2026-12-13, 2 shared cores under load). Rules without a benchmark file (paper_tables,
# paper_audit, paper_comparison, rulegraph, provenance) get the executor's default-resources.
set-resources:
  preprocess:                 # max_rss 275-330 MB, 5-28 s per participant
    mem_mb: 1000
    runtime: 5                # minutes
  select_cycles:              # max_rss 279 MB, 7 s (all participants)
    mem_mb: 1000
    runtime: 5
  screening:                  # max_rss 274-281 MB, 10-23 s (all participants)
    mem_mb: 1000
    runtime: 10
  simulate_baseline:          # one participant x family: max_rss 273-278 MB, 13-21 s
    mem_mb: 1000
    runtime: 10
  simulate_weakness:          # max_rss 274-278 MB, 19-24 s
    mem_mb: 1000
    runtime: 10
  simulate_coactivation:      # max_rss 274-278 MB, 19-31 s
    mem_mb: 1000
    runtime: 10
  simulate_spasticity:        # max_rss 274-278 MB, 18-31 s
    mem_mb: 1000
    runtime: 10
  simulate_tremor:            # max_rss 274-540 MB (one job 540), 26-32 s
    mem_mb: 1600
    runtime: 10
  outcomes:                   # max_rss 224-232 MB, 6-10 s
    mem_mb: 1000
    runtime: 5
  paper_figures:              # max_rss 298-307 MB, 29-47 s
    mem_mb: 1000
    runtime: 15
