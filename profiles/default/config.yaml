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
# Snakemake 9.27's scheduler re-evaluates every `timespan` of this rate limit after each of its passes, and
# each pass also starts a new timer: the timers pile up with every finished job (a 95-job study ran ~10,000
# job selections, each stat-ing the ready jobs' inputs). A 5 s timespan makes them 5x rarer (paired: the
# Snakemake process 43-50 -> 36 CPU-s per study; docs/notes/speed.md); jobs still start as soon as one
# finishes. 1000 submissions per 5 s is no limit locally and above profiles/slurm's `jobs`. The Snakefile
# cancels the timers left at the end (emgsim.startup.cancel_pending_timers).
max-jobs-per-timespan: "1000/5s"
