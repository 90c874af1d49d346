//! The summary's figures (defined in the [module documentation](super)),
//! accumulated row by row, and the table the job prints.

use std::fmt;
use std::path::PathBuf;

use lagrangian::nalgebra::{Vector2, Vector3};
use lagrangian::runtime::integrate::Method;
use lagrangian::runtime::{input::BangCoastBang, integrate::Stats, trajectory::Row};
use lagrangian::runtime::{linearize::linearize, modal::ModeKind};
use lagrangian_models::brick_rod::{BrickRodParams, BrickRods};

use super::scenario::Simulation;
use super::{BuiltProfile, Job, ModelError, Runs};

/// The summary's figures of the generated model's run, accumulated row by row
/// (see the module documentation for their definitions).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct RowStats {
    maneuver_end: f64,
    /// (coast begin, brake) and (end, ∞): the phases without thrust.
    quiet: [(f64, f64); 2],
    first: Option<Row<3, 2>>,
    last: Option<Row<3, 2>>,
    /// Samples at t ≥ maneuver end, their largest angle, the trapezoid
    /// integral of ẋ over them, and the first one's time.
    after: u64,
    after_swing: f64,
    after_x_dot_integral: f64,
    after_t0: f64,
    peak_angle: (f64, f64),
    max_energy_change: f64,
    max_energy_balance: f64,
    momentum_scale: f64,
    /// Per quiet phase: samples, the first p_x, the largest change from it.
    quiet_momentum: [(u64, f64, f64); 2],
}

impl RowStats {
    pub(super) fn new(input: &BangCoastBang<2>) -> Self {
        let [_, coast_begin, brake, end] = input.phase_times();
        RowStats {
            maneuver_end: input.end(),
            quiet: [(coast_begin, brake), (end, f64::INFINITY)],
            first: None,
            last: None,
            after: 0,
            after_swing: 0.0,
            after_x_dot_integral: 0.0,
            after_t0: 0.0,
            peak_angle: (0.0, 0.0),
            max_energy_change: 0.0,
            max_energy_balance: 0.0,
            momentum_scale: 0.0,
            quiet_momentum: [(0, 0.0, 0.0); 2],
        }
    }

    fn angle(r: &Row<3, 2>) -> f64 {
        r.q[1].abs().max(r.q[2].abs())
    }

    pub(super) fn push(&mut self, r: &Row<3, 2>) {
        let e0 = self.first.get_or_insert(*r).energy;
        if r.t >= self.maneuver_end {
            match (self.after, &self.last) {
                (0, _) => self.after_t0 = r.t,
                (_, Some(prev)) => {
                    self.after_x_dot_integral += 0.5 * (prev.v[0] + r.v[0]) * (r.t - prev.t);
                }
                (_, None) => {}
            }
            self.after += 1;
            self.after_swing = self.after_swing.max(Self::angle(r));
        }
        let angle = Self::angle(r);
        if angle > self.peak_angle.0 {
            self.peak_angle = (angle, r.t);
        }
        self.max_energy_change = self.max_energy_change.max((r.energy - e0).abs());
        self.max_energy_balance = self.max_energy_balance.max(r.energy_balance.abs());
        self.momentum_scale = self.momentum_scale.max(r.momenta[0].abs());
        for (&(from, to), (n, p0, change)) in self.quiet.iter().zip(&mut self.quiet_momentum) {
            if r.t >= from && r.t <= to {
                if *n == 0 {
                    *p0 = r.momenta[0];
                }
                *n += 1;
                *change = change.max((r.momenta[0] - *p0).abs());
            }
        }
        self.last = Some(*r);
    }
}

/// The figures of one profile, in the order they are summarized.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileSummary {
    /// The job's name.
    pub name: String,
    /// `bang-coast-bang` or `swing-free`.
    pub kind: &'static str,
    /// Thrust of each thruster (N).
    pub thrust: f64,
    /// Duration of each burn (s).
    pub burn: f64,
    /// Coast between the burns (s).
    pub coast: f64,
    /// Start of the first burn (s).
    pub start: f64,
    /// End of the second burn (s).
    pub maneuver_end: f64,
    /// For swing-free, the period the burn is built on (s).
    pub period: Option<f64>,
    /// The integrator, as text.
    pub integrator: String,
    /// End time (s).
    pub t_end: f64,
    /// Brick position at t_end (m).
    pub final_x: f64,
    /// Residual swing: max |θ1|, |θ2| over the samples after the maneuver (rad);
    /// `None` when the maneuver ends at or after t_end.
    pub residual_swing: Option<f64>,
    /// Energy left in the swing at t_end, E − V(rest) − p_x²/(2 m_total) (J),
    /// when the maneuver has ended.
    pub swing_energy: Option<f64>,
    /// Mean ẋ over the time after the maneuver (m/s).
    pub drift_velocity: Option<f64>,
    /// Centre-of-mass velocity p_x / (mb + 2 mr) at t_end (m/s).
    pub com_velocity: f64,
    /// Largest |θ1|, |θ2| over the run (rad).
    pub peak_angle: f64,
    /// Time of the peak angle (s).
    pub peak_angle_t: f64,
    /// Largest |E(t) − E(0) − W(t)| over the samples (J).
    pub max_energy_balance: f64,
    /// Largest |E(t) − E(0)| over the samples (J): the scale of the balance.
    pub max_energy_change: f64,
    /// Largest change of p_x within a phase without thrust, relative to
    /// max |p_x|; `None` when there is no such phase or p_x stays 0.
    pub momentum_drift: Option<f64>,
    /// Generated against hand-written.
    pub hand_written: ModelError,
    /// Generated against Newton–Euler.
    pub newton_euler: ModelError,
    /// Solver statistics: generated, hand-written, Newton–Euler.
    pub stats: [Stats; 3],
}

impl ProfileSummary {
    /// The summary of one profile's runs, from the figures accumulated over
    /// every output sample.
    pub fn new(job: &Job, profile: &BuiltProfile, runs: &Runs) -> Self {
        let p = job.scenario.parameters;
        let input = &profile.input;
        let s = &runs.row_stats;
        let t_end = job.scenario.simulation.t_end;
        let maneuver_end = input.end();
        let total_mass = p.mb + 2.0 * p.mr;
        let last = s
            .last
            .expect("a run has at least its first and last sample");

        let ended = maneuver_end < t_end && s.after >= 2;
        let residual_swing = ended.then_some(s.after_swing);
        let v_rest = BrickRods::from(p).potential_energy(0.0, &Vector3::zeros());
        let swing_energy =
            ended.then(|| last.energy - v_rest - last.momenta[0].powi(2) / (2.0 * total_mass));
        let drift_velocity = ended.then(|| s.after_x_dot_integral / (last.t - s.after_t0));
        let mut drift: Option<f64> = None;
        for (&(from, to), &(n, _, change)) in s.quiet.iter().zip(&s.quiet_momentum) {
            if to > from && n >= 2 && s.momentum_scale > 0.0 {
                drift = Some(drift.unwrap_or(0.0).max(change / s.momentum_scale));
            }
        }

        ProfileSummary {
            name: job.name.clone(),
            kind: profile.kind,
            thrust: input.thrust(),
            burn: input.burn(),
            coast: input.coast(),
            start: input.start(),
            maneuver_end,
            period: profile.period,
            integrator: describe_integrator(&job.scenario.simulation),
            t_end,
            final_x: last.q[0],
            residual_swing,
            swing_energy,
            drift_velocity,
            com_velocity: last.momenta[0] / total_mass,
            peak_angle: s.peak_angle.0,
            peak_angle_t: s.peak_angle.1,
            max_energy_balance: s.max_energy_balance,
            max_energy_change: s.max_energy_change,
            momentum_drift: drift,
            hand_written: runs.hand_written.max(),
            newton_euler: runs.newton_euler.max(),
            stats: runs.stats,
        }
    }
}

fn describe_integrator(s: &Simulation) -> String {
    match s.method {
        Method::Dopri5 { rtol, atol, .. } => format!("DOPRI5 {rtol:e}/{atol:e}"),
        Method::Radau5 { rtol, atol, .. } => format!("Radau IIA 5 {rtol:e}/{atol:e}"),
        Method::Rk4 { dt } => format!("RK4 dt {dt} s"),
        Method::GaussLegendre { dt } => format!("Gauss-Legendre dt {dt} s"),
    }
}

/// The swinging modes of the generated model at rest.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Periods {
    /// Period of the symmetric mode θ1 = θ2, coupled to the brick (s).
    pub symmetric: f64,
    /// Period of the antisymmetric mode θ1 = −θ2, brick still (s).
    pub antisymmetric: f64,
}

/// The periods of the two swinging modes from the runtime's modal analysis of
/// the generated model linearized at rest; `None` if the analysis does not
/// find two oscillatory modes (for instance with g = 0).
pub fn periods(p: &BrickRodParams) -> Option<Periods> {
    let lin = linearize(
        &BrickRods::from(*p),
        0.0,
        &Vector3::zeros(),
        &Vector3::zeros(),
        &Vector2::zeros(),
    )
    .ok()?;
    let modes = lin.modes().ok()?;
    let mut symmetric = None;
    let mut antisymmetric = None;
    for m in modes
        .modes
        .iter()
        .filter(|m| m.kind == ModeKind::Oscillatory)
    {
        // Shape (x, θ1, θ2): symmetric has θ1 = θ2, antisymmetric θ1 = −θ2.
        let (a, b) = (m.shape[1], m.shape[2]);
        if (a - b).abs() < 1e-6 * (a.abs() + b.abs()) {
            symmetric = m.period();
        } else if (a + b).abs() < 1e-6 * (a.abs() + b.abs()) {
            antisymmetric = m.period();
        }
    }
    Some(Periods {
        symmetric: symmetric?,
        antisymmetric: antisymmetric?,
    })
}

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// One per profile, in the order run.
    pub profiles: Vec<ProfileSummary>,
    /// Periods of the default parameters' modes, when they exist.
    pub periods: Option<Periods>,
    /// The flexible rods' runs, with a `[flexible]` table.
    pub flexible: Option<super::flexible::FlexibleSummary>,
    /// The files written, in the output directory.
    pub files: Vec<PathBuf>,
}

impl Summary {
    /// Residual swing of the first profile divided by that of the second (the
    /// default run: bang-coast-bang over swing-free).
    pub fn swing_ratio(&self) -> Option<f64> {
        match self.profiles.as_slice() {
            [a, b] => Some(a.residual_swing? / b.residual_swing?),
            _ => None,
        }
    }
}

impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let width = 46;
        let col = 22;
        let line = |f: &mut fmt::Formatter<'_>, label: &str, cells: Vec<String>| {
            write!(f, "{label:<width$}")?;
            for c in cells {
                write!(f, "{c:>col$}")?;
            }
            writeln!(f)
        };
        let each = |g: &dyn Fn(&ProfileSummary) -> String| -> Vec<String> {
            self.profiles.iter().map(g).collect()
        };
        let opt = |x: Option<f64>, fmt: &dyn Fn(f64) -> String| x.map_or("-".into(), fmt);
        let e = |x: f64| format!("{x:.3e}");
        let d = |x: f64| format!("{x:.6}");

        writeln!(
            f,
            "Brick-rod job: generated model vs hand-written vs Newton-Euler"
        )?;
        if let Some(p) = &self.periods {
            writeln!(
                f,
                "modes at rest (generated model): symmetric period {:.6} s, antisymmetric {:.6} s",
                p.symmetric, p.antisymmetric
            )?;
        }
        writeln!(f)?;
        line(f, "", each(&|s| s.name.clone()))?;
        line(f, "profile", each(&|s| s.kind.to_string()))?;
        line(
            f,
            "  thrust per thruster [N]",
            each(&|s| format!("{}", s.thrust)),
        )?;
        line(f, "  burn [s]", each(&|s| d(s.burn)))?;
        line(
            f,
            "  burn / symmetric period",
            each(&|s| {
                opt(self.periods.map(|p| s.burn / p.symmetric), &|x| {
                    format!("{x:.4}")
                })
            }),
        )?;
        line(f, "  coast [s]", each(&|s| d(s.coast)))?;
        line(f, "  start [s]", each(&|s| d(s.start)))?;
        line(f, "  maneuver end [s]", each(&|s| d(s.maneuver_end)))?;
        line(
            f,
            "  integrator (DOPRI5 rtol/atol)",
            each(&|s| s.integrator.clone()),
        )?;
        line(f, "  t_end [s]", each(&|s| format!("{}", s.t_end)))?;
        line(
            f,
            "final displacement x(t_end) [m]",
            each(&|s| d(s.final_x)),
        )?;
        line(
            f,
            "residual swing max|theta| after end [rad]",
            each(&|s| opt(s.residual_swing, &e)),
        )?;
        line(
            f,
            "residual swing energy at t_end [J]",
            each(&|s| opt(s.swing_energy, &e)),
        )?;
        line(
            f,
            "drift velocity mean x_dot after end [m/s]",
            each(&|s| opt(s.drift_velocity, &e)),
        )?;
        line(
            f,
            "centre-of-mass velocity at t_end [m/s]",
            each(&|s| e(s.com_velocity)),
        )?;
        line(
            f,
            "peak angle max|theta| [rad]",
            each(&|s| format!("{:.5} @ {:.2} s", s.peak_angle, s.peak_angle_t)),
        )?;
        line(
            f,
            "worst |E - E(0) - W| [J]",
            each(&|s| e(s.max_energy_balance)),
        )?;
        line(
            f,
            "  against max |E - E(0)| [J]",
            each(&|s| e(s.max_energy_change)),
        )?;
        line(
            f,
            "momentum_x drift without thrust (relative)",
            each(&|s| opt(s.momentum_drift, &e)),
        )?;
        line(
            f,
            "max |dtheta| generated - hand-written [rad]",
            each(&|s| e(s.hand_written.theta)),
        )?;
        line(
            f,
            "max |dx| generated - hand-written [m]",
            each(&|s| e(s.hand_written.x)),
        )?;
        line(
            f,
            "max |dtheta| generated - Newton-Euler [rad]",
            each(&|s| e(s.newton_euler.theta)),
        )?;
        line(
            f,
            "max |dx| generated - Newton-Euler [m]",
            each(&|s| e(s.newton_euler.x)),
        )?;
        for (i, model) in ["generated", "hand-written", "Newton-Euler"]
            .iter()
            .enumerate()
        {
            line(
                f,
                &format!("steps / rejected / evaluations, {model}"),
                each(&|s| {
                    let st = s.stats[i];
                    format!(
                        "{} / {} / {}",
                        st.steps, st.rejected_steps, st.rhs_evaluations
                    )
                }),
            )?;
        }
        if let Some(ratio) = self.swing_ratio() {
            writeln!(
                f,
                "\nresidual swing {} / {}: {ratio:.1}x",
                self.profiles[0].name, self.profiles[1].name
            )?;
        }
        if let Some(flexible) = &self.flexible {
            write!(f, "{flexible}")?;
        }
        writeln!(f, "\nfiles:")?;
        for file in &self.files {
            writeln!(f, "  {}", file.display())?;
        }
        Ok(())
    }
}
