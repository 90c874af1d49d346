//! Integration of a constrained system without drift, and its diagnostics.
//!
//! [`solve_projected`] integrates [`ConstrainedSystem`] (the constrained
//! accelerations) with any [`Method`] over segments of length
//! [`RunSettings::segment`] and, at the end of each, projects the state onto
//! φ = 0 and J q̇ + c = 0 ([`project`]), then restarts the integrator from
//! the projected state (an adaptive method from the step size it was
//! taking, so the restart costs one right-hand side more than a first-same-
//! as-last step would). The integrator module itself is untouched: the
//! restart is the per-step hook, taken every segment. With a fixed-step
//! method and `segment` equal to its step, the projection follows every
//! step.
//!
//! Each segment end is a [`ConstrainedRow`]: the state, the energy balance
//! E − E₀ − W, max |φᵢ| and max |(J q̇ + c)ᵢ| after the projection, the drift
//! it removed, the multipliers λ and the reaction forces Q_c = −Jᵀ λ.

use std::io::Write;
use std::path::Path;

use nalgebra::SVector;

use super::project::{Projection, ProjectionError, max_abs, project};
use super::{Constrained, ConstrainedSystem};
use crate::input::Input;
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
    /// The projection (and output) interval; the last one ends at `t_end`.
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
    /// Work of the generalized forces since the start.
    pub work: f64,
    /// E = T + V.
    pub energy: f64,
    /// E − E₀ − W.
    pub energy_balance: f64,
    /// max |φᵢ| over the holonomic constraints.
    pub position_residual: f64,
    /// max |(J q̇ + c)ᵢ| over all constraints.
    pub velocity_residual: f64,
    /// max |φᵢ| before the projection: the drift of the segment.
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
    /// The integrator's counters, summed over the segments.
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
/// projection after every segment.
///
/// [`ConstrainedSystem`] (the constrained accelerations) is integrated with
/// `settings.method` over segments of length [`RunSettings::segment`]; at
/// the end of each the state is projected onto φ = 0 and J q̇ + c = 0
/// ([`super::project`]) and the integrator restarts from the projected
/// state (an adaptive method from the step size it was taking, so a restart
/// costs one right-hand side more than a first-same-as-last step would).
/// With a fixed-step method and `segment` equal to its step, the projection
/// follows every step. The integrator module is untouched: this restart is
/// the per-step hook.
///
/// Each segment end is a [`ConstrainedRow`]: the state, the energy balance
/// E − E₀ − W, max |φᵢ| and max |(J q̇ + c)ᵢ| after the projection, the
/// drift it removed, the multipliers λ and the reaction forces Q_c = −Jᵀ λ.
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
    let mut stats = Stats::default();
    let (mut q, mut v, mut work) = (start.q, start.v, 0.0);
    let mut method = method;
    for k in 1..=intervals {
        let ta = t0 + (k - 1) as f64 * segment;
        let tb = if k == intervals {
            t_end
        } else {
            t0 + k as f64 * segment
        };
        let solver = Solver::builder()
            .method(method)
            .t_span(ta, tb)
            .output_times(vec![tb])
            .build()
            .map_err(|error| RunError {
                error,
                stats: Stats::default(),
            })?;
        let mut end = None;
        let seg = solver.solve_with_stats(&adapter, input, q, v, |s: &crate::Sample<N>| {
            end = Some(*s);
            Ok::<(), std::convert::Infallible>(())
        })?;
        stats.steps += seg.steps;
        stats.rejected_steps += seg.rejected_steps;
        stats.rhs_evaluations += seg.rhs_evaluations;
        stats.implicit_iterations += seg.implicit_iterations;
        stats.outputs += 1;
        let end = end.expect("the solver emits t_end");
        // An adaptive method restarts from the step it was taking.
        if let Method::Dopri5 { initial_step, .. } | Method::Radau5 { initial_step, .. } =
            &mut method
            && seg.steps > 0
        {
            *initial_step = Some((tb - ta) / seg.steps as f64);
        }
        let p = project(system, tb, &end.q, &end.v, &projection)?;
        (q, v, work) = (p.q, p.v, work + end.work);
        rows.push(row(system, input, (tb, q, v, work), p.drift, Some(e0))?);
    }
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
