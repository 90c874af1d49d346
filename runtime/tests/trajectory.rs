//! Trajectory rows, energy balance, extremes, and CSV output.

mod io_support;

use lagrangian_runtime::test_systems::HarmonicOscillator;

use std::path::{Path, PathBuf};

use io_support::{BrickRod, rk4};
use lagrangian_runtime::input::BangCoastBang;
use lagrangian_runtime::trajectory::{Recorder, RowBuilder, Trajectory};
use lagrangian_runtime::{Sample, System, csv::CsvError, csv::CsvSink, csv::CsvWriter};
use nalgebra::SVector;

/// A fresh, empty scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("lagrangian-io-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The energies by the expanded formulas of brick-rod.md (not through M), and
/// the balance E − E₀ − (W − W₀), on two hand-picked samples.
#[test]
fn energy_balance_arithmetic_on_known_samples() {
    let s = BrickRod::default();
    let f = [0.8, -0.3];
    let input = |_: f64, _: &SVector<f64, 3>, _: &SVector<f64, 3>| SVector::from(f);
    let mut rows = RowBuilder::new(&s, &input);

    let s0 = Sample {
        t: 0.0,
        q: SVector::zeros(),
        v: SVector::zeros(),
        work: 0.25,
    };
    let r0 = rows.row(&s0);
    let e0 = -s.mr * s.g * s.l; // V at rest: two rods, cos 0 = 1.
    assert!((r0.energy - e0).abs() < 1e-15);
    assert_eq!(
        (r0.energy_balance, r0.work, r0.input_power),
        (0.0, 0.0, 0.0)
    );
    assert_eq!(rows.reference(), Some((r0.energy, 0.25)));

    let (q, v) = (
        SVector::from([0.3, 0.2, -0.1]),
        SVector::from([0.5, 1.0, -2.0]),
    );
    let r = rows.row(&Sample {
        t: 1.5,
        q,
        v,
        work: 1.0,
    });
    let (th, om) = ([q[1], q[2]], [v[1], v[2]]);
    let mut t_hand = 0.5 * s.mb * v[0] * v[0];
    let mut v_hand = 0.0;
    for j in 0..2 {
        // |ṗ_rod|² = (ẋ + l/2 cos θ θ̇)² + (l/2 sin θ θ̇)²
        let vx = v[0] + s.l / 2.0 * th[j].cos() * om[j];
        let vy = s.l / 2.0 * th[j].sin() * om[j];
        t_hand += 0.5 * s.mr * (vx * vx + vy * vy)
            + 0.5 * s.mr * (3.0 * s.r * s.r + s.l * s.l) / 12.0 * om[j] * om[j];
        v_hand -= s.mr * s.g * s.l / 2.0 * th[j].cos();
    }
    let power = (f[0] * th[0].cos() + f[1] * th[1].cos()) * v[0]
        + f[0] * s.l / 2.0 * om[0]
        + f[1] * s.l / 2.0 * om[1];
    let balance = (t_hand + v_hand - e0) - (1.0 - 0.25);
    println!(
        "T = {} (hand {t_hand}), V = {} (hand {v_hand}), P = {} (hand {power}), balance = {} (hand {balance})",
        r.kinetic, r.potential, r.input_power, r.energy_balance
    );
    // Same formulas rearranged: agreement to a few ulps of the O(1) terms.
    assert!((r.kinetic - t_hand).abs() < 1e-14);
    assert!((r.potential - v_hand).abs() < 1e-14);
    assert!((r.input_power - power).abs() < 1e-14);
    assert!((r.energy_balance - balance).abs() < 1e-14);
    assert_eq!(r.work, 0.75);
    assert_eq!(r.u, SVector::from(f));
    assert_eq!(r.momenta, s.momenta(0.0, &q, &v));
    assert_eq!((r.t, r.q, r.v), (1.5, q, v));
}

/// Extremes and the balance helper on an exact solution x = cos 2t of a
/// unit spring k = 4 (no input: the balance is exact up to rounding).
#[test]
fn extremes_of_an_exact_solution() {
    let spring = HarmonicOscillator {
        mass: 1.0,
        stiffness: 4.0,
    };
    let input = |_: f64, _: &SVector<f64, 1>, _: &SVector<f64, 1>| SVector::<f64, 1>::zeros();
    let mut recorder = Recorder::new(&spring, &input);
    let n = 1000;
    for i in 0..=n {
        let t = 4.0 * f64::from(i) / f64::from(n);
        let sample = Sample {
            t,
            q: SVector::from([(2.0 * t).cos()]),
            v: SVector::from([-2.0 * (2.0 * t).sin()]),
            work: 0.0,
        };
        recorder.record(&sample).unwrap();
    }
    let traj = recorder.finish();
    assert_eq!(traj.len(), n as usize + 1);
    let [x] = traj.coordinate_extremes().unwrap();
    // Samples every 4 ms: t = π/2 falls between samples; the nearest, 1.572,
    // is 0.0012 s away, so min = cos(π + 0.0024) ≈ −1 + 3e-6.
    println!("x: {x:?}");
    assert_eq!((x.max, x.t_max), (1.0, 0.0));
    assert!((x.min + 1.0).abs() < 1e-5 && (x.t_min - std::f64::consts::FRAC_PI_2).abs() < 2e-3);
    let [v] = traj.velocity_extremes().unwrap();
    assert!((v.max_abs() - 2.0).abs() < 1e-4);
    // E = ½ v² + 2 x² = 2 exactly; rounding of cos, sin only.
    let b = traj.max_abs_energy_balance();
    println!("max |energy balance| = {b:e}");
    assert!(b < 1e-14);
    assert_eq!(Trajectory::<1, 1>::new().coordinate_extremes(), None);
}

/// A recorder and a CSV sink fed from the same RK4 run agree, and the
/// balance stays at the integrator's error level.
#[test]
fn recorder_and_csv_sink_on_a_run() {
    let dir = scratch("sink");
    let path = dir.join("run.csv");
    let s = BrickRod::default();
    let input = BangCoastBang::<2>::new(1.0, 0.5, 0.5).unwrap();
    let mut recorder = Recorder::new(&s, &input);
    let mut csv = CsvSink::create(&path, &s, &input, &["x"]).unwrap();
    rk4(&s, &input, SVector::zeros(), 2.0, 1e-3, |sample| {
        recorder.record(sample).unwrap();
        csv.record(sample).unwrap();
    });
    let rows = csv.rows();
    assert_eq!(csv.finish().unwrap(), path);
    let traj = recorder.finish();
    assert_eq!(rows, traj.len());
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(text.lines().count(), rows + 1);
    // RK4 with h = 1e-3 on ~4 rad/s: local error ~ (ωh)⁵ ≈ 1e-12 per step.
    let balance = traj.max_abs_energy_balance();
    println!("{rows} rows, max |energy balance| = {balance:e}");
    assert!(balance < 1e-8);
    // Last CSV row parses back to the recorded last row, bit for bit.
    let last: Vec<f64> = text
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|x| x.parse().unwrap())
        .collect();
    let r = traj.last().unwrap();
    assert_eq!(last[0], r.t);
    assert_eq!(last[1..4], r.q.as_slice()[..]);
    assert_eq!(last[14], r.momenta[0]);
    assert_eq!(last[13], r.energy_balance);
    std::fs::remove_dir_all(dir).unwrap();
}

/// Fits the integrators' sink bound, `FnMut(&Sample) -> Result<(), E>` with
/// `E: Into<Box<dyn Error + Send + Sync>>`.
#[test]
fn record_methods_fit_the_sink_bound() {
    fn drive<F, E>(mut sink: F) -> Result<(), Box<dyn std::error::Error + Send + Sync>>
    where
        F: FnMut(&Sample<1>) -> Result<(), E>,
        E: Into<Box<dyn std::error::Error + Send + Sync>>,
    {
        let s = Sample {
            t: 0.0,
            q: SVector::zeros(),
            v: SVector::zeros(),
            work: 0.0,
        };
        sink(&s).map_err(Into::into)
    }
    let spring = HarmonicOscillator {
        mass: 1.0,
        stiffness: 1.0,
    };
    let input = BangCoastBang::<1>::new(1.0, 1.0, 1.0).unwrap();
    let mut recorder = Recorder::new(&spring, &input);
    drive(|s| recorder.record(s)).unwrap();
    let dir = scratch("bound");
    let mut csv = CsvSink::create(dir.join("a.csv"), &spring, &input, &[]).unwrap();
    drive(|s| csv.record(s)).unwrap();
    csv.finish().unwrap();
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn csv_header_and_rows() {
    let dir = scratch("header");
    let path = dir.join("brick_rod.csv");
    let mut csv = CsvWriter::for_system::<BrickRod>(&path, &["x"]).unwrap();
    let s = BrickRod::default();
    let input = BangCoastBang::<2>::new(1.0, 1.0, 1.0).unwrap();
    let mut rows = RowBuilder::new(&s, &input);
    let values = [0.1, 1e-300, -2.5e20, 1.0 / 3.0, 0.0, -7.0e-6, 123456.789];
    for (i, &x) in values.iter().enumerate() {
        let q = SVector::from([x, 0.01 * i as f64, -0.02]);
        let row = rows.row(&Sample {
            t: i as f64 * 0.1,
            q,
            v: SVector::repeat(x),
            work: x,
        });
        csv.write_row(&row).unwrap();
    }
    assert_eq!(csv.rows(), values.len());
    csv.finish().unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,x,theta1,theta2,x_dot,theta1_dot,theta2_dot,f1,f2,kinetic,potential,energy,\
         input_power,energy_balance,momentum_x"
    );
    let data: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert_eq!(data.len(), values.len());
    for (row, &x) in data.iter().zip(&values) {
        assert_eq!(row.len(), 15);
        // Shortest round-trip text: bit-exact.
        assert_eq!(row[1].to_bits(), x.to_bits(), "x = {x:e}");
        assert_eq!(row[4].to_bits(), x.to_bits());
    }
    println!("{}", text.lines().nth(3).unwrap());
    assert_eq!(entries(&dir), ["brick_rod.csv"]);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn csv_is_only_in_place_after_finish() {
    let dir = scratch("atomic");
    let path = dir.join("out.csv");
    let csv =
        CsvWriter::<3, 2>::create(&path, BrickRod::COORDINATES, BrickRod::INPUTS, &[]).unwrap();
    // While writing, only a hidden temporary file exists.
    let during = entries(&dir);
    println!("while writing: {during:?}");
    assert_eq!(during.len(), 1);
    assert!(during[0].starts_with(".out.csv.") && during[0].ends_with(".tmp"));
    drop(csv);
    // Dropped without finish: neither the final file nor the temp file remains.
    assert!(entries(&dir).is_empty());

    // Finishing replaces an existing file atomically.
    std::fs::write(&path, "old").unwrap();
    let csv = CsvWriter::<1, 1>::create(&path, ["y"], ["f"], &["y"]).unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "old");
    csv.finish().unwrap();
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        "t,y,y_dot,f,kinetic,potential,energy,input_power,energy_balance,momentum_y\n"
    );
    assert_eq!(entries(&dir), ["out.csv"]);
    std::fs::remove_dir_all(dir).unwrap();
}

/// A final name of 250 bytes (the file system takes up to 255) is written:
/// the temporary name is short, not the final name plus a suffix (which
/// failed at creation, "File name too long").
#[test]
fn csv_with_a_250_byte_name() {
    let dir = scratch("long-name");
    let name = format!("{}.csv", "é".repeat(123));
    assert_eq!(name.len(), 250);
    let path = dir.join(&name);
    let csv = CsvWriter::<1, 1>::create(&path, ["y"], ["f"], &[]).unwrap();
    let during = entries(&dir);
    assert_eq!(during.len(), 1);
    assert!(during[0].len() <= 64, "temporary name {:?}", during[0]);
    assert!(during[0].starts_with(".éééééééé.") && during[0].ends_with(".tmp"));
    csv.finish().unwrap();
    assert_eq!(entries(&dir), [name.as_str()]);
    assert!(
        std::fs::read_to_string(&path)
            .unwrap()
            .starts_with("t,y,y_dot,f,")
    );
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn csv_errors_name_the_path() {
    let dir = scratch("errors");
    let missing = dir.join("no-such-dir");
    let err = CsvWriter::for_system::<BrickRod>(missing.join("a.csv"), &[])
        .err()
        .unwrap();
    println!("{err}");
    assert!(matches!(&err, CsvError::Create { dir, .. } if *dir == missing));
    assert!(err.to_string().contains(&*missing.to_string_lossy()));

    // A regular file where a directory should be.
    let file = dir.join("plain");
    std::fs::write(&file, "").unwrap();
    let err = CsvWriter::for_system::<BrickRod>(file.join("a.csv"), &[])
        .err()
        .unwrap();
    assert!(err.to_string().contains(&*file.to_string_lossy()), "{err}");

    // A read-only directory (only meaningful when not running as root, who may write anyway).
    let ro = dir.join("readonly");
    std::fs::create_dir(&ro).unwrap();
    let mut perms = std::fs::metadata(&ro).unwrap().permissions();
    perms.set_readonly(true);
    std::fs::set_permissions(&ro, perms.clone()).unwrap();
    let root = std::fs::write(ro.join("probe"), "").is_ok();
    if root {
        println!("running as root: read-only directories are writable, skipping that case");
    } else {
        let err = CsvWriter::for_system::<BrickRod>(ro.join("a.csv"), &[])
            .err()
            .unwrap();
        assert!(
            matches!(&err, CsvError::Create { dir, .. } if *dir == ro),
            "{err}"
        );
    }
    #[allow(clippy::permissions_set_readonly_false)]
    perms.set_readonly(false);
    std::fs::set_permissions(&ro, perms).unwrap();

    let err = CsvWriter::for_system::<BrickRod>(dir.join("a.csv"), &["y"])
        .err()
        .unwrap();
    assert_eq!(
        err.to_string(),
        "no coordinate `y` for a momentum column (coordinates: x, theta1, theta2)"
    );
    let err = CsvWriter::for_system::<BrickRod>(Path::new("/"), &[])
        .err()
        .unwrap();
    assert!(matches!(err, CsvError::NotAFile { .. }), "{err}");
    std::fs::remove_dir_all(dir).unwrap();
}

/// A momentum column for a coordinate the system does not have: refused
/// before any file is created, naming it and the coordinates there are.
#[test]
fn csv_momentum_of_an_unknown_coordinate_is_refused_before_writing() {
    let dir = scratch("unknown-momentum");
    let path = dir.join("out.csv");
    let Err(err) = CsvWriter::<3, 2>::create(
        &path,
        BrickRod::COORDINATES,
        BrickRod::INPUTS,
        &["x", "theta9"],
    ) else {
        panic!("accepted a momentum of `theta9`")
    };
    let CsvError::UnknownCoordinate { name, available } = &err else {
        panic!("{err}")
    };
    assert_eq!(name, "theta9");
    assert_eq!(available, &BrickRod::COORDINATES.join(", "));
    assert_eq!(
        err.to_string(),
        format!(
            "no coordinate `theta9` for a momentum column (coordinates: {})",
            BrickRod::COORDINATES.join(", ")
        )
    );
    assert!(entries(&dir).is_empty(), "{:?}", entries(&dir));
    std::fs::remove_dir_all(dir).unwrap();
}
