#!/usr/bin/env bash
# Shared setup for the README commands: a local Python venv with the pinned
# requirements, the .fmu files built by the Rust packager, and the compiled
# co-simulation engine (cosim-engine: libcosim_engine.so in cargo's target
# directory, $CARGO_TARGET_DIR if set).
# Usage: source scripts/setup.sh   (defines PYTHON and FMU_DIR, builds everything)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
PYTHON="$VENV/bin/python"
FMU_DIR="$ROOT/build/fmu"
export PYTHON FMU_DIR

python_for_venv() {
    for candidate in python3.11 python3; do
        if command -v "$candidate" >/dev/null 2>&1; then
            echo "$candidate"
            return
        fi
    done
    echo "setup: no python3 found" >&2
    exit 1
}

# (Re)install the venv when requirements.txt or pyproject.toml changed since
# the last install: the pinned requirements, then the auvsim package itself,
# editable (so scripts/auvsim/ is what runs), with the venv's own setuptools.
stamp="$VENV/.requirements.sha256"
want="$(cat "$ROOT/requirements.txt" "$ROOT/pyproject.toml" | sha256sum | cut -d' ' -f1)"
if [ ! -x "$PYTHON" ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
    echo "setup: installing Python requirements and the auvsim package into .venv"
    "$(python_for_venv)" -m venv "$VENV"
    "$PYTHON" -m pip install --quiet --disable-pip-version-check -r "$ROOT/requirements.txt"
    "$PYTHON" -m pip install --quiet --disable-pip-version-check --no-deps --no-build-isolation -e "$ROOT"
    echo "$want" > "$stamp"
fi

echo "setup: building the FMUs"
(cd "$ROOT" && cargo run --quiet --release -p fmu-build -- --out "$FMU_DIR")

echo "setup: building the co-simulation engine"
(cd "$ROOT" && cargo build --quiet --release -p cosim-engine)
