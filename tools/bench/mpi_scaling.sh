#!/bin/bash
# Strong and weak scaling of the lattice split over MPI ranks (studies/benchmarks/lbm.md, "MPI").
#
#   tools/bench/mpi_scaling.sh OUTDIR [--build DIR] [--steps N] [--only ibm]
#
# Runs `aggflow run` on the lattice benchmarks (configs/bench/lattice-128.yaml, lattice-200.yaml,
# moving walls, double precision) with 1 rank x 1 thread, 1 rank x 2 threads, 2 ranks x 1 thread and
# (oversubscribed, for correctness only) 4 ranks x 1 thread; weak scaling with 128 x 64 x 128 nodes
# per rank; and the reduced LBM+IBM aggregate run (configs/lbm-ibm-aggregate-reduced.yaml, strain
# 0.01) on 1 rank x 1 and 2 threads, 2 ranks and 4 ranks (oversubscribed on 2 cores), the last with
# the slabs sized by the nodes and the markers (the default) and with even slabs (slab_marker_cost 0):
# the IBM's cost per rank (CPU time of the coupling, its communication excluded, so that ranks sharing
# a core are not charged for each other), its markers, and each rank's work per lattice step (its
# nodes at the one-rank run's lattice cost per node, plus its IBM CPU time). `--only ibm` runs the IBM rows alone. Every
# figure of a table comes from the same invocation (one machine, one moment). Writes
# OUTDIR/mpi_scaling.md (tables) and OUTDIR/mpi_scaling.json.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build="$root/build"
out=""
steps=40
only=""
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    *) out=$1; shift ;;
  esac
done
[ -n "$out" ] || { echo "usage: $0 OUTDIR [--build DIR] [--steps N]" >&2; exit 2; }
[ -x "$build/aggflow" ] || { echo "$build/aggflow is not built" >&2; exit 2; }
mkdir -p "$out"
mpirun="mpirun --allow-run-as-root --oversubscribe"
dt=1e-9
dur=$(python3 -c "print($steps * $dt)")

run() {  # name ranks threads config [--set ...]
  local name=$1 k=$2 t=$3 cfg=$4
  shift 4
  local dir="$out/runs/$name"
  rm -rf "$dir"
  local cmd=("$build/aggflow" -q run "$cfg" --out "$dir" --set run.threads="$t" "$@")
  if [ "$k" -gt 1 ]; then
    OMP_NUM_THREADS=$t $mpirun -np "$k" "${cmd[@]}" >/dev/null 2>&1
  else
    OMP_NUM_THREADS=$t "${cmd[@]}" >/dev/null 2>&1
  fi
  echo "$name $k $t"
}

if [ "$only" != ibm ]; then
  for n in 128 200; do
    cfg="$root/configs/bench/lattice-$n.yaml"
    for kt in "1 1" "1 2" "2 1" "4 1"; do
      set -- $kt
      run "strong-$n-${1}x$2" "$1" "$2" "$cfg" --set run.duration_s="$dur"
    done
  done
  for k in 1 2; do
    run "weak-${k}x1" "$k" 1 "$root/configs/bench/lattice-128.yaml" --set run.duration_s="$dur" --set flow.ny=$((64 * k))
  done
fi
ibm=("$root/configs/lbm-ibm-aggregate-reduced.yaml" --set run.duration_strain=0.01
     --set run.sample_interval_strain=0.0025 --set flow.field_interval=0 --set 'outputs=[]')
for kt in "1 1" "1 2" "2 1" "4 1"; do
  set -- $kt
  run "ibm-${1}x$2" "$1" "$2" "${ibm[@]}"
done
run "ibm-4x1-even" 4 1 "${ibm[@]}" --set flow.slab_marker_cost=0

python3 - "$out" "$only" <<'PY'
import json, os, platform, subprocess, sys
out, only = sys.argv[1], sys.argv[2]
def load(name):
    with open(os.path.join(out, "runs", name, "summary.json")) as f:
        return json.load(f)
cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), "?")
rows, data = [], {}
name = "mpi_scaling_ibm" if only == "ibm" else "mpi_scaling"
lines = [f"Machine: {cpu}, {os.cpu_count()} cores; one invocation of tools/bench/mpi_scaling.sh "
         f"(load average at the end {os.getloadavg()[0]:.2f}).", ""]
def table(title, names):
    lines.append(f"### {title}")
    lines.append("")
    lines.append("| run | ranks x threads | grid | MLUPS total | MLUPS per rank | halo MB per step per rank | halo wait, % of step (rank 0) | status |")
    lines.append("|---|---|---|---|---|---|---|---|")
    for n in names:
        s = load(n)
        m = s["lbm"].get("mpi", {})
        k = m.get("ranks", 1)
        g = "x".join(str(v) for v in s["lbm"]["grid"])
        wait = 100 * m["halo_wait_s_rank0"] / m["step_s_rank0"] if m.get("step_s_rank0") else 0.0
        t = s["threads"]
        lines.append(f"| {n} | {k} x {t} | {g} | {s['mlups']:.1f} | {s['mlups'] / k:.1f} | "
                     f"{m.get('halo_bytes_per_step_per_rank', 0) / 1e6:.2f} | {wait:.1f} | {s['status']} |")
        data[n] = {"ranks": k, "threads": t, "grid": s["lbm"]["grid"], "mlups": s["mlups"],
                   "mpi": m, "status": s["status"]}
    lines.append("")
if only != "ibm":
    table("Strong scaling, 128^3", [f"strong-128-{kt}" for kt in ("1x1", "1x2", "2x1", "4x1")])
    table("Strong scaling, 200^3", [f"strong-200-{kt}" for kt in ("1x1", "1x2", "2x1", "4x1")])
    table("Weak scaling, 128 x 64 x 128 nodes per rank", ["weak-1x1", "weak-2x1"])
lines.append(f"### LBM+IBM, reduced aggregate run (72^3, 50 particles, {load('ibm-1x1')['ibm']['markers_total']} markers, strain 0.01)")
lines.append("")
lines.append("IBM CPU: CPU seconds of the coupling per lattice step, its exchanges and reductions excluded; "
             "per rank: the busiest rank's, and every rank's. Markers: the mean number a rank works on.")
lines.append("")
lines.append("Work: a rank's nodes at the one-rank run's lattice seconds per node, plus its IBM CPU seconds, per "
             "lattice step; the busiest rank's sets the step when every rank has its own core.")
lines.append("")
lines.append("| run | ranks x threads | slab rows | lattice s per lattice step (rank 0) | IBM wall s per lattice step (rank 0) "
             "| IBM CPU s per lattice step, busiest rank | IBM CPU s per lattice step, every rank | markers per rank "
             "| work s per lattice step, busiest rank | wall s |")
lines.append("|---|---|---|---|---|---|---|---|---|---|")
names = ("ibm-1x1", "ibm-1x2", "ibm-2x1", "ibm-4x1", "ibm-4x1-even")
one = load("ibm-1x1")
node_s = one["ibm"]["cost_per_lattice_step_s"]["lattice"] / (one["lbm"]["grid"][0] * one["lbm"]["grid"][1] * one["lbm"]["grid"][2])
for n in names:
    s = load(n)
    k = s["lbm"].get("mpi", {}).get("ranks", 1)
    c = s["ibm"]["cost_per_lattice_step_s"]
    steps = s["ibm"]["timing_s"]["lattice_steps"]
    m = s["ibm"].get("mpi", {})
    cpus = [t / steps for t in m.get("ibm_cpu_s", [s["ibm"]["timing_s"]["ibm_cpu"]])]
    markers = m.get("markers_mean", [s["ibm"]["markers_total"]])
    slab = s["lbm"].get("mpi", {}).get("slab_rows", [s["lbm"]["grid"][1]])
    rows = "/".join(str(r) for r in slab)
    g = s["lbm"]["grid"]
    work = [r * g[0] * g[2] * node_s + t for r, t in zip(slab, cpus)]
    lines.append(f"| {n} | {k} x {s['threads']} | {rows} | {c['lattice']:.4f} | {c['ibm']:.4f} | {max(cpus):.4f} | "
                 f"{', '.join(f'{t:.4f}' for t in cpus)} | {', '.join(f'{x:.0f}' for x in markers)} | {max(work):.4f} "
                 f"| {s['wall_time_s']:.1f} |")
    data[n] = {"ranks": k, "mlups": s["mlups"], "cost": c, "ibm_cpu_per_step": cpus, "markers": markers,
               "slab_rows": slab, "work_per_step": work, "wall_s": s["wall_time_s"], "df_final": s["df_final"]}
same = len({data[n]["df_final"] for n in names}) == 1
lines.append("")
lines.append(f"Df at the end identical on every layout: {same}.")
open(os.path.join(out, name + ".md"), "w").write("\n".join(lines) + "\n")
json.dump({"machine": cpu, "runs": data}, open(os.path.join(out, name + ".json"), "w"), indent=1)
print("\n".join(lines))
PY
