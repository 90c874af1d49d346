//! The scenario format of the brick-rod job: every shipped scenario parses,
//! and every kind of bad file is refused with an error naming the file and the
//! field.

use std::path::Path;

use lagrangian::runtime::integrate::Method;
use lagrangian_jobs::brick_rod::scenario::{
    self, Profile, Scenario, ScenarioErrorKind, SwingFreeCoast,
};
use lagrangian_models::brick_rod::BrickRodParams;

const SHIPPED: [&str; 7] = [
    "default.toml",
    "bang-coast-bang.toml",
    "swing-free-distance.toml",
    "large-thrust.toml",
    "off-rest-start.toml",
    "flexible-aluminium.toml",
    "flexible-steel.toml",
];

fn shipped(name: &str) -> Scenario {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/scenarios")
        .join(name);
    Scenario::from_file(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The smallest valid file: the profile is the only required table.
const MINIMAL: &str = "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 2.0\n";

#[test]
fn every_shipped_scenario_parses() {
    for name in SHIPPED {
        shipped(name);
    }
}

#[test]
fn default_scenario_is_the_defaults() {
    let d = shipped("default.toml");
    assert_eq!(d, Scenario::from_toml_str(MINIMAL, "minimal").unwrap());
    assert_eq!(d.parameters, BrickRodParams::default());
    assert_eq!(d.initial, scenario::Initial::default());
    assert_eq!(
        d.profile,
        Profile::SwingFree {
            thrust: 1.0,
            periods: 1,
            coast: SwingFreeCoast::Coast(2.0),
            start: 0.0
        }
    );
    assert_eq!(d.simulation.t_end, scenario::DEFAULT_T_END);
    assert_eq!(d.simulation.output_dt, scenario::DEFAULT_OUTPUT_DT);
    assert_eq!(
        d.simulation.method,
        Method::dopri5(scenario::DEFAULT_RTOL, scenario::DEFAULT_ATOL)
    );
    assert_eq!(
        d.simulation.max_steps,
        lagrangian::runtime::integrate::DEFAULT_MAX_STEPS
    );
}

#[test]
fn shipped_scenarios_say_what_their_names_say() {
    let bcb = shipped("bang-coast-bang.toml");
    assert!(matches!(
        bcb.profile,
        Profile::BangCoastBang {
            burn: 1.0,
            coast: 3.0,
            ..
        }
    ));
    assert_eq!(bcb.profile.start(), 0.5);
    let sfd = shipped("swing-free-distance.toml");
    assert!(matches!(
        sfd.profile,
        Profile::SwingFree {
            coast: SwingFreeCoast::Distance(5.0),
            ..
        }
    ));
    assert!(shipped("large-thrust.toml").profile.thrust() >= 10.0);
    let off = shipped("off-rest-start.toml");
    assert_eq!(off.initial.q(), [0.0, 0.3, -0.2]);
    assert_eq!(off.initial.v(), [0.1, 0.5, 0.0]);
    assert_eq!(off.simulation.method, Method::GaussLegendre { dt: 0.001 });
}

#[test]
fn good_variants_parse() {
    let ok = |s: &str| Scenario::from_toml_str(s, "test.toml").unwrap_or_else(|e| panic!("{e}"));
    // Integers where floats are expected, zero and negative thrust, rk4 with dt.
    let s = ok(
        "[parameters]\nmb = 3\n[profile]\nkind = \"bang-coast-bang\"\nthrust = -2\nburn = 1\ncoast = 0\n\
                [simulation]\nintegrator = \"rk4\"\ndt = 0.01\nt_end = 5\n",
    );
    assert_eq!(s.parameters.mb, 3.0);
    assert_eq!(s.profile.thrust(), -2.0);
    assert_eq!(s.simulation.method, Method::Rk4 { dt: 0.01 });
    ok("[profile]\nkind = \"swing-free\"\nthrust = 0.0\ncoast = 0.0\nperiods = 3\n");
    // A negative distance parses: its feasibility is the profile builder's business.
    ok("[profile]\nkind = \"swing-free\"\nthrust = 1.0\ndistance = -4.0\n");
    // Zero gravity is allowed.
    ok("[parameters]\ng = 0.0\n[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n");
    // Inline tables are TOML too.
    ok(
        "parameters = { mb = 1.5 }\nprofile = { kind = \"swing-free\", thrust = 1.0, coast = 1.0 }\n",
    );
}

/// Each bad file: its text, the field the error must name, and a fragment of
/// the message.
const BAD: &[(&str, &str, &str)] = &[
    // Shape errors from serde/toml, with the key path.
    (
        "[parameters]\nmbb = 1.0\n[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n",
        "parameters.mbb",
        "unknown field `mbb`",
    ),
    (
        "[initial]\ntheta = 0.1\n[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n",
        "initial.theta",
        "unknown field",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\nburm = 1.0\n",
        "profile.burm",
        "unknown field",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[simulation]\nrtoll = 1e-8\n",
        "simulation.rtoll",
        "unknown field",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[output]\ndir = \"x\"\n",
        "output",
        "unknown field",
    ),
    (
        "[parameters]\nmb = \"heavy\"\n[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n",
        "parameters.mb",
        "invalid type",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = true\ncoast = 1.0\n",
        "profile.thrust",
        "invalid type",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\nperiods = 1.5\n",
        "profile.periods",
        "invalid type",
    ),
    (
        "[profile]\nkind = \"swing\"\nthrust = 1.0\ncoast = 1.0\n",
        "profile.kind",
        "unknown variant `swing`",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[simulation]\nintegrator = \"euler\"\n",
        "simulation.integrator",
        "unknown variant",
    ),
    (
        "[profile]\nkind = \"swing-free\"\ncoast = 1.0\n",
        "profile.thrust",
        "missing field `thrust`",
    ),
    (
        "[profile]\nthrust = 1.0\ncoast = 1.0\n",
        "profile.kind",
        "missing field `kind`",
    ),
    (
        "[parameters]\nmb = 1.0\n",
        "profile",
        "missing field `profile`",
    ),
    // Semantic errors.
    (
        "[parameters]\nmb = -1.0\n[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n",
        "parameters.mb",
        "must be positive",
    ),
    (
        "[parameters]\nmr = 0\n[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n",
        "parameters.mr",
        "must be positive",
    ),
    (
        "[parameters]\nl = nan\n[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n",
        "parameters.l",
        "finite",
    ),
    (
        "[parameters]\ng = -9.81\n[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n",
        "parameters.g",
        "negative",
    ),
    (
        "[initial]\ntheta1 = inf\n[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n",
        "initial.theta1",
        "finite",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = inf\ncoast = 1.0\n",
        "profile.thrust",
        "finite",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\ndistance = 2.0\n",
        "profile.distance",
        "both given",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\n",
        "profile.distance",
        "required",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = -1.0\n",
        "profile.coast",
        "negative",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\nperiods = 0\n",
        "profile.periods",
        "whole number from 1",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\nburn = 1.0\n",
        "profile.burn",
        "not a setting",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\nstart = -1.0\n",
        "profile.start",
        "negative",
    ),
    (
        "[profile]\nkind = \"bang-coast-bang\"\nthrust = 1.0\nburn = -1.0\ncoast = 1.0\n",
        "profile.burn",
        "negative",
    ),
    (
        "[profile]\nkind = \"bang-coast-bang\"\nthrust = 1.0\nburn = 1.0\ncoast = -0.5\n",
        "profile.coast",
        "negative",
    ),
    (
        "[profile]\nkind = \"bang-coast-bang\"\nthrust = 1.0\ncoast = 1.0\n",
        "profile.burn",
        "required",
    ),
    (
        "[profile]\nkind = \"bang-coast-bang\"\nthrust = 1.0\nburn = 1.0\n",
        "profile.coast",
        "required",
    ),
    (
        "[profile]\nkind = \"bang-coast-bang\"\nthrust = 1.0\nburn = 1.0\ncoast = 1.0\ndistance = 3.0\n",
        "profile.distance",
        "not a setting",
    ),
    (
        "[profile]\nkind = \"bang-coast-bang\"\nthrust = 1.0\nburn = 1.0\ncoast = 1.0\nperiods = 2\n",
        "profile.periods",
        "not a setting",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[simulation]\nt_end = 0.0\n",
        "simulation.t_end",
        "must be greater than t0 = 0",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[simulation]\nt_end = -5.0\n",
        "simulation.t_end",
        "must be greater than t0 = 0",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[simulation]\nt_end = inf\n",
        "simulation.t_end",
        "finite",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[simulation]\nt_end = 1.0\noutput_dt = 2.0\n",
        "simulation.output_dt",
        "must not exceed",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[simulation]\noutput_dt = 0.0\n",
        "simulation.output_dt",
        "must be positive",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[simulation]\nrtol = 0.0\n",
        "simulation.rtol",
        "must be finite and at least",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[simulation]\nrtol = 1e-20\n",
        "simulation.rtol",
        "at least",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[simulation]\natol = -1e-12\n",
        "simulation.atol",
        "must be finite and non-negative",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[simulation]\ndt = 0.01\n",
        "simulation.dt",
        "only applies to the fixed-step",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[simulation]\nintegrator = \"rk4\"\n",
        "simulation.dt",
        "is required",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[simulation]\nintegrator = \"gauss-legendre\"\ndt = 0.0\n",
        "simulation.dt",
        "must be positive",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[simulation]\nintegrator = \"rk4\"\ndt = 100.0\n",
        "simulation.dt",
        "must not exceed",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[simulation]\nintegrator = \"rk4\"\ndt = 0.01\nrtol = 1e-8\n",
        "simulation.rtol",
        "only applies to the adaptive integrators",
    ), // The [flexible] table: a non-physical material or discretization.
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[flexible]\nmodes = 0\nmaterial = \"steel\"\n",
        "flexible.modes",
        "whole number from 1 to 6, got 0",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[flexible]\nmodes = 7\nmaterial = \"steel\"\n",
        "flexible.modes",
        "whole number from 1 to 6, got 7",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[flexible]\nmodes = -2\nmaterial = \"steel\"\n",
        "flexible.modes",
        "got -2",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[flexible]\nmodes = 2.5\nmaterial = \"steel\"\n",
        "flexible.modes",
        "invalid type",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[flexible]\nmaterial = \"steel\"\n",
        "flexible.modes",
        "missing field `modes`",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[flexible]\nmodes = 3\nmaterial = \"wood\"\n",
        "flexible.material",
        "must be one of \"aluminium\", \"steel\", got \"wood\"",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[flexible]\nmodes = 3\nyoungs_modulus = -69e9\ndensity = 2700.0\n",
        "flexible.youngs_modulus",
        "must be positive, got -69000000000",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[flexible]\nmodes = 3\nyoungs_modulus = 0.0\ndensity = 2700.0\n",
        "flexible.youngs_modulus",
        "must be positive, got 0",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[flexible]\nmodes = 3\nyoungs_modulus = inf\ndensity = 2700.0\n",
        "flexible.youngs_modulus",
        "must be finite",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[flexible]\nmodes = 3\nyoungs_modulus = nan\ndensity = 2700.0\n",
        "flexible.youngs_modulus",
        "must be finite",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[flexible]\nmodes = 3\nyoungs_modulus = 69e9\ndensity = -1.0\n",
        "flexible.density",
        "must be positive, got -1",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[flexible]\nmodes = 3\nyoungs_modulus = 69e9\ndensity = 0.0\n",
        "flexible.density",
        "must be positive, got 0",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[flexible]\nmodes = 3\nyoungs_modulus = 69e9\ndensity = inf\n",
        "flexible.density",
        "must be finite",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[flexible]\nmodes = 3\nyoungs_modulus = 69e9\n",
        "flexible.density",
        "is required",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[flexible]\nmodes = 3\n",
        "flexible.youngs_modulus",
        "or `flexible.material` is required",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[flexible]\nmodes = 3\nmaterial = \"steel\"\ndensity = 7850.0\n",
        "flexible.density",
        "beside `flexible.material`",
    ),
    (
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[flexible]\nmodes = 3\nmaterial = \"steel\"\nlength = 1.0\n",
        "flexible.length",
        "unknown field",
    ),
    (
        "[parameters]\nmr = 0.5\n[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n[flexible]\nmodes = 3\nmaterial = \"steel\"\n",
        "parameters.mr",
        "not a setting beside a [flexible] table",
    ),
];

#[test]
fn bad_files_name_the_file_and_the_field() {
    for (source, field, fragment) in BAD {
        let e = match Scenario::from_toml_str(source, "bad.toml") {
            Ok(s) => panic!("accepted {source:?} as {s:?}"),
            Err(e) => e,
        };
        let message = e.to_string();
        assert_eq!(e.field(), Some(*field), "{message}");
        assert!(message.starts_with("bad.toml: "), "{message}");
        assert!(message.contains(&format!("`{field}`")), "{message}");
        assert!(
            message.contains(fragment),
            "expected {fragment:?} in {message}"
        );
        assert_eq!(e.file(), Path::new("bad.toml"));
    }
}

#[test]
fn parse_errors_keep_tomls_line_and_column() {
    let source = "[profile]\nkind = \"swing-free\"\nthrust = \"lots\"\ncoast = 1.0\n";
    let e = Scenario::from_toml_str(source, "bad.toml").unwrap_err();
    let message = e.to_string();
    assert!(message.contains("line 3, column 10"), "{message}");
    assert!(message.contains("thrust = \"lots\""), "{message}");
    let ScenarioErrorKind::Parse { error, .. } = e.kind() else {
        panic!("{message}")
    };
    let at = source.find("\"lots\"").unwrap();
    assert_eq!(error.span(), Some(at..at + "\"lots\"".len()));
    // Not TOML at all.
    let e = Scenario::from_toml_str("[profile\n", "bad.toml").unwrap_err();
    assert!(matches!(e.kind(), ScenarioErrorKind::Parse { .. }), "{e}");
    assert!(
        e.to_string()
            .starts_with("bad.toml: TOML parse error at line 1"),
        "{e}"
    );
}

#[test]
fn a_missing_file_names_the_file() {
    let e = Scenario::from_file("no/such/scenario.toml").unwrap_err();
    assert!(matches!(e.kind(), ScenarioErrorKind::Read(_)));
    assert!(
        e.to_string()
            .starts_with("no/such/scenario.toml: cannot read"),
        "{e}"
    );
    assert_eq!(e.field(), None);
}

/// The reader stops at [`scenario::MAX_SCENARIO_BYTES`]: `/dev/zero` and an
/// oversized file are refused at once (before, `/dev/zero` was read until
/// memory ran out).
#[test]
fn the_reader_has_a_size_limit() {
    #[cfg(unix)]
    {
        let e = Scenario::from_file("/dev/zero").unwrap_err();
        assert!(
            matches!(e.kind(), ScenarioErrorKind::TooLarge { limit } if *limit == scenario::MAX_SCENARIO_BYTES),
            "{e}"
        );
        assert!(
            e.to_string()
                .starts_with("/dev/zero: is not a scenario: longer than")
        );
    }
    let dir = std::env::temp_dir().join(format!("scenario-size-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let big = dir.join("big.toml");
    let mut text = MINIMAL.to_owned();
    text += &"# padding\n".repeat(scenario::MAX_SCENARIO_BYTES as usize / 10 + 1);
    std::fs::write(&big, &text).unwrap();
    let e = Scenario::from_file(&big).unwrap_err();
    assert!(
        matches!(e.kind(), ScenarioErrorKind::TooLarge { .. }),
        "{e}"
    );
    // Just under the limit, the same text reads.
    text.truncate(scenario::MAX_SCENARIO_BYTES as usize);
    std::fs::write(&big, &text).unwrap();
    Scenario::from_file(&big).unwrap_or_else(|e| panic!("{e}"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Messages print large and tiny numbers in a few digits (before, `1e300`
/// printed as 301 digits).
#[test]
fn numbers_in_messages_are_short() {
    let text = format!("{MINIMAL}[simulation]\nt_end = 1e300\noutput_dt = 1e301\n");
    let e = Scenario::from_toml_str(&text, "big.toml").unwrap_err();
    let message = e.to_string();
    assert!(
        message.contains("must not exceed simulation.t_end = 1e300, got 1e301"),
        "{message}"
    );
    assert_eq!(scenario::Num(0.01).to_string(), "0.01");
    assert_eq!(scenario::Num(20.0).to_string(), "20");
    assert_eq!(scenario::Num(1e-308).to_string(), "1e-308");
    assert_eq!(scenario::Num(-3e20).to_string(), "-3e20");
    let e = Scenario::from_toml_str(
        &format!("{MINIMAL}[simulation]\nmax_output_rows = 0\n"),
        "zero.toml",
    )
    .unwrap_err();
    assert_eq!(e.field(), Some("simulation.max_output_rows"), "{e}");
}

#[test]
fn a_flexible_table_sets_the_rod_mass_from_the_material() {
    use lagrangian_models::flexible::Material;
    for (name, material) in [
        ("flexible-aluminium.toml", Material::Aluminium),
        ("flexible-steel.toml", Material::Steel),
    ] {
        let s = shipped(name);
        let f = s.flexible.expect("a [flexible] table");
        assert_eq!(f.material, Some(material));
        assert_eq!(f.modes, 3);
        assert_eq!(f.youngs_modulus, material.youngs_modulus());
        assert_eq!(f.density, material.density());
        let p = s.parameters;
        let mass = material.density() * std::f64::consts::PI * p.r * p.r * p.l;
        assert!(
            (p.mr - mass).abs() <= 1e-15 * mass,
            "{} against {mass}",
            p.mr
        );
    }
    // Explicit modulus and density.
    let s = Scenario::from_toml_str(
        &format!("{MINIMAL}[flexible]\nmodes = 6\nyoungs_modulus = 1e9\ndensity = 1000.0\n"),
        "explicit",
    )
    .unwrap();
    let f = s.flexible.unwrap();
    assert_eq!(
        (f.modes, f.material, f.youngs_modulus, f.density),
        (6, None, 1e9, 1000.0)
    );
    // Without the table nothing changes.
    assert_eq!(shipped("default.toml").flexible, None);
}
