#!/usr/bin/env bash
# The FMUs to hand to users: build/release/<id>.fmu with binaries/linux64
# (glibc >= 2.17) and binaries/win64 (Windows 10 or later).
# Usage: scripts/release.sh [--out DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/setup.sh
source scripts/setup-cross.sh
cargo run --quiet --release -p fmu-build -- --platforms linux64,win64 "$@"
