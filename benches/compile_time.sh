#!/usr/bin/env bash
# Compile time of the code `#[lagrangian]` emits for the N-link pendulum
# (the declaration of models/src/n_pendulum.rs), in release, for N = 2 3 5
# 10 20, and for the brick-rod (the declaration of
# models/src/brick_rod/generated.rs, read from that file).
#
#   benches/compile_time.sh [N ...]         default: 2 3 5 10 20
#   BRICK=0 benches/compile_time.sh ...     without the brick-rod
#
# Writes a temp workspace (WORK, default a mktemp dir) of crates depending on
# `lagrangian` by path (LAGRANGIAN, default the repo this script is in), with
# the project's release profile (proc-macro built with opt-level 3):
#   macro_N    one `#[lagrangian]` struct: macro expansion + compile of the
#              emitted code;
#   emitted_N  the same struct without the attribute, followed by the text of
#              its GENERATED_RUST (everything the macro emits except the
#              EQUATIONS/EQUATIONS_LATEX/GENERATED_RUST strings): the emitted
#              code alone, no expansion;
#   empty      the struct alone: cargo's and rustc's fixed cost.
# macro_N and emitted_N also hold a plain function calling every generated
# method (they are #[inline], so otherwise LLVM would never see them).
# Dependencies are built once; then each crate is rebuilt REPS times (default
# 3) with `touch src/lib.rs && cargo build --release -p CRATE`, and the median
# wall time is printed, with the emitted size (bytes of GENERATED_RUST).
# With TIME_PASSES=1, also rustc's own split for each crate (`-Z time-passes`
# through RUSTC_BOOTSTRAP=1 on stable): macro expansion (`expand_crate`),
# LLVM (`LLVM_passes`, `codegen_crate`, `link`) and the total.
# Then the in-process expansion time of the engine
# (`cargo run --release -p lagrangian-engine --example npendulum_expand`),
# and least-squares exponents of time and size against N over N >= 5.
set -euo pipefail

HERE=$(cd "$(dirname "$0")" && pwd)
LAGRANGIAN=${LAGRANGIAN:-$(cd "$HERE/.." && pwd)}
REPS=${REPS:-5}
if [ $# -gt 0 ]; then NS=("$@"); else NS=(2 3 5 10 20); fi
# Cases built and timed: each N, and `brick` for the brick-rod.
CASES=("${NS[@]}")
[ "${BRICK:-1}" = 1 ] && CASES+=(brick)
WORK=${WORK:-$(mktemp -d)}
export CARGO_TARGET_DIR=${CT_TARGET_DIR:-$WORK/target}
mkdir -p "$WORK"
cd "$WORK"
echo "workspace: $WORK, target: $CARGO_TARGET_DIR" >&2

members=()
for n in "${CASES[@]}"; do members+=("\"macro_$n\"" "\"emitted_$n\""); done
members+=("\"empty\"" "\"dump\"")
{
    echo "[workspace]"
    echo "members = [$(IFS=,; echo "${members[*]}")]"
    echo 'resolver = "3"'
    echo
    echo "[profile.release]"
    echo "debug = false"
    echo
    echo "[profile.release.build-override]"
    echo "opt-level = 3"
} > Cargo.toml
[ -f Cargo.lock ] || cp "$LAGRANGIAN/Cargo.lock" Cargo.lock

crate() { # name, lib.rs text on stdin
    mkdir -p "$1/src"
    cat > "$1/Cargo.toml" <<TOML
[package]
name = "$1"
version = "0.0.0"
edition = "2024"
publish = false

[dependencies]
lagrangian = { path = "$LAGRANGIAN" }
$2
TOML
    cat > "$1/src/$3"
}

struct_of() { # n
    cat <<RS
pub struct Pendulum$1 {
    pub m: [f64; $1],
    pub l: [f64; $1],
    pub g: f64,
}
RS
}

# A non-generic, non-inline caller of every generated method: the generated
# methods are #[inline], so a library that does not call them never sends
# them to LLVM; this makes the crate compile all of the emitted code.
exercise_of() { # n [struct name, inputs]
    local name=${2:-Pendulum$1} k=${3:-0}
    cat <<RS
pub fn exercise(s: &$name, q: &lagrangian::nalgebra::SVector<f64, $1>, v: &lagrangian::nalgebra::SVector<f64, $1>) {
    use std::hint::black_box;
    let u = lagrangian::nalgebra::SVector::<f64, $k>::zeros();
    black_box(s.mass_matrix(0.0, q));
    black_box(s.forcing(0.0, q, v, &u));
    black_box(s.mass_matrix_and_forcing(0.0, q, v, &u));
    black_box(s.accelerations(0.0, q, v, &u).ok());
    black_box(s.kinetic_energy(0.0, q, v));
    black_box(s.potential_energy(0.0, q));
    black_box(s.generalized_forces(0.0, q, v, &u));
    black_box(s.momenta(0.0, q, v));
    black_box(lagrangian::System::jacobians(s, 0.0, q, v, &u));
}
RS
}

for n in "${NS[@]}"; do
    {
        echo "use lagrangian::lagrangian;"
        echo "#[lagrangian("
        echo "    const N = $n,"
        echo "    coordinates(theta[N]),"
        echo "    let p = scan(0..N, [0.0, 0.0, 0.0], |prev, i| {"
        echo "        prev + l[i] * [theta[i].sin(), -theta[i].cos(), 0.0]"
        echo "    }),"
        echo "    kinetic = sum(0..N, |i| 0.5 * m[i] * dt(p[i]).norm_squared()),"
        echo "    potential = sum(0..N, |i| m[i] * g * p[i][1]),"
        echo ")]"
        struct_of "$n"
        exercise_of "$n"
    } | crate "macro_$n" "" lib.rs
done
BRICK_SRC="$LAGRANGIAN/models/src/brick_rod/generated.rs"
# The brick-rod's attribute and struct, as declared in lagrangian-models,
# and the struct alone.
brick_declaration() { awk '/^#\[lagrangian\(/ { p = 1 } p { print } p && /^}/ { exit }' "$BRICK_SRC"; }
brick_struct() { awk '/^#\[derive/ { p = 1 } p { print } p && /^}/ { exit }' "$BRICK_SRC"; }
if [[ " ${CASES[*]} " == *" brick "* ]]; then
    {
        echo "use lagrangian::lagrangian;"
        brick_declaration
        exercise_of 3 BrickRods 2
    } | crate macro_brick "" lib.rs
fi
struct_of 1 | crate empty "" lib.rs
deps=""
for n in "${CASES[@]}"; do deps+="macro_$n = { path = \"../macro_$n\" }"$'\n'; done
{
    echo "fn main() {"
    echo "    let dir = std::env::args().nth(1).expect(\"output dir\");"
    for n in "${CASES[@]}"; do
        ty=Pendulum$n
        [ "$n" = brick ] && ty=BrickRods
        echo "    std::fs::write(format!(\"{dir}/generated_$n.rs\"), macro_$n::$ty::GENERATED_RUST).unwrap();"
    done
    echo "}"
} | crate dump "$deps" main.rs
for n in "${CASES[@]}"; do
    [ -f "emitted_$n/src/lib.rs" ] || echo "" | crate "emitted_$n" "" lib.rs
done

echo "building dependencies and the GENERATED_RUST dump (once)..." >&2
cargo build --release -q -p dump -p empty
"$CARGO_TARGET_DIR/release/dump" "$WORK"
for n in "${CASES[@]}"; do
    {
        echo "#![allow(warnings, clippy::all)]"
        if [ "$n" = brick ]; then
            brick_struct
            exercise_of 3 BrickRods 2
        else
            struct_of "$n"
            exercise_of "$n"
        fi
        cat "generated_$n.rs"
    } > "emitted_$n/src/lib.rs"
done
for n in "${CASES[@]}"; do cargo build --release -q -p "emitted_$n"; done

median() { sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
time_crate() { # crate -> median seconds of REPS rebuilds
    for _ in $(seq "$REPS"); do
        touch "$1/src/lib.rs"
        local t0 t1
        t0=$(date +%s.%N)
        cargo build --release -q -p "$1"
        t1=$(date +%s.%N)
        echo "$t1 - $t0" | bc -l
    done | median
}

declare -A T_MACRO T_EMIT SIZE
t_empty=$(time_crate empty)
for n in "${CASES[@]}"; do
    T_MACRO[$n]=$(time_crate "macro_$n")
    T_EMIT[$n]=$(time_crate "emitted_$n")
    SIZE[$n]=$(wc -c < "generated_$n.rs")
done

echo
echo "cargo build --release of one crate, median of $REPS (machine: $(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg))"
echo
echo "| N | #[lagrangian] struct (expansion + compile) | emitted code alone (GENERATED_RUST) | expansion (difference) | GENERATED_RUST size | empty crate |"
echo "| --- | --- | --- | --- | --- | --- |"
for n in "${CASES[@]}"; do
    printf "| %s | %.2f s | %.2f s | %.2f s | %s kB | %.2f s |\n" "$n" "${T_MACRO[$n]}" "${T_EMIT[$n]}" \
        "$(echo "${T_MACRO[$n]} - ${T_EMIT[$n]}" | bc -l)" "$(echo "scale=1; ${SIZE[$n]} / 1000" | bc -l)" "$t_empty"
done

if [ "${TIME_PASSES:-0}" = 1 ]; then
    echo
    echo "rustc -Z time-passes (seconds; one run each):"
    echo
    echo "| crate | expand_crate | LLVM_passes | codegen_crate | link | total |"
    echo "| --- | --- | --- | --- | --- | --- |"
    for c in empty $(for n in "${CASES[@]}"; do echo "macro_$n emitted_$n"; done); do
        touch "$c/src/lib.rs"
        tp=$(RUSTC_BOOTSTRAP=1 cargo rustc --release -q -p "$c" -- -Z time-passes 2>&1 || true)
        pass() { echo "$tp" | awk -v p="$1" '$NF == p { sub(";", "", $2); print $2; exit }'; }
        echo "| $c | $(pass expand_crate) | $(pass LLVM_passes) | $(pass codegen_crate) | $(pass link) | $(pass total) |"
    done
fi

echo
echo "in-process expansion (lagrangian-engine example npendulum_expand, median of 5):"
exp_out=$(cd "$LAGRANGIAN" && CARGO_TARGET_DIR=${EXPAND_TARGET_DIR:-$CARGO_TARGET_DIR} \
    cargo run --release -q -p lagrangian-engine --example npendulum_expand) ||
    exp_out="(npendulum_expand failed to build or run)"
echo "$exp_out"

# Least-squares slope of log(y) against log(N) over N >= 5.
fit() { awk '$1 >= 5 && $2 > 0 { x = log($1); y = log($2); n++; sx += x; sy += y; sxx += x * x; sxy += x * y }
    END { if (n >= 2) printf "%.2f", (n * sxy - sx * sy) / (n * sxx - sx * sx); else printf "-" }'; }
exp_pts=$(echo "$exp_out" | sed -n 's/^N = *\([0-9]*\):.*indexed syntax: \([0-9.]*\) s.*/\1 \2/p')
ops_pts=$(echo "$exp_out" | sed -n 's/^N = *\([0-9]*\):.*indexed syntax: [0-9.]* s, M+f ops \([0-9]*\).*/\1 \2/p')
echo
echo "fitted exponents (y ~ N^k, least squares over N >= 5):"
echo "  expansion time (indexed, in-process): k = $(echo "$exp_pts" | fit)"
echo "  M+f op count:                         k = $(echo "$ops_pts" | fit)"
echo "  GENERATED_RUST size:                  k = $(for n in "${NS[@]}"; do echo "$n ${SIZE[$n]}"; done | fit)"
echo "  emitted-code compile time:            k = $(for n in "${NS[@]}"; do echo "$n ${T_EMIT[$n]}"; done | fit)"
echo "  expansion + compile:                  k = $(for n in "${NS[@]}"; do echo "$n ${T_MACRO[$n]}"; done | fit)"
