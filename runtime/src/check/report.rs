//! The result of a check: each entry's worst difference, its state, the
//! derived text and the diagnosis, and how they print.

use std::fmt;

use super::{MAX_DENOMINATOR, Parameters, RATIO_SPREAD, RATIO_SUPPORT, largest};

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
    /// ([`System::mass_matrix_entry_text`](crate::System::mass_matrix_entry_text), [`System::forcing_entry_text`](crate::System::forcing_entry_text)).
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

/// The result of a [`Check::run`](super::Check::run): every entry of M (row by row), then of f.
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

/// What the samples of a wrong entry say: `y` yours, `d` derived, with the
/// entry's scale and absolute tolerance, the relative tolerance, and the
/// other derived entries of the same matrix (with their noise floors).
pub(super) fn diagnose<'a>(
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
