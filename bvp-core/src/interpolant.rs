//! Piecewise Hermite interpolants matching each scheme's order.
//!
//! The order-4 scheme uses the cubic through (y, y') at both nodes of an interval,
//! which is exactly its collocation polynomial. The order-6 scheme uses the quintic
//! through (y, y', y''): its collocation polynomial is only fifth-order
//! accurate between nodes, while the nodal data are sixth-order accurate.

use crate::scheme::Scheme;

/// Weights of (y₀, y₀', y₀'', y₁, y₁', y₁'') for the interpolant's value at
/// θ = (s − s₀)/h.
#[inline(always)]
pub(crate) fn value_weights(scheme: Scheme, theta: f64, h: f64) -> [f64; 6] {
    let t = theta;
    let t2 = t * t;
    let t3 = t2 * t;
    match scheme {
        Scheme::Order4 => [
            2.0 * t3 - 3.0 * t2 + 1.0,
            h * (t3 - 2.0 * t2 + t),
            0.0,
            -2.0 * t3 + 3.0 * t2,
            h * (t3 - t2),
            0.0,
        ],
        Scheme::Order6 => {
            let t4 = t3 * t;
            let t5 = t4 * t;
            let h2 = h * h;
            [
                1.0 - 10.0 * t3 + 15.0 * t4 - 6.0 * t5,
                h * (t - 6.0 * t3 + 8.0 * t4 - 3.0 * t5),
                h2 * (0.5 * t2 - 1.5 * t3 + 1.5 * t4 - 0.5 * t5),
                10.0 * t3 - 15.0 * t4 + 6.0 * t5,
                h * (-4.0 * t3 + 7.0 * t4 - 3.0 * t5),
                h2 * (0.5 * t3 - t4 + 0.5 * t5),
            ]
        }
    }
}

/// Weights of (y₀, y₀', y₀'', y₁, y₁', y₁'') for the interpolant's
/// s-derivative at θ = (s − s₀)/h.
#[inline(always)]
pub(crate) fn slope_weights(scheme: Scheme, theta: f64, h: f64) -> [f64; 6] {
    let t = theta;
    let t2 = t * t;
    let t3 = t2 * t;
    match scheme {
        Scheme::Order4 => [
            (6.0 * t2 - 6.0 * t) / h,
            3.0 * t2 - 4.0 * t + 1.0,
            0.0,
            (-6.0 * t2 + 6.0 * t) / h,
            3.0 * t2 - 2.0 * t,
            0.0,
        ],
        Scheme::Order6 => {
            let t4 = t3 * t;
            [
                (-30.0 * t2 + 60.0 * t3 - 30.0 * t4) / h,
                1.0 - 18.0 * t2 + 32.0 * t3 - 15.0 * t4,
                h * (t - 4.5 * t2 + 6.0 * t3 - 2.5 * t4),
                (30.0 * t2 - 60.0 * t3 + 30.0 * t4) / h,
                -12.0 * t2 + 28.0 * t3 - 15.0 * t4,
                h * (1.5 * t2 - 4.0 * t3 + 2.5 * t4),
            ]
        }
    }
}

/// Node data of one interval: values, first and (for the order-6 scheme) second
/// derivatives at both ends. `ypp` slices are empty for the order-4 scheme.
pub(crate) struct IntervalData<'a> {
    pub y0: &'a [f64],
    pub yp0: &'a [f64],
    pub ypp0: &'a [f64],
    pub y1: &'a [f64],
    pub yp1: &'a [f64],
    pub ypp1: &'a [f64],
}

impl IntervalData<'_> {
    /// Writes Σ c_j d_j into `out` (length n), d = (y₀, y₀', y₀'', y₁, y₁',
    /// y₁''), for weights c from [`value_weights`] or [`slope_weights`].
    #[inline(always)]
    pub fn combine_into(&self, c: &[f64; 6], out: &mut [f64]) {
        let n = out.len();
        let (y0, yp0, y1, yp1) = (&self.y0[..n], &self.yp0[..n], &self.y1[..n], &self.yp1[..n]);
        if self.ypp0.is_empty() {
            for i in 0..n {
                out[i] = c[0] * y0[i] + c[1] * yp0[i] + c[3] * y1[i] + c[4] * yp1[i];
            }
        } else {
            let (ypp0, ypp1) = (&self.ypp0[..n], &self.ypp1[..n]);
            for i in 0..n {
                let mut v = c[0] * y0[i] + c[1] * yp0[i] + c[3] * y1[i] + c[4] * yp1[i];
                v += c[2] * ypp0[i] + c[5] * ypp1[i];
                out[i] = v;
            }
        }
    }
}

/// Index k of the interval [mesh[k], mesh[k+1]] containing s, clamped to the
/// first and last interval outside [a, b].
#[inline(always)]
pub(crate) fn locate(mesh: &[f64], s: f64) -> usize {
    let last = mesh.len() - 2;
    match mesh.binary_search_by(|m| m.total_cmp(&s)) {
        Ok(k) => k.min(last),
        Err(k) => k.saturating_sub(1).min(last),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each interpolant reproduces polynomials up to its degree exactly.
    #[test]
    fn hermite_reproduces_polynomials_of_its_degree() {
        for (scheme, degree) in [(Scheme::Order4, 3), (Scheme::Order6, 5)] {
            let (s0, h) = (0.3, 0.7);
            let p = |s: f64| {
                (0..=degree)
                    .map(|k| (k as f64 + 1.0) * s.powi(k))
                    .sum::<f64>()
            };
            let dp = |s: f64| {
                (1..=degree)
                    .map(|k| (k as f64 + 1.0) * k as f64 * s.powi(k - 1))
                    .sum::<f64>()
            };
            let ddp = |s: f64| {
                (2..=degree)
                    .map(|k| (k as f64 + 1.0) * (k * (k - 1)) as f64 * s.powi(k - 2))
                    .sum::<f64>()
            };
            let (s1, second) = (s0 + h, scheme.uses_second_derivative());
            let ypp0 = if second { vec![ddp(s0)] } else { vec![] };
            let ypp1 = if second { vec![ddp(s1)] } else { vec![] };
            let data = IntervalData {
                y0: &[p(s0)],
                yp0: &[dp(s0)],
                ypp0: &ypp0,
                y1: &[p(s1)],
                yp1: &[dp(s1)],
                ypp1: &ypp1,
            };
            for theta in [0.0, 0.13, 0.5, 0.77, 1.0] {
                let (mut v, mut d) = ([0.0], [0.0]);
                data.combine_into(&value_weights(scheme, theta, h), &mut v);
                data.combine_into(&slope_weights(scheme, theta, h), &mut d);
                let s = s0 + theta * h;
                assert!((v[0] - p(s)).abs() < 1e-12, "{scheme:?} value at {theta}");
                assert!((d[0] - dp(s)).abs() < 1e-11, "{scheme:?} slope at {theta}");
            }
        }
    }

    #[test]
    fn locate_finds_interval() {
        let mesh = [0.0, 0.25, 0.5, 1.0];
        assert_eq!(locate(&mesh, -1.0), 0);
        assert_eq!(locate(&mesh, 0.0), 0);
        assert_eq!(locate(&mesh, 0.3), 1);
        assert_eq!(locate(&mesh, 0.5), 2);
        assert_eq!(locate(&mesh, 1.0), 2);
        assert_eq!(locate(&mesh, 2.0), 2);
    }
}
