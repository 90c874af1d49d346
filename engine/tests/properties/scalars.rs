//! The scalars the trees are evaluated in: `f64`, values with a running
//! error bound ([`Bound`], see the tolerance rule of the crate docs) and
//! forward-mode dual numbers ([`Dual`]).

use super::*;

pub(crate) trait Scalar: Copy + Debug {
    fn cst(x: f64) -> Self;
    fn is_zero(self) -> bool;
    fn add(self, o: Self) -> Self;
    fn sub(self, o: Self) -> Self;
    fn mul(self, o: Self) -> Self;
    fn div(self, o: Self) -> Self;
    fn neg(self) -> Self;
    fn powi(self, n: i32) -> Self;
    fn pow(self, p: Self) -> Self;
    fn func(self, f: Func) -> Self;
    fn atan2(self, x: Self) -> Self;
}

impl Scalar for f64 {
    fn cst(x: f64) -> Self {
        x
    }
    fn is_zero(self) -> bool {
        self == 0.0
    }
    fn add(self, o: Self) -> Self {
        self + o
    }
    fn sub(self, o: Self) -> Self {
        self - o
    }
    fn mul(self, o: Self) -> Self {
        self * o
    }
    fn div(self, o: Self) -> Self {
        self / o
    }
    fn neg(self) -> Self {
        -self
    }
    fn powi(self, n: i32) -> Self {
        f64::powi(self, n)
    }
    fn pow(self, p: Self) -> Self {
        self.powf(p)
    }
    fn func(self, f: Func) -> Self {
        f.apply(self)
    }
    fn atan2(self, x: Self) -> Self {
        f64::atan2(self, x)
    }
}

/// f'(a), given `fa = f(a)`, in any scalar type.
pub(crate) fn outer_derivative<T: Scalar>(f: Func, a: T, fa: T) -> T {
    let one = T::cst(1.0);
    match f {
        Func::Sin => a.func(Func::Cos),
        Func::Cos => a.func(Func::Sin).neg(),
        Func::Tan => one.add(fa.mul(fa)),
        Func::Asin => one.div(one.sub(a.mul(a)).func(Func::Sqrt)),
        Func::Acos => one.div(one.sub(a.mul(a)).func(Func::Sqrt)).neg(),
        Func::Atan => one.div(one.add(a.mul(a))),
        Func::Sinh => a.func(Func::Cosh),
        Func::Cosh => a.func(Func::Sinh),
        Func::Tanh => one.sub(fa.mul(fa)),
        Func::Exp => fa,
        Func::Ln => one.div(a),
        Func::Sqrt => T::cst(0.5).div(fa),
    }
}

/// A value with a first-order running error bound: the computed `v` is within
/// `u·s` of the exact result of the same formula.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Bound {
    pub(crate) v: f64,
    pub(crate) s: f64,
}

impl Bound {
    pub(crate) fn exact(v: f64) -> Bound {
        Bound { v, s: 0.0 }
    }

    /// True if linearizing a non-linear operation at this operand is unsafe.
    pub(crate) fn too_rough(self) -> bool {
        // NaN counts as too rough.
        self.s > 0.0
            && (K * U * self.s)
                .partial_cmp(&(NONLINEAR_LIMIT * self.v.abs()))
                .is_none_or(std::cmp::Ordering::is_gt)
    }

    /// The result of a non-linear operation: `v`, with propagated error
    /// `prop` plus `roundings·|v|`, or an infinite bound if an operand is too
    /// rough.
    pub(crate) fn nonlinear(v: f64, operands: &[Bound], prop: f64, roundings: f64) -> Bound {
        if operands.iter().any(|o| o.too_rough()) {
            return Bound {
                v,
                s: f64::INFINITY,
            };
        }
        Bound {
            v,
            s: prop + roundings * v.abs(),
        }
    }
}

/// `|d|·s`, zero when the operand is exact (so an infinite slope at an exact
/// operand does not poison the bound).
pub(crate) fn weighted(d: f64, s: f64) -> f64 {
    if s == 0.0 { 0.0 } else { d.abs() * s }
}

impl Scalar for Bound {
    fn cst(x: f64) -> Self {
        Bound::exact(x)
    }
    fn is_zero(self) -> bool {
        self.v == 0.0 && self.s == 0.0
    }
    fn add(self, o: Self) -> Self {
        let v = self.v + o.v;
        Bound {
            v,
            s: self.s + o.s + v.abs(),
        }
    }
    fn sub(self, o: Self) -> Self {
        let v = self.v - o.v;
        Bound {
            v,
            s: self.s + o.s + v.abs(),
        }
    }
    fn mul(self, o: Self) -> Self {
        // Bilinear: the second-order term is added instead of requiring
        // smooth operands.
        let v = self.v * o.v;
        let prop = weighted(o.v, self.s) + weighted(self.v, o.s) + K * U * self.s * o.s;
        Bound::nonlinear(v, &[], prop, 1.0)
    }
    fn div(self, o: Self) -> Self {
        let v = self.v / o.v;
        let prop = weighted(1.0 / o.v, self.s) + weighted(v / o.v, o.s);
        Bound::nonlinear(v, &[o], prop, 1.0)
    }
    fn neg(self) -> Self {
        Bound {
            v: -self.v,
            s: self.s,
        }
    }
    fn powi(self, n: i32) -> Self {
        if n == 0 {
            return Bound::exact(1.0);
        }
        let v = self.v.powi(n);
        let prop = weighted(f64::from(n) * self.v.powi(n - 1), self.s);
        Bound::nonlinear(v, &[self], prop, f64::from(n.abs()) + 1.0)
    }
    fn pow(self, p: Self) -> Self {
        let v = self.v.powf(p.v);
        let prop = weighted(p.v * self.v.powf(p.v - 1.0), self.s) + weighted(v * self.v.ln(), p.s);
        Bound::nonlinear(v, &[self, p], prop, 2.0)
    }
    fn func(self, f: Func) -> Self {
        let v = f.apply(self.v);
        let prop = weighted(outer_derivative(f, self.v, v), self.s);
        Bound::nonlinear(v, &[self], prop, 2.0)
    }
    fn atan2(self, x: Self) -> Self {
        let v = self.v.atan2(x.v);
        let r2 = x.v * x.v + self.v * self.v;
        let prop = weighted(x.v / r2, self.s) + weighted(self.v / r2, x.s);
        if self.v == 0.0 && x.v <= 0.0 {
            // On the branch cut (and at the origin) the result depends on the
            // sign of a zero, which canonical forms do not keep (−0 folds
            // into 0): atan2(±0, −1) = ±π, atan2(0, ±0) = 0 or π.
            return Bound::nonlinear(v, &[], f64::INFINITY, 0.0);
        }
        Bound::nonlinear(v, &[self, x], prop, 2.0)
    }
}

/// A forward-mode dual number `v + d·ε`, ε² = 0; nests for higher derivatives.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Dual<T> {
    pub(crate) v: T,
    pub(crate) d: T,
}

impl<T: Scalar> Dual<T> {
    pub(crate) fn var(v: T, d: T) -> Self {
        Dual { v, d }
    }
}

impl<T: Scalar> Scalar for Dual<T> {
    fn cst(x: f64) -> Self {
        Dual {
            v: T::cst(x),
            d: T::cst(0.0),
        }
    }
    fn is_zero(self) -> bool {
        self.v.is_zero() && self.d.is_zero()
    }
    fn add(self, o: Self) -> Self {
        Dual {
            v: self.v.add(o.v),
            d: self.d.add(o.d),
        }
    }
    fn sub(self, o: Self) -> Self {
        Dual {
            v: self.v.sub(o.v),
            d: self.d.sub(o.d),
        }
    }
    fn mul(self, o: Self) -> Self {
        Dual {
            v: self.v.mul(o.v),
            d: self.v.mul(o.d).add(self.d.mul(o.v)),
        }
    }
    fn div(self, o: Self) -> Self {
        let q = self.v.div(o.v);
        Dual {
            v: q,
            d: self.d.sub(q.mul(o.d)).div(o.v),
        }
    }
    fn neg(self) -> Self {
        Dual {
            v: self.v.neg(),
            d: self.d.neg(),
        }
    }
    fn powi(self, n: i32) -> Self {
        if n == 0 {
            return Dual::cst(1.0);
        }
        Dual {
            v: self.v.powi(n),
            d: self.d.mul(T::cst(f64::from(n))).mul(self.v.powi(n - 1)),
        }
    }
    fn pow(self, p: Self) -> Self {
        let v = self.v.pow(p.v);
        let mut d = self.d.mul(p.v).mul(self.v.pow(p.v.sub(T::cst(1.0))));
        if !p.d.is_zero() {
            d = d.add(v.mul(self.v.func(Func::Ln)).mul(p.d));
        }
        Dual { v, d }
    }
    fn func(self, f: Func) -> Self {
        let v = self.v.func(f);
        Dual {
            v,
            d: self.d.mul(outer_derivative(f, self.v, v)),
        }
    }
    fn atan2(self, x: Self) -> Self {
        let (y, x) = (self, x);
        let r2 = x.v.mul(x.v).add(y.v.mul(y.v));
        Dual {
            v: y.v.atan2(x.v),
            d: x.v.mul(y.d).sub(y.v.mul(x.d)).div(r2),
        }
    }
}
