#!/usr/bin/env bash
# The whole test suite (the README's test command). Installs what is missing and builds first.
#   tools/test.sh              default suite (unit, physics, CLI, out-of-tree plugin): ctest -LE long
#   tools/test.sh --sanitize   unit tests in a separate AddressSanitizer + UBSan build (build-asan/)
#   tools/test.sh --long       also the long validation runs (ctest -L long)
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-default}
case "$mode" in
  --sanitize)
    tools/build.sh build-asan -DAGGFLOW_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo -DAGGFLOW_PCH=ON
    export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
    ctest --test-dir build-asan -L unit -LE long --output-on-failure -j"$(nproc)"
    ;;
  --long)
    tools/build.sh build
    ctest --test-dir build --output-on-failure -j"$(nproc)"
    ;;
  *)
    tools/build.sh build
    ctest --test-dir build -LE long --output-on-failure -j"$(nproc)"
    ;;
esac
