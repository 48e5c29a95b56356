# Slurm cluster: `snakemake --profile profiles/slurm` from the repository root on a login node, with the
# repository and its .venv on a filesystem the compute nodes share. Results are byte-identical to a local
# run (checked by `make test-cluster`: tests/cluster/run_slurm_test.sh).
# Snakemake also loads the workflow profile profiles/default/ (threads, per-rule memory and time, `cores`);
# its keys override the keys of this file, so do not repeat them here. Runtime settings only; scientific
# parameters live in config/config.yaml.
executor: slurm               # snakemake-executor-plugin-slurm 2.8.0 (pinned in environment.lock)
jobs: 50                      # at most this many Slurm jobs queued or running at once
latency-wait: 60              # seconds to wait for outputs to appear on the shared filesystem
# Resources of every rule that profiles/default/ does not list under set-resources (sbatch --mem, -t),
# and the site's account and partition. Fill in your own (`sacctmgr show assoc user=$USER` lists your
# accounts, `sinfo -s` the partitions). Without slurm_partition the plugin uses the cluster's default
# partition (the one `sinfo` marks with *); without slurm_account it tries to guess one with sacct.
# A cluster without accounting needs `--slurm-no-account` (and `--slurm-status-command squeue`).
default-resources:
  mem_mb: 1000                # MB per job
  runtime: 15                 # minutes per job
  # slurm_account: "myproject"
  # slurm_partition: "cpu"
# Cluster overhead: a per-participant job takes ~10-30 s, a Slurm job seconds of queueing plus a Snakemake
# start (~3 s). Small independent jobs are therefore batched into group jobs: up to 10 participants'
# preprocessing per Slurm job (group `participants`), and up to 20 participant x family simulations per
# Slurm job (group `simulations`). Snakemake sizes a group job to fit `cores` of profiles/default/ (2): it
# asks for 2 CPUs, the memory of 2 concurrent jobs and the runtime of its layers of 2 jobs, summed (checked:
# 3 participants -> 2 CPUs, 2000 MB, 10 min). Rules over all participants (screening, outcomes, paper,
# provenance) stay single jobs.
groups:
  preprocess: participants
  simulate_baseline: simulations
  simulate_weakness: simulations
  simulate_coactivation: simulations
  simulate_spasticity: simulations
  simulate_tremor: simulations
group-components:
  participants: 10
  simulations: 20
