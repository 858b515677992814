//! Initial guesses: an earlier solution on any mesh, a function of s, or a
//! table of nodal values.

use crate::collocation::Iterate;
use crate::error::SolveError;
use crate::problem::Dims;
use crate::scheme::Scheme;
use crate::solution::Solution;

/// Where Newton's method starts and on which mesh.
pub enum InitialGuess<'a> {
    /// An earlier solution: its mesh, its interpolant at the stage points,
    /// its parameters (a warm start, as continuation uses).
    Solution(&'a Solution),
    /// y(s) given as a function, sampled on `mesh`.
    Function {
        /// Initial mesh from a to b, strictly increasing.
        mesh: Vec<f64>,
        /// Writes the guess y(s) into the buffer (length n).
        y: &'a dyn Fn(f64, &mut [f64]),
        /// Guess of the parameters p.
        params: Vec<f64>,
    },
    /// Nodal values, node-major (len(mesh)·n); interior stages are linearly
    /// interpolated.
    Table {
        /// Initial mesh from a to b, strictly increasing.
        mesh: Vec<f64>,
        /// y at the mesh nodes, node-major.
        y: Vec<f64>,
        /// Guess of the parameters p.
        params: Vec<f64>,
    },
}

impl InitialGuess<'_> {
    /// Number of intervals of the guess's mesh.
    pub(crate) fn intervals(&self) -> usize {
        self.mesh().len().saturating_sub(1)
    }

    fn mesh(&self) -> &[f64] {
        match self {
            InitialGuess::Solution(s) => &s.function.mesh,
            InitialGuess::Function { mesh, .. } | InitialGuess::Table { mesh, .. } => mesh,
        }
    }

    fn params(&self) -> &[f64] {
        match self {
            InitialGuess::Solution(s) => &s.function.params,
            InitialGuess::Function { params, .. } | InitialGuess::Table { params, .. } => params,
        }
    }
}

/// The same guess on its mesh with every interval halved: a function is
/// sampled there, a solution or a table gives its values at the new nodes
/// (interpolant, linear interpolation).
pub(crate) fn halved<'a>(guess: &InitialGuess<'a>) -> InitialGuess<'a> {
    let mesh = guess.mesh();
    let mut fine = Vec::with_capacity(2 * mesh.len() - 1);
    for w in mesh.windows(2) {
        fine.push(w[0]);
        fine.push(0.5 * (w[0] + w[1]));
    }
    fine.push(mesh[mesh.len() - 1]);
    let params = guess.params().to_vec();
    match guess {
        InitialGuess::Function { y, .. } => InitialGuess::Function {
            mesh: fine,
            y: *y,
            params,
        },
        InitialGuess::Solution(sol) => {
            let n = sol.function.dims.n;
            let mut y = vec![0.0; fine.len() * n];
            for (s, out) in fine.iter().zip(y.chunks_exact_mut(n)) {
                sol.eval_into(*s, out);
            }
            InitialGuess::Table {
                mesh: fine,
                y,
                params,
            }
        }
        InitialGuess::Table { y: table, .. } => {
            let n = if mesh.is_empty() {
                0
            } else {
                table.len() / mesh.len()
            };
            let mut y = Vec::with_capacity(fine.len() * n);
            for (k, node) in table.chunks_exact(n.max(1)).enumerate() {
                y.extend_from_slice(node);
                if let Some(next) = table.get((k + 1) * n..(k + 2) * n) {
                    y.extend(node.iter().zip(next).map(|(a, b)| 0.5 * (a + b)));
                }
            }
            InitialGuess::Table {
                mesh: fine,
                y,
                params,
            }
        }
    }
}

/// A mesh of `intervals` equal intervals on [a, b].
pub fn uniform_mesh(a: f64, b: f64, intervals: usize) -> Vec<f64> {
    let n = intervals.max(1);
    (0..=n)
        .map(|i| {
            if i == n {
                b
            } else {
                a + (b - a) * i as f64 / n as f64
            }
        })
        .collect()
}

pub(crate) fn validate_mesh(mesh: &[f64], a: f64, b: f64) -> Result<(), SolveError> {
    if mesh.len() < 2 {
        return Err(SolveError::InvalidMesh(format!(
            "{} nodes; at least 2 are needed",
            mesh.len()
        )));
    }
    let scale = (b - a).abs().max(a.abs()).max(b.abs());
    let (first, last) = (mesh[0], mesh[mesh.len() - 1]);
    if (first - a).abs() > 1e-12 * scale || (last - b).abs() > 1e-12 * scale {
        return Err(SolveError::InvalidMesh(format!(
            "mesh spans [{first}, {last}], the problem [{a}, {b}]"
        )));
    }
    if let Some(k) = mesh.windows(2).position(|w| {
        w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater) || !w[0].is_finite()
    }) {
        return Err(SolveError::InvalidMesh(format!(
            "not strictly increasing at node {k}: {} then {}",
            mesh[k],
            mesh[k + 1]
        )));
    }
    Ok(())
}

/// Samples the guess at the nodes and interior stages of its mesh.
pub(crate) fn build_iterate(
    guess: &InitialGuess<'_>,
    dims: Dims,
    scheme: Scheme,
    a: f64,
    b: f64,
) -> Result<(Vec<f64>, Iterate), SolveError> {
    let n = dims.n;
    if let InitialGuess::Solution(sol) = guess {
        sol.function.validate(dims)?;
    }
    let mesh = guess.mesh().to_vec();
    validate_mesh(&mesh, a, b)?;
    let mut mesh = mesh;
    mesh[0] = a;
    let last = mesh.len() - 1;
    mesh[last] = b;
    let params = guess.params().to_vec();
    if params.len() != dims.n_params {
        return Err(SolveError::DimensionMismatch {
            what: "guess parameters",
            expected: dims.n_params,
            got: params.len(),
        });
    }
    let tab = scheme.tableau();
    let interior: Vec<f64> = tab.c[1..tab.stages() - 1].to_vec();
    let big_n = mesh.len() - 1;
    let m = interior.len();
    let mut y = vec![0.0; (big_n + 1) * n];
    let mut stages = vec![0.0; big_n * m * n];
    let stage_point = |k: usize, c: f64| mesh[k] + c * (mesh[k + 1] - mesh[k]);
    match guess {
        InitialGuess::Solution(sol) => {
            y.copy_from_slice(&sol.function.y);
            for k in 0..big_n {
                for (j, c) in interior.iter().enumerate() {
                    let o = (k * m + j) * n;
                    sol.eval_into(stage_point(k, *c), &mut stages[o..o + n]);
                }
            }
        }
        InitialGuess::Function { y: f, .. } => {
            for (k, s) in mesh.iter().enumerate() {
                f(*s, &mut y[k * n..(k + 1) * n]);
            }
            for k in 0..big_n {
                for (j, c) in interior.iter().enumerate() {
                    let o = (k * m + j) * n;
                    f(stage_point(k, *c), &mut stages[o..o + n]);
                }
            }
        }
        InitialGuess::Table { y: table, .. } => {
            if table.len() != y.len() {
                return Err(SolveError::DimensionMismatch {
                    what: "guess table values ((N+1)·n)",
                    expected: y.len(),
                    got: table.len(),
                });
            }
            y.copy_from_slice(table);
            for k in 0..big_n {
                for (j, c) in interior.iter().enumerate() {
                    let o = (k * m + j) * n;
                    for i in 0..n {
                        stages[o + i] = (1.0 - c) * table[k * n + i] + c * table[(k + 1) * n + i];
                    }
                }
            }
        }
    }
    Ok((mesh, Iterate { y, stages, params }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Halving keeps the nodes and puts the function's value, or the
    /// table's linear interpolant, at the midpoints.
    #[test]
    fn halved_guesses_keep_nodes_and_fill_midpoints() {
        let f = |s: f64, y: &mut [f64]| {
            y[0] = s * s;
            y[1] = -s;
        };
        let function = InitialGuess::Function {
            mesh: vec![0.0, 0.5, 2.0],
            y: &f,
            params: vec![3.0],
        };
        let fine = halved(&function);
        assert_eq!(fine.mesh(), &[0.0, 0.25, 0.5, 1.25, 2.0]);
        assert_eq!(fine.params(), &[3.0]);
        let table = InitialGuess::Table {
            mesh: vec![0.0, 1.0, 3.0],
            y: vec![0.0, 1.0, 2.0, 3.0, 6.0, 5.0],
            params: vec![],
        };
        match halved(&table) {
            InitialGuess::Table { mesh, y, .. } => {
                assert_eq!(mesh, vec![0.0, 0.5, 1.0, 2.0, 3.0]);
                assert_eq!(y, vec![0.0, 1.0, 1.0, 2.0, 2.0, 3.0, 4.0, 4.0, 6.0, 5.0]);
            }
            _ => panic!("a table stays a table"),
        }
    }
}
