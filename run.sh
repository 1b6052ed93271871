#!/usr/bin/env bash
# drumlmp from nothing: `bash run.sh demo` (set up, then the mini-drum demo) or
# `bash run.sh test` (set up, then the test suite). Set-up is idempotent and quick once done.
set -euo pipefail
cd "$(dirname "$0")"
PY=${PYTHON:-python3}

# setup EXTRAS [strict]: the venv, drumlmp with EXTRAS ('.' for the demo, which needs nothing
# beyond the package; '.[test]' for the tests: pytest, ruff, hypothesis and OVITO), the plugin.
setup() {
    if [ ! -x .venv/bin/python ]; then
        "$PY" -m venv .venv
    fi
    .venv/bin/python -m pip install -q --upgrade pip >/dev/null
    .venv/bin/python -m pip install -q -e "$1"
    .venv/bin/drumlmp build-plugin || {
        echo "warning: the cohesion plugin could not be built (see above); cohesionless scenes" \
             "still run" >&2
        [ "${2:-}" != strict ]
    }
}

case "${1:-}" in
    demo)
        setup .
        .venv/bin/drumlmp demo -o runs/demo-mini
        ;;
    test)
        setup '.[test]' strict
        shift
        .venv/bin/python -m pytest -q "$@"
        ;;
    *)
        echo "usage: bash run.sh demo | bash run.sh test [pytest args]" >&2
        exit 2
        ;;
esac
