#!/usr/bin/env bash
# The Python package's tests, from a fresh clone: creates .venv (python3.11 -m venv), installs the
# package the user's way (`pip install ".[test,plot,dask]"`: maturin builds the extension in release
# through the build backend), then runs stubtest on quadctl._core, mypy on the package and
# pytest on python/tests. Exits non-zero on the first failure. Works with CI=true and no tty.
#
#   PYTHON=python3.11 bash scripts/test-python.sh      # PYTHON: the interpreter for the venv
set -euo pipefail
cd "$(dirname "$0")/.."

PYTHON="${PYTHON:-python3.11}"
VENV="${VENV:-.venv}"
start=$SECONDS
step() { printf '\n==> [%3ds] %s\n' "$((SECONDS - start))" "$*"; }

step "virtual environment $VENV ($PYTHON)"
if [ ! -x "$VENV/bin/python" ]; then
    "$PYTHON" -m venv "$VENV"
fi
PY="$VENV/bin/python"
"$PY" -c 'import sys; assert sys.version_info >= (3, 11), sys.version' \
    || { echo "error: $VENV has $("$PY" --version); Python >= 3.11 is required" >&2; exit 1; }
"$PY" -m pip install --quiet --disable-pip-version-check --progress-bar off --upgrade pip

step "pip install \".[test,plot,dask]\" (release build of the extension; dask: the LocalCluster tests)"
# A stale extension left in the source tree by `maturin develop` would be packaged instead of the
# fresh build; a fresh clone has none.
rm -f python/quadctl/_core*.so python/quadctl/_core*.pyd
log="$VENV/pip-install.log"
if ! "$PY" -m pip install -v --disable-pip-version-check --progress-bar off --force-reinstall ".[test,plot,dask]" >"$log" 2>&1; then
    echo "error: pip install failed; the last 150 lines of $log:" >&2
    tail -n 150 "$log" >&2
    exit 1
fi
grep -E "Successfully installed|Finished .release" "$log" | tail -n 2 || true
# Run everything from outside the source tree so that `import quadctl` is the installed package.
"$PY" -c 'import quadctl, sys; print("quadctl", quadctl.__version__, "from", quadctl.__file__); assert "site-packages" in quadctl.__file__'

step "stubtest quadctl._core"
"$PY" -m mypy.stubtest quadctl._core

step "mypy --strict python/quadctl"
"$PY" -m mypy python/quadctl

step "pytest python/tests tests/mcap"
"$PY" -m pytest python/tests tests/mcap -q -p no:cacheprovider -rs

step "python tests passed in $((SECONDS - start)) s"
