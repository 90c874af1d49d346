//! Runs one evaluator of the 3D bodies `n` times at its anchors' test state
//! (`lagrangian_bench::three_d`), behind a call that is never inlined,
//! writing through a reference as the anchors' C harness calls its
//! `eval_Mf`; `benches/three_d_instructions.sh` counts the instructions per
//! call with callgrind (a run of n calls minus a run of none, over n).
//!
//! `three_d_instructions top|top-closed|quadrotor|dp3d N`

use std::hint::black_box;

use lagrangian::nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use lagrangian::runtime::System;
use lagrangian_bench::three_d::*;
use lagrangian_models::double_pendulum_3d::DoublePendulum3d;
use lagrangian_models::quadrotor::Quadrotor;
use lagrangian_models::top::Top;

#[inline(never)]
fn top_call(s: &Top, q: &Vector3<f64>, v: &Vector3<f64>, out: &mut (Matrix3<f64>, Vector3<f64>)) {
    *out = s.mass_matrix_and_forcing(0.0, q, v);
}

#[inline(never)]
fn top_closed_call(
    s: &Top,
    q: &Vector3<f64>,
    v: &Vector3<f64>,
    out: &mut (Matrix3<f64>, Vector3<f64>),
) {
    *out = top_closed_form(s, q, v);
}

type Mf8 = (SMatrix<f64, 8, 8>, SVector<f64, 8>);
type Mf4 = (SMatrix<f64, 4, 4>, SVector<f64, 4>);

#[inline(never)]
fn quadrotor_call(s: &Quadrotor, st: &TestState<8>, out: &mut Mf8) {
    *out = s.mass_matrix_and_forcing(0.0, &st.q, &st.v, &quadrotor_input());
}

#[inline(never)]
fn dp3d_call(s: &DoublePendulum3d, st: &TestState<4>, out: &mut Mf4) {
    *out = System::mass_matrix_and_forcing(s, 0.0, &st.q, &st.v, &SVector::zeros());
}

fn main() {
    let mut args = std::env::args().skip(1);
    let which = args.next().unwrap_or_default();
    let n: usize = args.next().and_then(|s| s.parse().ok()).unwrap_or(0);
    match which.as_str() {
        "top" | "top-closed" => {
            let (s, st) = top_state();
            let mut out = Default::default();
            for _ in 0..n {
                if which == "top" {
                    top_call(black_box(&s), black_box(&st.q), black_box(&st.v), &mut out);
                } else {
                    top_closed_call(black_box(&s), black_box(&st.q), black_box(&st.v), &mut out);
                }
                black_box(&out);
            }
        }
        "quadrotor" => {
            let (s, st) = quadrotor_state();
            let mut out = Default::default();
            for _ in 0..n {
                quadrotor_call(black_box(&s), black_box(&st), &mut out);
                black_box(&out);
            }
        }
        "dp3d" => {
            let (s, st) = double_pendulum_3d_state();
            let mut out = Default::default();
            for _ in 0..n {
                dp3d_call(black_box(&s), black_box(&st), &mut out);
                black_box(&out);
            }
        }
        other => {
            eprintln!("unknown evaluator `{other}`: top, top-closed, quadrotor, dp3d");
            std::process::exit(2);
        }
    }
}
