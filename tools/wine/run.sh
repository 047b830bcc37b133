#!/usr/bin/env bash
# Run a Windows executable under Wine for the win64 tests: the cargo runner of
# the x86_64-pc-windows-gnu target (scripts/test-platforms.sh) and the
# packager's GUID probe. Usage: tools/wine/run.sh PROGRAM.exe [ARGS...]
#
# A private, quiet Wine prefix under target/wine (no Mono or Gecko dialogs),
# and Wine 8's missing bcryptprimitives.dll provided by a test-only stand-in
# placed beside the program (bcryptprimitives.c says why). Exits with the
# program's exit code.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
WINE_DIR="${CARGO_TARGET_DIR:-$ROOT/target}/wine"
program="$1"
shift

stand_in="$WINE_DIR/bcryptprimitives.dll"
if [ ! -f "$stand_in" ] || [ "$ROOT/tools/wine/bcryptprimitives.c" -nt "$stand_in" ]; then
    mkdir -p "$WINE_DIR"
    x86_64-w64-mingw32-gcc -O2 -shared -o "$stand_in" \
        "$ROOT/tools/wine/bcryptprimitives.c" -ladvapi32
fi
beside="$(dirname "$program")/bcryptprimitives.dll"
[ -f "$beside" ] && cmp -s "$stand_in" "$beside" || cp "$stand_in" "$beside"

export WINEPREFIX="$WINE_DIR/prefix"
export WINEDEBUG="${WINEDEBUG:--all}"
export WINEDLLOVERRIDES="mscoree,mshtml="
if [ ! -f "$WINEPREFIX/system.reg" ]; then
    mkdir -p "$WINEPREFIX"
    wineboot --init >/dev/null 2>&1 || true
    wineserver --wait
fi
exec wine "$program" "$@"
