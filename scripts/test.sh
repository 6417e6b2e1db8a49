#!/usr/bin/env bash
# Set up (if needed) and run the test suite. Extra arguments go to pytest (e.g. `-m slow`; `-n 2 --dist loadfile`
# runs two pytest-xdist workers, one test file each at a time, one compute thread each: measured in session 17
# as fast as the serial run, 14.2 min, on the 2-core machine, so the default stays serial).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bootstrap.sh"
exec "$VINT_ADAPT_PY" -m pytest -q "$@"
