//! The hand-derivation checker on the brick-rod: the correct hand-written
//! equations pass with no entry flagged, and each kind of mistake a student
//! makes is caught at its entry, and only there, with the diagnosis the
//! numbers allow.

use lagrangian::nalgebra::{Matrix3, Vector2, Vector3};
use lagrangian::runtime::System;
use lagrangian::runtime::check::{Check, Diagnosis, EntryIndex, Parameters, Report, equations};
use lagrangian_models::brick_rod::{BrickRodParams, BrickRods, HandWritten, hand_written};

fn params(p: &Parameters) -> BrickRodParams {
    BrickRodParams {
        mb: p["mb"],
        w: p["w"],
        l: p["l"],
        r: p["r"],
        mr: p["mr"],
        g: p["g"],
    }
}

fn check() -> Check<3, 2> {
    use std::f64::consts::PI;
    Check::builder()
        .coordinates([-5.0..5.0, -PI..PI, -PI..PI])
        .velocities([-3.0..3.0, -6.0..6.0, -6.0..6.0])
        .inputs([-2.0..2.0, -2.0..2.0])
        .parameter("mb", 0.5..5.0)
        .parameter("w", 0.1..0.5)
        .parameter("l", 0.3..2.0)
        .parameter("r", 0.01..0.2)
        .parameter("mr", 0.1..2.0)
        .parameter("g", 9.0..10.0)
        .seed(3)
        .samples(400)
        .build()
        .unwrap()
}

/// A change to the mass matrix of `brick-rod.md`, given (p, q).
type MassMistake = fn(&BrickRodParams, &Vector3<f64>, &mut Matrix3<f64>);
/// A change to its right-hand side, given (p, q, q̇, u).
type ForcingMistake =
    fn(&BrickRodParams, &Vector3<f64>, &Vector3<f64>, &Vector2<f64>, &mut Vector3<f64>);

/// The equations of `brick-rod.md` with one change to M and one to f.
fn with_mistake(mass: MassMistake, force: ForcingMistake) -> Report {
    check().run(|p| {
        let p = params(p);
        let hand = equations(
            move |_t, q: &Vector3<f64>| {
                let mut m = hand_written::mass_matrix(&p, q);
                mass(&p, q, &mut m);
                m
            },
            move |_t, q: &Vector3<f64>, v: &Vector3<f64>, u: &Vector2<f64>| {
                let mut f = hand_written::forcing(&p, q, v, u);
                force(&p, q, v, u, &mut f);
                f
            },
        );
        (BrickRods::from(p), hand)
    })
}

fn no_change_m(_: &BrickRodParams, _: &Vector3<f64>, _: &mut Matrix3<f64>) {}
fn no_change_f(
    _: &BrickRodParams,
    _: &Vector3<f64>,
    _: &Vector3<f64>,
    _: &Vector2<f64>,
    _: &mut Vector3<f64>,
) {
}

fn wrong(report: &Report) -> Vec<(EntryIndex, Diagnosis)> {
    report
        .wrong()
        .map(|e| (e.index, e.diagnosis.unwrap()))
        .collect()
}

/// Each wrong entry's line carries the derived expression when the derived
/// system provides it, and nothing in its place when it does not.
fn assert_derived_texts(report: &Report) {
    let derived = BrickRods::default();
    let text = report.to_string();
    for e in report.wrong() {
        let expected = match e.index {
            EntryIndex::Mass(i, j) => derived.mass_matrix_entry_text(i, j),
            EntryIndex::Forcing(i) => derived.forcing_entry_text(i),
        };
        assert_eq!(e.derived_text, expected);
        let line = text
            .lines()
            .find(|l| l.starts_with(&format!("{}: ", e.index)))
            .unwrap();
        match expected {
            Some(t) => assert!(line.ends_with(&format!("; derived: {t}")), "{line}"),
            None => assert!(!line.contains("derived:"), "{line}"),
        }
    }
}

#[test]
fn the_hand_written_equations_pass() {
    let report = check().run(|p| {
        let p = params(p);
        (BrickRods::from(p), HandWritten(p))
    });
    println!("{report}");
    assert!(report.passed(), "{report}");
    assert_eq!(report.wrong().count(), 0);
    assert_eq!(report.entries.len(), 12);
    // Rounding apart, the two agree: far inside the tolerance.
    let worst = report.worst().unwrap();
    assert!(worst.worst_relative < 1e-12, "{worst}");
    // And so do the free functions, given as closures.
    assert!(with_mistake(no_change_m, no_change_f).passed());
}

#[test]
fn a_missing_factor() {
    // The rod's centre at l from the pivot instead of l/2, in M[0][1] only.
    let report = with_mistake(|p, q, m| m[(0, 1)] = p.l * p.mr * q[1].cos(), no_change_f);
    println!("{report}");
    assert_eq!(
        wrong(&report),
        [(EntryIndex::Mass(0, 1), Diagnosis::Factor(2.0))]
    );
    assert!(
        report
            .to_string()
            .contains("M[0][1]: yours misses a factor ½ (yours is 2× the derived)")
    );
    assert_derived_texts(&report);
}

#[test]
fn a_sign() {
    let report = with_mistake(no_change_m, |_, _, _, _, f| f[1] = -f[1]);
    assert_eq!(wrong(&report), [(EntryIndex::Forcing(1), Diagnosis::Sign)]);
    assert!(
        report
            .to_string()
            .contains("f[1]: yours has the wrong sign")
    );
    assert_derived_texts(&report);
}

#[test]
fn a_transposed_index() {
    // cos θ1 where cos θ2 belongs: M[0][2] is the derived M[0][1].
    let report = with_mistake(
        |p, q, m| m[(0, 2)] = 0.5 * p.l * p.mr * q[1].cos(),
        no_change_f,
    );
    assert_eq!(
        wrong(&report),
        [(
            EntryIndex::Mass(0, 2),
            Diagnosis::Matches(EntryIndex::Mass(0, 1))
        )]
    );
    // The gravity torque of rod 1 in rod 2's row: f[2] is the derived f[1].
    let report = with_mistake(no_change_m, |p, q, _, u, f| {
        f[2] = 0.5 * p.l * (u[0] - p.mr * p.g * q[1].sin());
    });
    println!("{report}");
    assert_eq!(
        wrong(&report),
        [(
            EntryIndex::Forcing(2),
            Diagnosis::Matches(EntryIndex::Forcing(1))
        )]
    );
    assert!(
        report
            .to_string()
            .contains("f[2]: yours is the derived f[1]")
    );
    assert_derived_texts(&report);
}

#[test]
fn a_missing_term() {
    // A thin rod's inertia about its end, mr l²/3: the radius term missing.
    let report = with_mistake(
        |p, _, m| {
            m[(1, 1)] = p.mr * p.l * p.l / 3.0;
            m[(2, 2)] = p.mr * p.l * p.l / 3.0;
        },
        no_change_f,
    );
    println!("{report}");
    assert_eq!(
        wrong(&report),
        [
            (EntryIndex::Mass(1, 1), Diagnosis::Differs),
            (EntryIndex::Mass(2, 2), Diagnosis::Differs),
        ]
    );
    // The missing term is 3 mr r²/12: at the worst state, that is the difference.
    let e = report.entry(EntryIndex::Mass(1, 1)).unwrap();
    let (mr, r) = (e.worst.parameters["mr"], e.worst.parameters["r"]);
    assert!((e.worst_difference - mr * r * r / 4.0).abs() < 1e-12 * e.scale);
    // The centripetal terms of f[0] forgotten.
    let report = with_mistake(no_change_m, |p, q, v, _, f| {
        f[0] -= 0.5 * p.l * p.mr * (q[1].sin() * v[1] * v[1] + q[2].sin() * v[2] * v[2]);
    });
    assert_eq!(
        wrong(&report),
        [(EntryIndex::Forcing(0), Diagnosis::Differs)]
    );
    assert_derived_texts(&report);
}

#[test]
fn a_wrong_entry() {
    // One rod's mass in the brick's entry, and an entry left out altogether.
    let report = with_mistake(
        |p, _, m| {
            m[(0, 0)] = p.mb + p.mr;
            m[(2, 0)] = 0.0;
        },
        no_change_f,
    );
    println!("{report}");
    assert_eq!(
        wrong(&report),
        [
            (EntryIndex::Mass(0, 0), Diagnosis::Differs),
            (EntryIndex::Mass(2, 0), Diagnosis::Missing),
        ]
    );
    // A coupling between the rods that is not there.
    let report = with_mistake(|p, _, m| m[(1, 2)] = 0.1 * p.mr, no_change_f);
    assert_eq!(
        wrong(&report),
        [(EntryIndex::Mass(1, 2), Diagnosis::ShouldBeZero)]
    );
    assert_derived_texts(&report);
}
