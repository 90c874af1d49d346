//! The messages of the errors found after lowering: a derivation that
//! fails, and an input no force uses.

use super::model::{Elem, Model};
use crate::lagrange::DeriveError;

/// The declaration a derivation error points at.
pub(super) enum Which {
    Kinetic,
    Potential,
    Power,
    Forces,
    Dissipation,
    Whole,
}

pub(super) fn derive_error_message(
    e: &DeriveError,
    m: &Model,
    node_budget: usize,
) -> (Which, String) {
    let c = |i: usize| m.coords[i].name();
    match e {
        DeriveError::KineticDependsOnInput => (
            Which::Kinetic,
            "the kinetic energy depends on an input; inputs enter through `power` or `forces`"
                .into(),
        ),
        DeriveError::PotentialDependsOn(what) => (
            Which::Potential,
            format!(
                "the potential energy depends on {what}; it may depend on t, q and parameters only"
            ),
        ),
        DeriveError::KineticNotQuadratic { i, j } => (
            Which::Kinetic,
            format!(
                "the kinetic energy is not quadratic in the velocities: M[{i}][{j}] = \
                 ∂²T/∂{}_dot∂{}_dot still depends on the velocities or inputs",
                c(*i),
                c(*j)
            ),
        ),
        DeriveError::PowerNotLinear { i } => (
            Which::Power,
            format!(
                "the power is not linear in the velocities: Q[{i}] = ∂P/∂{}_dot still depends \
                 on the velocities",
                c(*i)
            ),
        ),
        DeriveError::PowerAtRest => (
            Which::Power,
            "the power does not vanish when every velocity is zero: P must be Q·q̇, linear in the \
             velocities"
                .into(),
        ),
        DeriveError::ForceCount { given, expected } => (
            Which::Forces,
            format!("`forces` has {given} components but there are {expected} coordinates"),
        ),
        DeriveError::DissipationDependsOnInput => (
            Which::Dissipation,
            "the dissipation function depends on an input".into(),
        ),
        DeriveError::OverBudget => (Which::Whole, crate::lower::over_budget_message(node_budget)),
        DeriveError::MassEntries { limit } => (
            Which::Kinetic,
            format!(
                "the mass matrix M = ∂²T/∂q̇² has more nonzero entries in its upper triangle \
                 than the emit budget of {limit} operations and entries (each is written out in \
                 `mass_matrix`, `mass_matrix_and_forcing` and `MASS_MATRIX_TEXT`): declare \
                 fewer coordinates or a kinetic energy coupling fewer velocities, or raise the \
                 limit with `emit_budget = <integer>`"
            ),
        ),
    }
}

/// The error for inputs of one declared name (`f`, or the family `tau[N]`)
/// that appear in no generalized force, at the name.
pub(super) fn unused_inputs(unused: &[&Elem], family: usize) -> syn::Error {
    let first = unused[0];
    let names: Vec<String> = unused.iter().map(|e| format!("`{}`", e.name())).collect();
    let what = if unused.len() == family && first.index.is_some() {
        format!("the inputs `{}` appear", first.base)
    } else if unused.len() == 1 {
        format!("input {} appears", names[0])
    } else {
        format!("inputs {} appear", names.join(", "))
    };
    syn::Error::new(
        first.base.span(),
        format!(
            "{what} in no force: `power` or `forces` must use an input for it to act on the \
             system; write `allow(unused_inputs)` in the attribute to keep an input that does \
             nothing"
        ),
    )
}
