#!/usr/bin/env bash
# Every test of the project, as CI runs it: Rust format, lints and tests, then the wheel and pytest.
# Creates (or reuses) a virtual environment in $VENV (default .venv) and installs into it only.
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=${VENV:-.venv}

step() { printf '\n==> %s\n' "$*"; }

step "python environment ($VENV)"
[ -x "$VENV/bin/python" ] || python3 -m venv "$VENV"
"$VENV/bin/python" -m pip install --quiet --upgrade pip
# The optional extras too (pandas, pyarrow, rerun-sdk, dask, imageio-ffmpeg, mujoco, gymnasium, and
# fmpy, the standard Python FMI tool, which validates and steps the FMUs): their tests run here,
# none skipped.
"$VENV/bin/python" -m pip install --quiet "maturin>=1.9,<2" numpy tqdm pytest hypothesis matplotlib \
    ruff "pandas>=2" "pyarrow>=14" "rerun-sdk>=0.46,<0.47" "dask[distributed]>=2024" \
    "imageio-ffmpeg>=0.5" "mujoco>=3" "gymnasium>=1.1" "fmpy>=0.3.20"

step "cargo fmt --check"
cargo fmt --all --check

step "cargo clippy (warnings denied)"
cargo clippy --workspace --all-targets --locked -- -D warnings

step "cargo doc (warnings denied: broken links in the API docs)"
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --workspace --exclude dualarm-py --locked

step "cargo test"
cargo test --locked

step "pip install . (the README's command: the core portable and for x86-64-v3, the FMU library)"
"$VENV/bin/python" -m pip install --quiet --force-reinstall --no-deps .

step "ruff"
"$VENV/bin/ruff" check python tests scripts
"$VENV/bin/ruff" format --check python tests

step "pytest"
# Run from outside the source tree so that the installed wheel, not python/, is imported.
cd tests
# The install carries both builds of the core: the tests of them must not skip.
[ "$(uname -s)-$(uname -m)" = Linux-x86_64 ] && export DUALARM_EXPECT_V3=1
"../$VENV/bin/python" -m pytest -q -p no:cacheprovider .
