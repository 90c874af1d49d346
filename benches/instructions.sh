#!/usr/bin/env bash
# Instructions per call of each evaluator, by callgrind: the count of a run
# with N calls minus that of a run with none, divided by N. Repeatable on a
# shared, noisy machine. Needs valgrind.
#
# Brick-rod evaluators run N calls (default 200000), the N-link pendulum ones
# N10 at N = 10 and N20 at N = 20 (defaults 40000 and 8000, so each run takes
# well under 30 s under callgrind), the 20 s integrator run RUNS times
# (default 4). The pendulum counts are multiples of the 8
# states cycled through, so every state is evaluated equally often.
set -euo pipefail
cd "$(dirname "$0")/.."
N=${N:-200000}
N10=${N10:-40000}
N20=${N20:-8000}
cargo build --release -q -p lagrangian-bench --bin instructions
bin=${CARGO_TARGET_DIR:-target}/release/instructions
count() {
    valgrind --tool=callgrind --callgrind-out-file=/dev/null "$bin" "$1" "$2" 2>&1 >/dev/null |
        sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
row() {
    local base full
    base=$(count "$1" 0)
    full=$(count "$1" "$2")
    echo "$1 $base $full $2" | awk '{ printf "%-38s %.1f\n", $1, ($3 - $2) / $4 }'
}
printf "%-38s %s\n" evaluator "instructions/call"
for e in generated hand generated-combined hand-combined generated-accelerations hand-accelerations \
    generated-accelerations-and-forces generated-accelerations-equal hand-closed-rhs \
    closed-form-rod-accelerations-and-forces \
    generated-accelerations-and-forces-prepared generated-prepared-equal generated-deferred-equal \
    generated-call hand-call generated-combined-call hand-combined-call; do
    row "$e" "$N"
done
# The 20 s DOPRI5 brick-rod run of benches/integrator.rs, per run (RUNS runs).
row integrator-dopri5-20s "${RUNS:-4}"
row hand-loop-dopri5-20s "${RUNS:-4}"
row runtime-closed-rhs-dopri5-20s "${RUNS:-4}"
pendulum="generated-combined generated-separate generated-accelerations closed closed-accelerations"
for e in $pendulum; do
    row "npendulum10-$e" "$N10"
done
for e in $pendulum; do
    row "npendulum20-$e" "$N20"
done
