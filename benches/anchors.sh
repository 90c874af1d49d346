#!/usr/bin/env bash
# Reproduces the SymPy / CasADi anchors of the N-link pendulum
# (../shared/anchors beside the project, see its README.md) for comparison with
# `cargo bench -p lagrangian-bench --bench npendulum`.
#
#   benches/anchors.sh [N ...]          default: 3 10 20
#
# Environment:
#   ANCHORS_SRC  the anchors folder            (default ../shared/anchors, beside the project)
#   ANCHORS_DIR  a writable working copy to reuse (with .venv inside); if unset,
#                the folder is copied to a fresh temp dir and a venv is made
#                there with `pip install sympy numpy scipy casadi`
#   LAGRANGE_MAX largest N at which SymPy's LagrangesMethod is run (default 10;
#                it takes minutes at N = 20). Above it only KanesMethod
#                (full pipeline, then 2 more derivation-only repetitions) and
#                CasADi are run.
#   REBENCH_RUNS runs per compiled C executable in rebench_c.py (default 3)
#   REBENCH_ONLY=1 skip the derivations: only re-time the C already built in
#                ANCHORS_DIR and print the tables (use right before the Rust
#                bench, on a machine as quiet as it gets)
#
# Prints the markdown tables of summarize.py; the C timings in them are those
# of rebench_c.py, run last, so run the Rust bench right after this script to
# get "same run" ratios.
set -euo pipefail

SRC=${ANCHORS_SRC:-$(cd "$(dirname "$0")/.." && pwd)/../shared/anchors}
LAGRANGE_MAX=${LAGRANGE_MAX:-10}
REBENCH_RUNS=${REBENCH_RUNS:-3}
if [ $# -gt 0 ]; then NS=("$@"); else NS=(3 10 20); fi

if [ -n "${ANCHORS_DIR:-}" ]; then
    D=$ANCHORS_DIR
    [ -x "$D/.venv/bin/python" ] || {
        python3 -m venv "$D/.venv"
        "$D/.venv/bin/pip" install -q sympy numpy scipy casadi
    }
else
    D=$(mktemp -d)
    cp -r "$SRC/." "$D"
    chmod -R u+w "$D"
    python3 -m venv "$D/.venv"
    "$D/.venv/bin/pip" install -q sympy numpy scipy casadi
fi
echo "anchors working dir: $D" >&2
cd "$D"
PY=$D/.venv/bin/python
"$PY" -c 'import sympy, casadi, numpy; print("sympy", sympy.__version__, "casadi", casadi.__version__, "numpy", numpy.__version__)'
if [ "${REBENCH_ONLY:-0}" = 1 ]; then
    "$PY" rebench_c.py "$REBENCH_RUNS"
    "$PY" summarize.py | tee results/tables.md
    exit 0
fi
rm -rf results build
mkdir -p results

full=()
kane_only=()
for n in "${NS[@]}"; do
    if [ "$n" -le "$LAGRANGE_MAX" ]; then full+=("$n"); else kane_only+=("$n"); fi
done

# Small N: the driver as written (Lagrange, Kane, CasADi).
if [ ${#full[@]} -gt 0 ]; then
    "$PY" run_npendulum.py "${full[@]}"
fi

# Large N: Kane (rep 0 with --full: op counts, C code, C timings) and CasADi,
# with the same file names the driver uses, so summarize.py picks them up.
for n in "${kane_only[@]}"; do
    for k in 0 1 2; do
        args=("$n" kane --out "results/sympy_kane_N${n}_rep${k}.json")
        [ "$k" -eq 0 ] && args+=(--full)
        "$PY" npendulum_sympy.py "${args[@]}" | tail -n 1
    done
    "$PY" npendulum_casadi.py "$n" --reps 5 --out "results/casadi_N${n}.json" >/dev/null
    echo "casadi N=$n: ok"
done

# Re-time every compiled C evaluator back to back, then the tables.
"$PY" rebench_c.py "$REBENCH_RUNS"
"$PY" summarize.py | tee results/tables.md
