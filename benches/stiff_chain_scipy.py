#!/usr/bin/env python3
"""SciPy's solve_ivp on the stiff spring-mass chain of runtime/tests/stiff.rs.

Four unit masses on a line, springs k = (1, 1e6, 1, 1e6) N/m (wall-mass 0,
then between neighbours), started on the two slow modes:
q0 = phi_0 + 0.5 phi_1, v0 = 0.3 omega_1 phi_1 (mode shapes orthonormal,
sorted by frequency, each signed so its largest-magnitude entry is positive,
as the Rust test does). The error is the maximum over the outputs
t = 0, 0.5, ..., 20 s of max(|q - q_exact|_inf, |v - v_exact|_inf) against the
modal solution.

Runs Radau (rtol = atol = 1e-8, the analytic Jacobian, like the Rust test)
and RK45 at rtol = atol = 1e-10 (the tolerance at which the runtime's DOPRI5
reaches the same error), then, unless --no-rust, the Rust test that measures
the runtime's Radau5 and DOPRI5 on the same problem, and prints all counts.

    pip install scipy
    python3 benches/stiff_chain_scipy.py
"""

import re
import subprocess
import sys
import time

import numpy as np
from scipy.integrate import solve_ivp

K = np.array([1.0, 1e6, 1.0, 1e6])
N = len(K)
T_END = 20.0


def stiffness():
    kk = np.zeros((N, N))
    for i in range(N):
        kk[i, i] += K[i]
        if i > 0:
            kk[i - 1, i - 1] += K[i]
            kk[i - 1, i] -= K[i]
            kk[i, i - 1] -= K[i]
    return kk


KK = stiffness()
W2, PHI = np.linalg.eigh(KK)  # ascending
for j in range(N):
    col = PHI[:, j]
    PHI[:, j] = col * np.sign(col[np.argmax(np.abs(col))])
OMEGA = np.sqrt(W2)
Q0 = PHI[:, 0] + 0.5 * PHI[:, 1]
V0 = 0.3 * OMEGA[1] * PHI[:, 1]


def exact(t):
    a = PHI.T @ Q0
    b = PHI.T @ V0
    s, c = np.sin(OMEGA * t), np.cos(OMEGA * t)
    return PHI @ (a * c + b / OMEGA * s), PHI @ (-a * OMEGA * s + b * c)


def rhs(_t, y):
    return np.concatenate([y[N:], -KK @ y[:N]])


JAC = np.block([[np.zeros((N, N)), np.eye(N)], [-KK, np.zeros((N, N))]])


def jac(_t, _y):
    return JAC


def error(sol):
    worst = 0.0
    for k, t in enumerate(sol.t):
        q, v = exact(t)
        worst = max(worst, np.abs(sol.y[:N, k] - q).max(), np.abs(sol.y[N:, k] - v).max())
    return worst


def run(method, tol, **kw):
    t_eval = np.linspace(0.0, T_END, 41)
    start = time.perf_counter()
    sol = solve_ivp(rhs, (0.0, T_END), np.concatenate([Q0, V0]), method=method,
                    rtol=tol, atol=tol, t_eval=t_eval, **kw)
    elapsed = time.perf_counter() - start
    assert sol.success, sol.message
    print(f"SciPy {method:5} rtol {tol:.0e}: error {error(sol):.2e}, {sol.nfev} RHS, "
          f"{sol.njev} Jacobians, {sol.nlu} LU, {elapsed * 1e3:.1f} ms")
    return sol


def main():
    print(f"frequencies {OMEGA}")
    print(f"q0 = {Q0.tolist()}, v0 = {V0.tolist()}")
    # SciPy does not transform the tolerances as RADAU5 does (the runtime's
    # Radau5 integrates with 0.1 rtol^(2/3)), so several are shown.
    for tol in (1e-6, 1e-7, 1e-8, 1e-10):
        run("Radau", tol, jac=jac)
    run("RK45", 1e-10)
    if "--no-rust" in sys.argv:
        return
    out = subprocess.run(
        ["cargo", "test", "-q", "-p", "lagrangian-runtime", "--test", "stiff", "--",
         "--nocapture", "--test-threads", "1", "chain"],
        capture_output=True, text=True, check=True).stdout
    for line in out.splitlines():
        m = re.search(r"(Radau5: error.*|q0 = .*|exact Jacobians.*)", line)
        if m:
            print("Rust", m.group(1))


if __name__ == "__main__":
    main()
