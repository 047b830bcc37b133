#!/usr/bin/env bash
# Second README command: every test. Rust formatting, lints and unit/ABI
# tests, the Python lint and format check, then the Python tests (the fast tier and the
# FMU tier, on the FMUs setup.sh packaged; pass -m "not fmu" for the fast tier alone).
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh

echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy"
cargo clippy --quiet --workspace --all-targets --all-features -- -D warnings
echo "== cargo test"
cargo test --quiet --workspace --exclude fmu-benches
echo "== ruff (Python lint and format)"
"$PYTHON" -m ruff check scripts tests interop
"$PYTHON" -m ruff format --check scripts tests interop
echo "== pytest"
"$PYTHON" -m pytest tests -q "$@"
