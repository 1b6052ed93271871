#!/usr/bin/env bash
# drumlmp from nothing: `bash run.sh demo` (set up, then the mini-drum demo) or
# `bash run.sh test` (set up, then the test suite). Set-up is idempotent and quick once done.
set -euo pipefail
cd "$(dirname "$0")"
PY=${PYTHON:-python3}

setup() {
    if [ ! -x .venv/bin/python ]; then
        "$PY" -m venv .venv
    fi
    .venv/bin/python -m pip install -q --upgrade pip >/dev/null
    .venv/bin/python -m pip install -q -e '.[test]'
    .venv/bin/drumlmp build-plugin || {
        echo "warning: the cohesion plugin could not be built (see above); cohesionless scenes" \
             "still run" >&2
        [ "${1:-}" != strict ]
    }
}

case "${1:-}" in
    demo)
        setup
        .venv/bin/drumlmp demo -o runs/demo-mini
        ;;
    test)
        setup strict
        shift
        .venv/bin/python -m pytest -q "$@"
        ;;
    *)
        echo "usage: bash run.sh demo | bash run.sh test [pytest args]" >&2
        exit 2
        ;;
esac
