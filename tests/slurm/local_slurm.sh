# A single-node Slurm on this machine, for tests and benchmarks: sourced,
# not run. Follows ../shared/SLURM-LOCAL.md (Debian 12, Slurm 22.05, munge
# 0.5, as root, no systemd): munged, slurmctld and slurmd with a slurm.conf
# generated under WORK (SLURM_CONF points to it; /etc/slurm is not used).
#
#   source tests/slurm/local_slurm.sh
#   local_slurm_check          # exit 77 (skip) when Slurm cannot run here
#   local_slurm_up WORK        # starts the cluster; traps EXIT to stop it
#   ...  sbatch / squeue / scontrol ...
#   (on exit, also on failure: jobs cancelled, then every daemon it started
#   stopped by its pid; a munged that was already running is left alone;
#   on failure, first local_slurm_dump: jobs, node, daemons' logs and the
#   files in LOCAL_SLURM_DUMP)
#
# One cluster at a time per machine (a lock in /tmp): several checkouts
# running their test suites wait for each other instead of fighting over
# ports and munge's socket. Ports are not Slurm's defaults (6817/6818), so
# that a real Slurm on the machine is not disturbed either.

local_slurm_log() { echo "local-slurm: $*"; }
local_slurm_fail() { echo "local-slurm: FAIL: $*" >&2; exit 1; }

local_slurm_check() {
  local t
  for t in slurmctld slurmd sbatch scontrol squeue sinfo scancel munged mungekey; do
    if ! command -v $t >/dev/null; then
      echo "SKIP: $t not found: Slurm is not installed (LSC_WITH_SLURM=1 scripts/install-deps.sh installs it; scripts/test.sh does)"
      exit 77
    fi
  done
  if [ "$(id -u)" != 0 ]; then
    echo "SKIP: slurmd must run as root (the single-node cluster runs jobs as root)"
    exit 77
  fi
}

_local_slurm_stop_pid() {  # pid file, name
  [ -f "$1" ] || return 0
  local pid
  pid=$(cat "$1")
  [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null || return 0
  kill -TERM "$pid"
  for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
  echo "local-slurm: $2 (pid $pid) did not stop on TERM; killing it" >&2
  kill -KILL "$pid"
}

local_slurm_down() {
  set +e
  if [ -n "${LOCAL_SLURM_WORK:-}" ] && [ -f "$LOCAL_SLURM_WORK/slurmctld.pid" ]; then
    # Jobs first: their steps (slurmstepd) outlive slurmd.
    scancel --quiet --user="$(id -un)" 2>/dev/null
    for _ in $(seq 100); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 0.1; done
  fi
  _local_slurm_stop_pid "${LOCAL_SLURM_WORK:-/nonexistent}/slurmd.pid" slurmd
  _local_slurm_stop_pid "${LOCAL_SLURM_WORK:-/nonexistent}/slurmctld.pid" slurmctld
  [ -n "${LOCAL_SLURM_MUNGED:-}" ] && _local_slurm_stop_pid "$LOCAL_SLURM_MUNGED" munged
  LOCAL_SLURM_MUNGED=""
  LOCAL_SLURM_WORK=""
}

# What a failure needs to be understood, on stderr: every job's state, reason,
# exit code, restarts and dependency (scontrol: this cluster keeps no
# accounting, so there is no sacct), the node, the daemons' logs and the
# files named in LOCAL_SLURM_DUMP (globs, e.g. the jobs' own logs). It runs
# before the jobs are cancelled. It never stops early (set +e) and names a
# missing or empty file (the dump of issue 13's CI failure printed no log at
# all, for a reason not found).
local_slurm_dump() {
  (
    set +e +u
    w=${LOCAL_SLURM_WORK:-}
    echo "---- slurm: jobs (scontrol show job) ----"
    if [ -n "$w" ] && [ -f "$w/slurmctld.pid" ] && kill -0 "$(cat "$w/slurmctld.pid")" 2>/dev/null; then
      scontrol -o show job 2>&1 | tr ' ' '\n' |
        awk '/^JobId=/ { if (line) print line; line = $0; next }
             /^(ArrayJobId|ArrayTaskId|JobName|JobState|Reason|Dependency|ExitCode|Restarts|BatchFlag|SubmitTime|StartTime|EndTime|NodeList)=/ { line = line " " $0 }
             END { if (line) print line; else print "(no jobs)" }'
      echo "---- slurm: node (sinfo) ----"
      sinfo -N -h -o '%N %T %E' 2>&1
    else
      echo "(slurmctld is not running)"
    fi
    local f files=()
    [ -n "$w" ] && files+=("$w"/log/*.log)
    # shellcheck disable=SC2206
    files+=(${LOCAL_SLURM_DUMP:-})
    for f in "${files[@]}"; do
      if [ ! -e "$f" ]; then echo "---- $f: (missing) ----"
      elif [ ! -s "$f" ]; then echo "---- $f: (empty) ----"
      else echo "---- $f (last 60 of $(wc -l < "$f") lines) ----"; tail -n 60 "$f"
      fi
    done
    echo "---- end of slurm dump ----"
  ) >&2
}

_local_slurm_exit() {
  local rc=$?
  set +e
  if [ $rc -ne 0 ] && [ $rc -ne 77 ] && [ -n "${LOCAL_SLURM_WORK:-}" ]; then
    echo "---- slurm state and logs (failure, exit $rc) ----" >&2
    local_slurm_dump
  fi
  local_slurm_down
  exit $rc
}

local_slurm_up() {
  local work=$1
  exec 9>/tmp/lsc-local-slurm.lock
  if ! flock -w 1200 9; then local_slurm_fail "another local Slurm has held /tmp/lsc-local-slurm.lock for 20 min"; fi
  rm -rf "$work"
  mkdir -p "$work"/{state,spool,log}
  work=$(realpath "$work")
  LOCAL_SLURM_WORK=$work
  LOCAL_SLURM_MUNGED=""
  trap _local_slurm_exit EXIT
  export SLURM_CONF=$work/slurm.conf
  local host addr="" cpus
  host=$(hostname -s)
  getent hosts "$host" >/dev/null || { addr="NodeAddr=127.0.0.1"; local_slurm_log "$host does not resolve: the node is 127.0.0.1"; }
  cpus=$(nproc)
  LOCAL_SLURM_CPUS=$cpus
  cat > "$SLURM_CONF" <<CONF
# Generated by tests/slurm/local_slurm.sh: a single-node cluster for a test.
ClusterName=lsctest
SlurmctldHost=$host${addr:+(127.0.0.1)}
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=cred_expire=5
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/log/slurmctld.log
SlurmdLogFile=$work/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
# sched_interval=1: a job that becomes eligible with no event (a requeued task
# once Slurm's hold of cred_expire + 1 s ends: Reason=BeginTime) is seen by the
# main scheduling loop within a second, not after up to 60 s (the default;
# measured 33 s here when no other job ended meanwhile).
SchedulerParameters=batch_sched_delay=0,sched_interval=1
KillWait=2
ReturnToService=2
# Dependency decisions (fulfilled, failed: logged at verbose) in slurmctld.log,
# for a failure's dump.
SlurmctldDebug=verbose
DebugFlags=Dependency
NodeName=$host CPUs=$cpus RealMemory=1000 State=UNKNOWN $addr
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
  # munge: the running one if there is one (not ours to stop), else our own.
  if [ -f /run/munge/munged.pid ] && kill -0 "$(cat /run/munge/munged.pid)" 2>/dev/null; then
    local_slurm_log "using the running munged (pid $(cat /run/munge/munged.pid))"
  else
    install -d -o munge -g munge -m 0755 /run/munge
    if [ ! -s /etc/munge/munge.key ]; then
      mungekey --create
      chown munge:munge /etc/munge/munge.key
      chmod 0600 /etc/munge/munge.key
    fi
    rm -f /run/munge/munged.pid
    su -s /bin/sh munge -c /usr/sbin/munged || local_slurm_fail "munged did not start"
    for _ in $(seq 50); do [ -s /run/munge/munged.pid ] && break; sleep 0.1; done
    [ -s /run/munge/munged.pid ] || local_slurm_fail "munged wrote no pid file"
    LOCAL_SLURM_MUNGED=/run/munge/munged.pid
  fi
  slurmctld -c || local_slurm_fail "slurmctld did not start (see $work/log/slurmctld.log)"
  slurmd || local_slurm_fail "slurmd did not start (see $work/log/slurmd.log)"
  local state=""
  for _ in $(seq 150); do
    state=$(sinfo -h -o %T 2>/dev/null || true)
    [ "$state" = idle ] && break
    sleep 0.2
  done
  [ "$state" = idle ] || local_slurm_fail "the node is not idle after 30 s (sinfo: '$state')"
  local_slurm_log "single-node Slurm up on $host ($cpus CPUs, SLURM_CONF=$SLURM_CONF)"
}

# State of a job or array task ("123_2"): PENDING, RUNNING, COMPLETED, ...
local_slurm_state() { scontrol show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -1; }

# Waits until job $1 is COMPLETED (at most $3 s, default 300); fails, naming
# it by $2, when it ends in any other state.
local_slurm_wait() {
  local j=$1 what=$2 limit=${3:-300} s="" n
  for ((n = 0; n < limit * 5; n++)); do
    s=$(local_slurm_state "$j")
    case $s in
      COMPLETED) return 0 ;;
      FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|BOOT_FAIL|DEADLINE) local_slurm_fail "$what (job $j) ended $s" ;;
    esac
    sleep 0.2
  done
  local_slurm_fail "$what (job $j) not done after $limit s (state $s)"
}
