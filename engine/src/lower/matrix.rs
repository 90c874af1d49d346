//! Matrix values: literals `[[a, b], [c, d]]`, `diag`, `identity`, `skew`,
//! `outer`, arithmetic with shapes checked at the token, `transpose`,
//! `trace`, rows and entries by index, `dt` of a matrix.
//!
//! Rotations (`rot_x`, `rot_y`, `rot_z`, `rot_axis`, `rot_quat`) are matrices
//! that also carry their angular velocities (see [`Frame`]), composed exactly
//! by products and transposes, so `body_angular_velocity` of a product of
//! elementary rotations is the textbook closed form without any
//! trigonometric simplification. A rotation-valued expression without that
//! structure (a literal, a sum) is checked to be a rotation at random points
//! and its angular velocity derived from `Rᵀ Ṙ` (or `Ṙ Rᵀ`).

use syn::Expr;

use super::rotated::{concat, transpose_factor};
use super::{Lowerer, Value, over_budget};
use crate::expr::{Func, Id, Kinds, Sym};

/// A matrix value of a fixed shape, row by row.
#[derive(Debug, Clone, PartialEq)]
pub struct Matrix {
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// The entries, row-major: `entries[i * cols + j]` is row i, column j.
    pub entries: Vec<Id>,
    /// For a rotation built from `rot_*` and products and transposes of
    /// them: its angular velocities.
    pub frame: Option<Box<Frame>>,
}

/// The angular velocities of a rotation R (body to space axes), kept beside
/// its entries and composed exactly: for R = R₁R₂,
/// ω_space = ω_space(R₁) + R₁ ω_space(R₂) and
/// ω_body = R₂ᵀ ω_body(R₁) + ω_body(R₂); for Rᵀ, the two swap and change sign.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// ω in space axes: `Ṙ Rᵀ = [ω_space]ₓ`.
    pub space: [Id; 3],
    /// ω in body axes: `Rᵀ Ṙ = [ω_body]ₓ`.
    pub body: [Id; 3],
    /// R as a product of rotation factors (the `rot_*` calls and constant
    /// rotations it was built from), left to right: rotated vectors keep it
    /// (see `rotated.rs`).
    pub chain: Vec<[Id; 9]>,
}

impl Matrix {
    fn new(rows: usize, cols: usize, entries: Vec<Id>) -> Matrix {
        debug_assert_eq!(entries.len(), rows * cols);
        Matrix {
            rows,
            cols,
            entries,
            frame: None,
        }
    }

    fn at(&self, i: usize, j: usize) -> Id {
        self.entries[i * self.cols + j]
    }

    /// `3×3`, for messages.
    pub fn shape(&self) -> String {
        format!("{}×{}", self.rows, self.cols)
    }

    /// Row `i`, as a vector.
    pub fn row(&self, i: usize) -> Vec<Id> {
        self.entries[i * self.cols..(i + 1) * self.cols].to_vec()
    }
}

/// The entries of a 3×3 matrix, as one rotation factor.
fn factor_of(m: &Matrix) -> [Id; 9] {
    std::array::from_fn(|k| m.entries[k])
}

/// How many random points a rotation is checked at (RᵀR = I).
const ROTATION_CHECKS: u64 = 8;

/// How far from I an RᵀR entry may be at a check point: well above rounding
/// of a few dozen operations, well below any real mismatch.
const ROTATION_TOLERANCE: f64 = 1e-9;

/// A value in [-2, 2) for `sym` at check point `k`, from a fixed hash, so
/// the check is the same on every build.
fn check_value(k: u64, sym: Sym) -> f64 {
    let s = match sym {
        Sym::Time => 1,
        Sym::Param(i) => 2 + 5 * u64::from(i),
        Sym::Coord(i) => 3 + 5 * u64::from(i),
        Sym::Vel(i) => 4 + 5 * u64::from(i),
        Sym::Input(i) => 5 + 5 * u64::from(i),
        Sym::Var(i) => 6 + 5 * u64::from(i),
    };
    // SplitMix64 of (point, symbol).
    let mut z = (k.wrapping_mul(0x9E37_79B9_7F4A_7C15)) ^ s.wrapping_mul(0xD1B5_4A32_D192_ED03);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64 * 4.0 - 2.0
}

impl Lowerer<'_> {
    /// Lowers `e`, which must be a matrix.
    pub(super) fn matrix(&mut self, e: &Expr) -> syn::Result<Matrix> {
        match self.value(e)? {
            Value::Matrix(m) => Ok(m),
            other => Err(syn::Error::new_spanned(
                e,
                format!(
                    "expected a matrix `[[a, b], [c, d]]`, found a {}",
                    other.kind()
                ),
            )),
        }
    }

    /// Lowers `e`, which must be a square matrix.
    fn square(&mut self, e: &Expr, what: &str) -> syn::Result<Matrix> {
        let m = self.matrix(e)?;
        if m.rows != m.cols {
            return Err(syn::Error::new_spanned(
                e,
                format!("{what} needs a square matrix, found a {}", m.shape()),
            ));
        }
        Ok(m)
    }

    /// A literal `[[a, b], [c, d]]` from its lowered rows (all vectors).
    pub(super) fn matrix_literal(&mut self, rows: Vec<(Vec<Id>, &Expr)>) -> syn::Result<Value> {
        let cols = rows[0].0.len();
        let mut entries = Vec::with_capacity(rows.len() * cols);
        for (r, e) in &rows {
            if r.len() != cols {
                return Err(syn::Error::new_spanned(
                    e,
                    format!(
                        "every row of a matrix has the same length: the first row has {cols} \
                         entries, this one {}",
                        r.len()
                    ),
                ));
            }
            entries.extend(r);
        }
        let mut m = Matrix::new(rows.len(), cols, entries);
        if self.is_constant_rotation(&m) {
            // A fixed rotation (a URDF joint origin, a mounting angle) has
            // no angular velocity, so products with it stay structured.
            let zero = self.zero();
            m.frame = Some(Box::new(Frame {
                space: [zero; 3],
                body: [zero; 3],
                chain: vec![factor_of(&m)],
            }));
        }
        Ok(Value::Matrix(m))
    }

    /// Whether `m` is a 3×3 matrix of numbers with MᵀM = I and det M = 1,
    /// to 1e-12 per entry (numbers printed to 17 digits round-trip far
    /// closer; a matrix that is not meant as a rotation misses by far more).
    fn is_constant_rotation(&self, m: &Matrix) -> bool {
        if (m.rows, m.cols) != (3, 3) {
            return false;
        }
        let Some(a) = m
            .entries
            .iter()
            .map(|&e| self.g.as_const(e))
            .collect::<Option<Vec<f64>>>()
        else {
            return false;
        };
        let at = |i: usize, j: usize| a[i * 3 + j];
        let orthonormal = (0..3).all(|i| {
            (0..3).all(|j| {
                let dot: f64 = (0..3).map(|k| at(k, i) * at(k, j)).sum();
                (dot - if i == j { 1.0 } else { 0.0 }).abs() < 1e-12
            })
        });
        let det = at(0, 0) * (at(1, 1) * at(2, 2) - at(1, 2) * at(2, 1))
            - at(0, 1) * (at(1, 0) * at(2, 2) - at(1, 2) * at(2, 0))
            + at(0, 2) * (at(1, 0) * at(2, 1) - at(1, 1) * at(2, 0));
        orthonormal && det > 0.0
    }

    fn zero(&mut self) -> Id {
        self.g.constant(0.0)
    }

    fn identity_matrix(&mut self, n: usize) -> Matrix {
        let (zero, one) = (self.zero(), self.g.constant(1.0));
        let entries = (0..n * n)
            .map(|k| if k / n == k % n { one } else { zero })
            .collect();
        Matrix::new(n, n, entries)
    }

    /// `a·b` of two matrices whose shapes agree.
    fn mat_mul(&mut self, a: &Matrix, b: &Matrix) -> Matrix {
        let mut entries = Vec::with_capacity(a.rows * b.cols);
        for i in 0..a.rows {
            for j in 0..b.cols {
                let terms: Vec<(Id, f64)> = (0..a.cols)
                    .map(|k| (self.g.mul(a.at(i, k), b.at(k, j)), 1.0))
                    .collect();
                entries.push(self.g.sum(&terms));
            }
        }
        Matrix::new(a.rows, b.cols, entries)
    }

    /// `a·v` for `rotated.rs`: the entries of a rotated plain vector.
    pub(super) fn mat_vec_pub(&mut self, a: &Matrix, v: &[Id]) -> Vec<Id> {
        self.mat_vec(a, v)
    }

    /// `a·v` of a matrix and a vector whose lengths agree.
    fn mat_vec(&mut self, a: &Matrix, v: &[Id]) -> Vec<Id> {
        (0..a.rows)
            .map(|i| {
                let terms: Vec<(Id, f64)> = (0..a.cols)
                    .map(|k| (self.g.mul(a.at(i, k), v[k]), 1.0))
                    .collect();
                self.g.sum(&terms)
            })
            .collect()
    }

    fn transposed(&mut self, a: &Matrix) -> Matrix {
        let entries = (0..a.cols)
            .flat_map(|j| (0..a.rows).map(move |i| (i, j)))
            .map(|(i, j)| a.at(i, j))
            .collect();
        let mut t = Matrix::new(a.cols, a.rows, entries);
        t.frame = a.frame.as_ref().map(|f| {
            let neg = |l: &mut Self, w: &[Id; 3]| w.map(|x| l.g.neg(x));
            Box::new(Frame {
                space: neg(self, &f.body),
                body: neg(self, &f.space),
                chain: f.chain.iter().rev().map(transpose_factor).collect(),
            })
        });
        t
    }

    /// The frame of R₁R₂ from those of R₁ and R₂.
    fn composed(&mut self, a: &Matrix, b: &Matrix) -> Option<Box<Frame>> {
        let (fa, fb) = (a.frame.as_ref()?, b.frame.as_ref()?);
        // R₁ ω and R₂ᵀ ω factor by factor: each factor is sparse.
        let ra_wb = self.apply_chain(&fa.chain, &fb.space);
        let bt_wa = self.apply_chain_t(&fb.chain, &fa.body);
        let add = |l: &mut Self, x: &[Id], y: &[Id]| -> [Id; 3] {
            [0, 1, 2].map(|i| l.g.add(x[i], y[i]))
        };
        let chain = concat(&fa.chain, &fb.chain);
        Some(Box::new(Frame {
            space: add(self, &fa.space, &ra_wb),
            body: add(self, &bt_wa, &fb.body),
            chain,
        }))
    }

    /// `l op r` where one side is a matrix.
    pub(super) fn matrix_binary(
        &mut self,
        b: &syn::ExprBinary,
        op: &str,
        l: Value,
        r: Value,
    ) -> syn::Result<Value> {
        let mismatch = |what: &str, l: &Value, r: &Value| {
            syn::Error::new_spanned(
                b,
                format!("cannot {what} a {} and a {}", l.kind(), r.kind()),
            )
        };
        Ok(match (op, &l, &r) {
            (op @ ("+" | "-"), Value::Matrix(a), Value::Matrix(c)) => {
                if (a.rows, a.cols) != (c.rows, c.cols) {
                    let what = if op == "+" { "add" } else { "subtract" };
                    return Err(mismatch(what, &l, &r));
                }
                let k = if op == "+" { 1.0 } else { -1.0 };
                let entries = a
                    .entries
                    .iter()
                    .zip(&c.entries)
                    .map(|(&x, &y)| self.g.sum(&[(x, 1.0), (y, k)]))
                    .collect();
                Value::Matrix(Matrix::new(a.rows, a.cols, entries))
            }
            ("*", Value::Matrix(a), Value::Matrix(c)) => {
                if a.cols != c.rows {
                    return Err(mismatch("multiply", &l, &r));
                }
                let mut m = self.mat_mul(a, c);
                m.frame = self.composed(a, c);
                Value::Matrix(m)
            }
            ("*", Value::Matrix(a), Value::Vector(v)) => {
                if a.cols != v.len() {
                    return Err(mismatch("multiply", &l, &r));
                }
                match self.rotate(a, v) {
                    Some(rv) => Value::Vector(rv),
                    None => Value::Vector(self.mat_vec(a, v)),
                }
            }
            ("*", Value::Scalar(k), Value::Matrix(a))
            | ("*", Value::Matrix(a), Value::Scalar(k)) => {
                let entries = a.entries.iter().map(|&x| self.g.mul(*k, x)).collect();
                Value::Matrix(Matrix::new(a.rows, a.cols, entries))
            }
            ("/", Value::Matrix(a), Value::Scalar(k)) => {
                if self.g.is_zero(*k) {
                    return Err(syn::Error::new_spanned(&b.right, "division by zero"));
                }
                let entries = a.entries.iter().map(|&x| self.g.div(x, *k)).collect();
                Value::Matrix(Matrix::new(a.rows, a.cols, entries))
            }
            _ => {
                let hint = if matches!((&l, &r), (Value::Vector(_), Value::Matrix(_))) {
                    " (a matrix multiplies a vector from the left: `m * v`, or `m.transpose() * v`)"
                } else {
                    ""
                };
                return Err(syn::Error::new_spanned(
                    b,
                    format!(
                        "cannot apply `{op}` to a {} and a {}{hint}",
                        l.kind(),
                        r.kind()
                    ),
                ));
            }
        })
    }

    /// `-m`.
    pub(super) fn matrix_neg(&mut self, a: &Matrix) -> Value {
        let entries = a.entries.iter().map(|&x| self.g.neg(x)).collect();
        Value::Matrix(Matrix::new(a.rows, a.cols, entries))
    }

    /// `dt(m)`, entry by entry (a derivative carries no rotation).
    pub(super) fn dt_matrix(
        &mut self,
        name: &syn::Ident,
        a: &Matrix,
        whole: &Expr,
    ) -> syn::Result<Matrix> {
        let v = self.dt_ids(name, &a.entries, whole)?;
        Ok(Matrix::new(a.rows, a.cols, v))
    }

    /// The time derivatives of `ids`, with the errors of `dt`.
    pub(super) fn dt_ids(
        &mut self,
        name: &syn::Ident,
        ids: &[Id],
        whole: &Expr,
    ) -> syn::Result<Vec<Id>> {
        for &x in ids {
            let k = self.g.kinds(x);
            if k.has(Kinds::VEL) {
                return Err(syn::Error::new_spanned(
                    whole,
                    "cannot take `dt` of an expression that depends on a velocity: \
                     that would need accelerations, and energies depend on q and q̇ only",
                ));
            }
            if k.has(Kinds::INPUT) {
                return Err(syn::Error::new_spanned(
                    whole,
                    "cannot take `dt` of an expression that depends on an input: \
                     inputs have no time derivative",
                ));
            }
        }
        let t = self.time_derivative;
        let mut out = Vec::with_capacity(ids.len());
        for &x in ids {
            out.push(self.d.derive(self.g, x, t));
            if self.g.over_budget() {
                return Err(over_budget(name.span(), self.node_budget));
            }
        }
        Ok(out)
    }

    /// The time derivative of an angle, if it has one (no velocity or input
    /// in it): the rotation's angular velocity is then kept structured.
    fn angle_rate(&mut self, a: Id) -> Option<Id> {
        if self.g.kinds(a).has(Kinds::VEL | Kinds::INPUT) {
            return None;
        }
        let t = self.time_derivative;
        Some(self.d.derive(self.g, a, t))
    }

    /// `rot_x(a)`, `rot_y(a)`, `rot_z(a)`: rotation by `a` about axis `axis`.
    pub(super) fn rot_elementary(&mut self, axis: usize, a: Id) -> Value {
        let (c, s) = (self.g.func(Func::Cos, a), self.g.func(Func::Sin, a));
        let ns = self.g.neg(s);
        let (zero, one) = (self.zero(), self.g.constant(1.0));
        let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
        let mut e = vec![zero; 9];
        e[axis * 3 + axis] = one;
        e[i * 3 + i] = c;
        e[j * 3 + j] = c;
        e[j * 3 + i] = s;
        e[i * 3 + j] = ns;
        let mut m = Matrix::new(3, 3, e);
        m.frame = self.angle_rate(a).map(|rate| {
            let mut w = [zero; 3];
            w[axis] = rate;
            let chain = vec![factor_of(&m)];
            Box::new(Frame {
                space: w,
                body: w,
                chain,
            })
        });
        Value::Matrix(m)
    }

    /// `rot_axis(k, a)` = I cos a + sin a [k]ₓ + (1 − cos a) k kᵀ, for the
    /// unit vector k / |k| (see [`Self::unit`]; an axis that moves is
    /// checked to give a rotation instead); with ω = ȧ k in both axes when
    /// k is fixed.
    pub(super) fn rot_axis(&mut self, k: &[Id], a: Id, at: &Expr) -> syn::Result<Value> {
        if k.len() != 3 {
            return Err(syn::Error::new_spanned(
                at,
                format!(
                    "`rot_axis` takes a 3-vector axis, found a {}-vector",
                    k.len()
                ),
            ));
        }
        let k = &self.unit(k, "the axis of `rot_axis`", at)?;
        let (c, s) = (self.g.func(Func::Cos, a), self.g.func(Func::Sin, a));
        let one = self.g.constant(1.0);
        let omc = self.g.sub(one, c);
        let kx = self.skew_of(k);
        let mut e = Vec::with_capacity(9);
        for i in 0..3 {
            for j in 0..3 {
                let kk = self.g.product(&[(k[i], 1), (k[j], 1)]);
                let outer = self.g.mul(omc, kk);
                let skew = self.g.mul(s, kx.at(i, j));
                let mut terms = vec![(outer, 1.0), (skew, 1.0)];
                if i == j {
                    terms.push((c, 1.0));
                }
                e.push(self.g.sum(&terms));
            }
        }
        let mut m = Matrix::new(3, 3, e);
        let fixed = k.iter().all(|&x| {
            !self
                .g
                .kinds(x)
                .has(Kinds::TIME | Kinds::COORD | Kinds::VEL | Kinds::INPUT)
        });
        if fixed {
            m.frame = self.angle_rate(a).map(|rate| {
                let w = [0, 1, 2].map(|i| self.g.mul(rate, k[i]));
                let chain = vec![factor_of(&m)];
                Box::new(Frame {
                    space: w,
                    body: w,
                    chain,
                })
            });
        }
        if !fixed {
            self.check_rotation(&m, at)?;
        }
        Ok(Value::Matrix(m))
    }

    /// `v / |v|` for an axis or quaternion `v` free of time, coordinates,
    /// velocities and inputs, so that `rot_axis` and `rot_quat` are
    /// rotations whatever length it is given with: a literal one divided
    /// by its norm now (a zero one is an error at `at`; one within 4 ulps
    /// of unit length is kept as written, so unit axes give the same
    /// nodes as before), one of parameters divided by its norm in the
    /// generated code (a zero field then makes M NaN, which the runtime
    /// reports as not finite). A `v` that moves is returned as given.
    fn unit(&mut self, v: &[Id], what: &str, at: &dyn quote::ToTokens) -> syn::Result<Vec<Id>> {
        let moving = Kinds::TIME | Kinds::COORD | Kinds::VEL | Kinds::INPUT;
        if v.iter().any(|&x| self.g.kinds(x).has(moving)) {
            return Ok(v.to_vec());
        }
        let values: Option<Vec<f64>> = v.iter().map(|&x| self.g.as_const(x)).collect();
        if let Some(values) = values {
            // Scaled by the largest entry, so no square overflows.
            let big = values.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            if big == 0.0 || !big.is_finite() {
                return Err(syn::Error::new_spanned(
                    at,
                    format!(
                        "{what} is {}: it has no direction",
                        if big == 0.0 { "zero" } else { "not finite" }
                    ),
                ));
            }
            let scaled: Vec<f64> = values.iter().map(|x| x / big).collect();
            let n = scaled.iter().map(|x| x * x).sum::<f64>().sqrt();
            if (n * big - 1.0).abs() <= 4.0 * f64::EPSILON {
                return Ok(v.to_vec());
            }
            return Ok(scaled.iter().map(|x| self.g.constant(x / n)).collect());
        }
        let squares: Vec<(Id, f64)> = v.iter().map(|&x| (self.g.powi(x, 2), 1.0)).collect();
        let n2 = self.g.sum(&squares);
        let n = self.g.func(Func::Sqrt, n2);
        Ok(v.iter().map(|&x| self.g.div(x, n)).collect())
    }

    /// `rot_quat(w, x, y, z)`: the rotation of the unit quaternion
    /// q / |q| (see [`Self::unit`]), with ω_body = 2 vec(q̄ ⊗ q̇) and
    /// ω_space = 2 vec(q̇ ⊗ q̄).
    pub(super) fn rot_quat(&mut self, q: [Id; 4], at: &dyn quote::ToTokens) -> syn::Result<Value> {
        let u = self.unit(&q, "the quaternion of `rot_quat`", at)?;
        let q = [u[0], u[1], u[2], u[3]];
        let [w, x, y, z] = q;
        let g = &mut *self.g;
        let mut p = |a: Id, b: Id| g.mul(a, b);
        let (xx, yy, zz) = (p(x, x), p(y, y), p(z, z));
        let (xy, xz, yz) = (p(x, y), p(x, z), p(y, z));
        let (wx, wy, wz) = (p(w, x), p(w, y), p(w, z));
        let g = &mut *self.g;
        let one = g.constant(1.0);
        let e = vec![
            g.sum(&[(one, 1.0), (yy, -2.0), (zz, -2.0)]),
            g.sum(&[(xy, 2.0), (wz, -2.0)]),
            g.sum(&[(xz, 2.0), (wy, 2.0)]),
            g.sum(&[(xy, 2.0), (wz, 2.0)]),
            g.sum(&[(one, 1.0), (xx, -2.0), (zz, -2.0)]),
            g.sum(&[(yz, 2.0), (wx, -2.0)]),
            g.sum(&[(xz, 2.0), (wy, -2.0)]),
            g.sum(&[(yz, 2.0), (wx, 2.0)]),
            g.sum(&[(one, 1.0), (xx, -2.0), (yy, -2.0)]),
        ];
        let mut m = Matrix::new(3, 3, e);
        let rates: Option<Vec<Id>> = q.iter().map(|&c| self.angle_rate(c)).collect();
        m.frame = rates.map(|r| {
            let [dw, dx, dy, dz] = [r[0], r[1], r[2], r[3]];
            let g = &mut *self.g;
            let mut lin = |terms: [(Id, Id, f64); 4]| {
                let t: Vec<(Id, f64)> = terms
                    .iter()
                    .map(|&(a, b, k)| (g.mul(a, b), 2.0 * k))
                    .collect();
                g.sum(&t)
            };
            // q̄ ⊗ q̇, vector part: w ṽ − ẇ v − v × ṽ.
            let body = [
                lin([(w, dx, 1.0), (dw, x, -1.0), (y, dz, -1.0), (z, dy, 1.0)]),
                lin([(w, dy, 1.0), (dw, y, -1.0), (z, dx, -1.0), (x, dz, 1.0)]),
                lin([(w, dz, 1.0), (dw, z, -1.0), (x, dy, -1.0), (y, dx, 1.0)]),
            ];
            // q̇ ⊗ q̄, vector part: w ṽ − ẇ v + v × ṽ.
            let space = [
                lin([(w, dx, 1.0), (dw, x, -1.0), (y, dz, 1.0), (z, dy, -1.0)]),
                lin([(w, dy, 1.0), (dw, y, -1.0), (z, dx, 1.0), (x, dz, -1.0)]),
                lin([(w, dz, 1.0), (dw, z, -1.0), (x, dy, 1.0), (y, dx, -1.0)]),
            ];
            let chain = vec![factor_of(&m)];
            Box::new(Frame { space, body, chain })
        });
        Ok(Value::Matrix(m))
    }

    fn skew_of(&mut self, v: &[Id]) -> Matrix {
        let zero = self.zero();
        let n = |l: &mut Self, x: Id| l.g.neg(x);
        let e = vec![
            zero,
            n(self, v[2]),
            v[1],
            v[2],
            zero,
            n(self, v[0]),
            n(self, v[1]),
            v[0],
            zero,
        ];
        Matrix::new(3, 3, e)
    }

    /// Checks RᵀR = I at fixed pseudo-random points, else "not a rotation"
    /// at `at`.
    fn check_rotation(&mut self, m: &Matrix, at: &Expr) -> syn::Result<()> {
        if (m.rows, m.cols) != (3, 3) {
            return Err(syn::Error::new_spanned(
                at,
                format!(
                    "not a rotation: a rotation is a 3×3 matrix, found a {}",
                    m.shape()
                ),
            ));
        }
        for k in 0..ROTATION_CHECKS {
            let all = self.g.eval_all(&m.entries, &|s| check_value(k, s));
            let r = |i: usize, j: usize| all[m.at(i, j).0 as usize];
            for i in 0..3 {
                for j in 0..3 {
                    let rtr: f64 = (0..3).map(|l| r(l, i) * r(l, j)).sum();
                    let want = if i == j { 1.0 } else { 0.0 };
                    if (rtr - want).abs().is_nan() || (rtr - want).abs() > ROTATION_TOLERANCE {
                        return Err(syn::Error::new_spanned(
                            at,
                            format!(
                                "not a rotation: (RᵀR)[{i}][{j}] is {rtr:.6} at a random \
                                 point, not {want}; an angular velocity needs a rotation \
                                 matrix (RᵀR = I), such as `rot_z(psi) * rot_x(theta)`"
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }

    /// ω of the rotation `e`, in body axes (Rᵀ Ṙ) or space axes (Ṙ Rᵀ).
    fn angular_velocity(
        &mut self,
        name: &syn::Ident,
        e: &Expr,
        whole: &Expr,
        body: bool,
    ) -> syn::Result<Value> {
        let m = self.matrix(e)?;
        if let Some(f) = &m.frame {
            return Ok(Value::Vector(if body { f.body } else { f.space }.to_vec()));
        }
        self.check_rotation(&m, e)?;
        let dm = self.dt_matrix(name, &m, whole)?;
        let w = if body {
            let mt = self.transposed(&m);
            self.mat_mul(&mt, &dm)
        } else {
            let mt = self.transposed(&m);
            self.mat_mul(&dm, &mt)
        };
        // The skew part: ω = ½ [W₂₁ − W₁₂, W₀₂ − W₂₀, W₁₀ − W₀₁].
        let v = [(2, 1), (0, 2), (1, 0)]
            .map(|(i, j)| self.g.sum(&[(w.at(i, j), 0.5), (w.at(j, i), -0.5)]))
            .to_vec();
        Ok(Value::Vector(v))
    }

    /// Lowers a call of a matrix builtin, or returns `None` if `lowering`
    /// is not one.
    pub(super) fn matrix_call(
        &mut self,
        lowering: super::Lowering,
        args: &[&Expr],
        whole: &Expr,
    ) -> syn::Result<Option<Value>> {
        use super::Lowering as L;
        let v = match lowering {
            L::Diag => {
                if args.is_empty() {
                    return Err(syn::Error::new_spanned(
                        whole,
                        "`diag` takes the diagonal entries, at least one: `diag(a, b, c)`",
                    ));
                }
                let mut d = Vec::with_capacity(args.len());
                for a in args {
                    d.push(self.scalar_value(a)?);
                }
                let n = d.len();
                let zero = self.zero();
                let e = (0..n * n)
                    .map(|k| if k / n == k % n { d[k / n] } else { zero })
                    .collect();
                Value::Matrix(Matrix::new(n, n, e))
            }
            L::Identity => {
                let n = match args {
                    [] => 3,
                    [a] => {
                        let n = self.int_expr(a)?;
                        match usize::try_from(n) {
                            Ok(n) if (1..=64).contains(&n) => n,
                            _ => {
                                return Err(syn::Error::new_spanned(
                                    a,
                                    format!("`identity(n)` takes n from 1 to 64, found {n}"),
                                ));
                            }
                        }
                    }
                    _ => {
                        return Err(syn::Error::new_spanned(
                            whole,
                            format!(
                                "`identity` takes no argument (3×3) or one (n×n), found {}",
                                args.len()
                            ),
                        ));
                    }
                };
                Value::Matrix(self.identity_matrix(n))
            }
            _ => return Ok(None),
        };
        Ok(Some(v))
    }

    /// Lowers a call of a fixed-arity matrix or rotation builtin, or returns
    /// `None` if `lowering` is not one.
    pub(super) fn matrix_call_fixed(
        &mut self,
        lowering: super::Lowering,
        name: &syn::Ident,
        args: &[&Expr],
        whole: &Expr,
    ) -> syn::Result<Option<Value>> {
        use super::Lowering as L;
        let v = match lowering {
            L::Skew => {
                let v = self.vector(args[0])?;
                if v.len() != 3 {
                    return Err(syn::Error::new_spanned(
                        args[0],
                        format!("`skew` takes a 3-vector, found a {}-vector", v.len()),
                    ));
                }
                Value::Matrix(self.skew_of(&v))
            }
            L::Outer => {
                let u = self.vector(args[0])?;
                let v = self.vector(args[1])?;
                let e = u
                    .iter()
                    .flat_map(|&a| v.iter().map(move |&b| (a, b)))
                    .map(|(a, b)| self.g.mul(a, b))
                    .collect();
                Value::Matrix(Matrix::new(u.len(), v.len(), e))
            }
            L::Transpose => {
                let m = self.matrix(args[0])?;
                Value::Matrix(self.transposed(&m))
            }
            L::Trace => {
                let m = self.square(args[0], "`trace`")?;
                let terms: Vec<(Id, f64)> = (0..m.rows).map(|i| (m.at(i, i), 1.0)).collect();
                Value::Scalar(self.g.sum(&terms))
            }
            L::Rot(axis) => {
                let a = self.scalar_value(args[0])?;
                self.rot_elementary(axis, a)
            }
            L::RotAxis => {
                let k = self.vector(args[0])?;
                let a = self.scalar_value(args[1])?;
                self.rot_axis(&k, a, args[0])?
            }
            L::RotQuat => {
                let mut q = [Id(0); 4];
                for (i, a) in args.iter().enumerate() {
                    q[i] = self.scalar_value(a)?;
                }
                self.rot_quat(q, whole)?
            }
            L::BodyAngularVelocity => self.angular_velocity(name, args[0], whole, true)?,
            L::SpaceAngularVelocity => self.angular_velocity(name, args[0], whole, false)?,
            L::RigidBody => {
                let m = self.scalar_value(args[0])?;
                let inertia = self.square(args[1], "an inertia tensor")?;
                if inertia.rows != 3 {
                    return Err(syn::Error::new_spanned(
                        args[1],
                        format!("an inertia tensor is 3×3, found a {}", inertia.shape()),
                    ));
                }
                let Value::Vector(w) = self.angular_velocity(name, args[2], whole, true)? else {
                    unreachable!("an angular velocity is a vector")
                };
                let p = self.vector(args[3])?;
                // ṗ and |ṗ|² in the frames p was written in, if it is rotated.
                let pd = match self.dt_rotated(&p, |l, v| l.dt_ids(name, v, args[3])) {
                    Some(pd) => pd?,
                    None => self.dt_ids(name, &p, args[3])?,
                };
                let pp = match self.dot_rotated(&pd, &pd) {
                    Some(pp) => pp,
                    None => {
                        let pp: Vec<(Id, f64)> =
                            pd.iter().map(|&x| (self.g.powi(x, 2), 1.0)).collect();
                        self.g.sum(&pp)
                    }
                };
                let iw = self.mat_vec(&inertia, &w);
                let wiw: Vec<(Id, f64)> = w
                    .iter()
                    .zip(&iw)
                    .map(|(&a, &b)| (self.g.mul(a, b), 1.0))
                    .collect();
                let wiw = self.g.sum(&wiw);
                let trans = self.g.mul(m, pp);
                let kinetic = self.g.sum(&[(trans, 0.5), (wiw, 0.5)]);
                self.record_body(kinetic, m, &inertia, &w, &iw, &pd);
                Value::Scalar(kinetic)
            }
            _ => return Ok(None),
        };
        Ok(Some(v))
    }
}
