#!/usr/bin/env bash
# A real single-node SLURM cluster on loopback, for testing the workflow's SLURM profile:
#   tests/slurm/slurm_cluster.sh start   installs slurm-wlm, slurmdbd, munge and MariaDB (Debian,
#                                        idempotent), writes minimal configs, starts munged,
#                                        MariaDB, slurmdbd, slurmctld and slurmd
#   tests/slurm/slurm_cluster.sh stop    stops the daemons
# Accounting (slurmdbd) is needed because Snakemake 7's --slurm executor polls job states with sacct.
# No cgroups: proctrack/linuxproc, task/none.
set -euo pipefail
state=${EDMD_SLURM_DIR:-/tmp/edmd-slurm}
cmd=${1:-start}

# Stops only the daemons this script started, by the pid files it had them write.
stop_pidfile() {
  local f=$1 pid n=0
  [ -s "$f" ] || return 0
  pid=$(cat "$f")
  kill "$pid" 2>/dev/null || { rm -f "$f"; return 0; }
  while kill -0 "$pid" 2>/dev/null && [ $n -lt 100 ]; do sleep 0.1; n=$((n + 1)); done
  rm -f "$f"
}

stop() {
  for d in slurmd slurmctld slurmdbd; do stop_pidfile "$state/$d.pid"; done
  stop_pidfile "$state/mysql.pid"
  stop_pidfile "$state/munged.pid"
}

if [ "$cmd" = stop ]; then stop; echo "slurm: stopped"; exit 0; fi

need=()
for p in slurm-wlm slurm-client slurmdbd munge mariadb-server; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q >/dev/null
  apt-get install -y -q --no-install-recommends "${need[@]}" >/dev/null
fi

stop
mkdir -p "$state"/{spool/ctld,spool/d,log,mysql} /run/munge /var/log/munge /var/lib/munge
host=$(hostname -s)
cpus=$(nproc)
mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024 ))

# munge: a fresh key each start, daemon owned by root (this is a throw-away test cluster).
[ -f /etc/munge/munge.key ] || { dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none; }
chmod 400 /etc/munge/munge.key
chown root:root /etc/munge/munge.key /run/munge /var/log/munge /var/lib/munge
munged --force --pid-file="$state/munged.pid"

# MariaDB on a private socket and port.
if [ ! -d "$state/mysql/mysql" ]; then
  mariadb-install-db --user=root --datadir="$state/mysql" >/dev/null
fi
mariadbd --user=root --datadir="$state/mysql" --socket="$state/mysql.sock" --port=33061 \
  --bind-address=127.0.0.1 --pid-file="$state/mysql.pid" --skip-grant-tables=0 >"$state/log/mysql.log" 2>&1 &
for _ in $(seq 50); do [ -S "$state/mysql.sock" ] && break; sleep 0.2; done
mariadb --socket="$state/mysql.sock" -uroot -e \
  "CREATE DATABASE IF NOT EXISTS slurm_acct_db; CREATE USER IF NOT EXISTS 'slurm'@'localhost' IDENTIFIED BY 'slurm';
   GRANT ALL ON slurm_acct_db.* TO 'slurm'@'localhost'; FLUSH PRIVILEGES;"

mkdir -p /etc/slurm
cat > /etc/slurm/slurmdbd.conf <<CONF
AuthType=auth/munge
DbdHost=localhost
DbdPort=6819
SlurmUser=root
LogFile=$state/log/slurmdbd.log
PidFile=$state/slurmdbd.pid
StorageType=accounting_storage/mysql
StorageHost=localhost
StorageLoc=slurm_acct_db
StoragePort=33061
StorageUser=slurm
StoragePass=slurm
CONF
chmod 600 /etc/slurm/slurmdbd.conf
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=edmdtest
SlurmctldHost=$host(127.0.0.1)
AuthType=auth/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$state/spool/ctld
SlurmdSpoolDir=$state/spool/d
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/log/slurmctld.log
SlurmdLogFile=$state/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=localhost
AccountingStoragePort=6819
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
MpiDefault=none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export MYSQL_UNIX_PORT="$state/mysql.sock"
slurmdbd
for _ in $(seq 50); do sacctmgr -n list cluster >/dev/null 2>&1 && break; sleep 0.2; done
sacctmgr -i add cluster edmdtest >/dev/null 2>&1 || true
sacctmgr -i add account edmd cluster=edmdtest >/dev/null 2>&1 || true
sacctmgr -i add user root account=edmd >/dev/null 2>&1 || true
slurmctld
slurmd
for _ in $(seq 100); do sinfo -h -o %T 2>/dev/null | grep -qE "idle|mixed" && break; sleep 0.2; done
sinfo
echo "slurm: up (state in $state)"
