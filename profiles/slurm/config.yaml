# Slurm cluster: `snakemake --profile profiles/slurm` from the repository root on a login node, with the
# repository and its .venv on a filesystem the compute nodes share. Results are byte-identical to a local
# run (checked by `make test-cluster`: tests/cluster/run_slurm_test.sh).
# Snakemake also loads the workflow profile profiles/default/ (`cores`, rerun and logging settings); its keys
# override the keys of this file, so do not repeat them here. Threads, memory, time and group of each rule are
# declared in the rules (workflow/rules/*.smk). Runtime settings only; scientific parameters live in
# config/config.yaml.
executor: slurm               # snakemake-executor-plugin-slurm 2.8.0 (pinned in environment.lock)
jobs: 50                      # at most this many Slurm jobs queued or running at once
latency-wait: 60              # seconds to wait for outputs to appear on the shared filesystem
# Resources of every rule that declares none in workflow/rules/*.smk (sbatch --mem, -t),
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
# start (~3 s). Small independent jobs are therefore batched into group jobs: the rules declare the groups
# (`group: "participants"` for preprocess, `group: "simulations"` for rule simulate), and
# here is how many independent jobs one Slurm job takes: up to 10 participants' preprocessing, up to 20
# mode x participant simulation jobs. Snakemake sizes a group job to fit `cores` of profiles/default/ (2): it
# asks for 2 CPUs, the memory of 2 concurrent jobs and the runtime of its layers of 2 jobs, summed. Rules
# over all participants (screening, outcomes, paper, provenance) have no group and stay single jobs.
group-components:
  participants: 10
  simulations: 20
