#!/usr/bin/env bash
# A one-node Slurm on this host for the sweep test, from Debian's packages (munge, slurmctld, slurmd):
#   tests/support/slurm-localhost.sh start DIR   -> writes DIR/env (SLURM_CONF=...), returns 0 once sinfo
#                                                answers and the node is idle (within 60 s), else 1
#   tests/support/slurm-localhost.sh stop DIR    -> stops the three daemons it started (by their pid files)
#                                                and waits until they have exited
# Everything lives in DIR (configuration, sockets, state, logs); nothing under /etc is changed. The daemons
# run as the current user (root in CI containers: munged needs --force there).
set -euo pipefail
action=$1 dir=$(mkdir -p "$2" && cd "$2" && pwd)
# Stops the daemons started here and waits until they are gone (slurmctld saves its state on the way out:
# the folder must not be removed before), at most 10 s each before SIGKILL.
stop() {
  for name in slurmd slurmctld munged; do
    [ -f "$dir/$name.pid" ] || continue
    pid=$(cat "$dir/$name.pid")
    kill "$pid" 2>/dev/null || continue
    for _ in $(seq 1 100); do
      # gone, or a zombie (a container's init may not reap the daemons)
      if [ ! -e "/proc/$pid" ] || [ "$(awk '{print $3}' "/proc/$pid/stat" 2>/dev/null)" = Z ]; then break; fi
      sleep 0.1
    done
    kill -9 "$pid" 2>/dev/null || true
  done
}
if [ "$action" = stop ]; then stop; exit 0; fi
for tool in munged mungekey slurmctld slurmd sbatch sinfo; do
  command -v "$tool" >/dev/null || { echo "slurm-localhost: $tool is not installed (Debian: munge slurmctld slurmd slurm-client)"; exit 1; }
done
host=$(hostname -s)
user=$(id -un)
port=$((20000 + RANDOM % 20000))
mkdir -p "$dir/state" "$dir/spool"
mungekey --create --keyfile "$dir/munge.key" --force 2>/dev/null || dd if=/dev/urandom of="$dir/munge.key" bs=1 count=1024 2>/dev/null
chmod 600 "$dir/munge.key"
force=()
[ "$(id -u)" -ne 0 ] || force=(--force)
munged "${force[@]}" --key-file "$dir/munge.key" --socket "$dir/munge.socket" --pid-file "$dir/munged.pid" \
  --log-file "$dir/munged.log" --seed-file "$dir/munge.seed" || { echo "slurm-localhost: munged did not start"; exit 1; }
cpus=$(nproc)
cat > "$dir/slurm.conf" <<CONF
ClusterName=manip-test
SlurmctldHost=$host
SlurmUser=$user
SlurmdUser=$user
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$dir/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
SchedulerType=sched/backfill
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$dir/slurm.conf
echo "export SLURM_CONF=$dir/slurm.conf" > "$dir/env"
slurmctld -f "$dir/slurm.conf" -i || { echo "slurm-localhost: slurmctld did not start (see $dir/slurmctld.log)"; stop; exit 1; }
slurmd -f "$dir/slurm.conf" || { echo "slurm-localhost: slurmd did not start (see $dir/slurmd.log)"; stop; exit 1; }
for _ in $(seq 1 60); do
  if sinfo -h -o %t 2>/dev/null | grep -qx idle; then exit 0; fi
  sleep 1
done
echo "slurm-localhost: the node did not become idle within 60 s ($(sinfo -h -o %t 2>&1 | head -1); logs in $dir)"
stop
exit 1
