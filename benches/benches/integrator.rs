//! The baselines of issue 13's speed table, measured in one run: a 20 s
//! brick-rod simulation (bang-coast-bang, thrust 1 N on both rods from
//! t = 0.5 s, burn 1 s, coast 3 s, from rest; DOPRI5 at rtol 1e-10,
//! atol 1e-12) by
//!
//! - `runtime_generated`: the runtime's `Solver` on the generated `BrickRods`
//!   (state (q, q̇, W), output at `t_end` only);
//! - `hand_loop`: a minimal hand-written DOPRI5 loop over `[f64; 6]` with a
//!   hand-written closed-form right-hand side (the brick-rod's arrow-shaped
//!   M solved in closed form, equations of `brick-rod.md`), in
//!   `lagrangian_bench::hand_dopri5`;
//! - `ode_solvers`: `ode_solvers` 0.6's `Dopri5` with the same right-hand side.
//!
//! and, in group `brick_rod_rhs_x64`, the right-hand sides alone over the 64
//! states of `brick_rod_states` (both thrusts set to the state's first
//! input): the generated `BrickRods::accelerations` (M, f and the
//! written-out LDLᵀ solve), `accelerations_and_forces_prepared` (what the
//! integrators call: q̈ and Q, the values of the parameters alone computed
//! once) and `accelerations_and_forces_deferred` (the same without its test,
//! what DOPRI5's stages call) against the hand-written closed-form
//! `Rod::rhs`.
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
use lagrangian::runtime::{input::BangCoastBang, integrate::Output, integrate::Solver};
use lagrangian_bench::brick_rod_states;
use lagrangian_bench::hand_dopri5::{self, ATOL, RTOL, Rod, hand_loop};
use lagrangian_models::brick_rod::{BrickRodParams, BrickRods};

const T_END: f64 = 20.0;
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
    hand_dopri5::phases(&profile(), T_END)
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
    // What the integrators call: q̈ and Q, reading the values of the
    // parameters alone, prepared once per run.
    let prepared = generated.prepared_values();
    group.bench_function("generated_accelerations_and_forces_prepared", |b| {
        b.iter(|| {
            for (q, v, u) in &states {
                let a = black_box(&generated)
                    .accelerations_and_forces_prepared(
                        black_box(&prepared),
                        0.0,
                        black_box(q),
                        black_box(v),
                        black_box(u),
                    )
                    .expect("positive definite");
                black_box(a);
            }
        })
    });
    // What DOPRI5's stages call: the same without its test (the error
    // norm of the step is that test).
    group.bench_function("generated_accelerations_and_forces_deferred", |b| {
        b.iter(|| {
            for (q, v, u) in &states {
                let a = black_box(&generated).accelerations_and_forces_deferred(
                    black_box(&prepared),
                    0.0,
                    black_box(q),
                    black_box(v),
                    black_box(u),
                );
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
