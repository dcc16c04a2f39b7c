#!/usr/bin/env bash
# interplay experiment --slurm on a real one-node Slurm cluster (munge, slurmctld, slurmd on
# loopback, no systemd; ../shared/SLURM.md), against the same experiment run locally: the tables
# must be equal. Skipped (exit 77) where Slurm is not installed or we are not root.
set -u
bin="$(realpath "$1")"
cd "$(dirname "$0")/../.."
skip() { echo "SKIP: $*"; exit 77; }
for t in slurmctld slurmd sbatch squeue munged mungekey; do
  command -v "$t" >/dev/null 2>&1 || [ -x "/usr/sbin/$t" ] || skip "$t is not installed (scripts/setup installs slurmctld slurmd slurm-client munge)"
done
[ "$(id -u)" -eq 0 ] || skip "starting munge and slurm daemons needs root"
W=$(mktemp -d -t interplay-slurm.XXXXXX)
mkdir -p "$W"/{state,spool,log,run}
chmod 755 "$W"
node=$(hostname -s)
getent hosts "$node" >/dev/null || echo "127.0.0.1 $node" >>/etc/hosts
munge_started=0
stop() {
  for d in slurmd slurmctld; do
    [ -s "$W/run/$d.pid" ] || continue
    p=$(cat "$W/run/$d.pid")
    kill "$p" 2>/dev/null || true
    for _ in $(seq 100); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
  done
  [ "$munge_started" = 1 ] && kill "$(cat /run/munge/munged.pid)" 2>/dev/null
  rm -rf "$W"
}
trap stop EXIT
install -d -o munge -g munge -m 0755 /run/munge
install -d -o munge -g munge -m 0700 /etc/munge /var/log/munge
[ -s /etc/munge/munge.key ] || runuser -u munge -- mungekey --create >/dev/null 2>&1
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
  runuser -u munge -- /usr/sbin/munged && munge_started=1
fi
for _ in $(seq 50); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.1; done
munge -n 2>/dev/null | unmunge >/dev/null 2>&1 || skip "munge does not answer"
hw=$(/usr/sbin/slurmd -C | head -1 | sed 's/ RealMemory=[0-9]*//')
cat >"$W/slurm.conf" <<CONF
ClusterName=interplay
SlurmctldHost=localhost
SlurmUser=root
AuthType=auth/munge
CommunicationParameters=NoCtldInAddrAny,NoInAddrAny
StateSaveLocation=$W/state
SlurmdSpoolDir=$W/spool
SlurmctldPidFile=$W/run/slurmctld.pid
SlurmdPidFile=$W/run/slurmd.pid
SlurmctldLogFile=$W/log/slurmctld.log
SlurmdLogFile=$W/log/slurmd.log
MailProg=/bin/true
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerParameters=batch_sched_delay=0
ReturnToService=2
InactiveLimit=0
$hw NodeAddr=127.0.0.1 RealMemory=1000 State=UNKNOWN
PartitionName=interplay Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$W/slurm.conf"
/usr/sbin/slurmctld -f "$SLURM_CONF" && /usr/sbin/slurmd -f "$SLURM_CONF" || skip "the slurm daemons did not start"
for _ in $(seq 150); do sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)' && break; sleep 0.2; done
sinfo -h -o %t 2>/dev/null | grep -qE '^(idle|mix|alloc)' || skip "the node did not come up: $(tail -n 3 "$W"/log/*.log)"
out="$W/slurm-run"
"$bin" experiment tests/app/experiment-tiny.yaml -o "$out" --slurm || { echo "FAIL --slurm"; exit 1; }
deadline=$((SECONDS + 600))
until [ -s "$out/table2.json" ] || [ $SECONDS -gt $deadline ]; do sleep 0.5; done
while squeue -h 2>/dev/null | grep -q . && [ $SECONDS -le $deadline ]; do sleep 0.5; done
if [ ! -s "$out/table1.json" ] || [ ! -s "$out/table2.json" ]; then
  echo "FAIL: the Slurm run wrote no tables"
  tail -n 20 "$out"/logs/slurm-*.log 2>/dev/null
  exit 1
fi
"$bin" experiment tests/app/experiment-tiny.yaml -o "$W/local-run" >/dev/null 2>&1 || { echo "FAIL the local run"; exit 1; }
for t in table1.json table2.json table1.md table2.md; do
  cmp -s "$out/$t" "$W/local-run/$t" || { echo "FAIL $t differs between the Slurm and the local run"; diff "$out/$t" "$W/local-run/$t" | head; exit 1; }
done
echo "ok   the experiment on a one-node Slurm cluster equals the local run ($(ls "$out"/logs/slurm-*.log | wc -l) Slurm task logs)"
