//! The inner product (C.3) on points (y, p, λ) of the solution manifold and
//! the tangents (v, v_p, τ) to it.
//!
//! The unknown constants p count as constant functions over [a, b], so
//! ⟨(y, p, λ), (ỹ, p̃, λ̃)⟩ = ∫ₐᵇ y·ỹ ds + (b − a) p·p̃ + λλ̃. With n_p = 0
//! this is exactly (C.3), and the steplengths σ mean what they mean in the
//! paper: the vector ordering and scaling are the user's.
//!
//! Points and tangents live on meshes of their own. Inner products of
//! linear combinations of them ([`combination_dot`]) integrate the
//! piecewise polynomials exactly, by Gauss–Legendre quadrature on every
//! interval of the union of all meshes involved, and take the differences
//! pointwise, so that the distance between two nearby points does not lose
//! its digits to cancellation.

use bvp_core::{PiecewisePolynomial, SolveError};

use bvp_core::quadrature::{GAUSS4_NODES, GAUSS4_WEIGHTS, GAUSS6_NODES, GAUSS6_WEIGHTS};

/// A point (y, p, λ) or a tangent (v, v_p, τ) as a view into a solution-like
/// function: its first `n` components and first `n_params` parameters,
/// and the λ component given separately (the augmented problems carry λ
/// as their last parameter and an extra component w, which a view leaves
/// out).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PointView<'a> {
    function: &'a PiecewisePolynomial,
    n: usize,
    n_params: usize,
    lambda: f64,
}

impl<'a> PointView<'a> {
    /// The user-sized function `f` with λ component `lambda`.
    pub fn new(f: &'a PiecewisePolynomial, lambda: f64) -> Self {
        Self {
            function: f,
            n: f.dims.n,
            n_params: f.dims.n_params,
            lambda,
        }
    }

    /// The user part of an augmented function ([y, w], [p, λ]).
    pub fn augmented(aug: &'a PiecewisePolynomial) -> Self {
        let n_params = aug.dims.n_params.saturating_sub(1);
        Self {
            function: aug,
            n: aug.dims.n.saturating_sub(1),
            n_params,
            lambda: aug.params.get(n_params).copied().unwrap_or(f64::NAN),
        }
    }
}

/// Union intervals whose quadrature points [`gram`] samples at once: enough
/// to amortize a function's search for its first interval, few enough that
/// the value buffers, allocated and zeroed at every call, stay small.
const QUADRATURE_BLOCK: usize = 16;

/// The Gram matrix G_ij = ⟨c_i, c_j⟩ of (C.3) with parameters of the
/// combinations c_i = Σ_k a_ik u_k, exact for the interpolants: one pass of
/// Gauss–Legendre quadrature over the union of all meshes involved, every
/// distinct function evaluated once per node and every combination formed
/// there, so that the norm of a difference of nearby points keeps its
/// digits. All views must have the same sizes and interval.
pub(crate) fn gram<const K: usize>(
    combinations: [&[(f64, PointView<'_>)]; K],
) -> Result<[[f64; K]; K], SolveError> {
    let mut g = [[0.0; K]; K];
    let Some((_, first)) = combinations.iter().flat_map(|c| c.iter()).next() else {
        return Ok(g);
    };
    let (n, n_params) = (first.n, first.n_params);
    let (lo, hi) = first.function.interval();
    let scale = (hi - lo).abs().max(1.0);
    // The distinct functions, and each term as (combination, coefficient,
    // function index).
    let mut functions: Vec<&PiecewisePolynomial> = Vec::new();
    let mut terms: Vec<(usize, f64, usize)> = Vec::new();
    for (i, combination) in combinations.iter().enumerate() {
        for (c, v) in combination.iter() {
            if v.n != n || v.n_params != n_params {
                return Err(SolveError::DimensionMismatch {
                    what: "points in an inner product (n + n_p)",
                    expected: n + n_params,
                    got: v.n + v.n_params,
                });
            }
            let k = match functions.iter().position(|f| std::ptr::eq(*f, v.function)) {
                Some(k) => k,
                None => {
                    let (va, vb) = v.function.interval();
                    if (va - lo).abs() > 1e-12 * scale || (vb - hi).abs() > 1e-12 * scale {
                        return Err(SolveError::InvalidInterval { a: va, b: vb });
                    }
                    if let Some(bad) = v.function.mesh.iter().find(|s| !s.is_finite()) {
                        return Err(SolveError::InvalidMesh(format!(
                            "mesh node {bad} in an inner product"
                        )));
                    }
                    functions.push(v.function);
                    functions.len() - 1
                }
            };
            terms.push((i, *c, k));
        }
    }
    let mut nodes: Vec<f64> = functions
        .iter()
        .flat_map(|f| f.mesh.iter().copied())
        .collect();
    nodes.sort_by(f64::total_cmp);
    nodes.dedup();
    // Products of cubic interpolants (no y'') have degree 6, which four
    // Gauss points integrate exactly; of quintic ones, degree 10: six.
    let (quadrature_nodes, quadrature_weights): (&[f64], &[f64]) =
        if functions.iter().all(|f| f.ypp.is_empty()) {
            (&GAUSS4_NODES, &GAUSS4_WEIGHTS)
        } else {
            (&GAUSS6_NODES, &GAUSS6_WEIGHTS)
        };
    // The quadrature points in increasing order, a block of union
    // intervals at a time, so that each function is sampled by walking its
    // mesh into a buffer of bounded size.
    let block_intervals = QUADRATURE_BLOCK.min(nodes.len().saturating_sub(1));
    let mut points = Vec::with_capacity(quadrature_nodes.len() * block_intervals);
    let mut weights = Vec::with_capacity(points.capacity());
    let mut values: Vec<Vec<f64>> = functions
        .iter()
        .map(|f| vec![0.0; points.capacity() * f.dims.n])
        .collect();
    let mut combined = vec![0.0; K * n];
    for start in (0..nodes.len().saturating_sub(1)).step_by(QUADRATURE_BLOCK) {
        points.clear();
        weights.clear();
        let block = &nodes[start..(start + QUADRATURE_BLOCK + 1).min(nodes.len())];
        for pair in block.windows(2) {
            let h = pair[1] - pair[0];
            if h <= 0.0 {
                continue;
            }
            for (x, wq) in quadrature_nodes.iter().zip(quadrature_weights) {
                points.push(pair[0] + x * h);
                weights.push(wq * h);
            }
        }
        for (f, out) in functions.iter().zip(values.iter_mut()) {
            f.sample_into(&points, &mut out[..points.len() * f.dims.n]);
        }
        for (point, weight) in weights.iter().enumerate() {
            combined.fill(0.0);
            for &(i, c, k) in &terms {
                let width = functions[k].dims.n;
                let value = &values[k][point * width..point * width + n];
                for (o, x) in combined[i * n..(i + 1) * n].iter_mut().zip(value) {
                    *o += c * x;
                }
            }
            // The K(K + 1)/2 dot products side by side, component by
            // component, so that their sums are independent chains rather
            // than one after the other; each is summed in component order
            // from −0.0, as `Iterator::sum` does.
            let mut dots = [[-0.0f64; K]; K];
            for c in 0..n {
                for i in 0..K {
                    let u = combined[i * n + c];
                    for j in i..K {
                        dots[i][j] += u * combined[j * n + c];
                    }
                }
            }
            for i in 0..K {
                for j in i..K {
                    g[i][j] += weight * dots[i][j];
                }
            }
        }
    }
    // The parameters count as constants over [a, b], λ as itself.
    let mut constants = vec![0.0; K * (n_params + 1)];
    for (combination, row) in combinations
        .iter()
        .zip(constants.chunks_exact_mut(n_params + 1))
    {
        for (c, v) in combination.iter() {
            for (r, p) in row.iter_mut().zip(&v.function.params[..n_params]) {
                *r += c * p;
            }
            row[n_params] += c * v.lambda;
        }
    }
    for i in 0..K {
        for j in i..K {
            let (u, w) = (
                &constants[i * (n_params + 1)..(i + 1) * (n_params + 1)],
                &constants[j * (n_params + 1)..(j + 1) * (n_params + 1)],
            );
            let params: f64 = u[..n_params]
                .iter()
                .zip(&w[..n_params])
                .map(|(p, q)| p * q)
                .sum();
            g[i][j] += (hi - lo) * params + u[n_params] * w[n_params];
            g[j][i] = g[i][j];
        }
    }
    Ok(g)
}

/// ⟨Σ aᵢ uᵢ, Σ bⱼ vⱼ⟩ of (C.3) with parameters (see [`gram`]).
pub(crate) fn combination_dot(
    a: &[(f64, PointView<'_>)],
    b: &[(f64, PointView<'_>)],
) -> Result<f64, SolveError> {
    Ok(gram([a, b])?[0][1])
}

/// The norm (C.4) of Σ aᵢ uᵢ.
pub(crate) fn combination_norm(a: &[(f64, PointView<'_>)]) -> Result<f64, SolveError> {
    Ok(gram([a])?[0][0].max(0.0).sqrt())
}

/// ⟨(y, λ), (z, μ)⟩ of (C.3) with parameters.
pub fn point_dot(
    y: &PiecewisePolynomial,
    lambda: f64,
    z: &PiecewisePolynomial,
    mu: f64,
) -> Result<f64, SolveError> {
    combination_dot(
        &[(1.0, PointView::new(y, lambda))],
        &[(1.0, PointView::new(z, mu))],
    )
}

/// The norm (C.4) of (y, λ).
pub fn point_norm(y: &PiecewisePolynomial, lambda: f64) -> Result<f64, SolveError> {
    combination_norm(&[(1.0, PointView::new(y, lambda))])
}

#[cfg(test)]
mod tests {
    use super::*;
    use bvp_core::Dims;

    /// y = slope·s + offset on `mesh` (one component, one parameter).
    fn line(mesh: Vec<f64>, slope: f64, offset: f64, p: f64) -> PiecewisePolynomial {
        PiecewisePolynomial {
            dims: Dims { n: 1, n_params: 1 },
            y: mesh.iter().map(|s| slope * s + offset).collect(),
            yp: vec![slope; mesh.len()],
            mesh,
            ypp: vec![],
            params: vec![p],
        }
    }

    #[test]
    fn dot_is_exact_across_meshes() {
        let u = line(vec![0.0, 0.3, 1.0, 2.0], 1.0, 0.0, 2.0);
        let v = line(vec![0.0, 0.5, 0.7, 1.5, 2.0], 3.0, 0.0, 0.5);
        // ∫₀² 3 s² ds + 2 · (2 · 0.5) + λλ̃ = 8 + 2 + 0.7 · 2.
        let d = point_dot(&u, 0.7, &v, 2.0).unwrap_or(f64::NAN);
        assert!((d - 11.4).abs() < 1e-13, "{d}");
    }

    /// y = s^k on `mesh`, with y'' (quintic interpolant) or without
    /// (cubic): either reproduces s^k exactly up to its degree.
    fn power(mesh: Vec<f64>, k: i32, second: bool) -> PiecewisePolynomial {
        let kf = f64::from(k);
        PiecewisePolynomial {
            dims: Dims { n: 1, n_params: 1 },
            y: mesh.iter().map(|s| s.powi(k)).collect(),
            yp: mesh.iter().map(|s| kf * s.powi(k - 1)).collect(),
            ypp: if second {
                mesh.iter()
                    .map(|s| kf * (kf - 1.0) * s.powi(k - 2))
                    .collect()
            } else {
                vec![]
            },
            mesh,
            params: vec![0.0],
        }
    }

    /// Products of cubic interpolants (degree 6) and of quintic ones
    /// (degree 10) on different meshes, integrated exactly: the quadrature
    /// follows the interpolants' degree.
    #[test]
    fn dot_is_exact_for_cubic_and_quintic_interpolants() {
        let a = vec![0.0, 0.3, 1.1, 2.0];
        let b = vec![0.0, 0.5, 0.7, 1.6, 2.0];
        // (k, quintic) on each mesh, and ∫₀² s^(k_a + k_b) ds.
        for (ua, ub, want) in [
            ((3, false), (3, false), 128.0 / 7.0),
            ((5, true), (5, true), 2048.0 / 11.0),
            ((5, true), (3, false), 512.0 / 9.0),
        ] {
            let u = power(a.clone(), ua.0, ua.1);
            let v = power(b.clone(), ub.0, ub.1);
            let dot = point_dot(&u, 0.0, &v, 0.0).unwrap_or(f64::NAN);
            assert!(
                (dot - want).abs() < 1e-13 * want,
                "s^{} · s^{}: {dot} against {want}",
                ua.0,
                ub.0
            );
        }
    }

    /// The distance between two points 1e-9 apart keeps its digits, which
    /// ⟨u, u⟩ − 2⟨u, v⟩ + ⟨v, v⟩ would lose.
    #[test]
    fn distance_has_no_cancellation() {
        let u = line(vec![0.0, 0.4, 1.0], 0.0, 1e4, 0.0);
        let v = line(vec![0.0, 0.5, 1.0], 0.0, 1e4 + 1e-9, 0.0);
        let d = combination_norm(&[
            (1.0, PointView::new(&u, 0.0)),
            (-1.0, PointView::new(&v, 0.0)),
        ])
        .unwrap_or(f64::NAN);
        // The difference of the stored values, to the rounding of the
        // interpolants at |y| = 1e4 (about 1e-12); the expanded form would
        // leave an error of √(1e8 ε) ≈ 1e-4.
        let exact = (1e4 + 1e-9) - 1e4;
        assert!((d - exact).abs() < 1e-11, "{d} vs {exact}");
    }

    #[test]
    fn non_finite_mesh_is_an_error() {
        let mut u = line(vec![0.0, 0.5, 1.0], 1.0, 0.0, 0.0);
        u.mesh[1] = f64::NAN;
        assert!(point_norm(&u, 0.0).is_err());
    }
}
