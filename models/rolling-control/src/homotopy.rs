//! The paper's homotopies and penalty functions.

use bvp_core::Scalar;

/// μ at which every continuation of the paper starts.
pub const MU_START: f64 = 0.95;
/// μ at which the linear homotopies reach their end values.
pub const MU_END: f64 = 0.00001;

/// w(μ) = start + (0.95 − μ)/(0.95 − 0.00001)·(end − start), the linear
/// homotopy of Tables 2.3, 3.6 and 3.7.
pub fn linear_weight<D: Scalar>(mu: D, start: f64, end: f64) -> D {
    (-mu + MU_START) * ((end - start) / (MU_START - MU_END)) + start
}

/// The μ at which [`linear_weight`] equals `w`.
pub fn mu_of_weight(w: f64, start: f64, end: f64) -> f64 {
    MU_START - (w - start) / (end - start) * (MU_START - MU_END)
}

/// The time-reversed sigmoid S(t) = ½[1 + tanh(−t/ε)] = 1/(1 + e^{2t/ε})
/// (2.3), evaluated with the exponential of a non-positive argument only:
/// the dual numbers' tanh goes through cosh, which overflows for |t/ε| above
/// about 355 and turns the derivatives into NaN.
pub fn sigmoid<D: Scalar>(t: D, eps: f64) -> D {
    let x = t * (2.0 / eps);
    if x.re() > 0.0 {
        let e = (-x).exp();
        e / (e + 1.0)
    } else {
        (x.exp() + 1.0).recip()
    }
}

/// The C² cutoff S(y) = [max(0, −y)]⁴ = ReLU⁴(−y) (3.16).
pub fn relu4<D: Scalar>(y: D) -> D {
    if y.re() < 0.0 {
        let m = -y;
        let m2 = m * m;
        m2 * m2
    } else {
        D::from(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_end_points() {
        assert!((linear_weight(MU_START, 0.1, 5000.0) - 0.1f64).abs() < 1e-15);
        assert!((linear_weight(MU_END, 0.1, 5000.0) - 5000.0f64).abs() < 1e-9);
        // Section 2.2: α ≈ 272 at μ ≈ 0.8983.
        assert!((linear_weight(0.8983f64, 0.1, 5000.0) - 272.0).abs() < 1.0);
        assert!(
            (mu_of_weight(linear_weight(0.5f64, 10.0, -1000.0), 10.0, -1000.0) - 0.5).abs() < 1e-14
        );
    }

    #[test]
    fn sigmoid_matches_tanh_form_and_stays_finite() {
        use bvp_core::num_dual::Dual2_64;
        for t in [-0.03, -0.004, 0.0, 0.002, 0.05] {
            let direct: f64 = 0.5 * (1.0 + (-t / 0.01f64).tanh());
            assert!((sigmoid(t, 0.01) - direct).abs() < 1e-15);
        }
        for t in [-12.0, 12.0] {
            let s = sigmoid(Dual2_64::from_re(t).derivative(), 0.01);
            assert!(s.re.is_finite() && s.v1.is_finite() && s.v2.is_finite());
        }
    }

    #[test]
    fn relu4_is_c2_at_zero() {
        use bvp_core::num_dual::Dual2_64;
        let at = |y: f64| relu4(Dual2_64::from_re(y).derivative());
        let (l, r) = (at(-1e-9), at(1e-9));
        assert!(l.re.abs() < 1e-30 && r.re == 0.0);
        assert!(l.v1.abs() < 1e-20 && l.v2.abs() < 1e-15);
        assert_eq!(at(-0.5).re, 0.0625);
    }
}
