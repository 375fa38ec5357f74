#!/usr/bin/env bash
# The reference case's first revolution with the study's explicit update (configs/reference.yaml,
# semi_implicit euler at 3e-9 s) and with `overdamped` (configs/reference-overdamped.yaml, run to
# strain 12.7 as the explicit one), run at the same time so that both see the same machine; cost as
# process CPU time (user + sys). The overdamped run lasts seconds against the explicit one's
# minutes, so it runs again and again, one run after another, for as long as the explicit run lasts
# (at least REPEAT times, default 3), and the ratio uses the median of its CPU times: both then
# sample the same minutes of the machine (a single short run measures whatever else the machine did
# in its second). Prints <Df> over the revolution, Df_final and the cost ratio
# (studies/work-precision/README.md, "overdamped"). Both use the tangential law FORM (default
# two_spring, the default law; configs/reference.yaml pins split for its documented results). Then
# 100 revolutions of the reference case with `overdamped` as configs/reference-overdamped.yaml ships
# it (checkpoints once per revolution), against a third of the explicit revolution
# (studies/benchmarks/overdamped.md).
#   tools/bench/overdamped_vs_explicit.sh [build/aggflow] [OUT] [REPEAT] [FORM]
set -euo pipefail
AGG=${1:-build/aggflow}
OUT=${2:-build/bench-overdamped}
REPEAT=${3:-3}
FORM=${4:-two_spring}
rm -rf "$OUT" && mkdir -p "$OUT"
run() {  # name config sets...
  local name=$1 cfg=$2; shift 2
  /usr/bin/time -f "%U %S %e" -o "$OUT/$name.time" "$AGG" --quiet run "$cfg" --out "$OUT/$name" \
    --set "interactions[2].form=$FORM" --set outputs=[] "$@" >/dev/null 2>"$OUT/$name.err"
}
no_ckpt=(--set run.checkpoint_interval_strain=0)
run explicit configs/reference.yaml "${no_ckpt[@]}" &
explicit=$!
k=0
while [ "$k" -lt "$REPEAT" ] || kill -0 "$explicit" 2>/dev/null; do
  k=$((k + 1))
  run "overdamped$k" configs/reference-overdamped.yaml --set run.duration_strain=12.7 --set run.until_steady=false "${no_ckpt[@]}"
done
wait
run hundred configs/reference-overdamped.yaml --set run.duration_strain=1256.64 --set run.until_steady=false
/usr/bin/python3 - "$OUT" "$k" "$FORM" <<'PY'
import json, statistics, sys
out, repeat, form = sys.argv[1], int(sys.argv[2]), sys.argv[3]
def load(n):
    j = json.load(open(f"{out}/{n}/summary.json"))
    u, s, e = map(float, open(f"{out}/{n}.time").read().split()[-3:])
    return dict(df=j["df_mean_last_rotation"], final=j["df_final"], cpu=u + s, wall=e,
                steps=j.get("overdamped", {}).get("internal_steps", j["steps"]))
ex = load("explicit")
od = [load(f"overdamped{k}") for k in range(1, repeat + 1)]
cpus = sorted(r["cpu"] for r in od)
med = statistics.median(cpus)
print(f"tangential law: form {form}")
print(f"explicit   <Df> {ex['df']:.6f}  Df_final {ex['final']:.6f}  steps {ex['steps']}  cpu {ex['cpu']:.1f} s  wall {ex['wall']:.1f} s")
print(f"overdamped <Df> {od[0]['df']:.6f}  Df_final {od[0]['final']:.6f}  steps {od[0]['steps']}  "
      f"cpu median {med:.2f} s of {repeat} runs (min {cpus[0]:.2f}, max {cpus[-1]:.2f})")
if len({(r["df"], r["final"], r["steps"]) for r in od}) != 1:
    print("warning: the overdamped runs differ from each other")
print(f"|<Df> difference| {abs(ex['df'] - od[0]['df']):.4f}; cost ratio explicit/overdamped (CPU, median) "
      f"{ex['cpu'] / med:.1f} (range {ex['cpu'] / cpus[-1]:.1f}-{ex['cpu'] / cpus[0]:.1f})")
h = load("hundred")
print(f"overdamped, 100 revolutions: cpu {h['cpu']:.1f} s, wall {h['wall']:.1f} s, steps {h['steps']}; "
      f"one explicit revolution / 100 overdamped revolutions (CPU) {ex['cpu'] / h['cpu']:.2f}")
PY
