#!/usr/bin/env bash
# The tiny sweep of sweep.sh submitted through Snakemake's SLURM support (generic cluster
# submission with sbatch, the profile in workflow/slurm) to a one-node SLURM brought up here
# on localhost: munged with a fresh key, slurmctld and slurmd with a private configuration,
# state and spool folder, ports and socket (nothing of the machine's own set-up is touched).
# Checks that every run went through SLURM and that the collected CSV is right.
# Skips (exit 77) only where SLURM cannot run: not root, or the Debian packages missing.
# usage: slurm.sh BUILD_DIR SOURCE_DIR
set -u
TH_TMP=/var/tmp/vmflow-slurm.XXXXXX
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
B=$1 S=$(cd "$2" && pwd) V=$(cd "$1" && pwd)/vmflow
command -v snakemake >/dev/null || skip "snakemake not installed (apt-get install snakemake)"
for c in slurmctld slurmd munged sbatch sinfo squeue; do
	command -v $c >/dev/null || [ -x /usr/sbin/$c ] ||
		skip "$c not found (apt-get install slurmctld slurmd slurm-client munge; make deps does it)"
done
[ "$(id -u)" = 0 ] || skip "bringing up slurmctld/slurmd needs root (run the tests as root, as CI does)"
PATH=$PATH:/usr/sbin
chmod 700 "$T"
pids=()
cleanup() {
	for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done
	# (each daemon ends before T, its state and spool, is removed: -9 only to one that
	# has not in 30 s)
	local end=$((SECONDS + 30)) p
	for p in "${pids[@]}"; do
		while th_alive "$p" && [ $SECONDS -lt $end ]; do sleep 0.1; done
		kill -9 "$p" 2>/dev/null
	done
}
logs() { for f in "$T"/*.log; do echo "== $f"; tail -15 "$f"; done; }

# munge: a key of our own, the socket in our folder
mkdir -p "$T/munge" "$T/state" "$T/spool" "$T/work"
chmod 700 "$T/munge"
dd if=/dev/urandom of="$T/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$T/munge/munge.key"
SOCK=$T/munge/munge.sock
munged -f --key-file="$T/munge/munge.key" --socket="$SOCK" --pid-file="$T/munge/munged.pid" \
	--log-file="$T/munged.log" --seed-file="$T/munge/seed" >"$T/munged.out" 2>&1 ||
	skip "munged does not start here: $(tail -2 "$T/munged.out" "$T/munged.log" 2>/dev/null | tr '\n' ' ')"
pids+=("$(cat "$T/munge/munged.pid")")

# slurm: one node with this machine's cores and most of its memory
H=$(hostname -s)
CPUS=$(nproc)
MEM=$(($(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 * 8 / 10))
PORT=$((20000 + RANDOM % 20000))
cat >"$T/slurm.conf" <<CONF
ClusterName=vmflowtest
SlurmctldHost=$H(127.0.0.1)
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCK
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
SchedulerType=sched/backfill
NodeName=$H NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=test Nodes=$H Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$T/slurm.conf
slurmctld -f "$SLURM_CONF" -D >"$T/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -f "$SLURM_CONF" -D -N "$H" >"$T/slurmd.out" 2>&1 &
pids+=($!)
# (a deadline for a loaded runner: slurmctld and slurmd register in seconds when quiet)
up=0 end=$((SECONDS + 180))
while [ $SECONDS -lt $end ]; do
	st=$(sinfo -h -N -o %t 2>/dev/null | head -1)
	case "$st" in idle* | mix* | alloc*) up=1; break ;; esac
	sleep 0.5
done
if [ $up = 0 ]; then
	logs
	skip "the one-node SLURM did not come up in 180 s (node state '${st:-none}'; logs above)"
fi
ok

# the tiny sweep, through sbatch
# the shared fixture, its base made absolute for this scratch copy
TINY=$T/tiny.yaml
sed "s#^base: .*#base: $S/configs/channel_internal.yaml#" "$S/tests/data/tiny_sweep.yaml" >"$TINY"
"$V" sweep expand "$TINY" -o "$T/sw" >"$T/expand.log" 2>&1 && ok || bad "expand"
(cd "$T/work" && timeout 600 snakemake -s "$S/workflow/Snakefile" --profile "$S/workflow/slurm" \
	--config sweep="$T/sw" vmflow="$V" minutes=5 mem_mb=200 --latency-wait 5 -j 4 \
	>"$T/snake.log" 2>&1) && ok || { bad "snakemake through SLURM"; logs; }
n=$(ls "$T"/work/slurm-*.out 2>/dev/null | wc -l)
[ "$n" -ge 4 ] && ok || bad "expected the 4 runs as SLURM jobs, found $n job outputs"
grep -q "sched: Allocate JobId\|Allocate JobId" "$T/slurmctld.log" && ok || bad "slurmctld allocated no job"
python3 - "$T/sw/results.csv" <<'PY' && ok || bad "results.csv"
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 4, len(rows)
for r in rows:
    assert r["status"] == "finished", r
    float(r["v_bar"]); float(r["msd_beta"])
assert len({(r["forces.1.zeta"], r["seed"]) for r in rows}) == 4
PY
finish
