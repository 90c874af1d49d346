//! Physics of the brick-rod job's two default profiles (bang-coast-bang and
//! swing-free, 0.25 N per thruster, the same 2 m target), and of the same two
//! at 1 N and 4 m (peak angles ≈ 0.28 rad), integrated directly with the
//! runtime: the three models agree, p_x is conserved without thrust, the
//! energy balance closes, swing-free leaves far less swing, and the modal
//! periods are the ones of `brick-rod.md`.
//!
//! Every run uses DOPRI5 at rtol 1e-12, atol 1e-14 over 20 s, sampled every
//! 0.01 s (the job's defaults, [`scenario::DEFAULT_RTOL`](brick_rod::scenario::DEFAULT_RTOL),
//! [`scenario::DEFAULT_ATOL`](brick_rod::scenario::DEFAULT_ATOL)).

use lagrangian_jobs::brick_rod;

use lagrangian::nalgebra::Vector3;
use lagrangian::runtime::trajectory::Trajectory;
use lagrangian::runtime::{Sample, input::BangCoastBang, trajectory::Recorder};
use lagrangian_models::brick_rod::{BrickRodParams, BrickRods, HandWritten, NewtonEuler};

/// One default profile, integrated with all three models.
struct Runs {
    name: String,
    input: BangCoastBang<2>,
    t_end: f64,
    generated: Trajectory<3, 2>,
    samples: [Vec<Sample<3>>; 3],
}

/// The default profiles, then the same at 1 N per thruster and 4 m.
fn all_runs() -> Vec<Runs> {
    let mut jobs = brick_rod::default_jobs();
    jobs.extend(brick_rod::jobs_with(1.0, 4.0, "-1N"));
    runs_of(jobs)
}

fn runs_of(jobs: Vec<brick_rod::Job>) -> Vec<Runs> {
    jobs.into_iter()
        .map(|job| {
            let input = brick_rod::build_profile(&job.name, &job.scenario)
                .unwrap()
                .input;
            let s = &job.scenario;
            let solver = s.simulation.solver().unwrap();
            let p = s.parameters;
            let (q0, v0) = (Vector3::from(s.initial.q()), Vector3::from(s.initial.v()));
            let generated = BrickRods::from(p);
            let mut recorder = Recorder::new(&generated, &input);
            let mut gen_samples = Vec::new();
            solver
                .solve(&generated, &input, q0, v0, |x: &Sample<3>| {
                    gen_samples.push(*x);
                    recorder.record(x)
                })
                .unwrap();
            let (hw, _) = solver
                .solve_collect(&HandWritten(p), &input, q0, v0)
                .unwrap();
            let (ne, _) = solver
                .solve_collect(&NewtonEuler(p), &input, q0, v0)
                .unwrap();
            Runs {
                name: job.name,
                input,
                t_end: s.simulation.t_end,
                generated: recorder.finish(),
                samples: [gen_samples, hw, ne],
            }
        })
        .collect()
}

/// The largest |Δθ| (over θ1, θ2) and |Δx| between two runs at equal times.
fn max_difference(a: &[Sample<3>], b: &[Sample<3>]) -> (f64, f64) {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .fold((0.0_f64, 0.0_f64), |(dt, dx), (a, b)| {
            assert_eq!(a.t, b.t);
            (
                dt.max((a.q[1] - b.q[1]).abs()).max((a.q[2] - b.q[2]).abs()),
                dx.max((a.q[0] - b.q[0]).abs()),
            )
        })
}

/// Max |θ1|, |θ2| over the samples after the end of the maneuver.
fn residual_swing(r: &Runs) -> f64 {
    r.generated
        .rows
        .iter()
        .filter(|row| row.t >= r.input.end())
        .fold(0.0_f64, |m, row| m.max(row.q[1].abs()).max(row.q[2].abs()))
}

/// The three models agree to 1e-10 rad and 1e-10 m over 20 s.
///
/// Why 1e-10 holds: the models evaluate the same equations of motion
/// (generated from the energies, typed in by hand, and from Newton–Euler
/// with pin forces), so their right-hand sides differ by round-off only,
/// ~1e-16 relative. With the same integrator, tolerances and output times,
/// that round-off grows with the dynamics' sensitivity over 20 s to ~1e-14.
/// Even if round-off flipped an accept/reject decision and the step
/// sequences parted, the runs could differ by at most about twice DOPRI5's
/// global error, which at rtol 1e-12 is of order 1e-11 here: still below
/// 1e-10.
#[test]
fn three_models_agree_to_1e_10_over_20_s() {
    for r in all_runs() {
        assert_eq!(r.generated.last().unwrap().t, 20.0);
        for (name, other) in [
            ("hand-written", &r.samples[1]),
            ("Newton-Euler", &r.samples[2]),
        ] {
            let (dtheta, dx) = max_difference(&r.samples[0], other);
            eprintln!(
                "{}: generated - {name}: max |dtheta| = {dtheta:.3e} rad, max |dx| = {dx:.3e} m",
                r.name
            );
            assert!(dtheta <= 1e-10, "{}: {name}: {dtheta:e} rad", r.name);
            assert!(dx <= 1e-10, "{}: {name}: {dx:e} m", r.name);
        }
    }
}

/// p_x = ∂L/∂ẋ is constant to 1e-10 (relative to max |p_x| over the run)
/// during the coast and after the maneuver, and does change under thrust.
#[test]
fn momentum_x_is_constant_without_thrust() {
    for r in all_runs() {
        let rows = &r.generated.rows;
        let scale = rows
            .iter()
            .fold(0.0_f64, |m, row| m.max(row.momenta[0].abs()));
        // Under thrust dp_x/dt = f1 cos θ1 + f2 cos θ2 ≈ 2 thrust: p_x
        // reaches about 2 thrust · burn.
        let expected = 2.0 * r.input.thrust() * r.input.burn();
        assert!(scale > 0.9 * expected, "{}: max |p_x| = {scale}", r.name);
        let [_, coast, brake, end] = r.input.phase_times();
        for (phase, from, to) in [("coast", coast, brake), ("after", end, r.t_end)] {
            let window: Vec<f64> = rows
                .iter()
                .filter(|row| row.t >= from && row.t <= to)
                .map(|row| row.momenta[0])
                .collect();
            assert!(
                window.len() > 100,
                "{}: {phase}: {} samples",
                r.name,
                window.len()
            );
            let drift = window
                .iter()
                .fold(0.0_f64, |m, &p| m.max((p - window[0]).abs()))
                / scale;
            eprintln!("{} {phase}: relative p_x drift {drift:.3e}", r.name);
            assert!(
                drift <= 1e-10,
                "{} {phase}: relative drift {drift:e}",
                r.name
            );
        }
    }
}

/// E(t) − E(0) − ∫Q·q̇ dt stays below 1e-9 J through the thrust phases too,
/// against a total energy of about −4.9 J (the rods' potential) and changes of
/// 0.05 J (0.25 N) to 1.3 J (1 N).
#[test]
fn energy_balance_stays_at_round_off() {
    for r in all_runs() {
        let e0 = r.generated.rows[0].energy;
        let change = r
            .generated
            .rows
            .iter()
            .fold(0.0_f64, |m, row| m.max((row.energy - e0).abs()));
        let worst = r.generated.max_abs_energy_balance();
        eprintln!(
            "{}: worst |E - E(0) - W| = {worst:.3e} J, max |E - E(0)| = {change:.3} J",
            r.name
        );
        assert!(change > 0.01, "{}: the maneuver moves {change} J", r.name);
        assert!(worst <= 1e-9, "{}: energy balance {worst:e} J", r.name);
    }
}

/// Swing-free leaves at least 50 times less residual swing (max |θ| after the
/// maneuver) than a bang-coast-bang of the same thrust whose burn is not a
/// whole number of periods (default profiles, 0.25 N).
#[test]
fn swing_free_leaves_at_least_50_times_less_swing() {
    let runs = runs_of(brick_rod::default_jobs());
    let [bang, free] = [&runs[0], &runs[1]];
    assert_eq!(
        (bang.name.as_str(), free.name.as_str()),
        ("bang-coast-bang", "swing-free")
    );
    assert_eq!(bang.input.thrust(), free.input.thrust());
    let period = brick_rod::periods(&BrickRodParams::default())
        .unwrap()
        .symmetric;
    let cycles = bang.input.burn() / period;
    assert!(
        (cycles - cycles.round()).abs() > 0.2,
        "the bang-coast-bang burn is {cycles} periods"
    );
    assert!((free.input.burn() / period - 1.0).abs() < 1e-12);

    let (a, b) = (residual_swing(bang), residual_swing(free));
    let ratio = a / b;
    eprintln!(
        "residual swing: bang-coast-bang {a:.4e} rad, swing-free {b:.4e} rad, ratio {ratio:.1}"
    );
    assert!(ratio >= 50.0, "ratio {ratio}");

    // For the record: at 1 N the rods reach 0.28 rad, the period's amplitude
    // dependence leaves ~1.7e-2 rad per swing-free pulse, and the ratio
    // depends on how the two pulses' residuals combine (not asserted).
    let big = runs_of(brick_rod::jobs_with(1.0, 4.0, "-1N"));
    let (a, b) = (residual_swing(&big[0]), residual_swing(&big[1]));
    eprintln!(
        "at 1 N, 4 m: bang-coast-bang {a:.4e} rad, swing-free {b:.4e} rad, ratio {:.1}",
        a / b
    );
}

/// The symmetric period ≈ 1.419 s and the antisymmetric ≈ 1.638 s, from the
/// runtime's modal analysis of the generated model, and equal to the closed
/// forms of `brick-rod.md`.
#[test]
fn mode_periods_of_the_default_parameters() {
    let p = BrickRodParams::default();
    let periods = brick_rod::periods(&p).unwrap();
    eprintln!(
        "symmetric {:.6} s, antisymmetric {:.6} s",
        periods.symmetric, periods.antisymmetric
    );
    assert!((periods.symmetric - 1.419).abs() < 5e-4, "{periods:?}");
    assert!((periods.antisymmetric - 1.638).abs() < 5e-4, "{periods:?}");

    let j = p.rod_inertia_pivot();
    let k = p.mr * p.g * p.l / 2.0;
    let omega_a = (k / j).sqrt();
    let omega_s = (k / (j - (p.l * p.mr).powi(2) / (2.0 * (p.mb + 2.0 * p.mr)))).sqrt();
    let tau = std::f64::consts::TAU;
    // The stiffness comes from central differences: ~1e-10 relative.
    assert!((periods.symmetric - tau / omega_s).abs() < 1e-8 * periods.symmetric);
    assert!((periods.antisymmetric - tau / omega_a).abs() < 1e-8 * periods.antisymmetric);
}
