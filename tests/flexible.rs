//! The flexible brick-rod (`models/src/flexible.rs`, its energies integrated
//! by hand) against references built without those integrals:
//!
//! - at zero deflection, the rigid hand-written equations of `brick-rod.md`
//!   (exact);
//! - at random states, a numerical-quadrature evaluation of the energies
//!   (Gauss–Legendre over the rod, the mode shapes evaluated pointwise): T,
//!   V and Q directly, M by polarization of T, f by central differences of
//!   that Lagrangian;
//! - the clamped-free Euler–Bernoulli frequencies, which the modal block
//!   converges to as N grows (Rayleigh–Ritz: from above, monotonically);
//! - the rigid brick-rod as EI grows;
//! - the energy balance with the bending energy in V.
//!
//! Run with `--nocapture` for the tables.

use lagrangian::nalgebra::{DMatrix, SMatrix, SVector, Vector2, Vector3};
use lagrangian::runtime::input::{BangCoastBang, SwingFree};
use lagrangian::runtime::integrate::{Method, Solver};
use lagrangian::runtime::linearize::linearize;
use lagrangian::runtime::trajectory::RowBuilder;
use lagrangian::runtime::{Sample, System};
use lagrangian_models::brick_rod::{BrickRodParams, BrickRods, hand_written};
use lagrangian_models::flexible::{
    CLAMPED_FREE_BETA_L, FlexibleBrickRods1, FlexibleBrickRods2, FlexibleBrickRods3,
    FlexibleBrickRods4, FlexibleBrickRods5, FlexibleBrickRods6, FlexibleParams, Material,
    bending_energy, tip_deflections,
};

mod support;
use support::SplitMix64;

/// Numbers in scientific notation, three digits.
fn sci(xs: &[f64]) -> String {
    let cells: Vec<String> = xs.iter().map(|x| format!("{x:.2e}")).collect();
    cells.join(", ")
}

// ---------------------------------------------------------------------------
// The reference: the energies by Gauss–Legendre quadrature along the rods.

/// Gauss–Legendre nodes and weights on [0, 1] (Newton on Pₙ from the
/// Chebyshev guesses), exact for polynomials of degree 2n − 1.
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            // P_n(x) and P_n'(x) by the three-term recurrence.
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let k = k as f64;
                let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
                p0 = p1;
                p1 = p2;
            }
            let pn = if n == 0 { 1.0 } else { p1 };
            let pm = if n == 1 { 1.0 } else { p0 };
            dp = n as f64 * (x * pn - pm) / (x * x - 1.0);
            let dx = pn / dp;
            x -= dx;
            if dx.abs() < 1e-16 {
                break;
            }
        }
        let w = 2.0 / ((1.0 - x * x) * dp * dp);
        out.push((0.5 * (1.0 + x), 0.5 * w));
    }
    out
}

/// The flexible brick-rod's energies and power evaluated by quadrature,
/// from the kinematics alone (see `models/src/flexible.rs`):
/// r(s) = (x, 0) + s e(θ) + w(s) n(θ), w = Σ cₖ (s/l)^(k+2).
struct Quadrature {
    p: FlexibleParams,
    n: usize,
    rule: Vec<(f64, f64)>,
}

/// One rod's deflection at σ = s/l: w, ẇ, w', ẇ', w''.
struct Deflection {
    w: f64,
    w_dot: f64,
    slope_dot: f64,
    curvature: f64,
}

impl Quadrature {
    fn new(p: FlexibleParams, n: usize) -> Self {
        // Integrands of degree up to 2(N + 2) = 16 in σ: 12 points are exact.
        Quadrature {
            p,
            n,
            rule: gauss_legendre(12),
        }
    }

    fn deflection(&self, c: &[f64], c_dot: &[f64], sigma: f64) -> Deflection {
        let l = self.p.l;
        let mut d = Deflection {
            w: 0.0,
            w_dot: 0.0,
            slope_dot: 0.0,
            curvature: 0.0,
        };
        for (k, (&ck, &ck_dot)) in c.iter().zip(c_dot).enumerate().take(self.n) {
            let e = k as i32 + 2;
            let phi = sigma.powi(e);
            let dphi = f64::from(e) * sigma.powi(e - 1) / l;
            let ddphi = f64::from(e * (e - 1)) * sigma.powi(e - 2) / (l * l);
            d.w += ck * phi;
            d.w_dot += ck_dot * phi;
            d.slope_dot += ck_dot * dphi;
            d.curvature += ck * ddphi;
        }
        d
    }

    /// (x, θ, c, ẋ, θ̇, ċ) of rod `i` (0 or 1).
    fn rod<'a, const D: usize>(
        &self,
        q: &'a SVector<f64, D>,
        v: &'a SVector<f64, D>,
        i: usize,
    ) -> (f64, &'a [f64], f64, &'a [f64]) {
        let n = self.n;
        let range = 3 + i * n..3 + (i + 1) * n;
        (
            q[1 + i],
            &q.as_slice()[range.clone()],
            v[1 + i],
            &v.as_slice()[range],
        )
    }

    /// ṙ(σ l) of rod `i` and the rate of turn of its cross-section θ̇ + ẇ'.
    fn velocity<const D: usize>(
        &self,
        q: &SVector<f64, D>,
        v: &SVector<f64, D>,
        i: usize,
        sigma: f64,
    ) -> ([f64; 2], f64) {
        let (theta, c, theta_dot, c_dot) = self.rod(q, v, i);
        let d = self.deflection(c, c_dot, sigma);
        let s = sigma * self.p.l;
        let (sn, cs) = theta.sin_cos();
        let (e, n) = ([sn, -cs], [cs, sn]);
        let along = s * theta_dot + d.w_dot;
        let r_dot = [
            v[0] + along * n[0] - d.w * theta_dot * e[0],
            along * n[1] - d.w * theta_dot * e[1],
        ];
        (r_dot, theta_dot + d.slope_dot)
    }

    fn kinetic<const D: usize>(&self, q: &SVector<f64, D>, v: &SVector<f64, D>) -> f64 {
        let p = &self.p;
        let rho_a = p.density * std::f64::consts::PI * p.r * p.r;
        let rho_i = p.rotary_inertia * p.density * std::f64::consts::PI * p.r.powi(4) / 4.0;
        let mut t = 0.5 * p.mb * v[0] * v[0];
        for i in 0..2 {
            for &(sigma, weight) in &self.rule {
                let (r_dot, turn) = self.velocity(q, v, i, sigma);
                let density = 0.5 * rho_a * (r_dot[0] * r_dot[0] + r_dot[1] * r_dot[1])
                    + 0.5 * rho_i * turn * turn;
                t += weight * p.l * density;
            }
        }
        t
    }

    fn potential<const D: usize>(&self, q: &SVector<f64, D>) -> f64 {
        let p = &self.p;
        let rho_a = p.density * std::f64::consts::PI * p.r * p.r;
        let ei = p.bending_stiffness();
        let zero = SVector::<f64, D>::zeros();
        let mut v = 0.0;
        for i in 0..2 {
            let (theta, c, _, _) = self.rod(q, &zero, i);
            for &(sigma, weight) in &self.rule {
                let d = self.deflection(c, &zero.as_slice()[..self.n], sigma);
                let s = sigma * p.l;
                let y = -s * theta.cos() + d.w * theta.sin();
                v += weight * p.l * (rho_a * p.g * y + 0.5 * ei * d.curvature * d.curvature);
            }
        }
        v
    }

    /// P = Σ fᵢ n(θᵢ)·ṙᵢ(l/2).
    fn power<const D: usize>(
        &self,
        q: &SVector<f64, D>,
        v: &SVector<f64, D>,
        u: &Vector2<f64>,
    ) -> f64 {
        (0..2)
            .map(|i| {
                let (r_dot, _) = self.velocity(q, v, i, 0.5);
                let (sn, cs) = q[1 + i].sin_cos();
                u[i] * (cs * r_dot[0] + sn * r_dot[1])
            })
            .sum()
    }

    /// M by polarization of T: T(v) = ½ vᵀ M v exactly (no velocity-free
    /// terms), so M_ij = T(eᵢ + eⱼ) − T(eᵢ) − T(eⱼ).
    fn mass<const D: usize>(&self, q: &SVector<f64, D>) -> SMatrix<f64, D, D> {
        let e = |i: usize| SVector::<f64, D>::from_fn(|k, _| if k == i { 1.0 } else { 0.0 });
        SMatrix::from_fn(|i, j| {
            if i == j {
                2.0 * self.kinetic(q, &e(i))
            } else {
                self.kinetic(q, &(e(i) + e(j))) - self.kinetic(q, &e(i)) - self.kinetic(q, &e(j))
            }
        })
    }

    /// Q = ∂P/∂q̇ (P is linear in q̇).
    fn forces<const D: usize>(&self, q: &SVector<f64, D>, u: &Vector2<f64>) -> SVector<f64, D> {
        SVector::from_fn(|i, _| {
            let e = SVector::<f64, D>::from_fn(|k, _| if k == i { 1.0 } else { 0.0 });
            self.power(q, &e, u)
        })
    }

    /// f = Q + ∂T/∂q − ∂V/∂q − (∂(M q̇)/∂q) q̇, the derivatives by central
    /// differences of step `h` (exact for the quadratic dependence on the
    /// amplitudes, O(h²) in the angles); also returns the largest of the
    /// terms, the scale of the comparison.
    fn forcing<const D: usize>(
        &self,
        q: &SVector<f64, D>,
        v: &SVector<f64, D>,
        u: &Vector2<f64>,
        h: f64,
    ) -> (SVector<f64, D>, f64) {
        let e = |i: usize| SVector::<f64, D>::from_fn(|k, _| if k == i { h } else { 0.0 });
        let dt_dq = SVector::<f64, D>::from_fn(|i, _| {
            (self.kinetic(&(q + e(i)), v) - self.kinetic(&(q - e(i)), v)) / (2.0 * h)
        });
        let dv_dq = SVector::<f64, D>::from_fn(|i, _| {
            (self.potential(&(q + e(i))) - self.potential(&(q - e(i)))) / (2.0 * h)
        });
        let coriolis = (self.mass(&(q + v * h)) * v - self.mass(&(q - v * h)) * v) / (2.0 * h);
        let forces = self.forces(q, u);
        let scale = [forces.amax(), dt_dq.amax(), dv_dq.amax(), coriolis.amax()]
            .into_iter()
            .fold(0.0, f64::max);
        (forces + dt_dq - dv_dq - coriolis, scale)
    }
}

// ---------------------------------------------------------------------------
// Parameters and states.

fn aluminium() -> FlexibleParams {
    FlexibleParams::from_rigid(&BrickRodParams::default(), Material::Aluminium)
}

fn random_params(rng: &mut SplitMix64) -> FlexibleParams {
    let material = if rng.unit() < 0.5 {
        Material::Aluminium
    } else {
        Material::Steel
    };
    let l = rng.log_uniform(0.3, 3.0);
    let rigid = BrickRodParams {
        mb: rng.log_uniform(0.5, 20.0),
        w: 0.3,
        l,
        r: l * rng.log_uniform(0.005, 0.05),
        mr: 1.0,
        g: rng.uniform(0.0, 20.0),
    };
    let mut p = FlexibleParams::from_rigid(&rigid, material);
    // Softer and stiffer than the metals, so that no term is negligible.
    p.youngs_modulus *= rng.log_uniform(1e-4, 10.0);
    p.rotary_inertia = if rng.unit() < 0.8 { 1.0 } else { 0.0 };
    p
}

/// A state with deflections up to 3 % of the rod (the energies are exact at
/// any amplitude, so large ones exercise every term).
fn random_state<const D: usize>(
    rng: &mut SplitMix64,
    l: f64,
) -> (SVector<f64, D>, SVector<f64, D>, Vector2<f64>) {
    let pi = std::f64::consts::PI;
    let q = SVector::<f64, D>::from_fn(|i, _| match i {
        0 => rng.uniform(-2.0, 2.0),
        1 | 2 => rng.uniform(-pi, pi),
        _ => l * rng.uniform(-0.03, 0.03),
    });
    let v = SVector::<f64, D>::from_fn(|i, _| match i {
        0 => rng.uniform(-2.0, 2.0),
        1 | 2 => rng.uniform(-4.0, 4.0),
        _ => l * rng.uniform(-2.0, 2.0),
    });
    let u = Vector2::new(rng.uniform(-20.0, 20.0), rng.uniform(-20.0, 20.0));
    (q, v, u)
}

// ---------------------------------------------------------------------------
// At zero deflection: the rigid hand-written equations.

/// At a = b = 0, ȧ = ḃ = 0 the (x, θ1, θ2) block of M and of f is the rigid
/// model's with mr = ρπr²l and J = mr (4l² + 3r²)/12, with the rotary
/// inertia of the cross-section (ρ I l = mr r²/4) supplying the 3 r² of J.
fn rigid_block<S, const D: usize>(seed: u64) -> f64
where
    S: System<D, 2> + From<FlexibleParams>,
{
    let mut rng = SplitMix64(seed);
    let mut worst = 0.0_f64;
    for _ in 0..200 {
        let mut p = random_params(&mut rng);
        p.rotary_inertia = 1.0;
        let rigid = p.rigid(0.3);
        let system = S::from(p);
        let (q, v, u) = random_state::<D>(&mut rng, p.l);
        let (mut q0, mut v0) = (SVector::<f64, D>::zeros(), SVector::<f64, D>::zeros());
        q0.fixed_rows_mut::<3>(0).copy_from(&q.fixed_rows::<3>(0));
        v0.fixed_rows_mut::<3>(0).copy_from(&v.fixed_rows::<3>(0));
        let (m, f) = system.mass_matrix_and_forcing(0.0, &q0, &v0, &u);
        let q3 = Vector3::new(q[0], q[1], q[2]);
        let v3 = Vector3::new(v[0], v[1], v[2]);
        let m_ref = hand_written::mass_matrix(&rigid, &q3);
        let f_ref = hand_written::forcing(&rigid, &q3, &v3, &u);
        let m_err = (m.fixed_view::<3, 3>(0, 0) - m_ref).amax() / m_ref.amax();
        let f_err = (f.fixed_rows::<3>(0) - f_ref).amax() / f_ref.amax().max(m_ref.amax());
        worst = worst.max(m_err).max(f_err);
        // The energies too.
        let t_ref = 0.5 * v3.dot(&(m_ref * v3));
        let t_err = (system.kinetic_energy(0.0, &q0, &v0) - t_ref).abs() / t_ref;
        worst = worst.max(t_err);
    }
    worst
}

#[test]
fn at_zero_deflection_the_rigid_block_is_the_hand_written_model() {
    let worst = [
        rigid_block::<FlexibleBrickRods1, 5>(1),
        rigid_block::<FlexibleBrickRods2, 7>(2),
        rigid_block::<FlexibleBrickRods3, 9>(3),
        rigid_block::<FlexibleBrickRods4, 11>(4),
        rigid_block::<FlexibleBrickRods5, 13>(5),
        rigid_block::<FlexibleBrickRods6, 15>(6),
    ];
    println!(
        "rigid block at a = 0 against hand-written, worst relative error per N: {}",
        sci(&worst)
    );
    // The same products in another order: a few roundings.
    for w in worst {
        assert!(w < 1e-14, "{w:e}");
    }
}

// ---------------------------------------------------------------------------
// At random states: the quadrature.

fn against_quadrature<S, const D: usize>(seed: u64) -> [f64; 5]
where
    S: System<D, 2> + From<FlexibleParams>,
{
    let n = (D - 3) / 2;
    let mut rng = SplitMix64(seed);
    // Worst relative errors of T, V, Q, M, f.
    let mut worst = [0.0_f64; 5];
    for _ in 0..40 {
        let p = random_params(&mut rng);
        let system = S::from(p);
        let quad = Quadrature::new(p, n);
        let (q, v, u) = random_state::<D>(&mut rng, p.l);
        let t = system.kinetic_energy(0.0, &q, &v);
        let t_ref = quad.kinetic(&q, &v);
        worst[0] = worst[0].max((t - t_ref).abs() / t_ref);
        // V has gravity and bending of either size: relative to their sum of
        // magnitudes.
        let v_ref = quad.potential(&q);
        let v_scale = quad
            .potential(&SVector::<f64, D>::from_fn(
                |i, _| {
                    if i < 3 { 0.0 } else { q[i] }
                },
            ))
            .abs()
            + p.rod_mass() * p.g * p.l;
        worst[1] = worst[1].max((system.potential_energy(0.0, &q) - v_ref).abs() / v_scale);
        let forces = system.generalized_forces(0.0, &q, &v, &u);
        let q_ref = quad.forces(&q, &u);
        worst[2] = worst[2].max((forces - q_ref).amax() / q_ref.amax());
        let (m, f) = system.mass_matrix_and_forcing(0.0, &q, &v, &u);
        let m_ref = quad.mass(&q);
        worst[3] = worst[3].max((m - m_ref).amax() / m_ref.amax());
        let (f_ref, scale) = quad.forcing(&q, &v, &u, 1e-5);
        worst[4] = worst[4].max((f - f_ref).amax() / scale);
    }
    worst
}

#[test]
fn energies_and_equations_agree_with_quadrature() {
    let worst = [
        against_quadrature::<FlexibleBrickRods1, 5>(11),
        against_quadrature::<FlexibleBrickRods2, 7>(12),
        against_quadrature::<FlexibleBrickRods3, 9>(13),
        against_quadrature::<FlexibleBrickRods4, 11>(14),
        against_quadrature::<FlexibleBrickRods5, 13>(15),
        against_quadrature::<FlexibleBrickRods6, 15>(16),
    ];
    println!("worst relative error against Gauss-Legendre quadrature (T, V, Q, M, f):");
    for (n, w) in worst.iter().enumerate() {
        println!("  N = {}: {}", n + 1, sci(w));
        // T, V, Q, M: the same exact integrals by another route, rounding
        // only (the mass matrix's polarization loses a few digits to
        // cancellation). f: central differences, O(h²) = 1e-10 in the
        // angles and eps/h = 1e-11 of rounding.
        assert!(w[0] < 1e-12 && w[1] < 1e-12 && w[2] < 1e-12, "{}", sci(w));
        assert!(w[3] < 1e-10, "{}", sci(w));
        assert!(w[4] < 1e-7, "{}", sci(w));
    }
}

// ---------------------------------------------------------------------------
// Convergence of the clamped-free frequencies.

/// The frequencies of the modal block of rod 1 at rest (brick and rod angle
/// held, gravity off): the generalized eigenvalues of K_aa v = ω² M_aa v.
fn clamped_free<S, const D: usize>(p: FlexibleParams) -> Vec<f64>
where
    S: System<D, 2> + From<FlexibleParams>,
{
    let n = (D - 3) / 2;
    let zero = SVector::<f64, D>::zeros();
    let lin = linearize(&S::from(p), 0.0, &zero, &zero, &Vector2::zeros()).unwrap();
    let m = DMatrix::from_fn(n, n, |i, j| lin.mass[(3 + i, 3 + j)]);
    let k = DMatrix::from_fn(n, n, |i, j| lin.stiffness[(3 + i, 3 + j)]);
    let l = m.cholesky().expect("M_aa is positive definite").l();
    let li = l.try_inverse().unwrap();
    let c = &li * k * li.transpose();
    let c = (&c + c.transpose()) * 0.5;
    let mut w: Vec<f64> = c.symmetric_eigenvalues().iter().map(|x| x.sqrt()).collect();
    w.sort_by(f64::total_cmp);
    w
}

/// Rayleigh–Ritz frequencies of this basis computed in exact rational
/// arithmetic (`tests/data/flexible_ritz.py`), in units of √(EI/(ρA l⁴)):
/// `RITZ[N-1][k]`, the k-th frequency with N modes.
const RITZ: [&[f64]; 6] = include!("data/flexible_ritz.txt");

/// The bound on |ω − ω_Ritz| / ω_Ritz with N modes, `RITZ_BOUND[N-1]`:
/// about ten times the worst measured (see the test).
const RITZ_BOUND: [f64; 6] = [2e-15, 1e-13, 2e-12, 5e-12, 3e-11, 2e-10];

#[test]
fn clamped_free_frequencies_converge_to_euler_bernoulli() {
    let mut p = aluminium();
    p.g = 0.0;
    p.rotary_inertia = 0.0;
    let freqs = [
        clamped_free::<FlexibleBrickRods1, 5>(p),
        clamped_free::<FlexibleBrickRods2, 7>(p),
        clamped_free::<FlexibleBrickRods3, 9>(p),
        clamped_free::<FlexibleBrickRods4, 11>(p),
        clamped_free::<FlexibleBrickRods5, 13>(p),
        clamped_free::<FlexibleBrickRods6, 15>(p),
    ];
    let unit = p.euler_bernoulli_frequency(1.0);
    let exact: Vec<f64> = CLAMPED_FREE_BETA_L
        .iter()
        .map(|&b| p.euler_bernoulli_frequency(b))
        .collect();
    println!(
        "clamped-free frequencies, aluminium rod l = {} m, r = {} m, no rotary inertia: \
         Euler-Bernoulli {:.4} / {:.4} / {:.4} rad/s",
        p.l, p.r, exact[0], exact[1], exact[2]
    );
    println!("relative error (omega_N - omega_EB) / omega_EB:");
    println!("  N | mode 1     | mode 2     | mode 3");
    let mut previous = [f64::INFINITY; 3];
    for (n, w) in freqs.iter().enumerate() {
        let mut row = format!("  {} |", n + 1);
        for (k, previous) in previous.iter_mut().enumerate() {
            if k >= w.len() {
                row.push_str(" -          |");
                continue;
            }
            let err = (w[k] - exact[k]) / exact[k];
            row.push_str(&format!(" {err:.3e}  |"));
            // Upper bounds that decrease as modes are added (the bases are
            // nested), until the error reaches the rounding of the
            // eigenvalue solve (cond(M_aa) ≈ 1e8 at N = 6).
            assert!(err > 0.0, "N = {}, mode {}: {err:e}", n + 1, k + 1);
            assert!(err < *previous, "N = {}, mode {}: {err:e}", n + 1, k + 1);
            *previous = err;
            // And the exact-arithmetic Ritz values of the same basis, to the
            // rounding of the f64 eigen-solve, which grows with cond(M_aa).
            // Measured (2026-12-25), worst relative error per N: 2.0e-16,
            // 6.4e-15, 1.7e-13, 4.5e-13, 2.3e-12, 1.8e-11 (N = 6, mode 3);
            // bounded at about ten times each.
            let ritz = RITZ[n][k] * unit;
            assert!(
                (w[k] - ritz).abs() < RITZ_BOUND[n] * ritz,
                "N = {}, mode {}: {} against exact Ritz {ritz}",
                n + 1,
                k + 1,
                w[k]
            );
        }
        println!("{row}");
    }
    // The rotary inertia's shift, O((r/l)²).
    p.rotary_inertia = 1.0;
    let with = clamped_free::<FlexibleBrickRods6, 15>(p);
    println!(
        "with the rotary inertia (Rayleigh beam), N = 6: mode 1 shifted by {:.3e}, mode 2 by {:.3e} \
         (r/l = {}, (r/l)² = {:.2e})",
        with[0] / freqs[5][0] - 1.0,
        with[1] / freqs[5][1] - 1.0,
        p.r / p.l,
        (p.r / p.l).powi(2)
    );
    assert!(with[0] < freqs[5][0] && with[1] < freqs[5][1]);
}

// ---------------------------------------------------------------------------
// Runs.

const START: f64 = 0.5;

fn bang_coast_bang(thrust: f64) -> BangCoastBang<2> {
    BangCoastBang::new(thrust, 1.0, 2.0)
        .and_then(|p| p.starting_at(START))
        .unwrap()
}

fn solver(t_end: f64, rtol: f64) -> Solver {
    Solver::builder()
        .method(Method::dopri5(rtol, rtol * 1e-2))
        .t_span(0.0, t_end)
        .output_dt(0.01)
        .build()
        .unwrap()
}

/// t, θ1 and θ2 of a rigid run, at the output times.
fn rigid_angles(p: &BrickRodParams, input: &BangCoastBang<2>, solver: &Solver) -> Vec<[f64; 3]> {
    let (samples, _) = solver
        .solve_collect(
            &BrickRods::from(*p),
            input,
            Vector3::zeros(),
            Vector3::zeros(),
        )
        .unwrap();
    samples.iter().map(|s| [s.t, s.q[1], s.q[2]]).collect()
}

fn flexible_samples<S, const D: usize>(
    p: FlexibleParams,
    input: &BangCoastBang<2>,
    solver: &Solver,
) -> Vec<Sample<D>>
where
    S: System<D, 2> + From<FlexibleParams>,
{
    let zero = SVector::<f64, D>::zeros();
    solver
        .solve_collect(&S::from(p), input, zero, zero)
        .unwrap()
        .0
}

#[test]
fn rigid_limit_as_the_bending_stiffness_grows() {
    // A polymer-like rod (E = 69 MPa, aluminium's density) made stiffer by
    // 10, 100, 1000: up to aluminium.
    let mut base = aluminium();
    base.youngs_modulus = 69e6;
    let rigid = base.rigid(0.3);
    let input = bang_coast_bang(2.0);
    let solver = solver(20.0, 1e-11);
    let reference = rigid_angles(&rigid, &input, &solver);
    println!("rigid limit, N = 2, bang-coast-bang 2 N, 20 s: max |theta_flexible - theta_rigid|");
    let mut errors = Vec::new();
    for factor in [1.0, 10.0, 100.0, 1000.0] {
        let mut p = base;
        p.youngs_modulus *= factor;
        let samples = flexible_samples::<FlexibleBrickRods2, 7>(p, &input, &solver);
        assert_eq!(samples.len(), reference.len());
        let err = samples
            .iter()
            .zip(&reference)
            .map(|(s, r)| (s.q[1] - r[1]).abs().max((s.q[2] - r[2]).abs()))
            .fold(0.0, f64::max);
        println!(
            "  E = {:.2e} Pa (EI = {:.3e} N m^2): {err:.3e} rad",
            p.youngs_modulus,
            p.bending_stiffness()
        );
        errors.push(err);
    }
    let rates: Vec<f64> = errors.windows(2).map(|e| (e[1] / e[0]).log10()).collect();
    println!("  slope d log10(error) / d log10(EI): {rates:.3?}");
    // error ∝ 1/EI: slope −1 per decade.
    for r in rates {
        assert!((-1.15..-0.85).contains(&r), "slope {r}");
    }
}

#[test]
fn energy_balance_includes_the_bending_energy() {
    let p = aluminium();
    let input = bang_coast_bang(5.0);
    let rtol = 1e-10;
    let solver = solver(6.0, rtol);
    let system = FlexibleBrickRods3::from(p);
    let samples = flexible_samples::<FlexibleBrickRods3, 9>(p, &input, &solver);
    let mut rows = RowBuilder::new(&system, &input);
    let (mut balance, mut change, mut bending) = (0.0_f64, 0.0_f64, 0.0_f64);
    let mut e0 = None;
    for s in &samples {
        let row = rows.row(s);
        let e0 = *e0.get_or_insert(row.energy);
        balance = balance.max(row.energy_balance.abs());
        change = change.max((row.energy - e0).abs());
        bending = bending.max(bending_energy(&p, &s.q));
    }
    println!(
        "energy balance, N = 3, aluminium, bang-coast-bang 5 N, 6 s, DOPRI5 rtol {rtol:e}: \
         max |E - E0 - W| = {balance:.3e} J of max |E - E0| = {change:.3e} J; \
         max bending energy {bending:.3e} J"
    );
    assert!(bending > 0.0);
    // Without the bending energy the balance would be off by it: it must
    // close far below.
    assert!(balance < 1e-3 * bending, "{balance:e} against {bending:e}");
    // At the integrator's tolerance.
    assert!(
        balance < 100.0 * rtol * change,
        "{balance:e} against {change:e}"
    );
}

/// The residual swing (max |θ| after the maneuver) and the residual tip
/// vibration (half the peak-to-peak of w(l) after the maneuver).
fn residuals<const D: usize>(samples: &[Sample<D>], end: f64) -> (f64, f64, f64) {
    let (mut swing, mut lo, mut hi, mut peak) =
        (0.0_f64, f64::INFINITY, f64::NEG_INFINITY, 0.0_f64);
    for s in samples {
        let [w1, _] = tip_deflections(&s.q);
        peak = peak.max(w1.abs());
        if s.t >= end {
            swing = swing.max(s.q[1].abs().max(s.q[2].abs()));
            lo = lo.min(w1);
            hi = hi.max(w1);
        }
    }
    (swing, 0.5 * (hi - lo), peak)
}

#[test]
fn swing_free_on_the_flexible_rods() {
    let thrust = 5.0;
    println!(
        "swing-free planned on the rigid model (thrust {thrust} N, distance 2 m) and a \
         bang-coast-bang of the same distance (burn 0.7 periods), run on the flexible rods \
         (N = 3) for 20 s:"
    );
    println!(
        "  material  | rod mass  | profile         | residual swing rigid | flexible  | residual tip vibration | peak tip deflection"
    );
    for material in [Material::Aluminium, Material::Steel] {
        let p = FlexibleParams::from_rigid(&BrickRodParams::default(), material);
        let rigid = p.rigid(0.3);
        let profile = SwingFree::builder::<3>(thrust)
            .start(START)
            .distance(2.0)
            .build(&BrickRods::from(rigid))
            .unwrap();
        let swing_free = *profile.profile();
        // The same distance: burn (burn + coast) unchanged.
        let (b, c) = (swing_free.burn(), swing_free.coast());
        let burn = 0.7 * b;
        let bang = BangCoastBang::new(thrust, burn, b * (b + c) / burn - burn)
            .and_then(|p| p.starting_at(START))
            .unwrap();
        let solver = solver(20.0, 1e-11);
        let mut swings = Vec::new();
        for (name, input) in [("swing-free", swing_free), ("bang-coast-bang", bang)] {
            let reference = rigid_angles(&rigid, &input, &solver);
            let rigid_swing = reference
                .iter()
                .filter(|r| r[0] >= input.end())
                .map(|r| r[1].abs().max(r[2].abs()))
                .fold(0.0, f64::max);
            let samples = flexible_samples::<FlexibleBrickRods3, 9>(p, &input, &solver);
            let (swing, vibration, peak) = residuals(&samples, input.end());
            println!(
                "  {:9} | {:.3} kg | {name:15} | {rigid_swing:.3e} rad        | {swing:.3e} | {vibration:.3e} m            | {peak:.3e} m",
                material.name(),
                p.rod_mass()
            );
            assert!(vibration > 0.0 && vibration <= peak);
            swings.push(swing);
        }
        // The profile planned on the rigid rods stays swing-free on the
        // flexible ones: far less swing than the bang-coast-bang leaves.
        assert!(swings[0] < 0.05 * swings[1], "{}", sci(&swings));
    }
}
