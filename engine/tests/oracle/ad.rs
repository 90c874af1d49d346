//! The oracle: M, f, Q, T and V of a system from T and V alone, by
//! forward-mode automatic differentiation (`num-dual`).

use super::*;

/// The terms of T, and V, at z = (q, q̇, t) over any scalar type.
pub(crate) fn energies<D: DualNum<f64> + Copy>(sys: &System, st: &State, z: &[D]) -> (Vec<D>, D) {
    let n = sys.n;
    let (q, qd, t) = (&z[..n], &z[n..2 * n], z[2 * n]);
    let env = Env {
        p: &st.p,
        q,
        qd,
        u: &st.u,
        t,
    };
    // dt(·) by one more dual number: q + ε q̇, t + ε.
    let moving: Vec<Dual<D, f64>> = (0..n).map(|j| Dual::new(q[j], qd[j])).collect();
    let env_dt = Env {
        p: &st.p,
        q: &moving,
        qd: &[],
        u: &st.u,
        t: Dual::new(t, D::one()),
    };
    let mut terms = Vec::new();
    let mut prev: Option<[Dual<D, f64>; 3]> = None;
    for (b, body) in sys.bodies.iter().enumerate() {
        let mut p = [0, 1, 2].map(|k| eval(&body.offset[k], &env_dt));
        if let (true, Some(pp)) = (body.chained, prev) {
            p = [0, 1, 2].map(|k| pp[k] + p[k]);
        }
        prev = Some(p);
        let v2 = p[0].eps * p[0].eps + p[1].eps * p[1].eps + p[2].eps * p[2].eps;
        terms.push(v2 * (0.5 * st.p[sys.mass(b)]));
    }
    for (i, &v) in qd.iter().enumerate() {
        terms.push(v * v * (0.5 * st.p[sys.stiffness(i)]));
    }
    for (r, rotor) in sys.rotors.iter().enumerate() {
        let w = eval(&rotor.weight, &env);
        let s = eval(&rotor.angle, &env_dt).eps;
        terms.push((w * w + 1.0) * s * s * (0.5 * st.p[sys.inertia(r)]));
    }
    if let Some((a, i)) = &sys.gyro {
        terms.push(eval(a, &env) * qd[*i]);
    }
    (terms, eval(&sys.potential, &env))
}

/// The Rayleigh function at z, over any scalar type.
pub(crate) fn dissipation<D: DualNum<f64> + Copy>(a: &[E], st: &State, z: &[D]) -> D {
    let n = a.len();
    let env = Env {
        p: &st.p,
        q: &z[..n],
        qd: &z[n..2 * n],
        u: &st.u,
        t: z[2 * n],
    };
    let s = a
        .iter()
        .enumerate()
        .fold(D::zero(), |s, (i, a)| s + eval(a, &env) * z[n + i]);
    s * s * 0.5
}

/// What the engine must reproduce at one state, with the scale of each.
pub(crate) struct Expected {
    pub(crate) kinetic: (f64, f64),
    pub(crate) potential: (f64, f64),
    pub(crate) forces: Vec<(f64, f64)>,
    pub(crate) mass: Vec<Vec<(f64, f64)>>,
    pub(crate) forcing: Vec<(f64, f64)>,
}

pub(crate) fn stacked(st: &State) -> Vec<f64> {
    st.q.iter().chain(&st.qd).copied().chain([st.t]).collect()
}

/// T and V as hyper-dual numbers with their two directions on z_a and z_b.
pub(crate) fn second(sys: &System, st: &State, a: usize, b: usize) -> (HyperDual64, HyperDual64) {
    let z: Vec<HyperDual64> = stacked(st)
        .iter()
        .enumerate()
        .map(|(k, &x)| HyperDual64::new(x, f64::from(k == a), f64::from(k == b), 0.0))
        .collect();
    let (terms, v) = energies(sys, st, &z);
    (terms.into_iter().sum(), v)
}

pub(crate) fn oracle(sys: &System, st: &State) -> Expected {
    let n = sys.n;
    let env = st.env();
    let z = stacked(st);

    let (terms, v) = energies(sys, st, &z);
    let kinetic = (
        terms.iter().sum(),
        terms
            .iter()
            .zip(0..)
            .map(|(t, k)| {
                // The gyroscopic term is last; the others are ≥ 0 products.
                match (&sys.gyro, k + 1 == terms.len()) {
                    (Some((a, i)), true) => mag(a, &env) * st.qd[*i].abs(),
                    _ => t.abs(),
                }
            })
            .sum(),
    );
    let potential = (v, mag(&sys.potential, &env));

    // Q, and its scale.
    let mut forces: Vec<(f64, f64)> = match &sys.forces {
        Forces::None => vec![(0.0, 0.0); n],
        Forces::Direct(f) | Forces::Power(f) => {
            f.iter().map(|f| (eval(f, &env), mag(f, &env))).collect()
        }
    };
    if let Some(a) = &sys.dissipation {
        let sum_mag: f64 = a
            .iter()
            .enumerate()
            .map(|(i, a)| mag(a, &env) * st.qd[i].abs())
            .sum();
        for (i, (q, s)) in forces.iter_mut().enumerate() {
            let zd: Vec<Dual64> = z
                .iter()
                .enumerate()
                .map(|(k, &x)| Dual64::new(x, f64::from(k == n + i)))
                .collect();
            *q -= dissipation(a, st, &zd).eps;
            *s += mag(&a[i], &env) * sum_mag;
        }
    }

    // M[i][j] = ∂²T/∂q̇ᵢ∂q̇ⱼ.
    let upper: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (i..n)
                .map(|j| second(sys, st, n + i, n + j).0.eps1eps2)
                .collect()
        })
        .collect();
    let m = |i: usize, j: usize| upper[i.min(j)][i.abs_diff(j)];
    let mass = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| (m(i, j), (m(i, i) * m(j, j)).sqrt()))
                .collect()
        })
        .collect();

    // f = Q + ∂L/∂q − (∂²L/∂q̇∂q) q̇ − ∂²L/∂q̇∂t.
    let mut forcing = Vec::with_capacity(n);
    for (i, &(mut value, mut scale)) in forces.iter().enumerate() {
        for j in 0..n {
            let (t, v) = second(sys, st, j, n + i);
            if j == i {
                // The gradient along z_a = qᵢ.
                value += t.eps1 - v.eps1;
                scale += t.eps1.abs() + v.eps1.abs();
            }
            let mixed = (t.eps1eps2 - v.eps1eps2) * st.qd[j];
            value -= mixed;
            scale += mixed.abs();
        }
        let (t, v) = second(sys, st, 2 * n, n + i);
        let mixed = t.eps1eps2 - v.eps1eps2;
        value -= mixed;
        scale += mixed.abs();
        forcing.push((value, scale));
    }

    Expected {
        kinetic,
        potential,
        forces,
        mass,
        forcing,
    }
}
