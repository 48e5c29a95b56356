#!/usr/bin/env bash
# Real-Slurm test: run the tiny end-to-end study through `snakemake --profile profiles/slurm` on a private
# single-node Slurm cluster started on this machine, run the same study locally with profiles/default, and
# check that every result file is byte-identical between the two runs.
#
#   tests/cluster/run_slurm_test.sh          (or `make test-cluster`; runs as root, re-runs itself with
#                                             passwordless sudo when started as another user)
#
# Steps: install Debian's slurm-wlm and munge if missing (apt-get update once, apt-get install -y); write a
# single-node slurm.conf for this machine (CPUs and memory as `slurmd -C` measures them) and a private munge
# key into a fresh temporary folder; start munged, slurmctld and slurmd from it (private socket and ports, so
# a system Slurm or munge is neither used nor disturbed); run both workflows; compare; and stop the daemons it
# started, by pid, also when a step fails (trap). The only file written outside the temporary folder is the
# symlink /etc/slurm/slurm.conf -> the temporary slurm.conf, made only when no /etc/slurm/slurm.conf exists and
# removed at exit: the Snakemake job-step plugin strips SLURM_CONF from the environment of its inner `srun`,
# which then only finds the configuration at the default path (on a real cluster it is there already).
#
# Environment: PYTHON (default: .venv/bin/python of this checkout), KEEP_TMP=1 keeps the temporary folder,
# SLURM_TEST_TIMEOUT_S (default 1800: the tiny study runs in both excitation modes) bounds each workflow run,
# SLURM_TEST_PARTICIPANTS (default 2, at most 5) sets the size of the tiny study (participants of one short
# trial each, cut from the committed cohort; 1 = the study of tests/test_workflow.py).
set -euo pipefail

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
PYTHON="${PYTHON:-$REPO/.venv/bin/python}"
SNAKEMAKE="$(dirname "$PYTHON")/snakemake"
TIMEOUT_S="${SLURM_TEST_TIMEOUT_S:-1800}"
N_PARTICIPANTS="${SLURM_TEST_PARTICIPANTS:-2}"
# The checkout's package first, whatever is installed in the environment (also inherited by Slurm jobs).
export PYTHONPATH="$REPO/src${PYTHONPATH:+:$PYTHONPATH}"

log() { printf '[slurm-test %s] %s\n' "$(date -u +%H:%M:%S)" "$*"; }
fail() { log "FAILED: $*"; exit 1; }

if [[ $(id -u) -ne 0 ]]; then   # root is needed to install packages and to run slurmd
    if command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
        exec sudo -n --preserve-env=PYTHON,PYTHONPATH,KEEP_TMP,SLURM_TEST_TIMEOUT_S,SLURM_TEST_PARTICIPANTS "$0" "$@"
    fi
    fail "must run as root (it installs packages and starts slurmd); try: sudo $0"
fi
[[ -x "$PYTHON" && -x "$SNAKEMAKE" ]] || fail "no python/snakemake at $PYTHON (set PYTHON=...)"

T0=$(date +%s)

# --- 1. Packages -------------------------------------------------------------------------------------------
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v sbatch >/dev/null \
    || ! command -v munged >/dev/null; then
    log "installing slurm-wlm and munge (Debian packages)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq slurm-wlm munge >/dev/null
fi
log "$(slurmctld -V), $(munged --version 2>&1 | head -n1)"

# --- 2. Private cluster configuration ----------------------------------------------------------------------
TMP="$(mktemp -d /tmp/emgsim-slurm.XXXXXX)"
STATE="$TMP/slurm"
mkdir -p "$STATE/munge" "$STATE/ctld" "$STATE/spool"
chmod 700 "$STATE/munge"
PIDS=()   # daemons started here, stopped in reverse order
DEFAULT_CONF=/etc/slurm/slurm.conf
LINKED_CONF=0   # 1 once DEFAULT_CONF is our symlink (removed at exit)
MADE_CONF_DIR=0 # 1 if this script created /etc/slurm (removed at exit when empty)

stop_daemons() {
    local rc=$?
    set +e
    if [[ -n "${SLURM_CONF:-}" && -f "${SLURM_CONF}" ]] && ((${#PIDS[@]} > 1)); then
        scancel --quiet --full --user="$(id -un)" 2>/dev/null   # only jobs of this private cluster
        for _ in $(seq 1 30); do [[ -z "$(squeue -h -t R,CG,PD 2>/dev/null)" ]] && break; sleep 0.5; done
    fi
    local i pid
    for ((i = ${#PIDS[@]} - 1; i >= 0; i--)); do
        pid="${PIDS[$i]}"
        if kill -0 "$pid" 2>/dev/null; then
            kill -TERM "$pid"
            for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
            kill -0 "$pid" 2>/dev/null && kill -KILL "$pid"
            wait "$pid" 2>/dev/null
        fi
    done
    if ((LINKED_CONF)) && [[ -L "$DEFAULT_CONF" && "$(readlink "$DEFAULT_CONF")" == "$STATE/slurm.conf" ]]; then
        rm -f "$DEFAULT_CONF"
        ((MADE_CONF_DIR)) && rmdir "$(dirname "$DEFAULT_CONF")" 2>/dev/null
    fi
    if ((rc != 0)); then
        for f in "$STATE"/*.log; do
            [[ -f "$f" ]] && { echo "----- tail of $f"; tail -n 30 "$f"; }
        done
        log "kept $TMP for inspection"
    elif [[ "${KEEP_TMP:-0}" == 1 ]]; then
        log "kept $TMP"
    else
        rm -rf "$TMP"
    fi
    exit "$rc"
}
trap stop_daemons EXIT
trap 'exit 130' INT TERM

free_port() {   # first port >= $1 that nothing listens on
    local port=$1
    while (exec 3<>"/dev/tcp/127.0.0.1/$port") 2>/dev/null; do port=$((port + 1)); done
    echo "$port"
}
CTLD_PORT=$(free_port 16817)
SLURMD_PORT=$(free_port $((CTLD_PORT + 1)))
NODE="$(hostname -s)"
# What slurmd measures on this machine, e.g. "NodeName=vm CPUs=2 ... RealMemory=23998".
HW="$(slurmd -C | head -n1)"
CPUS="$(sed -n 's/.*CPUs=\([0-9]*\).*/\1/p' <<<"$HW")"
MEM_MB="$(sed -n 's/.*RealMemory=\([0-9]*\).*/\1/p' <<<"$HW")"
[[ -n "$CPUS" && -n "$MEM_MB" ]] || fail "could not read CPUs/RealMemory from 'slurmd -C': $HW"

export SLURM_CONF="$STATE/slurm.conf"
cat >"$SLURM_CONF" <<EOF
# Single-node test cluster written by tests/cluster/run_slurm_test.sh (not a production configuration).
ClusterName=emgsimtest
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$STATE/munge/munge.socket
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/spool
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/slurmctld.log
SlurmdLogFile=$STATE/slurmd.log
# No cgroups (containers often lack them): plain process tracking, no task binding.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
# No accounting database: the workflow runs with --slurm-no-account and polls job states with squeue, which
# needs finished jobs to stay visible for a while (MinJobAge, seconds).
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MinJobAge=3600
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=60
InactiveLimit=0
KillWait=10
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM_MB State=UNKNOWN
PartitionName=test Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
# A symlink left by an earlier run of this test that was killed before its exit trap ran (its state folder is
# gone, or no daemon of ours uses it) is ours to remove; anything else is someone's Slurm and is left alone.
if [[ -L "$DEFAULT_CONF" ]]; then
    old=$(readlink "$DEFAULT_CONF")
    if [[ "$old" == */emgsim-slurm.*/slurm.conf ]] && ! pgrep -f -- "$(dirname "$old")" >/dev/null; then
        log "removing a stale $DEFAULT_CONF -> $old left by an interrupted earlier run"
        rm -f "$DEFAULT_CONF"
    fi
fi
if [[ -e "$DEFAULT_CONF" || -L "$DEFAULT_CONF" ]]; then
    fail "$DEFAULT_CONF exists (a system Slurm?); this test starts its own cluster and does not overwrite it"
fi
[[ -d "$(dirname "$DEFAULT_CONF")" ]] || { mkdir -p "$(dirname "$DEFAULT_CONF")"; MADE_CONF_DIR=1; }
ln -s "$STATE/slurm.conf" "$DEFAULT_CONF"
LINKED_CONF=1
log "slurm.conf: node $NODE with $CPUS CPUs and $MEM_MB MB, ports $CTLD_PORT/$SLURMD_PORT, in $STATE"

# --- 3. Daemons ----------------------------------------------------------------------------------------------
dd if=/dev/urandom of="$STATE/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$STATE/munge/munge.key"
munged --foreground --force --socket="$STATE/munge/munge.socket" --key-file="$STATE/munge/munge.key" \
    --pid-file="$STATE/munge/munged.pid" --seed-file="$STATE/munge/munge.seed" \
    --log-file="$STATE/munged.log" >>"$STATE/munged.stdout.log" 2>&1 &
PIDS+=($!)
for _ in $(seq 1 50); do [[ -S "$STATE/munge/munge.socket" ]] && break; sleep 0.2; done
munge --socket="$STATE/munge/munge.socket" -n | unmunge --socket="$STATE/munge/munge.socket" >/dev/null \
    || fail "munged does not answer on $STATE/munge/munge.socket"

slurmctld -D -i -f "$SLURM_CONF" >>"$STATE/slurmctld.stdout.log" 2>&1 &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" >>"$STATE/slurmd.stdout.log" 2>&1 &
PIDS+=($!)
log "started munged, slurmctld, slurmd (pids ${PIDS[*]})"
state=""
for _ in $(seq 1 120); do
    state="$(sinfo -h -n "$NODE" -o %T 2>/dev/null || true)"
    [[ "$state" == idle* ]] && break
    for pid in "${PIDS[@]}"; do kill -0 "$pid" 2>/dev/null || fail "daemon pid $pid exited"; done
    sleep 0.5
done
[[ "$state" == idle* ]] || fail "node $NODE not idle after 60 s (state: '${state:-none}')"
srun -N1 -n1 -t 1 true || fail "a trivial srun job did not run"
log "cluster up: $(sinfo -h -o '%P %a %D %T %c CPUs %m MB')"

# --- 4. The tiny study, twice ------------------------------------------------------------------------------
# Several participants, so that the slurm profile batches them into one group job.
"$PYTHON" "$REPO/tests/cluster/tiny_study.py" --participants "$N_PARTICIPANTS" "$TMP/slurm-run" "$TMP/local-run"

T1=$(date +%s)
log "running the tiny study through --profile profiles/slurm"
(cd "$REPO" && timeout "$TIMEOUT_S" "$SNAKEMAKE" -s "$REPO/Snakefile" --directory "$TMP/slurm-run" \
    --profile profiles/slurm --slurm-no-account --slurm-status-command squeue \
    --slurm-init-seconds-before-status-checks 5 --seconds-between-status-checks 5 \
    --slurm-keep-successful-logs) >"$TMP/slurm-run.log" 2>&1 \
    || { tail -n 60 "$TMP/slurm-run.log"; fail "snakemake --profile profiles/slurm (log: $TMP/slurm-run.log)"; }
T2=$(date +%s)
# Proof that the jobs went through Slurm, not the local executor: the plugin's per-job Slurm logs.
n_slurm_logs=$(find "$TMP/slurm-run/.snakemake/slurm_logs" -name '*.log' 2>/dev/null | wc -l)
((n_slurm_logs > 0)) || fail "no Slurm job logs in $TMP/slurm-run/.snakemake/slurm_logs"
n_jobs=$(grep -c "Job .* has been submitted with SLURM jobid" "$TMP/slurm-run.log" || true)
((n_jobs > 0)) || fail "no job was submitted to Slurm (log: $TMP/slurm-run.log)"
log "slurm run: $((T2 - T1)) s, $n_jobs Slurm job(s) submitted, $n_slurm_logs Slurm job log(s)"
# What each job asked for and used (finished jobs stay visible for MinJobAge seconds).
for id in $(sed -n 's/.*submitted with SLURM jobid \([0-9]*\).*/\1/p' "$TMP/slurm-run.log"); do
    # (a job purged from slurmctld's memory is reported as such, not an error: this listing is informational)
    info="$(scontrol -o show job "$id" 2>/dev/null || echo "JobState=purged_from_slurmctld")"
    log "  job $id: $(grep -oE '(JobName|JobState|NumCPUs|MinMemoryNode|TimeLimit|RunTime)=[^ ]*' <<<"$info" \
        | tr '\n' ' ')"
done

log "running the tiny study locally through --profile profiles/default"
(cd "$REPO" && timeout "$TIMEOUT_S" "$SNAKEMAKE" -s "$REPO/Snakefile" --directory "$TMP/local-run" \
    --profile profiles/default) >"$TMP/local-run.log" 2>&1 \
    || { tail -n 60 "$TMP/local-run.log"; fail "snakemake --profile profiles/default (log: $TMP/local-run.log)"; }
T3=$(date +%s)
log "local run: $((T3 - T2)) s"

# --- 5. Byte-for-byte comparison -----------------------------------------------------------------------------
"$PYTHON" "$REPO/tests/cluster/compare_results.py" "$TMP/slurm-run/results" "$TMP/local-run/results" \
    || fail "Slurm and local results differ"
log "PASSED: Slurm and local results are byte-identical (total $(($(date +%s) - T0)) s)"
