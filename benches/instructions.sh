#!/usr/bin/env bash
# Instructions per call of each brick-rod evaluator, by callgrind: the count of
# a run with N calls minus that of a run with none, divided by N. Repeatable on
# a shared, noisy machine. Needs valgrind.
set -euo pipefail
cd "$(dirname "$0")/.."
N=${N:-200000}
cargo build --release -q -p lagrangian-bench --bin instructions
bin=${CARGO_TARGET_DIR:-target}/release/instructions
count() {
    valgrind --tool=callgrind --callgrind-out-file=/dev/null "$bin" "$1" "$2" 2>&1 >/dev/null |
        sed -n 's/.*Collected : \([0-9]*\).*/\1/p'
}
printf "%-26s %s\n" evaluator "instructions/call"
for e in generated hand generated-combined hand-combined generated-accelerations hand-accelerations; do
    base=$(count "$e" 0)
    full=$(count "$e" "$N")
    echo "$e $base $full $N" | awk '{ printf "%-26s %.1f\n", $1, ($3 - $2) / $4 }'
done
