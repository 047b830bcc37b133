#!/usr/bin/env bash
# Leak and memory-error check of both FMU binaries under valgrind (memcheck).
#
# Builds the reliability test binary of fmu-conformance (optimised test
# profile, debug info) and runs each FMU's `leak_check_driver` test under
#   valgrind --leak-check=full --error-exitcode=1
# It drives the real .so through the C ABI: 200 (plant) / 100 (controller)
# instance lives, a 5000-call fuzz run (FUZZ_CALLS overrides), the hostile
# FMU-state blobs, states before initialization, 16 instances on 8 threads
# (and for the controller 20 000 closed-loop steps with the plant). Any
# invalid read or write, use of uninitialised memory, or a definitely or
# indirectly lost block fails the run (exit status 1); the valgrind summary
# of each binary is printed. (One 48-byte "possibly lost" block is the Rust
# test harness's handle of its main thread, allocated by std, not by an FMU.)
#
# Usage: tools/leak_check.sh        (both FMUs)
#        tools/leak_check.sh plant  (one FMU: its test module in fmu-conformance)
set -euo pipefail
cd "$(dirname "$0")/.."
command -v valgrind >/dev/null || { echo "valgrind is not installed" >&2; exit 2; }

fmus=("${@:-plant controller}")
read -r -a fmus <<<"${fmus[*]}"
binary=$(cargo test -p fmu-conformance --test reliability --no-run --message-format=json 2>/dev/null |
    python3 -c '
import json, sys
for line in sys.stdin:
    m = json.loads(line)
    if m.get("reason") == "compiler-artifact" and m.get("target", {}).get("name") == "reliability" and m.get("executable"):
        print(m["executable"])')
[ -x "$binary" ] || { echo "no reliability test binary in fmu-conformance" >&2; exit 2; }
status=0
for fmu in "${fmus[@]}"; do
    log=$(mktemp)
    echo "== $fmu: valgrind $binary --ignored --exact $fmu::leak_check_driver"
    start=$(date +%s)
    # The test binary looks for the FMU .so next to itself (target/<profile>/deps).
    if valgrind --leak-check=full --show-leak-kinds=definite,indirect \
        --errors-for-leak-kinds=definite,indirect --error-exitcode=1 \
        --log-file="$log" \
        "$binary" --ignored --exact "$fmu::leak_check_driver" --test-threads=1 --nocapture \
        >"$log.out" 2>&1; then
        result=clean
    else
        result=FAILED
        status=1
        tail -n 30 "$log.out"
    fi
    grep -E "^test $fmu::leak_check_driver|^test result|seed 0x" "$log.out" | sed 's/^/    /'
    grep -E "ERROR SUMMARY|definitely lost|indirectly lost|possibly lost|still reachable|in use at exit|total heap usage|All heap blocks" "$log" | sed 's/^==[0-9]*== */    /'
    echo "    $fmu: $result in $(( $(date +%s) - start )) s"
    [ "$result" = clean ] || cat "$log"
    rm -f "$log" "$log.out"
done
exit $status
