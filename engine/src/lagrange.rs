//! Lagrange's equation, d/dt(∂L/∂q̇) − ∂L/∂q = Q, in the form M(t, q) q̈ = f.
//!
//! With L = T − V and momenta p = ∂L/∂q̇:
//!
//! - M = ∂p/∂q̇ (symmetric: only j ≥ i is derived);
//! - f = Q + ∂L/∂q − (∂p/∂q) q̇ − ∂p/∂t, where the last two terms are the
//!   time derivative of p with the velocities held fixed, computed as one
//!   directional derivative along {t: 1, qᵢ: q̇ᵢ} rather than a full Jacobian.
//!
//! Q is given directly, or as the power P it delivers (Qᵢ = ∂P/∂q̇ᵢ, P linear
//! in q̇), minus ∂D/∂q̇ᵢ for a Rayleigh dissipation function D.

use crate::diff::Differentiator;
use crate::expr::{Graph, Id, Kinds, Sym};

/// How the generalized forces are declared.
#[derive(Debug, Clone)]
pub enum Forces {
    /// No non-conservative forces.
    None,
    /// Q given component by component.
    Direct(Vec<Id>),
    /// The power P = Q·q̇ the forces deliver.
    Power(Id),
}

/// What a system declares, lowered to expressions.
#[derive(Debug, Clone)]
pub struct Declaration {
    /// Number of coordinates N.
    pub coordinates: usize,
    /// Kinetic energy T(t, q, q̇).
    pub kinetic: Id,
    /// Potential energy V(t, q).
    pub potential: Id,
    /// Non-conservative forces.
    pub forces: Forces,
    /// Rayleigh dissipation function D(t, q, q̇), if any.
    pub dissipation: Option<Id>,
}

/// The derived equations of motion.
#[derive(Debug, Clone)]
pub struct Equations {
    /// `M[i][j]`, symmetric (the same id at `[i][j]` and `[j][i]`).
    pub mass: Vec<Vec<Id>>,
    /// f with M q̈ = f.
    pub forcing: Vec<Id>,
    /// Generalized momenta p = ∂L/∂q̇.
    pub momenta: Vec<Id>,
    /// Generalized forces Q (including dissipation).
    pub forces: Vec<Id>,
    /// Kinetic energy T.
    pub kinetic: Id,
    /// Potential energy V.
    pub potential: Id,
}

/// Why a declaration has no equations of motion of the form M(t, q) q̈ = f.
#[derive(Debug, Clone, PartialEq)]
pub enum DeriveError {
    /// T depends on an input.
    KineticDependsOnInput,
    /// V depends on a velocity or an input.
    PotentialDependsOn(&'static str),
    /// `M[i][j]` depends on the velocities: T is not quadratic in q̇.
    KineticNotQuadratic {
        /// Row.
        i: usize,
        /// Column.
        j: usize,
    },
    /// ∂P/∂q̇ᵢ still depends on q̇: the power is not linear in the velocities.
    PowerNotLinear {
        /// Coordinate index.
        i: usize,
    },
    /// P does not vanish when every velocity is zero.
    PowerAtRest,
    /// `forces` does not have one component per coordinate.
    ForceCount {
        /// Components given.
        given: usize,
        /// Coordinates.
        expected: usize,
    },
    /// The dissipation function depends on an input.
    DissipationDependsOnInput,
    /// The node budget was exceeded while deriving.
    OverBudget,
}

/// Derives M and f from a declaration.
pub fn derive(
    g: &mut Graph,
    d: &mut Differentiator,
    decl: &Declaration,
) -> Result<Equations, DeriveError> {
    let n = decl.coordinates;
    if g.kinds(decl.kinetic).has(Kinds::INPUT) {
        return Err(DeriveError::KineticDependsOnInput);
    }
    if g.kinds(decl.potential).has(Kinds::VEL) {
        return Err(DeriveError::PotentialDependsOn("a velocity"));
    }
    if g.kinds(decl.potential).has(Kinds::INPUT) {
        return Err(DeriveError::PotentialDependsOn("an input"));
    }
    let lagrangian = g.sub(decl.kinetic, decl.potential);
    let vel = |i: usize| Sym::Vel(i as u32);
    let coord = |i: usize| Sym::Coord(i as u32);

    let momenta: Vec<Id> = (0..n).map(|i| d.partial(g, lagrangian, vel(i))).collect();
    // Upper triangle by rows; the lower one mirrors it (same ids).
    let mut upper: Vec<Vec<Id>> = Vec::with_capacity(n);
    for (i, &p) in momenta.iter().enumerate() {
        let mut row = Vec::with_capacity(n - i);
        for j in i..n {
            let mij = d.partial(g, p, vel(j));
            if g.kinds(mij).has(Kinds::VEL | Kinds::INPUT) {
                return Err(DeriveError::KineticNotQuadratic { i, j });
            }
            row.push(mij);
        }
        upper.push(row);
        if g.over_budget() {
            return Err(DeriveError::OverBudget);
        }
    }

    let mass: Vec<Vec<Id>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| {
                    let (a, b) = if i <= j { (i, j) } else { (j, i) };
                    upper[a][b - a]
                })
                .collect()
        })
        .collect();
    let forces = generalized_forces(g, d, decl)?;

    // d/dt with q̇ held fixed: seeds t → 1, qᵢ → q̇ᵢ.
    let one = g.constant(1.0);
    let mut seeds = vec![(Sym::Time, one)];
    for i in 0..n {
        let v = g.sym(vel(i));
        seeds.push((coord(i), v));
    }
    let along_motion = d.tangent(seeds);
    let mut forcing = Vec::with_capacity(n);
    for i in 0..n {
        let dl_dq = d.partial(g, lagrangian, coord(i));
        let dp_dt = d.derive(g, momenta[i], along_motion);
        let fi = g.sum(&[(forces[i], 1.0), (dl_dq, 1.0), (dp_dt, -1.0)]);
        forcing.push(crate::factor::distribute_once(g, fi));
        if g.over_budget() {
            return Err(DeriveError::OverBudget);
        }
    }
    Ok(Equations {
        mass,
        forcing,
        momenta,
        forces,
        kinetic: decl.kinetic,
        potential: decl.potential,
    })
}

fn generalized_forces(
    g: &mut Graph,
    d: &mut Differentiator,
    decl: &Declaration,
) -> Result<Vec<Id>, DeriveError> {
    let n = decl.coordinates;
    let vel = |i: usize| Sym::Vel(i as u32);
    let mut q = match &decl.forces {
        Forces::None => vec![g.constant(0.0); n],
        Forces::Direct(v) => {
            if v.len() != n {
                return Err(DeriveError::ForceCount {
                    given: v.len(),
                    expected: n,
                });
            }
            v.clone()
        }
        Forces::Power(p) => {
            let p = *p;
            let mut q = Vec::with_capacity(n);
            for i in 0..n {
                let qi = d.partial(g, p, vel(i));
                if g.kinds(qi).has(Kinds::VEL) {
                    return Err(DeriveError::PowerNotLinear { i });
                }
                q.push(qi);
            }
            let zero = g.constant(0.0);
            let at_rest = g.substitute(p, &|s| matches!(s, Sym::Vel(_)).then_some(zero));
            if !g.is_zero(at_rest) {
                return Err(DeriveError::PowerAtRest);
            }
            q
        }
    };
    if let Some(dis) = decl.dissipation {
        if g.kinds(dis).has(Kinds::INPUT) {
            return Err(DeriveError::DissipationDependsOnInput);
        }
        for (i, qi) in q.iter_mut().enumerate() {
            let dd = d.partial(g, dis, vel(i));
            *qi = g.sub(*qi, dd);
        }
    }
    Ok(q)
}

/// Symbolic Jacobians of the equations of motion, for linearization.
#[derive(Debug, Clone)]
pub struct Jacobians {
    /// ∂fᵢ/∂q_k at `[i][k]`.
    pub forcing_q: Vec<Vec<Id>>,
    /// ∂fᵢ/∂q̇_k at `[i][k]`.
    pub forcing_v: Vec<Vec<Id>>,
    /// ∂fᵢ/∂u_k at `[i][k]`.
    pub forcing_u: Vec<Vec<Id>>,
    /// `∂M[i][j]/∂q_k` at `[k][i][j]` (symmetric in i, j: same ids).
    pub mass_q: Vec<Vec<Vec<Id>>>,
}

/// Differentiates f and M of `eq` with respect to the coordinates, the
/// velocities and the `inputs` inputs. Partial derivatives share the
/// differentiator's memo with the derivation, so subterms already
/// differentiated are reused.
pub fn jacobians(
    g: &mut Graph,
    d: &mut Differentiator,
    eq: &Equations,
    inputs: usize,
) -> Jacobians {
    let n = eq.forcing.len();
    // Past the node budget the derivation has failed (the caller reports
    // it): the remaining entries are left zero rather than derived, so the
    // error comes in the time the budget stands for, not N³ derivatives on.
    let zero = g.constant(0.0);
    let mut partial = |g: &mut Graph, e: Id, s: Sym| {
        if g.over_budget() {
            zero
        } else {
            d.partial(g, e, s)
        }
    };
    let mut partials = |of: &[Id], s: &dyn Fn(usize) -> Sym, count: usize| -> Vec<Vec<Id>> {
        of.iter()
            .map(|&e| (0..count).map(|k| partial(g, e, s(k))).collect())
            .collect()
    };
    let forcing_q = partials(&eq.forcing, &|k| Sym::Coord(k as u32), n);
    let forcing_v = partials(&eq.forcing, &|k| Sym::Vel(k as u32), n);
    let forcing_u = partials(&eq.forcing, &|k| Sym::Input(k as u32), inputs);
    let mass_q = (0..n)
        .map(|k| {
            let mut upper: Vec<Vec<Id>> = Vec::with_capacity(n);
            for i in 0..n {
                upper.push(
                    (i..n)
                        .map(|j| partial(g, eq.mass[i][j], Sym::Coord(k as u32)))
                        .collect(),
                );
            }
            (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| {
                            let (a, b) = if i <= j { (i, j) } else { (j, i) };
                            upper[a][b - a]
                        })
                        .collect()
                })
                .collect()
        })
        .collect();
    Jacobians {
        forcing_q,
        forcing_v,
        forcing_u,
        mass_q,
    }
}
