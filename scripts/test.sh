#!/usr/bin/env bash
# Set up (if needed) and run the test suite. Extra arguments go to pytest (e.g. `-m slow`; `-n 2 --dist loadfile`
# runs two pytest-xdist workers, one test file each at a time, one compute thread each: 14.2 min on the quiet
# 2-core machine in session 17, no faster than the serial run's ~14 min, so the default stays serial).
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bootstrap.sh"
exec "$VINT_ADAPT_PY" -m pytest -q "$@"
