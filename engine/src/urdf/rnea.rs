//! The forcing of a URDF robot by the recursive Newton–Euler algorithm,
//! written into the DAG: f = τ − b(q, q̇) − d∘q̇, with b the joint torques
//! that hold the robot at q̈ = 0 (Coriolis, centrifugal and gravity). The
//! Lagrangian derivation of the same declaration gives the same f (checked
//! at random states in [`replace_forcing`]); this one costs operations in
//! proportion to the number of bodies, where the Lagrangian's Coriolis terms
//! grow with every rotation of the chain, so it is the one emitted.
//!
//! Per body, in its own axes (E = Bᵀ, B its rotation in its parent's axes,
//! o its joint's origin there, s its joint axis, q̇ its joint rate):
//!
//! ```text
//! ω  = E ω_p + s q̇                                  (revolute)
//! ω̇  = E ω̇_p + (E ω_p) × s q̇
//! a  = E (a_p + ω̇_p × o + ω_p × (ω_p × o))            (+ 2 ω × s q̇ prismatic)
//! F  = m (a + ω̇ × c + ω × (ω × c)),  N = I ω̇ + ω × I ω
//! f  = F + Σ_children B_c f_c,  n = N + c × F + Σ_children (B_c n_c + o_c × B_c f_c)
//! τ  = s · n (revolute), s · f (prismatic)
//! ```
//!
//! with gravity as the base's acceleration a₀ = (0, 0, g) (Luh, Walker and
//! Paul 1980; Featherstone's "Rigid Body Dynamics Algorithms", §5.3). A
//! mimic joint's torque is carried to its joint times the multiplier
//! (virtual work).

use super::Tree;
use super::geometry::{M3, V3, mul_v};
use super::read::Kind;
use crate::expr::{CheckStates, Func, Graph, Id, Sym};
use crate::lagrange::Equations;

type Vs = [Id; 3];

struct Alg<'g> {
    g: &'g mut Graph,
}

impl Alg<'_> {
    fn c(&mut self, x: f64) -> Id {
        self.g.constant(x)
    }
    fn cv(&mut self, v: &V3) -> Vs {
        [0, 1, 2].map(|i| self.g.constant(v[i]))
    }
    fn zero(&mut self) -> Vs {
        let z = self.c(0.0);
        [z; 3]
    }
    fn add(&mut self, a: &Vs, b: &Vs) -> Vs {
        [0, 1, 2].map(|i| self.g.add(a[i], b[i]))
    }
    fn scale(&mut self, a: &Vs, k: Id) -> Vs {
        [0, 1, 2].map(|i| self.g.mul(a[i], k))
    }
    fn cross(&mut self, a: &Vs, b: &Vs) -> Vs {
        [0, 1, 2].map(|i| {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            let x = self.g.mul(a[j], b[k]);
            let y = self.g.mul(a[k], b[j]);
            self.g.sub(x, y)
        })
    }
    fn dot(&mut self, a: &Vs, b: &Vs) -> Id {
        let terms: Vec<(Id, f64)> = (0..3).map(|i| (self.g.mul(a[i], b[i]), 1.0)).collect();
        self.g.sum(&terms)
    }
    /// m v for a symbolic 3×3 m.
    fn mat_vec(&mut self, m: &[Vs; 3], v: &Vs) -> Vs {
        [0, 1, 2].map(|i| {
            let terms: Vec<(Id, f64)> = (0..3).map(|k| (self.g.mul(m[i][k], v[k]), 1.0)).collect();
            self.g.sum(&terms)
        })
    }
    fn transpose(m: &[Vs; 3]) -> [Vs; 3] {
        [0, 1, 2].map(|i| [0, 1, 2].map(|j| m[j][i]))
    }
    fn const_mat(&mut self, m: &M3) -> [Vs; 3] {
        [0, 1, 2].map(|i| [0, 1, 2].map(|j| self.g.constant(m[i][j])))
    }
    fn mat_mul(&mut self, a: &[Vs; 3], b: &[Vs; 3]) -> [Vs; 3] {
        [0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| {
                let terms: Vec<(Id, f64)> = (0..3)
                    .map(|k| (self.g.mul(a[i][k], b[k][j]), 1.0))
                    .collect();
                self.g.sum(&terms)
            })
        })
    }
    /// Rotation about the unit axis `a` by the angle `x` (Rodrigues).
    fn rotation(&mut self, a: &V3, x: Id) -> [Vs; 3] {
        let (c, s) = (self.g.func(Func::Cos, x), self.g.func(Func::Sin, x));
        let one = self.c(1.0);
        let omc = self.g.sub(one, c);
        [0, 1, 2].map(|i| {
            [0, 1, 2].map(|j| {
                // (1 − c) a aᵀ + s [a]ₓ + c I
                let mut terms = Vec::new();
                if a[i] * a[j] != 0.0 {
                    terms.push((omc, a[i] * a[j]));
                }
                let skew = match (i, j) {
                    (0, 1) => -a[2],
                    (0, 2) => a[1],
                    (1, 0) => a[2],
                    (1, 2) => -a[0],
                    (2, 0) => -a[1],
                    (2, 1) => a[0],
                    _ => 0.0,
                };
                if skew != 0.0 {
                    terms.push((s, skew));
                }
                if i == j {
                    terms.push((c, 1.0));
                }
                self.g.sum(&terms)
            })
        })
    }
}

/// The joint torques b(q, q̇) at q̈ = 0 of `tree`, for gravity `g` along −z.
pub fn bias(graph: &mut Graph, tree: &Tree, n: usize, g: Id) -> Vec<Id> {
    let mut alg = Alg { g: graph };
    let nb = tree.bodies.len();
    let mut rot: Vec<[Vs; 3]> = Vec::with_capacity(nb); // B: body to parent
    let mut omega: Vec<Vs> = Vec::with_capacity(nb);
    let mut omega_dot: Vec<Vs> = Vec::with_capacity(nb);
    let mut accel: Vec<Vs> = Vec::with_capacity(nb);
    let mut offsets: Vec<Vs> = Vec::with_capacity(nb);
    let mut axes: Vec<Vs> = Vec::with_capacity(nb);
    let mut force: Vec<Vs> = Vec::with_capacity(nb);
    let mut moment: Vec<Vs> = Vec::with_capacity(nb);
    let zero = alg.zero();
    let a0 = {
        let z = alg.c(0.0);
        [z, z, g]
    };
    for b in &tree.bodies {
        let q = alg.g.sym(Sym::Coord(b.coord as u32));
        let v = alg.g.sym(Sym::Vel(b.coord as u32));
        let (x, rate) = if b.multiplier == 1.0 && b.offset == 0.0 {
            (q, v)
        } else {
            let kq = alg.g.scale(q, b.multiplier);
            let off = alg.c(b.offset);
            (alg.g.add(kq, off), alg.g.scale(v, b.multiplier))
        };
        let c = alg.const_mat(&b.origin.r);
        let (r, o) = match b.kind {
            Kind::Revolute => {
                let j = alg.rotation(&b.axis, x);
                (alg.mat_mul(&c, &j), alg.cv(&b.origin.p))
            }
            Kind::Prismatic => {
                let o = alg.cv(&b.origin.p);
                let ca = alg.cv(&mul_v(&b.origin.r, &b.axis));
                let slide = alg.scale(&ca, x);
                (c, alg.add(&o, &slide))
            }
            Kind::Fixed => (c, alg.cv(&b.origin.p)),
        };
        let e = Alg::transpose(&r);
        let (wp, wdp, ap) = match b.parent {
            Some(p) => (omega[p], omega_dot[p], accel[p]),
            None => (zero, zero, a0),
        };
        let s = alg.cv(&b.axis);
        let sq = alg.scale(&s, rate);
        let ew = alg.mat_vec(&e, &wp);
        let ewd = alg.mat_vec(&e, &wdp);
        let t1 = alg.cross(&wdp, &o);
        let wo = alg.cross(&wp, &o);
        let t2 = alg.cross(&wp, &wo);
        let apo = alg.add(&ap, &t1);
        let apo = alg.add(&apo, &t2);
        let mut a = alg.mat_vec(&e, &apo);
        let (w, wd) = match b.kind {
            Kind::Revolute => {
                let w = alg.add(&ew, &sq);
                let cor = alg.cross(&ew, &sq);
                (w, alg.add(&ewd, &cor))
            }
            _ => {
                if b.kind == Kind::Prismatic {
                    let two = alg.c(2.0);
                    let ws = alg.cross(&ew, &sq);
                    let ws2 = alg.scale(&ws, two);
                    a = alg.add(&a, &ws2);
                }
                (ew, ewd)
            }
        };
        // The body's own force and moment about its origin.
        let i = &b.inertial;
        let com = alg.cv(&i.com);
        let inertia = alg.const_mat(&i.inertia);
        let m = alg.c(i.mass);
        let wdc = alg.cross(&wd, &com);
        let wc = alg.cross(&w, &com);
        let wwc = alg.cross(&w, &wc);
        let ac = alg.add(&a, &wdc);
        let ac = alg.add(&ac, &wwc);
        let f = alg.scale(&ac, m);
        let iwd = alg.mat_vec(&inertia, &wd);
        let iw = alg.mat_vec(&inertia, &w);
        let wiw = alg.cross(&w, &iw);
        let nn = alg.add(&iwd, &wiw);
        let cf = alg.cross(&com, &f);
        let nn = alg.add(&nn, &cf);
        rot.push(r);
        omega.push(w);
        omega_dot.push(wd);
        accel.push(a);
        offsets.push(o);
        axes.push(s);
        force.push(f);
        moment.push(nn);
    }
    // Backward: children after parents, so walk down the indices.
    let mut tau: Vec<Vec<(Id, f64)>> = vec![Vec::new(); n];
    for k in (0..nb).rev() {
        let b = &tree.bodies[k];
        let t = match b.kind {
            Kind::Prismatic => alg.dot(&axes[k], &force[k]),
            _ => alg.dot(&axes[k], &moment[k]),
        };
        if b.kind != Kind::Fixed {
            tau[b.coord].push((t, b.multiplier));
        }
        if let Some(p) = b.parent {
            let bf = alg.mat_vec(&rot[k], &force[k]);
            let bn = alg.mat_vec(&rot[k], &moment[k]);
            let obf = alg.cross(&offsets[k], &bf);
            force[p] = alg.add(&force[p], &bf);
            let mp = alg.add(&moment[p], &bn);
            moment[p] = alg.add(&mp, &obf);
        }
    }
    tau.iter().map(|terms| alg.g.sum(terms)).collect()
}

thread_local! {
    static FORCING_OFFSET: std::cell::Cell<f64> = const { std::cell::Cell::new(0.0) };
}

/// Test hook, not part of the API: adds `offset` to joint 0's Newton–Euler
/// forcing in later expansions on this thread (0 restores it), so that a
/// test can feed [`replace_forcing`]'s check a wrong forcing.
#[doc(hidden)]
pub fn offset_forcing_for_tests(offset: f64) {
    FORCING_OFFSET.with(|c| c.set(offset));
}

/// Replaces the Lagrangian forcing of a URDF robot by τ − b − d∘q̇ from
/// [`bias`], after checking at random states that the two agree to 1e-9
/// relative (they are the same dynamics; a disagreement is an internal
/// error, reported, never emitted).
pub fn replace_forcing(
    graph: &mut Graph,
    tree: &Tree,
    g_param: u32,
    eq: Equations,
) -> Result<Equations, String> {
    let n = eq.forcing.len();
    let g = graph.sym(Sym::Param(g_param));
    let b = bias(graph, tree, n, g);
    let forcing: Vec<Id> = (0..n)
        .map(|i| {
            let u = graph.sym(Sym::Input(i as u32));
            let v = graph.sym(Sym::Vel(i as u32));
            let mut terms = vec![(u, 1.0), (b[i], -1.0)];
            if tree.damping[i] != 0.0 {
                terms.push((v, -tree.damping[i]));
            }
            let offset = FORCING_OFFSET.with(std::cell::Cell::get);
            if i == 0 && offset != 0.0 {
                terms.push((graph.constant(offset), 1.0));
            }
            graph.sum(&terms)
        })
        .collect();
    // A fixed sequence of states: reproducible expansions.
    let mut states = CheckStates::new(0x2545_f491_4f6c_dd1d);
    for _ in 0..4 {
        let values: Vec<f64> = (0..3 * n)
            .map(|_| 3.0 * (2.0 * states.unit() - 1.0))
            .collect();
        let g_value = 9.0 + (2.0 * states.unit() - 1.0);
        let env = |s: Sym| match s {
            Sym::Coord(i) => values[i as usize],
            Sym::Vel(i) => values[n + i as usize],
            Sym::Input(i) => values[2 * n + i as usize],
            Sym::Param(p) if p == g_param => g_value,
            _ => 0.0,
        };
        if let Some((i, l, r)) = graph.first_disagreement(&eq.forcing, &forcing, &env, 1e-9) {
            return Err(format!(
                "internal error: the Newton–Euler forcing of joint {i} ({r}) differs from \
                 the Lagrangian one ({l})"
            ));
        }
    }
    Ok(Equations { forcing, ..eq })
}
