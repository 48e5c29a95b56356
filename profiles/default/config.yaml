# Workflow profile: Snakemake loads profiles/default/ automatically for every run of this workflow (plain
# `snakemake`, `snakemake --cores 2`, and also on top of `--profile profiles/slurm`, where its keys win per
# key). It holds only how to run, the same on every machine; what each rule needs (threads, memory, time,
# and its group for cluster batching) is declared in the rule itself (workflow/rules/*.smk), so a new rule or
# a new scenario family brings its own. Site- and executor-specific settings (executor, jobs, account,
# partition, default resources of the scheduler, group sizes) live in profiles/slurm/ (or your site's copy).
# Runtime settings only; scientific parameters live in config/config.yaml.
cores: 2                      # local: cores used at once. On Slurm: the width (CPUs) of one group job,
                              # whose member jobs then run at most 2 at a time inside the allocation.
rerun-incomplete: true        # redo outputs left incomplete by an interrupted run
printshellcmds: true
show-failed-logs: true        # print the log: file of a failed job
