#!/usr/bin/env bash
# Renders one scene across a Slurm cluster and merges the parts exactly:
# a job array (one sample range per task, lsc-pbrt --sample-range i/n), a
# merge job that runs once every task succeeded (afterok), and optionally a
# Light Source Cleaner job on the merged buffers. See README, "Rendering on a
# cluster".
#
#   scripts/slurm/lsc-farm.sh submit [options] scene.pbrt [-- lsc-pbrt options]
#
# Options:
#   --tasks N          array tasks, one part each (default 4)
#   --out DIR          output directory, on a file system every node sees
#                      (default ./farm-<scene name>)
#   --lsc              after the merge, run the LSC on the merged buffers
#   --lsc-options STR  options of the LSC job ("--lsc-verify off --lsc-out x.pbrt")
#   --cpus N           CPUs per task (sbatch --cpus-per-task; lsc-pbrt uses them all)
#   --mem SIZE         memory per task (sbatch --mem, e.g. 4G)
#   --time T           time limit per task (sbatch --time)
#   --partition P      partition (sbatch --partition)
#   --sbatch STR       more sbatch options for every job (--account, --qos, ...)
#   --lsc-pbrt PATH    the lsc-pbrt binary (default: build/lsc-pbrt of this
#                      checkout, else lsc-pbrt on PATH)
#   --resume           reuse an existing DIR: parts already there are kept
#
# DIR gets farm.conf (what the jobs run), jobs (the job ids), parts/part-<i>.exr,
# merged.exr, logs/. Every file is written atomically by lsc-pbrt (a temporary
# renamed into place), so a task that is killed or requeued leaves no
# half-written part, and a requeued task renders its own range again (or
# nothing, when its part was complete before it was killed).
#
#   scripts/slurm/lsc-farm.sh status DIR
#
# says which parts are complete, what Slurm says of the jobs (state, reason),
# and, when the merge cannot run any more (a task failed or was cancelled),
# the submit --resume command that renders only the missing ranges.
#
# The other subcommands are what the jobs run: task DIR, merge DIR, lsc DIR.
set -euo pipefail

die() { echo "lsc-farm: error: $*" >&2; exit 1; }

usage() { sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; }

load_conf() {
  dir=$1
  [ -f "$dir/farm.conf" ] || die "$dir/farm.conf not found (was the farm submitted with --out $dir?)"
  # shellcheck source=/dev/null
  source "$dir/farm.conf"
}

# The part file of task i.
part_of() { printf '%s/parts/part-%04d.exr' "$dir" "$1"; }

cmd_submit() {
  local tasks=4 out="" lsc=0 lscopts="" cpus=1 mem="" time="" partition="" extra="" exe="" resume=0
  while [ $# -gt 0 ]; do
    case $1 in
      --tasks) tasks=$2; shift 2 ;;
      --out) out=$2; shift 2 ;;
      --lsc) lsc=1; shift ;;
      --lsc-options) lscopts=$2; shift 2 ;;
      --cpus) cpus=$2; shift 2 ;;
      --mem) mem=$2; shift 2 ;;
      --time) time=$2; shift 2 ;;
      --partition) partition=$2; shift 2 ;;
      --sbatch) extra=$2; shift 2 ;;
      --lsc-pbrt) exe=$2; shift 2 ;;
      --resume) resume=1; shift ;;
      -h|--help) usage; exit 0 ;;
      --) shift; break ;;
      -*) die "unknown option $1 (see --help)" ;;
      *) break ;;
    esac
  done
  [ $# -ge 1 ] || die "no scene given (usage: lsc-farm.sh submit [options] scene.pbrt [-- lsc-pbrt options])"
  local scene=$1; shift
  [ "${1:-}" = "--" ] && shift
  local opts=("$@")
  [[ $tasks =~ ^[1-9][0-9]*$ ]] || die "--tasks expects a positive number, got '$tasks'"
  [[ $cpus =~ ^[1-9][0-9]*$ ]] || die "--cpus expects a positive number, got '$cpus'"
  [ -f "$scene" ] || die "scene $scene not found"
  for o in "${opts[@]}"; do
    case $o in
      --outfile*|--sample-range*|--merge*|--lsc|--lsc-*|--nthreads*|--cat|--toply|--list-lights)
        die "lsc-pbrt option $o is set by the farm (see --help)" ;;
    esac
  done
  command -v sbatch >/dev/null || die "sbatch not found: submit from a Slurm login node"
  if [ -z "$exe" ]; then
    local here; here=$(cd "$(dirname "$0")/../.." && pwd)
    if [ -x "$here/build/lsc-pbrt" ]; then exe=$here/build/lsc-pbrt; else exe=$(command -v lsc-pbrt || true); fi
  fi
  [ -n "$exe" ] && [ -x "$exe" ] || die "lsc-pbrt not found (build it, or pass --lsc-pbrt PATH)"
  exe=$(realpath "$exe")
  scene=$(realpath "$scene")
  local name; name=$(basename "$scene" .pbrt)
  [ -n "$out" ] || out=./farm-$name
  # Catch a broken scene here rather than in every task.
  "$exe" --cat "$scene" >/dev/null || die "lsc-pbrt cannot parse $scene"
  if [ -e "$out" ] && [ "$resume" = 0 ] && [ -n "$(ls -A "$out" 2>/dev/null)" ]; then
    die "$out exists and is not empty: pass --resume to keep its parts, or another --out"
  fi
  mkdir -p "$out/parts" "$out/logs"
  dir=$(realpath "$out")
  local self; self=$(realpath "$0")
  {
    echo "# written by lsc-farm.sh submit; read by its task, merge and lsc jobs"
    printf 'SCENE=%q\nTASKS=%q\nLSC_PBRT=%q\n' "$scene" "$tasks" "$exe"
    printf 'OPTS=('; printf ' %q' "${opts[@]}"; printf ' )\n'
    # shellcheck disable=SC2086
    printf 'LSC_OPTS=('; for o in $lscopts; do printf ' %q' "$o"; done; printf ' )\n'
  } > "$dir/farm.conf.tmp.$$"
  mv "$dir/farm.conf.tmp.$$" "$dir/farm.conf"

  local common=(--parsable --job-name="lsc-$name")
  [ -n "$partition" ] && common+=(--partition="$partition")
  # shellcheck disable=SC2206
  [ -n "$extra" ] && common+=($extra)
  local taskopts=(--array="0-$((tasks - 1))" --cpus-per-task="$cpus" --requeue --open-mode=append
                  --output="$dir/logs/task-%a.log")
  [ -n "$mem" ] && taskopts+=(--mem="$mem")
  [ -n "$time" ] && taskopts+=(--time="$time")
  local array merge lscjob=""
  array=$(sbatch "${common[@]}" "${taskopts[@]}" "$self" task "$dir") || die "sbatch (array) failed"
  array=${array%%;*}
  merge=$(sbatch "${common[@]}" --dependency="afterok:$array" --kill-on-invalid-dep=yes --open-mode=append \
                 --output="$dir/logs/merge.log" "$self" merge "$dir") || die "sbatch (merge) failed"
  merge=${merge%%;*}
  if [ "$lsc" = 1 ]; then
    lscjob=$(sbatch "${common[@]}" --dependency="afterok:$merge" --kill-on-invalid-dep=yes --cpus-per-task="$cpus" \
                    ${mem:+--mem="$mem"} --open-mode=append --output="$dir/logs/lsc.log" "$self" lsc "$dir") ||
      die "sbatch (lsc) failed"
    lscjob=${lscjob%%;*}
  fi
  printf 'ARRAY=%s\nMERGE=%s\nLSC=%s\n' "$array" "$merge" "$lscjob" > "$dir/jobs"
  echo "lsc-farm: $tasks tasks: array job $array, merge job $merge${lscjob:+, lsc job $lscjob}; output in $dir"
}

cmd_task() {
  load_conf "$1"
  local i=${SLURM_ARRAY_TASK_ID:?"lsc-farm task runs as a Slurm array task"}
  local part; part=$(part_of "$i")
  # Temporaries a killed run of this task left (AtomicFile: <part>.tmp.<host>.<pid>).
  rm -f "$part".tmp.*
  if [ -f "$part" ]; then
    echo "lsc-farm: task $i: $part is complete already (an earlier run of this task wrote it)"
    exit 0
  fi
  echo "lsc-farm: task $i of $TASKS on $(hostname), job ${SLURM_JOB_ID:-?}, restart ${SLURM_RESTART_COUNT:-0}"
  local TIMEFORMAT="lsc-farm: task $i: wall %R s, cpu %U s user + %S s system"
  time "$LSC_PBRT" --nthreads "${SLURM_CPUS_PER_TASK:-1}" --sample-range "$i/$TASKS" --outfile "$part" \
    "${OPTS[@]}" "$SCENE"
}

cmd_merge() {
  load_conf "$1"
  local parts=() missing=() i
  for ((i = 0; i < TASKS; i++)); do
    if [ -f "$(part_of "$i")" ]; then parts+=("$(part_of "$i")"); else missing+=("$i"); fi
  done
  [ ${#missing[@]} -eq 0 ] || die "no part from task(s) ${missing[*]} in $dir/parts (see $dir/logs)"
  local TIMEFORMAT="lsc-farm: merge: wall %R s, cpu %U s user + %S s system"
  time "$LSC_PBRT" --merge "$dir/merged.exr" "${parts[@]}"
}

cmd_lsc() {
  load_conf "$1"
  "$LSC_PBRT" --nthreads "${SLURM_CPUS_PER_TASK:-1}" "${OPTS[@]}" --lsc-buffers "$dir/merged.exr" \
    "${LSC_OPTS[@]}" "$SCENE"
}

# What slurmctld says of job $1, one line per job record: "STATE (reason)
# (restarts N)", prefixed by "task T: " for array tasks (T a range such as
# 2-3 for tasks not started yet). Nothing when it has no record.
job_records() {
  scontrol -o show job "$1" 2>/dev/null | tr ' ' '\n' | awk '
    /^JobId=/ { if (st) print line; st = ""; task = ""; reason = "" }
    /^ArrayTaskId=/ { task = substr($0, 13) }
    /^JobState=/ { st = substr($0, 10) }
    /^Reason=/ { reason = substr($0, 8) }
    /^Restarts=/ { line = (task != "" ? "task " task ": " : "") st;
      if (reason != "None" && reason != "") line = line " (" reason ")";
      if (substr($0, 10) > 0) line = line " (restarts " substr($0, 10) ")" }
    END { if (st) print line }'
}

# Whether array task $1 is in a task-id list of scontrol ("3", "2-3", "1,4-7%2").
task_listed() {
  local spec=${2%%%*} r lo hi
  IFS=, read -ra r <<<"$spec"
  for spec in "${r[@]}"; do
    spec=${spec%%:*}; lo=${spec%-*}; hi=${spec#*-}
    [[ $lo =~ ^[0-9]+$ && $hi =~ ^[0-9]+$ ]] && [ "$1" -ge "$lo" ] && [ "$1" -le "$hi" ] && return 0
  done
  return 1
}

cmd_status() {
  [ $# -eq 1 ] || die "usage: lsc-farm.sh status DIR"
  load_conf "$1"
  local done=0 missing=() i
  for ((i = 0; i < TASKS; i++)); do
    if [ -f "$(part_of "$i")" ]; then done=$((done + 1)); else missing+=("$i"); fi
  done
  echo "lsc-farm: $dir: $(basename "$SCENE"), $TASKS tasks"
  echo "  parts: $done of $TASKS complete${missing[*]:+; missing: ${missing[*]}}"
  if [ -f "$dir/merged.exr" ]; then echo "  merged: $dir/merged.exr"; fi
  [ -f "$dir/jobs" ] || { echo "  jobs: no $dir/jobs (not submitted?)"; return 0; }
  local ARRAY="" MERGE="" LSC=""
  # shellcheck source=/dev/null
  source "$dir/jobs"
  command -v scontrol >/dev/null || { echo "  jobs: array $ARRAY, merge $MERGE (scontrol not found)"; return 0; }
  local recs=() r listed
  mapfile -t recs < <(job_records "$ARRAY")
  echo "  array $ARRAY:"
  for r in "${recs[@]}"; do echo "    $r"; done
  for i in "${missing[@]}"; do
    listed=0
    for r in "${recs[@]}"; do r=${r#task }; task_listed "$i" "${r%%:*}" && listed=1; done
    [ $listed = 1 ] || echo "    task $i: no record (cancelled before it started, or finished long ago)"
  done
  local ms; ms=$(job_records "$MERGE")
  echo "  merge $MERGE: ${ms:-no record (finished long ago?)}"
  [ -n "$LSC" ] && { r=$(job_records "$LSC"); echo "  lsc $LSC: ${r:-no record (finished long ago?)}"; }
  if [ ! -f "$dir/merged.exr" ] && [ ${#missing[@]} -gt 0 ] && [[ $ms != PENDING* && $ms != RUNNING* ]]; then
    printf '  the merge will not run: fix what failed (%s/logs), then render the missing ranges with\n' "$dir"
    printf '    %q submit --resume --tasks %q --out %q' "$(realpath "$0")" "$TASKS" "$dir"
    printf ' [your --cpus/--mem/--time/...%s options] %q --' "${LSC:+ --lsc}" "$SCENE"; printf ' %q' "${OPTS[@]}"; echo
  fi
}

case ${1:-} in
  submit) shift; cmd_submit "$@" ;;
  task) shift; cmd_task "$@" ;;
  merge) shift; cmd_merge "$@" ;;
  lsc) shift; cmd_lsc "$@" ;;
  status) shift; cmd_status "$@" ;;
  -h|--help|"") usage ;;
  *) die "unknown command $1 (submit, status, task, merge, lsc)" ;;
esac
