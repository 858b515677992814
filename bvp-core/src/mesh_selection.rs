//! Mesh selection by equidistribution of the local error.
//!
//! With a local indicator η_k ∝ h_k^p, interval k needs
//! m_k = (η_k / target)^{1/p} subintervals to bring its error to the
//! target. The new mesh places ⌈Σ m_k⌉ intervals so that each carries the
//! same share of the piecewise-constant density m_k / h_k: refinement where
//! the error is large, coarsening where it is small.
//!
//! On a mesh that does not resolve a stiff mode the indicators are not
//! asymptotic: Lobatto IIIA does not damp the mode (its stability function
//! has modulus 1 at infinity), which then pollutes every interval alike, and
//! the indicators ask for the largest split everywhere. They say how much
//! is missing but not where, so such a pass grows the mesh by a bounded
//! factor and places half of the new mesh by the solution's arc length,
//! which gathers nodes where it varies fast (the layer).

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

/// Largest growth of the mesh in a pass whose indicators are not
/// asymptotic ([`pre_asymptotic`]) or whose placement is a bound
/// ([`placement_is_bound`]): their count is no better than their
/// distribution, and a few passes on small meshes cost less than one on a
/// mesh refined everywhere.
pub(crate) const PRE_ASYMPTOTIC_GROWTH: usize = 4;

/// Ratio of an indicator to the target beyond which the interval's error
/// is far from asymptotic for either scheme (16⁴ would ask the order-4
/// scheme for the largest split).
const FAR_FROM_TARGET: f64 = 1e5;

/// Whether the indicators are not asymptotic: more than half of the
/// intervals are [`FAR_FROM_TARGET`].
pub(crate) fn pre_asymptotic(local: &[f64], target: f64) -> bool {
    let far = local
        .iter()
        .filter(|eta| **eta > FAR_FROM_TARGET * target)
        .count();
    2 * far > local.len()
}

/// Whether a mesh placed from these indicators holds a bound on the
/// intervals rather than what they need: some interval asks for at least
/// the largest split, or is [`FAR_FROM_TARGET`] (beyond which its split is
/// no estimate; for order 6 the cap lies further out).
pub(crate) fn placement_is_bound(local: &[f64], order: usize, target: f64) -> bool {
    local.iter().any(|eta| {
        *eta > FAR_FROM_TARGET * target
            || subdivision(*eta, order, target, REFINE_COARSENING) >= MAX_REFINEMENT
    })
}

/// Number of intervals the equidistributed mesh needs, Σ m_k.
pub(crate) fn required_intervals(
    local: &[f64],
    order: usize,
    target: f64,
    max_coarsening: f64,
) -> f64 {
    subdivisions(local, order, target, max_coarsening).sum()
}

/// m_k of every interval.
fn subdivisions(
    local: &[f64],
    order: usize,
    target: f64,
    max_coarsening: f64,
) -> impl Iterator<Item = f64> + '_ {
    local
        .iter()
        .map(move |eta| subdivision(*eta, order, target, max_coarsening))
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
    let density: Vec<f64> = subdivisions(local, order, target, max_coarsening).collect();
    place(mesh, &density, intervals)
}

/// A new mesh of `intervals` intervals for a pass whose indicators are not
/// asymptotic: half of it equidistributes the local error, half the arc
/// length of the solution `y` (at the nodes, n components, of which those
/// in `components` count) in coordinates scaled to the interval and to
/// each component's largest magnitude.
#[allow(clippy::too_many_arguments)]
pub(crate) fn equidistribute_with_arc_length(
    mesh: &[f64],
    local: &[f64],
    y: &[f64],
    n: usize,
    components: &[usize],
    order: usize,
    target: f64,
    intervals: usize,
) -> Vec<f64> {
    let length = mesh[mesh.len() - 1] - mesh[0];
    let scale: Vec<f64> = components
        .iter()
        .map(|&i| {
            y.chunks_exact(n)
                .fold(0.0f64, |m, node| m.max(node[i].abs()))
        })
        .collect();
    let arc: Vec<f64> = mesh
        .windows(2)
        .zip(y.chunks_exact(n).zip(y.chunks_exact(n).skip(1)))
        .map(|(s, (y0, y1))| {
            let ds = (s[1] - s[0]) / length;
            let dy2: f64 = components
                .iter()
                .zip(&scale)
                .filter(|(_, c)| **c > 0.0)
                .map(|(&i, c)| ((y1[i] - y0[i]) / c).powi(2))
                .sum();
            (ds * ds + dy2).sqrt()
        })
        .collect();
    let error: Vec<f64> = subdivisions(local, order, target, REFINE_COARSENING).collect();
    let (arc_total, error_total) = (arc.iter().sum::<f64>(), error.iter().sum::<f64>());
    let density: Vec<f64> = arc
        .iter()
        .zip(&error)
        .map(|(a, e)| a / arc_total + e / error_total)
        .collect();
    place(mesh, &density, intervals)
}

/// `intervals` intervals over `mesh`, each carrying the same share of the
/// piecewise-constant density whose integral over interval k is
/// `density[k]`.
fn place(mesh: &[f64], density: &[f64], intervals: usize) -> Vec<f64> {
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

    /// Flat indicators far above the target are not asymptotic; one large
    /// indicator among small ones is.
    #[test]
    fn flat_indicators_far_above_the_target_are_pre_asymptotic() {
        let big = 1e9;
        assert!(pre_asymptotic(&[big; 5], 1.0));
        assert!(pre_asymptotic(&[big; 5], 1e3));
        assert!(!pre_asymptotic(&[big; 5], 1e5));
        assert!(!pre_asymptotic(&[big, 1.0, 1.0, 1.0, 1.0], 1.0));
        // Half is not more than half.
        assert!(!pre_asymptotic(&[big, big, 1.0, 1.0], 1.0));
    }

    /// Flat indicators and a solution that jumps in one interval: half of
    /// the new mesh is spread evenly by the indicators, the other half by
    /// arc length, most of which lies in the jump.
    #[test]
    fn arc_length_gathers_nodes_where_the_solution_jumps() {
        let mesh: Vec<f64> = (0..=4).map(|i| i as f64 / 4.0).collect();
        // One component: 0 at the first two nodes, 1 after. Scaled arc
        // lengths: 1/4 in three intervals and √(1/16 + 1) = √17/4 in the
        // second.
        let y = [0.0, 0.0, 1.0, 1.0, 1.0];
        let local = [1e9; 4];
        let new = equidistribute_with_arc_length(&mesh, &local, &y, 1, &[0], 4, 1.0, 8);
        let r = 17f64.sqrt();
        let arc_total = 0.75 + r / 4.0;
        // Interval densities: 1/4 from the flat indicators, plus the
        // interval's share of the arc length.
        let density: Vec<f64> = [0.25, r / 4.0, 0.25, 0.25]
            .iter()
            .map(|a| 0.25 + a / arc_total)
            .collect();
        // Node i carries the share i/8 of the total density, 2.
        let cumulative = |s: f64| {
            let k = ((s * 4.0) as usize).min(3);
            density[..k].iter().sum::<f64>() + density[k] * (4.0 * s - k as f64)
        };
        assert_eq!(new.len(), 9);
        for (i, s) in new.iter().enumerate() {
            let share = 2.0 * i as f64 / 8.0;
            assert!((cumulative(*s) - share).abs() < 1e-14, "{new:?}");
        }
        // The jump's interval (0.25, 0.5) holds three of the seven new
        // interior nodes, each other interval one or two.
        for (k, count) in [1, 3, 2, 1].into_iter().enumerate() {
            let (a, b) = (0.25 * k as f64, 0.25 * (k + 1) as f64);
            let inside = new[1..8].iter().filter(|s| **s > a && **s < b).count();
            assert_eq!(inside, count, "{new:?}");
        }
    }

    /// About 16⁴ times the target asks the order-4 scheme for the largest
    /// split (16), below [`FAR_FROM_TARGET`]; for order 6 the cap lies
    /// beyond it, so there the distance to the target decides.
    #[test]
    fn a_placement_is_a_bound_when_a_split_is_capped_or_far_from_the_target() {
        let cap4 = 16f64.powi(4);
        assert!(placement_is_bound(&[1.0, 1.01 * cap4, 1.0], 4, 1.0));
        assert!(!placement_is_bound(&[1.0, 0.99 * cap4, 1.0], 4, 1.0));
        assert!(!placement_is_bound(&[1.0, 1.01 * cap4, 1.0], 6, 1.0));
        assert!(placement_is_bound(
            &[1.0, 1.01 * FAR_FROM_TARGET, 1.0],
            6,
            1.0
        ));
        assert!(!placement_is_bound(&[1.0, 0.99 * FAR_FROM_TARGET], 6, 1.0));
        assert!(!placement_is_bound(&[1.0; 3], 4, 1.0));
        // Relative to the target.
        assert!(!placement_is_bound(&[1.01 * FAR_FROM_TARGET], 6, 2.0));
    }
}
