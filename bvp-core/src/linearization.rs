//! The collocation equations linearized at a solution and condensed to one
//! block row per interval: what a caller needs to analyse the discrete
//! linearized problem itself, such as the monodromy matrix of a periodic
//! orbit, whose Floquet multipliers AUTO-07p computes from the same blocks.

use crate::collocation::Collocation;
use crate::error::SolveError;
use crate::options::SolverOptions;
use crate::problem::{BvpProblem, Dims};
use crate::solution::Solution;
use crate::solver::resample;
use crate::threading::Gates;

/// The condensed linearization of the collocation equations at a solution.
///
/// Interval k's stages eliminated, its linearized equations read
/// A_k δy_k + B_k δy_{k+1} + C_k δp = r_k, with A_k, B_k n × n and C_k
/// n × n_p: for δp = 0 and the homogeneous equations, the discrete
/// variational flow over the interval is δy_{k+1} = −B_k⁻¹ A_k δy_k.
#[derive(Clone, Debug)]
pub struct CondensedLinearization {
    dims: Dims,
    mesh: Vec<f64>,
    /// Per interval [A_k | B_k | C_k], n × (2n + n_p) column-major.
    blocks: Vec<f64>,
}

impl CondensedLinearization {
    /// Number of intervals N.
    pub fn intervals(&self) -> usize {
        self.mesh.len() - 1
    }

    /// The mesh the equations were linearized on (the solution's).
    pub fn mesh(&self) -> &[f64] {
        &self.mesh
    }

    /// Problem sizes.
    pub fn dims(&self) -> Dims {
        self.dims
    }

    /// A_k, B_k and C_k of interval k, each column-major with leading
    /// dimension n (`None` for k ≥ N).
    pub fn blocks(&self, k: usize) -> Option<(&[f64], &[f64], &[f64])> {
        let (n, np) = (self.dims.n, self.dims.n_params);
        let len = n * (2 * n + np);
        let block = self.blocks.get(k * len..(k + 1) * len)?;
        let (a, rest) = block.split_at(n * n);
        let (b, c) = rest.split_at(n * n);
        Some((a, b, c))
    }
}

/// Linearizes the collocation equations of `problem` at `solution` (its
/// mesh, scheme and λ) and condenses them interval by interval, exactly as
/// the solver's Newton iteration does; `options` gives the threading.
pub fn linearize(
    problem: &dyn BvpProblem,
    solution: &Solution,
    options: &SolverOptions,
) -> Result<CondensedLinearization, SolveError> {
    let dims = problem.dims();
    solution.validate(dims)?;
    let mesh = solution.mesh().to_vec();
    let iterate = resample(solution, &mesh, solution.scheme);
    let mut colloc = Collocation::new(
        dims,
        solution.scheme,
        mesh.clone(),
        Gates::new(options.threading),
    )?;
    colloc.condense_intervals(problem, &iterate, solution.lambda)?;
    Ok(CondensedLinearization {
        dims,
        mesh,
        blocks: colloc.system.interval_blocks().to_vec(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{
        solve, uniform_mesh, AdFunctions, AutoDiff, Evaluated, InitialGuess, Scalar, Scheme,
    };

    /// y1' = y2, y2' = −4 y1 with y(0) = (1, 0): the flow over [0, 1] is a
    /// rotation by 2 rad in (y1, y2/2).
    struct Rotation;

    impl AdFunctions for Rotation {
        fn dims(&self) -> Dims {
            Dims { n: 2, n_params: 0 }
        }
        fn interval(&self) -> (f64, f64) {
            (0.0, 1.0)
        }
        fn ode<D: Scalar>(&self, _s: D, y: &[D], _p: &[D], _l: D, f: &mut [D]) -> Evaluated {
            f[0] = y[1];
            f[1] = -y[0] * 4.0;
            Ok(())
        }
        fn bc<D: Scalar>(&self, ya: &[D], _yb: &[D], _p: &[D], _l: D, g: &mut [D]) -> Evaluated {
            g[0] = ya[0] - 1.0;
            g[1] = ya[1];
            Ok(())
        }
    }

    /// For y' = M y the discrete transfer −B_k⁻¹A_k of every interval is
    /// the scheme's rational approximation of exp(hM): its product over
    /// [0, 1] matches exp(M) to the scheme's order.
    #[test]
    fn transfer_matrices_of_a_linear_ode_approximate_its_flow() {
        // y1' = y2, y2' = −4 y1: the flow over [0, 1] is a rotation by 2 rad
        // in (y1, y2/2).
        let problem = AutoDiff::new(Rotation);
        for (scheme, order) in [(Scheme::Order4, 4), (Scheme::Order6, 6)] {
            let mut errors = Vec::new();
            for intervals in [10, 20] {
                let options = SolverOptions {
                    scheme,
                    ..SolverOptions::default()
                };
                let zero = |_s: f64, y: &mut [f64]| y.fill(0.0);
                let guess = InitialGuess::Function {
                    mesh: uniform_mesh(0.0, 1.0, intervals),
                    y: &zero,
                    params: vec![],
                };
                let fixed = SolverOptions {
                    adapt_mesh: false,
                    ..options.clone()
                };
                let sol = solve(&problem, 0.0, guess, &fixed).unwrap();
                let lin = linearize(&problem, &sol, &options).unwrap();
                assert_eq!(lin.intervals(), intervals);
                assert!(lin.blocks(intervals).is_none());
                let mut m = [1.0, 0.0, 0.0, 1.0];
                for k in 0..lin.intervals() {
                    let (a, b, c) = lin.blocks(k).unwrap();
                    assert!(c.is_empty());
                    let t = transfer(a, b);
                    m = mul2(&t, &m);
                }
                let (c2, s2) = (2.0_f64.cos(), 2.0_f64.sin());
                let exact = [c2, -2.0 * s2, s2 / 2.0, c2];
                let err = m
                    .iter()
                    .zip(exact)
                    .fold(0.0f64, |e, (x, y)| e.max((x - y).abs()));
                errors.push(err);
            }
            let observed = (errors[0] / errors[1]).log2();
            assert!(
                (observed - order as f64).abs() < 0.3,
                "{scheme:?}: errors {errors:?}, observed order {observed}"
            );
        }
    }

    /// −B⁻¹A of 2 × 2 column-major blocks.
    fn transfer(a: &[f64], b: &[f64]) -> [f64; 4] {
        let det = b[0] * b[3] - b[2] * b[1];
        let binv = [b[3] / det, -b[1] / det, -b[2] / det, b[0] / det];
        let p = mul2(&binv, &[a[0], a[1], a[2], a[3]]);
        [-p[0], -p[1], -p[2], -p[3]]
    }

    fn mul2(x: &[f64; 4], y: &[f64; 4]) -> [f64; 4] {
        [
            x[0] * y[0] + x[2] * y[1],
            x[1] * y[0] + x[3] * y[1],
            x[0] * y[2] + x[2] * y[3],
            x[1] * y[2] + x[3] * y[3],
        ]
    }
}
