#!/usr/bin/env bash
# Prove on one machine that a sharded SLURM array batch gives exactly the same
# results as one unsharded batch.
#
#   sudo scripts/slurm-local.sh            # run from anywhere inside the repo
#
# What it does:
#   1. installs Debian's slurm-wlm and munge if they are missing (apt-get);
#   2. writes a throw-away one-node slurm.conf (this host, all its CPUs, no
#      accounting, no cgroups) in a temp dir, used through SLURM_CONF, so an
#      existing /etc/slurm is neither read nor touched; it listens on its own
#      ports so a real slurmctld on this host is not disturbed;
#   3. starts munged (unless one already answers), slurmctld and slurmd
#      directly (no systemd needed);
#   4. submits examples/slurm/array.sbatch as a SHARDS-task array for a small
#      batch, and examples/slurm/merge.sbatch with --dependency=afterok;
#   5. waits (bounded) for the merged directory to appear, failing early if
#      the jobs vanish or the dependency can never be satisfied;
#   6. runs the same batch unsharded without SLURM and compares runs.csv and
#      summary.json byte for byte with cmp; prints PASS or FAIL;
#   7. stops every daemon it started (trap on exit).
#
# It needs root (apt-get, slurmd) and takes a minute or so. It is NOT part of
# `cargo test` or CI: run it by hand.
#
# Environment knobs:
#   SHARDS (3)  ARRAY_FIRST (1; 0 tests --array=0-(SHARDS-1))  RUNS (6)  SCENARIO (paper)
#   BATCH_ARGS ("--set map.width=300 --set map.height=300 --set uavs.resource=800")
#   SWARMSEARCH (target/release/swarmsearch, built if missing)
#   WAIT_TIMEOUT (600 s for the jobs)  KEEP (non-empty: keep the temp dir on PASS)
#   CTLD_PORT (16817)  SLURMD_PORT (16818)

set -euo pipefail

SHARDS="${SHARDS:-3}"
ARRAY_FIRST="${ARRAY_FIRST:-1}"   # 0 submits --array=0-(SHARDS-1) instead of 1-SHARDS
RUNS="${RUNS:-6}"
SCENARIO="${SCENARIO:-paper}"
BATCH_ARGS="${BATCH_ARGS:---set map.width=300 --set map.height=300 --set uavs.resource=800}"
WAIT_TIMEOUT="${WAIT_TIMEOUT:-600}"
CTLD_PORT="${CTLD_PORT:-16817}"
SLURMD_PORT="${SLURMD_PORT:-16818}"

# These are this script's own knobs: keep them out of the jobs' environment
# (array.sbatch reads SHARDS with another meaning).
export -n SHARDS ARRAY_FIRST RUNS SCENARIO BATCH_ARGS WAIT_TIMEOUT CTLD_PORT SLURMD_PORT 2>/dev/null || true

REPO="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
say() { printf '[slurm-local] %s\n' "$*"; }
die() { printf '[slurm-local] FAIL: %s\n' "$*" >&2; exit 1; }

[ "$(id -u)" -eq 0 ] || die "run as root (it installs packages and runs slurmd)"

# --- 1. packages --------------------------------------------------------------
need_install=0
for cmd in munged munge unmunge slurmctld slurmd sbatch squeue sinfo scontrol; do
    command -v "$cmd" >/dev/null 2>&1 || need_install=1
done
if [ "$need_install" -eq 1 ]; then
    say "installing slurm-wlm and munge with apt-get"
    export DEBIAN_FRONTEND=noninteractive
    timeout 600 apt-get update -q >/dev/null || die "apt-get update failed"
    timeout 900 apt-get install -y -q slurm-wlm munge >/dev/null || die "apt-get install slurm-wlm munge failed"
fi
say "$(slurmctld -V), $(munged --version 2>&1 | head -n1)"

# --- the binary ------------------------------------------------------------------
if [ -z "${SWARMSEARCH:-}" ]; then
    SWARMSEARCH="$REPO/target/release/swarmsearch"
    if [ ! -x "$SWARMSEARCH" ]; then
        say "building $SWARMSEARCH"
        (cd "$REPO" && timeout 1800 cargo build --release --quiet) || die "cargo build --release failed"
    fi
fi
[ -x "$SWARMSEARCH" ] || die "no executable swarmsearch at $SWARMSEARCH"
export SWARMSEARCH

# --- 2. configuration --------------------------------------------------------------
WORK="$(mktemp -d /tmp/slurm-local.XXXXXX)"
HOST="$(hostname -s)"
NCPU="$(nproc)"
mkdir -p "$WORK"/{state,spool,log,submit,results}
export SLURM_CONF="$WORK/slurm.conf"
cat >"$SLURM_CONF" <<EOF
# one-node throw-away cluster written by scripts/slurm-local.sh
ClusterName=local
SlurmctldHost=$HOST
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/log/slurmctld.log
SlurmdLogFile=$WORK/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
MinJobAge=600
NodeName=$HOST CPUs=$NCPU State=UNKNOWN
PartitionName=local Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
say "work dir $WORK, node $HOST with $NCPU CPU(s), SLURM_CONF=$SLURM_CONF"

# --- 3. daemons ------------------------------------------------------------------------
MUNGED_STARTED=0 CTLD_PID="" SLURMD_PID="" RESULT="FAIL"
cleanup() {
    local rc=$?
    set +e
    [ -n "$SLURMD_PID" ] && kill "$SLURMD_PID" 2>/dev/null
    [ -n "$CTLD_PID" ] && kill "$CTLD_PID" 2>/dev/null
    for pid in $SLURMD_PID $CTLD_PID; do
        for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
        kill -0 "$pid" 2>/dev/null && kill -9 "$pid" 2>/dev/null
    done
    if [ "$MUNGED_STARTED" -eq 1 ]; then
        runuser -u munge -- munged --stop >/dev/null 2>&1 || munged --stop >/dev/null 2>&1
    fi
    say "daemons stopped"
    if [ "$RESULT" = PASS ] && [ -z "${KEEP:-}" ]; then
        rm -rf "$WORK"
    else
        say "logs and results kept in $WORK"
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    say "munged already running, reusing it"
else
    if [ ! -s /etc/munge/munge.key ]; then
        say "creating /etc/munge/munge.key"
        mkdir -p /etc/munge
        if command -v mungekey >/dev/null 2>&1; then mungekey --create --force >/dev/null
        else dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none; fi
        chown munge:munge /etc/munge/munge.key 2>/dev/null || true
        chmod 400 /etc/munge/munge.key
    fi
    mkdir -p /run/munge /var/lib/munge /var/log/munge
    chown munge:munge /run/munge /var/lib/munge /var/log/munge 2>/dev/null || true
    say "starting munged"
    # Debian runs munged as the munge user; fall back to root with --force.
    runuser -u munge -- munged 2>"$WORK/log/munged.err" \
        || munged --force 2>>"$WORK/log/munged.err" \
        || die "munged did not start: $(cat "$WORK/log/munged.err")"
    MUNGED_STARTED=1
    for _ in $(seq 50); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.2; done
    munge -n | unmunge >/dev/null || die "munge credentials do not round-trip"
fi

say "starting slurmctld and slurmd"
slurmctld -D -f "$SLURM_CONF" >"$WORK/log/slurmctld.stdout" 2>&1 &
CTLD_PID=$!
for _ in $(seq 100); do timeout 5 scontrol ping 2>/dev/null | grep -q 'is UP' && break; sleep 0.3; done
timeout 5 scontrol ping 2>/dev/null | grep -q 'is UP' \
    || die "slurmctld is not answering; see $WORK/log/slurmctld.log: $(tail -n 5 "$WORK/log/slurmctld.log" 2>/dev/null)"
slurmd -D -f "$SLURM_CONF" >"$WORK/log/slurmd.stdout" 2>&1 &
SLURMD_PID=$!

# wait (bounded) for the node to become usable
state=""
for i in $(seq 120); do
    kill -0 "$SLURMD_PID" 2>/dev/null || die "slurmd exited; see $WORK/log/slurmd.log: $(tail -n 5 "$WORK/log/slurmd.log" 2>/dev/null)"
    state="$(timeout 5 sinfo -h -n "$HOST" -o %T 2>/dev/null | head -n1 || true)"
    case "$state" in
        idle*|mixed*|allocated*) break ;;
        down*|drain*) [ $((i % 10)) -eq 0 ] && timeout 5 scontrol update nodename="$HOST" state=resume 2>/dev/null || true ;;
    esac
    sleep 0.5
done
case "$state" in
    idle*|mixed*|allocated*) say "node $HOST is $state" ;;
    *) die "node $HOST never became idle (state '$state'); see $WORK/log/slurmd.log and slurmctld.log" ;;
esac

# --- 4. submit ------------------------------------------------------------------------
OUT="$WORK/results/slurm"
export SCENARIO RUNS BATCH_ARGS OUT
export MERGED="$OUT/merged"
cd "$WORK/submit"
say "submitting: $SHARDS-task array (--array=$ARRAY_FIRST-$((ARRAY_FIRST + SHARDS - 1))), $SCENARIO, $RUNS worlds, $BATCH_ARGS"
JOBID="$(timeout 30 sbatch --parsable --array="$ARRAY_FIRST-$((ARRAY_FIRST + SHARDS - 1))" --cpus-per-task=1 --time=00:20:00 \
            "$REPO/examples/slurm/array.sbatch")" || die "sbatch of array.sbatch failed"
JOBID="${JOBID%%;*}"
MJOB="$(timeout 30 sbatch --parsable --dependency="afterok:$JOBID" "$REPO/examples/slurm/merge.sbatch")" \
    || die "sbatch of merge.sbatch failed"
MJOB="${MJOB%%;*}"
say "array job $JOBID, merge job $MJOB (afterok:$JOBID)"

# --- 5. wait for the merged directory (no accounting: watch squeue and the files) --------
show_logs() {
    for f in "$WORK"/submit/slurm-*.out; do
        [ -e "$f" ] || continue
        echo "----- $(basename "$f")"; tail -n 15 "$f"
    done >&2
    echo "----- slurmctld.log (tail)" >&2; tail -n 15 "$WORK/log/slurmctld.log" >&2 || true
}
start=$SECONDS last=""
while [ ! -f "$MERGED/summary.json" ]; do
    if [ $((SECONDS - start)) -ge "$WAIT_TIMEOUT" ]; then
        show_logs; die "timed out after ${WAIT_TIMEOUT}s waiting for $MERGED"
    fi
    q="$(timeout 10 squeue -h -o '%i %T %r' 2>/dev/null || true)"
    if grep -q 'DependencyNeverSatisfied' <<<"$q"; then
        show_logs; die "an array task failed, so the merge job can never run"
    fi
    if [ -z "$q" ] && [ ! -f "$MERGED/summary.json" ]; then
        sleep 1   # the merge may have just finished renaming into place
        [ -f "$MERGED/summary.json" ] && break
        show_logs; die "all jobs left the queue but $MERGED/summary.json is missing"
    fi
    now="$(tr '\n' ' ' <<<"$q")"
    [ "$now" != "$last" ] && say "queue: $now"
    last="$now"
    sleep 1
done
say "jobs done after $((SECONDS - start))s"
for d in "$OUT"/shard-*; do
    worlds="$(tail -n +2 "$d/runs.csv" | cut -d, -f1 | sort -un | tr '\n' ' ')"
    say "  $(basename "$d"): $(($(wc -l <"$d/runs.csv") - 1)) runs, worlds ${worlds% }"
done
for f in "$WORK"/submit/slurm-*.out; do say "  $(basename "$f"): $(head -n1 "$f")"; done

# --- 6. the same batch without SLURM, unsharded ------------------------------------------
LOCAL="$WORK/results/local"
say "running the same batch locally, unsharded"
# shellcheck disable=SC2086
env -u SLURM_ARRAY_TASK_ID -u SLURM_ARRAY_TASK_COUNT -u SLURM_ARRAY_TASK_MIN \
    timeout 1800 "$SWARMSEARCH" batch "$SCENARIO" --runs "$RUNS" $BATCH_ARGS \
    --out "$LOCAL" --no-report >"$WORK/log/local.out" 2>&1 \
    || { tail -n 20 "$WORK/log/local.out" >&2; die "local batch failed"; }

ok=1
for f in runs.csv summary.json; do
    if cmp "$MERGED/$f" "$LOCAL/$f"; then
        say "cmp $f: identical ($(wc -c <"$LOCAL/$f") bytes)"
    else
        say "cmp $f: DIFFERENT"; ok=0
    fi
done
if [ "$ok" -eq 1 ]; then
    RESULT=PASS
    say "PASS: $SHARDS SLURM array shards merged == one unsharded batch ($RUNS worlds)"
else
    say "FAIL: merged SLURM shards differ from the unsharded batch"
    exit 1
fi
