#!/usr/bin/env bash
# The toolchains of the portable release build and of the win64 tests,
# installed idempotently through apt, pip and cargo (a second run installs
# nothing):
#   linux64, glibc >= 2.17: cargo-zigbuild (crates.io) with zig (PyPI ziglang)
#                           as the linker, for the rustup toolchain's prebuilt
#                           x86_64-unknown-linux-gnu standard library;
#   win64:                  Debian's Rust (rustc-web, cargo-web, rust-web-src:
#                           the standard library's sources, built for
#                           x86_64-pc-windows-gnu with -Zbuild-std) and the
#                           mingw-w64 linker;
#   win64 tests:            Wine (tools/wine/run.sh).
# Usage: source scripts/setup-cross.sh   (after scripts/setup.sh; exports
# CARGO_ZIGBUILD, CARGO_ZIGBUILD_PYTHON_PATH, WIN64_CARGO and WIN64_RUSTC,
# which fmu-build --platforms reads)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
: "${PYTHON:?source scripts/setup.sh first}"
TOOLS="$ROOT/.tools"
ZIGBUILD_VERSION=0.25.0
APT_PACKAGES=(rustc-web cargo-web rust-web-src gcc-mingw-w64-x86-64 wine wine64 binutils)

missing=()
for package in "${APT_PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" \
        || missing+=("$package")
done
if [ ${#missing[@]} -gt 0 ]; then
    echo "setup-cross: installing ${missing[*]} (apt)"
    sudo_if_needed=()
    [ "$(id -u)" -eq 0 ] || sudo_if_needed=(sudo)
    "${sudo_if_needed[@]}" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive "${sudo_if_needed[@]}" \
        apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

stamp="$ROOT/.venv/.requirements-cross.sha256"
want="$(sha256sum "$ROOT/requirements-cross.txt" | cut -d' ' -f1)"
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
    echo "setup-cross: installing requirements-cross.txt into .venv (pip)"
    "$PYTHON" -m pip install --quiet --disable-pip-version-check -r "$ROOT/requirements-cross.txt"
    echo "$want" > "$stamp"
fi

CARGO_ZIGBUILD="$TOOLS/bin/cargo-zigbuild"
if [ "$("$CARGO_ZIGBUILD" --version 2>/dev/null)" != "cargo-zigbuild $ZIGBUILD_VERSION" ]; then
    echo "setup-cross: installing cargo-zigbuild $ZIGBUILD_VERSION into .tools (cargo)"
    # An unoptimised build: it only starts cargo and zig, and this takes a
    # third of the time of a release build.
    cargo install --quiet --locked --debug --force --root "$TOOLS" \
        --version "$ZIGBUILD_VERSION" cargo-zigbuild
fi

CARGO_ZIGBUILD_PYTHON_PATH="$PYTHON"
WIN64_CARGO=/usr/bin/cargo
WIN64_RUSTC=/usr/bin/rustc
export CARGO_ZIGBUILD CARGO_ZIGBUILD_PYTHON_PATH WIN64_CARGO WIN64_RUSTC
