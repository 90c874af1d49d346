//! Checking a hand derivation against the derived equations, entry by entry.
//!
//! A student who derived M(t, q) and f(t, q, q̇, u) by hand gives them as a
//! [`System`] or as two closures ([`equations`]), with intervals to sample
//! the time, the coordinates, the velocities, the inputs and the parameters
//! from, a seed and a number of samples. [`Check::run`] evaluates both sides
//! at every sample and returns a [`Report`]: which entries of M and f
//! disagree, by how much, at which state, the derived expression of each
//! wrong entry beside it, and what the numbers say about the mistake — a
//! constant factor, a sign, an entry that equals another derived entry (an
//! index swapped or shifted), a missing entry, else a missing or extra term.
//!
//! ```
//! use lagrangian_runtime::check::{Check, Diagnosis, EntryIndex, equations};
//! use lagrangian_runtime::test_systems::Pendulum;
//! use nalgebra::{SMatrix, SVector};
//!
//! // m l² θ̈ = −m g l sin θ + τ, written with two mistakes.
//! let check = Check::builder()
//!     .coordinates([-3.0..3.0])
//!     .velocities([-5.0..5.0])
//!     .inputs([-1.0..1.0])
//!     .parameter("m", 0.5..2.0)
//!     .parameter("l", 0.2..1.5)
//!     .seed(7)
//!     .samples(100)
//!     .build()?;
//! let report = check.run(|p| {
//!     let (m, l, g) = (p["m"], p["l"], 9.81);
//!     let derived = Pendulum { mass: m, length: l, gravity: g };
//!     let hand = equations(
//!         move |_t, _q: &SVector<f64, 1>| SMatrix::<f64, 1, 1>::new(0.5 * m * l * l),
//!         move |_t, q: &SVector<f64, 1>, _v: &SVector<f64, 1>, u: &SVector<f64, 1>| {
//!             SVector::<f64, 1>::new(m * g * l * q[0].sin() - u[0])
//!         },
//!     );
//!     (derived, hand)
//! });
//! println!("{report}");
//! assert!(!report.passed());
//! let wrong: Vec<_> = report.wrong().map(|e| (e.index, e.diagnosis)).collect();
//! assert_eq!(
//!     wrong,
//!     [
//!         (EntryIndex::Mass(0, 0), Some(Diagnosis::Factor(0.5))),
//!         (EntryIndex::Forcing(0), Some(Diagnosis::Sign)),
//!     ]
//! );
//! assert!(report.to_string().contains("M[0][0]: yours misses a factor 2 (yours is ½× the derived)"));
//! # Ok::<(), lagrangian_runtime::check::CheckError>(())
//! ```
//!
//! # Tolerance
//!
//! Entry e agrees when, at every sample, |yours − derived| ≤ rtol · scaleₑ,
//! where scaleₑ is the largest |yours| or |derived| of that entry over all the
//! samples and rtol is [`DEFAULT_TOLERANCE`] = 1e-9 unless
//! [`CheckBuilder::tolerance`] says otherwise. Both sides evaluate the same
//! function exactly (the derivation is symbolic, not a finite difference) in
//! different orders, so they differ by rounding: a few ε ≈ 2.2e-16 per
//! operation of the terms' magnitudes, and since the scale is the entry's
//! largest value over states where its terms do not cancel, that is about
//! 1e-14 of it for expressions of a hundred operations. 1e-9 leaves five orders
//! of margin over that and still flags any term worth a billionth of the
//! entry. An entry whose scale is below [`NOISE_FLOOR`] of the largest scale
//! of its matrix (M or f) is compared to that floor instead, so that rounding
//! noise around an exact zero (a structurally zero `M[1][2]`) is not a mistake.
//! Sample the parameters over wide ranges: a term a parameter makes small at
//! one value is visible at another.

mod hand;
mod report;
mod sampling;

use std::fmt;

use nalgebra::SVector;

pub use hand::{Closures, Equations, equations};
use report::diagnose;
pub use report::{Diagnosis, Entry, EntryIndex, Report, State};
pub use sampling::{Interval, Parameters};

use crate::System;

/// The default relative tolerance of a comparison (see the [module
/// docs](self#tolerance)).
pub const DEFAULT_TOLERANCE: f64 = 1e-9;

/// The default number of samples.
pub const DEFAULT_SAMPLES: usize = 256;

/// An entry's scale is at least this fraction of the largest entry scale of
/// its matrix, when the tolerance is computed (see the [module
/// docs](self#tolerance)).
pub const NOISE_FLOOR: f64 = 1e-3;

/// Ratios of yours to derived that agree within this relative spread are one
/// constant factor. Only samples where |derived| ≥ [`RATIO_SUPPORT`] of its
/// largest value enter, so rounding moves the ratios by ≤ 1e-13 / 1e-3; the
/// factor found is then confirmed at the check's tolerance on every sample.
const RATIO_SPREAD: f64 = 1e-6;

/// The smallest |derived| (relative to its largest) at which a ratio is taken.
const RATIO_SUPPORT: f64 = 1e-3;

/// Factors p/q with q up to this are written as fractions.
const MAX_DENOMINATOR: i64 = 12;

/// An option of the [`CheckBuilder`] that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("invalid option `{option}`: {reason}")]
pub struct CheckError {
    /// The option, as the builder method is called (with the component).
    pub option: String,
    /// What is wrong with it.
    pub reason: String,
}

impl CheckError {
    fn new(option: impl fmt::Display, reason: impl Into<String>) -> Self {
        Self {
            option: option.to_string(),
            reason: reason.into(),
        }
    }
}

/// Builds a [`Check`]. Every interval defaults to [−1, 1] but the time, which
/// defaults to [0, 1]; no parameters, seed 0, [`DEFAULT_SAMPLES`] samples,
/// [`DEFAULT_TOLERANCE`].
#[derive(Debug, Clone, PartialEq)]
pub struct CheckBuilder<const N: usize, const M: usize> {
    time: Interval,
    coordinates: [Interval; N],
    velocities: [Interval; N],
    inputs: [Interval; M],
    parameters: Vec<(String, Interval)>,
    seed: u64,
    samples: usize,
    tolerance: f64,
}

impl<const N: usize, const M: usize> Default for CheckBuilder<N, M> {
    fn default() -> Self {
        let unit = Interval::new(-1.0, 1.0);
        Self {
            time: Interval::new(0.0, 1.0),
            coordinates: [unit; N],
            velocities: [unit; N],
            inputs: [unit; M],
            parameters: Vec::new(),
            seed: 0,
            samples: DEFAULT_SAMPLES,
            tolerance: DEFAULT_TOLERANCE,
        }
    }
}

impl<const N: usize, const M: usize> CheckBuilder<N, M> {
    /// The interval of the time t.
    pub fn time(mut self, t: impl Into<Interval>) -> Self {
        self.time = t.into();
        self
    }

    /// The interval of each coordinate qᵢ.
    pub fn coordinates<R: Into<Interval>>(mut self, q: [R; N]) -> Self {
        self.coordinates = q.map(Into::into);
        self
    }

    /// The interval of each velocity q̇ᵢ.
    pub fn velocities<R: Into<Interval>>(mut self, v: [R; N]) -> Self {
        self.velocities = v.map(Into::into);
        self
    }

    /// The interval of each input uᵢ.
    pub fn inputs<R: Into<Interval>>(mut self, u: [R; M]) -> Self {
        self.inputs = u.map(Into::into);
        self
    }

    /// Declares a parameter and its interval; the closure given to
    /// [`Check::run`] reads it from the [`Parameters`] by name.
    pub fn parameter(mut self, name: impl Into<String>, interval: impl Into<Interval>) -> Self {
        self.parameters.push((name.into(), interval.into()));
        self
    }

    /// The seed of the sampling: the same seed draws the same samples.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// The number of samples, ≥ 1.
    pub fn samples(mut self, samples: usize) -> Self {
        self.samples = samples;
        self
    }

    /// The relative tolerance, in (0, 1) (see the [module docs](self#tolerance)).
    pub fn tolerance(mut self, rtol: f64) -> Self {
        self.tolerance = rtol;
        self
    }

    /// Validates the options: finite, non-empty intervals, distinct
    /// non-empty parameter names, at least one sample, a tolerance in (0, 1).
    pub fn build(self) -> Result<Check<N, M>, CheckError> {
        self.time.validate("time")?;
        for (what, intervals) in [
            ("coordinates", &self.coordinates[..]),
            ("velocities", &self.velocities[..]),
            ("inputs", &self.inputs[..]),
        ] {
            for (i, r) in intervals.iter().enumerate() {
                r.validate(format_args!("{what}[{i}]"))?;
            }
        }
        for (k, (name, r)) in self.parameters.iter().enumerate() {
            if name.is_empty() {
                return Err(CheckError::new("parameter", "the name is empty"));
            }
            if self.parameters[..k].iter().any(|(n, _)| n == name) {
                return Err(CheckError::new(
                    format_args!("parameter `{name}`"),
                    "declared twice",
                ));
            }
            r.validate(format_args!("parameter `{name}`"))?;
        }
        if self.samples == 0 {
            return Err(CheckError::new("samples", "at least one sample is needed"));
        }
        if !(self.tolerance > 0.0 && self.tolerance < 1.0) {
            return Err(CheckError::new(
                "tolerance",
                format!("{} is not in (0, 1)", self.tolerance),
            ));
        }
        Ok(Check { options: self })
    }
}

/// A validated comparison, ready to [`run`](Check::run) on any pair of
/// derived and hand-written equations with N coordinates and M inputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Check<const N: usize, const M: usize> {
    options: CheckBuilder<N, M>,
}

/// SplitMix64 (Steele, Lea and Flood 2014): numbers in [0, 1) from a seed.
struct Sampler(u64);

impl Sampler {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// One sample's state, as drawn.
struct Drawn<const N: usize, const M: usize> {
    t: f64,
    q: SVector<f64, N>,
    v: SVector<f64, N>,
    u: SVector<f64, M>,
    parameters: Parameters,
}

impl<const N: usize, const M: usize> Check<N, M> {
    /// Starts a [`CheckBuilder`].
    pub fn builder() -> CheckBuilder<N, M> {
        CheckBuilder::default()
    }

    /// Compares the derived and the hand-written equations that `build`
    /// makes from each sample of the parameters, at that sample's state.
    ///
    /// The samples are drawn in order (the parameters, then t, q, q̇, u),
    /// uniformly, by SplitMix64 from the seed.
    pub fn run<B, D, H>(&self, mut build: B) -> Report
    where
        B: FnMut(&Parameters) -> (D, H),
        D: System<N, M>,
        H: Equations<N, M>,
    {
        let o = &self.options;
        let mut sampler = Sampler(o.seed);
        let names: Vec<String> = o.parameters.iter().map(|(n, _)| n.clone()).collect();
        let count = N * N + N;
        // yours[e][k], derived[e][k] for entry e at sample k.
        let mut yours = vec![Vec::with_capacity(o.samples); count];
        let mut derived = vec![Vec::with_capacity(o.samples); count];
        let mut states = Vec::with_capacity(o.samples);
        let mut texts = vec![None; count];
        for k in 0..o.samples {
            let parameters = Parameters {
                names: names.clone(),
                values: o
                    .parameters
                    .iter()
                    .map(|(_, r)| r.at(sampler.next()))
                    .collect(),
            };
            let (d, h) = build(&parameters);
            if k == 0 {
                for i in 0..N {
                    for j in 0..N {
                        texts[i * N + j] = d.mass_matrix_entry_text(i, j);
                    }
                    texts[N * N + i] = d.forcing_entry_text(i);
                }
            }
            let t = o.time.at(sampler.next());
            let q = SVector::<f64, N>::from_fn(|i, _| o.coordinates[i].at(sampler.next()));
            let v = SVector::<f64, N>::from_fn(|i, _| o.velocities[i].at(sampler.next()));
            let u = SVector::<f64, M>::from_fn(|i, _| o.inputs[i].at(sampler.next()));
            let (dm, df) = (d.mass_matrix(t, &q), d.forcing(t, &q, &v, &u));
            let (hm, hf) = (h.mass_matrix_at(t, &q), h.forcing_at(t, &q, &v, &u));
            for i in 0..N {
                for j in 0..N {
                    yours[i * N + j].push(hm[(i, j)]);
                    derived[i * N + j].push(dm[(i, j)]);
                }
                yours[N * N + i].push(hf[i]);
                derived[N * N + i].push(df[i]);
            }
            states.push(Drawn {
                t,
                q,
                v,
                u,
                parameters,
            });
        }
        let index = |e: usize| {
            if e < N * N {
                EntryIndex::Mass(e / N, e % N)
            } else {
                EntryIndex::Forcing(e - N * N)
            }
        };
        let scales: Vec<f64> = (0..count)
            .map(|e| largest(&yours[e]).max(largest(&derived[e])))
            .collect();
        let floor = |e: usize| {
            let same = if e < N * N { 0..N * N } else { N * N..count };
            NOISE_FLOOR * scales[same].iter().fold(0.0_f64, |m, &s| m.max(s))
        };
        let entries = (0..count)
            .map(|e| {
                let scale = scales[e];
                let tolerance = o.tolerance * scale.max(floor(e));
                let (y, d) = (&yours[e], &derived[e]);
                let (worst, worst_difference) =
                    (0..o.samples).map(|k| (k, difference(y[k], d[k]))).fold(
                        (0, 0.0_f64),
                        |best, (k, x)| {
                            if x > best.1 { (k, x) } else { best }
                        },
                    );
                let diagnosis = (worst_difference > tolerance).then(|| {
                    let others = (0..count)
                        .filter(|&other| other != e && (e < N * N) == (other < N * N))
                        .map(|other| (index(other), &derived[other][..], floor(other)));
                    diagnose(y, d, scale, tolerance, o.tolerance, others)
                });
                let s = &states[worst];
                Entry {
                    index: index(e),
                    derived_text: texts[e],
                    scale,
                    tolerance,
                    worst_difference,
                    worst_relative: if worst_difference == 0.0 {
                        0.0
                    } else {
                        worst_difference / scale
                    },
                    worst: State {
                        t: s.t,
                        q: D::COORDINATES
                            .iter()
                            .copied()
                            .zip(s.q.iter().copied())
                            .collect(),
                        v: s.v.iter().copied().collect(),
                        u: D::INPUTS.iter().copied().zip(s.u.iter().copied()).collect(),
                        parameters: s.parameters.clone(),
                    },
                    yours: y[worst],
                    derived: d[worst],
                    diagnosis,
                }
            })
            .collect();
        Report {
            entries,
            samples: o.samples,
            seed: o.seed,
            tolerance: o.tolerance,
        }
    }
}

/// The largest finite magnitude.
fn largest(xs: &[f64]) -> f64 {
    xs.iter()
        .filter(|x| x.is_finite())
        .fold(0.0, |m, x| m.max(x.abs()))
}

/// |y − d|; 0 when both are the same non-finite value, ∞ when only one is finite.
fn difference(y: f64, d: f64) -> f64 {
    if y.is_finite() && d.is_finite() {
        (y - d).abs()
    } else if y.to_bits() == d.to_bits() || (y.is_nan() && d.is_nan()) {
        0.0
    } else {
        f64::INFINITY
    }
}
