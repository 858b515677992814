//! Gauss–Legendre quadrature on [0, 1].

/// Six-point Gauss–Legendre nodes on [0, 1]; exact for degree 11, enough for
/// products of two quintic interpolants and for the defect integrals.
pub const GAUSS6_NODES: [f64; 6] = [
    0.5 - 0.5 * 0.932_469_514_203_152,
    0.5 - 0.5 * 0.661_209_386_466_264_5,
    0.5 - 0.5 * 0.238_619_186_083_196_9,
    0.5 + 0.5 * 0.238_619_186_083_196_9,
    0.5 + 0.5 * 0.661_209_386_466_264_5,
    0.5 + 0.5 * 0.932_469_514_203_152,
];

/// Weights matching [`GAUSS6_NODES`]; they sum to 1.
pub const GAUSS6_WEIGHTS: [f64; 6] = [
    0.5 * 0.171_324_492_379_170_4,
    0.5 * 0.360_761_573_048_138_6,
    0.5 * 0.467_913_934_572_691,
    0.5 * 0.467_913_934_572_691,
    0.5 * 0.360_761_573_048_138_6,
    0.5 * 0.171_324_492_379_170_4,
];

/// Four-point Gauss–Legendre nodes on [0, 1]; exact for degree 7, enough
/// for products of two cubic interpolants.
pub const GAUSS4_NODES: [f64; 4] = [
    0.5 - 0.5 * 0.861_136_311_594_052_6,
    0.5 - 0.5 * 0.339_981_043_584_856_3,
    0.5 + 0.5 * 0.339_981_043_584_856_3,
    0.5 + 0.5 * 0.861_136_311_594_052_6,
];

/// Weights matching [`GAUSS4_NODES`]; they sum to 1.
pub const GAUSS4_WEIGHTS: [f64; 4] = [
    0.5 * 0.347_854_845_137_453_9,
    0.5 * 0.652_145_154_862_546_1,
    0.5 * 0.652_145_154_862_546_1,
    0.5 * 0.347_854_845_137_453_9,
];

/// Five-point Gauss–Lobatto nodes on [0, 1], the ends included; exact for
/// degree 7.
pub const LOBATTO5_NODES: [f64; 5] = [
    0.0,
    0.5 - 0.5 * 0.654_653_670_707_977_1,
    0.5,
    0.5 + 0.5 * 0.654_653_670_707_977_1,
    1.0,
];

/// Weights matching [`LOBATTO5_NODES`] (1/20, 49/180, 16/45, 49/180, 1/20);
/// they sum to 1.
pub const LOBATTO5_WEIGHTS: [f64; 5] = [
    1.0 / 20.0,
    49.0 / 180.0,
    16.0 / 45.0,
    49.0 / 180.0,
    1.0 / 20.0,
];

#[cfg(test)]
mod tests {
    use super::*;

    /// Asserts that the rule integrates s^k over [0, 1] to rounding for
    /// k ≤ `degree` and misses s^(degree+1) by more than `miss`.
    fn assert_exact_to(nodes: &[f64], weights: &[f64], degree: i32, miss: f64) {
        let moment =
            |k: i32| -> f64 { nodes.iter().zip(weights).map(|(x, w)| w * x.powi(k)).sum() };
        for k in 0..=degree {
            let q = moment(k);
            assert!(
                (q - 1.0 / (k as f64 + 1.0)).abs() < 1e-15,
                "degree {k}: {q}"
            );
        }
        let next = degree + 1;
        assert!(
            (moment(next) - 1.0 / (next as f64 + 1.0)).abs() > miss,
            "degree {next} must not be exact"
        );
    }

    #[test]
    fn gauss4_is_exact_to_degree_7() {
        assert_exact_to(&GAUSS4_NODES, &GAUSS4_WEIGHTS, 7, 1e-7);
    }

    #[test]
    fn gauss6_is_exact_to_degree_11() {
        assert_exact_to(&GAUSS6_NODES, &GAUSS6_WEIGHTS, 11, 1e-9);
    }

    #[test]
    fn lobatto5_is_exact_to_degree_7() {
        assert_exact_to(&LOBATTO5_NODES, &LOBATTO5_WEIGHTS, 7, 1e-6);
    }
}
