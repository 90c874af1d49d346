//! The numbers of a robot: 3-vectors, rotations, poses and inertials,
//! and the merging of rigidly joined bodies.

/// A 3-vector of numbers.
pub(super) type V3 = [f64; 3];
/// A 3×3 matrix of numbers, row-major.
pub(super) type M3 = [[f64; 3]; 3];

pub(super) const I3: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

pub(super) fn mul(a: &M3, b: &M3) -> M3 {
    let mut c = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            c[i][j] = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    c
}

pub(super) fn mul_v(a: &M3, v: &V3) -> V3 {
    [0, 1, 2].map(|i| (0..3).map(|k| a[i][k] * v[k]).sum())
}

pub(super) fn transpose(a: &M3) -> M3 {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| a[j][i]))
}

pub(super) fn add_v(a: &V3, b: &V3) -> V3 {
    [0, 1, 2].map(|i| a[i] + b[i])
}

/// The rotation of URDF's `rpy`: Rz(yaw) Ry(pitch) Rx(roll), fixed axes.
pub(super) fn rpy(r: &V3) -> M3 {
    let (sr, cr) = r[0].sin_cos();
    let (sp, cp) = r[1].sin_cos();
    let (sy, cy) = r[2].sin_cos();
    let rx = [[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]];
    let ry = [[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]];
    let rz = [[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]];
    mul(&rz, &mul(&ry, &rx))
}

/// A number within a few ulps of 0 or ±1 (cos(π/2) = 6.1e-17, sin(π/2) =
/// 1 − 0) becomes exact, so the structure of the frames survives into the
/// equations: the change is at most 4.4e-16, below what the file's digits
/// say about the robot.
pub(super) fn snap(x: f64) -> f64 {
    const EPS: f64 = 4.0 * f64::EPSILON;
    if x.abs() < EPS {
        0.0
    } else if (x - 1.0).abs() < EPS {
        1.0
    } else if (x + 1.0).abs() < EPS {
        -1.0
    } else {
        x
    }
}

/// A rigid transform: x_parent = r x_child + p.
#[derive(Clone, Copy, Debug)]
pub(super) struct Pose {
    pub(super) r: M3,
    pub(super) p: V3,
}

impl Pose {
    pub(super) const IDENTITY: Pose = Pose { r: I3, p: [0.0; 3] };

    pub(super) fn then(&self, b: &Pose) -> Pose {
        Pose {
            r: mul(&self.r, &b.r),
            p: add_v(&self.p, &mul_v(&self.r, &b.p)),
        }
    }
}

/// Mass, centre of mass and inertia about it, in one frame.
#[derive(Clone, Copy, Debug)]
pub(super) struct Inertial {
    pub(super) mass: f64,
    pub(super) com: V3,
    pub(super) inertia: M3,
}

impl Inertial {
    /// This inertial expressed in a frame where its own frame has `pose`.
    pub(super) fn moved(&self, pose: &Pose) -> Inertial {
        let rt = transpose(&pose.r);
        Inertial {
            mass: self.mass,
            com: add_v(&pose.p, &mul_v(&pose.r, &self.com)),
            inertia: mul(&pose.r, &mul(&self.inertia, &rt)),
        }
    }

    /// Two rigidly joined bodies as one (parallel-axis theorem).
    pub(super) fn merged(&self, b: &Inertial) -> Inertial {
        let mass = self.mass + b.mass;
        if mass == 0.0 {
            return *self;
        }
        let com = [0, 1, 2].map(|i| (self.mass * self.com[i] + b.mass * b.com[i]) / mass);
        let shift = |x: &Inertial| -> M3 {
            let d = [0, 1, 2].map(|i| x.com[i] - com[i]);
            let dd: f64 = d.iter().map(|v| v * v).sum();
            [0, 1, 2].map(|i| {
                [0, 1, 2].map(|j| {
                    x.inertia[i][j] + x.mass * (if i == j { dd } else { 0.0 } - d[i] * d[j])
                })
            })
        };
        let (sa, sb) = (shift(self), shift(b));
        Inertial {
            mass,
            com,
            inertia: [0, 1, 2].map(|i| [0, 1, 2].map(|j| sa[i][j] + sb[i][j])),
        }
    }
}

pub(super) const NO_MASS: Inertial = Inertial {
    mass: 0.0,
    com: [0.0; 3],
    inertia: [[0.0; 3]; 3],
};

/// The eigenvalues of a symmetric matrix, ascending, by cyclic Jacobi
/// rotations (converged to rounding: each sweep squares the off-diagonal
/// size, and 3×3 needs a handful).
pub(super) fn symmetric_eigenvalues(m: &M3) -> V3 {
    let mut a = *m;
    for _ in 0..32 {
        let off = a[0][1].abs() + a[0][2].abs() + a[1][2].abs();
        let diag = a[0][0].abs() + a[1][1].abs() + a[2][2].abs();
        if off <= f64::EPSILON * f64::EPSILON * diag || off == 0.0 {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            if a[p][q] == 0.0 {
                continue;
            }
            // The rotation in the (p, q) plane that zeroes a[p][q].
            let theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
            let t = theta.signum() / (theta.abs() + theta.hypot(1.0));
            let c = 1.0 / t.hypot(1.0);
            let s = t * c;
            let mut b = a;
            for k in 0..3 {
                b[k][p] = c * a[k][p] - s * a[k][q];
                b[k][q] = s * a[k][p] + c * a[k][q];
            }
            let mut r = b;
            for k in 0..3 {
                r[p][k] = c * b[p][k] - s * b[q][k];
                r[q][k] = s * b[p][k] + c * b[q][k];
            }
            a = r;
        }
    }
    let mut e = [a[0][0], a[1][1], a[2][2]];
    e.sort_by(f64::total_cmp);
    e
}

/// `x` rounded to six significant digits, for a message.
fn six_digits(x: f64) -> f64 {
    format!("{x:.5e}").parse().unwrap_or(x)
}

/// Why a symmetric 3×3 matrix cannot be the inertia tensor of a body
/// about a point, if it cannot: a negative diagonal entry, a negative
/// principal moment, or principal moments that break the triangle
/// inequality I₁ + I₂ ≥ I₃ (every mass element adds r² − x² ≥ 0 to each).
/// Each test allows `tol` times the trace, for the digits a file rounds
/// to; a zero tensor (a point mass) passes.
pub(super) fn inertia_defect(m: &M3, tol: f64) -> Option<String> {
    let trace = m[0][0] + m[1][1] + m[2][2];
    for (i, axis) in ["ixx", "iyy", "izz"].iter().enumerate() {
        if m[i][i] < 0.0 {
            return Some(format!("negative moment of inertia {axis} = {}", m[i][i]));
        }
    }
    let slack = tol * trace;
    let [a, b, c] = symmetric_eigenvalues(m);
    let [pa, pb, pc] = [a, b, c].map(six_digits);
    if a < -slack {
        return Some(format!(
            "the inertia tensor is not positive semi-definite (principal moments {pa}, {pb}, \
             {pc}; tolerance {tol:e} of the trace)"
        ));
    }
    if a + b < c - slack {
        return Some(format!(
            "the principal moments {pa}, {pb}, {pc} violate the triangle inequality \
             ({pa} + {pb} < {pc}; tolerance {tol:e} of the trace): no body has them"
        ));
    }
    None
}
