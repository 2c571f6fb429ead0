#!/usr/bin/env bash
# Rendering on Slurm, measured: one scene rendered as 1, 2 and 4 tasks of a
# job array on a single-node Slurm started here (tests/slurm/local_slurm.sh),
# with the merge job; prints wall times, the merge time, the overhead every
# task pays (start-up, scene parsing, BVH build, writing its part), and that
# overhead extrapolated to 64 tasks on 64 machines.
#
#   bench/farm_slurm.sh [--scene FILE] [--spp N] [--tasks "1 2 4"] [--seed S]
#   (as root, with Slurm installed: LSC_WITH_SLURM=1 scripts/install-deps.sh)
#
# Defaults: scenes/dragon50 (512k triangles, 50 lights = 50 groups) at its
# 400x300, 32 spp. Every task gets the machine's cores divided by the number
# of tasks (at least 1): 1 task x 2 CPUs, 2 x 1, 4 x 1 (two at a time).
# Results: bench/results/farm/ (farm.csv, each run's logs and parts).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
exe=$(realpath "${LSC_PBRT:-$root/build/lsc-pbrt}")
scene=$root/scenes/dragon50/dragon50.pbrt
spp=32
tasks_list="1 2 4"
seed=1
while [ $# -gt 0 ]; do
  case $1 in
    --scene) scene=$(realpath "$2"); shift 2 ;;
    --spp) spp=$2; shift 2 ;;
    --tasks) tasks_list=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    *) echo "bench/farm_slurm.sh: unknown option $1" >&2; exit 1 ;;
  esac
done
[ -x "$exe" ] || { echo "bench/farm_slurm.sh: build lsc-pbrt first ($exe)"; exit 1; }
out=${LSC_BENCH_OUT:-$root/bench/results/farm}
mkdir -p "$out"
out=$(realpath "$out")
source "$root/tests/slurm/local_slurm.sh"
local_slurm_check
local_slurm_up "$out/slurm"
cpus=$LOCAL_SLURM_CPUS
farm=$root/scripts/slurm/lsc-farm.sh
opts=(--seed "$seed" --spp "$spp")

now() { date +%s.%N; }
secs() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }
# Runs a command, appending "wall cpu" (seconds; cpu = user + system of the
# command and its children) to the file named first.
timed() {
  local f=$1; shift
  local TIMEFORMAT='%R %U %S'
  { time "$@" 2>> "$f.log"; } 2> "$f.time"
  awk '{ printf "%.2f %.2f\n", $1, $2 + $3 }' "$f.time"
}
# "wall cpu" of a lsc-farm log line "lsc-farm: <what>: wall W s, cpu U s user + S s system".
farm_time() {
  sed -n "s/^lsc-farm: $2: wall \([0-9.]*\) s, cpu \([0-9.]*\) s user + \([0-9.]*\) s system.*/\1 \2 \3/p" "$1" |
    tail -1 | awk '{ printf "%.2f %.2f\n", $1, $2 + $3 }'
}

# The overhead alone: a part with no samples (parse, build, light
# distributions, the film, writing the part), outside Slurm.
rm -f "$out/empty.log"
read -r e_wall e_cpu < <(timed "$out/empty" "$exe" --nthreads "$cpus" "${opts[@]}" --sample-range 0:0 --outfile "$out/empty.exr" "$scene")
e_size=$(stat -c %s "$out/empty.exr")
# The single-process reference (no Slurm): what the farm is compared with.
rm -f "$out/single.log"
read -r s_wall s_cpu < <(timed "$out/single" "$exe" --nthreads "$cpus" --halves on "${opts[@]}" --outfile "$out/single.exr" "$scene")

csv=$out/farm.csv
echo "tasks,cpus_per_task,farm_wall_s,task_wall_mean_s,task_cpu_sum_s,split_cpu_per_task_s,merge_wall_s,merge_cpu_s,part_mb,merged_vs_single" > "$csv"
declare -A wall twall tcpu tov mwall mcpu partmb same
for n in $tasks_list; do
  c=$(( cpus / n )); [ $c -ge 1 ] || c=1
  dir=$out/t$n
  rm -rf "$dir"
  t0=$(now)
  "$farm" submit --tasks "$n" --cpus "$c" --out "$dir" --lsc-pbrt "$exe" "$scene" -- "${opts[@]}" >/dev/null
  source "$dir/jobs"
  local_slurm_wait "$MERGE" "merge of $n tasks" 3600
  t1=$(now)
  wall[$n]=$(secs "$t0" "$t1")
  sw=0; sc=0
  for ((i = 0; i < n; i++)); do
    read -r w cc < <(farm_time "$dir/logs/task-$i.log" "task $i")
    sw=$(awk -v a="$sw" -v b="$w" 'BEGIN { print a + b }')
    sc=$(awk -v a="$sc" -v b="$cc" 'BEGIN { print a + b }')
  done
  twall[$n]=$(awk -v s="$sw" -v n="$n" 'BEGIN { printf "%.2f", s / n }')
  tcpu[$n]=$(awk -v s="$sc" 'BEGIN { printf "%.2f", s }')
  # What splitting costs per task: CPU of all tasks beyond the single render's.
  tov[$n]=$(awk -v s="$sc" -v r="$s_cpu" -v n="$n" 'BEGIN { printf "%.2f", (s - r) / n }')
  read -r mwall[$n] mcpu[$n] < <(farm_time "$dir/logs/merge.log" merge)
  partmb[$n]=$(du -cm "$dir"/parts/*.exr | tail -1 | cut -f1)
  partmb[$n]=$(awk -v t="${partmb[$n]}" -v n="$n" 'BEGIN { printf "%.0f", t / n }')
  if idiff -q -a -fail 0 -warn 0 "$dir/merged.exr" "$out/single.exr" >/dev/null 2>&1; then same[$n]="bit for bit"
  elif idiff -q -a -fail 0 -failrelative 1e-5 -warn 0 "$dir/merged.exr" "$out/single.exr" >/dev/null 2>&1; then same[$n]="within rounding"
  else same[$n]=DIFFERENT; fi
  echo "$n,$c,${wall[$n]},${twall[$n]},${tcpu[$n]},${tov[$n]},${mwall[$n]},${mcpu[$n]},${partmb[$n]},${same[$n]}" >> "$csv"
done

echo
echo "scene $(basename "$scene"), $spp spp, seed $seed; $cpus CPUs, load average $(cut -d' ' -f1 /proc/loadavg) (wall times"
echo "on a busy machine are inflated; CPU seconds are user + system)"
echo "single process (no Slurm): wall ${s_wall} s, CPU ${s_cpu} s"
echo "fixed cost of one task (a part of no samples: start-up, parsing, BVH build, film, writing): wall ${e_wall} s, CPU ${e_cpu} s; part file $((e_size / 1024)) KiB"
echo
printf '| %s | %s | %s | %s | %s | %s | %s | %s | %s |\n' tasks "CPUs/task" "farm wall (submit to merged)" "task wall (mean)" "tasks CPU (sum)" "extra CPU per task" "merge wall / CPU" "part size" "merged vs single"
printf '|---|---|---|---|---|---|---|---|---|\n'
for n in $tasks_list; do
  c=$(( cpus / n )); [ $c -ge 1 ] || c=1
  printf '| %s | %s | %s s | %s s | %s s | %s s | %s / %s s | %s MB | %s |\n' "$n" "$c" "${wall[$n]}" "${twall[$n]}" "${tcpu[$n]}" "${tov[$n]}" "${mwall[$n]}" "${mcpu[$n]}" "${partmb[$n]}" "${same[$n]}"
done
# Extrapolation to 64 tasks on 64 machines like this one. Work W = the
# single render's CPU minus the fixed cost; every task pays the fixed cost O
# (the empty part); the merge's CPU is fitted as a + b n over the runs.
awk -v S="$s_cpu" -v O="$e_cpu" -v Ow="$e_wall" -v c="$cpus" \
    -v ms="$(for n in $tasks_list; do printf '%s:%s ' "$n" "${mcpu[$n]}"; done)" 'BEGIN {
  W = S - O; if (W < 0) W = 0
  k = split(ms, pairs, " "); sx = sy = sxx = sxy = 0; m = 0
  for (i = 1; i <= k; i++) { split(pairs[i], p, ":"); if (p[2] == "") continue; x = p[1]; y = p[2]; m++
    sx += x; sy += y; sxx += x * x; sxy += x * y }
  b = (m > 1 && m * sxx - sx * sx != 0) ? (m * sxy - sx * sy) / (m * sxx - sx * sx) : 0; a = (sy - b * sx) / m
  if (b < 0) b = 0
  M = a + 64 * b
  printf "\nat 64 tasks on 64 machines of %d cores like this one (CPU seconds, i.e. an idle machine):\n", c
  printf "  every task pays the fixed cost O = %.2f CPU-s (%.2f s wall here): 64 O = %.0f CPU-s against the render work\n", O, Ow, 64 * O
  printf "  W = %.1f CPU-s of this scene, so a task renders W/64 = %.2f CPU-s and the fixed cost is %.0f%% of it;\n", W, W / 64, 100 * O / (W / 64 + O)
  printf "  the merge reads 64 parts: %.2f + %.2f n = %.1f CPU-s, on one node after all tasks.\n", a, b, M
  printf "  Time to the merged image: (W/64 + O)/%d + merge = %.1f s against W/%d = %.1f s on one machine.\n", c, (W / 64 + O) / c + M, c, W / c
  printf "  For 90%% of the ideal 64x speed-up, W/64 >= 9 (O + %d merge), i.e. W >= %.0f CPU-s (%.1f CPU-hours):\n", c, 576 * (O + c * M), 576 * (O + c * M) / 3600
  printf "  the merge dominates; merged in a tree of --merge-incomplete jobs (6 levels of pairs, %.1f CPU-s each)\n", a + 2 * b
  printf "  the bound drops to W >= %.0f CPU-s (%.1f CPU-hours).\n", 576 * (O + c * 6 * (a + 2 * b)), 576 * (O + c * 6 * (a + 2 * b)) / 3600
}'
echo
echo "(written: $csv)"
