#!/usr/bin/env bash
# Starts a single-node Slurm for the tests, from nothing: installs the Debian packages if
# they are missing, then its own munged (own key and socket), slurmctld and slurmd, each
# with a pid file under $STATE, on their own ports and configuration (nothing in /etc is
# changed, and another Slurm on this machine is left alone).
#
# Idempotent: when the daemons of an earlier run of this script are still up and answer,
# they are reused; anything else of ours (half started, not answering) is stopped by pid
# and started fresh.
#
# Prints SLURM_CONF=<path> on stdout and exits 0 when the node is idle; exits 77 with
# "cannot start Slurm: <why>" on stderr when Slurm cannot be installed or started here.
set -uo pipefail
STATE="${AOR_SLURM_STATE:-/run/aor-campaign-slurm-test}"
HERE="$(cd "$(dirname "$0")" && pwd)"
CONF="$STATE/slurm.conf"
CTLD_PORT="${AOR_SLURM_CTLD_PORT:-16817}"
SLURMD_PORT="${AOR_SLURM_SLURMD_PORT:-16818}"

skip() { echo "cannot start Slurm: $*" >&2; exit 77; }

[ "$(id -u)" = 0 ] || skip "the test's Slurm needs root (running as $(id -un))"

have_all() {
    command -v slurmctld >/dev/null && command -v slurmd >/dev/null \
        && command -v sbatch >/dev/null && command -v munged >/dev/null
}
if ! have_all; then
    command -v apt-get >/dev/null || skip "Slurm is not installed and there is no apt-get"
    export DEBIAN_FRONTEND=noninteractive
    pkgs=(slurmctld slurmd slurm-client munge)
    echo "installing ${pkgs[*]} (apt-get)" >&2
    if ! apt-get install -y -q --no-install-recommends "${pkgs[@]}" >"$STATE.apt.log" 2>&1; then
        apt-get update -q >>"$STATE.apt.log" 2>&1
        apt-get install -y -q --no-install-recommends "${pkgs[@]}" >>"$STATE.apt.log" 2>&1 \
            || skip "apt-get install ${pkgs[*]} failed: $(tail -n 2 "$STATE.apt.log" | tr '\n' ' ')"
    fi
    have_all || skip "the packages installed but slurmctld, slurmd, sbatch or munged is missing"
fi

export SLURM_CONF="$CONF"

answering() {
    [ "$(timeout 5 sinfo -h -o %T 2>/dev/null | head -n 1)" = idle ]
}

# Ours still up from an earlier run: reuse it.
if "$HERE/stop.sh" --check 2>/dev/null && answering; then
    echo "reusing the test Slurm started earlier (pids in $STATE)" >&2
    echo "SLURM_CONF=$CONF"
    exit 0
fi
"$HERE/stop.sh" >/dev/null 2>&1
rm -rf "$STATE"
mkdir -p "$STATE/ctld" "$STATE/d" "$STATE/munge" "$STATE/munge-socket" || skip "cannot create $STATE"

# munged, as the munge user, with its own key and socket.
id munge >/dev/null 2>&1 || skip "there is no munge user"
dd if=/dev/urandom of="$STATE/munge/munge.key" bs=1024 count=1 status=none
chown -R munge:munge "$STATE/munge" "$STATE/munge-socket"
chmod 700 "$STATE/munge"
chmod 755 "$STATE/munge-socket"
chmod 400 "$STATE/munge/munge.key"
SOCKET="$STATE/munge-socket/munge.socket"
runuser -u munge -- "$(command -v munged)" --socket="$SOCKET" \
    --key-file="$STATE/munge/munge.key" --pid-file="$STATE/munge/munged.pid" \
    --log-file="$STATE/munge/munged.log" --seed-file="$STATE/munge/munged.seed" \
    || skip "munged did not start: $(tail -n 2 "$STATE/munge/munged.log" 2>/dev/null | tr '\n' ' ')"

NODE="$(hostname -s)"
CPUS="$(nproc)"
cat >"$CONF" <<CONF
# Written by tests/slurm/start.sh: a single-node Slurm for aor-campaign's tests.
ClusterName=aortest
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=cred_expire=5,socket=$SOCKET
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerParameters=batch_sched_delay=0,sched_interval=2,bf_interval=2
SlurmdParameters=config_overrides
ReturnToService=2
MailProg=/bin/true
MinJobAge=30
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/d
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/slurmctld.log
SlurmdLogFile=$STATE/slurmd.log
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/filetxt
JobCompLoc=$STATE/jobcomp.log
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=1024 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF

slurmctld -c -f "$CONF" || skip "slurmctld did not start: $(tail -n 3 "$STATE/slurmctld.log" 2>/dev/null | tr '\n' ' ')"
slurmd -c -f "$CONF" || { "$HERE/stop.sh" >/dev/null 2>&1; skip "slurmd did not start: $(tail -n 3 "$STATE/slurmd.log" 2>/dev/null | tr '\n' ' ')"; }

for _ in $(seq 1 60); do
    if "$HERE/stop.sh" --check && answering; then
        echo "started munged, slurmctld and slurmd (pids in $STATE)" >&2
        echo "SLURM_CONF=$CONF"
        exit 0
    fi
    sleep 0.5
done
why="the node is not idle after 30 s: $(sinfo -h -o '%T %E' 2>&1 | head -n 1); $(tail -n 3 "$STATE/slurmctld.log" 2>/dev/null | tr '\n' ' ')"
"$HERE/stop.sh" >/dev/null 2>&1
skip "$why"
