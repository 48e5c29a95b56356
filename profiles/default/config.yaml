# Local run on one machine: `snakemake --profile profiles/default` (same results as `snakemake --cores 2`).
# Runtime settings only (threads, memory, time); scientific parameters live in config/config.yaml.
# Resources are measured from the rules' benchmark files (results/benchmarks/**.tsv); see
# docs/notes/slurm.md ("Running on a cluster") and benchmarks/RESULTS.md for the numbers.
cores: 2                      # CPU cores Snakemake may use at once (override: --cores N)
rerun-incomplete: true        # redo outputs left incomplete by an interrupted run
printshellcmds: true
show-failed-logs: true        # print the log: file of a failed job
# Every rule not listed under set-resources: 1 GiB and 15 min are ample for the per-participant jobs
# (measured peak RSS ~0.3 GB, wall time ~5-15 s on 2 shared cores); only a local scheduling hint here.
default-resources:
  mem_mb: 1000
  runtime: 15                 # minutes
set-threads:
  preprocess: 1               # single-threaded numpy/scipy filtering of one participant
set-resources:
  preprocess:                 # measured: max_rss 295-313 MB, 7-14 s per participant (5-participant cohort)
    mem_mb: 1000
    runtime: 5                # minutes
