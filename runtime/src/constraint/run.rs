//! Integration of a constrained system without drift, and its diagnostics.
//!
//! [`solve_projected`] integrates [`ConstrainedSystem`] (the constrained
//! accelerations) with any [`Method`] one step at a time on the runtime's
//! stepper and, after every accepted step, projects the state onto φ = 0
//! and J q̇ + c = 0 ([`project`]) and puts it back
//! ([`Stepper::set_state`](crate::integrate::stepper::Stepper::set_state)).
//!
//! A row is written every [`RunSettings::segment`]: a [`ConstrainedRow`],
//! the state, the energy balance E − E₀ − W (W with the constraint forces'
//! work where they do any, see [`ConstrainedSystem`]), max |φᵢ| and max |(J q̇ + c)ᵢ|
//! after the projection, the largest drift a step left since the last row,
//! the multipliers λ and the reaction forces Q_c = −Jᵀ λ.

use std::io::Write;
use std::path::Path;

use nalgebra::SVector;

use super::project::{Projection, ProjectionError, max_abs, project};
use super::{Constrained, ConstrainedSystem};
use crate::input::Input;
use crate::integrate::stepper::StopReason;
use crate::integrate::{Method, RunError, Solver, Stats};
use crate::{MassMatrixError, System};

/// How [`solve_projected`] runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunSettings {
    /// The integrator.
    pub method: Method,
    /// Start time.
    pub t0: f64,
    /// End time.
    pub t_end: f64,
    /// The output interval: a row every `segment`, the last at `t_end`
    /// (the projection follows every step).
    pub segment: f64,
    /// The projection's settings.
    pub projection: Projection,
}

/// One output of a constrained run, after the projection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstrainedRow<const N: usize, const C: usize> {
    /// Time.
    pub t: f64,
    /// q.
    pub q: SVector<f64, N>,
    /// q̇.
    pub v: SVector<f64, N>,
    /// Work since the start of the generalized forces and, unless the
    /// constraints are [`WORKLESS`](Constrained::WORKLESS) (a driven
    /// constraint is not), of the constraint forces.
    pub work: f64,
    /// E = T + V.
    pub energy: f64,
    /// E − E₀ − W.
    pub energy_balance: f64,
    /// max |φᵢ| over the holonomic constraints.
    pub position_residual: f64,
    /// max |(J q̇ + c)ᵢ| over all constraints.
    pub velocity_residual: f64,
    /// The largest max |φᵢ| a step left (before its projection) since the
    /// previous row.
    pub drift: f64,
    /// λ.
    pub multipliers: SVector<f64, C>,
    /// Q_c = −Jᵀ λ.
    pub reactions: SVector<f64, N>,
}

/// A finished constrained run.
#[derive(Debug, Clone, PartialEq)]
pub struct ProjectedRun<const N: usize, const C: usize> {
    /// One row at t0 and one per segment end.
    pub rows: Vec<ConstrainedRow<N, C>>,
    /// The integrator's counters (`outputs`: the rows after the first).
    pub stats: Stats,
}

impl<const N: usize, const C: usize> ProjectedRun<N, C> {
    /// The largest of `f` over the rows.
    pub fn max_of(&self, f: impl Fn(&ConstrainedRow<N, C>) -> f64) -> f64 {
        self.rows.iter().map(f).fold(0.0, f64::max)
    }
}

/// Why a constrained run stopped, with the time and the state.
#[derive(Debug, thiserror::Error)]
pub enum ConstrainedRunError {
    /// The integrator failed inside a segment (its error has the time and
    /// state; a rank-deficient J appears as
    /// [`MassMatrixError::ConstraintRankDeficient`]).
    #[error("{0}")]
    Integration(#[from] RunError),
    /// The settings are not valid.
    #[error("invalid constrained run: {0}")]
    Invalid(String),
    /// The projection failed.
    #[error("{0}")]
    Projection(#[from] ProjectionError),
    /// The multipliers of an output row could not be computed.
    #[error("the constrained motion failed at t = {t} s: {source} (state {state:?})")]
    Motion {
        /// Time.
        t: f64,
        /// q then q̇.
        state: Vec<f64>,
        /// What the solve reported.
        source: MassMatrixError,
    },
}

/// The row at (t, q, q̇) with work `work`.
fn row<S, I, const N: usize, const M: usize, const C: usize>(
    system: &S,
    input: &I,
    (t, q, v, work): (f64, SVector<f64, N>, SVector<f64, N>, f64),
    drift: f64,
    e0: Option<f64>,
) -> Result<ConstrainedRow<N, C>, ConstrainedRunError>
where
    S: Constrained<N, M, C> + ?Sized,
    I: Input<N, M> + ?Sized,
{
    let u = input.input(t, &q, &v);
    let motion =
        system
            .constrained_motion(t, &q, &v, &u)
            .map_err(|source| ConstrainedRunError::Motion {
                t,
                state: q.iter().chain(v.iter()).copied().collect(),
                source,
            })?;
    let energy = system.kinetic_energy(t, &q, &v) + system.potential_energy(t, &q);
    Ok(ConstrainedRow {
        t,
        q,
        v,
        work,
        energy,
        energy_balance: energy - e0.unwrap_or(energy) - work,
        position_residual: max_abs(&system.constraint_residual(t, &q), S::HOLONOMIC),
        velocity_residual: max_abs(&system.velocity_residual(t, &q, &v), C),
        drift,
        multipliers: motion.multipliers,
        reactions: motion.reactions,
    })
}

/// Integrates `system` from (q0, q̇0), which must satisfy the constraints
/// (see [`super::assemble`]; a start off them is projected first), with a
/// projection after every accepted step.
///
/// [`ConstrainedSystem`] (the constrained accelerations) is integrated with
/// `settings.method` by the runtime's [`Stepper`](crate::integrate::stepper::Stepper);
/// after every accepted step the state is projected onto φ = 0 and
/// J q̇ + c = 0 ([`super::project`]) and, where the step left a residual
/// above the projection's tolerance, put back with
/// [`Stepper::set_state`](crate::integrate::stepper::Stepper::set_state)
/// (which costs the next step one right-hand side: the first-same-as-last
/// stage is dropped). A row is written every [`RunSettings::segment`] and at
/// `t_end`, from the step's dense output at that time, projected too.
///
/// Each row is a [`ConstrainedRow`]: the state, the energy balance
/// E − E₀ − W, max |φᵢ| and max |(J q̇ + c)ᵢ| after the projection, the
/// largest drift a step left since the last row, the multipliers λ and the
/// reaction forces Q_c = −Jᵀ λ.
pub fn solve_projected<S, I, const N: usize, const M: usize, const C: usize>(
    system: &S,
    input: &I,
    q0: SVector<f64, N>,
    v0: SVector<f64, N>,
    settings: &RunSettings,
) -> Result<ProjectedRun<N, C>, ConstrainedRunError>
where
    S: Constrained<N, M, C> + ?Sized,
    I: Input<N, M> + ?Sized,
{
    let RunSettings {
        method,
        t0,
        t_end,
        segment,
        projection,
    } = *settings;
    if !(segment > 0.0 && segment.is_finite() && t0.is_finite() && t_end > t0) {
        return Err(ConstrainedRunError::Invalid(format!(
            "need t0 < t_end and a positive segment (t0 = {t0}, t_end = {t_end}, segment = {segment})"
        )));
    }
    let intervals = ((t_end - t0) / segment).ceil();
    if intervals > 1e9 {
        return Err(ConstrainedRunError::Invalid(format!(
            "{intervals} segments: at most 1e9"
        )));
    }
    let intervals = intervals as u64;
    let row_time = |k: u64| {
        if k == intervals {
            t_end
        } else {
            t0 + k as f64 * segment
        }
    };
    let adapter = ConstrainedSystem::<S, C>::new(system);
    let start = project(system, t0, &q0, &v0, &projection)?;
    let first = row(
        system,
        input,
        (t0, start.q, start.v, 0.0),
        start.drift,
        None,
    )?;
    let e0 = first.energy;
    let mut rows = vec![first];
    let solver = Solver::builder()
        .method(method)
        .t_span(t0, t_end)
        .build()
        .map_err(|error| RunError {
            error,
            stats: Box::default(),
        })?;
    let fail = |stepper_stats: Stats| {
        move |error| RunError {
            error,
            stats: Box::new(stepper_stats),
        }
    };
    let mut stepper = solver
        .stepper(&adapter, input, start.q, start.v)
        .map_err(fail(Stats::default()))?;
    let mut next = 1;
    let mut drift = 0.0f64;
    while next <= intervals {
        let reason = stepper.step().map_err(|e| fail(stepper.stats())(e))?;
        let t = stepper.t();
        // Rows due within this step, from its dense output (before the
        // projection at its end), each projected.
        while next <= intervals && row_time(next) <= t {
            let tr = row_time(next);
            let s = if tr == t {
                stepper.state()
            } else {
                stepper
                    .interpolate(tr)
                    .map_err(|e| fail(stepper.stats())(e))?
            };
            let p = project(system, tr, &s.q, &s.v, &projection)?;
            drift = drift.max(p.drift);
            rows.push(row(system, input, (tr, p.q, p.v, s.work), drift, Some(e0))?);
            drift = 0.0;
            next += 1;
        }
        let end = stepper.state();
        let p = project(system, t, &end.q, &end.v, &projection)?;
        drift = drift.max(p.drift);
        if p.drift > projection.position_tolerance
            || p.velocity_drift > projection.position_tolerance
        {
            stepper
                .set_state(p.q, p.v)
                .map_err(|e| fail(stepper.stats())(e))?;
        }
        if matches!(reason, StopReason::End | StopReason::Terminal) {
            break;
        }
    }
    let mut stats = stepper.stats();
    stats.outputs = rows.len() as u64 - 1;
    Ok(ProjectedRun { rows, stats })
}

/// Writes the rows of a constrained run as CSV: t, q, q̇ (`name_dot`), work,
/// energy, energy_balance, position_residual, velocity_residual, drift,
/// `lambda[i]`, `reaction_{name}`; written to `path.tmp` and renamed.
pub fn write_csv<S, const N: usize, const M: usize, const C: usize>(
    path: impl AsRef<Path>,
    rows: &[ConstrainedRow<N, C>],
) -> std::io::Result<()>
where
    S: System<N, M> + ?Sized,
{
    let path = path.as_ref();
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = std::path::PathBuf::from(tmp);
    let mut out = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
    let mut header = vec!["t".to_string()];
    header.extend(S::COORDINATES.iter().map(|c| c.to_string()));
    header.extend(S::COORDINATES.iter().map(|c| format!("{c}_dot")));
    header.extend(
        [
            "work",
            "energy",
            "energy_balance",
            "position_residual",
            "velocity_residual",
            "drift",
        ]
        .map(String::from),
    );
    header.extend((0..C).map(|i| format!("lambda[{i}]")));
    header.extend(S::COORDINATES.iter().map(|c| format!("reaction_{c}")));
    // Names with a comma or quote are quoted.
    let quoted: Vec<String> = header
        .iter()
        .map(|h| {
            if h.contains([',', '"']) {
                format!("\"{}\"", h.replace('"', "\"\""))
            } else {
                h.clone()
            }
        })
        .collect();
    writeln!(out, "{}", quoted.join(","))?;
    for r in rows {
        let mut fields = vec![r.t];
        fields.extend(r.q.iter());
        fields.extend(r.v.iter());
        fields.extend([
            r.work,
            r.energy,
            r.energy_balance,
            r.position_residual,
            r.velocity_residual,
            r.drift,
        ]);
        fields.extend(r.multipliers.iter());
        fields.extend(r.reactions.iter());
        let line: Vec<String> = fields.iter().map(|x| format!("{x:e}")).collect();
        writeln!(out, "{}", line.join(","))?;
    }
    out.into_inner().map_err(|e| e.into_error())?.sync_all()?;
    std::fs::rename(&tmp, path)
}
