#!/usr/bin/env bash
# The Pareto front of cost against quality: runs the quality suite (quick form unless
# QUALITY_ARGS says otherwise) at each physics setting below and writes one JSON per setting
# into OUT (default target/pareto), then prints a table of wall time against the checks.
# Usage: scripts/pareto.sh [OUT]   (build first: cargo build --release --bin quality)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-target/pareto}"
mkdir -p "$out"
settings=(
  "physics.dt_s=0.004166666666666667 physics.solver_iterations=4"
  "physics.dt_s=0.004166666666666667 physics.solver_iterations=8"
  "physics.dt_s=0.008333333333333333 physics.solver_iterations=4"
  "physics.dt_s=0.008333333333333333 physics.solver_iterations=6"
  "physics.dt_s=0.008333333333333333 physics.solver_iterations=8"
  "physics.dt_s=0.008333333333333333 physics.solver_iterations=8 physics.internal_pgs_iterations=2"
  "physics.dt_s=0.005555555555555556 physics.solver_iterations=6"
  "physics.dt_s=0.0125 physics.solver_iterations=8"
)
if [ -n "${PARETO_SETTINGS:-}" ]; then
  IFS=';' read -r -a settings <<< "$PARETO_SETTINGS"
fi
for s in "${settings[@]}"; do
  name=$(echo "$s" | sed 's/physics\.//g; s/[ =]/_/g')
  args=()
  for kv in $s; do args+=(--set "$kv"); done
  echo "== $s" >&2
  target/release/quality ${QUALITY_ARGS:-} "${args[@]}" --json "$out/$name.json" > "$out/$name.txt" 2>&1 || true
  tail -3 "$out/$name.txt" >&2
done
python3 - "$out" <<'PY'
import json, sys, glob
rows = []
for f in sorted(glob.glob(sys.argv[1] + "/*.json")):
    o = json.load(open(f))
    c = {k["name"]: k for k in o["checks"]}
    rows.append((o["default_wall_s"], " ".join(o["sets"]), o["pass"], c))
rows.sort()
names = ["placement", "thresholds", "in_hand", "body_order", "random", "stack_offset", "stack_drop", "determinism"]
print("| settings | default wall [s] | " + " | ".join(names) + " |")
print("|---|---|" + "---|" * len(names))
for wall, sets, ok, c in rows:
    cells = [("ok" if c[n]["pass"] else "MISS") + (f" {c[n]['ratio']:.2f}" if c[n]["ratio"] is not None else " inf") for n in names if n in c]
    print(f"| {sets} | {wall:.2f} | " + " | ".join(cells) + " |")
PY
