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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss6_is_exact_to_degree_11() {
        for k in 0..=11 {
            let q: f64 = GAUSS6_NODES
                .iter()
                .zip(GAUSS6_WEIGHTS)
                .map(|(x, w)| w * x.powi(k))
                .sum();
            assert!(
                (q - 1.0 / (k as f64 + 1.0)).abs() < 1e-15,
                "degree {k}: {q}"
            );
        }
        let q12: f64 = GAUSS6_NODES
            .iter()
            .zip(GAUSS6_WEIGHTS)
            .map(|(x, w)| w * x.powi(12))
            .sum();
        assert!(
            (q12 - 1.0 / 13.0).abs() > 1e-9,
            "degree 12 must not be exact"
        );
    }
}
