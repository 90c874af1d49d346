//! Property 6: Lagrange's equations of random systems against nested dual
//! numbers.

use lagrangian_engine::lagrange::{self, Declaration, Forces};

use super::*;

/// A point mass: its mass and the components of its position, functions of
/// t, q and the parameters.
pub(crate) type Mass = (f64, Vec<E>);

#[derive(Debug, Clone)]
pub(crate) struct System {
    pub(crate) n: usize,
    pub(crate) masses: Vec<Mass>,
    pub(crate) potential: E,
    pub(crate) states: Vec<State>,
}

#[derive(Debug, Clone)]
pub(crate) struct State {
    pub(crate) q: Vec<f64>,
    pub(crate) qd: Vec<f64>,
    pub(crate) t: f64,
    pub(crate) params: [f64; 2],
}

/// Trig/polynomial trees in q₀..qₙ₋₁ (plus t and parameters, rarely).
pub(crate) fn position(n: usize) -> BoxedStrategy<E> {
    let leaf = prop_oneof![
        4 => (0..n as u32).prop_map(|i| E::Sym(Sym::Coord(i))),
        2 => (-2.0f64..2.0).prop_map(E::Num),
        1 => (0u32..2).prop_map(|i| E::Sym(Sym::Param(i))),
        1 => Just(E::Sym(Sym::Time)),
    ];
    leaf.prop_recursive(3, 16, 2, |inner| {
        let b = || inner.clone();
        prop_oneof![
            3 => (b(), b()).prop_map(|(x, y)| E::Add(bx(x), bx(y))),
            1 => (b(), b()).prop_map(|(x, y)| E::Sub(bx(x), bx(y))),
            2 => (b(), b()).prop_map(|(x, y)| E::Mul(bx(x), bx(y))),
            2 => b().prop_map(|x| E::F(Func::Sin, bx(x))),
            2 => b().prop_map(|x| E::F(Func::Cos, bx(x))),
            1 => (b(), 2i32..=3).prop_map(|(x, k)| E::Powi(bx(x), k)),
        ]
    })
    .boxed()
}

pub(crate) fn system() -> impl Strategy<Value = System> {
    (1usize..=3).prop_flat_map(|n| {
        let mass = (0.5f64..2.0, prop::collection::vec(position(n), 2..=3));
        let state = (
            prop::collection::vec(-2.0f64..2.0, n),
            prop::collection::vec(-2.0f64..2.0, n),
            -1.0f64..1.0,
            prop::array::uniform2(-2.0f64..2.0),
        )
            .prop_map(|(q, qd, t, params)| State { q, qd, t, params });
        (
            prop::collection::vec(mass, 1..=3),
            position(n),
            prop::collection::vec(state, 2),
        )
            .prop_map(move |(masses, potential, states)| System {
                n,
                masses,
                potential,
                states,
            })
    })
}

/// L = Σ ½ m |ṗ|² − V with ṗ by duals along (t: 1, q: q̇), in any scalar type.
pub(crate) fn lagrangian<S: Scalar>(sys: &System, q: &[S], qd: &[S], t: S, params: &[f64; 2]) -> S {
    let motion = |s: Sym| -> Dual<S> {
        match s {
            Sym::Coord(i) => Dual::var(q[i as usize], qd[i as usize]),
            Sym::Time => Dual::var(t, S::cst(1.0)),
            Sym::Param(j) => Dual::cst(params[j as usize]),
            other => panic!("{other:?} in a position"),
        }
    };
    let mut kinetic = S::cst(0.0);
    for (m, components) in &sys.masses {
        for c in components {
            let v = eval::<Dual<S>>(c, &motion).d;
            kinetic = kinetic.add(S::cst(0.5 * m).mul(v.mul(v)));
        }
    }
    let at = |s: Sym| -> S {
        match s {
            Sym::Coord(i) => q[i as usize],
            Sym::Time => t,
            Sym::Param(j) => S::cst(params[j as usize]),
            other => panic!("{other:?} in the potential"),
        }
    };
    kinetic.sub(eval(&sys.potential, &at))
}

pub(crate) type D2 = Dual<Dual<Bound>>;

/// A second-order variable: value `x`, outer seed `a`, inner seed `b`.
pub(crate) fn var2(x: f64, a: f64, b: f64) -> D2 {
    Dual::var(
        Dual::var(Bound::exact(x), Bound::exact(b)),
        Dual::var(Bound::exact(a), Bound::exact(0.0)),
    )
}

/// L at a state with seeds `(outer, inner)` on q, q̇ and t.
pub(crate) fn lagrangian_seeded(
    sys: &System,
    st: &State,
    q_seed: &dyn Fn(usize) -> (f64, f64),
    qd_seed: &dyn Fn(usize) -> (f64, f64),
    t_seed: (f64, f64),
) -> D2 {
    let q: Vec<D2> = (0..sys.n)
        .map(|k| var2(st.q[k], q_seed(k).0, q_seed(k).1))
        .collect();
    let qd: Vec<D2> = (0..sys.n)
        .map(|k| var2(st.qd[k], qd_seed(k).0, qd_seed(k).1))
        .collect();
    let t = var2(st.t, t_seed.0, t_seed.1);
    lagrangian(sys, &q, &qd, t, &st.params)
}

pub(crate) fn unit(k: usize, i: usize) -> f64 {
    if k == i { 1.0 } else { 0.0 }
}

#[test]
pub(crate) fn lagrange_matches_nested_duals() {
    run("lagrange", 1000, system(), |sys, stats| {
        let n = sys.n;
        let mut g = Graph::new();
        let mut d = Differentiator::new();
        let one = g.constant(1.0);
        let mut seeds = vec![(Sym::Time, one)];
        for i in 0..n as u32 {
            let v = g.sym(Sym::Vel(i));
            seeds.push((Sym::Coord(i), v));
        }
        let along = d.tangent(seeds);
        let mut terms = Vec::new();
        for (m, components) in &sys.masses {
            for c in components {
                let p = build(&mut g, c);
                let v = d.derive(&mut g, p, along);
                terms.push((g.powi(v, 2), 0.5 * m));
            }
        }
        let kinetic = g.sum(&terms);
        let potential = build(&mut g, &sys.potential);
        let decl = Declaration {
            coordinates: n,
            kinetic,
            potential,
            forces: Forces::None,
            dissipation: None,
        };
        let eq = match lagrange::derive(&mut g, &mut d, &decl) {
            Ok(eq) => eq,
            Err(e) => return Err(TestCaseError::fail(format!("derive failed: {e:?}"))),
        };
        for i in 0..n {
            for j in 0..n {
                prop_assert_eq!(eq.mass[(i, j)], eq.mass[(j, i)], "M not symmetric");
            }
        }
        for st in &sys.states {
            let env = |s: Sym| -> f64 {
                match s {
                    Sym::Coord(i) => st.q[i as usize],
                    Sym::Vel(i) => st.qd[i as usize],
                    Sym::Time => st.t,
                    Sym::Param(j) => st.params[j as usize],
                    Sym::Input(_) => panic!("no inputs"),
                    Sym::Var(_) => panic!("no integration variables"),
                }
            };
            let benv = |s: Sym| Bound::exact(env(s));
            let none = |_: usize| (0.0, 0.0);
            for i in 0..n {
                for j in 0..n {
                    // M_ij = ∂²L/∂q̇_i∂q̇_j.
                    let l = lagrangian_seeded(
                        &sys,
                        st,
                        &none,
                        &|k| (unit(k, i), unit(k, j)),
                        (0.0, 0.0),
                    );
                    let m = eq.mass[(i, j)];
                    let value = g.eval(m, &env);
                    prop_assert_eq!(
                        value.to_bits(),
                        g.eval(eq.mass[(j, i)], &env).to_bits(),
                        "M values not symmetric"
                    );
                    let bound: Bound = eval_graph(&g, m, &benv);
                    compare(
                        stats,
                        &|| format!("M[{i}][{j}] at {st:?}"),
                        l.d.d,
                        value,
                        bound,
                    )?;
                }
                // f_i = ∂L/∂q_i − Σ_j ∂²L/∂q̇_i∂q_j q̇_j − ∂²L/∂q̇_i∂t.
                let dl_dq = lagrangian_seeded(&sys, st, &|k| (0.0, unit(k, i)), &none, (0.0, 0.0))
                    .v
                    .d;
                let mut f = dl_dq;
                for j in 0..n {
                    let l = lagrangian_seeded(
                        &sys,
                        st,
                        &|k| (0.0, unit(k, j)),
                        &|k| (unit(k, i), 0.0),
                        (0.0, 0.0),
                    );
                    f = f.sub(l.d.d.mul(Bound::exact(st.qd[j])));
                }
                let l = lagrangian_seeded(&sys, st, &none, &|k| (unit(k, i), 0.0), (0.0, 1.0));
                f = f.sub(l.d.d);
                let value = g.eval(eq.forcing[i], &env);
                let bound: Bound = eval_graph(&g, eq.forcing[i], &benv);
                compare(stats, &|| format!("f[{i}] at {st:?}"), f, value, bound)?;
            }
        }
        Ok(())
    });
}
