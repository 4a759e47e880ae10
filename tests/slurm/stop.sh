#!/usr/bin/env bash
# Stops the daemons tests/slurm/start.sh started, and only those: by the pids in their pid
# files under $STATE, each checked to be that daemon (its command line names our state
# folder or configuration) before it is signalled.
#
# `stop.sh --check` stops nothing and exits 0 when all three are up.
set -uo pipefail
STATE="${AOR_SLURM_STATE:-/run/aor-campaign-slurm-test}"

# The pid in pid file $1 if that process runs program $2 with an argument naming $STATE.
ours() {
    local pid
    pid="$(cat "$1" 2>/dev/null)" || return 1
    [ -n "$pid" ] && [ -r "/proc/$pid/cmdline" ] || return 1
    local cmd
    cmd="$(tr '\0' ' ' <"/proc/$pid/cmdline")"
    case "$cmd" in
        *"$2"*"$STATE"*) echo "$pid" ;;
        *) return 1 ;;
    esac
}

daemons=("$STATE/slurmd.pid slurmd" "$STATE/slurmctld.pid slurmctld" "$STATE/munge/munged.pid munged")

if [ "${1:-}" = --check ]; then
    for d in "${daemons[@]}"; do
        set -- $d
        ours "$1" "$2" >/dev/null || exit 1
    done
    exit 0
fi

for d in "${daemons[@]}"; do
    set -- $d
    pid="$(ours "$1" "$2")" || continue
    kill -TERM "$pid" 2>/dev/null
    for _ in $(seq 1 50); do
        kill -0 "$pid" 2>/dev/null || break
        sleep 0.1
    done
    kill -0 "$pid" 2>/dev/null && kill -KILL "$pid" 2>/dev/null
    echo "stopped $2 (pid $pid)" >&2
    rm -f "$1"
done
exit 0
