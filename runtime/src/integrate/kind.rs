//! The integrators by name, for configuration files and command lines.

use std::fmt;
use std::str::FromStr;

use super::Method;

/// Which integrator a [`Method`] is, without its settings: what a
/// configuration file or a command line names.
///
/// ```
/// use lagrangian_runtime::integrate::{Method, MethodKind};
///
/// let kind: MethodKind = "gauss-legendre".parse()?;
/// assert_eq!(kind, MethodKind::GaussLegendre);
/// assert_eq!(Method::dopri5(1e-10, 1e-12).kind().name(), "dopri5");
/// assert!("euler".parse::<MethodKind>().unwrap_err().to_string().contains("`rk4`"));
/// # Ok::<(), lagrangian_runtime::integrate::UnknownMethod>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MethodKind {
    /// [`Method::Rk4`].
    Rk4,
    /// [`Method::Dopri5`].
    Dopri5,
    /// [`Method::GaussLegendre`].
    GaussLegendre,
    /// [`Method::Radau5`].
    Radau5,
}

impl MethodKind {
    /// Every kind, in the order of [`MethodKind::NAMES`].
    pub const ALL: [MethodKind; 4] = [
        MethodKind::Rk4,
        MethodKind::Dopri5,
        MethodKind::GaussLegendre,
        MethodKind::Radau5,
    ];
    /// The name of each kind, as [`FromStr`] reads it and [`fmt::Display`]
    /// writes it, in the order of [`MethodKind::ALL`].
    pub const NAMES: [&'static str; 4] = ["rk4", "dopri5", "gauss-legendre", "radau5"];

    /// The kind's name: `rk4`, `dopri5`, `gauss-legendre` or `radau5`.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// Whether the method chooses its own steps from a relative and an
    /// absolute tolerance (`rtol`, `atol`) rather than taking a fixed `dt`.
    pub fn is_adaptive(self) -> bool {
        match self {
            MethodKind::Dopri5 | MethodKind::Radau5 => true,
            MethodKind::Rk4 | MethodKind::GaussLegendre => false,
        }
    }
}

impl Method {
    /// Which integrator this is.
    pub fn kind(&self) -> MethodKind {
        match self {
            Method::Rk4 { .. } => MethodKind::Rk4,
            Method::Dopri5 { .. } => MethodKind::Dopri5,
            Method::GaussLegendre { .. } => MethodKind::GaussLegendre,
            Method::Radau5 { .. } => MethodKind::Radau5,
        }
    }
}

impl fmt::Display for MethodKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A name that is not one of [`MethodKind::NAMES`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownMethod(pub String);

impl fmt::Display for UnknownMethod {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown integrator `{}`, expected one of ", self.0)?;
        for (i, name) in MethodKind::NAMES.iter().enumerate() {
            let sep = if i == 0 { "" } else { ", " };
            write!(f, "{sep}`{name}`")?;
        }
        Ok(())
    }
}

impl std::error::Error for UnknownMethod {}

impl FromStr for MethodKind {
    type Err = UnknownMethod;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownMethod(s.to_owned()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_match_the_methods() {
        let methods = [
            Method::Rk4 { dt: 0.1 },
            Method::dopri5(1e-8, 1e-10),
            Method::GaussLegendre { dt: 0.1 },
            Method::Radau5 {
                rtol: 1e-8,
                atol: 1e-10,
                initial_step: None,
                max_step: None,
            },
        ];
        assert_eq!(methods.len(), MethodKind::ALL.len());
        for (kind, method) in MethodKind::ALL.into_iter().zip(methods) {
            assert_eq!(method.kind(), kind);
            assert_eq!(kind.to_string().parse::<MethodKind>(), Ok(kind));
            assert_eq!(
                kind.is_adaptive(),
                matches!(method, Method::Dopri5 { .. } | Method::Radau5 { .. })
            );
        }
        let e = "Dopri5".parse::<MethodKind>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown integrator `Dopri5`, expected one of `rk4`, `dopri5`, `gauss-legendre`, `radau5`"
        );
    }
}
