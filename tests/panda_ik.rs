//! `cargo run --example panda_ik`: inverse kinematics of the Panda arm to
//! random reachable poses, and an unreachable one.

use lagrangian::runtime::ik::{IkError, TargetError};
use lagrangian_jobs::panda_ik::{MAX_ITERATIONS, POSES, TOLERANCE, run};
use lagrangian_models::robots::PandaArm;

#[test]
fn panda_reaches_random_poses_and_reports_an_unreachable_one() {
    let limits = PandaArm::JOINT_LIMITS;
    let f = run(&PandaArm { g: 9.81 }, &limits).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(f.poses.len(), POSES);
    for (k, p) in f.poses.iter().enumerate() {
        let (q, iterations) = p
            .result
            .as_ref()
            .unwrap_or_else(|e| panic!("pose {k} from {}: {e}", p.truth));
        assert!(*iterations <= MAX_ITERATIONS);
        // Measured again on the generated pose at the solution.
        assert!(p.position_error <= TOLERANCE, "{k}: {}", p.position_error);
        assert!(
            p.orientation_error <= TOLERANCE,
            "{k}: {}",
            p.orientation_error
        );
        for (x, [lo, hi]) in q.iter().zip(&limits) {
            assert!(lo <= x && x <= hi, "{k}: {q}");
        }
    }
    match &f.unreachable {
        Err(IkError::Unreachable { norm, closest, .. }) => {
            // The arm reaches about 0.85 m from its shoulder at 0.333 m;
            // the target is 2 m out: at least a metre short.
            assert!(*norm > 1.0, "{norm}");
            for (x, [lo, hi]) in closest.iter().zip(&limits) {
                assert!(x.is_finite() && lo <= x && x <= hi, "{closest}");
            }
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(f.non_finite, Err(TargetError::NonFinite { .. })));
}
