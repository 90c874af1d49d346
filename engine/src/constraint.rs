//! Constraints on the motion, derived symbolically: holonomic ones
//! φ(t, q) = 0 and velocity ones A(t, q) q̇ + b(t, q) = 0 (nonholonomic
//! ones included), stacked holonomic first.
//!
//! At the velocity level every row reads J(t, q) q̇ + c(t, q) = 0, with
//! J = [Φ_q; A] and c = [φ_t; b]. Differentiated once more along the motion,
//! J q̈ = γ with
//!
//! ```text
//! γ = −D_{t,q}(J q̇ + c),   D_{t,q} = ∂/∂t + Σₖ q̇ₖ ∂/∂qₖ (q̇ held fixed),
//! ```
//!
//! one directional derivative of the velocity-level row along {t: 1,
//! qₖ: q̇ₖ}, exactly as f takes the time derivative of the momenta in
//! [`crate::lagrange`]. So γ holds the J̇ q̇ and the time terms, and the
//! constrained motion solves [[M, Jᵀ], [J, 0]] [q̈; λ] = [f; γ].

use crate::diff::Differentiator;
use crate::expr::{Graph, Id, Kinds, Sym};

/// The declared constraints, lowered.
#[derive(Debug, Clone, Default)]
pub struct ConstraintDecl {
    /// φᵢ(t, q), one per holonomic constraint.
    pub holonomic: Vec<Id>,
    /// gᵢ(t, q, q̇) = Aᵢ(t, q) q̇ + bᵢ(t, q), one per velocity constraint.
    pub velocity: Vec<Id>,
}

/// The derived constraint functions, rows stacked holonomic first.
#[derive(Debug, Clone)]
pub struct ConstraintEquations {
    /// How many of the rows are holonomic.
    pub holonomic: usize,
    /// φ for the holonomic rows; the constant 0 for the velocity rows,
    /// which have no position level.
    pub residual: Vec<Id>,
    /// J = [Φ_q; A], row by row (`[i][k]` is ∂/∂q̇ₖ of row i).
    pub jacobian: Vec<Vec<Id>>,
    /// c = [φ_t; b]: the velocity-level rows are J q̇ + c = 0.
    pub bias: Vec<Id>,
    /// γ with J q̈ = γ.
    pub gamma: Vec<Id>,
    /// The velocity-level rows J q̇ + c (for a velocity constraint, the
    /// declared ψ = A q̇ + b).
    pub velocity_level: Vec<Id>,
}

/// Why constraints have no derivation; `row` counts from 0 within its own
/// list (`constraints` or `velocity_constraints`).
#[derive(Debug, Clone, PartialEq)]
pub enum ConstraintError {
    /// A holonomic constraint depends on a velocity (or an input).
    HolonomicDependsOn {
        /// Row within `constraints`.
        row: usize,
        /// "a velocity" or "an input".
        what: &'static str,
    },
    /// ∂gᵢ/∂q̇ₖ still depends on the velocities.
    VelocityNotLinear {
        /// Row within `velocity_constraints`.
        row: usize,
        /// The coordinate whose velocity enters nonlinearly.
        coordinate: usize,
    },
    /// A velocity constraint depends on an input.
    VelocityDependsOnInput {
        /// Row within `velocity_constraints`.
        row: usize,
    },
    /// A row of J is structurally zero: the constraint does not depend on
    /// the coordinates (holonomic) or the velocities (velocity).
    Empty {
        /// Whether the row is in `constraints`.
        holonomic: bool,
        /// Row within its list.
        row: usize,
    },
    /// Two rows have the same J, symbolically: they are not independent.
    Duplicate {
        /// Whether the rows are in `constraints` (else in `velocity_constraints`).
        holonomic: bool,
        /// The earlier row within its list.
        first: usize,
        /// The later row within its list.
        row: usize,
    },
    /// `constraints = []` with no velocity constraints either.
    NoConstraints,
    /// More constraints than coordinates.
    TooMany {
        /// Rows declared.
        constraints: usize,
        /// Coordinates.
        coordinates: usize,
    },
}

/// Derives J, c and γ of the constraints of a system of `n` coordinates.
pub fn derive(
    g: &mut Graph,
    d: &mut Differentiator,
    n: usize,
    decl: &ConstraintDecl,
) -> Result<ConstraintEquations, ConstraintError> {
    let h = decl.holonomic.len();
    let total = h + decl.velocity.len();
    if total == 0 {
        return Err(ConstraintError::NoConstraints);
    }
    if total > n {
        return Err(ConstraintError::TooMany {
            constraints: total,
            coordinates: n,
        });
    }
    let vel = |k: usize| Sym::Vel(k as u32);
    let coord = |k: usize| Sym::Coord(k as u32);
    let zero = g.constant(0.0);
    let one = g.constant(1.0);
    let time = d.tangent(vec![(Sym::Time, one)]);
    let mut residual = Vec::with_capacity(total);
    let mut jacobian = Vec::with_capacity(total);
    let mut bias = Vec::with_capacity(total);
    for (row, &phi) in decl.holonomic.iter().enumerate() {
        for (bits, what) in [(Kinds::VEL, "a velocity"), (Kinds::INPUT, "an input")] {
            if g.kinds(phi).has(bits) {
                return Err(ConstraintError::HolonomicDependsOn { row, what });
            }
        }
        let jrow: Vec<Id> = (0..n).map(|k| d.partial(g, phi, coord(k))).collect();
        residual.push(phi);
        jacobian.push(jrow);
        bias.push(d.derive(g, phi, time));
    }
    for (row, &gv) in decl.velocity.iter().enumerate() {
        if g.kinds(gv).has(Kinds::INPUT) {
            return Err(ConstraintError::VelocityDependsOnInput { row });
        }
        let mut jrow = Vec::with_capacity(n);
        for k in 0..n {
            let a = d.partial(g, gv, vel(k));
            if g.kinds(a).has(Kinds::VEL) {
                return Err(ConstraintError::VelocityNotLinear { row, coordinate: k });
            }
            jrow.push(a);
        }
        let at_rest = g.substitute(gv, &|s| matches!(s, Sym::Vel(_)).then_some(zero));
        residual.push(zero);
        jacobian.push(jrow);
        bias.push(at_rest);
    }
    for (i, jrow) in jacobian.iter().enumerate() {
        let holonomic = i < h;
        let local = |i: usize| if i < h { i } else { i - h };
        if jrow.iter().all(|&x| g.is_zero(x)) {
            return Err(ConstraintError::Empty {
                holonomic,
                row: local(i),
            });
        }
        if let Some(first) = jacobian[..i].iter().position(|other| other == jrow) {
            // Rows of the two lists that coincide are reported at the later one.
            return Err(ConstraintError::Duplicate {
                holonomic,
                first: local(first),
                row: local(i),
            });
        }
    }
    // γ = −D_{t,q}(J q̇ + c).
    let mut seeds = vec![(Sym::Time, one)];
    for k in 0..n {
        let v = g.sym(vel(k));
        seeds.push((coord(k), v));
    }
    let along_motion = d.tangent(seeds);
    let mut gamma = Vec::with_capacity(total);
    let mut velocity_level = Vec::with_capacity(total);
    for (jrow, &c) in jacobian.iter().zip(&bias) {
        let mut terms: Vec<(Id, f64)> = vec![(c, 1.0)];
        for (k, &a) in jrow.iter().enumerate() {
            let v = g.sym(vel(k));
            terms.push((g.mul(a, v), 1.0));
        }
        let w = g.sum(&terms);
        velocity_level.push(w);
        let dw = d.derive(g, w, along_motion);
        gamma.push(g.neg(dw));
    }
    Ok(ConstraintEquations {
        holonomic: h,
        residual,
        jacobian,
        bias,
        gamma,
        velocity_level,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Cartesian pendulum x² + y² − l² = 0: J = [2x, 2y], c = 0,
    /// γ = −(2ẋ² + 2ẏ²), checked by evaluation at a point.
    #[test]
    fn cartesian_pendulum() {
        let mut g = Graph::new();
        let mut d = Differentiator::new();
        let (x, y) = (g.sym(Sym::Coord(0)), g.sym(Sym::Coord(1)));
        let l = g.sym(Sym::Param(0));
        let x2 = g.mul(x, x);
        let y2 = g.mul(y, y);
        let l2 = g.mul(l, l);
        let phi = g.sum(&[(x2, 1.0), (y2, 1.0), (l2, -1.0)]);
        let decl = ConstraintDecl {
            holonomic: vec![phi],
            velocity: vec![],
        };
        let eq = derive(&mut g, &mut d, 2, &decl).unwrap();
        let at = |s: Sym| match s {
            Sym::Coord(0) => 0.3,
            Sym::Coord(1) => -0.4,
            Sym::Vel(0) => 1.5,
            Sym::Vel(1) => 0.7,
            Sym::Param(0) => 0.5,
            _ => 0.0,
        };
        let ev = |g: &Graph, id| g.eval(id, &at);
        assert_eq!(ev(&g, eq.jacobian[0][0]), 0.6);
        assert_eq!(ev(&g, eq.jacobian[0][1]), -0.8);
        assert_eq!(ev(&g, eq.bias[0]), 0.0);
        let expected = -(2.0 * 1.5 * 1.5 + 2.0 * 0.7 * 0.7);
        // A few roundings apart at most.
        assert!((ev(&g, eq.gamma[0]) - expected).abs() < 1e-14);
    }

    #[test]
    fn velocity_constraints_must_be_linear() {
        let mut g = Graph::new();
        let mut d = Differentiator::new();
        let v = g.sym(Sym::Vel(0));
        let v2 = g.mul(v, v);
        let decl = ConstraintDecl {
            holonomic: vec![],
            velocity: vec![v2],
        };
        assert_eq!(
            derive(&mut g, &mut d, 2, &decl).unwrap_err(),
            ConstraintError::VelocityNotLinear {
                row: 0,
                coordinate: 0
            }
        );
    }
}
