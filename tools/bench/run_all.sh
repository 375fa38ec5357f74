#!/bin/bash
# Regenerates every measurement behind studies/benchmarks/ in one go:
#
#   tools/bench/run_all.sh OUTDIR [--build DIR] [--skip NAME,...] [--only NAME,...]
#
# Each part writes OUTDIR/NAME.md (the tables the tool prints) and OUTDIR/NAME.log (stderr);
# OUTDIR/machine.txt records the machine, its load before and after, and the commit. Parts, in
# order (approximate wall time on the 2-core development machine, idle):
#   dem            build/tools/bench_dem --repeats 5                      (~1 min)
#   lbm            build/tools/bench_lbm (64, 128, 200 nodes; 1, 2 threads; double, single)  (~1 min)
#   lbm_scaling    build/tools/bench_lbm, 16 ... 200 nodes, 1 thread, double (domain size)   (~1 min)
#   generator      build/tools/bench_generator                            (~10 s)
#   large_n        build/tools/bench_rpy, N = 50 ... 10^4, 1 and 2 threads (~1 min)
#   large_n_runs   tools/bench/large_n_runs.py: overdamped runs against N, free draining and rpy (~8 min)
#   peers          tools/peers/compare.sh --reps 5 (LAMMPS, LIGGGHTS)     (~3 min)
#   lbm_peer       tools/peers/lbm_peer.sh --reps 3 (LAMMPS fix lb/fluid) (~4 min; builds the peer once, ~10 min)
#   work_precision tools/work_precision.py --breakage (DEM)               (~5 min)
#   lbm_work_precision tools/lbm_work_precision.py (lattice, coupled)     (~5 min)
#   ibm_tau        the IBM drag against tau (docs/ibm.md, "Retraction and tau")  (~2 min)
#   stability      tools/stability_stress.py                              (~1 min)
#   ibm            configs/lbm-ibm-aggregate-reduced.yaml, 1 thread       (~2 min)
#   ibm_scaling    the same aggregate in boxes of 16 ... 40 Rp, strain 0.002 (domain size)  (~2 min)
#   mpi_scaling    the lattice over 1, 2, 4 MPI ranks: strong, weak, LBM+IBM (tools/bench/mpi_scaling.sh) (~2 min)
#   reference      configs/reference.yaml in full: as shipped, the study's update at 2e-9 and 1e-9 s (~9 min)
# Run it on a quiet machine: the parts run one after the other and nothing else should run.
set -uo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build="$root/build" out="" skip="" only=""
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --skip) skip=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    -h|--help) sed -n 2,22p "$0"; exit 0 ;;
    *) out=$1; shift ;;
  esac
done
[ -n "$out" ] || { echo "usage: run_all.sh OUTDIR [--build DIR] [--skip NAME,...] [--only NAME,...]" >&2; exit 2; }
mkdir -p "$out"
out=$(cd "$out" && pwd)
PY=/usr/bin/python3
agg="$build/aggflow"
{
  echo "commit: $(git -C "$root" rev-parse --short HEAD)$(git -C "$root" diff --quiet || echo '+dirty')"
  echo "date: $(date -u +%FT%TZ)"
  echo "host: $(uname -n), $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')"
  echo "memory: $(free -g | awk '/Mem:/ {print $2}') GiB"
  echo "compiler: $(g++ --version | head -1)"
  echo "load before: $(cut -d' ' -f1-3 /proc/loadavg)"
} > "$out/machine.txt"
want() {
  [[ ",$skip," == *",$1,"* ]] && return 1
  [ -z "$only" ] || [[ ",$only," == *",$1,"* ]]
}
part() {  # part NAME COMMAND...: run one part, tables to NAME.md, diagnostics to NAME.log
  local name=$1; shift
  want "$name" || return 0
  echo "== $name: $* (load $(cut -d' ' -f1 /proc/loadavg))" >&2
  local t0=$SECONDS rc
  "$@" > "$out/$name.md" 2> "$out/$name.log"
  rc=$?
  echo "   rc $rc in $((SECONDS - t0)) s" >&2
  echo "$name: rc $rc $((SECONDS - t0)) s, load after $(cut -d' ' -f1-3 /proc/loadavg)" >> "$out/machine.txt"
}
ibm_scaling() {
  echo "| box (Rp) | nodes | lattice (ms / lattice step) | IBM (ms) | DEM (ms) | lattice MLUPS |"
  echo "|---|---|---|---|---|---|"
  for b in 16 24 32 40; do
    "$agg" run "$root/configs/lbm-ibm-aggregate-reduced.yaml" --quiet --out "$out/ibm-scaling-$b" \
      --set "flow.domain_rp=[$b, $b, $b]" --set flow.field_interval=0 --set outputs=[] \
      --set run.duration_strain=0.002 --set run.threads=1 >&2 || continue
    $PY - "$out/ibm-scaling-$b/summary.json" "$b" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); c = d["ibm"]["cost_per_lattice_step_s"]; n = (3 * int(sys.argv[2])) ** 3
print(f"| {sys.argv[2]} | {n} | {c['lattice'] * 1e3:.2f} | {c['ibm'] * 1e3:.2f} | {c['dem'] * 1e3:.3f} | {n / c['lattice'] / 1e6:.1f} |")
PY
  done
}
reference() {
  echo "| run | integrator.position_update | dt (s) | steps | wall (s) | <Df> last revolution | Df_final | broke |"
  echo "|---|---|---|---|---|---|---|---|"
  for v in "shipped::" "study-2ns:study:2e-9" "study-1ns:study:1e-9"; do
    IFS=: read -r name upd dt <<< "$v"
    sets=(--set outputs=[] --set run.threads=1)
    [ -n "$upd" ] && sets+=(--set integrator.position_update=$upd --set run.dt_s=$dt)
    "$agg" run "$root/configs/reference.yaml" --quiet --out "$out/reference-$name" "${sets[@]}" >&2
    $PY - "$out/reference-$name/summary.json" "$name" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
print(f"| {sys.argv[2]} | {d['config']['integrator'].get('position_update')} | {d['dt_s']:.3g} | {d['steps']} | "
      f"{d['wall_time_s']:.1f} | {d['df_mean_last_rotation']} | {d['df_final']} | {d['broke']} |")
PY
  done
}
part dem "$build/tools/bench_dem" --repeats 5
part lbm "$build/tools/bench_lbm" --json "$out/lbm.json"
part lbm_scaling "$build/tools/bench_lbm" --sizes 16,24,32,48,64,96,128,160,200 --threads 1 --precision double --streaming aa
part generator "$build/tools/bench_generator"
part large_n "$build/tools/bench_rpy" --sizes 50,200,1000,2000,5000,10000 --threads 1,2 --seconds 1
part large_n_runs "$PY" "$root/tools/bench/large_n_runs.py" "$out/large-n" --aggflow "$agg" \
  --table "$root/studies/benchmarks/data/large-n-cost.csv" --figure "$root/studies/benchmarks/large-n-cost.png"
part peers "$root/tools/peers/compare.sh" --reps 5 --aggflow "$agg" --out "$out/peers"
part lbm_peer "$root/tools/peers/lbm_peer.sh" --reps 3 --aggflow "$agg" --out "$out/lbm-peer"
part work_precision "$PY" "$root/tools/work_precision.py" --aggflow "$agg" --breakage --jobs 2 \
  --out "$out/work-precision" --figure "$root/studies/work-precision/work-precision-dem.png"
part lbm_work_precision "$PY" "$root/tools/lbm_work_precision.py" --aggflow "$agg" --jobs 1 \
  --out "$out/lbm-work-precision" --figures "$root/studies/work-precision"
part ibm_tau "$PY" "$root/tools/lbm_work_precision.py" --aggflow "$agg" --jobs 1 --part coupled --spacings 0.8 \
  --retractions 0.36,0,auto --taus 0.65,0.8,1.0,1.5 --out "$out/ibm-tau" --figures "$out/ibm-tau"
part stability "$PY" "$root/tools/stability_stress.py" --aggflow "$agg" --out "$out/stability"
part ibm "$agg" run "$root/configs/lbm-ibm-aggregate-reduced.yaml" --set run.threads=1 --set flow.field_interval=0 \
  --set outputs=[] --out "$out/ibm-reduced"
part ibm_scaling ibm_scaling
part mpi_scaling "$root/tools/bench/mpi_scaling.sh" "$out/mpi-scaling" --build "$build"
part reference reference
echo "load after: $(cut -d' ' -f1-3 /proc/loadavg)" >> "$out/machine.txt"
echo "run_all.sh: results in $out" >&2
