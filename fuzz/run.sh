#!/bin/sh
# Runs libFuzzer targets for a while each, one after another:
#   fuzz/run.sh BUILD_DIR SECONDS TARGET...
# Each target grows its working corpus in BUILD_DIR/fuzz-corpus/TARGET,
# seeded from fuzz/corpus/TARGET; crashes, leaks, timeouts and OOMs are saved
# as BUILD_DIR/fuzz-artifacts/TARGET-* and make the script fail.
set -u
build=$1
seconds=$2
shift 2
root=$(cd "$(dirname "$0")/.." && pwd)
status=0
for t in "$@"; do
    case $t in
    scene) maxlen=65536; extra="-dict=$root/fuzz/rib.dict" ;;
    obj) maxlen=65536; extra="" ;;
    png|exr|texture) maxlen=262144; extra="" ;;
    *) echo "fuzz: unknown target '$t'" >&2; exit 2 ;;
    esac
    corpus=$build/fuzz-corpus/$t
    artifacts=$build/fuzz-artifacts
    mkdir -p "$corpus" "$artifacts"
    log=$build/fuzz-$t.log
    echo "fuzz: $t for $seconds s (log: $log)"
    start=$(date +%s)
    # stdin from /dev/null: a fuzzed ReadArchive "/dev/stdin" must not wait.
    UBSAN_OPTIONS=halt_on_error=1:abort_on_error=1:print_stacktrace=1 \
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 \
    "$build/fuzz/fuzz_$t" $extra -max_len=$maxlen -timeout=10 -rss_limit_mb=2048 \
        -max_total_time="$seconds" -print_final_stats=1 \
        -artifact_prefix="$artifacts/$t-" "$corpus" "$root/fuzz/corpus/$t" \
        </dev/null >"$log" 2>&1
    rc=$?
    elapsed=$(( $(date +%s) - start ))
    execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | head -n 1)
    echo "fuzz: $t: exit $rc, ${execs:-?} executions in $elapsed s"
    if [ $rc -ne 0 ]; then
        status=1
        grep -E "ERROR|SUMMARY|Test unit written" "$log" | head -5 >&2
    fi
done
exit $status
