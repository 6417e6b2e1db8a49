# Sourced by the navigation results scripts (sessions 30-31): one evaluation per variant, each skipped once its
# summary.json exists, so a script re-run finishes what a stopped one left.
#   navigate_variants <out dir> <tag> <overrides for every variant...> -- "<name> <overrides...>" ...
# runs `$PY -m vint_adapt <variant's overrides> <common overrides> hydra.run.dir=<out dir>/<tag>_<name>`.
navigate_variants() {
  local out=$1 tag=$2 common=() variant name
  shift 2
  while [[ $1 != -- ]]; do common+=("$1"); shift; done
  shift
  for variant in "$@"; do
    read -r name variant <<< "$variant"
    [[ -f $out/${tag}_$name/summary.json ]] && continue
    # shellcheck disable=SC2086  # a variant's overrides are its words
    "$PY" -m vint_adapt $variant "${common[@]}" hydra.run.dir="$out/${tag}_$name"
  done
}
