#!/usr/bin/env bash
# The edit loop (`make check`): format, the Rust tests of the crates that changed, the package
# built into .venv with `maturin develop` (Python files linked, so a Python edit needs no
# rebuild), and the pytest files of what changed. `make test` stays the gate: it runs everything.
set -euo pipefail
cd "$(dirname "$0")/.."
VENV=${VENV:-.venv}
[ -x "$VENV/bin/maturin" ] || { echo "run make test once first: it creates $VENV"; exit 2; }

changed=$( (git diff --name-only HEAD; git ls-files --others --exclude-standard) | sort -u)
crates=$(printf '%s\n' "$changed" | sed -n 's|^crates/\([^/]*\)/.*|\1|p' | sort -u)
python=$(printf '%s\n' "$changed" | grep -E '^(python|tests)/' || true)

cargo fmt --all
"$VENV/bin/ruff" format --quiet python tests
for c in $crates; do
    package=$(sed -n 's/^name = "\(.*\)"/\1/p' "crates/$c/Cargo.toml" | head -1)
    [ "$package" = "dualarm-py" ] && continue
    echo "==> cargo test -p $package"
    cargo test --locked -q -p "$package"
done
# maturin develop links python/: rebuilt when a crate changed or the installed package is a
# wheel (make test installs one), whose Python files would hide the edited ones.
linked=$("$VENV/bin/python" -c "import dualarm, pathlib; print(pathlib.Path(dualarm.__file__).resolve().parent)" 2>/dev/null || true)
if [ -n "$crates" ] || [ "$linked" != "$PWD/python/dualarm" ]; then
    echo "==> maturin develop --release"
    "$VENV/bin/maturin" develop --release --locked -q
fi
# The test files that changed, and those named after a changed module (python/dualarm/x.py ->
# tests/test_x.py); a changed crate runs them all, since every binding reaches it.
tests=$(printf '%s\n' "$python" | grep -E '^tests/test_.*\.py$' || true)
for m in $(printf '%s\n' "$python" | sed -n 's|^python/dualarm/\(.*\)\.py$|\1|p'); do
    for t in "tests/test_$m.py" "tests/test_${m%s}.py"; do
        if [ -f "$t" ]; then tests="$tests $t"; break; fi
    done
done
if [ -n "$crates" ]; then
    tests="."
elif [ -z "$tests" ] && printf '%s\n' "$python" | grep -q '^python/'; then
    tests="."
fi
if [ -n "$tests" ]; then
    echo "==> pytest $tests"
    (cd tests && "../$VENV/bin/python" -m pytest -q -x -p no:cacheprovider $(for t in $tests; do echo "${t#tests/}"; done))
fi
"$VENV/bin/ruff" check python tests
echo "==> check passed (make test is the gate)"
