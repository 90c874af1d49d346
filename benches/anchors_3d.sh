#!/usr/bin/env bash
# SymPy anchors of the 3D rigid bodies (the heavy top, the quadrotor with a
# tethered load, the 3D double pendulum of rods on universal joints), for
# comparison with `cargo bench -p lagrangian-bench --bench three_d` and
# `cargo run --release -p lagrangian-engine --example three_d_expand`.
#
#   benches/anchors_3d.sh [SYSTEM ...]       default: top quadrotor dp3d
#
# Environment:
#   ANCHORS_SRC  the anchors folder (default ../shared/anchors, beside the
#                project): its npendulum_common.py is the C harness
#   ANCHORS_DIR  a writable working dir to reuse (default: a fresh temp dir)
#   PY           the python with SymPy 1.14 (default python3)
#   REPS         timed derivations per system, each in a fresh process (default 5)
#   REBENCH_ONLY=1 only re-run the C executables already built in ANCHORS_DIR
#                (3 runs each, median), right before or after the Rust bench
#
# Our M and f at the test states come from the `three_d_values` binary;
# anchors_3d.py checks SymPy's C against them (1e-12) before timing it.
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/.." && pwd)
SRC=${ANCHORS_SRC:-$ROOT/../shared/anchors}
PY=${PY:-python3}
REPS=${REPS:-5}
if [ -n "${ANCHORS_DIR:-}" ]; then
    D=$ANCHORS_DIR
    mkdir -p "$D"
else
    D=$(mktemp -d)
fi
cp -r "$SRC/." "$D"
cp "$ROOT/benches/anchors_3d.py" "$D"
chmod -R u+w "$D"
echo "anchors working dir: $D" >&2
"$PY" -c 'import sympy; print("sympy", sympy.__version__)'
if [ "${REBENCH_ONLY:-0}" = 1 ]; then
    for exe in "$D"/build3d/bench_3d_*; do
        case $exe in *.c | *.o) continue ;; esac
        name=${exe##*/bench_3d_}
        inp=$("$PY" -c "import json,sys; o=json.load(open('$D/ours.json'))['$name']; print(' '.join('%.17g' % v for v in o['q'] + o['qd'] + o['p']))")
        for k in 1 2 3; do echo "$inp" | "$exe" | grep MF_NS | sed "s/^/$name run $k: /"; done
    done
    exit 0
fi
(cd "$ROOT" && cargo run --quiet --release -p lagrangian-bench --bin three_d_values) > "$D/ours.json"
cd "$D"
if [ $# -gt 0 ]; then SYSTEMS=("$@"); else SYSTEMS=(top quadrotor dp3d); fi
"$PY" anchors_3d.py --ours ours.json --reps "$REPS" "${SYSTEMS[@]}"
