#!/usr/bin/env python3
"""The four-bar of models/src/linkages.rs (FourBar) with SymPy's
LagrangesMethod and hol_coneqs: the derivation timed (median of 5 fresh
processes), then its equations as C (sympy.cse + ccode), compiled with
gcc -O3 and solved the same way as the Rust side (Cholesky of M, the Schur
complement S = J M^-1 J^T by Cholesky), timed in a C loop over 64 states.

  python3 benches/constraints_sympy.py [WORKDIR]

Prints the derivation time, the C time per q'' and lambda (the compiled
WORKDIR/fourbar takes N and RUNS, so `valgrind --tool=callgrind fourbar
100000 1` minus `fourbar 0 1` counts its instructions), and q'', lambda
at the check state of `constraints point` (benches/src/bin/constraints.rs)
so the two can be compared digit by digit (SymPy's lambda, with its
mass_matrix [M | lambda coefficients], comes out equal to ours).
"""
import os
import statistics
import subprocess
import sys
import time

import sympy as sp
from sympy.physics.mechanics import LagrangesMethod, ReferenceFrame, dynamicsymbols


def derive():
    t = dynamicsymbols._t
    th = dynamicsymbols("th1:4")
    thd = [x.diff(t) for x in th]
    a, b, c, d, m1, m2, m3, g, tau = sp.symbols("a b c d m1 m2 m3 g torque")
    e = [sp.Matrix([sp.cos(x), sp.sin(x)]) for x in th]
    g1 = a * e[0] / 2
    g2 = a * e[0] + b * e[1] / 2
    g3 = a * e[0] + b * e[1] + c * e[2] / 2
    vel = lambda p: p.diff(t)  # noqa: E731
    T = (m1 * vel(g1).dot(vel(g1)) + m2 * vel(g2).dot(vel(g2))
         + m3 * vel(g3).dot(vel(g3))) / 2 + (m1 * a**2 * thd[0]**2
                                              + m2 * b**2 * thd[1]**2
                                              + m3 * c**2 * thd[2]**2) / 24
    V = g * (m1 * g1[1] + m2 * g2[1] + m3 * g3[1])
    tip = a * e[0] + b * e[1] + c * e[2]
    N = ReferenceFrame("N")
    A = N.orientnew("A", "Axis", [th[0], N.z])
    t0 = time.perf_counter()
    LM = LagrangesMethod(T - V, th, hol_coneqs=[tip[0] - d, tip[1]],
                         forcelist=[(A, tau * N.z)], frame=N)
    LM.form_lagranges_equations()
    MM = LM.mass_matrix
    f = LM.forcing
    J = LM._m_cd
    gamma = LM._f_cd
    elapsed = time.perf_counter() - t0
    return elapsed, (th, thd, (a, b, c, d, m1, m2, m3, g, tau), MM, f, J, gamma)


C_MAIN = r"""
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>
void eval(const double *q, const double *v, const double *p, double *M, double *L,
          double *f, double *J, double *gam);
/* M q'' - L lam = f with L = lam coefficients, J q'' = gam: q'' = M^-1 (f + L lam),
   J M^-1 (f + L lam) = gam -> (J M^-1 L) lam = gam - J M^-1 f. */
static void solve(const double *q, const double *v, const double *p, double *qdd, double *lam) {
    double M[9], L[6], f[3], J[6], gam[2];
    eval(q, v, p, M, L, f, J, gam);
    double l00 = sqrt(M[0]), l10 = M[3] / l00, l20 = M[6] / l00;
    double l11 = sqrt(M[4] - l10 * l10), l21 = (M[7] - l20 * l10) / l11;
    double l22 = sqrt(M[8] - l20 * l20 - l21 * l21);
#define SOLVE(b0, b1, b2, x) { double y0 = (b0) / l00, y1 = ((b1) - l10 * y0) / l11, \
    y2 = ((b2) - l20 * y0 - l21 * y1) / l22; x[2] = y2 / l22; x[1] = (y1 - l21 * x[2]) / l11; \
    x[0] = (y0 - l10 * x[1] - l20 * x[2]) / l00; }
    double a0[3], x0[3], x1[3];
    SOLVE(f[0], f[1], f[2], a0);
    SOLVE(L[0], L[2], L[4], x0);
    SOLVE(L[1], L[3], L[5], x1);
    double s00 = J[0] * x0[0] + J[1] * x0[1] + J[2] * x0[2];
    double s01 = J[0] * x1[0] + J[1] * x1[1] + J[2] * x1[2];
    double s10 = J[3] * x0[0] + J[4] * x0[1] + J[5] * x0[2];
    double s11 = J[3] * x1[0] + J[4] * x1[1] + J[5] * x1[2];
    double r0 = gam[0] - (J[0] * a0[0] + J[1] * a0[1] + J[2] * a0[2]);
    double r1 = gam[1] - (J[3] * a0[0] + J[4] * a0[1] + J[5] * a0[2]);
    double det = s00 * s11 - s01 * s10;
    lam[0] = (s11 * r0 - s01 * r1) / det;
    lam[1] = (s00 * r1 - s10 * r0) / det;
    for (int i = 0; i < 3; i++) qdd[i] = a0[i] + x0[i] * lam[0] + x1[i] * lam[1];
}
int main(int argc, char **argv) {
    double p[9] = {1.0, 4.0, 3.0, 4.5, 1.0, 2.0, 1.5, 9.81, 0.0};
    double qs[64][3], vs[64][3], us[64];
    for (int i = 0; i < 64; i++) {
        double s = i / 64.0;
        qs[i][0] = 6.283185307179586 * s - 3.141592653589793; qs[i][1] = 0.5 + 0.3 * s;
        qs[i][2] = -1.8 - 0.2 * s;
        vs[i][0] = 3.0 * (1.0 - 2.0 * s); vs[i][1] = 0.5 * s; vs[i][2] = -0.4 * s;
        us[i] = 4.0 * s - 2.0;
    }
    double q[3] = {0.3, 0.5, -1.8}, v[3] = {1.0, -0.5, 0.2}, qdd[3], lam[2];
    p[8] = 1.5;
    solve(q, v, p, qdd, lam);
    printf("check q''= %.15e %.15e %.15e lam= %.15e %.15e\n", qdd[0], qdd[1], qdd[2], lam[0], lam[1]);
    long n = argc > 1 ? atol(argv[1]) : 2000000;
    int runs = argc > 2 ? atoi(argv[2]) : 5;
    double acc = 0.0, best[5] = {0, 0, 0, 0, 0};
    for (int r = 0; r < runs && r < 5; r++) {
        struct timespec t0, t1;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (long k = 0; k < n; k++) {
            int i = k & 63;
            p[8] = us[i];
            solve(qs[i], vs[i], p, qdd, lam);
            acc += qdd[0];
        }
        clock_gettime(CLOCK_MONOTONIC, &t1);
        best[r] = ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / n;
    }
    for (int i = 0; i < 5; i++) for (int j = i + 1; j < 5; j++)
        if (best[j] < best[i]) { double t = best[i]; best[i] = best[j]; best[j] = t; }
    printf("C ns per q'' and lambda: median %.1f (of 5 runs of %ld) [%g]\n", best[2], n, acc);
    return 0;
}
"""


def emit_c(data, path):
    th, thd, params, MM, f, J, gamma = data
    syms = {}
    qs = sp.symbols("q0:3")
    vs = sp.symbols("v0:3")
    ps = sp.symbols("p0:9")
    t = dynamicsymbols._t
    for i in range(3):
        syms[thd[i]] = vs[i]
    sub = lambda e: e.subs(syms).subs(dict(zip(th, qs))).subs(dict(zip(params, ps)))  # noqa: E731
    M = MM[:, :3]
    L = MM[:, 3:]
    outs = [("M", M), ("L", L), ("f", f), ("J", J), ("gam", gamma)]
    exprs = []
    names = []
    for name, m in outs:
        for i in range(m.shape[0]):
            for j in range(m.shape[1]):
                exprs.append(sub(m[i, j]))
                names.append(f"{name}[{i * m.shape[1] + j}]")
    del t
    reps, red = sp.cse(exprs)
    lines = ["#include <math.h>",
             "void eval(const double *q, const double *v, const double *p, double *M, "
             "double *L, double *f, double *J, double *gam) {"]
    for i in range(3):
        lines.append(f"  const double q{i} = q[{i}], v{i} = v[{i}];")
    for i in range(9):
        lines.append(f"  const double p{i} = p[{i}];")
    for s, e in reps:
        lines.append(f"  const double {s} = {sp.ccode(e)};")
    for n, e in zip(names, red):
        lines.append(f"  {n} = {sp.ccode(e)};")
    lines.append("}")
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
    ops = sum(sp.count_ops(e) for _, e in reps) + sum(sp.count_ops(e) for e in red)
    return ops


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--derive-only":
        elapsed, _ = derive()
        print(elapsed)
        return
    work = sys.argv[1] if len(sys.argv) > 1 else "/tmp/constraints-sympy"
    os.makedirs(work, exist_ok=True)
    times = []
    for _ in range(5):
        out = subprocess.run([sys.executable, __file__, "--derive-only"],
                             capture_output=True, text=True, check=True)
        times.append(float(out.stdout.strip()))
    print(f"SymPy {sp.__version__} LagrangesMethod(hol_coneqs) derivation: median "
          f"{statistics.median(times):.2f} s of 5 ({', '.join(f'{x:.2f}' for x in times)})")
    _, data = derive()
    ops = emit_c(data, os.path.join(work, "fourbar_eval.c"))
    print(f"C operations after cse (sympy.count_ops): {ops}")
    with open(os.path.join(work, "main.c"), "w") as fh:
        fh.write(C_MAIN)
    exe = os.path.join(work, "fourbar")
    subprocess.run(["gcc", "-O3", "-o", exe, os.path.join(work, "main.c"),
                    os.path.join(work, "fourbar_eval.c"), "-lm"], check=True)
    print(subprocess.run([exe], capture_output=True, text=True, check=True).stdout, end="")


if __name__ == "__main__":
    main()
