#!/usr/bin/env bash
# tools/sweep_archive.py (docs/studies.md, "Resume"): the finished cases of a sweep, saved and
# restored into an empty directory, count as finished there: the same sweep runs none of them again.
# Usage: sweep_archive.sh AGGFLOW SOURCE_DIR SWEEP_OUT WORK_DIR
set -euo pipefail
aggflow=$1 src=$2 sweep_out=$3 work=$4
rm -rf "$work" && mkdir -p "$work"
/usr/bin/python3 "$src/tools/sweep_archive.py" save "$sweep_out" "$work/archive"
test "$(ls "$work/archive/cases" | wc -l)" -eq 2
for c in "$work"/archive/cases/*; do
  test "$(ls "$c" | tr '\n' ' ')" = "case.json summary.json "
done
/usr/bin/python3 "$src/tools/sweep_archive.py" restore "$work/archive" "$work/run"
out=$("$aggflow" sweep "$src/tests/data/outputs-sweep.yaml" --out "$work/run" --no-report 2>&1)
echo "$out"
grep -q "2 cases, 2 already finished, 0 to run" <<<"$out"
# an unfinished case is not archived
sed -i 's/"status": *"[a-z]*"/"status": "interrupted"/' "$work/run/cases/a01/summary.json"
/usr/bin/python3 "$src/tools/sweep_archive.py" save "$work/run" "$work/archive2"
test "$(ls "$work/archive2/cases")" = "a02"
echo "sweep_archive: ok"
