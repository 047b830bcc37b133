#!/usr/bin/env bash
# The portable release FMUs, built and tested on every platform they ship for.
# Usage: scripts/test-platforms.sh   (CI runs it after ./run-tests.sh)
#
#  1. fmu-build --platforms linux64,win64 writes build/release/*.fmu (and copies
#     of the binaries under build/release/binaries/<platform>/);
#  2. linux64 (glibc >= 2.17): the ABI suite (instantiation, the call-state
#     machine, FMU state, the cross-check replay) and the reliability suite
#     (fuzzer, hostile blobs, memory over 10 000 instance lives, 24 h of
#     simulated time, 16 instances on 8 threads) on those binaries, natively;
#  3. win64: the same, and the models' unit tests, cross-built for Windows and
#     run under Wine on those DLLs; the cross-check replay proves their
#     outputs bit-identical to the committed (Linux-recorded) references;
#  4. the FMPy tests (archives, validation, each FMU alone, closed loops, the
#     fmpy command line on the cross-check inputs) on the release .fmu files.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
source scripts/setup-cross.sh
RELEASE_DIR="$PWD/build/release"

echo "== fmu-build --platforms linux64,win64"
cargo run --quiet --release -p fmu-build -- --platforms linux64,win64 --out "$RELEASE_DIR"

echo "== linux64 (glibc >= 2.17): ABI, cross-check and reliability suites"
FMI2_BINARY_DIR="$RELEASE_DIR/binaries/linux64" \
    cargo test --quiet -p fmu-conformance --test abi --test reliability

echo "== win64 under Wine: unit tests, ABI, cross-check and reliability suites"
# The release profile shares the standard library fmu-build just compiled.
FMI2_BINARY_DIR="$RELEASE_DIR/binaries/win64" \
CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$PWD/target}/win64" \
CARGO_TARGET_X86_64_PC_WINDOWS_GNU_LINKER=x86_64-w64-mingw32-gcc \
CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUNNER="$PWD/tools/wine/run.sh" \
RUSTC="$WIN64_RUSTC" RUSTC_BOOTSTRAP=1 \
    "$WIN64_CARGO" test --quiet --release --target x86_64-pc-windows-gnu \
    -Zbuild-std=std,panic_unwind -p fmu-plant -p fmu-controller -p fmu-conformance --lib --test abi --test reliability

echo "== FMPy on the release FMUs"
AUV_FMU_DIR="$RELEASE_DIR" AUV_PORTABLE_FMUS=1 "$PYTHON" -m pytest -q \
    tests/test_fmu_archives.py tests/test_fmus.py tests/test_controller_strategies.py \
    tests/test_importer_patterns.py tests/test_engine.py::test_every_paper_campaign_scenario_is_bit_identical
