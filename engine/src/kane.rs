//! The forcing of a declaration with rigid bodies, body by body (Kane's
//! method): f = Q + ∂L′/∂q − d/dt ∂L′/∂q̇ − Σ_b h_b, where L′ = T′ − V,
//! T′ = T − Σ_b T_b is what of T is not a `rigid_body(..)` (usually
//! nothing; a body is taken out of T only when that leaves fewer terms), and h_b are the bodies' bias forces recorded while lowering
//! (`lower/kane.rs`). Lagrange's equation is linear in T, so this is the
//! same f as the Lagrangian route's for any declaration; it is used when it
//! takes fewer operations, after checking at random states that the two
//! agree (a disagreement keeps the Lagrangian forcing, which is right by
//! construction). M is always the Lagrangian's.

use crate::diff::Differentiator;
use crate::emit::Program;
use crate::expr::{CheckStates, Graph, Id, Node, Sym};
use crate::lagrange::Equations;
use crate::lower::Body;

/// Relative agreement the two forcings must show at each random state
/// (both are sums of the same terms in another order: round-off is of the
/// order of 1e-15 of the largest term).
const AGREEMENT: f64 = 1e-9;

/// The forcing of `eq` formed body by body, if it takes fewer operations
/// than the Lagrangian one and agrees with it (then `true`); `eq` unchanged
/// otherwise.
pub fn replace_forcing(
    g: &mut Graph,
    d: &mut Differentiator,
    bodies: &[Body],
    params: usize,
    eq: Equations,
) -> (Equations, bool) {
    if bodies.is_empty() || g.over_budget() {
        return (eq, false);
    }
    let n = eq.forcing.len();
    // The bodies T is the sum of: each taken out of T only if that leaves
    // fewer terms (a body T does not hold, or holds scaled, would add its
    // own terms back to T′ and be differentiated twice over).
    let mut rest = eq.kinetic;
    let mut taken = Vec::new();
    for b in bodies {
        let r = g.sum(&[(rest, 1.0), (b.kinetic, -1.0)]);
        if term_count(g, r) < term_count(g, rest) {
            rest = r;
            taken.push(b);
        }
    }
    if taken.is_empty() {
        return (eq, false);
    }
    let lagrangian = g.sub(rest, eq.potential);
    let along = d.along_motion(g, n);
    let mut bias: Vec<Vec<(Id, f64)>> = vec![Vec::new(); n];
    for b in taken {
        for &(i, h) in &b.bias {
            bias[i].push((h, -1.0));
        }
    }
    let mut forcing = Vec::with_capacity(n);
    for (i, mut fi) in bias.into_iter().enumerate() {
        let p = d.partial(g, lagrangian, Sym::Vel(i as u32));
        let dl_dq = d.partial(g, lagrangian, Sym::Coord(i as u32));
        let dp_dt = d.derive(g, p, along);
        fi.extend([(eq.forces[i], 1.0), (dl_dq, 1.0), (dp_dt, -1.0)]);
        // Not distributed once as the Lagrangian forcing is (measured: M+f
        // 380 operations against 393 distributed, 3D double pendulum).
        forcing.push(g.sum(&fi));
        if g.over_budget() {
            return (eq, false);
        }
    }
    if Program::new(g, &forcing).op_count() >= Program::new(g, &eq.forcing).op_count()
        || !agree(g, &eq.forcing, &forcing, n, params)
    {
        return (eq, false);
    }
    (Equations { forcing, ..eq }, true)
}

/// Terms of a sum; 1 for any other non-constant node.
fn term_count(g: &Graph, x: Id) -> usize {
    match g.node(x) {
        Node::Add(_, terms) => terms.len(),
        Node::Const(_) => 0,
        _ => 1,
    }
}

/// Whether `a` and `b` agree at four pseudo-random states (the same ones
/// at every expansion), parameters in [0.5, 1.5], coordinates, velocities
/// and inputs in [−1.5, 1.5], t in [0, 1]. A non-finite value (a parameter
/// combination outside a square root's domain, say) is no agreement.
fn agree(g: &Graph, a: &[Id], b: &[Id], n: usize, params: usize) -> bool {
    let mut states = CheckStates::new(0x9e37_79b9_7f4a_7c15);
    let inputs = 64;
    for _ in 0..4 {
        let p: Vec<f64> = (0..params).map(|_| 0.5 + states.unit()).collect();
        let x: Vec<f64> = (0..2 * n + inputs)
            .map(|_| 3.0 * states.unit() - 1.5)
            .collect();
        let t = states.unit();
        let env = |s: Sym| match s {
            Sym::Time => t,
            Sym::Param(i) => p[i as usize],
            Sym::Coord(i) => x[i as usize],
            Sym::Vel(i) => x[n + i as usize],
            Sym::Input(i) => x.get(2 * n + i as usize).copied().unwrap_or(0.5),
            Sym::Var(_) => f64::NAN,
        };
        if g.first_disagreement(a, b, &env, AGREEMENT).is_some() {
            return false;
        }
    }
    true
}
