# Slurm cluster: `snakemake --profile profiles/slurm` from the repository root on a login node, with the
# repository and .venv on a filesystem the compute nodes share. Results are byte-identical to a local run
# (checked by `make test-cluster`, tests/cluster/run_slurm_test.sh).
# Runtime settings only (threads, memory, time, executor); scientific parameters live in config/config.yaml.
# Resources are measured from the rules' benchmark files (results/benchmarks/**.tsv): benchmarks/RESULTS.md.
executor: slurm               # snakemake-executor-plugin-slurm (pinned in environment.lock)
jobs: 50                      # at most this many Slurm jobs queued or running at once
latency-wait: 60              # seconds to wait for outputs to appear on the shared filesystem
rerun-incomplete: true
printshellcmds: true
show-failed-logs: true
# Your site's account and partition. Uncomment and fill in, or pass on the command line, e.g.
#   snakemake --profile profiles/slurm --default-resources slurm_account=myproj slurm_partition=cpu
# Without slurm_partition the plugin uses the cluster's default partition (the one `sinfo` marks with *).
# On a cluster without accounting, add --slurm-no-account (and --slurm-status-command squeue).
default-resources:
  mem_mb: 1000                # MB per job (sbatch --mem)
  runtime: 15                 # minutes per job (sbatch -t)
  # slurm_account: "myproject"
  # slurm_partition: "cpu"
set-threads:
  preprocess: 1               # sbatch --cpus-per-task
set-resources:
  preprocess:                 # measured: max_rss 295-313 MB, 7-14 s per participant (5-participant cohort)
    mem_mb: 1000
    runtime: 5                # minutes
# Cluster overhead: one preprocessing job takes ~10 s, while a Slurm job costs seconds of queueing and
# Snakemake start-up. Jobs of the group `participants` are therefore batched: up to 10 independent
# participants per Slurm job (their group jobs then run one after the other inside the allocation).
groups:
  preprocess: participants
group-components:
  participants: 10
