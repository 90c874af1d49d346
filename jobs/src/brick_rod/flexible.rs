//! The flexible rods of a scenario with a `[flexible]` table: the model of
//! `lagrangian_models::flexible` with the table's modes (dispatched at run
//! time over `FlexibleBrickRods1` … `6`), run under two profiles beside the
//! rigid [`BrickRods`] with the same rod mass (ρ π r² l), streamed to
//! `{stem}-flexible-{kind}.csv`, with the figure
//! `{stem}-flexible-tip-deflection` and a part of the summary.
//!
//! The two profiles are the scenario's own and its counterpart of the other
//! kind with the same thrust and start: for a swing-free scenario a
//! bang-coast-bang of the same rigid-body distance
//! `d = 2 thrust burn (burn + coast) / (mb + 2 mr)` whose burn is
//! [`COUNTERPART_BURN`] of the swing-free one (not a whole number of periods,
//! as the default profile's 1 s is 0.70 of the default period); for a
//! bang-coast-bang scenario the swing-free profile of one period planned on
//! the rigid model with the same coast (a distance would not always be
//! reachable: one period of thrust may already overshoot it). They run in
//! the order bang-coast-bang, swing-free.
//!
//! Definitions, beside those of the [module documentation](super):
//!
//! - *tip deflection*: w(l) = Σₖ cₖ of each rod, in the rod's frame (m);
//! - *residual tip vibration*: half the peak-to-peak of w(l) over the samples
//!   after the maneuver, the larger of both rods (the rods vibrate about the
//!   quasi-static deflection of the swing, so max |w| would mix both);
//! - *max |θ_flexible − θ_rigid|*: over every output sample, against the
//!   rigid model's run with the same profile and rod mass.

use std::fmt;
use std::io::Write;
use std::path::Path;

use lagrangian::nalgebra::{SVector, Vector3};
use lagrangian::runtime::input::{BangCoastBang, SwingFree};
use lagrangian::runtime::integrate::{RunError, SimError, SinkError, Stats};
use lagrangian::runtime::plot::{Figure, Panel, Series};
use lagrangian::runtime::trajectory::RowBuilder;
use lagrangian::runtime::{Sample, System};
use lagrangian_models::brick_rod::BrickRods;
use lagrangian_models::flexible::{
    CLAMPED_FREE_BETA_L, FlexibleBrickRods1, FlexibleBrickRods2, FlexibleBrickRods3,
    FlexibleBrickRods4, FlexibleBrickRods5, FlexibleBrickRods6, FlexibleParams, bending_energy,
    tip_deflections,
};

use super::scenario::{Flexible, Scenario};
use super::{AppError, BuiltProfile, Job, MAX_PLOT_ROWS};

/// The flexible runs' profile kinds, in the order run.
pub const KINDS: [&str; 2] = ["bang-coast-bang", "swing-free"];
/// The flexible figure's file-name suffix: `{stem}-{FIGURE}.png` and `.svg`.
pub const FIGURE: &str = "flexible-tip-deflection";
/// The counterpart bang-coast-bang's burn, as a fraction of the swing-free
/// burn.
pub const COUNTERPART_BURN: f64 = 0.7;
/// The largest peak tip deflection, as a fraction of the rod length, the
/// summary takes the flexible model at its word for: the assumed modes are
/// those of small deflections (w ≪ l, the foreshortening and the rod's
/// axial stretch left out), so past 10 % of l its figures describe no rod,
/// and the summary and stderr say so.
pub const SMALL_DEFLECTION_RATIO: f64 = 0.1;

/// The flexible files of `job`, in the order written.
pub(super) fn output_names(job: &Job) -> Vec<String> {
    let mut names: Vec<String> = KINDS
        .iter()
        .map(|kind| format!("{}-flexible-{kind}.csv", job.name))
        .collect();
    names.push(format!("{}-{FIGURE}.png", job.name));
    names.push(format!("{}-{FIGURE}.svg", job.name));
    names
}

/// The two profiles of the flexible runs (bang-coast-bang, swing-free): the
/// scenario's `built` one and its counterpart.
pub fn profiles(job: &Job, built: &BuiltProfile) -> Result<[BuiltProfile; 2], AppError> {
    let p = job.scenario.parameters;
    let input = &built.input;
    let thrust = input.thrust();
    let error = |source| AppError::Profile {
        scenario: job.label.clone(),
        field: "flexible".into(),
        source,
    };
    if built.kind == "swing-free" {
        // The same distance: burn (burn + coast) is the swing-free one's.
        let burn = COUNTERPART_BURN * input.burn();
        let coast = input.burn() * (input.burn() + input.coast()) / burn - burn;
        let bang = BangCoastBang::new(thrust, burn, coast)
            .and_then(|b| b.starting_at(input.start()))
            .map_err(error)?;
        let bang = BuiltProfile {
            input: bang,
            kind: "bang-coast-bang",
            period: None,
        };
        Ok([bang, built.clone()])
    } else {
        let profile = SwingFree::builder::<3>(thrust)
            .start(input.start())
            .coast(input.coast())
            .build(&BrickRods::from(p))
            .map_err(error)?;
        let swing_free = BuiltProfile {
            input: *profile.profile(),
            kind: "swing-free",
            period: Some(profile.period()),
        };
        Ok([built.clone(), swing_free])
    }
}

/// One flexible run: the figures of the summary and the rows kept for the
/// plot.
#[derive(Debug, Clone, PartialEq)]
pub struct FlexibleRun {
    /// `bang-coast-bang` or `swing-free`.
    pub kind: &'static str,
    /// Thrust per thruster (N), burn (s), coast (s).
    pub thrust: f64,
    /// Duration of each burn (s).
    pub burn: f64,
    /// Coast between the burns (s).
    pub coast: f64,
    /// End of the second burn (s).
    pub maneuver_end: f64,
    /// Residual swing max |θ1|, |θ2| after the maneuver, flexible rods (rad).
    pub residual_swing: Option<f64>,
    /// The same for the rigid model under the same profile (rad).
    pub rigid_residual_swing: Option<f64>,
    /// Residual tip vibration after the maneuver (m), see the module docs.
    pub residual_tip_vibration: Option<f64>,
    /// Largest |w(l)| of either rod over the run (m).
    pub peak_tip_deflection: f64,
    /// Largest bending energy over the run (J).
    pub peak_bending_energy: f64,
    /// Largest |θ_flexible − θ_rigid| over the run (rad).
    pub max_angle_difference: f64,
    /// Largest |E − E(0) − W| (J), the bending energy in E.
    pub max_energy_balance: f64,
    /// Largest |E − E(0)| (J).
    pub max_energy_change: f64,
    /// Solver statistics of the flexible run.
    pub stats: Stats,
    /// Sample times kept for the plot.
    pub t: Vec<f64>,
    /// w1(l) and w2(l) at the kept times (m).
    pub tip: [Vec<f64>; 2],
    /// θ1 flexible − θ1 rigid at the kept times (rad).
    pub angle_difference: Vec<f64>,
}

/// Runs the flexible rods of `flexible` under `profile`, streaming rows to
/// `csv`.
pub fn run(
    label: &str,
    scenario: &Scenario,
    flexible: &Flexible,
    profile: &BuiltProfile,
    csv: &Path,
) -> Result<FlexibleRun, AppError> {
    let p = flexible.params(&scenario.parameters);
    match flexible.modes {
        1 => run_modes::<FlexibleBrickRods1, 5>(label, scenario, p, profile, csv),
        2 => run_modes::<FlexibleBrickRods2, 7>(label, scenario, p, profile, csv),
        3 => run_modes::<FlexibleBrickRods3, 9>(label, scenario, p, profile, csv),
        4 => run_modes::<FlexibleBrickRods4, 11>(label, scenario, p, profile, csv),
        5 => run_modes::<FlexibleBrickRods5, 13>(label, scenario, p, profile, csv),
        6 => run_modes::<FlexibleBrickRods6, 15>(label, scenario, p, profile, csv),
        n => unreachable!("the scenario checks modes = {n} is in 1..=6"),
    }
}

/// Appends `x` as the runtime's CSV writer does: shortest round trip, in
/// scientific notation outside 1e-5 … 1e16.
fn push_number(out: &mut String, x: f64) {
    use std::fmt::Write as _;
    let a = x.abs();
    let _ = if x == 0.0 || (1e-5..1e16).contains(&a) {
        write!(out, "{x}")
    } else {
        write!(out, "{x:e}")
    };
}

/// What the flexible sink reports when the rigid run stopped early.
#[derive(Debug)]
struct RigidStopped;

impl fmt::Display for RigidStopped {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("the rigid model's run stopped early")
    }
}

impl std::error::Error for RigidStopped {}

fn run_modes<S, const D: usize>(
    label: &str,
    scenario: &Scenario,
    p: FlexibleParams,
    profile: &BuiltProfile,
    csv: &Path,
) -> Result<FlexibleRun, AppError>
where
    S: System<D, 2> + From<FlexibleParams>,
{
    let model = "flexible";
    let sim_error = |model: &'static str, e: RunError| AppError::Simulation {
        scenario: label.to_owned(),
        model,
        source: e.error,
        stats: Some(e.stats),
    };
    let io_error = |source| AppError::Io {
        action: "write",
        path: csv.to_path_buf(),
        source,
    };
    let simulation = &scenario.simulation;
    let solver = simulation.solver().map_err(|source| AppError::Simulation {
        scenario: label.to_owned(),
        model,
        source,
        stats: None,
    })?;
    let input = &profile.input;
    let system = S::from(p);
    let rigid = BrickRods::from(scenario.parameters);
    let (q3, v3) = (scenario.initial.q(), scenario.initial.v());
    let q0 = SVector::<f64, D>::from_fn(|i, _| if i < 3 { q3[i] } else { 0.0 });
    let v0 = SVector::<f64, D>::from_fn(|i, _| if i < 3 { v3[i] } else { 0.0 });
    let expected = simulation.output_rows();
    let stride = expected.div_ceil(MAX_PLOT_ROWS).max(1);
    let end = input.end();

    let mut file = std::io::BufWriter::new(std::fs::File::create(csv).map_err(io_error)?);
    let mut line = String::from("t");
    for name in S::COORDINATES {
        line.push(',');
        line.push_str(name);
    }
    for name in S::COORDINATES {
        line.push_str(&format!(",{name}_dot"));
    }
    line.push_str(
        ",f1,f2,kinetic,potential,bending,energy,input_power,energy_balance,\
         tip1,tip2,theta1_rigid,theta2_rigid\n",
    );
    file.write_all(line.as_bytes()).map_err(io_error)?;

    let mut rows = RowBuilder::new(&system, input);
    let mut run = FlexibleRun {
        kind: profile.kind,
        thrust: input.thrust(),
        burn: input.burn(),
        coast: input.coast(),
        maneuver_end: end,
        residual_swing: None,
        rigid_residual_swing: None,
        residual_tip_vibration: None,
        peak_tip_deflection: 0.0,
        peak_bending_energy: 0.0,
        max_angle_difference: 0.0,
        max_energy_balance: 0.0,
        max_energy_change: 0.0,
        stats: Stats::default(),
        t: Vec::new(),
        tip: [Vec::new(), Vec::new()],
        angle_difference: Vec::new(),
    };
    let mut after = (
        0u64,
        0.0_f64,
        0.0_f64,
        [(f64::INFINITY, f64::NEG_INFINITY); 2],
    );
    let mut e0 = None;
    let mut samples = 0u64;
    let mut last_kept = None;

    let (flex_result, rigid_result) = std::thread::scope(|scope| {
        let (tx, rx) = std::sync::mpsc::sync_channel::<Sample<3>>(1024);
        let solver_ref = &solver;
        let rigid = &rigid;
        let handle = scope.spawn(move || {
            let send = |s: &Sample<3>| tx.send(*s).map_err(|_| "the flexible model's run ended");
            solver_ref.solve(rigid, input, Vector3::from(q3), Vector3::from(v3), send)
        });
        let result = solver.solve(&system, input, q0, v0, |s: &Sample<D>| {
            let Ok(r) = rx.recv() else {
                return Err(SinkError::from(RigidStopped));
            };
            let row = rows.row(s);
            let tips = tip_deflections(&s.q);
            let bending = bending_energy(&p, &s.q);
            let e0 = *e0.get_or_insert(row.energy);
            run.max_energy_balance = run.max_energy_balance.max(row.energy_balance.abs());
            run.max_energy_change = run.max_energy_change.max((row.energy - e0).abs());
            run.peak_bending_energy = run.peak_bending_energy.max(bending);
            run.peak_tip_deflection = run
                .peak_tip_deflection
                .max(tips[0].abs())
                .max(tips[1].abs());
            let difference = [s.q[1] - r.q[1], s.q[2] - r.q[2]];
            run.max_angle_difference = run
                .max_angle_difference
                .max(difference[0].abs())
                .max(difference[1].abs());
            if s.t >= end {
                after.0 += 1;
                after.1 = after.1.max(s.q[1].abs()).max(s.q[2].abs());
                after.2 = after.2.max(r.q[1].abs()).max(r.q[2].abs());
                for (range, w) in after.3.iter_mut().zip(tips) {
                    *range = (range.0.min(w), range.1.max(w));
                }
            }
            let mut line = String::with_capacity(64 * D);
            push_number(&mut line, s.t);
            let values =
                s.q.iter()
                    .chain(s.v.iter())
                    .chain(row.u.iter())
                    .chain([&row.kinetic, &row.potential, &bending, &row.energy])
                    .chain([&row.input_power, &row.energy_balance, &tips[0], &tips[1]])
                    .chain([&r.q[1], &r.q[2]]);
            for &x in values {
                line.push(',');
                push_number(&mut line, x);
            }
            line.push('\n');
            file.write_all(line.as_bytes()).map_err(SinkError::from)?;
            let kept = (s.t, tips, difference[0]);
            if samples.is_multiple_of(stride) {
                run.t.push(kept.0);
                run.tip[0].push(kept.1[0]);
                run.tip[1].push(kept.1[1]);
                run.angle_difference.push(kept.2);
                last_kept = None;
            } else {
                last_kept = Some(kept);
            }
            samples += 1;
            Ok(())
        });
        drop(rx);
        let rigid_result = handle.join().expect("the rigid run does not panic");
        (result, rigid_result)
    });
    let stopped_by_rigid = |e: &RunError| match &e.error {
        SimError::Sink { source, .. } => source.is::<RigidStopped>(),
        _ => false,
    };
    run.stats = match flex_result {
        Err(e) if stopped_by_rigid(&e) => {
            return Err(match rigid_result {
                Err(r) if !matches!(r.error, SimError::Sink { .. }) => sim_error("rigid", r),
                _ => sim_error(model, e),
            });
        }
        Err(e) => return Err(sim_error(model, e)),
        Ok(stats) => stats,
    };
    rigid_result.map_err(|e| sim_error("rigid", e))?;
    if let Some((t, tips, difference)) = last_kept {
        run.t.push(t);
        run.tip[0].push(tips[0]);
        run.tip[1].push(tips[1]);
        run.angle_difference.push(difference);
    }
    file.flush().map_err(io_error)?;
    if end < simulation.t_end && after.0 >= 2 {
        run.residual_swing = Some(after.1);
        run.rigid_residual_swing = Some(after.2);
        let half = |(lo, hi): (f64, f64)| 0.5 * (hi - lo);
        run.residual_tip_vibration = Some(half(after.3[0]).max(half(after.3[1])));
    }
    Ok(run)
}

/// The tip deflection (rod 1) and the angle difference to the rigid model
/// under both profiles.
pub(super) fn figure(job: &Job, runs: &[FlexibleRun]) -> Figure {
    let mut tip =
        Panel::new("Tip deflection w1(l) of rod 1, in the rod's frame").y_label("w1(l) [m]");
    let mut angle =
        Panel::new("Rod angle theta1, flexible - rigid (same rod mass)").y_label("dtheta1 [rad]");
    for run in runs {
        tip = tip.series(Series::new(run.kind, run.t.clone(), run.tip[0].clone()));
        angle = angle.series(Series::new(
            run.kind,
            run.t.clone(),
            run.angle_difference.clone(),
        ));
    }
    Figure::new(format!(
        "Brick-rod, {}: flexible rods under both profiles",
        job.name
    ))
    .panel(tip)
    .panel(angle)
}

/// The flexible part of the summary.
#[derive(Debug, Clone, PartialEq)]
pub struct FlexibleSummary {
    /// Assumed modes per rod.
    pub modes: usize,
    /// The material, as text.
    pub material: String,
    /// Rod mass ρ π r² l (kg), used by every model of the run.
    pub rod_mass: f64,
    /// Bending stiffness EI (N m²).
    pub bending_stiffness: f64,
    /// The first clamped-free Euler–Bernoulli frequency of a rod (Hz).
    pub first_frequency_hz: f64,
    /// The rod length (m), for [`FlexibleSummary::warnings`].
    pub rod_length: f64,
    /// One per profile: bang-coast-bang, swing-free.
    pub runs: Vec<FlexibleRun>,
}

impl FlexibleSummary {
    /// The summary of the flexible runs of `flexible`; its
    /// [`FlexibleSummary::warnings`] are also written to stderr.
    pub fn new(scenario: &Scenario, flexible: &Flexible, runs: Vec<FlexibleRun>) -> Self {
        let p = flexible.params(&scenario.parameters);
        let summary = FlexibleSummary {
            modes: flexible.modes,
            material: flexible.describe(),
            rod_mass: p.rod_mass(),
            bending_stiffness: p.bending_stiffness(),
            first_frequency_hz: p.euler_bernoulli_frequency(CLAMPED_FREE_BETA_L[0])
                / std::f64::consts::TAU,
            rod_length: p.l,
            runs,
        };
        for w in summary.warnings() {
            eprintln!("{w}");
        }
        summary
    }

    /// One warning per run whose peak tip deflection exceeds
    /// [`SMALL_DEFLECTION_RATIO`] of the rod length: the small-deflection
    /// model no longer holds there (`[flexible] youngs_modulus = 1.0` bends
    /// a 1 m rod by 106.7 m).
    pub fn warnings(&self) -> Vec<String> {
        self.runs
            .iter()
            .filter(|r| {
                r.peak_tip_deflection.is_nan()
                    || r.peak_tip_deflection > SMALL_DEFLECTION_RATIO * self.rod_length
            })
            .map(|r| {
                format!(
                    "warning: flexible {}: the peak tip deflection {:.3e} m is {:.3} times the \
                     rod length {} m, above the {} the small-deflection model holds to: its \
                     figures are not those of a real rod (stiffen the material or lower the \
                     thrust)",
                    r.kind,
                    r.peak_tip_deflection,
                    r.peak_tip_deflection / self.rod_length,
                    self.rod_length,
                    SMALL_DEFLECTION_RATIO
                )
            })
            .collect()
    }
}

impl fmt::Display for FlexibleSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (width, col) = (46, 22);
        let line = |f: &mut fmt::Formatter<'_>, label: &str, cells: Vec<String>| {
            write!(f, "{label:<width$}")?;
            for c in cells {
                write!(f, "{c:>col$}")?;
            }
            writeln!(f)
        };
        let each = |g: &dyn Fn(&FlexibleRun) -> String| -> Vec<String> {
            self.runs.iter().map(g).collect()
        };
        let e = |x: f64| format!("{x:.3e}");
        let opt = |x: Option<f64>| x.map_or("-".into(), e);
        writeln!(
            f,
            "\nFlexible rods: {} assumed modes per rod, {}",
            self.modes, self.material
        )?;
        writeln!(
            f,
            "rod mass rho pi r^2 l = {:.6} kg, used by every model above and below \
             (parameters.mr is not read); EI = {:.6e} N m^2; first clamped-free \
             frequency {:.4} Hz",
            self.rod_mass, self.bending_stiffness, self.first_frequency_hz
        )?;
        writeln!(f)?;
        line(f, "", each(&|r| format!("flexible {}", r.kind)))?;
        line(
            f,
            "  thrust per thruster [N]",
            each(&|r| format!("{}", r.thrust)),
        )?;
        line(f, "  burn [s]", each(&|r| format!("{:.6}", r.burn)))?;
        line(f, "  coast [s]", each(&|r| format!("{:.6}", r.coast)))?;
        line(
            f,
            "  maneuver end [s]",
            each(&|r| format!("{:.6}", r.maneuver_end)),
        )?;
        line(
            f,
            "residual swing, flexible [rad]",
            each(&|r| opt(r.residual_swing)),
        )?;
        line(
            f,
            "residual swing, rigid, same profile [rad]",
            each(&|r| opt(r.rigid_residual_swing)),
        )?;
        line(
            f,
            "residual tip vibration after end [m]",
            each(&|r| opt(r.residual_tip_vibration)),
        )?;
        line(
            f,
            "peak tip deflection |w(l)| [m]",
            each(&|r| e(r.peak_tip_deflection)),
        )?;
        line(
            f,
            "peak bending energy [J]",
            each(&|r| e(r.peak_bending_energy)),
        )?;
        line(
            f,
            "max |theta flexible - theta rigid| [rad]",
            each(&|r| e(r.max_angle_difference)),
        )?;
        line(
            f,
            "worst |E - E(0) - W|, bending in E [J]",
            each(&|r| e(r.max_energy_balance)),
        )?;
        line(
            f,
            "  against max |E - E(0)| [J]",
            each(&|r| e(r.max_energy_change)),
        )?;
        line(f, "steps, flexible", each(&|r| r.stats.steps.to_string()))?;
        line(
            f,
            "  rejected steps",
            each(&|r| r.stats.rejected_steps.to_string()),
        )?;
        line(
            f,
            "  right-hand-side evaluations",
            each(&|r| r.stats.rhs_evaluations.to_string()),
        )?;
        for w in self.warnings() {
            writeln!(f, "{w}")?;
        }
        Ok(())
    }
}
