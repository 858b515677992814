//! Lobatto IIIA collocation schemes.
//!
//! An s-stage Lobatto IIIA method collocates at s points of each mesh
//! interval, both ends included, so the nodal values are shared between
//! neighbouring intervals and only s − 2 stages per interval are interior.
//! Its nodal order is 2s − 2.

use serde::{Deserialize, Serialize};

use crate::quadrature::{GAUSS6_NODES, GAUSS6_WEIGHTS, LOBATTO5_NODES, LOBATTO5_WEIGHTS};

/// The collocation scheme, named by its order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum Scheme {
    /// Order 4: three-point Lobatto IIIA (Hermite–Simpson), the scheme of
    /// bvp4c and scipy's solve_bvp. Interpolant: the cubic collocation
    /// polynomial (C¹, order 4 uniformly).
    #[serde(alias = "Lobatto3")]
    Order4,
    /// Order 6: four-point Lobatto IIIA. Interpolant: the quintic Hermite
    /// polynomial through y, y', y'' at the nodes (C², order 6 uniformly),
    /// with y'' = F_s + F_y F.
    #[default]
    #[serde(alias = "Lobatto4")]
    Order6,
}

/// Butcher tableau of a Lobatto IIIA scheme; `a` is row-major s×s.
#[derive(Clone, Debug)]
pub(crate) struct Tableau {
    pub c: Vec<f64>,
    pub a: Vec<f64>,
}

impl Tableau {
    pub fn stages(&self) -> usize {
        self.c.len()
    }

    pub fn a(&self, j: usize, l: usize) -> f64 {
        self.a[j * self.c.len() + l]
    }
}

impl Scheme {
    /// Order of convergence at the mesh nodes (and of the interpolant).
    pub fn order(self) -> usize {
        match self {
            Scheme::Order4 => 4,
            Scheme::Order6 => 6,
        }
    }

    /// Number of collocation points per interval.
    pub fn stages(self) -> usize {
        match self {
            Scheme::Order4 => 3,
            Scheme::Order6 => 4,
        }
    }

    /// Number of interior stages per interval, s − 2.
    pub fn interior_stages(self) -> usize {
        self.stages() - 2
    }

    /// Whether the interpolant needs y'' at the nodes.
    pub fn uses_second_derivative(self) -> bool {
        matches!(self, Scheme::Order6)
    }

    /// The rule on [0, 1] by which the defect indicators integrate
    /// |S' − F(s, S)|² over an interval. Order 4: five-point Gauss–Lobatto,
    /// exact to degree 7; the leading defect is a cubic vanishing at the
    /// three collocation points, its square of degree 6. Order 6: six-point
    /// Gauss, exact to degree 11; the leading defect of the quintic
    /// interpolant has degree 5, its square 10.
    pub(crate) fn defect_quadrature(self) -> (&'static [f64], &'static [f64]) {
        match self {
            Scheme::Order4 => (&LOBATTO5_NODES, &LOBATTO5_WEIGHTS),
            Scheme::Order6 => (&GAUSS6_NODES, &GAUSS6_WEIGHTS),
        }
    }

    /// The points of [`Self::defect_quadrature`] where a collocation
    /// solution's defect has to be evaluated, with their weights: all but
    /// the nodes, where the interpolant takes the nodal value and the slope
    /// F there, so that the defect vanishes.
    pub(crate) fn solution_defect_quadrature(self) -> (&'static [f64], &'static [f64]) {
        let (nodes, weights) = self.defect_quadrature();
        let first = usize::from(nodes.first() == Some(&0.0));
        let last = nodes.len() - usize::from(nodes.last() == Some(&1.0));
        (&nodes[first..last], &weights[first..last])
    }

    pub(crate) fn tableau(self) -> Tableau {
        match self {
            Scheme::Order4 => Tableau {
                c: vec![0.0, 0.5, 1.0],
                a: vec![
                    0.0,
                    0.0,
                    0.0,
                    5.0 / 24.0,
                    1.0 / 3.0,
                    -1.0 / 24.0,
                    1.0 / 6.0,
                    2.0 / 3.0,
                    1.0 / 6.0,
                ],
            },
            Scheme::Order6 => {
                let r5 = 5f64.sqrt();
                Tableau {
                    c: vec![0.0, (5.0 - r5) / 10.0, (5.0 + r5) / 10.0, 1.0],
                    a: vec![
                        0.0,
                        0.0,
                        0.0,
                        0.0,
                        (11.0 + r5) / 120.0,
                        (25.0 - r5) / 120.0,
                        (25.0 - 13.0 * r5) / 120.0,
                        (-1.0 + r5) / 120.0,
                        (11.0 - r5) / 120.0,
                        (25.0 + 13.0 * r5) / 120.0,
                        (25.0 + r5) / 120.0,
                        (-1.0 - r5) / 120.0,
                        1.0 / 12.0,
                        5.0 / 12.0,
                        5.0 / 12.0,
                        1.0 / 12.0,
                    ],
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A collocation solution's defect is evaluated at the rule's interior
    /// points only: Lobatto's ends are the nodes, Gauss has none.
    #[test]
    fn solution_defects_leave_out_only_the_nodes() {
        let (nodes, weights) = Scheme::Order4.solution_defect_quadrature();
        assert_eq!(nodes, &LOBATTO5_NODES[1..4]);
        assert_eq!(weights, &LOBATTO5_WEIGHTS[1..4]);
        let (nodes, weights) = Scheme::Order6.solution_defect_quadrature();
        assert_eq!((nodes, weights), (&GAUSS6_NODES[..], &GAUSS6_WEIGHTS[..]));
    }

    /// The stage order condition C(s): Σ_l a_jl c_l^(k−1) = c_j^k / k for
    /// k = 1..s. It pins every coefficient of a collocation tableau.
    #[test]
    fn tableaus_satisfy_simplifying_condition_c() {
        for scheme in [Scheme::Order4, Scheme::Order6] {
            let t = scheme.tableau();
            let s = t.stages();
            for j in 0..s {
                for k in 1..=s {
                    let lhs: f64 = (0..s).map(|l| t.a(j, l) * t.c[l].powi(k as i32 - 1)).sum();
                    let rhs = t.c[j].powi(k as i32) / k as f64;
                    assert!(
                        (lhs - rhs).abs() < 1e-14,
                        "{scheme:?} row {j} k {k}: {lhs} vs {rhs}"
                    );
                }
            }
        }
    }

    /// Lobatto quadrature with s points integrates polynomials of degree
    /// 2s − 3 exactly; the last tableau row is that quadrature.
    #[test]
    fn last_row_is_lobatto_quadrature() {
        for scheme in [Scheme::Order4, Scheme::Order6] {
            let t = scheme.tableau();
            let s = t.stages();
            for k in 0..=(2 * s - 3) {
                let q: f64 = (0..s).map(|l| t.a(s - 1, l) * t.c[l].powi(k as i32)).sum();
                assert!(
                    (q - 1.0 / (k as f64 + 1.0)).abs() < 1e-14,
                    "{scheme:?} degree {k}"
                );
            }
        }
    }
}
