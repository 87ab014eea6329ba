#!/usr/bin/env bash
# End-to-end check of the cluster path on a single-node SLURM: a reduced tau sweep submitted as
# a job array (experiments/slurm/sweep.sbatch), merged, and compared dataset by dataset with a
# local `--jobs 2` run of the same experiment. Exits non-zero on any mismatch or failure.
#
# Needs root. Installs Debian's slurm-wlm and munge when missing, starts munged, slurmctld and
# slurmd in the foreground (their pids recorded) with a generated slurm.conf under a scratch
# folder (docs/model.md §5 notes), and shuts everything down from an EXIT trap.
#
# Environment: SPIKENAV (binary; default target/release/spikenav of this repo),
# SHARDS (array size, default 3), SPIKENAV_ARGS (default "--seeds 2 --trials 5 --model rate --fixed-eta": tau_sweep.toml
# is tuned, and a tuned sweep needs two submissions, README "Learning rate as a tuned quantity"),
# SCRATCH (default a fresh folder under /tmp; removed at exit unless KEEP_SCRATCH=1).
set -euo pipefail

REPO=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
SPIKENAV=${SPIKENAV:-$REPO/target/release/spikenav}
SHARDS=${SHARDS:-3}
SPIKENAV_ARGS=${SPIKENAV_ARGS:---seeds 2 --trials 5 --model rate --fixed-eta}
EXPERIMENT=$REPO/experiments/tau_sweep.toml
SCRATCH=${SCRATCH:-$(mktemp -d /tmp/spikenav-slurm.XXXXXX)}
mkdir -p "$SCRATCH"
# Ports away from the defaults (6817/6818) so that a site's own SLURM is not disturbed.
CTLD_PORT=${CTLD_PORT:-16817}
SLURMD_PORT=${SLURMD_PORT:-16818}
READY_TIMEOUT_S=60
JOB_TIMEOUT_S=600

log() { echo "[slurm-test $(date +%T)] $*"; }
die() { log "FAIL: $*"; exit 1; }

[ -x "$SPIKENAV" ] || die "no spikenav binary at $SPIKENAV (cargo build --release, or set SPIKENAV)"
[ "$(id -u)" = 0 ] || die "must run as root (installs packages, starts munged as user munge)"

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
    log "installing slurm-wlm and munge"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
fi

PIDS=()
cleanup() {
    local rc=$?
    set +e
    if [ -n "${SLURM_CONF:-}" ] && [ -f "$SLURM_CONF" ]; then
        scontrol shutdown >/dev/null 2>&1
    fi
    for pid in "${PIDS[@]}"; do
        kill "$pid" 2>/dev/null
    done
    for pid in "${PIDS[@]}"; do
        # Wait for our own daemons only (each was started from this shell).
        for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
        kill -9 "$pid" 2>/dev/null
    done
    if [ $rc -ne 0 ]; then
        for f in "$SCRATCH"/*.log "$SCRATCH"/slurm-*.out; do
            [ -f "$f" ] && { echo "---- $f"; tail -n 30 "$f"; }
        done
    fi
    [ "${KEEP_SCRATCH:-0}" = 1 ] || rm -rf "$SCRATCH"
    exit $rc
}
trap cleanup EXIT

# --- munge -------------------------------------------------------------------------------
if [ ! -s /etc/munge/munge.key ]; then
    log "creating /etc/munge/munge.key"
    mkdir -p /etc/munge
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
fi
chown munge:munge /etc/munge/munge.key
chmod 0400 /etc/munge/munge.key
mkdir -p /run/munge /var/lib/munge /var/log/munge
chown munge:munge /run/munge /var/lib/munge /var/log/munge
chmod 0755 /run/munge
if munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1; then
    log "munged already running; using it"
else
    setpriv --reuid=munge --regid=munge --init-groups munged --foreground --force >"$SCRATCH/munged.log" 2>&1 &
    PIDS+=($!)
    for _ in $(seq 50); do munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.1; done
    munge -n </dev/null | unmunge >/dev/null || die "munged did not start"
fi

# --- slurm.conf --------------------------------------------------------------------------
NODE=$(hostname -s)
mkdir -p "$SCRATCH/state" "$SCRATCH/spool"
export SLURM_CONF=$SCRATCH/slurm.conf
cat >"$SLURM_CONF" <<CONF
ClusterName=spikenavtest
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MailProg=/bin/true
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
StateSaveLocation=$SCRATCH/state
SlurmdSpoolDir=$SCRATCH/spool
SlurmctldPidFile=$SCRATCH/slurmctld.pid
SlurmdPidFile=$SCRATCH/slurmd.pid
SlurmctldLogFile=$SCRATCH/slurmctld.log
SlurmdLogFile=$SCRATCH/slurmd.log
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
CONF

slurmctld -D -i >"$SCRATCH/slurmctld.out" 2>&1 &
PIDS+=($!)
slurmd -D -N "$NODE" >"$SCRATCH/slurmd.out" 2>&1 &
PIDS+=($!)

log "waiting for node $NODE to be idle"
t0=$SECONDS
until sinfo -h -n "$NODE" -o %t 2>/dev/null | grep -q '^idle'; do
    (( SECONDS - t0 < READY_TIMEOUT_S )) || die "node not idle after ${READY_TIMEOUT_S}s: $(sinfo 2>&1)"
    sleep 0.5
done

# --- the sweep on SLURM, and locally ------------------------------------------------------
OUT_SLURM=$SCRATCH/tau_sweep_slurm
OUT_LOCAL=$SCRATCH/tau_sweep_local
log "sbatch --array=0-$((SHARDS - 1)) ($SPIKENAV_ARGS)"
cd "$REPO"
timeout "$JOB_TIMEOUT_S" sbatch --wait --array=0-$((SHARDS - 1)) --output="$SCRATCH/slurm-%A_%a.out" \
    --export=ALL,EXPERIMENT="$EXPERIMENT",OUT="$OUT_SLURM",SPIKENAV="$SPIKENAV",SPIKENAV_ARGS="$SPIKENAV_ARGS" \
    "$REPO/experiments/slurm/sweep.sbatch" || die "array job failed"
for f in "$SCRATCH"/slurm-*.out; do grep -q "shard [0-9]*/$SHARDS" "$f" || die "$f: not a shard of $SHARDS"; done
[ ! -e "$OUT_SLURM/summary.h5" ] || die "a shard wrote the summary"

log "merging"
"$SPIKENAV" merge "$OUT_SLURM"
log "local run with --jobs 2"
# shellcheck disable=SC2086
"$SPIKENAV" experiment "$EXPERIMENT" --out "$OUT_LOCAL" --jobs 2 $SPIKENAV_ARGS >/dev/null
"$SPIKENAV" compare-summaries "$OUT_SLURM/summary.h5" "$OUT_LOCAL/summary.h5" || die "SLURM and local summaries differ"
log "PASS: $SHARDS array tasks + merge == local --jobs 2"
