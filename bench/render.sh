#!/usr/bin/env bash
# Renders every reference scene of ../shared/refs at the settings of its
# pbrt-v3 timing (Sampler "halton" 64 spp, --nthreads 2; MLT/SPPM: the
# scene's own Integrator line as in results.json "low_a") and prints wall
# time, samples/s, rays/s and peak RSS beside pbrt-v3's t64, and (when
# build/bench_relmse exists) the image's relMSE against refs' ref.exr beside
# pbrt-v3's own halton 64-spp relMSE (results.json "relmse_a").
#
#   bench/render.sh [scene ...]        (default: all scenes in results.json)
#   LSC_PBRT=build/lsc-pbrt NTHREADS=2 bench/render.sh
#
# pbrt-v3's timings were taken on a busy machine (refs/README.md): the
# ratio is indicative; rerun pbrt-v3 on the same machine for a fair one.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
refs=${LSC_REFS:-$root/../shared/refs}
exe=${LSC_PBRT:-$root/build/lsc-pbrt}
threads=${NTHREADS:-2}
out=${LSC_BENCH_OUT:-$root/bench/results/render}
relmse_exe=${LSC_RELMSE:-$root/build/bench_relmse}
if [ ! -d "$refs/scenes" ]; then echo "bench/render.sh: $refs is absent, nothing to do"; exit 0; fi
[ -x "$exe" ] || { echo "bench/render.sh: build lsc-pbrt first ($exe)"; exit 1; }
mkdir -p "$out"
scenes=("$@")
if [ ${#scenes[@]} -eq 0 ]; then
  mapfile -t scenes < <(python3 -c "import json,sys; print('\n'.join(json.load(open('$refs/results.json')).keys()))")
fi
csv=$out/render.csv
echo "scene,lsc_wall_s,pbrt_t64_s,speedup,samples_per_s,rays_per_s,peak_rss_mb,relmse,pbrt_relmse" > "$csv"
printf '%-24s %9s %9s %8s %12s %12s %9s %9s %9s\n' scene "lsc [s]" "pbrt [s]" speedup "samples/s" "rays/s" "RSS [MB]" relMSE "pbrt rel"
for s in "${scenes[@]}"; do
  file=$(python3 - "$refs" "$s" <<'PY'
import json, sys
refs, name = sys.argv[1], sys.argv[2]
for e in json.load(open(refs + "/scenes.json"))["scenes"]:
    if e["name"] == name: print(e["file"])
PY
)
  [ -n "$file" ] || { echo "$s: not in scenes.json"; continue; }
  t64=$(python3 -c "import json; print(json.load(open('$refs/results.json'))['$s']['time64_median_s'])")
  low=$(python3 -c "import json; r=json.load(open('$refs/results.json'))['$s']['low_a']; print(list(r.keys())[0] + '\t' + list(r.values())[0])")
  key=${low%%$'\t'*}; repl=${low#*$'\t'}
  dir=$(dirname "$refs/scenes/$file")
  # Only the named directive is replaced (as refs/tools/render_refs.py does);
  # the scene is read from standard input in its own directory so that its
  # relative paths resolve.
  directive=Sampler; [ "$key" = integrator ] && directive=Integrator
  log=$out/$s.log
  start=$(date +%s.%N)
  ( cd "$dir" && awk -v d="$directive" -v r="$repl" \
      'BEGIN{done=0} $1==d && !done {print r; done=1; next} {print}' "$(basename "$file")" |
    "$exe" --nthreads "$threads" --outfile "$out/$s.exr" - ) >"$log" 2>&1 || { echo "$s: FAILED (see $log)"; continue; }
  end=$(date +%s.%N)
  wall=$(python3 -c "print(f'{$end-$start:.2f}')")
  stats=$(grep -E '^lsc-pbrt stats:' "$log" | tail -1 || true)
  sps=$(sed -n 's/.*samples\/s \([^,]*\).*/\1/p' <<<"$stats"); sps=${sps:-?}
  rps=$(sed -n 's/.*rays\/s \([^,]*\).*/\1/p' <<<"$stats"); rps=${rps:-?}
  rss=$(sed -n 's/.*peak RSS \([0-9.]*\) MB.*/\1/p' <<<"$stats"); rss=${rss:-?}
  speed=$(python3 -c "print(f'{$t64/$wall:.2f}')")
  rel=?
  if [ -x "$relmse_exe" ] && [ -f "$refs/images/$s/ref.exr" ]; then
    rel=$("$relmse_exe" "$out/$s.exr" "$refs/images/$s/ref.exr" 2>/dev/null | sed -n 's/.*relMSE[ =:]*\([0-9.eE+-]*\).*/\1/p' | head -1)
    rel=${rel:-?}
  fi
  prel=$(python3 -c "import json; print(json.load(open('$refs/results.json'))['$s'].get('relmse_a', '?'))")
  printf '%-24s %9s %9s %8s %12s %12s %9s %9s %9s\n' "$s" "$wall" "$t64" "${speed}x" "$sps" "$rps" "$rss" "$rel" "$prel"
  echo "$s,$wall,$t64,$speed,$sps,$rps,$rss,$rel,$prel" >> "$csv"
done
echo "CSV: $csv"
