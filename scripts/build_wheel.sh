#!/usr/bin/env bash
# The wheel, into target/wheels: maturin's, for any x86-64 CPU, with the core built a second time
# for x86-64-v3 (AVX2, FMA, BMI2) beside it as dualarm/_core_v3, which the package loads instead on
# a CPU that runs it (python/dualarm/_native.py). Both give the same numbers bit for bit.
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=$(cd "${VENV:-.venv}" && pwd)
OUT=target/wheels
rm -rf "$OUT"
# The interpreter of $VENV: the second build takes its extension suffix.
"$VENV/bin/maturin" build --release --locked --out "$OUT" --interpreter "$VENV/bin/python"
# Linux on x86-64 only: the triple below, and _native.py reads /proc/cpuinfo.
[ "$(uname -s)-$(uname -m)" = Linux-x86_64 ] || exit 0
# An explicit --target keeps the flags off the build scripts, which run on the building machine.
TRIPLE=x86_64-unknown-linux-gnu
PYO3_PYTHON="$VENV/bin/python" PYO3_BUILD_EXTENSION_MODULE=1 RUSTFLAGS="-C target-cpu=x86-64-v3" \
    cargo build --release --locked -p dualarm-py --features x86-64-v3 \
    --target "$TRIPLE" --target-dir target/x86-64-v3
"$VENV/bin/python" scripts/add_to_wheel.py "$OUT"/dualarm-*.whl \
    "target/x86-64-v3/$TRIPLE/release/lib_core.so" _core_v3
