#!/usr/bin/env bash
# Fuzzing (docs/testing.md, "Fuzzing"): libFuzzer harnesses of tests/fuzz/ in a separate clang build
# (build-fuzz/, kernel instrumented with -fsanitize=fuzzer-no-link,address,undefined).
#
#   tools/fuzz.sh build [cmake args]  configure and build build-fuzz/
#   tools/fuzz.sh regress             every kept finding (tests/fuzz/regressions/TARGET/) once through its harness
#   tools/fuzz.sh ci [SECONDS]        build, regress, then all harnesses in turn, SECONDS in all (default 60);
#                                     fresh corpora from the seeds, libFuzzer's random seed fixed (-seed=1:
#                                     every machine walks the same inputs, a faster one further); any
#                                     finding fails (exit 1)
#   tools/fuzz.sh campaign [SECONDS]  the long campaign: each harness SECONDS (default 3600) on its persistent
#                                     corpus build-fuzz/corpus/TARGET, one process; findings go to
#                                     build-fuzz/findings/TARGET/; prints executions, coverage, findings
#   tools/fuzz.sh coverage            edges of the parser sources covered by the campaign's corpora
#   tools/fuzz.sh TARGET [libFuzzer args]   one harness on its campaign corpus (e.g. config -runs=1000)
#
# Targets: config set sweep compare aggregate_csv h5md checkpoint plugin. Environment: AGGFLOW_FUZZ_TARGETS
# (a subset, space-separated), AGGFLOW_FUZZ_DIR (default build-fuzz).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
dir=${AGGFLOW_FUZZ_DIR:-build-fuzz}
targets=(${AGGFLOW_FUZZ_TARGETS:-config set sweep compare aggregate_csv h5md checkpoint plugin})
mode=${1:-ci}
shift || true

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:symbolize=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export TMPDIR=${TMPDIR:-/tmp}

build() {
  tools/install-deps.sh --fuzz
  local launcher=()
  if command -v ccache >/dev/null 2>&1; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache); fi
  CC=clang CXX=clang++ cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAGGFLOW_FUZZ=ON \
    -DAGGFLOW_PCH=ON -DAGGFLOW_WERROR=ON "${launcher[@]}" "$@" >/dev/null
  cmake --build "$dir" -j"$(nproc)"
  "$dir/tests/fuzz/fuzz_make_dict" > "$dir/config.dict"
}

harness() { echo "$(abs "$dir")/tests/fuzz/fuzz_$1"; }

# Extra libFuzzer options of a target.
options() {
  local o=(-timeout=10 -rss_limit_mb=2048 -print_final_stats=1) d
  d=$(abs "$dir")
  case "$1" in
    config|set|sweep|compare) o+=(-dict="$d/config.dict" -max_len=8192) ;;
    aggregate_csv) o+=(-dict="$root/tests/fuzz/csv.dict" -max_len=8192) ;;
    # HDF5 sizes some metadata buffers by what a corrupt file says (gigabytes) and then fails to fill
    # them from a small file: virtual memory that production never touches. The limit that matters
    # is the resident memory (-rss_limit_mb), so a single large malloc is not a finding here.
    h5md|checkpoint) o+=(-max_len=65536 -malloc_limit_mb=65536) ;;
    plugin) o+=(-max_len=262144) ;;
  esac
  printf '%s\n' "${o[@]}"
}

# The shipped inputs of a target, and its hand-written seeds, into directory $2.
seed() {
  local t=$1 out=$2
  mkdir -p "$out"
  case "$t" in
    config) find configs tests/data -name '*.yaml' ! -name 'sweep-*' ! -name 'compare-*' -exec cp {} "$out/" \; ;;
    sweep) cp configs/sweep-*.yaml "$out/" ;;
    compare) cp configs/compare-*.yaml "$out/" ;;
    aggregate_csv) cp configs/aggregates/*.csv configs/validation/*.csv "$out/" ;;
    plugin) cp "$dir"/tests/fuzz/seed-plugins/*.so "$out/" ;;
  esac
  if [ -d "tests/fuzz/seeds/$t" ]; then cp "tests/fuzz/seeds/$t/"* "$out/"; fi
}

regress() {
  local failed=0
  for t in "${targets[@]}"; do
    local d="tests/fuzz/regressions/$t"
    [ -d "$d" ] && [ -n "$(ls -A "$d")" ] || continue
    echo "fuzz regress $t: $(ls "$d" | wc -l) inputs"
    if ! "$(harness "$t")" $(options "$t") "$d"/* >"$dir/regress-$t.log" 2>&1; then
      echo "fuzz regress $t: FAILED (log: $dir/regress-$t.log)"; tail -30 "$dir/regress-$t.log"; failed=1
    fi
  done
  return $failed
}

abs() { case "$1" in /*) echo "$1" ;; *) echo "$root/$1" ;; esac; }

# run TARGET SECONDS CORPUS FINDINGS LOG: one libFuzzer process, run from $TMPDIR; its exit status.
run() {
  local t=$1 secs=$2 corpus findings log=$5
  corpus=$(abs "$3"); findings=$(abs "$4")
  mkdir -p "$corpus" "$findings"
  (cd "$TMPDIR" && "$(harness "$t")" $(options "$t") ${AGGFLOW_FUZZ_EXTRA:-} -max_total_time="$secs" \
      -artifact_prefix="$findings/" "$corpus") >"$log" 2>&1
}

stats() {  # TARGET LOG: one table row
  local t=$1 log=$2
  local execs cov ft corp
  execs=$(grep -o 'stat::number_of_executed_units: [0-9]*' "$log" | tail -1 | awk '{print $2}')
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | awk '{print $2}')
  ft=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | awk '{print $2}')
  corp=$(grep -o 'corp: [0-9]*' "$log" | tail -1 | awk '{print $2}')
  printf '%-14s %12s %8s %8s %8s\n' "$t" "${execs:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}"
}

case "$mode" in
  build) build "$@" ;;
  regress) regress ;;
  ci)
    total=${1:-60}
    build
    regress
    per=$(( total / ${#targets[@]} > 0 ? total / ${#targets[@]} : 1 ))  # about SECONDS in all
    tmp=$(mktemp -d "$TMPDIR/aggflow-fuzz-ci.XXXXXX")
    trap 'rm -rf "$tmp"' EXIT
    status=0
    printf '%-14s %12s %8s %8s %8s\n' target executions cov ft corpus
    for t in "${targets[@]}"; do
      seed "$t" "$tmp/corpus-$t"
      if ! AGGFLOW_FUZZ_EXTRA="-seed=1" run "$t" "$per" "$tmp/corpus-$t" "$dir/findings-ci/$t" "$dir/ci-$t.log"; then
        echo "fuzz ci $t: FINDING (log: $dir/ci-$t.log, input in $dir/findings-ci/$t/)"; tail -40 "$dir/ci-$t.log"; status=1
      fi
      stats "$t" "$dir/ci-$t.log"
    done
    exit $status
    ;;
  campaign)
    secs=${1:-3600}
    [ -x "$(harness config)" ] || build
    status=0
    printf '%-14s %12s %8s %8s %8s\n' target executions cov ft corpus
    for t in "${targets[@]}"; do
      seed "$t" "$dir/corpus/$t"
      if ! run "$t" "$secs" "$dir/corpus/$t" "$dir/findings/$t" "$dir/campaign-$t.log"; then
        echo "fuzz campaign $t: FINDING (log: $dir/campaign-$t.log, input in $dir/findings/$t/)"; status=1
      fi
      stats "$t" "$dir/campaign-$t.log"
    done
    exit $status
    ;;
  coverage)
    for t in "${targets[@]}"; do
      (cd "$TMPDIR" && "$(harness "$t")" $(options "$t") -runs=0 -print_coverage=1 "$(abs "$dir")/corpus/$t") \
        >"$dir/coverage-$t.log" 2>&1 || true
    done
    python3 tools/fuzz_coverage.py "$dir" "${targets[@]}"
    ;;
  *)
    t=$mode
    mkdir -p "$dir/corpus/$t" "$dir/findings/$t"
    d=$(abs "$dir")
    cd "$TMPDIR" && exec "$(harness "$t")" $(options "$t") -artifact_prefix="$d/findings/$t/" "$@" "$d/corpus/$t"
    ;;
esac
