//! Hardening, second pass (issue 29): what the compiled system and the
//! job do with physically impossible values. Each test failed before its
//! fix (see the commit messages).

mod support;

use lagrangian_jobs::brick_rod;

use brick_rod::Options;
use support::Cleanup;

/// Runs the brick-rod job on a scenario with the given `[flexible]` table
/// and returns its summary text and warnings.
fn flexible_run(tag: &str, table: &str) -> (String, Vec<String>) {
    let dir = support::temp_path("hardening_declarations", tag);
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("flex.toml");
    std::fs::write(
        &file,
        format!(
            "[profile]\nkind = \"bang-coast-bang\"\nthrust = 5.0\nburn = 0.7\ncoast = 0.4\n\
             start = 0.2\n[simulation]\nt_end = 3.0\n[flexible]\nmodes = 2\n{table}"
        ),
    )
    .unwrap();
    let out = support::temp_path("hardening_declarations", &format!("{tag}-out"));
    let _cleanup = Cleanup(vec![dir, out.clone()]);
    let summary = brick_rod::run(&Options {
        scenario: Some(file),
        out,
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let flexible = summary.flexible.as_ref().expect("the flexible part");
    (summary.to_string(), flexible.warnings())
}

/// `[flexible] youngs_modulus = 1.0` ran and reported a tip deflection of
/// about a hundred rod lengths with no word of warning; now every run past
/// 10 % of the length is named in the summary (and on stderr), and an
/// aluminium rod (deflection ~1e-4 of its length) gets none.
#[test]
fn a_deflection_beyond_the_small_deflection_model_is_warned_of() {
    let (text, warnings) = flexible_run("soft", "youngs_modulus = 1.0\ndensity = 2700.0\n");
    assert_eq!(warnings.len(), 2, "{text}");
    for (w, kind) in warnings.iter().zip(brick_rod::flexible::KINDS) {
        assert!(
            w.starts_with(&format!(
                "warning: flexible {kind}: the peak tip deflection "
            )),
            "{w}"
        );
        assert!(
            w.contains("times the rod length 1 m, above the 0.1 the small-deflection model"),
            "{w}"
        );
        assert!(text.contains(w.as_str()), "{text}");
    }
    let (text, warnings) = flexible_run("aluminium", "material = \"aluminium\"\n");
    assert_eq!(warnings, Vec::<String>::new());
    assert!(!text.contains("warning"), "{text}");
}
