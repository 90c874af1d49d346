#!/usr/bin/env bash
# The URDF robots' generated code against Pinocchio's C++, in the same run:
# builds benches/pinocchio/bench.cpp with g++ -O3 against the `pin` wheel of
# PyPI (Pinocchio 4.1.0 here), then alternates it with
# `cargo run --release -p lagrangian-bench --bin urdf_speed`, ROUNDS times
# (default 3), and prints every line of both.
#
# Needs: pip install pin example-robot-data; Debian's libeigen3-dev and
# liburdfdom-headers-dev (the wheel ships neither Eigen nor urdfdom's headers).
# Not part of the tests. -march=native is left out on purpose: the wheel's
# libraries are built without it, and Eigen's alignment must match theirs
# (with it the program crashes in buildModel).
set -euo pipefail
cd "$(dirname "$0")/../.."
ROUNDS=${ROUNDS:-3}
PREFIX=$(python3 -c 'import cmeel, os; print(os.path.join(os.path.dirname(cmeel.__file__), "..", "cmeel.prefix"))' 2>/dev/null ||
  python3 -c 'import sysconfig, os; print(os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix"))')
BIN=${TMPDIR:-/tmp}/lagrangian-pinocchio-bench
if [ ! -x "$BIN" ] || [ benches/pinocchio/bench.cpp -nt "$BIN" ]; then
  g++ -O3 -DNDEBUG -std=c++17 \
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
    benches/pinocchio/bench.cpp -I/usr/include/eigen3 -I"$PREFIX/include" \
    -L"$PREFIX/lib" -Wl,-rpath,"$PREFIX/lib" \
    -lpinocchio_parsers -lpinocchio_default -lurdfdom_model -lboost_filesystem -lconsole_bridge \
    -o "$BIN"
fi
cargo build --release -q -p lagrangian-bench --bin urdf_speed
RUST=${CARGO_TARGET_DIR:-target}/release/urdf_speed
for _ in $(seq "$ROUNDS"); do
  "$BIN" models/robots/
  "$RUST"
done
