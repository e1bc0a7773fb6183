#!/usr/bin/env bash
# Side-by-side speed benchmark against the MuJoCo peer (../shared/peers beside the checkout):
# the project's `mission --bench N` (default scene, both sequences, closed loop: planner,
# controller and rapier physics) against the peer's `mj_run.py timing A --reps N` (mission A,
# physics only: the recorded controls replayed through MuJoCo), alternated R times on one core
# so that both see the same machine load. Prints both real-time factors and their ratio per
# round, then the medians, and the peak memory of one mission run.
#
# Creates a Python venv under target/ with mujoco and numpy from PyPI (the peers' versions,
# else the latest) when it is missing, and builds target/release/mission.
#
# Usage: scripts/bench-vs-mujoco.sh [--reps N] [--rounds R] [--peers DIR] [--quick]
# Exit 0 when it ran (whatever the ratio), 2 when it could not run.
set -euo pipefail

prog="scripts/bench-vs-mujoco.sh"
mujoco_pin="4.0.1" # RESULTS.md of the peers
numpy_pin="2.4.6"

usage() {
  cat <<EOF
Usage: $prog [--reps N] [--rounds R] [--peers DIR] [--quick]

  --reps N, -n N     runs per benchmark (mission --bench N, mj_run.py --reps N); default 5
  --rounds R, -r R   rounds, each running both benchmarks; default 3
  --peers DIR        the folder with mj_run.py; default ../shared/peers beside the
                     repository (environment: UR5CELL_PEERS)
  --quick            a smoke run: N = 1, R = 1 (overrides --reps and --rounds)
  -h, --help         this text

Environment: PYTHON (the python that makes the venv; default python3), MUJOCO_VENV (the
venv; default target/mujoco-venv), CARGO_TARGET_DIR (where cargo builds; default target).
EOF
}

die() {
  echo "$prog: $*" >&2
  exit 2
}

start_s=$SECONDS
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"

reps=5
rounds=3
quick=0
peers="${UR5CELL_PEERS:-$root/../shared/peers}"
while [ $# -gt 0 ]; do
  case "$1" in
    -n | --reps | -r | --rounds | --peers)
      [ $# -ge 2 ] || die "$1 needs a value (see --help)"
      case "$1" in
        -n | --reps) reps="$2" ;;
        -r | --rounds) rounds="$2" ;;
        --peers) peers="$2" ;;
      esac
      shift 2
      ;;
    --reps=*) reps="${1#*=}"; shift ;;
    --rounds=*) rounds="${1#*=}"; shift ;;
    --peers=*) peers="${1#*=}"; shift ;;
    --quick) quick=1; shift ;;
    -h | --help) usage; exit 0 ;;
    *) die "unknown argument '$1' (see --help)" ;;
  esac
done
if [ "$quick" = 1 ]; then
  reps=1
  rounds=1
fi
[[ "$reps" =~ ^[1-9][0-9]{0,3}$ ]] || die "--reps must be a whole number from 1 to 9999, got '$reps'"
[[ "$rounds" =~ ^[1-9][0-9]{0,3}$ ]] || die "--rounds must be a whole number from 1 to 9999, got '$rounds'"
[ -d "$peers" ] || die "peers folder not found: $peers (give --peers DIR or UR5CELL_PEERS)"
peers="$(cd "$peers" && pwd)"
[ -f "$peers/mj_run.py" ] || die "no mj_run.py in the peers folder $peers"
command -v cargo >/dev/null 2>&1 || die "cargo not found (install a Rust toolchain, 1.86 or newer)"

target_dir="${CARGO_TARGET_DIR:-target}"
mkdir -p "$target_dir" || die "cannot create the target folder $target_dir"
target_dir="$(cd "$target_dir" && pwd)"
mkdir -p "$root/target" || die "cannot create $root/target"
venv="${MUJOCO_VENV:-$root/target/mujoco-venv}"
out="$target_dir/bench-vs-mujoco"
mkdir -p "$out" || die "cannot create $out"

# --- 1. the Python venv with mujoco and numpy -----------------------------------------------
py="${PYTHON:-python3}"
make_venv() {
  rm -rf "$venv"
  "$py" -m venv "$venv" >"$out/venv.log" 2>&1
}
if ! [ -x "$venv/bin/python" ] || ! "$venv/bin/python" -c 'import sys' >/dev/null 2>&1; then
  echo "$prog: creating the venv $venv" >&2
  if ! command -v "$py" >/dev/null 2>&1 || ! make_venv; then
    if [ "$py" = python3 ] && [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
      echo "$prog: installing python3 and python3-venv (Debian packages)" >&2
      apt-get update -qq || die "apt-get update failed"
      DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3 python3-venv >/dev/null ||
        die "apt-get install python3 python3-venv failed"
      make_venv || die "python3 -m venv $venv failed: $(tail -1 "$out/venv.log")"
    else
      die "cannot create a venv with '$py' (needs Python 3 with its venv module; Debian: apt-get install python3-venv)"
    fi
  fi
fi
vpy="$venv/bin/python"
if ! "$vpy" -c 'import mujoco, numpy' >/dev/null 2>&1; then
  echo "$prog: installing mujoco==$mujoco_pin and numpy==$numpy_pin from PyPI into $venv" >&2
  pip_install() { "$vpy" -m pip install --disable-pip-version-check -q "$@" >>"$out/pip.log" 2>&1; }
  if ! pip_install "mujoco==$mujoco_pin" "numpy==$numpy_pin"; then
    echo "$prog: the pinned versions did not install together; trying each, the latest where a pin fails" >&2
    for spec in "numpy==$numpy_pin" "mujoco==$mujoco_pin"; do
      name="${spec%%==*}"
      if ! pip_install "$spec"; then
        echo "$prog: $spec is not available; installing the latest $name" >&2
        pip_install "$name" || die "pip could not install $name (see $out/pip.log)"
      fi
    done
  fi
  "$vpy" -c 'import mujoco, numpy' >/dev/null 2>&1 ||
    die "mujoco or numpy does not import after installing (see $out/pip.log)"
fi
mujoco_ver="$("$vpy" -c 'import mujoco; print(mujoco.__version__)')"
numpy_ver="$("$vpy" -c 'import numpy; print(numpy.__version__)')"
pin_note() { if [ "$1" = "$2" ]; then echo "the peers' pin"; else echo "not the peers' $2"; fi; }
echo "mujoco $mujoco_ver ($(pin_note "$mujoco_ver" "$mujoco_pin")), numpy $numpy_ver ($(pin_note "$numpy_ver" "$numpy_pin")), $("$vpy" -V 2>&1), venv $venv"

venv_s=$((SECONDS - start_s))

# --- 2. the project's binary -------------------------------------------------------------------
echo "$prog: cargo build --release --bin mission" >&2
cargo build --release --locked --bin mission || die "cargo build --release --bin mission failed"
mission="$target_dir/release/mission"
[ -x "$mission" ] || die "the build left no $mission"
build_s=$((SECONDS - start_s - venv_s))

# --- 3. the rounds -----------------------------------------------------------------------------
pin=()
pin_text="no CPU pinning (taskset -c 0 is not available here)"
if command -v taskset >/dev/null 2>&1 && taskset -c 0 true >/dev/null 2>&1; then
  pin=(taskset -c 0)
  pin_text="both pinned to core 0 (taskset -c 0)"
fi

# Sets ours_rtf, ours_line, ours_note from one `mission --bench N`.
run_ours() {
  local k="$1" rc=0
  ${pin[@]+"${pin[@]}"} "$mission" --quiet --bench "$reps" >"$out/round$k-ours.txt" 2>"$out/round$k-ours.err" || rc=$?
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 1 ]; then
    die "round $k: $mission --bench $reps could not run (exit $rc): $(tail -1 "$out/round$k-ours.err")"
  fi
  ours_line="$(grep 'real-time factor' "$out/round$k-ours.txt" | tail -1 || true)"
  ours_rtf="$(sed -n 's/.*real-time factor \([0-9.]*\)x.*/\1/p' <<<"$ours_line")"
  [ -n "$ours_rtf" ] || die "round $k: no real-time factor in the output of mission --bench (see $out/round$k-ours.txt)"
  ours_note=""
  if [ "$rc" -eq 1 ]; then ours_note="a mission run FAILED"; fi
}

# Sets mj_rtf (mujoco.rollout), mj_rtf_py (Python mj_step loop), mj_note from one
# `mj_run.py timing A --reps N`.
run_mujoco() {
  local k="$1" rc=0 fields
  (cd "$peers" && OMP_NUM_THREADS=1 PYTHONDONTWRITEBYTECODE=1 \
    ${pin[@]+"${pin[@]}"} "$vpy" mj_run.py timing A --reps "$reps") \
    >"$out/round$k-mujoco.json" 2>"$out/round$k-mujoco.err" || rc=$?
  [ "$rc" -eq 0 ] ||
    die "round $k: mj_run.py timing A --reps $reps could not run (exit $rc): $(tail -1 "$out/round$k-mujoco.err")"
  fields="$("$vpy" -c '
import json, sys
o = json.load(open(sys.argv[1]))
print("%.1f %.1f %s %.2f %d" % (o["rtf_rollout"], o["rtf_py"], o["replay_ok"], o["sim_time"], o["steps"]))
' "$out/round$k-mujoco.json" 2>"$out/round$k-mujoco.parse")" ||
    die "round $k: cannot read the real-time factors from mj_run.py's output (see $out/round$k-mujoco.json)"
  read -r mj_rtf mj_rtf_py mj_ok mj_sim_s mj_steps <<<"$fields"
  mj_note=""
  if [ "$mj_ok" != True ]; then mj_note="the MuJoCo replay did NOT end in success"; fi
}

echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo unknown); $(nproc 2>/dev/null || echo '?') cores; $pin_text"
echo "ours:   $mission --quiet --bench $reps (scenes/default.toml, both sequences, closed loop: planner + controller + rapier physics)"
echo "MuJoCo: $peers/mj_run.py timing A --reps $reps, OMP_NUM_THREADS=1 (mission A, physics only: recorded controls replayed; RTF of mujoco.rollout, the Python mj_step loop in brackets)"
rows=()
notes=()
for k in $(seq 1 "$rounds"); do
  if [ $((k % 2)) -eq 1 ]; then
    order="ours first"
    echo "$prog: round $k/$rounds: ours" >&2
    run_ours "$k"
    echo "$prog: round $k/$rounds: MuJoCo" >&2
    run_mujoco "$k"
  else
    order="MuJoCo first"
    echo "$prog: round $k/$rounds: MuJoCo" >&2
    run_mujoco "$k"
    echo "$prog: round $k/$rounds: ours" >&2
    run_ours "$k"
  fi
  rows+=("$k $ours_rtf $mj_rtf $mj_rtf_py")
  load_now="$(cut -d' ' -f1 /proc/loadavg 2>/dev/null || echo 0)"
  if awk -v l="$load_now" -v c="$(nproc 2>/dev/null || echo 1)" 'BEGIN { exit !(l > c) }'; then
    notes+=("round $k: load average $load_now on $(nproc) cores after it: other work shared the machine, so both figures are low and noisy; compare the ratio, or rerun on an idle machine")
  fi
  echo "round $k ($order): ours: $ours_line"
  echo "round $k ($order): MuJoCo: $mj_steps steps, $mj_sim_s s simulated; real-time factor ${mj_rtf}x rollout, ${mj_rtf_py}x Python loop"
  if [ -n "$ours_note" ]; then notes+=("round $k: $ours_note (its figure is still shown)"); fi
  if [ -n "$mj_note" ]; then notes+=("round $k: $mj_note (its figure is still shown)"); fi
done

rounds_s=$((SECONDS - start_s - venv_s - build_s))

# --- 4. the table --------------------------------------------------------------------------------
echo
"$vpy" - "${rows[@]}" <<'PY'
import statistics, sys
rows = [r.split() for r in sys.argv[1:]]
print("| round | ours RTF | MuJoCo RTF (rollout) | MuJoCo RTF (Python loop) | ours / MuJoCo (rollout) |")
print("|---|---|---|---|---|")
ratios = []
for k, ours, mj, mj_py in rows:
    ratio = float(ours) / float(mj)
    ratios.append(ratio)
    print(f"| {k} | {float(ours):.1f}x | {float(mj):.1f}x | {float(mj_py):.1f}x | {ratio:.2f} |")
med = lambda i: statistics.median(float(r[i]) for r in rows)
print(f"| median | {med(1):.1f}x | {med(2):.1f}x | {med(3):.1f}x | {statistics.median(ratios):.2f} |")
print(f"ours {med(1):.1f}x real time, MuJoCo {med(2):.1f}x real time: ours / MuJoCo = "
      f"{statistics.median(ratios):.2f} (median of {len(rows)} round{'s' if len(rows) > 1 else ''})")
PY
for n in "${notes[@]+"${notes[@]}"}"; do echo "note: $n"; done

# --- peak memory ---------------------------------------------------------------------------------
if [ -x /usr/bin/time ]; then
  rc=0
  /usr/bin/time -v ${pin[@]+"${pin[@]}"} "$mission" --quiet >/dev/null 2>"$out/rss.txt" || rc=$?
  rss_kb="$(sed -n 's/.*Maximum resident set size (kbytes): *\([0-9]*\).*/\1/p' "$out/rss.txt")"
  if [ -n "$rss_kb" ] && { [ "$rc" -eq 0 ] || [ "$rc" -eq 1 ]; }; then
    awk -v kb="$rss_kb" -v rc="$rc" 'BEGIN { printf "peak RSS of one target/release/mission run: %.1f MiB (%d kB)%s\n", kb / 1024, kb, rc == 1 ? ", the run FAILED" : "" }'
  else
    echo "peak RSS: not measured (/usr/bin/time -v exit $rc; see $out/rss.txt)"
  fi
else
  echo "peak RSS: skipped (/usr/bin/time not found; Debian: apt-get install time)"
fi
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg 2>/dev/null || echo unknown); raw outputs in $out"
echo "took $((SECONDS - start_s)) s: venv ${venv_s} s, build ${build_s} s, rounds ${rounds_s} s, the rest (table, peak RSS) $((SECONDS - start_s - venv_s - build_s - rounds_s)) s"
