//! `scalar = f32` against the f64 code: the brick-rod, the 3D quadrotor with
//! its tethered load and the UR5 (from its URDF file), each declared twice by
//! one macro_rules (the declarations of `lagrangian-models`), with
//! `scalar = f32` and without.
//!
//! Accuracy: at random states, the relative error of M, f and q̈ in f32
//! against f64 evaluated at the same inputs (the f32 parameters, states and
//! inputs, which f64 holds exactly), so the difference is the f32 arithmetic
//! alone. ‖·‖ is the 2-norm (Frobenius for M). q̈ = M⁻¹ f is also compared
//! with its first-order bound κ₂(M) ε (ε = f32::EPSILON = 1.19e-7), κ₂(M)
//! from M's eigenvalues in f64.
//!
//! Time: the median over rounds of the time per evaluation of
//! `mass_matrix_and_forcing` and of `accelerations` over the same states.
//!
//! `cargo run --release --manifest-path benches/single_precision/Cargo.toml`

use std::hint::black_box;
use std::time::Instant;

use lagrangian::lagrangian;
use lagrangian::nalgebra::{DMatrix, SMatrix, SVector};

/// The brick-rod of `lagrangian_models::brick_rod::BrickRods` (without
/// its `jacobians`), in the scalar `$t`.
macro_rules! brick_rod {
    ($name:ident, $t:ident) => {
        #[lagrangian(
                    coordinates(x, theta1, theta2),
                    inputs(f1, f2),
                    let rod1 = [x + l / 2.0 * theta1.sin(), -l / 2.0 * theta1.cos(), w / 4.0 * l],
                    let rod2 = [x + l / 2.0 * theta2.sin(), -l / 2.0 * theta2.cos(), -w / 4.0 * l],
                    let j = mr * (3.0 * r * r + l * l) / 12.0,
                    kinetic = 0.5 * mb * dt(x).powi(2)
                        + 0.5 * mr * (dt(rod1).norm_squared() + dt(rod2).norm_squared())
                        + 0.5 * j * (dt(theta1).powi(2) + dt(theta2).powi(2)),
                    potential = -mr * g * l / 2.0 * (theta1.cos() + theta2.cos()),
                    power = f1 * [theta1.cos(), theta1.sin(), 0.0].dot(dt(rod1))
                        + f2 * [theta2.cos(), theta2.sin(), 0.0].dot(dt(rod2)),
                    scalar = $t,
                )]
        // `w` only offsets the rods along z, which no derived term reads.
        #[allow(dead_code)]
        struct $name {
            mb: $t,
            w: $t,
            l: $t,
            r: $t,
            mr: $t,
            g: $t,
        }
    };
}
brick_rod!(BrickRods, f64);
brick_rod!(BrickRods32, f32);

/// The quadrotor of `lagrangian_models::quadrotor::Quadrotor`, in `$t`.
macro_rules! quadrotor {
    ($name:ident, $t:ident) => {
        #[lagrangian(
                    coordinates(x, y, z, psi, theta, phi, alpha, beta),
                    inputs(f1, f2, f3, f4),
                    let rot = rot_z(psi) * rot_y(theta) * rot_x(phi),
                    let p = [x, y, z],
                    let load = p + tether * (rot_y(alpha) * rot_x(beta) * [0.0, 0.0, -1.0]),
                    let up = rot * [0.0, 0.0, 1.0],
                    let w = body_angular_velocity(rot),
                    kinetic = rigid_body(m, diag(ixx, iyy, izz), rot, p)
                        + 0.5 * m_load * dt(load).norm_squared(),
                    potential = g * (m * z + m_load * load[2]),
                    power = f1 * up.dot(dt(p + rot * [arm, 0.0, 0.0]))
                        + f2 * up.dot(dt(p + rot * [0.0, arm, 0.0]))
                        + f3 * up.dot(dt(p + rot * [-arm, 0.0, 0.0]))
                        + f4 * up.dot(dt(p + rot * [0.0, -arm, 0.0]))
                        + drag * (f1 - f2 + f3 - f4) * w[2],
                    scalar = $t,
                )]
        struct $name {
            m: $t,
            ixx: $t,
            iyy: $t,
            izz: $t,
            arm: $t,
            drag: $t,
            m_load: $t,
            tether: $t,
            g: $t,
        }
    };
}
quadrotor!(Quadrotor, f64);
quadrotor!(Quadrotor32, f32);

/// The UR5 of `lagrangian_models::robots::Ur5`, from the same file.
#[lagrangian(urdf = "../../models/robots/ur5_robot.urdf")]
struct Ur5 {
    g: f64,
}

/// The UR5 in f32.
#[lagrangian(urdf = "../../models/robots/ur5_robot.urdf", scalar = f32)]
struct Ur532 {
    g: f32,
}

/// SplitMix64: deterministic uniform numbers.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, lo: f64, hi: f64) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        let unit = (z >> 11) as f64 / (1u64 << 53) as f64;
        (lo + (hi - lo) * unit) as f32
    }
}

/// One state: q, q̇, u in f32 (and so exactly in f64).
struct State<const N: usize, const K: usize> {
    q: SVector<f32, N>,
    v: SVector<f32, N>,
    u: SVector<f32, K>,
}

fn wide<const N: usize>(x: &SVector<f32, N>) -> SVector<f64, N> {
    x.map(f64::from)
}

fn wide_m<const N: usize>(x: &SMatrix<f32, N, N>) -> SMatrix<f64, N, N> {
    x.map(f64::from)
}

/// The median of `xs` (sorted in place).
fn median(xs: &mut [f64]) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

/// The two precisions of one system, as closures over a state.
#[allow(clippy::type_complexity)]
struct Pair<'a, const N: usize, const K: usize> {
    name: &'a str,
    states: Vec<State<N, K>>,
    f64_mf: &'a dyn Fn(&State<N, K>) -> (SMatrix<f64, N, N>, SVector<f64, N>),
    f64_acc: &'a dyn Fn(&State<N, K>) -> SVector<f64, N>,
    f32_mf: &'a dyn Fn(&State<N, K>) -> (SMatrix<f32, N, N>, SVector<f32, N>),
    f32_acc: &'a dyn Fn(&State<N, K>) -> SVector<f32, N>,
}

const ROUNDS: usize = 31;

fn time<T>(states: usize, f: impl Fn() -> T) -> f64 {
    let mut per_eval: Vec<f64> = (0..ROUNDS)
        .map(|_| {
            let start = Instant::now();
            black_box(f());
            start.elapsed().as_secs_f64() * 1e9 / states as f64
        })
        .collect();
    median(&mut per_eval)
}

fn report<const N: usize, const K: usize>(p: &Pair<'_, N, K>) {
    let (mut em, mut ef, mut ea, mut ratio) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut worst_kappa: f64 = 0.0;
    for s in &p.states {
        let (m64, f64v) = (p.f64_mf)(s);
        let (m32, f32v) = (p.f32_mf)(s);
        let a64 = (p.f64_acc)(s);
        let a32 = (p.f32_acc)(s);
        em.push((wide_m(&m32) - m64).norm() / m64.norm());
        ef.push((wide(&f32v) - f64v).norm() / f64v.norm());
        let rel_a = (wide(&a32) - a64).norm() / a64.norm();
        ea.push(rel_a);
        let eig = DMatrix::from_column_slice(N, N, m64.as_slice()).symmetric_eigenvalues();
        let kappa = eig.max() / eig.min();
        worst_kappa = worst_kappa.max(kappa);
        ratio.push(rel_a / (kappa * f64::from(f32::EPSILON)));
    }
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    println!(
        "{:<10} {} states: relative error  M max {:.2e} median {:.2e} | f max {:.2e} median {:.2e} | \
         q̈ max {:.2e} median {:.2e}; κ₂(M) up to {:.1}, max of err(q̈) / (κ₂ ε) {:.3}",
        p.name,
        p.states.len(),
        max(&em),
        median(&mut em.clone()),
        max(&ef),
        median(&mut ef.clone()),
        max(&ea),
        median(&mut ea.clone()),
        worst_kappa,
        max(&ratio),
    );
    let n = p.states.len();
    let mf64 = time(n, || {
        p.states
            .iter()
            .map(|s| (p.f64_mf)(black_box(s)).1[0])
            .sum::<f64>()
    });
    let mf32 = time(n, || {
        p.states
            .iter()
            .map(|s| (p.f32_mf)(black_box(s)).1[0])
            .sum::<f32>()
    });
    let a64 = time(n, || {
        p.states
            .iter()
            .map(|s| (p.f64_acc)(black_box(s))[0])
            .sum::<f64>()
    });
    let a32 = time(n, || {
        p.states
            .iter()
            .map(|s| (p.f32_acc)(black_box(s))[0])
            .sum::<f32>()
    });
    println!(
        "{:<10} ns per evaluation (median of {ROUNDS} rounds): mass_matrix_and_forcing f64 {mf64:.1} \
         f32 {mf32:.1} ({:.2}×) | accelerations f64 {a64:.1} f32 {a32:.1} ({:.2}×)",
        p.name,
        mf32 / mf64,
        a32 / a64,
    );
}

const STATES: usize = 2000;

fn main() {
    let mut rng = Rng(0x05EE_DF32);
    println!("f32 code against the f64 code at the same inputs ({STATES} random states each)");

    // Brick-rod: the default parameters (`BrickRodParams::default()`),
    // rounded to f32 for both.
    let b32 = BrickRods32 {
        mb: 2.0,
        w: 0.3,
        l: 1.0,
        r: 0.025,
        mr: 0.5,
        g: 9.81,
    };
    let b64 = BrickRods {
        mb: b32.mb.into(),
        w: b32.w.into(),
        l: b32.l.into(),
        r: b32.r.into(),
        mr: b32.mr.into(),
        g: b32.g.into(),
    };
    let pi = std::f64::consts::PI;
    let states = (0..STATES)
        .map(|_| State {
            q: SVector::<f32, 3>::new(
                rng.uniform(-1.0, 1.0),
                rng.uniform(-pi, pi),
                rng.uniform(-pi, pi),
            ),
            v: SVector::<f32, 3>::from_fn(|_, _| rng.uniform(-2.0, 2.0)),
            u: SVector::<f32, 2>::from_fn(|_, _| rng.uniform(-5.0, 5.0)),
        })
        .collect();
    report(&Pair {
        name: "brick-rod",
        states,
        f64_mf: &|s| b64.mass_matrix_and_forcing(0.0, &wide(&s.q), &wide(&s.v), &wide(&s.u)),
        f64_acc: &|s| {
            b64.accelerations(0.0, &wide(&s.q), &wide(&s.v), &wide(&s.u))
                .unwrap()
        },
        f32_mf: &|s| b32.mass_matrix_and_forcing(0.0, &s.q, &s.v, &s.u),
        f32_acc: &|s| b32.accelerations(0.0, &s.q, &s.v, &s.u).unwrap(),
    });

    // Quadrotor: pitch within ±1 rad (Z-Y-X angles are singular at ±π/2),
    // the tether within ±1 rad of hanging, thrusts about hover.
    // `Quadrotor::default()`: 1 kg, 25 cm arms, 0.2 kg on a 0.8 m tether.
    let q32 = Quadrotor32 {
        m: 1.0,
        ixx: 0.01,
        iyy: 0.01,
        izz: 0.018,
        arm: 0.25,
        drag: 0.02,
        m_load: 0.2,
        tether: 0.8,
        g: 9.81,
    };
    let q64 = Quadrotor {
        m: q32.m.into(),
        ixx: q32.ixx.into(),
        iyy: q32.iyy.into(),
        izz: q32.izz.into(),
        arm: q32.arm.into(),
        drag: q32.drag.into(),
        m_load: q32.m_load.into(),
        tether: q32.tether.into(),
        g: q32.g.into(),
    };
    let hover = (q64.m + q64.m_load) * q64.g / 4.0;
    let states = (0..STATES)
        .map(|_| {
            let limits = [1.0, 1.0, 1.0, pi, 1.0, 1.0, 1.0, 1.0];
            State {
                q: SVector::<f32, 8>::from_fn(|i, _| rng.uniform(-limits[i], limits[i])),
                v: SVector::<f32, 8>::from_fn(|_, _| rng.uniform(-1.0, 1.0)),
                u: SVector::<f32, 4>::from_fn(|_, _| rng.uniform(0.5 * hover, 1.5 * hover)),
            }
        })
        .collect();
    report(&Pair {
        name: "quadrotor",
        states,
        f64_mf: &|s| q64.mass_matrix_and_forcing(0.0, &wide(&s.q), &wide(&s.v), &wide(&s.u)),
        f64_acc: &|s| {
            q64.accelerations(0.0, &wide(&s.q), &wide(&s.v), &wide(&s.u))
                .unwrap()
        },
        f32_mf: &|s| q32.mass_matrix_and_forcing(0.0, &s.q, &s.v, &s.u),
        f32_acc: &|s| q32.accelerations(0.0, &s.q, &s.v, &s.u).unwrap(),
    });

    // UR5: every joint over a full turn, torques up to 10 N m.
    let u32s = Ur532 { g: 9.81 };
    let u64s = Ur5 { g: u32s.g.into() };
    let states = (0..STATES)
        .map(|_| State {
            q: SVector::<f32, 6>::from_fn(|_, _| rng.uniform(-pi, pi)),
            v: SVector::<f32, 6>::from_fn(|_, _| rng.uniform(-1.0, 1.0)),
            u: SVector::<f32, 6>::from_fn(|_, _| rng.uniform(-10.0, 10.0)),
        })
        .collect();
    report(&Pair {
        name: "UR5",
        states,
        f64_mf: &|s| u64s.mass_matrix_and_forcing(0.0, &wide(&s.q), &wide(&s.v), &wide(&s.u)),
        f64_acc: &|s| {
            u64s.accelerations(0.0, &wide(&s.q), &wide(&s.v), &wide(&s.u))
                .unwrap()
        },
        f32_mf: &|s| u32s.mass_matrix_and_forcing(0.0, &s.q, &s.v, &s.u),
        f32_acc: &|s| u32s.accelerations(0.0, &s.q, &s.v, &s.u).unwrap(),
    });
}
