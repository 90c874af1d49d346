//! Trajectories: the integrators' [`Sample`]s enriched with inputs, energies,
//! power, the energy balance and momenta.
//!
//! A [`RowBuilder`] turns each sample into a [`Row`]; a [`Recorder`] collects
//! rows into a [`Trajectory`] and is usable as an integrator's sink:
//!
//! ```
//! use lagrangian_runtime::input::BangCoastBang;
//! use lagrangian_runtime::integrate::{Method, Solver};
//! use lagrangian_runtime::test_systems::HarmonicOscillator;
//! use lagrangian_runtime::trajectory::Recorder;
//! use nalgebra::SVector;
//!
//! let system = HarmonicOscillator { mass: 2.0, stiffness: 8.0 };
//! // 1 N for a second, a second of coasting, −1 N for a second.
//! let input = BangCoastBang::<1>::new(1.0, 1.0, 1.0)?;
//! let solver = Solver::builder()
//!     .method(Method::dopri5(1e-11, 1e-13))
//!     .t_span(0.0, 5.0)
//!     .output_dt(0.01)
//!     .build()?;
//! let mut recorder = Recorder::new(&system, &input);
//! let (q0, v0) = (SVector::<f64, 1>::new(0.1), SVector::<f64, 1>::zeros());
//! solver.solve(&system, &input, q0, v0, |s: &lagrangian_runtime::Sample<1>| recorder.record(s))?;
//! let trajectory = recorder.finish();
//! assert_eq!(trajectory.len(), 501);
//! // The push did work on the oscillator, and the balance E − E₀ − W stays at round-off.
//! assert!(trajectory.last().unwrap().work.abs() > 0.01);
//! assert!(trajectory.max_abs_energy_balance() < 1e-9);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! The energy balance of a row is E(t) − E(t₀) − (W(t) − W(t₀)), with E = T + V
//! and W = ∫ Q·q̇ dt the work carried in the sample, measured from the first
//! sample the builder saw. For an exact solution it is zero at every time.

use std::convert::Infallible;
use std::marker::PhantomData;

use nalgebra::SVector;

use crate::{Sample, System, input::Input};

/// One point of a trajectory with everything derived from it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Row<const N: usize, const M: usize> {
    /// Time.
    pub t: f64,
    /// Generalized coordinates q.
    pub q: SVector<f64, N>,
    /// Generalized velocities q̇.
    pub v: SVector<f64, N>,
    /// Inputs u(t, q, q̇).
    pub u: SVector<f64, M>,
    /// Kinetic energy T.
    pub kinetic: f64,
    /// Potential energy V.
    pub potential: f64,
    /// Total energy E = T + V.
    pub energy: f64,
    /// Input power Q·q̇.
    pub input_power: f64,
    /// Work ∫ Q·q̇ dt since the first row (as integrated with the state).
    pub work: f64,
    /// E(t) − E(t₀) − work: zero for an exact solution.
    pub energy_balance: f64,
    /// Generalized momenta p = ∂L/∂q̇.
    pub momenta: SVector<f64, N>,
}

/// Marks the dimensions of a [`RowBuilder`] without owning data.
type Dims<const N: usize, const M: usize> = PhantomData<fn() -> ([f64; N], [f64; M])>;

/// Turns samples into [`Row`]s for a system and input; the first sample sets
/// the energy and work reference of the balance.
pub struct RowBuilder<'a, S: ?Sized, I: ?Sized, const N: usize, const M: usize> {
    system: &'a S,
    input: &'a I,
    reference: Option<(f64, f64)>,
    _dims: Dims<N, M>,
}

impl<'a, S, I, const N: usize, const M: usize> RowBuilder<'a, S, I, N, M>
where
    S: System<N, M> + ?Sized,
    I: Input<N, M> + ?Sized,
{
    /// A builder with no reference yet: the next sample becomes t₀.
    pub fn new(system: &'a S, input: &'a I) -> Self {
        Self {
            system,
            input,
            reference: None,
            _dims: PhantomData,
        }
    }

    /// The reference (E(t₀), W(t₀)) of the balance, once a sample was seen.
    pub fn reference(&self) -> Option<(f64, f64)> {
        self.reference
    }

    /// The row for `sample`.
    pub fn row(&mut self, sample: &Sample<N>) -> Row<N, M> {
        let Sample { t, q, v, work } = *sample;
        let system = self.system;
        let u = self.input.input(t, &q, &v);
        let kinetic = system.kinetic_energy(t, &q, &v);
        let potential = system.potential_energy(t, &q);
        let energy = kinetic + potential;
        let (energy0, work0) = *self.reference.get_or_insert((energy, work));
        let work = work - work0;
        Row {
            t,
            q,
            v,
            u,
            kinetic,
            potential,
            energy,
            input_power: system.generalized_forces(t, &q, &v, &u).dot(&v),
            work,
            energy_balance: (energy - energy0) - work,
            momenta: system.momenta(t, &q, &v),
        }
    }
}

/// Smallest and largest value of a quantity over a trajectory, with when.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Extremes {
    /// Smallest value.
    pub min: f64,
    /// Time of the smallest value (the first, on ties).
    pub t_min: f64,
    /// Largest value.
    pub max: f64,
    /// Time of the largest value (the first, on ties).
    pub t_max: f64,
}

impl Extremes {
    /// Largest magnitude, max(|min|, |max|).
    pub fn max_abs(&self) -> f64 {
        self.min.abs().max(self.max.abs())
    }
}

/// A recorded solution: rows in time order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory<const N: usize, const M: usize> {
    /// The rows, in the order they were recorded.
    pub rows: Vec<Row<N, M>>,
}

impl<const N: usize, const M: usize> Trajectory<N, M> {
    /// An empty trajectory.
    pub fn new() -> Self {
        Self { rows: Vec::new() }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.rows.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Appends a row.
    pub fn push(&mut self, row: Row<N, M>) {
        self.rows.push(row);
    }

    /// The first row.
    pub fn first(&self) -> Option<&Row<N, M>> {
        self.rows.first()
    }

    /// The last row.
    pub fn last(&self) -> Option<&Row<N, M>> {
        self.rows.last()
    }

    /// The times.
    pub fn times(&self) -> Vec<f64> {
        self.column(|r| r.t)
    }

    /// One derived quantity per row, e.g. `column(|r| r.q[0])`.
    pub fn column(&self, f: impl Fn(&Row<N, M>) -> f64) -> Vec<f64> {
        self.rows.iter().map(f).collect()
    }

    /// Largest |energy balance| over the rows (0 when empty).
    pub fn max_abs_energy_balance(&self) -> f64 {
        self.rows
            .iter()
            .fold(0.0, |m, r| m.max(r.energy_balance.abs()))
    }

    /// Extremes of any quantity; `None` when empty. NaN values are skipped.
    pub fn extremes_of(&self, f: impl Fn(&Row<N, M>) -> f64) -> Option<Extremes> {
        let mut out: Option<Extremes> = None;
        for r in &self.rows {
            let x = f(r);
            if x.is_nan() {
                continue;
            }
            let e = out.get_or_insert(Extremes {
                min: x,
                t_min: r.t,
                max: x,
                t_max: r.t,
            });
            if x < e.min {
                (e.min, e.t_min) = (x, r.t);
            }
            if x > e.max {
                (e.max, e.t_max) = (x, r.t);
            }
        }
        out
    }

    /// Extremes of each coordinate q_i; `None` when empty.
    pub fn coordinate_extremes(&self) -> Option<[Extremes; N]> {
        self.per_coordinate(|r, i| r.q[i])
    }

    /// Extremes of each velocity q̇_i; `None` when empty.
    pub fn velocity_extremes(&self) -> Option<[Extremes; N]> {
        self.per_coordinate(|r, i| r.v[i])
    }

    fn per_coordinate(&self, f: impl Fn(&Row<N, M>, usize) -> f64) -> Option<[Extremes; N]> {
        let all: Option<Vec<Extremes>> = (0..N).map(|i| self.extremes_of(|r| f(r, i))).collect();
        all.map(|v| v.try_into().expect("one per coordinate"))
    }
}

/// Collects a [`Trajectory`] from samples; use [`Recorder::record`] as the sink.
pub struct Recorder<'a, S: ?Sized, I: ?Sized, const N: usize, const M: usize> {
    rows: RowBuilder<'a, S, I, N, M>,
    trajectory: Trajectory<N, M>,
}

impl<'a, S, I, const N: usize, const M: usize> Recorder<'a, S, I, N, M>
where
    S: System<N, M> + ?Sized,
    I: Input<N, M> + ?Sized,
{
    /// An empty recorder for `system` driven by `input`.
    pub fn new(system: &'a S, input: &'a I) -> Self {
        Self {
            rows: RowBuilder::new(system, input),
            trajectory: Trajectory::new(),
        }
    }

    /// Appends the row for `sample`; never fails, so it fits any sink's error type.
    pub fn record(&mut self, sample: &Sample<N>) -> Result<(), Infallible> {
        let row = self.rows.row(sample);
        self.trajectory.push(row);
        Ok(())
    }

    /// The rows so far.
    pub fn trajectory(&self) -> &Trajectory<N, M> {
        &self.trajectory
    }

    /// The recorded trajectory.
    pub fn finish(self) -> Trajectory<N, M> {
        self.trajectory
    }
}

impl<S, I, const N: usize, const M: usize> crate::sink::Sink<N> for Recorder<'_, S, I, N, M>
where
    S: System<N, M> + ?Sized,
    I: Input<N, M> + ?Sized,
{
    type Error = Infallible;

    fn record(&mut self, sample: &Sample<N>) -> Result<(), Infallible> {
        Recorder::record(self, sample)
    }
}

/// Through `&mut`, so the caller keeps the recorder to [`Recorder::finish`] it.
impl<S, I, const N: usize, const M: usize> crate::sink::Sink<N> for &mut Recorder<'_, S, I, N, M>
where
    S: System<N, M> + ?Sized,
    I: Input<N, M> + ?Sized,
{
    type Error = Infallible;

    fn record(&mut self, sample: &Sample<N>) -> Result<(), Infallible> {
        Recorder::record(self, sample)
    }
}
