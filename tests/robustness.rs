//! Robustness of the runtime and the main job: every bad run ends in an error
//! whose message says what went wrong and when, and leaves no file behind.
//!
//! One test per case, through the main job's [`brick_rod::run`] where a scenario can
//! express the case, and through the runtime API. Each test prints its
//! message (`cargo test --test robustness -- --nocapture` shows them all).
//!
//! Two cases cannot be written as a scenario and are checked through the
//! runtime alone: an input returning NaN or infinity (a scenario's thrust is
//! checked finite) and a mass matrix turning singular (the brick-rod's is
//! positive definite for every valid parameter set).

mod support;

use lagrangian_jobs::brick_rod;

use std::path::{Path, PathBuf};

use brick_rod::{AppError, Options};
use lagrangian::nalgebra::SVector;
use lagrangian::runtime::integrate::Method;
use lagrangian::runtime::test_systems::{FnSystem, HarmonicOscillator, ZeroInput};
use lagrangian::runtime::{
    MassMatrixError, System, csv::CsvSink, csv::CsvWriter, integrate::SimError, integrate::Solver,
};
use support::Cleanup;

type V1 = SVector<f64, 1>;

fn v1(x: f64) -> V1 {
    V1::new(x)
}

const OSC: HarmonicOscillator = HarmonicOscillator {
    mass: 1.0,
    stiffness: 1.0,
};

// ---------------------------------------------------------------------------
// Helpers

/// A fresh, not yet existing path under the system temp dir.
fn temp_path(tag: &str) -> PathBuf {
    support::temp_path("robustness", tag)
}

/// Names in a directory, sorted, including hidden ones.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

const PROFILE: &str =
    "[profile]\nkind = \"bang-coast-bang\"\nthrust = 1.0\nburn = 1.0\ncoast = 1.0\n";

/// Runs the job on a scenario made of [`PROFILE`] and `simulation` (the body
/// of its `[simulation]` table), into an output directory that already holds
/// a file of someone else's; checks that the run fails and that the
/// directory holds only that file afterwards. Returns the error.
fn failing_run(tag: &str, simulation: &str) -> AppError {
    let dir = temp_path(tag);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(format!("{tag}.toml"));
    std::fs::write(&file, format!("{PROFILE}[simulation]\n{simulation}")).unwrap();
    let out = dir.join("out");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("keep.txt"), "not ours").unwrap();
    let _cleanup = Cleanup(vec![dir]);
    let e = brick_rod::run(&Options {
        scenario: Some(file),
        out: out.clone(),
    })
    .expect_err("the run must fail");
    eprintln!("{tag}: {e}");
    assert_eq!(
        listing(&out),
        ["keep.txt"],
        "{tag}: nothing written, nothing left"
    );
    e
}

/// The solver error inside an `AppError::Simulation`, and the model named.
fn simulation_error(e: &AppError) -> (&'static str, &SimError) {
    match e {
        AppError::Simulation { model, source, .. } => (model, source),
        other => panic!("expected a simulation error, got {other}"),
    }
}

/// Streams a run of `system` under `input` to a CSV in a fresh directory;
/// checks that it fails, that the directory is empty afterwards (no CSV, no
/// temporary file) and returns the error's message.
fn failing_csv_run<S, I>(tag: &str, solver: &Solver, system: &S, input: &I) -> (SimError, String)
where
    S: System<1, 1>,
    I: lagrangian::runtime::input::Input<1, 1>,
{
    let dir = temp_path(tag);
    std::fs::create_dir_all(&dir).unwrap();
    let _cleanup = Cleanup(vec![dir.clone()]);
    let mut sink = CsvSink::create(dir.join("run.csv"), system, input, &[]).unwrap();
    let e = solver
        .solve(system, input, v1(1.0), v1(0.0), &mut sink)
        .expect_err("the run must fail");
    drop(sink);
    let message = e.to_string();
    eprintln!("{tag}: {message}");
    assert!(listing(&dir).is_empty(), "{tag}: {:?}", listing(&dir));
    (e.error, message)
}

fn invalid_option(
    builder: lagrangian::runtime::integrate::SolverBuilder,
) -> (&'static str, String) {
    let e = builder.build().expect_err("the option must be refused");
    eprintln!("{e}");
    match &e {
        SimError::InvalidOption { option, .. } => (option, e.to_string()),
        other => panic!("expected an invalid option, got {other:?}"),
    }
}

// ---------------------------------------------------------------------------
// Input returning NaN or infinity

#[test]
fn nan_input_is_reported_with_its_time() {
    let solver = Solver::builder()
        .rk4(0.01)
        .t_span(0.0, 5.0)
        .build()
        .unwrap();
    let input = |t: f64, _: &V1, _: &V1| v1(if t >= 1.5 { f64::NAN } else { 0.0 });
    let (e, message) = failing_csv_run("nan-input", &solver, &OSC, &input);
    assert!(matches!(e, SimError::NonFiniteInput { .. }), "{message}");
    let t = e.time().unwrap();
    assert!((1.5..1.52).contains(&t), "{message}");
    assert!(
        message.starts_with("input is not finite at t = 1.5"),
        "{message}"
    );
    assert!(message.contains("input [NaN]"), "{message}");
    assert!(message.contains("after 149 steps"), "{message}");
}

#[test]
fn infinite_input_is_reported_with_its_time() {
    let solver = Solver::builder()
        .dopri5(1e-8, 1e-10)
        .t_span(0.0, 5.0)
        .build()
        .unwrap();
    let input = |t: f64, _: &V1, _: &V1| v1(if t > 2.0 { f64::INFINITY } else { 0.0 });
    let (e, message) = failing_csv_run("inf-input", &solver, &OSC, &input);
    assert!(matches!(e, SimError::NonFiniteInput { .. }), "{message}");
    assert!((2.0..2.5).contains(&e.time().unwrap()), "{message}");
    assert!(message.contains("input [inf]"), "{message}");
}

// ---------------------------------------------------------------------------
// Mass matrix turning singular mid-run

#[test]
fn mass_matrix_turning_singular_is_reported_with_its_time() {
    // m(t) = 1 − t/2: positive until t = 2, zero then, negative after. A
    // fixed step lands on a stage past t = 2 and the factorization refuses
    // it; the adaptive one sees q̈ = f/m grow without bound as m → 0 and its
    // step collapse just before t = 2.
    let system = FnSystem {
        mass: |t, _| 1.0 - 0.5 * t,
        force: |_, q| -q,
    };
    for method in [Method::Rk4 { dt: 0.01 }, Method::dopri5(1e-8, 1e-10)] {
        let solver = Solver::builder()
            .method(method)
            .t_span(0.0, 5.0)
            .build()
            .unwrap();
        let (e, message) = failing_csv_run("singular", &solver, &system, &ZeroInput);
        match (method, &e) {
            (
                Method::Rk4 { .. },
                SimError::MassMatrix {
                    source: MassMatrixError::NotPositiveDefinite,
                    ..
                },
            ) => assert!(
                message.starts_with(
                    "mass matrix is not positive definite at a stage of the step from t = "
                ) && message.contains("the stage at t = 2"),
                "{message}"
            ),
            (Method::Dopri5 { .. }, SimError::StepSizeTooSmall { .. }) => {
                assert!(message.starts_with("step size "), "{message}")
            }
            _ => panic!("{method:?}: unexpected {message}"),
        }
        assert!((1.99..=2.01).contains(&e.time().unwrap()), "{message}");
        assert!(message.contains(" steps ("), "{message}");
    }
}

// ---------------------------------------------------------------------------
// A state that blows up

#[test]
fn blow_up_is_reported_through_the_runtime() {
    // q̈ = q² from q = 1 at rest escapes to infinity in finite time (t ≈ 2.97).
    let system = FnSystem {
        mass: |_, _| 1.0,
        force: |_, q| q * q,
    };
    let solver = Solver::builder()
        .dopri5(1e-10, 1e-12)
        .t_span(0.0, 10.0)
        .build()
        .unwrap();
    let (e, message) = failing_csv_run("blow-up", &solver, &system, &ZeroInput);
    assert!(
        matches!(
            e,
            SimError::StepSizeTooSmall { .. } | SimError::NonFiniteState { .. }
        ),
        "{message}"
    );
    let t = e.time().unwrap();
    assert!((2.5..3.5).contains(&t), "{message}");
    assert!(message.contains("at t = "), "{message}");
}

#[test]
fn blow_up_is_reported_through_the_job() {
    // RK4 with a step far outside its stability region.
    let e = failing_run(
        "unstable",
        "t_end = 1000.0\nintegrator = \"rk4\"\ndt = 2.0\noutput_dt = 2.0\n",
    );
    let (model, source) = simulation_error(&e);
    assert_eq!(model, "generated", "{e}");
    assert!(
        matches!(
            source,
            SimError::NonFiniteState { .. } | SimError::MassMatrix { .. }
        ),
        "{e}"
    );
    assert!(e.time().unwrap() > 0.0, "{e}");
    assert!(e.to_string().contains(" steps ("), "{e}");
}

// ---------------------------------------------------------------------------
// Bad options: t_end ≤ 0, dt = 0, rtol = 0, output_dt > t_end. The job refuses
// them with the runtime's own message (its builder checks them), at the field.

/// A scenario error naming `field`.
fn assert_refused_field(e: &AppError, field: &str, contains: &str) {
    assert!(matches!(e, AppError::Scenario(_)), "{e}");
    assert_eq!(e.field(), Some(field), "{e}");
    assert!(e.to_string().contains(contains), "{e}");
}

#[test]
fn t_end_not_positive_is_refused_by_the_job() {
    let e = failing_run("t-end-zero", "t_end = 0.0\n");
    assert_refused_field(
        &e,
        "simulation.t_end",
        "t_end = 0 must be greater than t0 = 0",
    );
    let e = failing_run("t-end-negative", "t_end = -1.0\n");
    assert_refused_field(
        &e,
        "simulation.t_end",
        "t_end = -1 must be greater than t0 = 0",
    );
}

#[test]
fn t_end_not_after_t0_is_refused_by_the_runtime() {
    for t_end in [0.0, -1.0] {
        let (option, message) = invalid_option(Solver::builder().rk4(0.01).t_span(0.0, t_end));
        assert_eq!(option, "t_span");
        assert!(message.contains("must be greater than t0 = 0"), "{message}");
    }
}

#[test]
fn zero_dt_is_refused_by_the_job() {
    let e = failing_run("dt-zero", "integrator = \"rk4\"\ndt = 0.0\n");
    assert_refused_field(&e, "simulation.dt", "must be positive and finite, got 0");
}

#[test]
fn zero_dt_is_refused_by_the_runtime() {
    for builder in [
        Solver::builder().rk4(0.0),
        Solver::builder().gauss_legendre(0.0),
    ] {
        let (option, message) = invalid_option(builder.t_span(0.0, 1.0));
        assert_eq!(option, "dt");
        assert!(
            message.contains("must be positive and finite, got 0"),
            "{message}"
        );
    }
}

#[test]
fn zero_rtol_is_refused_by_the_job() {
    let e = failing_run("rtol-zero", "rtol = 0.0\n");
    assert_refused_field(
        &e,
        "simulation.rtol",
        "at least 2.220446049250313e-16, got 0",
    );
}

#[test]
fn zero_rtol_is_refused_by_the_runtime() {
    let (option, message) = invalid_option(Solver::builder().dopri5(0.0, 1e-12).t_span(0.0, 1.0));
    assert_eq!(option, "rtol");
    assert!(message.contains("got 0"), "{message}");
}

#[test]
fn output_dt_beyond_t_end_is_refused_by_the_job() {
    let e = failing_run("output-dt", "t_end = 1.0\noutput_dt = 2.0\n");
    assert_refused_field(
        &e,
        "simulation.output_dt",
        "must not exceed simulation.t_end = 1, got 2",
    );
}

/// The runtime does not refuse it: it is documented to sample t0 and then
/// exactly t_end, which is what it does.
#[test]
fn output_dt_beyond_t_end_samples_the_ends_in_the_runtime() {
    let solver = Solver::builder()
        .rk4(0.01)
        .t_span(0.0, 1.0)
        .output_dt(2.0)
        .build()
        .unwrap();
    let (samples, _) = solver
        .solve_collect(&OSC, &ZeroInput, v1(1.0), v1(0.0))
        .unwrap();
    let times: Vec<f64> = samples.iter().map(|s| s.t).collect();
    assert_eq!(times, [0.0, 1.0]);
}

// ---------------------------------------------------------------------------
// Step budget

#[test]
fn step_budget_exhausted_in_the_job() {
    let e = failing_run("budget", "max_steps = 10\n");
    let (model, source) = simulation_error(&e);
    assert_eq!(model, "generated", "{e}");
    assert!(
        matches!(source, SimError::MaxStepsExceeded { max_steps: 10, .. }),
        "{e}"
    );
    let message = e.to_string();
    assert!(
        message.contains("step budget of 10 steps exhausted at t = "),
        "{message}"
    );
    assert!(message.contains(" after 10 steps ("), "{message}");
}

#[test]
fn step_budget_must_be_positive_in_the_job() {
    let e = failing_run("budget-zero", "max_steps = 0\n");
    assert_refused_field(&e, "simulation.max_steps", "at least 1, got 0");
}

#[test]
fn step_budget_exhausted_in_the_runtime() {
    let solver = Solver::builder()
        .rk4(0.01)
        .t_span(0.0, 1.0)
        .max_steps(10)
        .build()
        .unwrap();
    let (e, message) = failing_csv_run("budget", &solver, &OSC, &ZeroInput);
    assert!(
        matches!(e, SimError::MaxStepsExceeded { max_steps: 10, .. }),
        "{message}"
    );
    assert!((e.time().unwrap() - 0.1).abs() < 1e-12, "{message}");
    assert!(
        message.ends_with("after 10 steps (0 rejected, 40 right-hand-side evaluations)"),
        "{message}"
    );
}

// ---------------------------------------------------------------------------
// An output directory that cannot be written
//
// Tests run as root here, so permissions do not stop a write. Two paths that
// no one can write whatever their rights: one under a regular file (ENOTDIR),
// and `/proc/self`, an existing directory of procfs in which nothing can be
// created (ENOENT).

/// A regular file in a fresh directory, and the directory.
fn regular_file(tag: &str) -> (PathBuf, PathBuf) {
    let dir = temp_path(tag);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a-file");
    std::fs::write(&file, "not a directory").unwrap();
    (dir, file)
}

#[test]
fn out_under_a_regular_file_is_refused_by_the_job() {
    let (dir, file) = regular_file("out-under-file");
    let _cleanup = Cleanup(vec![dir.clone()]);
    let out = file.join("out");
    let e = brick_rod::run(&Options {
        scenario: None,
        out: out.clone(),
    })
    .unwrap_err();
    let message = e.to_string();
    eprintln!("out under a file: {message}");
    assert!(matches!(e, AppError::Output(_)), "{message}");
    assert!(
        message.starts_with(&format!(
            "output files: {}: cannot create the output directory",
            out.display()
        )),
        "{message}"
    );
    assert_eq!(listing(&dir), ["a-file"]);
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "not a directory");
}

#[test]
fn out_in_procfs_is_refused_by_the_job() {
    let out = PathBuf::from("/proc/self");
    let e = brick_rod::run(&Options {
        scenario: None,
        out: out.clone(),
    })
    .unwrap_err();
    let message = e.to_string();
    eprintln!("out in /proc: {message}");
    assert!(matches!(e, AppError::Output(_)), "{message}");
    assert!(
        message.starts_with(
            "output files: /proc/self/.lagrangian-jobs.lock: cannot open the output \
             directory's lock"
        ),
        "{message}"
    );
    assert!(
        !listing(&out)
            .iter()
            .any(|n| n.contains("lagrangian") || n.ends_with(".csv")),
        "nothing created in {}",
        out.display()
    );
}

#[test]
fn csv_under_a_regular_file_is_refused_by_the_runtime() {
    let (dir, file) = regular_file("csv-under-file");
    let _cleanup = Cleanup(vec![dir.clone()]);
    let path = file.join("run.csv");
    let Err(e) = CsvWriter::<1, 1>::create(&path, ["x"], ["u"], &[]) else {
        panic!("a CSV under a regular file must be refused");
    };
    let message = e.to_string();
    eprintln!("csv under a file: {message}");
    assert!(message.contains(&path.display().to_string()), "{message}");
    assert!(
        message.contains("cannot create a temporary file"),
        "{message}"
    );
    assert_eq!(listing(&dir), ["a-file"]);
}

#[test]
fn csv_rename_failure_leaves_no_temp_file() {
    // The final name is taken by a directory: the rename fails at the end of
    // a complete run, and the temporary file is removed.
    let dir = temp_path("csv-rename");
    let target = dir.join("run.csv");
    std::fs::create_dir_all(&target).unwrap();
    let _cleanup = Cleanup(vec![dir.clone()]);
    let solver = Solver::builder()
        .rk4(0.01)
        .t_span(0.0, 1.0)
        .output_dt(0.1)
        .build()
        .unwrap();
    let mut sink = CsvSink::create(&target, &OSC, &ZeroInput, &[]).unwrap();
    solver
        .solve(&OSC, &ZeroInput, v1(1.0), v1(0.0), &mut sink)
        .unwrap();
    let e = sink.finish().unwrap_err();
    let message = e.to_string();
    eprintln!("csv rename: {message}");
    assert!(message.contains(&target.display().to_string()), "{message}");
    assert_eq!(listing(&dir), ["run.csv"]);
    assert!(target.is_dir() && listing(&target).is_empty());
}

// ---------------------------------------------------------------------------
// A long run with a small output_dt: memory stays bounded

/// 200 s sampled every millisecond: 200 001 samples stream past, but the run
/// keeps at most `MAX_PLOT_ROWS` (+ the last) rows for the plots, and the
/// summary still sees every sample.
#[test]
fn long_run_keeps_a_bounded_number_of_rows() {
    let text = format!("{PROFILE}[simulation]\nt_end = 200.0\noutput_dt = 0.001\n");
    let scenario = brick_rod::scenario::Scenario::from_toml_str(&text, "long").unwrap();
    let profile = brick_rod::build_profile("long", &scenario).unwrap();
    let runs = brick_rod::simulate("long", &scenario, &profile.input, None).unwrap();
    assert_eq!(runs.samples, 200_001);
    assert_eq!(runs.stats[0].outputs, 200_001);
    let kept = runs.generated.len();
    assert!(
        kept as u64 <= brick_rod::MAX_PLOT_ROWS + 1,
        "{kept} rows kept"
    );
    assert!(
        kept as u64 >= brick_rod::MAX_PLOT_ROWS / 2,
        "{kept} rows kept"
    );
    assert_eq!(runs.generated.last().unwrap().t, 200.0);
    for d in [&runs.hand_written, &runs.newton_euler] {
        assert_eq!((d.theta.len(), d.x.len()), (kept, kept));
        assert!(
            d.max().theta <= 1e-10 && d.max().x <= 1e-10,
            "{:?}",
            d.max()
        );
    }
}

// ---------------------------------------------------------------------------
// Numbers at the edges.

/// The longest run of digits in `text`.
fn longest_number(text: &str) -> usize {
    text.split(|c: char| !c.is_ascii_digit())
        .map(str::len)
        .max()
        .unwrap_or(0)
}

/// An `output_dt` so small that t_end / output_dt is infinite is refused
/// (before, it bypassed the cap on the outputs: ∞ − ∞ = NaN, and the run
/// wrote two rows and exited 0).
#[test]
fn tiny_output_dt_is_refused_by_the_runtime() {
    for dt in [1e-308, 5e-324, 1e-300] {
        let e = Solver::builder()
            .dopri5(1e-10, 1e-12)
            .t_span(0.0, 20.0)
            .output_dt(dt)
            .build()
            .unwrap_err();
        let message = e.to_string();
        eprintln!("output_dt = {dt:e}: {message}");
        assert!(
            message.starts_with("invalid option `output_dt`"),
            "{message}"
        );
        assert!(message.contains("more than the 1e12"), "{message}");
        assert!(longest_number(&message) <= 20, "{message}");
    }
    // A span whose length overflows.
    let e = Solver::builder()
        .dopri5(1e-10, 1e-12)
        .t_span(-1e308, 1e308)
        .output_dt(1e300)
        .build()
        .unwrap_err();
    assert!(e.to_string().contains("output_dt"), "{e}");
}

#[test]
fn tiny_output_dt_is_refused_by_the_job() {
    let e = failing_run("tiny-output-dt", "t_end = 20.0\noutput_dt = 1e-308\n");
    assert_refused_field(&e, "simulation.output_dt", "more than the 1e12");
}

/// A run whose CSV would pass `simulation.max_output_rows` is refused before
/// anything is written, with the estimated size (before, 10⁹ rows were
/// accepted: about 180 GB).
#[test]
fn output_larger_than_the_limit_is_refused_with_its_size() {
    let e = failing_run("huge-output", "t_end = 1000.0\noutput_dt = 1e-6\n");
    assert_refused_field(&e, "simulation.output_dt", "1000000001 output rows");
    let message = e.to_string();
    assert!(message.contains("about 350.0 GB of CSV"), "{message}");
    assert!(message.contains("max_output_rows = 10000000"), "{message}");
    let e = failing_run(
        "raised-but-not-enough",
        "t_end = 100.0\noutput_dt = 1e-5\nmax_output_rows = 1000\n",
    );
    assert_refused_field(&e, "simulation.output_dt", "max_output_rows = 1000:");
}

/// `t_end = 1e308` fails on the relative step floor: the message says so,
/// and prints its times in a few digits (before: "step size too small" with
/// a 309-digit time).
#[test]
fn huge_t_end_names_the_step_floor_and_prints_times_readably() {
    let e = failing_run("huge-t-end", "t_end = 1e308\noutput_dt = 1e308\n");
    let message = e.to_string();
    eprintln!("t_end = 1e308: {message}");
    assert!(message.contains("e294 s"), "{message}");
    assert!(message.contains("shorten the time span"), "{message}");
    assert!(longest_number(&message) <= 20, "{message}");
}

/// A real blow-up still reads as one, not as a floor problem.
#[test]
fn blow_up_is_not_blamed_on_the_floor() {
    let e = SimError::StepSizeTooSmall {
        t: 1.5,
        h: 2e-14,
        min_step: 2e-14 * 1.0001,
        state: vec![],
    };
    let message = e.to_string();
    assert!(message.contains("blow-up"), "{message}");
    assert!(message.contains("t = 1.5 s"), "{message}");
}
