//! What a check samples: intervals and named parameters.

use std::fmt;
use std::ops::{Index, Range, RangeInclusive};

use super::CheckError;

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
    pub(super) fn at(&self, x: f64) -> f64 {
        self.lo + (self.hi - self.lo) * x
    }

    pub(super) fn validate(&self, option: impl fmt::Display) -> Result<(), CheckError> {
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

/// One sample of the parameters, by name in the order they were declared
/// with [`CheckBuilder::parameter`](super::CheckBuilder::parameter): `p["mb"]` or `p[0]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameters {
    pub(super) names: Vec<String>,
    pub(super) values: Vec<f64>,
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
