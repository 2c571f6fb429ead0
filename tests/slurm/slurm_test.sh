#!/usr/bin/env bash
# The farm workflow on a real Slurm (README "Rendering on a cluster"): a
# single-node cluster on this machine (munge, slurmctld, slurmd, a
# slurm.conf generated under WORK), the demo scene as a 4-task array through
# scripts/slurm/lsc-farm.sh, the afterok merge and the LSC job on the merged
# buffers; the merged file is compared with a single-process render of the
# same seed. A second run kills one task mid-run by requeueing it (frozen
# first, so that it is mid-run on any machine), lets Slurm start it again
# when it allows (never earlier: see run 2): its part is rendered again and
# the merged file is identical to the first run's. A third run cancels a
# task: the merge is cancelled, and submitting again with --resume renders
# only that task's range.
#
#   tests/slurm/slurm_test.sh LSC_PBRT WORK
#
# Exit 77 (ctest: skipped) only when Slurm is not installed or cannot run
# here (not root); every daemon it started is stopped by its pid at the
# end, also on failure (tests/slurm/local_slurm.sh).
set -euo pipefail
exe=$(realpath "$1")
work=$2
root=$(cd "$(dirname "$0")/../.." && pwd)
scene=$root/scenes/demo/demo.pbrt
farm=$root/scripts/slurm/lsc-farm.sh
# Demo scene at 32 spp: each task renders 8 spp (long enough to be caught
# running), the whole test takes about a minute on 2 cores.
spp=${LSC_SLURM_TEST_SPP:-32}
seed=7
# |merged - single| / max(|merged|, |single|) per channel: the float summation
# bound of light_group_exr.h, 4 n 2^-24 with n = 16 samples of a half + tiles.
bound=5e-6

skip() { echo "SKIP: $*"; exit 77; }
log() { echo "slurm-test: $*"; }
fail() { echo "slurm-test: FAIL: $*" >&2; exit 1; }

source "$root/tests/slurm/local_slurm.sh"
command -v idiff >/dev/null && command -v iinfo >/dev/null ||
  skip "idiff/iinfo not found (openimageio-tools, installed by scripts/install-deps.sh)"
local_slurm_check
local_slurm_up "$work"
work=$LOCAL_SLURM_WORK
cpus=$LOCAL_SLURM_CPUS

# ---------------------------------------------------------------- helpers
job_state() { local_slurm_state "$1"; }
wait_done() { local_slurm_wait "$1" "$2" 300; }
jobs_of() { source "$1/jobs"; }
now() { date +%s.%N; }
secs() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }
# Pixels of two EXRs, every channel: identical (no bound) or within $bound.
same_pixels() { idiff -q -a -fail 0 -warn 0 "$1" "$2" >/dev/null 2>&1; }
close_pixels() { idiff -q -a -fail 0 -failrelative "$bound" -warn 0 "$1" "$2" >/dev/null 2>&1; }
lsc_attrs() { iinfo -v "$1" | grep -E '^\s+lsc:' | sort; }

opts=(--seed "$seed" --spp "$spp")
t0=$(now)
"$exe" --quiet --nthreads "$cpus" --halves on "${opts[@]}" --outfile "$work/single.exr" "$scene"
t1=$(now)
log "single-process render: $(secs "$t0" "$t1") s"

# ---------------------------------------------------------------- run 1: 4 tasks, merge, LSC
cd "$work"
"$farm" submit --tasks 4 --out "$work/farm1" --lsc-pbrt "$exe" --lsc \
  --lsc-options "--lsc-verify off --lsc-out $work/farm1/demo.lsc.pbrt" "$scene" -- "${opts[@]}"
jobs_of "$work/farm1"
wait_done "$MERGE" "merge of run 1"
wait_done "$LSC" "LSC job of run 1"
t2=$(now)
log "run 1 (4 tasks, merge, LSC) done in $(secs "$t1" "$t2") s"
for i in 0 1 2 3; do
  grep -q "restart 0" "$work/farm1/logs/task-$i.log" || fail "task $i of run 1 did not run (see its log)"
done
[ -f "$work/farm1/merged.exr" ] || fail "run 1 wrote no merged.exr"
[ -f "$work/farm1/demo.lsc.pbrt" ] || fail "the LSC job wrote no reduced scene"
grep -q "lights: 12 ->" "$work/farm1/logs/lsc.log" || fail "the LSC job's log has no summary"
[ "$(lsc_attrs "$work/farm1/merged.exr")" = "$(lsc_attrs "$work/single.exr")" ] ||
  fail "merged and single-process files differ in their lsc: metadata"
same_pixels "$work/farm1/merged.exr" "$work/single.exr" &&
  log "merged == single-process render, bit for bit" ||
  { close_pixels "$work/farm1/merged.exr" "$work/single.exr" ||
      fail "merged differs from the single-process render by more than float rounding ($bound relative)";
    log "merged == single-process render within float rounding (relative $bound; light_group_exr.h)"; }

# ---------------------------------------------------------------- run 2: one task killed mid-run, requeued
"$farm" submit --tasks 4 --out "$work/farm2" --lsc-pbrt "$exe" "$scene" -- "${opts[@]}"
jobs_of "$work/farm2"
victim=${ARRAY}_2
part=$work/farm2/parts/part-0002.exr
tlog=$work/farm2/logs/task-2.log
LOCAL_SLURM_DUMP="$work/farm2/logs/*.log"
# The pid of task 2's lsc-pbrt (its command line names the part; grep also
# matches itself, hence the check of the executable).
task2_pid() {
  local f p
  for f in $(grep -laF -- "$part" /proc/[0-9]*/cmdline 2>/dev/null); do
    p=${f#/proc/}; p=${p%/cmdline}
    [ "$(readlink "/proc/$p/exe" 2>/dev/null)" = "$exe" ] && { echo "$p"; return 0; }
  done
  return 0
}
# Mid-run, however fast the machine: as soon as task 2's lsc-pbrt renders (its
# progress bar is in the log) it is frozen (SIGSTOP), so it cannot finish
# between this check and the requeue; the requeue kills it like a preemption.
pid=""
for _ in $(seq 6000); do
  [ -f "$part" ] && break
  if grep -q "Rendering" "$tlog" 2>/dev/null; then pid=$(task2_pid); [ -n "$pid" ] && break; fi
  sleep 0.02
done
[ -n "$pid" ] || fail "task 2 of run 2 was not seen rendering (part written: $([ -f "$part" ] && echo yes || echo no); raise LSC_SLURM_TEST_SPP)"
kill -STOP "$pid" || fail "could not stop task 2's lsc-pbrt (pid $pid)"
[ -f "$part" ] && fail "task 2 finished before it could be stopped: raise LSC_SLURM_TEST_SPP"
[ "$(job_state "$victim")" = RUNNING ] || fail "task 2 renders but Slurm says $(job_state "$victim")"
# What a task killed while writing would leave behind: its temporary.
echo junk > "$part.tmp.deadhost.12345"
scontrol requeue "$victim" || fail "scontrol requeue $victim failed"
log "task 2 stopped mid-render (pid $pid) and requeued"
for _ in $(seq 300); do [ "$(job_state "$victim")" = PENDING ] && break; sleep 0.1; done
[ "$(job_state "$victim")" = PENDING ] || fail "task 2 is not pending after the requeue ($(job_state "$victim"))"
# No 'scontrol update StartTime=now' here: Slurm holds a requeued job for the
# credential lifetime plus a second (slurm.conf AuthInfo=cred_expire=5: ~6 s),
# because slurmd refuses a launch whose credential is not newer (1 s
# resolution) than the kill's revocation, and cancels that job: its afterok
# merge is then cancelled too. Starting the task early made this test fail
# on a fast machine (issue 13, CI: 'merge of run 2 ended CANCELLED').
wait_done "$MERGE" "merge of run 2"
t3=$(now)
log "run 2 (kill, requeue, merge) done in $(secs "$t2" "$t3") s"
grep -q "DUE TO JOB REQUEUE" "$tlog" || fail "task 2's first run was not killed by the requeue (see its log)"
grep -q "restart 1" "$tlog" || fail "task 2 did not run again after the requeue"
[ "$(grep -c "task 2 of 4" "$tlog")" -ge 2 ] || fail "task 2's log shows one run only"
[ -e "$part.tmp.deadhost.12345" ] && fail "the requeued task left the killed run's temporary"
ls "$work/farm2/parts" | grep -q tmp && fail "temporaries left in $work/farm2/parts"
same_pixels "$work/farm2/merged.exr" "$work/farm1/merged.exr" || fail "run 2's merged file differs from run 1's"
[ "$(lsc_attrs "$work/farm2/merged.exr")" = "$(lsc_attrs "$work/farm1/merged.exr")" ] ||
  fail "run 2's merged metadata differs from run 1's"
log "requeued run: merged file identical to run 1's"

# ---------------------------------------------------------------- run 3: a task fails for good, --resume
# A cancelled task (a task that fails) cancels the merge rather than leaving it
# pending; submitting again with --resume renders only the missing range.
LOCAL_SLURM_DUMP="$work/farm3/logs/*.log"
"$farm" submit --tasks 4 --out "$work/farm3" --lsc-pbrt "$exe" "$scene" -- "${opts[@]}"
jobs_of "$work/farm3"
merge3=$MERGE
scancel "${ARRAY}_3" || fail "scancel ${ARRAY}_3 failed"
s=""
for _ in $(seq 1500); do
  s=$(job_state "$merge3")
  case $s in CANCELLED|COMPLETED|FAILED) break ;; esac
  sleep 0.2
done
[ "$s" = CANCELLED ] || fail "merge of run 3 (job $merge3) is $s after a task was cancelled, not CANCELLED"
scontrol show job "$merge3" | grep -q "Reason=DependencyNeverSatisfied" ||
  fail "merge of run 3 was cancelled for another reason: $(scontrol show job "$merge3" | grep -o 'Reason=[^ ]*')"
[ -f "$work/farm3/parts/part-0003.exr" ] && fail "the cancelled task 3 wrote its part"
[ -e "$work/farm3/merged.exr" ] && fail "run 3 has a merged file although a task was cancelled"
st=$("$farm" status "$work/farm3") || fail "lsc-farm.sh status failed"
{ grep -q "parts: 3 of 4 complete; missing: 3" <<<"$st" &&
  grep -q "merge $merge3: CANCELLED (DependencyNeverSatisfied)" <<<"$st" &&
  grep -Eq "task 3: (CANCELLED|no record \(cancelled before it started)" <<<"$st" && grep -q -- "submit --resume --tasks 4" <<<"$st"; } ||
  fail "lsc-farm.sh status after the cancel does not say what happened:"$'\n'"$st"
printf '%s\n' "$st"
"$farm" submit --resume --tasks 4 --out "$work/farm3" --lsc-pbrt "$exe" "$scene" -- "${opts[@]}"
jobs_of "$work/farm3"
wait_done "$MERGE" "merge of run 3 (--resume)"
t4=$(now)
log "run 3 (task cancelled, merge cancelled, --resume, merge) done in $(secs "$t3" "$t4") s"
for i in 0 1 2; do
  grep -q "task $i: .* is complete already" "$work/farm3/logs/task-$i.log" ||
    fail "task $i rendered again on --resume (its part was complete)"
done
[ "$(grep -c "lsc-farm: task 3: wall" "$work/farm3/logs/task-3.log")" = 1 ] ||
  fail "task 3 did not render exactly once (see its log)"
same_pixels "$work/farm3/merged.exr" "$work/farm1/merged.exr" || fail "run 3's merged file differs from run 1's"
st=$("$farm" status "$work/farm3") || fail "lsc-farm.sh status failed"
{ grep -q "parts: 4 of 4 complete$" <<<"$st" && grep -q "merged: $work/farm3/merged.exr" <<<"$st" &&
  grep -q "merge $MERGE: COMPLETED" <<<"$st" && ! grep -q -- "--resume" <<<"$st"; } ||
  fail "lsc-farm.sh status after the resumed merge:"$'\n'"$st"
log "resumed run: only task 3 rendered, merged file identical to run 1's"
log "PASS"
