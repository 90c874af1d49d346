//! The thrust sweep's core (`examples/thrust_sweep.rs`) on a small grid, and
//! the swing-free burn on the symbolic linearization.
//!
//! The swing-free residual swing is odd in the thrust (mirror symmetry
//! x → −x, θ → −θ) and vanishes in the linear limit, so at small thrust it
//! goes as thrust³: amplitude ∝ thrust, times the phase error of the
//! amplitude-dependent period, ∝ amplitude². A bang-coast-bang's residual is
//! already there in the linear limit and goes as thrust.

use lagrangian_jobs::thrust_sweep;

use lagrangian::runtime::input::SwingFree;
use lagrangian_models::brick_rod::{BrickRodParams, BrickRods};
use thrust_sweep::{Kind, log_log_slope, run_point, sweep};

fn sci(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.3e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// At a fixed distance the coast, and with it the phase at which the second
/// pulse meets the first one's swing, changes with the thrust, which bends the
/// power law; at a fixed coast (distance ∝ thrust) the law is clean.
#[test]
fn swing_free_residual_grows_as_thrust_cubed() {
    let p = BrickRodParams::default();
    let thrusts = [0.025, 0.05, 0.1, 0.2];
    // distance = 8 m/N · thrust: coast = 8 · 3 / (2 · 1.419) − 1.419 ≈ 7.04 s.
    let fixed_coast: Vec<_> = thrusts
        .iter()
        .map(|&t| {
            let sf = run_point(&p, Kind::SwingFree, t, 8.0 * t).unwrap();
            let bang = run_point(&p, Kind::BangCoastBang, t, 8.0 * t).unwrap();
            (sf, bang)
        })
        .collect();
    let sf: Vec<f64> = fixed_coast.iter().map(|r| r.0.residual_swing).collect();
    let bang: Vec<f64> = fixed_coast.iter().map(|r| r.1.residual_swing).collect();
    let (k_sf, k_bang) = (log_log_slope(&thrusts, &sf), log_log_slope(&thrusts, &bang));
    println!(
        "fixed coast: swing-free residual [{}], exponent {k_sf:.3}",
        sci(&sf)
    );
    println!(
        "fixed coast: bang-coast-bang residual [{}], exponent {k_bang:.3}",
        sci(&bang)
    );
    assert!(sf.windows(2).all(|w| w[1] > w[0]), "{sf:?}");
    assert!((k_sf - 3.0).abs() < 0.1, "swing-free exponent {k_sf}");
    assert!(
        (k_bang - 1.0).abs() < 0.05,
        "bang-coast-bang exponent {k_bang}"
    );

    // The sweep itself, at a fixed distance of 2 m.
    let results = sweep(&p, &[2.0], &thrusts, || {}).unwrap();
    let pairs: Vec<_> = results.iter().map(|r| r.2.unwrap()).collect();
    let sf: Vec<f64> = pairs.iter().map(|p| p.swing_free.residual_swing).collect();
    let bang: Vec<f64> = pairs.iter().map(|p| p.bang.residual_swing).collect();
    let k_sf = log_log_slope(&thrusts, &sf);
    println!(
        "2 m: swing-free residual [{}], exponent {k_sf:.3}",
        sci(&sf)
    );
    println!("2 m: bang-coast-bang residual [{}]", sci(&bang));
    assert!(sf.windows(2).all(|w| w[1] > w[0]), "{sf:?}");
    assert!((k_sf - 3.0).abs() < 0.5, "swing-free exponent {k_sf}");
    for pair in &pairs {
        assert!(pair.ratio() > 100.0, "ratio {}", pair.ratio());
        // The brick reaches the target up to the swing coupling of x.
        assert!((pair.swing_free.final_x - 2.0).abs() < 0.05);
    }
}

#[test]
fn swing_free_is_infeasible_when_the_distance_is_too_short() {
    let p = BrickRodParams::default();
    // Two one-period burns at 5 N cover a·burn² = (2·5/3)·1.419² ≈ 6.7 m.
    let e = run_point(&p, Kind::SwingFree, 5.0, 2.0).unwrap_err();
    let thrust_sweep::PointError::Infeasible(why) = &e else {
        panic!("not Infeasible: {e}")
    };
    assert!(
        why.contains("distance 2 is too short for thrust 5") && why.contains("so coast would be -"),
        "{why}"
    );
    assert_eq!(e.to_string(), format!("infeasible: {why}"));
    let results = sweep(&p, &[2.0], &[5.0], || {}).unwrap();
    assert!(results[0].2.is_none());
}

/// The swing-free burn from the symbolic Jacobians of the generated model
/// against the closed-form symmetric period of brick-rod.md. Finite
/// differences (runtime/tests/inputs.rs, hand-written model) hold it to 1e-9
/// relative; symbolically it is rounding only (measured: exactly equal), held here to
/// 1e-14, five orders tighter.
#[test]
fn swing_free_burn_from_symbolic_jacobians_matches_closed_form() {
    let p = BrickRodParams::default();
    let j = p.mr * (4.0 * p.l * p.l + 3.0 * p.r * p.r) / 12.0;
    let omega_s =
        (p.mr * p.g * p.l / 2.0 / (j - (p.l * p.mr).powi(2) / (2.0 * (p.mb + 2.0 * p.mr)))).sqrt();
    let period = std::f64::consts::TAU / omega_s;
    let free = SwingFree::builder(1.0).build(&BrickRods::from(p)).unwrap();
    let err = (free.burn() / period - 1.0).abs();
    println!(
        "burn {} s, closed form {period} s, rel. err {err:e}",
        free.burn()
    );
    assert!(err < 1e-14, "{err:e}");
}

/// Arguments that cannot give a sweep, or one too large to hold, are refused
/// before any work, naming the argument (before: `--points` of u64::MAX
/// panicked, 10⁸ aborted on a 4.8 GB allocation, and NaN, infinite, zero and
/// negative distances or an infinite `--max-thrust` ran, every point
/// infeasible).
#[test]
fn bad_arguments_are_refused_before_the_sweep() {
    use thrust_sweep::{SweepOptions, run};
    let good = SweepOptions {
        out: std::env::temp_dir().join(format!("thrust-sweep-args-{}", std::process::id())),
        points: 2,
        min_thrust: 0.05,
        max_thrust: 5.0,
        distances: vec![2.0, 5.0],
    };
    good.validate().unwrap();
    let cases: Vec<(SweepOptions, &str, &str)> = vec![
        (
            SweepOptions {
                points: u64::MAX,
                ..good.clone()
            },
            "`--points`",
            "from 1 to 10000",
        ),
        (
            SweepOptions {
                points: 100_000_000,
                ..good.clone()
            },
            "`--points`",
            "from 1 to 10000",
        ),
        (
            SweepOptions {
                points: 0,
                ..good.clone()
            },
            "`--points`",
            "got 0",
        ),
        (
            SweepOptions {
                points: 10_000,
                distances: vec![1.0; 11],
                ..good.clone()
            },
            "`--points`",
            "110000 pairs",
        ),
        (
            SweepOptions {
                distances: vec![f64::NAN],
                ..good.clone()
            },
            "`--distances`",
            "got NaN",
        ),
        (
            SweepOptions {
                distances: vec![2.0, f64::INFINITY],
                ..good.clone()
            },
            "`--distances`",
            "got inf",
        ),
        (
            SweepOptions {
                distances: vec![0.0],
                ..good.clone()
            },
            "`--distances`",
            "got 0",
        ),
        (
            SweepOptions {
                distances: vec![-2.0],
                ..good.clone()
            },
            "`--distances`",
            "got -2",
        ),
        (
            SweepOptions {
                distances: vec![],
                ..good.clone()
            },
            "`--distances`",
            "got 0",
        ),
        (
            SweepOptions {
                max_thrust: f64::INFINITY,
                ..good.clone()
            },
            "`--max-thrust`",
            "got inf",
        ),
        (
            SweepOptions {
                min_thrust: 0.0,
                ..good.clone()
            },
            "`--min-thrust`",
            "got 0",
        ),
        (
            SweepOptions {
                max_thrust: 0.01,
                ..good.clone()
            },
            "`--max-thrust`",
            "below --min-thrust",
        ),
    ];
    for (options, argument, contains) in cases {
        let e = run(&options, || panic!("no run may start")).unwrap_err();
        let message = e.to_string();
        eprintln!("{message}");
        assert!(message.starts_with(argument), "{message}");
        assert!(message.contains(contains), "{message}");
        assert!(!good.out.exists(), "nothing created");
    }
}
