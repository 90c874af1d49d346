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

use std::fmt;
use std::ops::{Index, Range, RangeInclusive};

use nalgebra::{SMatrix, SVector};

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

/// A closed interval [lo, hi] sampled uniformly; `lo == hi` fixes the value.
///
/// From `a..b`, `a..=b`, `(a, b)` or a single `f64`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
}

impl Interval {
    /// [lo, hi].
    pub fn new(lo: f64, hi: f64) -> Self {
        Self { lo, hi }
    }

    /// The value at `x` ∈ [0, 1).
    fn at(&self, x: f64) -> f64 {
        self.lo + (self.hi - self.lo) * x
    }

    fn validate(&self, option: impl fmt::Display) -> Result<(), CheckError> {
        if !(self.lo.is_finite() && self.hi.is_finite()) {
            Err(CheckError::new(option, "the interval must be finite"))
        } else if self.lo > self.hi {
            Err(CheckError::new(
                option,
                format!("the interval [{}, {}] is empty", self.lo, self.hi),
            ))
        } else {
            Ok(())
        }
    }
}

impl From<Range<f64>> for Interval {
    fn from(r: Range<f64>) -> Self {
        Self::new(r.start, r.end)
    }
}

impl From<RangeInclusive<f64>> for Interval {
    fn from(r: RangeInclusive<f64>) -> Self {
        Self::new(*r.start(), *r.end())
    }
}

impl From<(f64, f64)> for Interval {
    fn from((lo, hi): (f64, f64)) -> Self {
        Self::new(lo, hi)
    }
}

impl From<f64> for Interval {
    fn from(x: f64) -> Self {
        Self::new(x, x)
    }
}

/// What the checker compares: M(t, q) and f(t, q, q̇, u) of a hand
/// derivation. Every [`System`] is one; [`equations`] makes one from two
/// closures.
pub trait Equations<const N: usize, const M: usize> {
    /// The mass matrix M(t, q).
    fn mass_matrix_at(&self, t: f64, q: &SVector<f64, N>) -> SMatrix<f64, N, N>;

    /// The forcing f(t, q, q̇, u).
    fn forcing_at(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> SVector<f64, N>;
}

impl<S, const N: usize, const M: usize> Equations<N, M> for S
where
    S: System<N, M> + ?Sized,
{
    fn mass_matrix_at(&self, t: f64, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.mass_matrix(t, q)
    }

    fn forcing_at(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> SVector<f64, N> {
        self.forcing(t, q, v, u)
    }
}

/// Hand-written M and f as two closures, from [`equations`].
#[derive(Debug, Clone, Copy)]
pub struct Closures<FM, FF> {
    mass: FM,
    forcing: FF,
}

/// Hand-written equations from `mass(t, q)` and `forcing(t, q, q̇, u)`.
pub fn equations<FM, FF, const N: usize, const M: usize>(mass: FM, forcing: FF) -> Closures<FM, FF>
where
    FM: Fn(f64, &SVector<f64, N>) -> SMatrix<f64, N, N>,
    FF: Fn(f64, &SVector<f64, N>, &SVector<f64, N>, &SVector<f64, M>) -> SVector<f64, N>,
{
    Closures { mass, forcing }
}

impl<FM, FF, const N: usize, const M: usize> Equations<N, M> for Closures<FM, FF>
where
    FM: Fn(f64, &SVector<f64, N>) -> SMatrix<f64, N, N>,
    FF: Fn(f64, &SVector<f64, N>, &SVector<f64, N>, &SVector<f64, M>) -> SVector<f64, N>,
{
    fn mass_matrix_at(&self, t: f64, q: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        (self.mass)(t, q)
    }

    fn forcing_at(
        &self,
        t: f64,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> SVector<f64, N> {
        (self.forcing)(t, q, v, u)
    }
}

/// One sample of the parameters, by name in the order they were declared
/// with [`CheckBuilder::parameter`]: `p["mb"]` or `p[0]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameters {
    names: Vec<String>,
    values: Vec<f64>,
}

impl Parameters {
    /// The value of `name`, if it was declared.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.values[i])
    }

    /// The names, in declaration order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The values, in declaration order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

impl Index<&str> for Parameters {
    type Output = f64;

    /// Panics when `name` was not declared, naming the declared ones.
    fn index(&self, name: &str) -> &f64 {
        match self.names.iter().position(|n| n == name) {
            Some(i) => &self.values[i],
            None => panic!(
                "no parameter `{name}` was declared (declared: {})",
                self.names.join(", ")
            ),
        }
    }
}

impl Index<usize> for Parameters {
    type Output = f64;

    fn index(&self, i: usize) -> &f64 {
        &self.values[i]
    }
}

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

/// One state a sample was taken at.
#[derive(Debug, Clone, PartialEq)]
pub struct State {
    /// Time.
    pub t: f64,
    /// Coordinates q, with their names.
    pub q: Vec<(&'static str, f64)>,
    /// Velocities q̇.
    pub v: Vec<f64>,
    /// Inputs u, with their names.
    pub u: Vec<(&'static str, f64)>,
    /// The parameters.
    pub parameters: Parameters,
}

/// Which entry of the equations.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EntryIndex {
    /// `M[i][j]`.
    Mass(usize, usize),
    /// `f[i]`.
    Forcing(usize),
}

/// What the numbers say about a wrong entry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Diagnosis {
    /// Yours is 0 at every sample, the derived is not: the entry is missing.
    Missing,
    /// The derived is 0 at every sample, yours is not.
    ShouldBeZero,
    /// Yours is minus the derived.
    Sign,
    /// Yours is this constant times the derived.
    Factor(f64),
    /// Yours equals this other derived entry: an index swapped or shifted.
    Matches(EntryIndex),
    /// Yours or the derived is NaN or infinite at the worst state.
    NotFinite,
    /// None of the above: a missing or extra term, or a wrong one.
    Differs,
}

/// The comparison of one entry over all the samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// Which entry.
    pub index: EntryIndex,
    /// The derived expression, when the derived system provides it
    /// ([`System::mass_matrix_entry_text`], [`System::forcing_entry_text`]).
    pub derived_text: Option<&'static str>,
    /// The largest |yours| or |derived| over the samples.
    pub scale: f64,
    /// The absolute tolerance the differences were held to.
    pub tolerance: f64,
    /// The largest |yours − derived| (∞ when only one side is finite).
    pub worst_difference: f64,
    /// `worst_difference / scale` (0 when both are 0).
    pub worst_relative: f64,
    /// Where the largest difference is.
    pub worst: State,
    /// Yours at the worst state.
    pub yours: f64,
    /// The derived value at the worst state.
    pub derived: f64,
    /// `None` when the entry agrees, else what the numbers say.
    pub diagnosis: Option<Diagnosis>,
}

impl Entry {
    /// Whether the entry agrees within its tolerance at every sample.
    pub fn agrees(&self) -> bool {
        self.diagnosis.is_none()
    }
}

/// The result of a [`Check::run`]: every entry of M (row by row), then of f.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Every entry, M row-major then f.
    pub entries: Vec<Entry>,
    /// Samples taken.
    pub samples: usize,
    /// The seed they were drawn with.
    pub seed: u64,
    /// The relative tolerance.
    pub tolerance: f64,
}

impl Report {
    /// Whether every entry agrees.
    pub fn passed(&self) -> bool {
        self.entries.iter().all(Entry::agrees)
    }

    /// The entries that disagree, in order.
    pub fn wrong(&self) -> impl Iterator<Item = &Entry> {
        self.entries.iter().filter(|e| !e.agrees())
    }

    /// The entry `index`.
    pub fn entry(&self, index: EntryIndex) -> Option<&Entry> {
        self.entries.iter().find(|e| e.index == index)
    }

    /// The entry that is worst relative to its scale.
    pub fn worst(&self) -> Option<&Entry> {
        self.entries
            .iter()
            .max_by(|a, b| a.worst_relative.total_cmp(&b.worst_relative))
    }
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

/// What the samples of a wrong entry say: `y` yours, `d` derived, with the
/// entry's scale and absolute tolerance, the relative tolerance, and the
/// other derived entries of the same matrix (with their noise floors).
fn diagnose<'a>(
    y: &[f64],
    d: &[f64],
    scale: f64,
    tolerance: f64,
    rtol: f64,
    others: impl Iterator<Item = (EntryIndex, &'a [f64], f64)>,
) -> Diagnosis {
    if !y.iter().chain(d).all(|x| x.is_finite()) {
        return Diagnosis::NotFinite;
    }
    let all_within = |f: &dyn Fn(usize) -> f64, tol: f64| (0..y.len()).all(|k| f(k) <= tol);
    let derived_scale = largest(d);
    if all_within(&|k| y[k].abs(), tolerance) {
        return Diagnosis::Missing;
    }
    if all_within(&|k| d[k].abs(), tolerance) {
        return Diagnosis::ShouldBeZero;
    }
    // A constant factor: the ratios where the derived is not small agree,
    // and the factor times the derived is yours at every sample.
    let ratios: Vec<f64> = (0..y.len())
        .filter(|&k| d[k].abs() >= RATIO_SUPPORT * derived_scale)
        .map(|k| y[k] / d[k])
        .collect();
    if let Some(&r) = ratios.first() {
        let constant = ratios
            .iter()
            .all(|x| (x - r).abs() <= RATIO_SPREAD * r.abs());
        if constant && all_within(&|k| (y[k] - r * d[k]).abs(), tolerance) {
            return match rational(r) {
                Some((-1, 1)) => Diagnosis::Sign,
                Some((p, q)) => Diagnosis::Factor(p as f64 / q as f64),
                None => Diagnosis::Factor(r),
            };
        }
    }
    for (other, od, other_floor) in others {
        let other_scale = largest(od);
        if all_within(&|k| od[k].abs(), rtol * other_floor) {
            // An entry that is zero matches every missing entry: not a clue.
            continue;
        }
        let tol = rtol * scale.max(other_scale).max(other_floor);
        if all_within(&|k| (y[k] - od[k]).abs(), tol) {
            return Diagnosis::Matches(other);
        }
    }
    Diagnosis::Differs
}

/// p/q with 1 ≤ q ≤ [`MAX_DENOMINATOR`], equal to x within 1e-9 of |x|.
fn rational(x: f64) -> Option<(i64, i64)> {
    (1..=MAX_DENOMINATOR).find_map(|q| {
        let p = (x * q as f64).round();
        ((p / q as f64 - x).abs() <= 1e-9 * x.abs() && p.abs() < 1e6).then_some((p as i64, q))
    })
}

/// A factor as a fraction when it is one (`½`, `2`, `3/8`), else a number.
fn factor_text(x: f64) -> String {
    let Some((p, q)) = rational(x) else {
        return short(x);
    };
    let sign = if p < 0 { "-" } else { "" };
    let vulgar = match (p.abs(), q) {
        (p, 1) => return format!("{sign}{p}"),
        (1, 2) => "½",
        (1, 3) => "⅓",
        (2, 3) => "⅔",
        (1, 4) => "¼",
        (3, 4) => "¾",
        (1, 5) => "⅕",
        (1, 6) => "⅙",
        (1, 8) => "⅛",
        (p, q) => return format!("{sign}{p}/{q}"),
    };
    format!("{sign}{vulgar}")
}

/// Four significant digits.
fn short(x: f64) -> String {
    if x == 0.0 || (1e-3..1e5).contains(&x.abs()) {
        let digits = if x == 0.0 {
            0
        } else {
            (3 - x.abs().log10().floor() as i32).max(0) as usize
        };
        let s = format!("{x:.digits$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        format!("{x:.3e}")
    }
}

impl fmt::Display for EntryIndex {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EntryIndex::Mass(i, j) => write!(f, "M[{i}][{j}]"),
            EntryIndex::Forcing(i) => write!(f, "f[{i}]"),
        }
    }
}

impl fmt::Display for Diagnosis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Diagnosis::Missing => write!(f, "yours is 0, the derived is not: the entry is missing"),
            Diagnosis::ShouldBeZero => write!(f, "yours should be 0"),
            Diagnosis::Sign => write!(f, "yours has the wrong sign"),
            Diagnosis::Factor(r) => write!(
                f,
                "yours misses a factor {} (yours is {}× the derived)",
                factor_text(1.0 / r),
                factor_text(r)
            ),
            Diagnosis::Matches(other) => write!(
                f,
                "yours is the derived {other}: an index swapped or shifted"
            ),
            Diagnosis::NotFinite => write!(f, "not finite at the worst state"),
            Diagnosis::Differs => write!(f, "yours differs: a missing, extra or wrong term"),
        }
    }
}

impl fmt::Display for State {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "t = {}", short(self.t))?;
        for ((name, q), v) in self.q.iter().zip(&self.v) {
            write!(f, ", {name} = {}, d{name}/dt = {}", short(*q), short(*v))?;
        }
        for (name, u) in &self.u {
            write!(f, ", {name} = {}", short(*u))?;
        }
        for (name, p) in self.parameters.names.iter().zip(&self.parameters.values) {
            write!(f, ", {name} = {}", short(*p))?;
        }
        Ok(())
    }
}

impl fmt::Display for Entry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: ", self.index)?;
        match self.diagnosis {
            None => write!(f, "agrees")?,
            Some(d) => write!(f, "{d}")?,
        }
        if let Some(text) = self.derived_text {
            write!(f, "; derived: {text}")?;
        }
        write!(
            f,
            "\n    worst |yours − derived| = {} ({} of the entry's scale {}): yours {}, derived {}\n    at {}",
            short(self.worst_difference),
            short(self.worst_relative),
            short(self.scale),
            short(self.yours),
            short(self.derived),
            self.worst
        )
    }
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let wrong = self.wrong().count();
        write!(
            f,
            "{} entries of M and f compared at {} samples (seed {}), each to {:e} of its scale: ",
            self.entries.len(),
            self.samples,
            self.seed,
            self.tolerance
        )?;
        if wrong == 0 {
            return write!(f, "all agree");
        }
        write!(f, "{wrong} disagree")?;
        for e in self.wrong() {
            write!(f, "\n{e}")?;
        }
        Ok(())
    }
}
