#!/usr/bin/env bash
# Second README command: every test. Rust formatting, lints and unit/ABI
# tests, the Python lint, then the FMUs are packaged and the Python integration tests run on them.
set -euo pipefail
cd "$(dirname "$0")"
source scripts/setup.sh

echo "== cargo fmt --check"
cargo fmt --all -- --check
echo "== cargo clippy"
cargo clippy --quiet --workspace --all-targets --all-features -- -D warnings
echo "== cargo test"
cargo test --quiet --workspace --exclude fmu-benches
echo "== ruff (Python lint)"
"$PYTHON" -m ruff check scripts tests interop
echo "== pytest"
"$PYTHON" -m pytest tests -q "$@"
