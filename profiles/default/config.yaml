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
set-threads:
  preprocess: 1               # single-threaded numpy/scipy filtering of one participant
set-resources:
  preprocess:                 # measured: max_rss 295-313 MB, 7-14 s per participant (wall, 2 shared cores)
    mem_mb: 1000
    runtime: 5                # minutes
