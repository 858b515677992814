//! Mesh selection by equidistribution of the local error.
//!
//! With a local indicator η_k ∝ h_k^p, interval k needs
//! m_k = (η_k / target)^{1/p} subintervals to bring its error to the
//! target. The new mesh places ⌈Σ m_k⌉ intervals so that each carries the
//! same share of the piecewise-constant density m_k / h_k: refinement where
//! the error is large, coarsening where it is small.

/// Largest factor by which a refinement pass may merge intervals; guards
/// against a few tiny estimates erasing a region of the mesh at once.
pub(crate) const REFINE_COARSENING: f64 = 4.0;
/// Largest merge factor of the coarsening pass after an accepted solve: its
/// result is verified like any other, and a region refined early (before a
/// layer was resolved, when pollution spread everywhere) must be able to
/// shed most of its nodes in one pass.
pub(crate) const ACCEPTED_COARSENING: f64 = 8.0;
/// Largest factor by which one pass may split an interval; the estimate is
/// not asymptotic on very coarse meshes.
const MAX_REFINEMENT: f64 = 16.0;

/// Number of intervals the equidistributed mesh needs, Σ m_k.
pub(crate) fn required_intervals(
    local: &[f64],
    order: usize,
    target: f64,
    max_coarsening: f64,
) -> f64 {
    local
        .iter()
        .map(|eta| subdivision(*eta, order, target, max_coarsening))
        .sum()
}

fn subdivision(eta: f64, order: usize, target: f64, max_coarsening: f64) -> f64 {
    (eta / target)
        .powf(1.0 / order as f64)
        .clamp(1.0 / max_coarsening, MAX_REFINEMENT)
}

/// A new mesh of `intervals` intervals equidistributing the local error of
/// `mesh`.
pub(crate) fn equidistribute(
    mesh: &[f64],
    local: &[f64],
    order: usize,
    target: f64,
    max_coarsening: f64,
    intervals: usize,
) -> Vec<f64> {
    let density: Vec<f64> = local
        .iter()
        .map(|eta| subdivision(*eta, order, target, max_coarsening))
        .collect();
    let total: f64 = density.iter().sum();
    let mut out = Vec::with_capacity(intervals + 1);
    out.push(mesh[0]);
    let mut k = 0;
    let mut acc = 0.0;
    for i in 1..intervals {
        let goal = total * i as f64 / intervals as f64;
        while k + 1 < density.len() && acc + density[k] < goal {
            acc += density[k];
            k += 1;
        }
        let frac = ((goal - acc) / density[k]).clamp(0.0, 1.0);
        let s = mesh[k] + frac * (mesh[k + 1] - mesh[k]);
        if s > *out.last().unwrap_or(&mesh[0]) {
            out.push(s);
        }
    }
    out.push(mesh[mesh.len() - 1]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_error_keeps_uniform_mesh() {
        let mesh: Vec<f64> = (0..=10).map(|i| i as f64 / 10.0).collect();
        let local = vec![1.0; 10];
        let new = equidistribute(&mesh, &local, 4, 1.0, REFINE_COARSENING, 10);
        for (a, b) in mesh.iter().zip(&new) {
            assert!((a - b).abs() < 1e-14);
        }
    }

    /// With the error concentrated in one interval, the new nodes gather
    /// there in proportion to m_k.
    #[test]
    fn concentrated_error_attracts_nodes() {
        let mesh: Vec<f64> = (0..=4).map(|i| i as f64 / 4.0).collect();
        // m = [1, 1, 2, 1]: η = 2⁴ gives m = 2 at order 4.
        let local = vec![1.0, 1.0, 16.0, 1.0];
        let need = required_intervals(&local, 4, 1.0, REFINE_COARSENING);
        assert!((need - 5.0).abs() < 1e-12);
        let new = equidistribute(&mesh, &local, 4, 1.0, REFINE_COARSENING, 5);
        let expected = [0.0, 0.25, 0.5, 0.625, 0.75, 1.0];
        assert_eq!(new.len(), expected.len());
        for (a, b) in new.iter().zip(expected) {
            assert!((a - b).abs() < 1e-14, "{new:?}");
        }
    }
}
