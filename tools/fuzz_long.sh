#!/usr/bin/env bash
# The long fuzz run of both FMU binaries (docs/reliability.md): by default
# 1e7 calls each through the C ABI, checked against the README status table,
# with a reference episode (rejected calls lose nothing) every 2000 calls.
#
# Usage: tools/fuzz_long.sh [calls] [seed]
#   calls  FMI calls per FMU (default 10000000; `1e7` style accepted)
#   seed   FUZZ_SEED (default: each FMU's CI seed + 1, so the long run
#          explores calls the CI run does not)
# FUZZ_TRACE=1 appends, to each violation, the calls that led to it.
# Exit status 1 if any violation was found.
set -euo pipefail
cd "$(dirname "$0")/.."
calls=${1:-10000000}
status=0
for fmu in plant controller; do
    case $fmu in
        plant) default_seed=0x0F1A0002 ;;
        controller) default_seed=0x0C7A0002 ;;
    esac
    seed=${2:-$default_seed}
    echo "== $fmu: $calls calls, seed $seed"
    start=$(date +%s)
    out=$(mktemp)
    if FUZZ_CALLS=$calls FUZZ_SEED=$seed cargo test -p fmu-conformance --test reliability \
        --quiet -- --exact "$fmu::fuzz_random_call_sequences" --nocapture >"$out" 2>&1; then
        result=ok
    else
        result=FAILED
        status=1
    fi
    grep -vE "^running|^$|^test result|^\.|^test " "$out" | sed -n '1,60p'
    echo "   $fmu: $result, $(( $(date +%s) - start )) s wall clock including the build"
    [ "$result" = ok ] || tail -n 40 "$out"
    rm -f "$out"
done
exit $status
