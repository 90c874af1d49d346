//! The URDF robots' generated outputs against Pinocchio 4.1
//! (`models/robots/pinocchio_kinematics.py` wrote `tests/data/*_kinematics.txt`):
//! at 25 random states of the UR5, the Panda arm and the Solo12, every
//! link's pose, the tool frame's 6 × N Jacobian and classical bias
//! acceleration in WORLD, LOCAL and LOCAL_WORLD_ALIGNED, the centre of mass
//! and its Jacobian.
//!
//! Tolerance: 1e-12 relative to the largest entry of each quantity. Both
//! sides evaluate the same products of rotations in double precision, a
//! few dozen operations deep: rounding is ~1e-15 of the largest entry.

use lagrangian::nalgebra::{DMatrix, DVector, SVector};
use lagrangian::runtime::kinematics::{Outputs, ReferenceFrame};
use lagrangian_models::robots::{PandaArm, Solo12, Ur5};

const TOL: f64 = 1e-12;

fn numbers(field: &str) -> Vec<f64> {
    field
        .split_whitespace()
        .map(|x| x.parse().expect("a number"))
        .collect()
}

/// The snake case of the coordinates' names (`FL_FOOT` → `fl_foot`).
fn snake(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() {
                c.to_ascii_lowercase()
            } else {
                '_'
            }
        })
        .collect()
}

fn close(what: &str, got: &[f64], want: &[f64]) -> f64 {
    assert_eq!(got.len(), want.len(), "{what}: lengths");
    let scale = want
        .iter()
        .fold(0.0f64, |m, x| m.max(x.abs()))
        .max(f64::MIN_POSITIVE);
    let err = got
        .iter()
        .zip(want)
        .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(
        err <= TOL * scale,
        "{what}: relative error {:e}\n got {got:?}\nwant {want:?}",
        err / scale
    );
    err / scale
}

/// `poses(q)`: every frame's pose from the robot's `frame_poses`, flat, in
/// the order of `names` (its `FRAME_POSES`).
fn check<const N: usize, S: Outputs<N>>(
    system: &S,
    file: &str,
    names: &[&str],
    poses: impl Fn(&SVector<f64, N>) -> Vec<[f64; 12]>,
) {
    let text = std::fs::read_to_string(format!("{}/tests/data/{file}", env!("CARGO_MANIFEST_DIR")))
        .expect("the reference data");
    let mut lines = text.lines();
    let header = lines.next().expect("a header");
    let links: Vec<&str> = header
        .split_once("links: ")
        .expect("the links")
        .1
        .split_whitespace()
        .collect();
    let tool = S::output_index("tool").expect("a tool frame");
    let com = S::output_index("com").expect("the centre of mass");
    let references = [
        ReferenceFrame::World,
        ReferenceFrame::Local,
        ReferenceFrame::LocalWorldAligned,
    ];
    let mut worst = 0.0f64;
    let mut states = 0;
    for line in lines {
        let f: Vec<Vec<f64>> = line.split(" | ").map(numbers).collect();
        assert_eq!(f.len(), 11, "{file}: fields");
        let q = SVector::<f64, N>::from_column_slice(&f[0]);
        let v = SVector::<f64, N>::from_column_slice(&f[1]);
        let all = poses(&q);
        assert_eq!(all.len(), names.len());
        for (k, link) in links.iter().enumerate() {
            let name = format!("link_{}", snake(link));
            let index = S::output_index(&name).unwrap();
            let pose = system.frame_pose(index, 0.0, &q).unwrap().to_flat();
            let want = &f[2][12 * k..12 * k + 12];
            worst = worst.max(close(&format!("{file} {link} pose"), &pose, want));
            // The same pose from the one program of every frame.
            let at = names
                .iter()
                .position(|n| *n == name)
                .expect("in FRAME_POSES");
            worst = worst.max(close(
                &format!("{file} {link} pose by frame_poses"),
                &all[at],
                want,
            ));
        }
        for (r, reference) in references.into_iter().enumerate() {
            let j = system.frame_jacobian(tool, 0.0, &q, reference).unwrap();
            worst = worst.max(close(
                &format!("{file} tool Jacobian {reference:?}"),
                j.as_slice(),
                &f[3 + r],
            ));
            let a = system
                .frame_bias_acceleration(tool, 0.0, &q, &v, reference)
                .unwrap();
            worst = worst.max(close(
                &format!("{file} tool bias {reference:?}"),
                a.as_slice(),
                &f[6 + r],
            ));
        }
        let c: DVector<f64> = system.output_value(com, 0.0, &q, &v).unwrap();
        worst = worst.max(close(&format!("{file} com"), c.as_slice(), &f[9]));
        let jc: DMatrix<f64> = system.output_jacobian(com, 0.0, &q).unwrap();
        worst = worst.max(close(
            &format!("{file} com Jacobian"),
            jc.as_slice(),
            &f[10],
        ));
        states += 1;
    }
    assert_eq!(states, 25);
    println!("{file}: largest relative error {worst:e} over {states} states");
}

#[test]
fn ur5_outputs_match_pinocchio() {
    let robot = Ur5 { g: 9.81 };
    check(&robot, "ur5_kinematics.txt", &Ur5::FRAME_POSES, |q| {
        robot
            .frame_poses(0.0, q)
            .iter()
            .map(|p| p.to_flat())
            .collect()
    });
}

#[test]
fn panda_outputs_match_pinocchio() {
    let robot = PandaArm { g: 9.81 };
    check(
        &robot,
        "panda_kinematics.txt",
        &PandaArm::FRAME_POSES,
        |q| {
            robot
                .frame_poses(0.0, q)
                .iter()
                .map(|p| p.to_flat())
                .collect()
        },
    );
}

#[test]
fn solo12_outputs_match_pinocchio() {
    let robot = Solo12 { g: 9.81 };
    check(&robot, "solo12_kinematics.txt", &Solo12::FRAME_POSES, |q| {
        robot
            .frame_poses(0.0, q)
            .iter()
            .map(|p| p.to_flat())
            .collect()
    });
}
