//! Fixed-size forward-mode numbers for [`crate::ad`]: a hyper-dual number
//! x = re + Σ eps1ᵢ εᵢ + Σ eps2ⱼ δⱼ + Σ eps12ᵢⱼ εᵢδⱼ (εᵢεₖ = δⱼδₗ = 0) whose
//! parts are plain arrays, so that every operation is straight-line code
//! over `M`, `N` and `M × N` lanes that the compiler inlines and
//! vectorizes. With `N = 0` it is a first-order dual number with `M`
//! directions ([`Dual`]).
//!
//! num-dual's `DualSVec64` and `HyperDualSVec64` keep each part as an
//! `Option` of a nalgebra matrix, and their arithmetic, branching on every
//! part and calling through nalgebra, was the largest item of the models'
//! profiles (docs/performance.md). Every formula here evaluates in the same
//! order as num-dual 0.15's, so values are the same bit for bit wherever
//! they are finite: num-dual skips absent parts where this type adds exact
//! zeros.

use std::fmt;
use std::iter::{Product, Sum};
use std::ops::{
    Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Rem, RemAssign, Sub, SubAssign,
};

use num_dual::{DualNum, DualStruct, Mappable};
use num_traits::{FromPrimitive, Inv, Num, One, Signed, Zero};

/// A hyper-dual number with `M` first and `N` second directions.
#[derive(Clone, Copy, Debug)]
pub struct HyperDual<const M: usize, const N: usize> {
    /// Value.
    pub re: f64,
    /// Derivatives along the first directions.
    pub eps1: [f64; M],
    /// Derivatives along the second directions.
    pub eps2: [f64; N],
    /// Mixed second derivatives, `eps12[i][j]` along first direction i and
    /// second direction j.
    pub eps12: [[f64; N]; M],
}

/// A first-order dual number with `M` directions.
pub type Dual<const M: usize> = HyperDual<M, 0>;

impl<const M: usize, const N: usize> HyperDual<M, N> {
    /// A constant: every derivative zero.
    #[inline]
    pub fn constant(re: f64) -> Self {
        Self {
            re,
            eps1: [0.0; M],
            eps2: [0.0; N],
            eps12: [[0.0; N]; M],
        }
    }

    /// The same number with unit derivative along first direction `index`
    /// (the other first derivatives zero).
    #[inline]
    pub fn seeded1(mut self, index: usize) -> Self {
        self.eps1 = [0.0; M];
        self.eps1[index] = 1.0;
        self
    }

    /// The same number with unit derivative along second direction `index`
    /// (the other second derivatives zero).
    #[inline]
    pub fn seeded2(mut self, index: usize) -> Self {
        self.eps2 = [0.0; N];
        self.eps2[index] = 1.0;
        self
    }

    /// g(x) from g(re) = f0, g'(re) = f1 and g''(re) = f2.
    #[inline]
    fn chain(&self, f0: f64, f1: f64, f2: f64) -> Self {
        let mut r = *self;
        r.re = f0;
        for i in 0..M {
            r.eps1[i] = self.eps1[i] * f1;
            for j in 0..N {
                r.eps12[i][j] = self.eps12[i][j] * f1 + self.eps1[i] * self.eps2[j] * f2;
            }
        }
        for j in 0..N {
            r.eps2[j] = self.eps2[j] * f1;
        }
        r
    }

    /// Every part times `f` (scaling by a constant).
    #[inline]
    fn times(mut self, f: f64) -> Self {
        self.re *= f;
        self.map_parts(|x| x * f)
    }

    /// `op` applied to every derivative part, the value kept.
    #[inline]
    fn map_parts(mut self, op: impl Fn(f64) -> f64) -> Self {
        for i in 0..M {
            self.eps1[i] = op(self.eps1[i]);
            for j in 0..N {
                self.eps12[i][j] = op(self.eps12[i][j]);
            }
        }
        for j in 0..N {
            self.eps2[j] = op(self.eps2[j]);
        }
        self
    }

    /// `op` applied part by part to `self` and `other`.
    #[inline]
    fn zip_with(mut self, other: &Self, op: impl Fn(f64, f64) -> f64) -> Self {
        self.re = op(self.re, other.re);
        for i in 0..M {
            self.eps1[i] = op(self.eps1[i], other.eps1[i]);
            for j in 0..N {
                self.eps12[i][j] = op(self.eps12[i][j], other.eps12[i][j]);
            }
        }
        for j in 0..N {
            self.eps2[j] = op(self.eps2[j], other.eps2[j]);
        }
        self
    }
}

/* Arithmetic between hyper-dual numbers. */

impl<const M: usize, const N: usize> Add<&Self> for HyperDual<M, N> {
    type Output = Self;
    #[inline]
    fn add(self, other: &Self) -> Self {
        self.zip_with(other, |a, b| a + b)
    }
}

impl<const M: usize, const N: usize> Sub<&Self> for HyperDual<M, N> {
    type Output = Self;
    #[inline]
    fn sub(self, other: &Self) -> Self {
        self.zip_with(other, |a, b| a - b)
    }
}

impl<const M: usize, const N: usize> Mul<&Self> for HyperDual<M, N> {
    type Output = Self;
    /// Product rule; ε δ terms as num-dual orders them.
    #[inline]
    fn mul(self, other: &Self) -> Self {
        let (a, b) = (&self, other);
        let mut r = *a;
        r.re = a.re * b.re;
        for i in 0..M {
            r.eps1[i] = b.eps1[i] * a.re + a.eps1[i] * b.re;
            for j in 0..N {
                r.eps12[i][j] = b.eps12[i][j] * a.re
                    + a.eps1[i] * b.eps2[j]
                    + b.eps1[i] * a.eps2[j]
                    + a.eps12[i][j] * b.re;
            }
        }
        for j in 0..N {
            r.eps2[j] = b.eps2[j] * a.re + a.eps2[j] * b.re;
        }
        r
    }
}

impl<const M: usize, const N: usize> Div<&Self> for HyperDual<M, N> {
    type Output = Self;
    /// Quotient rule, with num-dual's groupings: its first-order type
    /// multiplies by 1/b twice, its hyper-dual type by 1/b² once.
    #[inline]
    fn div(self, other: &Self) -> Self {
        let (a, b) = (&self, other);
        let inv = b.re.recip();
        let inv2 = inv * inv;
        let mut r = *a;
        r.re = a.re * inv;
        let first = |da: f64, db: f64| {
            let d = da * b.re - db * a.re;
            if N == 0 {
                d * inv * inv
            } else {
                d * inv2
            }
        };
        let curvature = 2.0 * a.re * inv2 * inv;
        for i in 0..M {
            r.eps1[i] = first(a.eps1[i], b.eps1[i]);
            for j in 0..N {
                r.eps12[i][j] = a.eps12[i][j] * inv
                    - (b.eps12[i][j] * a.re + a.eps1[i] * b.eps2[j] + b.eps1[i] * a.eps2[j]) * inv2
                    + b.eps1[i] * b.eps2[j] * curvature;
            }
        }
        for j in 0..N {
            r.eps2[j] = first(a.eps2[j], b.eps2[j]);
        }
        r
    }
}

impl<const M: usize, const N: usize> Rem<&Self> for HyperDual<M, N> {
    type Output = Self;
    /// a − q b with q = trunc(a / b) held constant (its derivative is zero
    /// where it is defined), the value computed by `f64`'s `%`.
    #[inline]
    fn rem(self, other: &Self) -> Self {
        let q = (self.re / other.re).trunc();
        let mut r = self.zip_with(other, |a, b| a - q * b);
        r.re = self.re % other.re;
        r
    }
}

/// The by-value forms of the binary operators, through the by-reference
/// ones.
macro_rules! by_value {
    ($($trait:ident $method:ident $assign:ident $assign_method:ident),*) => {$(
        impl<const M: usize, const N: usize> $trait for HyperDual<M, N> {
            type Output = Self;
            #[inline]
            fn $method(self, other: Self) -> Self {
                self.$method(&other)
            }
        }
        impl<const M: usize, const N: usize> $assign for HyperDual<M, N> {
            #[inline]
            fn $assign_method(&mut self, other: Self) {
                *self = (*self).$method(&other);
            }
        }
    )*};
}
by_value!(
    Add add AddAssign add_assign,
    Sub sub SubAssign sub_assign,
    Mul mul MulAssign mul_assign,
    Div div DivAssign div_assign,
    Rem rem RemAssign rem_assign
);

impl<const M: usize, const N: usize> Neg for HyperDual<M, N> {
    type Output = Self;
    #[inline]
    fn neg(mut self) -> Self {
        self.re = -self.re;
        self.map_parts(|x| -x)
    }
}

/* Arithmetic with constants. */

impl<const M: usize, const N: usize> Add<f64> for HyperDual<M, N> {
    type Output = Self;
    #[inline]
    fn add(mut self, c: f64) -> Self {
        self.re += c;
        self
    }
}

impl<const M: usize, const N: usize> Sub<f64> for HyperDual<M, N> {
    type Output = Self;
    #[inline]
    fn sub(mut self, c: f64) -> Self {
        self.re -= c;
        self
    }
}

impl<const M: usize, const N: usize> Mul<f64> for HyperDual<M, N> {
    type Output = Self;
    #[inline]
    fn mul(self, c: f64) -> Self {
        self.times(c)
    }
}

impl<const M: usize, const N: usize> Div<f64> for HyperDual<M, N> {
    type Output = Self;
    #[inline]
    fn div(mut self, c: f64) -> Self {
        self.re /= c;
        self.map_parts(|x| x / c)
    }
}

impl<const M: usize, const N: usize> Rem<f64> for HyperDual<M, N> {
    type Output = Self;
    /// a − q c with q = trunc(a / c) constant: the derivatives are a's.
    #[inline]
    fn rem(mut self, c: f64) -> Self {
        self.re %= c;
        self
    }
}

/// The compound assignments with a constant, through the operators.
macro_rules! assign_constant {
    ($($assign:ident $assign_method:ident $method:ident),*) => {$(
        impl<const M: usize, const N: usize> $assign<f64> for HyperDual<M, N> {
            #[inline]
            fn $assign_method(&mut self, c: f64) {
                *self = (*self).$method(c);
            }
        }
    )*};
}
assign_constant!(
    AddAssign add_assign add,
    SubAssign sub_assign sub,
    MulAssign mul_assign mul,
    DivAssign div_assign div,
    RemAssign rem_assign rem
);

/* The num-traits and num-dual traits that `Scalar` asks for. */

impl<const M: usize, const N: usize> From<f64> for HyperDual<M, N> {
    #[inline]
    fn from(re: f64) -> Self {
        Self::constant(re)
    }
}

impl<const M: usize, const N: usize> PartialEq for HyperDual<M, N> {
    /// Compares values only, so that code branches as it would on `f64`.
    #[inline]
    fn eq(&self, other: &Self) -> bool {
        self.re == other.re
    }
}

impl<const M: usize, const N: usize> PartialEq<f64> for HyperDual<M, N> {
    #[inline]
    fn eq(&self, other: &f64) -> bool {
        self.re == *other
    }
}

impl<const M: usize, const N: usize> PartialOrd for HyperDual<M, N> {
    /// Orders by value only, as [`PartialEq`] compares.
    #[inline]
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        self.re.partial_cmp(&other.re)
    }
}

impl<const M: usize, const N: usize> PartialOrd<f64> for HyperDual<M, N> {
    #[inline]
    fn partial_cmp(&self, other: &f64) -> Option<std::cmp::Ordering> {
        self.re.partial_cmp(other)
    }
}

impl<const M: usize, const N: usize> Zero for HyperDual<M, N> {
    #[inline]
    fn zero() -> Self {
        Self::constant(0.0)
    }
    #[inline]
    fn is_zero(&self) -> bool {
        self.re == 0.0
    }
}

impl<const M: usize, const N: usize> One for HyperDual<M, N> {
    #[inline]
    fn one() -> Self {
        Self::constant(1.0)
    }
}

impl<const M: usize, const N: usize> Num for HyperDual<M, N> {
    type FromStrRadixErr = <f64 as Num>::FromStrRadixErr;
    /// A constant parsed as `f64` parses it.
    fn from_str_radix(text: &str, radix: u32) -> Result<Self, Self::FromStrRadixErr> {
        f64::from_str_radix(text, radix).map(Self::constant)
    }
}

impl<const M: usize, const N: usize> Signed for HyperDual<M, N> {
    /// −x where the value's sign bit is set (as for `f64`, −0 and −NaN
    /// count as negative).
    #[inline]
    fn abs(&self) -> Self {
        if self.is_positive() {
            *self
        } else {
            -*self
        }
    }
    #[inline]
    fn abs_sub(&self, other: &Self) -> Self {
        if self.re > other.re {
            *self - other
        } else {
            Self::zero()
        }
    }
    #[inline]
    fn signum(&self) -> Self {
        if self.is_positive() {
            Self::one()
        } else if self.is_zero() {
            Self::zero()
        } else {
            -Self::one()
        }
    }
    /// The sign bit of the value, as `f64`'s `Signed` reads it.
    #[inline]
    fn is_positive(&self) -> bool {
        self.re.is_sign_positive()
    }
    #[inline]
    fn is_negative(&self) -> bool {
        self.re.is_sign_negative()
    }
}

impl<const M: usize, const N: usize> Inv for HyperDual<M, N> {
    type Output = Self;
    #[inline]
    fn inv(self) -> Self {
        self.recip()
    }
}

impl<const M: usize, const N: usize> Sum for HyperDual<M, N> {
    fn sum<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::zero(), |acc, x| acc + x)
    }
}

impl<'a, const M: usize, const N: usize> Sum<&'a Self> for HyperDual<M, N> {
    fn sum<I: Iterator<Item = &'a Self>>(iter: I) -> Self {
        iter.fold(Self::zero(), |acc, x| acc + x)
    }
}

impl<const M: usize, const N: usize> Product for HyperDual<M, N> {
    fn product<I: Iterator<Item = Self>>(iter: I) -> Self {
        iter.fold(Self::one(), |acc, x| acc * x)
    }
}

impl<'a, const M: usize, const N: usize> Product<&'a Self> for HyperDual<M, N> {
    fn product<I: Iterator<Item = &'a Self>>(iter: I) -> Self {
        iter.fold(Self::one(), |acc, x| acc * x)
    }
}

impl<const M: usize, const N: usize> FromPrimitive for HyperDual<M, N> {
    fn from_i64(n: i64) -> Option<Self> {
        f64::from_i64(n).map(Self::constant)
    }
    fn from_u64(n: u64) -> Option<Self> {
        f64::from_u64(n).map(Self::constant)
    }
    fn from_i128(n: i128) -> Option<Self> {
        f64::from_i128(n).map(Self::constant)
    }
    fn from_u128(n: u128) -> Option<Self> {
        f64::from_u128(n).map(Self::constant)
    }
    fn from_f32(n: f32) -> Option<Self> {
        Some(Self::constant(f64::from(n)))
    }
    fn from_f64(n: f64) -> Option<Self> {
        Some(Self::constant(n))
    }
}

impl<const M: usize, const N: usize> fmt::Display for HyperDual<M, N> {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        write!(f, "{}", self.re)?;
        if M > 0 {
            write!(f, " + {:?}ε", self.eps1)?;
        }
        if N > 0 {
            write!(f, " + {:?}δ + {:?}εδ", self.eps2, self.eps12)?;
        }
        Ok(())
    }
}

impl<const M: usize, const N: usize> DualStruct for HyperDual<M, N> {
    type Real = f64;
    type Inner = f64;
    #[inline]
    fn re(&self) -> f64 {
        self.re
    }
    #[inline]
    fn from_inner(inner: &f64) -> Self {
        Self::constant(*inner)
    }
}

impl<const M: usize, const N: usize> Mappable<Self> for HyperDual<M, N> {
    type Output<O> = O;
    #[inline]
    fn map_dual<G: Fn(Self) -> O, O>(self, g: G) -> O {
        g(self)
    }
}

/// The elementary functions by the chain rule, each f0, f1, f2 formed as
/// num-dual forms them.
impl<const M: usize, const N: usize> DualNum for HyperDual<M, N> {
    type Primitive = f64;
    const NDERIV: usize = if N == 0 { 1 } else { 2 };
    type InnerDual = f64;

    #[inline]
    fn from_re(re: f64) -> Self {
        Self::constant(re)
    }

    #[inline]
    fn scale(self, factor: &f64) -> Self {
        self.times(*factor)
    }

    #[inline]
    fn recip(&self) -> Self {
        let rec = self.re.recip();
        let f1 = -rec * rec;
        self.chain(rec, f1, -f1 * rec * 2.0)
    }

    #[inline]
    fn powi(&self, n: i32) -> Self {
        match n {
            0 => Self::one(),
            1 => *self,
            2 => *self * self,
            _ => {
                let x = self.re;
                let pow3 = x.powi(n - 3);
                self.chain(
                    pow3 * x * x * x,
                    pow3 * x * x * f64::from(n),
                    pow3 * x * f64::from(n * (n - 1)),
                )
            }
        }
    }

    #[inline]
    fn powf(&self, n: f64) -> Self {
        if n == 0.0 {
            Self::one()
        } else if n == 1.0 {
            *self
        } else if (n - 1.0 - 1.0).abs() < f64::EPSILON {
            *self * self
        } else {
            let x = self.re;
            let n1 = n - 1.0;
            let pow3 = x.powf(n1 - 1.0 - 1.0);
            self.chain(pow3 * x * x * x, pow3 * x * x * n, pow3 * x * n * n1)
        }
    }

    #[inline]
    fn sqrt(&self) -> Self {
        let rec = self.re.recip();
        let f0 = self.re.sqrt();
        let f1 = f0 * rec * 0.5;
        self.chain(f0, f1, -f1 * rec * 0.5)
    }

    #[inline]
    fn cbrt(&self) -> Self {
        let rec = self.re.recip();
        let third = 1.0 / 3.0;
        let f0 = self.re.cbrt();
        let f1 = f0 * rec * third;
        self.chain(f0, f1, f1 * rec * (third - 1.0))
    }

    #[inline]
    fn exp(&self) -> Self {
        let f = self.re.exp();
        self.chain(f, f, f)
    }

    #[inline]
    fn exp2(&self) -> Self {
        let ln2 = 2.0f64.ln();
        let f0 = self.re.exp2();
        let f1 = f0 * ln2;
        self.chain(f0, f1, f1 * ln2)
    }

    #[inline]
    fn exp_m1(&self) -> Self {
        let f1 = self.re.exp();
        self.chain(self.re.exp_m1(), f1, f1)
    }

    #[inline]
    fn ln(&self) -> Self {
        let rec = self.re.recip();
        self.chain(self.re.ln(), rec, -rec * rec)
    }

    #[inline]
    fn log(&self, base: f64) -> Self {
        let rec = self.re.recip();
        let f1 = rec / base.ln();
        self.chain(self.re.log(base), f1, -f1 * rec)
    }

    #[inline]
    fn log2(&self) -> Self {
        let rec = self.re.recip();
        let f1 = rec / 2.0f64.ln();
        self.chain(self.re.log2(), f1, -f1 * rec)
    }

    #[inline]
    fn log10(&self) -> Self {
        let rec = self.re.recip();
        let f1 = rec / std::f64::consts::LN_10;
        self.chain(self.re.log10(), f1, -f1 * rec)
    }

    #[inline]
    fn ln_1p(&self) -> Self {
        let rec = (self.re + 1.0).recip();
        self.chain(self.re.ln_1p(), rec, -rec * rec)
    }

    #[inline]
    fn sin(&self) -> Self {
        let (s, c) = self.re.sin_cos();
        self.chain(s, c, -s)
    }

    #[inline]
    fn cos(&self) -> Self {
        let (s, c) = self.re.sin_cos();
        self.chain(c, -s, -c)
    }

    #[inline]
    fn tan(&self) -> Self {
        let (s, c) = self.sin_cos();
        s / c
    }

    #[inline]
    fn sin_cos(&self) -> (Self, Self) {
        let (s, c) = self.re.sin_cos();
        (self.chain(s, c, -s), self.chain(c, -s, -c))
    }

    #[inline]
    fn asin(&self) -> Self {
        let x = self.re;
        let rec = (1.0 - x * x).recip();
        let f1 = rec.sqrt();
        self.chain(x.asin(), f1, x * f1 * rec)
    }

    #[inline]
    fn acos(&self) -> Self {
        let x = self.re;
        let rec = (1.0 - x * x).recip();
        let f1 = -rec.sqrt();
        self.chain(x.acos(), f1, x * f1 * rec)
    }

    #[inline]
    fn atan(&self) -> Self {
        let x = self.re;
        let rec = (1.0 + x * x).recip();
        self.chain(x.atan(), rec, -x * rec * rec * 2.0)
    }

    #[inline]
    fn atan2(&self, other: Self) -> Self {
        let mut r = (*self / other).atan();
        r.re = self.re.atan2(other.re);
        r
    }

    #[inline]
    fn sinh(&self) -> Self {
        let s = self.re.sinh();
        self.chain(s, self.re.cosh(), s)
    }

    #[inline]
    fn cosh(&self) -> Self {
        let c = self.re.cosh();
        self.chain(c, self.re.sinh(), c)
    }

    #[inline]
    fn tanh(&self) -> Self {
        self.sinh() / self.cosh()
    }

    #[inline]
    fn asinh(&self) -> Self {
        let x = self.re;
        let rec = (1.0 + x * x).recip();
        let f1 = rec.sqrt();
        self.chain(x.asinh(), f1, -x * f1 * rec)
    }

    #[inline]
    fn acosh(&self) -> Self {
        let x = self.re;
        let rec = (x * x - 1.0).recip();
        let f1 = rec.sqrt();
        self.chain(x.acosh(), f1, -x * f1 * rec)
    }

    #[inline]
    fn atanh(&self) -> Self {
        let x = self.re;
        let rec = (1.0 - x * x).recip();
        self.chain(x.atanh(), rec, x * rec * rec * 2.0)
    }

    fn sph_j0(&self) -> Self {
        if self.re.abs() < f64::EPSILON {
            Self::one() - *self * self / 6.0
        } else {
            self.sin() / self
        }
    }

    fn sph_j1(&self) -> Self {
        if self.re.abs() < f64::EPSILON {
            *self / 3.0
        } else {
            let (s, c) = self.sin_cos();
            (s - *self * c) / (*self * self)
        }
    }

    fn sph_j2(&self) -> Self {
        if self.re.abs() < f64::EPSILON {
            *self * self / 15.0
        } else {
            let (s, c) = self.sin_cos();
            let s2 = *self * self;
            ((s - *self * c) * 3.0 - s2 * s) / (s2 * self)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Scalar;
    use num_dual::{DualSVec64, HyperDualSVec64};
    use proptest::prelude::*;

    /// Every operation and elementary function, composed on four inputs.
    fn composite<D: Scalar>(x: &[D]) -> D {
        let (s, c) = x[0].sin_cos();
        let a = x[1] * s + c / (x[2] * x[2] + 1.0) - x[3].sin() * x[0].cos();
        let b = (x[3] * x[3] + 2.0).sqrt() - x[0].atan2(x[1] + 3.0) + (x[2] * 0.5).atan();
        let e = (x[2] * 0.3).exp() * (x[3] * x[3] + 1.5).ln() + (x[0] * 0.1).exp_m1();
        let p = (x[0] + 2.5).powi(3) - (x[1] * x[1] + 0.5).powf(1.7)
            + x[2].tanh()
            + (x[3] * 0.2).asin()
            - (x[1] * 0.3).acos()
            + x[1].cosh() * (x[0] + 2.5).recip()
            + (x[2] * x[2] + 1.2).acosh()
            + (x[3] * 0.4).atanh()
            + x[0].sinh().asinh()
            + (x[1] + 4.0).cbrt()
            + (x[2] + 3.0).log(3.0)
            + (x[3] + 2.0).log2()
            + (x[0] + 2.0).log10()
            + (x[1] * 0.2).ln_1p()
            + x[2].exp2()
            + (x[3] * 0.5).tan();
        let q = (x[0] * x[1] - x[2]).abs() + (x[3] - 0.1).signum() * x[0].powi(2);
        let mut r = a * b - e / p + q;
        r += x[1];
        r -= x[2] * 2.0;
        r *= x[3] + 1.5;
        r /= x[0] + 3.0;
        r * 0.5 + 1.0
    }

    fn num_dual_part<T: Copy>(part: &Option<T>, at: impl Fn(&T) -> f64) -> f64 {
        part.as_ref().map_or(0.0, at)
    }

    proptest! {
        /// The same values as num-dual's types (equal as f64; num-dual's
        /// absent parts are zeros here).
        #[test]
        fn values_equal_num_duals(x in prop::collection::vec(-0.9..0.9f64, 4)) {
            let ours: Vec<HyperDual<4, 4>> = (0..4)
                .map(|i| HyperDual::constant(x[i]).seeded1(i).seeded2(i))
                .collect();
            let theirs: Vec<HyperDualSVec64<4, 4>> = (0..4)
                .map(|i| HyperDualSVec64::from_re(x[i]).derivative1(i).derivative2(i))
                .collect();
            let (h, g) = (composite(&ours), composite(&theirs));
            prop_assert_eq!(h.re, g.re);
            for i in 0..4 {
                prop_assert_eq!(h.eps1[i], num_dual_part(&g.eps1.0, |e| e[i]));
                prop_assert_eq!(h.eps2[i], num_dual_part(&g.eps2.0, |e| e[i]));
                for j in 0..4 {
                    prop_assert_eq!(h.eps12[i][j], num_dual_part(&g.eps1eps2.0, |e| e[(i, j)]));
                }
            }
            let ours: Vec<Dual<8>> = (0..4).map(|i| Dual::constant(x[i]).seeded1(2 * i)).collect();
            let theirs: Vec<DualSVec64<8>> =
                (0..4).map(|i| DualSVec64::from_re(x[i]).derivative(2 * i)).collect();
            let (d, e) = (composite(&ours), composite(&theirs));
            prop_assert_eq!(d.re, e.re);
            for k in 0..8 {
                prop_assert_eq!(d.eps1[k], num_dual_part(&e.eps.0, |v| v[k]));
            }
        }

        /// The Hessian is symmetric: ε and δ are seeded alike.
        #[test]
        fn hessian_is_symmetric(x in prop::collection::vec(-0.9..0.9f64, 4)) {
            let z: Vec<HyperDual<4, 4>> = (0..4)
                .map(|i| HyperDual::constant(x[i]).seeded1(i).seeded2(i))
                .collect();
            let h = composite(&z);
            for i in 0..4 {
                prop_assert_eq!(h.eps1[i], h.eps2[i]);
                for j in 0..i {
                    let scale = h.eps12[i][j].abs().max(1.0);
                    prop_assert!((h.eps12[i][j] - h.eps12[j][i]).abs() <= 1e-13 * scale);
                }
            }
        }
    }

    /// g(x), g'(x) and g''(x) from one seeded evaluation.
    fn derivatives(g: impl Fn(HyperDual<1, 1>) -> HyperDual<1, 1>, x: f64) -> [f64; 3] {
        let r = g(HyperDual::constant(x).seeded1(0).seeded2(0));
        [r.re, r.eps1[0], r.eps12[0][0]]
    }

    fn assert_close(got: [f64; 3], want: [f64; 3]) {
        for (g, w) in got.iter().zip(want) {
            assert!(
                (g - w).abs() <= 1e-14 * w.abs().max(1.0),
                "{got:?} against {want:?}"
            );
        }
    }

    #[test]
    fn elementary_functions_match_their_closed_forms() {
        let x = 0.37_f64;
        let c = x.cos();
        assert_close(
            derivatives(|v| v.tan(), x),
            [x.tan(), 1.0 / (c * c), 2.0 * x.tan() / (c * c)],
        );
        let w = 1.0 - x * x;
        assert_close(
            derivatives(|v| v.asin(), x),
            [x.asin(), 1.0 / w.sqrt(), x / w.powf(1.5)],
        );
        assert_close(
            derivatives(|v| v.atanh(), x),
            [x.atanh(), 1.0 / w, 2.0 * x / (w * w)],
        );
        assert_close(
            derivatives(|v| v.cbrt(), x),
            [
                x.cbrt(),
                x.powf(-2.0 / 3.0) / 3.0,
                -2.0 / 9.0 * x.powf(-5.0 / 3.0),
            ],
        );
        assert_close(
            derivatives(|v| v.powf(2.7), x),
            [x.powf(2.7), 2.7 * x.powf(1.7), 2.7 * 1.7 * x.powf(0.7)],
        );
        assert_close(
            derivatives(|v| v.powi(-3), x),
            [x.powi(-3), -3.0 * x.powi(-4), 12.0 * x.powi(-5)],
        );
        assert_close(
            derivatives(|v| (v * v).sqrt().recip(), x),
            [1.0 / x, -1.0 / (x * x), 2.0 / (x * x * x)],
        );
        assert_close(derivatives(|v| v.tanh(), x), {
            let t = x.tanh();
            [t, 1.0 - t * t, -2.0 * t * (1.0 - t * t)]
        });
        assert_close(derivatives(|v| v.sph_j0(), x), {
            let (s, c) = x.sin_cos();
            [
                s / x,
                (x * c - s) / (x * x),
                ((2.0 - x * x) * s - 2.0 * x * c) / (x * x * x),
            ]
        });
    }

    #[test]
    fn remainders_hold_the_quotient_constant() {
        // x % 0.1 = x − 3·0.1 near 0.37: slope 1, no curvature.
        assert_close(derivatives(|v| v % 0.1, 0.37), [0.37 % 0.1, 1.0, 0.0]);
        // 2 % y = 2 − 5y near y = 0.37: slope −5.
        assert_close(
            derivatives(|v| HyperDual::constant(2.0) % v, 0.37),
            [2.0 % 0.37, -5.0, 0.0],
        );
    }

    #[test]
    fn conversions_keep_fractions() {
        let half: HyperDual<2, 2> = FromPrimitive::from_f64(2.5).unwrap_or_else(HyperDual::zero);
        assert_eq!(half.re, 2.5);
        let parsed = HyperDual::<2, 0>::from_str_radix("0.125", 10).map(|d| d.re);
        assert_eq!(parsed.ok(), Some(0.125));
        assert!(HyperDual::<2, 0>::from_str_radix("x", 10).is_err());
    }
}
