//! The elementary functions generated code calls, for `f64` and `f32`, with
//! or without `std`.
//!
//! `#[lagrangian]` emits `Float::sin(x)` through this trait rather than the
//! inherent `x.sin()`, which exists only with `std`: with the `std` feature
//! each method is the inherent one (the same machine code, every method is
//! `#[inline(always)]`), without it the same function of `libm`, so a
//! `no_std` crate can declare systems. Only the operations the generated code
//! uses are here.

/// A floating-point scalar of generated code: `f64` or `f32`.
pub trait Float: Copy {
    /// sin x.
    fn sin(self) -> Self;
    /// cos x.
    fn cos(self) -> Self;
    /// (sin x, cos x).
    fn sin_cos(self) -> (Self, Self);
    /// tan x.
    fn tan(self) -> Self;
    /// asin x.
    fn asin(self) -> Self;
    /// acos x.
    fn acos(self) -> Self;
    /// atan x.
    fn atan(self) -> Self;
    /// atan2(self, x): the angle of (x, self).
    fn atan2(self, x: Self) -> Self;
    /// sinh x.
    fn sinh(self) -> Self;
    /// cosh x.
    fn cosh(self) -> Self;
    /// tanh x.
    fn tanh(self) -> Self;
    /// eˣ.
    fn exp(self) -> Self;
    /// ln x.
    fn ln(self) -> Self;
    /// √x.
    fn sqrt(self) -> Self;
    /// |x|.
    fn abs(self) -> Self;
    /// xⁿ for an integer n.
    fn powi(self, n: i32) -> Self;
    /// xʸ.
    fn powf(self, y: Self) -> Self;
}

macro_rules! float {
    ($t:ty, $($name:ident($($arg:ident: $at:ty),*) = $libm:ident;)*) => {
        impl Float for $t {
            $(
                #[inline(always)]
                fn $name(self, $($arg: $at),*) -> Self {
                    #[cfg(feature = "std")]
                    {
                        <$t>::$name(self, $($arg),*)
                    }
                    #[cfg(not(feature = "std"))]
                    {
                        libm::$libm(self, $($arg),*)
                    }
                }
            )*
            #[inline(always)]
            fn sin_cos(self) -> (Self, Self) {
                #[cfg(feature = "std")]
                {
                    <$t>::sin_cos(self)
                }
                #[cfg(not(feature = "std"))]
                {
                    (Float::sin(self), Float::cos(self))
                }
            }
            #[inline(always)]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline(always)]
            fn powi(self, n: i32) -> Self {
                #[cfg(feature = "std")]
                {
                    <$t>::powi(self, n)
                }
                #[cfg(not(feature = "std"))]
                {
                    powi(self, n)
                }
            }
        }
    };
}

float!(f64,
    sin() = sin; cos() = cos; tan() = tan; asin() = asin; acos() = acos; atan() = atan;
    atan2(x: f64) = atan2; sinh() = sinh; cosh() = cosh; tanh() = tanh; exp() = exp;
    ln() = log; sqrt() = sqrt; powf(y: f64) = pow;
);
float!(f32,
    sin() = sinf; cos() = cosf; tan() = tanf; asin() = asinf; acos() = acosf; atan() = atanf;
    atan2(x: f32) = atan2f; sinh() = sinhf; cosh() = coshf; tanh() = tanhf; exp() = expf;
    ln() = logf; sqrt() = sqrtf; powf(y: f32) = powf;
);

/// xⁿ by repeated squaring (what `powi` does without `std`; generated code
/// writes n ≤ 3 as products and calls this only for |n| ≥ 4).
#[cfg(not(feature = "std"))]
fn powi<T: Copy + core::ops::Mul<Output = T> + core::ops::Div<Output = T> + From<u8>>(
    x: T,
    n: i32,
) -> T {
    let one = T::from(1u8);
    let mut base = x;
    let mut e = n.unsigned_abs();
    let mut acc = one;
    while e > 0 {
        if e & 1 == 1 {
            acc = acc * base;
        }
        base = base * base;
        e >>= 1;
    }
    if n < 0 { one / acc } else { acc }
}

#[cfg(test)]
mod tests {
    use super::Float;

    /// Each method is the inherent one (with `std`) bit for bit, at points
    /// spread over each function's domain.
    #[test]
    fn forwards_to_the_inherent_functions() {
        for i in 0..200 {
            let x = -3.0 + 0.031 * f64::from(i);
            let y = 0.7 + 0.013 * f64::from(i);
            assert_eq!(Float::sin(x).to_bits(), x.sin().to_bits());
            assert_eq!(Float::sin_cos(x), x.sin_cos());
            assert_eq!(Float::atan2(x, y).to_bits(), x.atan2(y).to_bits());
            assert_eq!(Float::sqrt(y).to_bits(), y.sqrt().to_bits());
            assert_eq!(Float::powf(y, x).to_bits(), y.powf(x).to_bits());
            assert_eq!(Float::powi(x, 5).to_bits(), x.powi(5).to_bits());
            let xf = x as f32;
            assert_eq!(Float::cos(xf).to_bits(), xf.cos().to_bits());
            assert_eq!(Float::ln(y as f32).to_bits(), (y as f32).ln().to_bits());
        }
    }
}
