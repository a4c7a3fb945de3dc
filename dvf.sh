#!/usr/bin/env bash
# dvf_rt's two commands, each setting everything up first on a fresh Debian 12 machine:
#   ./dvf.sh demo            Debian packages, .venv, the package; then the main job
#   ./dvf.sh test [ARGS]     the same set-up; then ctest and pytest (ARGS passed to pytest)
set -euo pipefail
cd "$(dirname "$0")"
PYTHON=${PYTHON:-python3}
VENV=${VENV:-.venv}

setup() {
  ./scripts/install-deps.sh
  if [ ! -x "$VENV/bin/python" ]; then
    "$PYTHON" -m venv "$VENV"
    "$VENV/bin/python" -m pip install --quiet --upgrade pip
  fi
  "$VENV/bin/python" -m pip install --quiet ".[test,plot]"
}

case "${1:-}" in
  demo)
    setup
    "$VENV/bin/dvf-rt" info
    "$VENV/bin/dvf-rt" sim
    ;;
  test)
    shift
    setup
    # The C++ tests (GoogleTest) in the build tree the package was just built in.
    ctest --test-dir build/*/ --output-on-failure
    "$VENV/bin/python" -m pytest "$@"
    ;;
  *)
    echo "usage: ./dvf.sh demo | ./dvf.sh test [pytest arguments]" >&2
    exit 2
    ;;
esac
