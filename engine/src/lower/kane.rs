//! The bias forces of a rigid body by Kane's method, recorded while its
//! `rigid_body(m, inertia, rot, p)` is lowered, so the forcing can be formed
//! body by body (see `crate::kane`) instead of by differentiating the body's
//! energy through ∂L/∂q − d/dt ∂L/∂q̇.
//!
//! For T_b = ½ m |ṗ|² + ½ ωᵀ I ω, with ω the body-axis angular velocity of
//! the rotation and m, I constant,
//!
//! ```text
//! d/dt ∂T_b/∂q̇ᵢ − ∂T_b/∂qᵢ = (∂ṗ/∂q̇ᵢ)·(m p̈) + (∂ω/∂q̇ᵢ)·(I ω̇ + ω × I ω)
//! ```
//!
//! (Kane and Levinson, "Dynamics: Theory and Applications", §6). With
//! p̈ = (∂ṗ/∂q̇) q̈ + a⁰ and ω̇ = (∂ω/∂q̇) q̈ + α⁰, the part with q̈ is M's;
//! what is left, hᵢ = (∂ṗ/∂q̇ᵢ)·(m a⁰) + (∂ω/∂q̇ᵢ)·(I α⁰ + ω × I ω), is
//! the body's share of −f. a⁰ and α⁰ are the time derivatives with the
//! velocities held fixed (q̈ = 0), the lowerer's own `dt` tangent; ṗ, a⁰ and
//! the partial velocities ∂ṗ/∂q̇ᵢ keep their rotated structure, so their dot
//! products are formed in the frames they were written in.

use super::Lowerer;
use super::matrix::Matrix;
use crate::expr::{Id, Kinds, Sym};

/// Most coordinates × bodies for which bodies are recorded: each body costs
/// a partial velocity per coordinate it can depend on.
const MAX_BODY_COORDINATES: usize = 4096;

/// One rigid body's energy and its bias forces.
#[derive(Debug, Clone)]
pub struct Body {
    /// ½ m |ṗ|² + ½ ωᵀ I ω, the node `rigid_body(..)` lowered to.
    pub kinetic: Id,
    /// hᵢ for the coordinates whose partial velocities are nonzero.
    pub bias: Vec<(usize, Id)>,
}

impl Lowerer<'_> {
    /// The bodies recorded so far (see [`Body`]), taken out.
    pub fn take_bodies(&mut self) -> Vec<Body> {
        std::mem::take(&mut self.bodies)
    }

    /// Stops recording bodies (a URDF robot's forcing is Newton–Euler's).
    pub fn without_bodies(mut self) -> Self {
        self.record_bodies = false;
        self
    }

    /// `x` differentiated along the motion with q̇ held fixed.
    fn along(&mut self, x: &[Id]) -> Vec<Id> {
        let t = self.time_derivative;
        x.iter().map(|&e| self.d.derive(self.g, e, t)).collect()
    }

    /// Records the body `kinetic` = ½ m |ṗ|² + ½ ωᵀ I ω with its bias
    /// forces, when m and I are constant (a mass that changes in time or
    /// with q adds ṁ ṗ terms Kane's form above does not have: such a body
    /// stays with the Lagrangian route).
    pub(super) fn record_body(
        &mut self,
        kinetic: Id,
        m: Id,
        inertia: &Matrix,
        w: &[Id],
        iw: &[Id],
        pd: &[Id],
    ) {
        let n = self.coordinates;
        if !self.record_bodies || n.saturating_mul(self.bodies.len() + 1) > MAX_BODY_COORDINATES {
            return;
        }
        let varying = Kinds::TIME | Kinds::COORD | Kinds::VEL | Kinds::INPUT | Kinds::VAR;
        if std::iter::once(&m)
            .chain(&inertia.entries)
            .any(|&x| self.g.kinds(x).has(varying))
            || pd.iter().chain(w).any(|&x| self.g.kinds(x).has(Kinds::VAR))
        {
            return;
        }
        let a0 = match self.dt_rotated(pd, |l, x| Ok(l.along(x))) {
            Some(a) => a.expect("`along` does not fail"),
            None => self.along(pd),
        };
        let alpha0 = self.along(w);
        // I α⁰ + ω × I ω.
        let ia = self.mat_vec_pub(inertia, &alpha0);
        let wiw = self.cross3(w, iw);
        let gyro: Vec<Id> = ia
            .iter()
            .zip(&wiw)
            .map(|(&a, &b)| self.g.add(a, b))
            .collect();
        let mut bias = Vec::new();
        for i in 0..n {
            let v = Sym::Vel(i as u32);
            let jp = match self.map_rotated(pd, |l, x| l.partials(x, v)) {
                Some(j) => j,
                None => self.partials(pd, v),
            };
            let jw = self.partials(w, v);
            let mut terms = Vec::new();
            if !jp.iter().all(|&x| self.g.is_zero(x)) {
                let d = match self.dot_rotated(&jp, &a0) {
                    Some(d) => d,
                    None => self.dot_ids(&jp, &a0),
                };
                terms.push((self.g.mul(m, d), 1.0));
            }
            if !jw.iter().all(|&x| self.g.is_zero(x)) {
                terms.push((self.dot_ids(&jw, &gyro), 1.0));
            }
            if !terms.is_empty() {
                let h = self.g.sum(&terms);
                if !self.g.is_zero(h) {
                    bias.push((i, h));
                }
            }
        }
        self.bodies.push(Body { kinetic, bias });
    }

    fn partials(&mut self, x: &[Id], s: Sym) -> Vec<Id> {
        x.iter().map(|&e| self.d.partial(self.g, e, s)).collect()
    }

    fn dot_ids(&mut self, a: &[Id], b: &[Id]) -> Id {
        let terms: Vec<(Id, f64)> = a
            .iter()
            .zip(b)
            .map(|(&x, &y)| (self.g.mul(x, y), 1.0))
            .collect();
        self.g.sum(&terms)
    }
}
