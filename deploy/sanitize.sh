#!/usr/bin/env bash
# The sanitizer job (issue 13): builds Colocate with clang in Debug (-O1) with AddressSanitizer,
# UndefinedBehaviorSanitizer and libFuzzer coverage into ${COLOCATE_SANITIZE_DIR:-build-sanitize},
# runs the unit tests (labels calib, idl, storage, clients/io, clients/devices: the mathematics,
# the wire checks and DDS participants, the store and its crash tests, the file readers and the
# device drivers on a pseudo-terminal and sockets; the CLI, server and end-to-end suites, which build
# the whole tree again and spend their time in uninstrumented Fast DDS, run in the Release job),
# replays each fuzz target's seeds, then fuzzes each target for a bounded time.
#
#   deploy/sanitize.sh                       # what CI runs: unit tests + 30 s per fuzz target
#   deploy/sanitize.sh --fuzz-seconds 600    # a longer fuzzing run
#   deploy/sanitize.sh --fuzz-only           # skip the unit tests
#
# Findings (crash-*, leak-*, timeout-* files) are left in $build/fuzz-findings/<target>/; the
# corpus grown by a run in $build/fuzz-corpus/<target>/ (start a later run from it).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${COLOCATE_SANITIZE_DIR:-$root/build-sanitize}"
fuzz_seconds=30
unit_tests=1
while [ $# -gt 0 ]; do
  case "$1" in
    --fuzz-seconds)
      [ $# -ge 2 ] || { echo "sanitize.sh: --fuzz-seconds needs a number of seconds" >&2; exit 2; }
      fuzz_seconds="$2"; shift 2 ;;
    --fuzz-only) unit_tests=0; shift ;;
    -h|--help) sed -n '2,15p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) echo "sanitize.sh: unknown option '$1' (see --help)" >&2; exit 2 ;;
  esac
done
# libFuzzer reads -max_total_time=0 as "forever".
case "$fuzz_seconds" in ''|*[!0-9]*|0) echo "sanitize.sh: --fuzz-seconds takes a whole number > 0" >&2; exit 2 ;; esac

"$root/deploy/install-deps.sh"
# -g1 (line tables only): a sanitizer report's stack still names file and line; full debug
# information made the instrumented build and its links the longest part of CI (issue 13's
# 45-minute budget). Debug a finding with a -g build of its own.
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Debug \
  "-DCMAKE_CXX_FLAGS_DEBUG=-g1 -O1" -DCOLOCATE_SANITIZE=ON -DCOLOCATE_FUZZ=ON \
  -DCOLOCATE_BUILD_BENCHMARKS=OFF -DCOLOCATE_WERROR=ON >/dev/null

# Every report is an error; leaks included. Fast DDS keeps process-wide singletons alive until
# exit, which LeakSanitizer would report from tests that create participants.
# new_delete_type_mismatch=0: Debian's libfastrtps 2.9 deletes a reader of its own with a mismatched
# size (tests/idl/dds/asan_options.cpp); the programs the tests spawn link no such default.
export ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:new_delete_type_mismatch=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$root/deploy/lsan-fastdds.supp"

start=$(date +%s)
# The instrumented build costs about twice the Release one: only what these suites run is built.
if [ "$unit_tests" -eq 1 ]; then
  cmake --build "$build" -j "$(nproc)" --target colocate_tests_calib colocate_tests_idl \
    colocate_tests_storage colocate_tests_clients_io colocate_tests_clients_devices \
    colocate_fuzzers
  # Excluded: the tests that are statistics over many seeded workbenches, not memory safety. Each
  # takes 3-8 min under ASan at -O1 (15-55 s in Release, which runs them all), and the Debug
  # build's numerics put one NEES at 0.68 against its 0.7 bound (0.74 in Release). Their code runs
  # here in the smaller tests of the same units, their refusal tests included:
  #   the tracker registration's 60-seed and the chained registration's 50-seed NEES, the
  #   head-level error, the corrected readings' predicted error, the PHANToM acceptance over its
  #   seeds, the chained screen registration's, world frame's and pivot's 50-seed NEES; of the
  #   PHANToM's full calibration on five seeds, the first one runs here (each took 16-29 s).
  (cd "$build" && ctest --output-on-failure -j "$(nproc)" --timeout 900 -L '^(calib|idl|storage|fuzz|clients/io|clients/devices)$' \
    -E '^(TrackerRegistrationUncertaintyTest\.TheCovarianceMatchesTheErrors|HeadLevelErrorTest\.|Chained(Registration|Screen)UncertaintyTest\.TheCalibratedTables|ChainedPivotUncertaintyTest\.|ChainedWorldUncertaintyTest\.(TheTables|WithPrecise)|TrackerUncertaintyTest\.ThePredictedErrorOfCorrectedReadings|PhantomAcceptanceTest\.RightCalibrationsAreAccepted|Seeds/PhantomAccuracyTest\..*/[2-5])')
else
  cmake --build "$build" -j "$(nproc)" --target colocate_fuzzers
fi
echo "sanitize: build and unit tests $(( $(date +%s) - start )) s"

mkdir -p "$build/fuzz-corpus/wire_messages"
"$build/tests/fuzz/wire_seeds" "$build/fuzz-corpus/wire_messages"
# Fuzzes one target for $fuzz_seconds into its corpus; its log and any finding in its findings
# directory. Exit status: libFuzzer's (non-zero: a finding).
fuzz_target() {
  local target="$1" corpus="$build/fuzz-corpus/$1" findings="$build/fuzz-findings/$1"
  mkdir -p "$corpus" "$findings"
  local seeds=()
  if [ -d "$root/tests/fuzz/corpus/$target" ]; then seeds=("$root/tests/fuzz/corpus/$target"); fi
  # -malloc_limit_mb: a decoder that allocates far beyond its input is a finding, not a pause.
  "$build/tests/fuzz/${target}_fuzz" -max_total_time="$fuzz_seconds" -timeout=10 \
    -malloc_limit_mb=512 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$findings/" "$corpus" "${seeds[@]}" 2>"$findings/log.txt"
}

# Each libFuzzer process uses one core: the targets run as many at a time as there are cores.
targets=(csv_readers estimate_parsers device_streams wire_messages)
failed=()
pids=()
# A stopped job (CI's timeout, ^C) takes its fuzzers with it.
trap 'kill "${pids[@]}" 2>/dev/null || true' EXIT
trap 'exit 130' INT TERM
for ((first = 0; first < ${#targets[@]}; first += $(nproc))); do
  wave=("${targets[@]:first:$(nproc)}")
  pids=()
  for target in "${wave[@]}"; do
    fuzz_target "$target" &
    pids+=("$!")
  done
  for i in "${!wave[@]}"; do
    wait "${pids[$i]}" || failed+=("${wave[$i]}")
  done
done
for target in "${targets[@]}"; do
  findings="$build/fuzz-findings/$target"
  if [[ " ${failed[*]} " == *" $target "* ]]; then
    echo "sanitize: $target found a fault; its input is in $findings/" >&2
    tail -40 "$findings/log.txt" >&2
    continue
  fi
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$findings/log.txt" | grep -o '[0-9]*$' || echo "?")
  echo "sanitize: fuzzed $target for ${fuzz_seconds} s: $runs executions, no finding"
done
[ ${#failed[@]} -eq 0 ] || exit 1
echo "sanitize: done in $(( $(date +%s) - start )) s"
