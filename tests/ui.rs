//! Compile-fail tests of `#[lagrangian]`: one file per mistake in `tests/ui/`,
//! each with the `.stderr` that rustc must print. Regenerate the snapshots
//! with `TRYBUILD=overwrite cargo test --test ui`, then read every diff: the
//! caret must sit under the offending token.

#[test]
fn ui() {
    trybuild::TestCases::new().compile_fail("tests/ui/*.rs");
}
