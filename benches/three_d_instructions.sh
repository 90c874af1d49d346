#!/usr/bin/env bash
# Instructions per M+f call of the 3D bodies, ours and SymPy-Kane's C, by
# callgrind (repeatable on a shared, noisy machine; needs valgrind).
#
#   benches/three_d_instructions.sh ANCHORS_DIR
#
# ANCHORS_DIR is the working dir of a `benches/anchors_3d.sh` run (its
# build3d/bench_3d_* executables and ours.json). Ours: a run of N calls
# (default 100000) of `three_d_instructions` minus a run of none, over N. The
# C: the instructions inside `eval_Mf` (`--toggle-collect`, callees such as
# sin and cos included) over its calls, 32 × the ITERS the harness prints
# (one check call, 2·ITERS − 1 calibrating, 15 repetitions of two loops).
set -euo pipefail
cd "$(dirname "$0")/.."
D=${1:?usage: benches/three_d_instructions.sh ANCHORS_DIR}
N=${N:-100000}
cargo build --release -q -p lagrangian-bench --bin three_d_instructions
bin=${CARGO_TARGET_DIR:-target}/release/three_d_instructions
count() {
    valgrind --tool=callgrind --callgrind-out-file=/dev/null "$bin" "$1" "$2" 2>&1 >/dev/null |
        sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
printf "%-12s %s\n" evaluator "instructions/call"
for e in top top-closed quadrotor dp3d; do
    base=$(count "$e" 0)
    full=$(count "$e" "$N")
    echo "$e $base $full $N" | awk '{ printf "%-12s %.1f\n", $1, ($3 - $2) / $4 }'
done
for name in top quadrotor dp3d; do
    exe=$D/build3d/bench_3d_$name
    inp=$(python3 -c "import json; o=json.load(open('$D/ours.json'))['$name']; print(' '.join('%.17g' % v for v in o['q'] + o['qd'] + o['p']))")
    out=$(mktemp)
    log=$(echo "$inp" | valgrind --tool=callgrind --toggle-collect=eval_Mf \
        --callgrind-out-file=/dev/null "$exe" 2>&1 >"$out")
    iters=$(sed -n 's/^ITERS \([0-9]*\)/\1/p' "$out")
    rm -f "$out"
    total=$(echo "$log" | sed -n 's/.*Collected : \([0-9]*\).*/\1/p')
    echo "sympy-$name $total $iters" | awk '{ printf "%-12s %.1f\n", $1, $2 / (32 * $3) }'
done
