//! Rayleigh dissipation, `dissipation = D` with Qᵢ −= ∂D/∂q̇ᵢ, against
//! closed forms and a hand derivation.
//!
//! - A damped oscillator m ẍ + c ẋ + k x = 0 decays as e^(−σt) with
//!   σ = ζ ω_n = c / (2m): measured from successive peaks of a DOPRI5 run.
//! - For D quadratic in q̇, Euler's theorem gives Q_D·q̇ = −2D, so the energy
//!   lost equals ∫ 2D dt: checked against the runtime's work integral and
//!   against a trapezoid rule on the output grid.
//! - A damped brick-rod (viscous rail, viscous pivots, linear air drag on the
//!   rods' centres of mass) against its Q and f derived by hand.

use lagrangian::lagrangian;
use lagrangian::nalgebra::{SVector, Vector3};
use lagrangian::runtime::integrate::Solver;
use lagrangian_models::brick_rod::DampedBrickRods;

mod support;
use support::SplitMix64;

/// A mass on a spring with a viscous damper, D = ½ c ẋ².
#[lagrangian(
    coordinates(x),
    kinetic = 0.5 * m * dt(x).powi(2),
    potential = 0.5 * k * x.powi(2),
    dissipation = 0.5 * c * dt(x).powi(2),
)]
#[derive(Debug, Clone, Copy)]
struct DampedOscillator {
    m: f64,
    k: f64,
    c: f64,
}

const OSC: DampedOscillator = DampedOscillator {
    m: 2.0,
    k: 50.0,
    c: 0.8,
};

fn no_input<const N: usize>(_: f64, _: &SVector<f64, N>, _: &SVector<f64, N>) -> SVector<f64, 0> {
    SVector::zeros()
}

/// Output grid of the oscillator runs (s).
const DT_OUT: f64 = 1e-3;

/// Peaks of x (where ẋ goes from + to −), each refined by the quadratic
/// through the two samples around the sign change: (t*, x*).
fn peaks(samples: &[lagrangian::runtime::Sample<1>]) -> Vec<(f64, f64)> {
    samples
        .windows(2)
        .filter(|w| w[0].v[0] > 0.0 && w[1].v[0] <= 0.0)
        .map(|w| {
            let (v0, v1) = (w[0].v[0], w[1].v[0]);
            let h = w[1].t - w[0].t;
            let s = v0 / (v0 - v1) * h;
            let a = (v1 - v0) / h;
            (w[0].t + s, w[0].q[0] + v0 * s + 0.5 * a * s * s)
        })
        .collect()
}

#[test]
fn damped_oscillator_decays_at_zeta_omega_n() {
    let solver = Solver::builder()
        .dopri5(1e-11, 1e-13)
        .t_span(0.0, 20.0)
        .output_dt(DT_OUT)
        .build()
        .unwrap();
    let (samples, _) = solver
        .solve_collect(&OSC, &no_input::<1>, SVector::from([1.0]), SVector::zeros())
        .unwrap();
    let p = peaks(&samples);
    assert!(p.len() >= 10, "{} peaks", p.len());
    let sigma = OSC.c / (2.0 * OSC.m);
    let omega_d = (OSC.k / OSC.m - sigma * sigma).sqrt();
    let mut worst = 0.0_f64;
    for w in p.windows(2) {
        let rate = (w[0].1 / w[1].1).ln() / (w[1].0 - w[0].0);
        worst = worst.max((rate / sigma - 1.0).abs());
        // Peaks are one damped period apart.
        assert!(((w[1].0 - w[0].0) * omega_d / std::f64::consts::TAU - 1.0).abs() < 1e-6);
    }
    // The peak refinement is exact to O(h³ ω³) ≈ 1e-7 of the amplitude per
    // peak (h = 1e-3, ω = 5), divided by σ T_d ≈ 0.25 for the rate: 1e-5.
    assert!(worst < 1e-5, "decay rate relative error {worst:e}");
    eprintln!("oscillator: σ = {sigma}, worst relative error of the measured rate {worst:e}");
}

/// ∫ y dt by the trapezoid rule on the samples.
fn trapezoid(t: &[f64], y: &[f64]) -> f64 {
    t.windows(2)
        .zip(y.windows(2))
        .map(|(t, y)| 0.5 * (t[1] - t[0]) * (y[0] + y[1]))
        .sum()
}

#[test]
fn oscillator_loses_the_integral_of_two_d() {
    let solver = Solver::builder()
        .dopri5(1e-11, 1e-13)
        .t_span(0.0, 10.0)
        .output_dt(DT_OUT)
        .build()
        .unwrap();
    let (s, _) = solver
        .solve_collect(&OSC, &no_input::<1>, SVector::from([1.0]), SVector::zeros())
        .unwrap();
    let energy = |x: &lagrangian::runtime::Sample<1>| {
        OSC.kinetic_energy(x.t, &x.q, &x.v) + OSC.potential_energy(x.t, &x.q)
    };
    let lost = energy(&s[0]) - energy(s.last().unwrap());
    let work = s.last().unwrap().work;
    let t: Vec<f64> = s.iter().map(|x| x.t).collect();
    let two_d: Vec<f64> = s.iter().map(|x| OSC.c * x.v[0] * x.v[0]).collect();
    let integral = trapezoid(&t, &two_d);
    let e0 = energy(&s[0]);
    // Work: integrated with the state, so only the integrator tolerance.
    assert!(
        (lost + work).abs() < 1e-8 * e0,
        "ΔE + W = {:e}",
        lost + work
    );
    // Trapezoid: by Euler–Maclaurin its error is h²/12 (g'(T) − g'(0)) for
    // g = 2D = c ẋ², plus the dense-output error of the samples (~rtol).
    // g'(0) = 0 (ẋ = 0) and |g'(T)| ≤ 2c |ẋ| |ẍ| ≈ 4 after two e-folds, so
    // ≈ 3e-7 J = 1.3e-8 E0: `1e-7 E0` leaves a margin of 8.
    assert!(
        (lost - integral).abs() < 1e-7 * e0,
        "lost {lost}, ∫2D {integral}"
    );
    eprintln!(
        "oscillator: E0 = {e0}, lost {lost}, -W {}, trapezoid ∫2D {integral}",
        -work
    );
}

/// A hand-written value and the scale of its rounding error.
type Scaled = (f64, f64);

/// Q and f of the damped brick-rod by hand, each with the sum of the absolute
/// values of its terms as the scale of its rounding error.
///
/// With ṙⱼ = (ẋ + (l/2) cos θⱼ θ̇ⱼ, (l/2) sin θⱼ θ̇ⱼ, 0),
/// |ṙⱼ|² = ẋ² + l cos θⱼ ẋ θ̇ⱼ + (l²/4) θ̇ⱼ², so
///
/// ```text
/// ∂D/∂ẋ  = cx ẋ + cd (2ẋ + (l/2)(cos θ1 θ̇1 + cos θ2 θ̇2))
/// ∂D/∂θ̇ⱼ = cθ θ̇ⱼ + cd ((l/2) cos θⱼ ẋ + (l²/4) θ̇ⱼ)
/// ```
///
/// and Q = (f1 cos θ1 + f2 cos θ2, f1 l/2, f2 l/2) − ∂D/∂q̇; f is the
/// undamped f of `brick-rod.md` plus the dissipative part of Q.
fn hand(
    p: &DampedBrickRods,
    q: &Vector3<f64>,
    v: &Vector3<f64>,
    u: &SVector<f64, 2>,
) -> ([Scaled; 3], [Scaled; 3]) {
    let (c1, s1, c2, s2) = (q[1].cos(), q[1].sin(), q[2].cos(), q[2].sin());
    let (xd, t1, t2) = (v[0], v[1], v[2]);
    let (f1, f2) = (u[0], u[1]);
    let l = p.l;
    let sum = |t: &[f64]| {
        (
            t.iter().sum::<f64>(),
            t.iter().map(|x| x.abs()).sum::<f64>(),
        )
    };
    let qd = [
        vec![
            -p.cx * xd,
            -2.0 * p.cd * xd,
            -p.cd * l / 2.0 * c1 * t1,
            -p.cd * l / 2.0 * c2 * t2,
        ],
        vec![
            -p.ctheta * t1,
            -p.cd * l / 2.0 * c1 * xd,
            -p.cd * l * l / 4.0 * t1,
        ],
        vec![
            -p.ctheta * t2,
            -p.cd * l / 2.0 * c2 * xd,
            -p.cd * l * l / 4.0 * t2,
        ],
    ];
    let qt = [
        vec![f1 * c1, f2 * c2],
        vec![f1 * l / 2.0],
        vec![f2 * l / 2.0],
    ];
    let fu = [
        vec![l * p.mr / 2.0 * s1 * t1 * t1, l * p.mr / 2.0 * s2 * t2 * t2],
        vec![-l / 2.0 * p.mr * p.g * s1],
        vec![-l / 2.0 * p.mr * p.g * s2],
    ];
    let mut qs = [(0.0, 0.0); 3];
    let mut fs = [(0.0, 0.0); 3];
    for i in 0..3 {
        let mut q_terms = qd[i].clone();
        q_terms.extend(&qt[i]);
        qs[i] = sum(&q_terms);
        let mut f_terms = q_terms;
        f_terms.extend(&fu[i]);
        fs[i] = sum(&f_terms);
    }
    (qs, fs)
}

/// Engine against hand: a few roundings of the per-entry scale. The Lagrange
/// form also builds the undamped ∂L/∂q − (∂p/∂q) q̇ terms that cancel, so the
/// scale is widened by the kinetic terms |M| |q̇|² (see tests/support/textbook.rs).
const TOL: f64 = 1e-12;

#[test]
fn damped_brick_rod_matches_the_hand_derivation() {
    let mut rng = SplitMix64(7);
    for _ in 0..2000 {
        let p = DampedBrickRods {
            mb: rng.uniform(0.5, 5.0),
            w: rng.uniform(0.1, 1.0),
            l: rng.uniform(0.2, 2.0),
            r: rng.uniform(0.01, 0.1),
            mr: rng.uniform(0.1, 2.0),
            g: rng.uniform(1.0, 20.0),
            cx: rng.uniform(0.0, 3.0),
            ctheta: rng.uniform(0.0, 3.0),
            cd: rng.uniform(0.0, 3.0),
        };
        let q = Vector3::from_fn(|_, _| rng.uniform(-3.0, 3.0));
        let v = Vector3::from_fn(|_, _| rng.uniform(-3.0, 3.0));
        let u = SVector::<f64, 2>::from_fn(|_, _| rng.uniform(-5.0, 5.0));
        let t = rng.uniform(0.0, 10.0);
        let (qh, fh) = hand(&p, &q, &v, &u);
        let qe = p.generalized_forces(t, &q, &v, &u);
        let fe = p.forcing(t, &q, &v, &u);
        let widen = (p.mb + 2.0 * p.mr + p.mr * p.l * p.l) * v.norm_squared();
        for i in 0..3 {
            assert!(
                (qe[i] - qh[i].0).abs() <= TOL * qh[i].1,
                "Q[{i}]: engine {} hand {}",
                qe[i],
                qh[i].0
            );
            assert!(
                (fe[i] - fh[i].0).abs() <= TOL * (fh[i].1 + widen),
                "f[{i}]: engine {} hand {}",
                fe[i],
                fh[i].0
            );
        }
        // D is quadratic in q̇: the dissipative power is exactly −2D.
        let q0 = p.generalized_forces(t, &q, &v, &SVector::zeros());
        let two_d = two_dissipation(&p, &q, &v);
        assert!((q0.dot(&v) + two_d).abs() <= TOL * (q0.abs().dot(&v.abs()) + two_d));
    }
}

/// 2D of the damped brick-rod, by hand.
fn two_dissipation(p: &DampedBrickRods, q: &Vector3<f64>, v: &Vector3<f64>) -> f64 {
    let rdot = |th: f64, thd: f64| {
        Vector3::new(
            v[0] + p.l / 2.0 * th.cos() * thd,
            p.l / 2.0 * th.sin() * thd,
            0.0,
        )
    };
    p.cx * v[0] * v[0]
        + p.ctheta * (v[1] * v[1] + v[2] * v[2])
        + p.cd * (rdot(q[1], v[1]).norm_squared() + rdot(q[2], v[2]).norm_squared())
}

const BRICK: DampedBrickRods = DampedBrickRods {
    mb: 2.0,
    w: 0.3,
    l: 1.0,
    r: 0.025,
    mr: 0.5,
    g: 9.81,
    cx: 0.4,
    ctheta: 0.05,
    cd: 0.2,
};

#[test]
fn damped_brick_rod_loses_the_integral_of_two_d() {
    let solver = Solver::builder()
        .dopri5(1e-11, 1e-13)
        .t_span(0.0, 10.0)
        .output_dt(DT_OUT)
        .build()
        .unwrap();
    let zero = |_: f64, _: &Vector3<f64>, _: &Vector3<f64>| SVector::<f64, 2>::zeros();
    let (s, _) = solver
        .solve_collect(
            &BRICK,
            &zero,
            Vector3::new(0.0, 0.6, -0.3),
            Vector3::new(0.5, 0.0, 1.0),
        )
        .unwrap();
    let energy = |x: &lagrangian::runtime::Sample<3>| {
        BRICK.kinetic_energy(x.t, &x.q, &x.v) + BRICK.potential_energy(x.t, &x.q)
    };
    let last = s.last().unwrap();
    let lost = energy(&s[0]) - energy(last);
    let t: Vec<f64> = s.iter().map(|x| x.t).collect();
    let two_d: Vec<f64> = s
        .iter()
        .map(|x| two_dissipation(&BRICK, &x.q, &x.v))
        .collect();
    let integral = trapezoid(&t, &two_d);
    // Scale: the energy above the rest state, where E = −mr g l.
    let scale = energy(&s[0]) + BRICK.mr * BRICK.g * BRICK.l;
    assert!(lost > 0.1 * scale, "damping removes a fair share: {lost}");
    assert!(
        (lost + last.work).abs() < 1e-8 * scale,
        "ΔE + W = {:e}",
        lost + last.work
    );
    // Trapezoid (Euler–Maclaurin): h²/12 |g'(T) − g'(0)| with g = 2D and
    // |g'| ≲ 2 (cx + 2cd + cθ) |q̇| |q̈| ≈ 10 at the start: ≈ 1e-6 J.
    assert!(
        (lost - integral).abs() < 2e-6 * scale,
        "lost {lost}, ∫2D {integral}"
    );
    eprintln!(
        "brick-rod: E0 − E_rest = {scale}, lost {lost}, −W {}, trapezoid ∫2D {integral}, |lost − ∫2D| = {:e}",
        -last.work,
        (lost - integral).abs()
    );
}
