#!/usr/bin/env bash
# The wheel, into target/wheels: maturin's, for any x86-64 CPU, with the FMUs' library added and the
# core built a second time for x86-64-v3 (AVX2, FMA, BMI2) beside it as dualarm/_core_v3, which the
# package loads instead on a CPU that runs it (python/dualarm/_native.py). Both give the same
# numbers bit for bit.
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=$(cd "${VENV:-.venv}" && pwd)
OUT=target/wheels
rm -rf "$OUT"
# The interpreter of $VENV: the second build takes its extension suffix.
"$VENV/bin/maturin" build --release --locked --out "$OUT" --interpreter "$VENV/bin/python"
# The FMUs' binary (crates/fmi, docs/fmi.md) as dualarm/dualarm_fmi.so, which `dualarm export fmu`
# copies into each FMU: the same target folder and profile as maturin's build, so that only the
# crate itself and its link are built again. Alone: built with -p dualarm-py, its features would
# unify and the core would export the fmi2 functions too.
cargo build --release --locked -p dualarm-fmi
"$VENV/bin/python" scripts/add_to_wheel.py "$OUT"/dualarm-*.whl \
    "${CARGO_TARGET_DIR:-target}/release/libdualarm_fmi.so" dualarm_fmi.so
# Linux on x86-64 only: the triple below, and _native.py reads /proc/cpuinfo.
[ "$(uname -s)-$(uname -m)" = Linux-x86_64 ] || exit 0
# An explicit --target keeps the flags off the build scripts, which run on the building machine.
TRIPLE=x86_64-unknown-linux-gnu
PYO3_PYTHON="$VENV/bin/python" PYO3_BUILD_EXTENSION_MODULE=1 RUSTFLAGS="-C target-cpu=x86-64-v3" \
    cargo build --release --locked -p dualarm-py --features x86-64-v3 \
    --target "$TRIPLE" --target-dir target/x86-64-v3
"$VENV/bin/python" scripts/add_to_wheel.py "$OUT"/dualarm-*.whl \
    "target/x86-64-v3/$TRIPLE/release/lib_core.so" _core_v3
