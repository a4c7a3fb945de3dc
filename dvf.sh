#!/usr/bin/env bash
# dvf_rt's two commands, each setting everything up first on a fresh Debian 12 machine:
#   ./dvf.sh demo [ARGS]     Debian packages, .venv, the package; then the main job: dvf-rt
#                            info, and dvf-rt up (the daemon and its peers; ARGS passed on)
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
  "$VENV/bin/python" -m pip install --quiet ".[test,plot,export,live]"
}

case "${1:-}" in
  demo)
    shift
    setup
    "$VENV/bin/dvf-rt" info
    "$VENV/bin/dvf-rt" up "$@"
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
