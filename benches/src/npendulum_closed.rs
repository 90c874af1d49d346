//! The planar N-link pendulum of point masses written out by hand in closed
//! form, the baseline of `benches/npendulum.rs`:
//!
//! M_ij = l_i l_j cos(θ_i − θ_j) S_max(i,j),
//! f_i = −Σ_j l_i l_j S_max(i,j) sin(θ_i − θ_j) θ̇_j² − g l_i S_i sin θ_i,
//!
//! with S_k = Σ_{j ≥ k} m_j and θ_i absolute angles from the downward
//! vertical. Written the way one would by hand for speed: one `sin_cos` per
//! angle, the angle differences by the identities
//! l_i l_j cos(θ_i − θ_j) = a_i a_j + b_i b_j and
//! l_i l_j sin(θ_i − θ_j) = b_i a_j − a_i b_j with a = l cos θ, b = l sin θ,
//! the suffix sums S_k in one pass, each entry of the symmetric M computed
//! once, and f in O(N) from running sums of a_j θ̇_j², b_j θ̇_j² (S_max(i,j)
//! is S_j on one side of the diagonal and S_i on the other). Everything is
//! computed from the parameters at every call, as the generated code does.

use lagrangian::nalgebra::{SMatrix, SVector};

/// Parameters of the N-link pendulum: bob masses, rod lengths, gravity.
#[derive(Debug, Clone, Copy)]
pub struct ClosedPendulum<const N: usize> {
    /// Bob masses.
    pub m: [f64; N],
    /// Rod lengths.
    pub l: [f64; N],
    /// Gravity.
    pub g: f64,
}

impl<const N: usize> ClosedPendulum<N> {
    /// M(q) and f(q, q̇) with M q̈ = f.
    #[inline]
    pub fn mass_matrix_and_forcing(
        &self,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
    ) -> (SMatrix<f64, N, N>, SVector<f64, N>) {
        let mut a = [0.0; N];
        let mut b = [0.0; N];
        let mut w = [0.0; N];
        for k in 0..N {
            let (s, c) = q[k].sin_cos();
            a[k] = self.l[k] * c;
            b[k] = self.l[k] * s;
            w[k] = v[k] * v[k];
        }
        // Suffix sums S_k = Σ_{j ≥ k} m_j.
        let mut s = [0.0; N];
        let mut acc = 0.0;
        for k in (0..N).rev() {
            acc += self.m[k];
            s[k] = acc;
        }
        // M_ij = M_ji = S_j (a_i a_j + b_i b_j) for i ≤ j.
        let mut mm = SMatrix::<f64, N, N>::zeros();
        for j in 0..N {
            for i in 0..=j {
                let mij = s[j] * (a[i] * a[j] + b[i] * b[j]);
                mm[(i, j)] = mij;
                mm[(j, i)] = mij;
            }
        }
        // f_i = −Σ_j S_max(i,j) (b_i a_j − a_i b_j) w_j − g S_i b_i, split at
        // j = i: over j > i, S_max = S_j and the sums Σ S_j a_j w_j,
        // Σ S_j b_j w_j run backwards; over j < i, S_max = S_i and Σ a_j w_j,
        // Σ b_j w_j run forwards. O(N) in all.
        let mut f = SVector::<f64, N>::zeros();
        let (mut ap, mut bp) = (0.0, 0.0);
        for i in (0..N).rev() {
            f[i] = -(b[i] * ap - a[i] * bp) - self.g * s[i] * b[i];
            let sw = s[i] * w[i];
            ap += sw * a[i];
            bp += sw * b[i];
        }
        let (mut am, mut bm) = (0.0, 0.0);
        for i in 0..N {
            f[i] -= s[i] * (b[i] * am - a[i] * bm);
            am += a[i] * w[i];
            bm += b[i] * w[i];
        }
        (mm, f)
    }

    /// q̈ = M⁻¹ f by nalgebra's Cholesky factorization of the closed-form M.
    #[inline]
    pub fn accelerations(
        &self,
        q: &SVector<f64, N>,
        v: &SVector<f64, N>,
    ) -> Option<SVector<f64, N>> {
        let (m, f) = self.mass_matrix_and_forcing(q, v);
        m.cholesky().map(|c| c.solve(&f))
    }
}
