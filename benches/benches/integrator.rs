//! The baselines of issue 13's speed table, measured in one run: a 20 s
//! brick-rod simulation (bang-coast-bang, thrust 1 N on both rods from
//! t = 0.5 s, burn 1 s, coast 3 s, from rest; DOPRI5 at rtol 1e-10,
//! atol 1e-12) by
//!
//! - `runtime_generated`: the runtime's `Solver` on the generated `BrickRods`
//!   (state (q, q̇, W), output at `t_end` only);
//! - `hand_loop`: a minimal hand-written DOPRI5 loop over `[f64; 6]` with a
//!   hand-written closed-form right-hand side (the brick-rod's arrow-shaped
//!   M solved in closed form, equations of `brick-rod.md`);
//! - `ode_solvers`: `ode_solvers` 0.6's `Dopri5` with the same right-hand side.
//!
//! and, in group `brick_rod_rhs_x64`, the right-hand sides alone over the 64
//! states of `brick_rod_states` (both thrusts set to the state's first
//! input): the generated `BrickRods::accelerations` (M, f and the
//! written-out LDLᵀ solve) against the hand-written closed-form `Rod::rhs`.
//!
//! The hand-written loops integrate phase by phase, so every method lands on
//! the four switch times. Before measuring, the three final states are
//! compared (they must agree to 1e-8) and the right-hand-side evaluation
//! counts printed.
//!
//! `cargo bench -p lagrangian-bench --bench integrator -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use lagrangian::nalgebra::SVector;
use lagrangian::runtime::{
    input::BangCoastBang, input::Input, integrate::Output, integrate::Solver,
};
use lagrangian_bench::brick_rod_states;
use lagrangian_models::brick_rod::{BrickRodParams, BrickRods};

const T_END: f64 = 20.0;
const RTOL: f64 = 1e-10;
const ATOL: f64 = 1e-12;
const THRUST: f64 = 1.0;
const START: f64 = 0.5;
const BURN: f64 = 1.0;
const COAST: f64 = 3.0;

fn profile() -> BangCoastBang<2> {
    BangCoastBang::new(THRUST, BURN, COAST)
        .and_then(|p| p.starting_at(START))
        .expect("valid profile")
}

/// The phases [t_a, t_b) with their constant thrust, up to `T_END`.
fn phases() -> Vec<(f64, f64, f64)> {
    let p = profile();
    let mut stops: Vec<f64> = Input::<3, 2>::switch_times(&p);
    stops.push(T_END);
    let mut t = 0.0;
    stops
        .into_iter()
        .map(|s| {
            let phase = (t, s, p.level(t));
            t = s;
            phase
        })
        .collect()
}

/// The constants of the hand-written right-hand side.
#[derive(Clone, Copy)]
struct Rod {
    /// l mr / 2: the coupling M[0][j].
    h: f64,
    /// mb + 2 mr.
    total: f64,
    /// 1/J, J = mr (4 l² + 3 r²)/12.
    inv_j: f64,
    /// l / 2.
    half_l: f64,
    /// mr g.
    weight: f64,
}

impl Rod {
    fn new(p: &BrickRodParams) -> Self {
        Rod {
            h: 0.5 * p.l * p.mr,
            total: p.mb + 2.0 * p.mr,
            inv_j: 12.0 / (p.mr * (4.0 * p.l * p.l + 3.0 * p.r * p.r)),
            half_l: 0.5 * p.l,
            weight: p.mr * p.g,
        }
    }

    /// y' for y = (x, θ1, θ2, ẋ, θ̇1, θ̇2), f1 = f2 = u. M is arrow-shaped:
    /// θ̈_j = (f_j − b_j ẍ)/J from rows 1, 2, and row 0 gives
    /// ẍ = (f_0 − Σ b_j f_j/J) / (mb + 2 mr − Σ b_j²/J), b_j = (l mr/2) cos θ_j.
    #[inline]
    fn rhs(&self, u: f64, y: &[f64; 6]) -> [f64; 6] {
        let (s1, c1) = y[1].sin_cos();
        let (s2, c2) = y[2].sin_cos();
        let (b1, b2) = (self.h * c1, self.h * c2);
        let f0 = self.h * (s1 * y[4] * y[4] + s2 * y[5] * y[5]) + u * (c1 + c2);
        let f1 = self.half_l * (u - self.weight * s1);
        let f2 = self.half_l * (u - self.weight * s2);
        let xdd = (f0 - (b1 * f1 + b2 * f2) * self.inv_j)
            / (self.total - (b1 * b1 + b2 * b2) * self.inv_j);
        [
            y[3],
            y[4],
            y[5],
            xdd,
            (f1 - b1 * xdd) * self.inv_j,
            (f2 - b2 * xdd) * self.inv_j,
        ]
    }
}

/// y + h Σ a_i k_i.
#[inline]
fn comb<const K: usize>(y: &[f64; 6], h: f64, a: [f64; K], k: [&[f64; 6]; K]) -> [f64; 6] {
    std::array::from_fn(|i| {
        let mut s = 0.0;
        for j in 0..K {
            s += a[j] * k[j][i];
        }
        y[i] + h * s
    })
}

/// A minimal DOPRI5 after Hairer's `dopri5.f`: Dormand–Prince 5(4) tableau
/// (Hairer, Nørsett & Wanner, *Solving ODEs I*, Table II.5.2), RMS error
/// norm, PI step control (β = 0.04, safety 0.9, ratio in [0.2, 10]), FSAL
/// within a phase, the last step stretched onto the phase end. Returns the
/// state at `t1` and the step proposal; counts evaluations in `n`.
#[allow(clippy::too_many_arguments)]
fn dopri5_phase(
    rod: &Rod,
    u: f64,
    t0: f64,
    t1: f64,
    mut y: [f64; 6],
    mut h: f64,
    n: &mut u64,
) -> ([f64; 6], f64) {
    const A2: [f64; 1] = [1.0 / 5.0];
    const A3: [f64; 2] = [3.0 / 40.0, 9.0 / 40.0];
    const A4: [f64; 3] = [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0];
    const A5: [f64; 4] = [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
    ];
    const A6: [f64; 5] = [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
    ];
    const A7: [f64; 6] = [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ];
    const E: [f64; 7] = [
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ];
    const BETA: f64 = 0.04;
    const EXPO1: f64 = 0.2 - BETA * 0.75;
    // Autonomous within a phase (constant u), so the nodes c_i are not needed.
    let mut t = t0;
    let mut k1 = rod.rhs(u, &y);
    *n += 1;
    let mut err_old: f64 = 1e-4;
    let mut rejected = false;
    while t < t1 {
        let lands = t + 1.01 * h >= t1;
        let t_new = if lands { t1 } else { t + h };
        let hs = t_new - t;
        let k2 = rod.rhs(u, &comb(&y, hs, A2, [&k1]));
        let k3 = rod.rhs(u, &comb(&y, hs, A3, [&k1, &k2]));
        let k4 = rod.rhs(u, &comb(&y, hs, A4, [&k1, &k2, &k3]));
        let k5 = rod.rhs(u, &comb(&y, hs, A5, [&k1, &k2, &k3, &k4]));
        let k6 = rod.rhs(u, &comb(&y, hs, A6, [&k1, &k2, &k3, &k4, &k5]));
        let y_new = comb(&y, hs, A7, [&k1, &k2, &k3, &k4, &k5, &k6]);
        let k7 = rod.rhs(u, &y_new);
        *n += 6;
        let mut sum = 0.0;
        for i in 0..6 {
            let e = hs
                * (E[0] * k1[i]
                    + E[2] * k3[i]
                    + E[3] * k4[i]
                    + E[4] * k5[i]
                    + E[5] * k6[i]
                    + E[6] * k7[i]);
            let sc = ATOL + RTOL * y[i].abs().max(y_new[i].abs());
            sum += (e / sc) * (e / sc);
        }
        let err = (sum / 6.0).sqrt();
        let fac11 = err.powf(EXPO1);
        if err <= 1.0 {
            let fac = (fac11 / err_old.powf(BETA) / 0.9).clamp(0.1, 5.0);
            let mut h_new = hs / fac;
            err_old = err.max(1e-4);
            if rejected {
                h_new = h_new.min(hs);
            }
            if lands && hs < h && h_new >= hs {
                h_new = h_new.max(h);
            }
            rejected = false;
            t = t_new;
            y = y_new;
            k1 = k7;
            h = h_new;
        } else {
            h = hs / 5f64.min(fac11 / 0.9);
            rejected = true;
        }
    }
    (y, h)
}

/// The hand-written loop over the phases: final state and evaluations.
fn hand_loop(rod: &Rod, phases: &[(f64, f64, f64)]) -> ([f64; 6], u64) {
    let mut y = [0.0; 6];
    let mut n = 0;
    // `dopri5.f`'s HINIT gives 1e-6 s for a start at rest (y = 0, y' = 0),
    // as the runtime's does.
    let mut h = 1e-6;
    for &(t0, t1, u) in phases {
        (y, h) = dopri5_phase(rod, u, t0, t1, y, h, &mut n);
    }
    (y, n)
}

type V6 = ode_solvers::Vector6<f64>;

struct OdeRod {
    rod: Rod,
    u: f64,
}

impl ode_solvers::System<f64, V6> for OdeRod {
    fn system(&self, _t: f64, y: &V6, dy: &mut V6) {
        let y: [f64; 6] = std::array::from_fn(|i| y[i]);
        let d = self.rod.rhs(self.u, &y);
        for i in 0..6 {
            dy[i] = d[i];
        }
    }
}

/// `ode_solvers::Dopri5` phase by phase: final state and evaluations.
fn ode_solvers_run(rod: &Rod, phases: &[(f64, f64, f64)]) -> ([f64; 6], u64) {
    let mut y = V6::zeros();
    let mut n = 0u64;
    for &(t0, t1, u) in phases {
        // `Dopri5::new`'s defaults (safety 0.9, β = 0.04, step ratio in
        // [0.2, 10], initial step by HINIT), with sparse output (each
        // accepted step): its dense output at the phase end returned wrong
        // values in a first try (x = 2000 m after 4.5 s).
        let mut stepper = ode_solvers::Dopri5::from_param(
            OdeRod { rod: *rod, u },
            t0,
            t1,
            t1 - t0,
            y,
            RTOL,
            ATOL,
            0.9,
            0.04,
            0.2,
            10.0,
            t1 - t0,
            0.0,
            100_000,
            1000,
            ode_solvers::OutputType::Sparse,
        );
        let stats = stepper.integrate().expect("ode_solvers integrates");
        n += u64::from(stats.num_eval);
        y = *stepper.y_out().last().expect("an output at the phase end");
    }
    (std::array::from_fn(|i| y[i]), n)
}

fn runtime_run(solver: &Solver, system: &BrickRods, input: &BangCoastBang<2>) -> ([f64; 6], u64) {
    let mut last = [0.0; 6];
    let stats = solver
        .solve(
            system,
            input,
            SVector::<f64, 3>::zeros(),
            SVector::<f64, 3>::zeros(),
            |s: &lagrangian::runtime::Sample<3>| {
                for i in 0..3 {
                    last[i] = s.q[i];
                    last[3 + i] = s.v[i];
                }
                Ok::<(), std::convert::Infallible>(())
            },
        )
        .expect("runtime integrates");
    (last, stats.rhs_evaluations)
}

fn bench(c: &mut Criterion) {
    let params = BrickRodParams::default();
    let rod = Rod::new(&params);
    let generated = BrickRods::from(params);
    let input = profile();
    let phases = phases();
    let solver = Solver::builder()
        .dopri5(RTOL, ATOL)
        .t_span(0.0, T_END)
        .output(Output::Times(vec![T_END]))
        .build()
        .expect("valid solver");

    let (y_rt, n_rt) = runtime_run(&solver, &generated, &input);
    let (y_hand, n_hand) = hand_loop(&rod, &phases);
    let (y_ode, n_ode) = ode_solvers_run(&rod, &phases);
    let diff = |a: &[f64; 6], b: &[f64; 6]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    println!("final state (x, θ1, θ2, ẋ, θ̇1, θ̇2) at {T_END} s: {y_rt:?}");
    println!(
        "max |Δ|: runtime − hand loop {:e}, runtime − ode_solvers {:e}, hand loop − ode_solvers {:e}",
        diff(&y_rt, &y_hand),
        diff(&y_rt, &y_ode),
        diff(&y_hand, &y_ode)
    );
    println!("RHS evaluations: runtime {n_rt}, hand loop {n_hand}, ode_solvers {n_ode}");
    for (what, d) in [
        ("hand loop", diff(&y_rt, &y_hand)),
        ("ode_solvers", diff(&y_rt, &y_ode)),
    ] {
        assert!(d < 1e-8, "{what} disagrees with the runtime by {d:e}");
    }

    let mut group = c.benchmark_group("brick_rod_20s_dopri5");
    group.bench_function("runtime_generated", |b| {
        b.iter(|| black_box(runtime_run(&solver, black_box(&generated), &input)))
    });
    group.bench_function("hand_loop", |b| {
        b.iter(|| black_box(hand_loop(black_box(&rod), &phases)))
    });
    group.bench_function("ode_solvers", |b| {
        b.iter(|| black_box(ode_solvers_run(black_box(&rod), &phases)))
    });
    group.finish();

    // The right-hand sides alone, checked against each other first.
    let states: Vec<_> = brick_rod_states(64)
        .into_iter()
        .map(|(q, v, u)| (q, v, SVector::<f64, 2>::new(u[0], u[0])))
        .collect();
    for (q, v, u) in &states {
        let a = generated
            .accelerations(0.0, q, v, u)
            .expect("positive definite");
        let y = [q[0], q[1], q[2], v[0], v[1], v[2]];
        let d = rod.rhs(u[0], &y);
        for i in 0..3 {
            assert!(
                (a[i] - d[3 + i]).abs() <= 1e-12 * (1.0 + d[3 + i].abs()),
                "q̈[{i}]: generated {} against hand-written {}",
                a[i],
                d[3 + i]
            );
        }
    }
    let mut group = c.benchmark_group("brick_rod_rhs_x64");
    group.bench_function("generated_accelerations", |b| {
        b.iter(|| {
            for (q, v, u) in &states {
                let a = black_box(&generated)
                    .accelerations(0.0, black_box(q), black_box(v), black_box(u))
                    .expect("positive definite");
                black_box(a);
            }
        })
    });
    group.bench_function("hand_closed_form", |b| {
        b.iter(|| {
            for (q, v, u) in &states {
                let y = [q[0], q[1], q[2], v[0], v[1], v[2]];
                black_box(black_box(&rod).rhs(black_box(u[0]), black_box(&y)));
            }
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
