#!/usr/bin/env python3
"""SymPy anchors of the 3D rigid bodies: the heavy top, the quadrotor with a
tethered load, the 3D double pendulum of rods on universal joints (the
declarations of models/src/{top,quadrotor,double_pendulum_3d}.rs), each
derived with sympy.physics.mechanics.KanesMethod, then `cse` + `ccode` and
gcc -O3, as ../shared/anchors/npendulum_sympy.py does the N-pendulum (its
npendulum_common.py supplies the C harness: M+f per call, median of 15
repetitions of a calibrated loop).

Usage (benches/anchors_3d.sh runs it in a working copy of the anchors):
  python anchors_3d.py --ours VALUES_JSON [--reps 5] [SYSTEM ...]
  python anchors_3d.py --derive-only SYSTEM      (one timed derivation)

VALUES_JSON is the output of `cargo run --release -p lagrangian-bench --bin
three_d_values`: for each system the test state (q, qd and the parameters,
inputs last, in the order of PARAMS below) and our generated M (row major)
and f there. SymPy's C is evaluated at that same state and must agree
(relative 1e-12 of the largest entry), so both sides compute the same
system. Prints one JSON line per system and writes results/anchors_3d.json.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import time

import sympy as sp
from sympy.physics.mechanics import (KanesMethod, Particle, Point,
                                     ReferenceFrame, RigidBody,
                                     dynamicsymbols, inertia)

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import npendulum_common as C  # noqa: E402

C.BUILD = os.path.join(HERE, "build3d")

# Parameter order of each system (inputs last), shared with the Rust side.
PARAMS = {
    "top": ["m", "g", "l", "i1", "i3"],
    "quadrotor": ["m", "ixx", "iyy", "izz", "arm", "drag", "m_load",
                  "tether", "g", "f1", "f2", "f3", "f4"],
    "dp3d": ["m1", "m2", "l1", "l2", "r", "g"],
}
COORDS = {
    "top": ["psi", "theta", "phi"],
    "quadrotor": ["x", "y", "z", "psi", "theta", "phi", "alpha", "beta"],
    "dp3d": ["a1", "b1", "a2", "b2"],
}


def kane(name, q, bodies, forces, N):
    n = len(q)
    u = dynamicsymbols(f"u1:{n + 1}")
    kd = [qi.diff() - ui for qi, ui in zip(q, u)]
    KM = KanesMethod(N, q_ind=q, u_ind=u, kd_eqs=kd)
    KM.kanes_equations(bodies, forces)
    return KM.mass_matrix, KM.forcing, u


def build(name):
    """Kinematics, bodies and forces of one system; returns (q, bodies,
    forces, N, params)."""
    p = {s: sp.Symbol(s, real=True) for s in PARAMS[name]}
    q = dynamicsymbols(" ".join(COORDS[name]))
    N = ReferenceFrame("N")
    O = Point("O")
    O.set_vel(N, 0)
    if name == "top":
        psi, theta, phi = q
        B = ReferenceFrame("B")
        B.orient_body_fixed(N, (psi, theta, phi), "ZXZ")
        G = O.locatenew("G", p["l"] * B.z)
        G.v2pt_theory(O, N, B)
        # Inertia i1, i1, i3 about the fixed tip O, as the declaration.
        top = RigidBody("top", G, B, p["m"],
                        (inertia(B, p["i1"], p["i1"], p["i3"]), O))
        bodies = [top]
        forces = [(G, -p["m"] * p["g"] * N.z)]
    elif name == "quadrotor":
        x, y, z, psi, theta, phi, alpha, beta = q
        B = ReferenceFrame("B")
        B.orient_body_fixed(N, (psi, theta, phi), "ZYX")
        T = ReferenceFrame("T")
        T.orient_body_fixed(N, (alpha, beta, 0), "YXZ")
        P = O.locatenew("P", x * N.x + y * N.y + z * N.z)
        P.set_vel(N, P.pos_from(O).dt(N))
        L = P.locatenew("L", -p["tether"] * T.z)
        L.set_vel(N, L.pos_from(O).dt(N))
        arms = [p["arm"] * B.x, p["arm"] * B.y, -p["arm"] * B.x,
                -p["arm"] * B.y]
        rotors = []
        for i, a in enumerate(arms):
            R = P.locatenew(f"R{i + 1}", a)
            R.v2pt_theory(P, N, B)
            rotors.append(R)
        quad = RigidBody("quad", P, B, p["m"],
                         (inertia(B, p["ixx"], p["iyy"], p["izz"]), P))
        load = Particle("load", L, p["m_load"])
        bodies = [quad, load]
        f = [p[f"f{i}"] for i in range(1, 5)]
        forces = [(P, -p["m"] * p["g"] * N.z),
                  (L, -p["m_load"] * p["g"] * N.z)]
        forces += [(R, fi * B.z) for R, fi in zip(rotors, f)]
        forces.append((B, p["drag"] * (f[0] - f[1] + f[2] - f[3]) * B.z))
    elif name == "dp3d":
        a1, b1, a2, b2 = q
        A = ReferenceFrame("A")
        A.orient_body_fixed(N, (a1, b1, 0), "YXZ")
        Bf = ReferenceFrame("B")
        Bf.orient_body_fixed(A, (a2, b2, 0), "YXZ")
        m1, m2, l1, l2, r, g = (p[s] for s in PARAMS["dp3d"])
        C1 = O.locatenew("C1", -l1 / 2 * A.z)
        C1.v2pt_theory(O, N, A)
        J = O.locatenew("J", -l1 * A.z)
        J.v2pt_theory(O, N, A)
        C2 = J.locatenew("C2", -l2 / 2 * Bf.z)
        C2.v2pt_theory(J, N, Bf)
        across1 = m1 * (l1**2 / 12 + r**2 / 4)
        across2 = m2 * (l2**2 / 12 + r**2 / 4)
        rod1 = RigidBody("rod1", C1, A, m1,
                         (inertia(A, across1, across1, m1 * r**2 / 2), C1))
        rod2 = RigidBody("rod2", C2, Bf, m2,
                         (inertia(Bf, across2, across2, m2 * r**2 / 2), C2))
        bodies = [rod1, rod2]
        forces = [(C1, -m1 * g * N.z), (C2, -m2 * g * N.z)]
    else:
        raise ValueError(name)
    return q, bodies, forces, N, p


def derive(name):
    t0 = time.perf_counter()
    q, bodies, forces, N, p = build(name)
    t1 = time.perf_counter()
    M, f, u = kane(name, q, bodies, forces, N)
    t2 = time.perf_counter()
    return {"build_s": t1 - t0, "eom_s": t2 - t1, "derive_total_s": t2 - t0}, \
        (q, u, p, M, f)


def full(name, d, ours):
    q, u, p, M, f = d
    n = len(q)
    qs = sp.symbols(COORDS[name])
    qds = sp.symbols([c + "d" for c in COORDS[name]])
    rep = {**dict(zip(u, qds)), **dict(zip(q, qs))}
    Mx, fx = M.xreplace(rep), f.xreplace(rep)
    exprs = list(Mx) + list(fx)
    res = {}
    t0 = time.perf_counter()
    repl, reduced = sp.cse(exprs)
    res["cse_s"] = time.perf_counter() - t0
    res["ops_cse"] = int(sum(sp.count_ops(e) for _, e in repl)
                         + sum(sp.count_ops(e) for e in reduced))
    params = [p[s] for s in PARAMS[name]]
    os.makedirs(C.BUILD, exist_ok=True)
    src = os.path.join(C.BUILD, f"sympy_kane_{name}.c")
    lines = ["#include <math.h>",
             "void eval_Mf(const double *restrict q, const double *restrict qd,"
             " const double *restrict p, double *restrict M, double *restrict f) {"]
    lines += [f"  const double {s} = q[{i}];" for i, s in enumerate(qs)]
    lines += [f"  const double {s} = qd[{i}];" for i, s in enumerate(qds)]
    lines += [f"  const double {s} = p[{i}];" for i, s in enumerate(params)]
    lines += [f"  const double {s} = {sp.ccode(e)};" for s, e in repl]
    lines += [f"  M[{k}] = {sp.ccode(e)};" for k, e in enumerate(reduced[:n * n])]
    lines += [f"  f[{k}] = {sp.ccode(e)};" for k, e in enumerate(reduced[n * n:])]
    lines.append("}")
    with open(src, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    o = ours[name]
    cres = C.compile_and_bench(f"3d_{name}", [src], n, len(params),
                               o["q"], o["qd"], o["p"])
    res["check_relerr_M"] = C.rel_err(cres.pop("M"), o["M"])
    res["check_relerr_f"] = C.rel_err(cres.pop("f"), o["f"])
    cres.pop("qdd", None)
    res.update(cres)
    for what in ("check_relerr_M", "check_relerr_f"):
        if not res[what] <= 1e-12:
            raise SystemExit(f"{name}: SymPy and ours disagree, {what} = {res[what]}")
    return res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("systems", nargs="*", default=["top", "quadrotor", "dp3d"])
    ap.add_argument("--ours")
    ap.add_argument("--reps", type=int, default=5)
    ap.add_argument("--derive-only")
    a = ap.parse_args()
    if a.derive_only:
        timings, _ = derive(a.derive_only)
        print(json.dumps(timings))
        return
    with open(a.ours) as fh:
        ours = json.load(fh)
    out = {}
    for name in a.systems:
        # Each timed derivation in a fresh process, so SymPy's cache does not help.
        reps = []
        for _ in range(a.reps):
            o = subprocess.run([sys.executable, __file__, "--derive-only", name],
                               capture_output=True, text=True, check=True).stdout
            reps.append(json.loads(o.splitlines()[-1])["derive_total_s"])
        _, d = derive(name)
        res = {"system": name, "sympy": sp.__version__,
               "derive_median_s": statistics.median(reps), "derive_s": reps}
        res.update(full(name, d, ours))
        out[name] = res
        print(json.dumps(res), flush=True)
    os.makedirs(os.path.join(HERE, "results"), exist_ok=True)
    C.dump(out, os.path.join(HERE, "results", "anchors_3d.json"))


if __name__ == "__main__":
    main()
