//! The brick-rod job end to end through `brick_rod::run`: the files it writes, the
//! CSV's exact shape, the summary's figures, and every kind of bad scenario
//! refused with the field named and nothing left in the output directory.

mod support;

use lagrangian_jobs::brick_rod;

use std::path::{Path, PathBuf};

use brick_rod::{AppError, Options};
use support::Cleanup;

/// A fresh, not yet existing path under the system temp dir.
fn temp_path(tag: &str) -> PathBuf {
    support::temp_path("brick_rod_job", tag)
}

/// Writes `text` to a scenario file named `name` in a fresh directory.
fn scenario_file(name: &str, text: &str) -> (PathBuf, PathBuf) {
    let dir = temp_path("scenario");
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join(name);
    std::fs::write(&file, text).unwrap();
    (dir, file)
}

/// Names in a directory, sorted, including hidden ones.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Reads a CSV: the header and the rows as numbers.
fn read_csv(path: &Path) -> (String, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().to_owned();
    let rows = lines
        .map(|l| l.split(',').map(|x| x.parse::<f64>().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn default_run_writes_both_profiles_and_summarizes_them() {
    let out = temp_path("default");
    let _cleanup = Cleanup(vec![out.clone()]);
    let summary = brick_rod::run(&Options {
        scenario: None,
        out: out.clone(),
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let text = summary.to_string();
    eprintln!("{text}");

    let mut expected: Vec<String> = vec![
        "comparison.png".into(),
        "comparison.svg".into(),
        "manifest.toml".into(),
        "summary.txt".into(),
    ];
    for profile in ["bang-coast-bang", "swing-free"] {
        expected.push(format!("{profile}.csv"));
        for figure in ["states", "model-error", "energy", "tip-paths"] {
            for ext in ["png", "svg"] {
                expected.push(format!("{profile}-{figure}.{ext}"));
            }
        }
    }
    expected.sort();
    assert_eq!(
        listing(&out),
        expected,
        "no temporary or staging file is left"
    );
    assert_eq!(summary.files.len(), expected.len());
    for file in &summary.files {
        assert!(
            std::fs::metadata(file).unwrap().len() > 500,
            "{}",
            file.display()
        );
    }

    for name in ["bang-coast-bang", "swing-free"] {
        let (header, rows) = read_csv(&out.join(format!("{name}.csv")));
        assert_eq!(header, brick_rod::CSV_COLUMNS.join(","));
        assert_eq!(rows.len(), 2001, "20 s / 0.01 s + 1 rows");
        assert_eq!(rows.last().unwrap()[0], 20.0);
    }

    let [bang, free] = [&summary.profiles[0], &summary.profiles[1]];
    assert_eq!((bang.kind, free.kind), ("bang-coast-bang", "swing-free"));
    for s in [bang, free] {
        assert!(
            s.hand_written.theta <= 1e-10 && s.hand_written.x <= 1e-10,
            "{s:?}"
        );
        assert!(
            s.newton_euler.theta <= 1e-10 && s.newton_euler.x <= 1e-10,
            "{s:?}"
        );
        assert!(s.max_energy_balance <= 1e-9, "{s:?}");
        assert!(s.momentum_drift.unwrap() <= 1e-10, "{s:?}");
        // The same rigid-body distance, 4 m, within the residual motion.
        assert!(
            (s.final_x - brick_rod::DEFAULT_DISTANCE).abs() < 0.3,
            "{s:?}"
        );
        assert!(s.stats[0].steps > 0 && s.stats[0].rhs_evaluations > 0);
    }
    assert!(summary.swing_ratio().unwrap() >= 50.0, "{text}");
    let periods = summary.periods.unwrap();
    assert!((periods.symmetric - 1.419).abs() < 5e-4);
    assert!((free.burn - periods.symmetric).abs() < 1e-12);
    for label in [
        "final displacement",
        "residual swing",
        "drift velocity",
        "peak angle",
        "energy",
        "Newton-Euler",
        "steps / rejected / evaluations",
    ] {
        assert!(text.contains(label), "summary lacks `{label}`:\n{text}");
    }
}

#[test]
fn scenario_csv_has_the_exact_header_and_one_row_per_output_time() {
    let (dir, file) = scenario_file(
        "short.toml",
        "[profile]\nkind = \"bang-coast-bang\"\nthrust = 0.5\nburn = 0.7\ncoast = 0.4\nstart = 0.2\n\
         [simulation]\nt_end = 3.0\noutput_dt = 0.01\n",
    );
    let out = temp_path("short");
    let _cleanup = Cleanup(vec![dir, out.clone()]);
    let summary = brick_rod::run(&Options {
        scenario: Some(file),
        out: out.clone(),
    })
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(summary.profiles.len(), 1);
    assert_eq!(summary.profiles[0].name, "short");

    let text = std::fs::read_to_string(out.join("short.csv")).unwrap();
    assert_eq!(
        text.lines().next().unwrap(),
        "t,x,theta1,theta2,x_dot,theta1_dot,theta2_dot,f1,f2,kinetic,potential,energy,\
         input_power,energy_balance,momentum_x,tip1[0],tip1[1],tip1[2],tip2[0],tip2[1],tip2[2]"
    );
    let (_, rows) = read_csv(&out.join("short.csv"));
    assert_eq!(rows.len(), 301, "t_end / output_dt + 1 = 3 / 0.01 + 1");
    // The default parameters: rods of l = 1 m at ±w/4 · l = ±0.075 m along z.
    let (l, z) = (1.0, 0.3 / 4.0);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), 21);
        // The rod tips, from the generated outputs, against the closed form
        // (x + l sin θ, −l cos θ, ±z) of the same row's state: the same
        // operations to the last bit or one rounding apart.
        let (x, th1, th2) = (row[1], row[2], row[3]);
        let tips = [
            x + l * th1.sin(),
            -l * th1.cos(),
            z,
            x + l * th2.sin(),
            -l * th2.cos(),
            -z,
        ];
        for (got, want) in row[15..].iter().zip(tips) {
            assert!(
                (got - want).abs() <= 4.0 * f64::EPSILON,
                "row {k}: {got} vs {want}"
            );
        }
        assert!(
            (row[0] - k as f64 * 0.01).abs() < 1e-12,
            "row {k}: t = {}",
            row[0]
        );
    }
    assert_eq!(rows.last().unwrap()[0], 3.0);
    // f1 = f2 = thrust during the first burn.
    let burning = rows.iter().find(|r| r[0] == 0.5).unwrap();
    assert_eq!((burning[7], burning[8]), (0.5, 0.5));
    assert!(listing(&out).iter().all(|n| !n.starts_with('.')));
}

/// A bad scenario gives an error naming `field`, and the output directory is
/// left as it was (absent, or empty).
fn assert_refused(text: &str, field: &str, contains: &str) {
    let (dir, file) = scenario_file("bad.toml", text);
    let missing_out = temp_path("bad-missing");
    let empty_out = temp_path("bad-empty");
    std::fs::create_dir_all(&empty_out).unwrap();
    let _cleanup = Cleanup(vec![dir, missing_out.clone(), empty_out.clone()]);
    for out in [&missing_out, &empty_out] {
        let e = brick_rod::run(&Options {
            scenario: Some(file.clone()),
            out: out.clone(),
        })
        .expect_err(text);
        let message = e.to_string();
        eprintln!("{message}");
        assert_eq!(e.field(), Some(field), "{message}");
        assert!(message.contains(field), "{message}");
        assert!(message.contains(contains), "{message}");
        assert!(message.contains("bad.toml"), "{message}");
    }
    assert!(!missing_out.exists(), "the output directory was created");
    assert_eq!(listing(&empty_out), Vec::<String>::new());
}

#[test]
fn unknown_key_is_refused() {
    assert_refused(
        "[parameters]\nmass = 2.0\n[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n",
        "parameters.mass",
        "unknown field",
    );
}

#[test]
fn wrong_type_is_refused() {
    assert_refused(
        "[profile]\nkind = \"swing-free\"\nthrust = \"one\"\ncoast = 1.0\n",
        "profile.thrust",
        "invalid type",
    );
}

#[test]
fn missing_field_is_refused() {
    assert_refused(
        "[profile]\nkind = \"bang-coast-bang\"\nburn = 1.0\ncoast = 1.0\n",
        "profile.thrust",
        "missing field",
    );
}

#[test]
fn negative_mass_is_refused() {
    assert_refused(
        "[parameters]\nmr = -0.5\n[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n",
        "parameters.mr",
        "must be positive",
    );
}

#[test]
fn swing_free_distance_too_short_for_the_thrust_is_refused() {
    // a = 2 thrust / (mb + 2 mr) = 2/3 m/s², burn ≈ 1.419 s: the burns alone
    // cover a burn² ≈ 1.34 m, so 0.5 m would need a negative coast.
    assert_refused(
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ndistance = 0.5\n",
        "profile.distance",
        "too short",
    );
}

#[test]
fn missing_scenario_file_is_refused() {
    let out = temp_path("no-file");
    let e = brick_rod::run(&Options {
        scenario: Some(PathBuf::from("no/such/scenario.toml")),
        out: out.clone(),
    })
    .unwrap_err();
    assert!(e.to_string().contains("no/such/scenario.toml"), "{e}");
    assert!(!out.exists());
}

/// An integration that blows up mid-run (RK4 far outside its stability
/// region) fails with the time, and removes the CSV it was streaming.
#[test]
fn failed_integration_names_the_time_and_leaves_no_file() {
    let (dir, file) = scenario_file(
        "unstable.toml",
        "[profile]\nkind = \"bang-coast-bang\"\nthrust = 1.0\nburn = 1.0\ncoast = 1.0\n\
         [simulation]\nt_end = 1000.0\nintegrator = \"rk4\"\ndt = 2.0\noutput_dt = 2.0\n",
    );
    let out = temp_path("unstable");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("keep.txt"), "not ours").unwrap();
    let _cleanup = Cleanup(vec![dir, out.clone()]);
    let e = brick_rod::run(&Options {
        scenario: Some(file),
        out: out.clone(),
    })
    .unwrap_err();
    let message = e.to_string();
    eprintln!("{message}");
    assert!(matches!(e, AppError::Simulation { .. }), "{message}");
    let t = e.time().unwrap();
    assert!(t > 0.0 && t <= 1000.0, "{message}");
    assert!(message.contains("t = "), "{message}");
    assert_eq!(listing(&out), vec!["keep.txt".to_string()]);
}

/// A scenario with a `[flexible]` table: the flexible rods' CSVs (modal
/// amplitudes, tip deflections) and figure appear with the rigid files, and
/// the summary names the rod mass.
#[test]
fn flexible_scenario_writes_the_flexible_files() {
    let (dir, file) = scenario_file(
        "flex.toml",
        "[profile]\nkind = \"bang-coast-bang\"\nthrust = 5.0\nburn = 0.7\ncoast = 0.4\nstart = 0.2\n\
         [simulation]\nt_end = 3.0\nrtol = 1e-9\natol = 1e-11\n\
         [flexible]\nmodes = 2\nmaterial = \"aluminium\"\n",
    );
    let out = temp_path("flex");
    let _cleanup = Cleanup(vec![dir, out.clone()]);
    let summary = brick_rod::run(&Options {
        scenario: Some(file),
        out: out.clone(),
    })
    .unwrap_or_else(|e| panic!("{e}"));
    let names = listing(&out);
    for name in [
        "flex.csv",
        "flex-flexible-bang-coast-bang.csv",
        "flex-flexible-swing-free.csv",
        "flex-flexible-tip-deflection.png",
        "flex-flexible-tip-deflection.svg",
        "flex-summary.txt",
        "flex-manifest.toml",
    ] {
        assert!(names.contains(&name.to_owned()), "{name} not in {names:?}");
    }
    let flexible = summary.flexible.as_ref().expect("the flexible part");
    assert_eq!(flexible.modes, 2);
    assert_eq!(flexible.runs.len(), 2);
    assert_eq!(flexible.runs[0].kind, "bang-coast-bang");
    assert_eq!(flexible.runs[1].kind, "swing-free");
    // Every model ran with the material's rod mass.
    let mass = 2700.0 * std::f64::consts::PI * 0.025 * 0.025 * 1.0;
    assert!((flexible.rod_mass - mass).abs() < 1e-12 * mass);
    let text = std::fs::read_to_string(out.join("flex-summary.txt")).unwrap();
    assert!(
        text.contains("rod mass rho pi r^2 l = 5.301438 kg"),
        "{text}"
    );

    let (header, rows) = read_csv(&out.join("flex-flexible-bang-coast-bang.csv"));
    assert_eq!(
        header,
        "t,x,theta1,theta2,a[0],a[1],b[0],b[1],x_dot,theta1_dot,theta2_dot,a[0]_dot,a[1]_dot,\
         b[0]_dot,b[1]_dot,f1,f2,kinetic,potential,bending,energy,input_power,energy_balance,\
         tip1,tip2,theta1_rigid,theta2_rigid"
    );
    assert_eq!(rows.len(), 301);
    let mut peak = 0.0_f64;
    for row in &rows {
        assert_eq!(row.len(), 27);
        // w(l) = Σ aₖ, φₖ(l) = 1.
        assert_eq!(row[23], row[4] + row[5]);
        assert_eq!(row[24], row[6] + row[7]);
        peak = peak.max(row[23].abs()).max(row[24].abs());
    }
    assert!(peak > 0.0, "the thrust bends the rods");
    assert_eq!(peak, flexible.runs[0].peak_tip_deflection);
    assert!(listing(&out).iter().all(|n| !n.starts_with('.')));
}

#[test]
fn negative_youngs_modulus_is_refused() {
    assert_refused(
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n\
         [flexible]\nmodes = 3\nyoungs_modulus = -1e9\ndensity = 2700.0\n",
        "flexible.youngs_modulus",
        "must be positive",
    );
}

#[test]
fn zero_density_is_refused() {
    assert_refused(
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n\
         [flexible]\nmodes = 3\nyoungs_modulus = 69e9\ndensity = 0.0\n",
        "flexible.density",
        "must be positive",
    );
}

#[test]
fn non_finite_youngs_modulus_is_refused() {
    assert_refused(
        "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n\
         [flexible]\nmodes = 3\nyoungs_modulus = inf\ndensity = 2700.0\n",
        "flexible.youngs_modulus",
        "must be finite",
    );
}

#[test]
fn modes_outside_one_to_six_are_refused() {
    for modes in ["0", "7"] {
        assert_refused(
            &format!(
                "[profile]\nkind = \"swing-free\"\nthrust = 1.0\ncoast = 1.0\n\
                 [flexible]\nmodes = {modes}\nmaterial = \"steel\"\n"
            ),
            "flexible.modes",
            "whole number from 1 to 6",
        );
    }
}
