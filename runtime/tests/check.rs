//! The hand-derivation checker on a cart with a swinging rod: every kind of
//! mistake is flagged and diagnosed, correct equations pass however they are
//! written, and the report prints the derived text beside each wrong entry.

use lagrangian_runtime::System;
use lagrangian_runtime::check::{
    Check, CheckError, Diagnosis, EntryIndex, Parameters, Report, equations,
};
use nalgebra::{SMatrix, SVector};

type V2 = SVector<f64, 2>;
type M2 = SMatrix<f64, 2, 2>;

/// A cart of mass `mc` on a rail (x) with a uniform rod of mass `m` and
/// length `l` pinned to it (θ from the downward vertical), pushed by `u`;
/// stands in for a derived system, with the texts of its entries.
#[derive(Debug, Clone, Copy)]
struct CartRod {
    mc: f64,
    m: f64,
    l: f64,
    g: f64,
}

impl CartRod {
    fn from(p: &Parameters) -> Self {
        CartRod {
            mc: p["mc"],
            m: p["m"],
            l: p["l"],
            g: p["g"],
        }
    }
}

impl System<2, 1> for CartRod {
    const COORDINATES: [&'static str; 2] = ["x", "theta"];
    const INPUTS: [&'static str; 1] = ["u"];

    fn mass_matrix(&self, _t: f64, q: &V2) -> M2 {
        let c = 0.5 * self.m * self.l * q[1].cos();
        M2::new(self.mc + self.m, c, c, self.m * self.l * self.l / 3.0)
    }

    fn forcing(&self, _t: f64, q: &V2, v: &V2, u: &SVector<f64, 1>) -> V2 {
        let (s, _) = q[1].sin_cos();
        V2::new(
            0.5 * self.m * self.l * s * v[1] * v[1] + u[0],
            -0.5 * self.m * self.g * self.l * s,
        )
    }

    fn kinetic_energy(&self, t: f64, q: &V2, v: &V2) -> f64 {
        0.5 * v.dot(&(self.mass_matrix(t, q) * v))
    }

    fn potential_energy(&self, _t: f64, q: &V2) -> f64 {
        -0.5 * self.m * self.g * self.l * q[1].cos()
    }

    fn generalized_forces(&self, _t: f64, _q: &V2, _v: &V2, u: &SVector<f64, 1>) -> V2 {
        V2::new(u[0], 0.0)
    }

    fn momenta(&self, t: f64, q: &V2, v: &V2) -> V2 {
        self.mass_matrix(t, q) * v
    }

    fn mass_matrix_entry_text(&self, i: usize, j: usize) -> Option<&'static str> {
        match (i, j) {
            (0, 0) => Some("m + mc"),
            (0, 1) | (1, 0) => Some("½·l·m·cos θ"),
            (1, 1) => Some("⅓·l²·m"),
            _ => None,
        }
    }

    fn forcing_entry_text(&self, i: usize) -> Option<&'static str> {
        ["u + ½·l·m·θ̇²·sin θ", "-½·g·l·m·sin θ"].get(i).copied()
    }
}

fn check() -> Check<2, 1> {
    Check::builder()
        .coordinates([-2.0..2.0, -3.2..3.2])
        .velocities([-3.0..3.0, -6.0..6.0])
        .inputs([-5.0..5.0])
        .parameter("mc", 0.5..5.0)
        .parameter("m", 0.1..2.0)
        .parameter("l", 0.2..2.0)
        .parameter("g", 9.0..10.0)
        .seed(17)
        .samples(300)
        .build()
        .unwrap()
}

/// Runs the check against the derived cart with hand equations where
/// `mass` and `forcing` may change the correct entries.
fn with_mistake(
    mass: impl Fn(&CartRod, &V2, M2) -> M2 + Copy,
    forcing: impl Fn(&CartRod, &V2, &V2, V2) -> V2 + Copy,
) -> Report {
    check().run(|p| {
        let s = CartRod::from(p);
        let hand = equations(
            move |t, q: &V2| mass(&s, q, s.mass_matrix(t, q)),
            move |t, q: &V2, v: &V2, u: &SVector<f64, 1>| forcing(&s, q, v, s.forcing(t, q, v, u)),
        );
        (s, hand)
    })
}

fn wrong(report: &Report) -> Vec<(EntryIndex, Diagnosis)> {
    report
        .wrong()
        .map(|e| (e.index, e.diagnosis.unwrap()))
        .collect()
}

#[test]
fn correct_equations_pass_whatever_the_order_of_operations() {
    // The same equations written another way: rounding differs, nothing is wrong.
    let report = check().run(|p| {
        let s = CartRod::from(p);
        let hand = equations(
            move |_t, q: &V2| {
                let c = (q[1] + std::f64::consts::FRAC_PI_2).sin() * s.l * s.m / 2.0;
                M2::new(s.m + s.mc, c, c, s.l * (s.l * s.m) * (1.0 / 3.0))
            },
            move |_t, q: &V2, v: &V2, u: &SVector<f64, 1>| {
                let s1 = q[1].sin();
                V2::new(
                    u[0] + (v[1] * v[1] * s1) * (s.l * s.m) / 2.0,
                    -(s.g * s.l * s.m * s1) / 2.0,
                )
            },
        );
        (s, hand)
    });
    println!("{report}");
    assert!(report.passed(), "{report}");
    assert!(report.to_string().ends_with("all agree"));
    assert_eq!(report.entries.len(), 6);
    // The rounding differences are far below the tolerance.
    for e in &report.entries {
        assert!(e.worst_relative < 1e-13, "{e}");
    }
}

#[test]
fn a_missing_factor_is_read_off_the_ratio() {
    let report = with_mistake(
        |s, q, mut m| {
            m[(0, 1)] = s.m * s.l * q[1].cos();
            m
        },
        |_, _, _, f| f,
    );
    println!("{report}");
    assert_eq!(
        wrong(&report),
        [(EntryIndex::Mass(0, 1), Diagnosis::Factor(2.0))]
    );
    let text = report.to_string();
    assert!(
        text.contains(
            "M[0][1]: yours misses a factor ½ (yours is 2× the derived); derived: ½·l·m·cos θ"
        ),
        "{text}"
    );
    let e = report.entry(EntryIndex::Mass(0, 1)).unwrap();
    // Yours is twice the derived: the worst difference is the derived itself.
    assert_eq!(e.yours, 2.0 * e.derived);
    assert_eq!(e.worst_difference, e.derived.abs());
    assert!((e.worst_relative - 0.5).abs() < 1e-12);
    // The state of the worst sample is the one whose entry is largest.
    assert_eq!(e.worst.q[1].0, "theta");
    assert_eq!(e.worst.parameters.names(), ["mc", "m", "l", "g"]);
    let at = &e.worst;
    let largest = 0.5 * at.parameters["m"] * at.parameters["l"] * at.q[1].1.cos();
    assert_eq!(largest.abs(), e.scale / 2.0);
}

#[test]
fn a_sign_a_swapped_index_and_a_missing_entry() {
    let report = with_mistake(
        |s, _, mut m| {
            // M[1][0] written with M[1][1]'s expression.
            m[(1, 0)] = s.m * s.l * s.l / 3.0;
            m
        },
        |_, _, _, f| V2::new(f[0], -f[1]),
    );
    println!("{report}");
    assert_eq!(
        wrong(&report),
        [
            (
                EntryIndex::Mass(1, 0),
                Diagnosis::Matches(EntryIndex::Mass(1, 1))
            ),
            (EntryIndex::Forcing(1), Diagnosis::Sign),
        ]
    );
    assert!(
        report
            .to_string()
            .contains("f[1]: yours has the wrong sign; derived: -½·g·l·m·sin θ")
    );
    assert!(
        report
            .to_string()
            .contains("M[1][0]: yours is the derived M[1][1]")
    );

    let missing = with_mistake(
        |_, _, mut m| {
            m[(0, 1)] = 0.0;
            m[(1, 0)] = 0.0;
            m
        },
        |_, _, _, f| f,
    );
    assert_eq!(
        wrong(&missing),
        [
            (EntryIndex::Mass(0, 1), Diagnosis::Missing),
            (EntryIndex::Mass(1, 0), Diagnosis::Missing),
        ]
    );
}

#[test]
fn a_missing_term_and_a_wrong_term_differ() {
    // The centripetal term of f[0] forgotten.
    let report = with_mistake(|_, _, m| m, |_, _, _, f| f);
    assert!(report.passed());
    let report = with_mistake(
        |_, _, m| m,
        |s, q, v, f| V2::new(f[0] - 0.5 * s.m * s.l * q[1].sin() * v[1] * v[1], f[1]),
    );
    println!("{report}");
    assert_eq!(
        wrong(&report),
        [(EntryIndex::Forcing(0), Diagnosis::Differs)]
    );
    // A rod's inertia about its end taken about its centre: m l²/12, a
    // constant factor ¼ that the ratio shows.
    let report = with_mistake(
        |s, _, mut m| {
            m[(1, 1)] = s.m * s.l * s.l / 12.0;
            m
        },
        |_, _, _, f| f,
    );
    assert_eq!(
        wrong(&report),
        [(EntryIndex::Mass(1, 1), Diagnosis::Factor(0.25))]
    );
    assert!(
        report
            .to_string()
            .contains("M[1][1]: yours misses a factor 4 (yours is ¼× the derived)")
    );
    // A term a millionth of the entry is still a mistake.
    let report = with_mistake(
        |s, _, mut m| {
            m[(0, 0)] += 1e-6 * s.m;
            m
        },
        |_, _, _, f| f,
    );
    assert_eq!(
        wrong(&report),
        [(EntryIndex::Mass(0, 0), Diagnosis::Differs)]
    );
    // An entry that should be zero, and one that is NaN.
    let report = with_mistake(
        |_, _, m| m,
        |s, _, _, f| V2::new(f[0], f[1] + if s.l > 1.0 { f64::NAN } else { 0.0 }),
    );
    assert_eq!(
        wrong(&report),
        [(EntryIndex::Forcing(1), Diagnosis::NotFinite)]
    );
}

/// Two uncoupled springs: M[0][1] = M[1][0] = 0 exactly on the derived side.
struct Springs {
    a: f64,
    b: f64,
}

impl System<2, 0> for Springs {
    const COORDINATES: [&'static str; 2] = ["x", "y"];
    const INPUTS: [&'static str; 0] = [];
    fn mass_matrix(&self, _t: f64, _q: &V2) -> M2 {
        M2::new(self.a, 0.0, 0.0, self.b)
    }
    fn forcing(&self, _t: f64, q: &V2, _v: &V2, _u: &SVector<f64, 0>) -> V2 {
        V2::new(-self.a * q[0], -self.b * q[1])
    }
    fn kinetic_energy(&self, _t: f64, _q: &V2, v: &V2) -> f64 {
        0.5 * (self.a * v[0] * v[0] + self.b * v[1] * v[1])
    }
    fn potential_energy(&self, _t: f64, q: &V2) -> f64 {
        0.5 * (self.a * q[0] * q[0] + self.b * q[1] * q[1])
    }
    fn generalized_forces(&self, _t: f64, _q: &V2, _v: &V2, _u: &SVector<f64, 0>) -> V2 {
        V2::zeros()
    }
    fn momenta(&self, _t: f64, _q: &V2, v: &V2) -> V2 {
        V2::new(self.a * v[0], self.b * v[1])
    }
}

/// Yours adds `coupling · a` to M[0][1] of the springs.
fn coupled(coupling: f64) -> Report {
    Check::<2, 0>::builder()
        .parameter("a", 1.0..3.0)
        .parameter("b", 1.0..3.0)
        .build()
        .unwrap()
        .run(move |p| {
            let s = Springs {
                a: p["a"],
                b: p["b"],
            };
            let (a, b) = (s.a, s.b);
            let hand = equations(
                move |_t, _q: &V2| M2::new(a, coupling * a, 0.0, b),
                move |_t, q: &V2, _v: &V2, _u: &SVector<f64, 0>| V2::new(-a * q[0], -b * q[1]),
            );
            (s, hand)
        })
}

#[test]
fn a_structural_zero_with_rounding_noise_is_not_a_mistake() {
    // 0.1 + 0.2 − 0.3 = 5.6e-17: noise, relative to M's scale, not to the
    // entry's own (which is nothing but the noise).
    let noise = 0.1 + 0.2 - 0.3;
    assert!(noise != 0.0);
    let report = coupled(noise);
    assert!(report.passed(), "{report}");
    let e = report.entry(EntryIndex::Mass(0, 1)).unwrap();
    assert!(
        e.worst_relative > 0.5 && e.worst_difference < e.tolerance,
        "{e}"
    );
    // A real coupling, a millionth of the mass, is a mistake.
    let report = coupled(1e-6);
    assert_eq!(
        wrong(&report),
        [(EntryIndex::Mass(0, 1), Diagnosis::ShouldBeZero)]
    );
    assert!(report.to_string().contains("M[0][1]: yours should be 0\n"));
}

#[test]
fn the_same_seed_draws_the_same_samples() {
    let mistake = |s: &CartRod, q: &V2, mut m: M2| {
        m[(0, 1)] = s.m * s.l * q[1].cos();
        m
    };
    let a = with_mistake(mistake, |_, _, _, f| f);
    let b = with_mistake(mistake, |_, _, _, f| f);
    assert_eq!(a, b);
    let other = Check::builder()
        .coordinates([-2.0..2.0, -3.2..3.2])
        .parameter("mc", 1.0)
        .parameter("m", 1.0)
        .parameter("l", 1.0)
        .parameter("g", 9.81)
        .seed(18)
        .build()
        .unwrap()
        .run(|p| {
            let s = CartRod::from(p);
            (
                s,
                equations(
                    move |t, q: &V2| mistake(&s, q, s.mass_matrix(t, q)),
                    move |t, q: &V2, v: &V2, u: &SVector<f64, 1>| s.forcing(t, q, v, u),
                ),
            )
        });
    let (e, f) = (
        a.entry(EntryIndex::Mass(0, 1)).unwrap(),
        other.entry(EntryIndex::Mass(0, 1)).unwrap(),
    );
    assert_ne!(e.worst, f.worst);
    // Fixed parameters are their values.
    assert_eq!(f.worst.parameters.values(), [1.0, 1.0, 1.0, 9.81]);
    assert_eq!(other.samples, 256);
}

#[test]
fn invalid_options_are_errors() {
    let err = |b: lagrangian_runtime::check::CheckBuilder<2, 1>| b.build().unwrap_err();
    let e: CheckError = err(Check::builder().coordinates([0.0..1.0, 2.0..1.0]));
    assert_eq!(
        e.to_string(),
        "invalid option `coordinates[1]`: the interval [2, 1] is empty"
    );
    let e = err(Check::builder().inputs([f64::NAN]));
    assert_eq!(e.option, "inputs[0]");
    let e = err(Check::builder().parameter("m", 1.0).parameter("m", 2.0));
    assert_eq!(
        e.to_string(),
        "invalid option `parameter `m``: declared twice"
    );
    assert_eq!(err(Check::builder().samples(0)).option, "samples");
    assert_eq!(err(Check::builder().tolerance(0.0)).option, "tolerance");
    assert_eq!(err(Check::builder().time(1.0..0.0)).option, "time");
}
