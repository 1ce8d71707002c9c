#!/usr/bin/env bash
# The wheel, into target/wheels, as `pip install .` builds it (scripts/build_backend.py): the core for
# any x86-64 CPU, the FMUs' library and, on Linux x86-64, the core for x86-64-v3 beside it.
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=$(cd "${VENV:-.venv}" && pwd)
OUT=target/wheels
rm -rf "$OUT"
# `--compatibility` without a value: the platform tag `maturin build` gives (the oldest manylinux its
# check of the core allows; the two added libraries need the same system libraries), where maturin's
# default under pip is the local linux_x86_64.
"$VENV/bin/python" -m pip wheel --no-deps --wheel-dir "$OUT" -C maturin.build-args=--compatibility .
