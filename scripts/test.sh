#!/usr/bin/env bash
# Set up (if needed) and run the test suite. Extra arguments go to pytest (e.g. `-m slow`).
# Two pytest-xdist workers (VINT_TEST_WORKERS to change), one test file each at a time (module fixtures such as
# the results sweep are built once), one compute thread each (tests/conftest.py): the tests are mostly CLI
# start-ups and tiny models. Session 17, quiet 2-core machine: 14.2 min this way, the serial run over 20 min.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bootstrap.sh"
exec "$VINT_ADAPT_PY" -m pytest -q -n "${VINT_TEST_WORKERS:-2}" --dist loadfile "$@"
