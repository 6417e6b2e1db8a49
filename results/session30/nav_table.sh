#!/usr/bin/env bash
# Session 30 (issue 19): the navigation runs' figures in one table, results/table_session30_nav.csv, from the
# summaries of results/session28/nav_val.sh (NAME=s29tau), results/session30/nav_lanes_val.sh and
# results/session30/nav_test.sh (their job folders are not kept). Run from the repository root after them.
# Later sessions pass their own table and job folders: `nav_table.sh <out.csv> <glob>...` (session 31:
# results/session31/nav_val.sh's).
set -euo pipefail
PY=${VINT_ADAPT_PY:-python}
out=${1:-results/table_session30_nav.csv}
(( $# )) && shift
patterns=("$@")
(( ${#patterns[@]} )) || patterns=("outputs/s28/nav_val/s29tau_*" "outputs/s30/nav_val/s29tau_*" "outputs/s30/nav_test/s29tau_*")
"$PY" - "$out" "${patterns[@]}" <<'PY'
import json, pathlib, sys
import pandas as pd
rows = []
for pattern in sys.argv[2:]:
    for job in sorted(p for p in pathlib.Path().glob(pattern) if p.is_dir()):  # not the runs' lock files
        e = json.loads((job / "summary.json").read_text())["evaluation"]
        f = e.get("policy_figures") or {}
        rows.append(dict(job_dir=str(job), town=e["town"], variant=job.name.removeprefix("s29tau_"),
                         mode=f.get("mode"), localize=f.get("localize"), tracking=f.get("tracking"),
                         goal_localize=f.get("goal_localize", f.get("localize")), nodes=f.get("nodes"),
                         episodes=e["episodes"], success=e["success"], in_lane=e["in_lane"],
                         arrival_rate=e["arrival_rate"], offroad_rate=e["offroad_rate"],
                         collision_rate=e["collision_rate"], progress=e["progress"], spl=f.get("spl"),
                         localized_within_2_nodes=f.get("localized_within_2_nodes"),
                         goal_node_correct=f.get("goal_node_correct"), policy_ms=e["policy_ms"]))
if not rows:
    sys.exit(f"no navigation summaries match {sys.argv[2:]}")
pd.DataFrame(rows).to_csv(sys.argv[1], index=False, float_format="%.4f")
print(pd.DataFrame(rows)[["town", "variant", "episodes", "success", "in_lane", "arrival_rate", "spl",
                          "localized_within_2_nodes", "goal_node_correct"]].to_string())
PY
