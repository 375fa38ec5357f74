#!/bin/bash
# Short benchmark for CI (< 60 s): records speed figures, never fails on speed.
#
#   tools/bench/regression.sh OUTDIR [--build DIR]      (DIR default: build/)
#
# Writes OUTDIR/regression.json (and appends one line to OUTDIR/regression.csv):
#   - DEM: the reference case (configs/reference.yaml, tangential springs included, outputs: [],
#     1 thread) over a strain of 0.02 (75,000 steps of 1e-9 s): summary.json time_per_step_s
#     (wall clock inside the loop) and the process CPU time per step (user + sys, set-up included);
#   - lattice: build/tools/bench_lbm --sizes 32 --threads 1 --precision double (Eggels-Somers,
#     two-lattice and AA schemes), MLUPS and cpu_share;
#   - the machine: nproc, CPU model, load average, git commit.
# The machine may be shared: compare figures only with cpu_share / load in view.
# Exit status: 0 whatever the speed (a failed run is recorded as "status": "failed"); 2 if OUTDIR is
# missing or a binary is not built.
set -uo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build="$root/build"
out=""
while [ $# -gt 0 ]; do
  case "$1" in
    --build) build=$2; shift 2 ;;
    -h|--help) sed -n 2,17p "$0"; exit 0 ;;
    *) out=$1; shift ;;
  esac
done
[ -n "$out" ] || { echo "usage: regression.sh OUTDIR [--build DIR]" >&2; exit 2; }
agg="$build/aggflow"; lbm="$build/tools/bench_lbm"
for b in "$agg" "$lbm"; do
  [ -x "$b" ] || { echo "regression.sh: $b is not built" >&2; exit 2; }
done
mkdir -p "$out"
PY=/usr/bin/python3
[ -x "$PY" ] || PY=python3
strain=0.02
t0=$(date +%s.%N)
timecmd=()
[ -x /usr/bin/time ] && timecmd=(/usr/bin/time -f "%U %S" -o "$out/dem.time")
dem_status=ok
OMP_NUM_THREADS=1 "${timecmd[@]}" "$agg" run "$root/configs/reference.yaml" --quiet --out "$out/dem" \
  --set 'outputs=[]' --set run.threads=1 --set run.duration_strain=$strain \
  --set run.dt_s=1e-9 --set integrator.position_update=study >"$out/dem.log" 2>&1 || dem_status=failed
t1=$(date +%s.%N)
lbm_status=ok
"$lbm" --sizes 32 --threads 1 --precision double --min-time 0.5 --json "$out/lbm.json" >"$out/lbm.log" 2>&1 || lbm_status=failed
t2=$(date +%s.%N)

"$PY" - "$out" "$dem_status" "$lbm_status" "$strain" "$t0" "$t1" "$t2" "$(git -C "$root" rev-parse --short HEAD 2>/dev/null)" <<'EOF'
import json, os, sys, datetime
out, dem_status, lbm_status, strain = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
t0, t1, t2 = map(float, sys.argv[5:8])
rec = {"date": datetime.datetime.utcnow().isoformat(timespec="seconds") + "Z", "commit": sys.argv[8],
       "nproc": os.cpu_count(), "load_average": open("/proc/loadavg").read().split()[:3]}
for line in open("/proc/cpuinfo"):
    if line.startswith("model name"):
        rec["cpu_model"] = line.split(":", 1)[1].strip()
        break
dem = {"status": dem_status, "case": "configs/reference.yaml", "strain": strain, "process_wall_s": t1 - t0}
try:
    s = json.load(open(os.path.join(out, "dem", "summary.json")))
    dem.update(steps=s["steps"], time_per_step_s=s["time_per_step_s"], wall_time_s=s.get("wall_time_s"),
               df_final=s.get("df_final"), run_status=s.get("status"))
    if os.path.exists(os.path.join(out, "dem.time")):
        u, st = open(os.path.join(out, "dem.time")).read().split()[-2:]
        dem["cpu_s"] = float(u) + float(st)
        dem["cpu_per_step_s"] = dem["cpu_s"] / s["steps"]
except Exception as e:  # noqa: BLE001
    dem["status"] = "failed"
    dem["error"] = str(e)
lbm = {"status": lbm_status, "process_wall_s": t2 - t1}
try:
    lbm["results"] = json.load(open(os.path.join(out, "lbm.json")))
except Exception as e:  # noqa: BLE001
    lbm["status"] = "failed"
    lbm["error"] = str(e)
rec["dem"], rec["lbm_32"] = dem, lbm
json.dump(rec, open(os.path.join(out, "regression.json"), "w"), indent=2)
csvp = os.path.join(out, "regression.csv")
new = not os.path.exists(csvp)
mlups = {r["scheme"]: r["mlups"] for r in lbm.get("results", [])}
share = min((r.get("cpu_share", 1) for r in lbm.get("results", [])), default=None)
with open(csvp, "a") as f:
    if new:
        f.write("date,commit,load1,dem_time_per_step_s,dem_cpu_per_step_s,lbm32_two_lattice_mlups,lbm32_aa_mlups,lbm_cpu_share\n")
    f.write(f"{rec['date']},{rec['commit']},{rec['load_average'][0]},{dem.get('time_per_step_s', '')},"
            f"{dem.get('cpu_per_step_s', '')},{mlups.get('two_lattice', '')},{mlups.get('aa', '')},{share}\n")
print(f"regression: DEM {dem.get('time_per_step_s', float('nan')) * 1e6:.2f} us/step wall, "
      f"{dem.get('cpu_per_step_s', float('nan')) * 1e6:.2f} us/step CPU ({dem['status']}); "
      f"LBM 32^3 {mlups} MLUPS ({lbm['status']}, cpu share {share}); load {rec['load_average']}; -> {out}/regression.json")
EOF
exit 0
