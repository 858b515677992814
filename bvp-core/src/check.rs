//! Comparison of supplied Jacobians with central finite differences.

use crate::error::{Evaluation, SolveError};
use crate::finite_diff::FiniteDiff;
use crate::problem::{BcJacobian, Block, BvpProblem, Dims, OdeJacobian};

/// A point at which to compare Jacobians: (s, y, p, λ) for F and
/// (y(a), y(b), p, λ) for G.
#[derive(Clone, Debug)]
pub struct CheckPoint {
    /// s for F.
    pub s: f64,
    /// y for F (length n).
    pub y: Vec<f64>,
    /// y(a) for G (length n).
    pub ya: Vec<f64>,
    /// y(b) for G (length n).
    pub yb: Vec<f64>,
    /// Parameters p.
    pub params: Vec<f64>,
    /// Continuation parameter λ.
    pub lambda: f64,
}

/// One compared Jacobian entry.
#[derive(Clone, Debug)]
pub struct JacobianEntry {
    /// "F_y", "F_p", "F_λ", "F_s", "G_ya", "G_yb", "G_p" or "G_λ".
    pub block: &'static str,
    /// Row (output component).
    pub row: usize,
    /// Column (input variable).
    pub col: usize,
    /// Index of the [`CheckPoint`].
    pub point: usize,
    /// The problem's value.
    pub supplied: f64,
    /// The central difference.
    pub finite_difference: f64,
    /// |supplied − fd| / max(1, |fd|).
    pub error: f64,
}

/// Result of [`check_jacobians`]: the worst entries first.
#[derive(Clone, Debug)]
pub struct JacobianReport {
    /// Up to ten worst entries, in decreasing error.
    pub worst: Vec<JacobianEntry>,
    /// Largest error over all entries and points.
    pub max_error: f64,
    /// Number of entries compared.
    pub checked: usize,
}

impl std::fmt::Display for JacobianReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "{} Jacobian entries checked, max error {:.3e}",
            self.checked, self.max_error
        )?;
        for e in &self.worst {
            writeln!(
                f,
                "  {}[{}, {}] at point {}: supplied {:.12e}, finite difference {:.12e}, error {:.3e}",
                e.block, e.row, e.col, e.point, e.supplied, e.finite_difference, e.error
            )?;
        }
        Ok(())
    }
}

struct Blocks {
    rows: usize,
    data: Vec<Vec<f64>>,
}

impl Blocks {
    fn new(rows: usize, cols: &[usize]) -> Self {
        Self {
            rows,
            data: cols.iter().map(|c| vec![0.0; rows * c]).collect(),
        }
    }
}

/// The problem's error at a check point as a solver error.
fn failed(evaluation: Evaluation, s: f64) -> impl FnOnce(crate::ProblemError) -> SolveError {
    move |source| SolveError::Problem {
        evaluation,
        s,
        source,
    }
}

fn ode_blocks(problem: &dyn BvpProblem, dims: Dims, pt: &CheckPoint) -> Result<Blocks, SolveError> {
    let Dims { n, n_params: np } = dims;
    let mut b = Blocks::new(n, &[n, np, 1, 1]);
    let (dy, rest) = b.data.split_at_mut(1);
    let (dp, rest) = rest.split_at_mut(1);
    let (dl, ds) = rest.split_at_mut(1);
    problem
        .ode_jacobian(
            pt.s,
            &pt.y,
            &pt.params,
            pt.lambda,
            OdeJacobian {
                dy: Block::new(&mut dy[0], n, n),
                dp: Block::new(&mut dp[0], n, np),
                dlambda: &mut dl[0],
            },
        )
        .map_err(failed(Evaluation::OdeJacobian, pt.s))?;
    let mut scratch = vec![0.0; n];
    problem
        .ode_ds(pt.s, &pt.y, &pt.params, pt.lambda, &mut ds[0], &mut scratch)
        .map_err(failed(Evaluation::OdeDs, pt.s))?;
    Ok(b)
}

fn bc_blocks(problem: &dyn BvpProblem, dims: Dims, pt: &CheckPoint) -> Result<Blocks, SolveError> {
    let Dims { n, n_params: np } = dims;
    let rows = n + np;
    let mut b = Blocks::new(rows, &[n, n, np, 1]);
    let (ga, rest) = b.data.split_at_mut(1);
    let (gb, rest) = rest.split_at_mut(1);
    let (gp, gl) = rest.split_at_mut(1);
    problem
        .bc_jacobian(
            &pt.ya,
            &pt.yb,
            &pt.params,
            pt.lambda,
            BcJacobian {
                dya: Block::new(&mut ga[0], rows, n),
                dyb: Block::new(&mut gb[0], rows, n),
                dp: Block::new(&mut gp[0], rows, np),
                dlambda: &mut gl[0],
            },
        )
        .map_err(failed(Evaluation::BcJacobian, f64::NAN))?;
    Ok(b)
}

/// Compares the problem's Jacobians F_y, F_p, F_λ, F_s, G_ya, G_yb, G_p,
/// G_λ with central differences at every point and reports the worst
/// entries by name. A correct Jacobian of a well-scaled smooth problem
/// gives errors around 1e-9 or below; a wrong entry stands out at O(1).
pub fn check_jacobians(
    problem: &dyn BvpProblem,
    points: &[CheckPoint],
) -> Result<JacobianReport, SolveError> {
    let dims = problem.dims();
    let Dims { n, n_params: np } = dims;
    let reference = FiniteDiff::new(problem);
    let mut all = Vec::new();
    for (index, pt) in points.iter().enumerate() {
        for (what, len, expected) in [
            ("check point y", pt.y.len(), n),
            ("check point ya", pt.ya.len(), n),
            ("check point yb", pt.yb.len(), n),
            ("check point params", pt.params.len(), np),
        ] {
            if len != expected {
                return Err(SolveError::DimensionMismatch {
                    what,
                    expected,
                    got: len,
                });
            }
        }
        let compare =
            |names: &[&'static str], got: &Blocks, fd: &Blocks, all: &mut Vec<JacobianEntry>| {
                for ((name, g), f) in names.iter().zip(&got.data).zip(&fd.data) {
                    for (k, (gv, fv)) in g.iter().zip(f).enumerate() {
                        all.push(JacobianEntry {
                            block: name,
                            row: k % got.rows,
                            col: k / got.rows,
                            point: index,
                            supplied: *gv,
                            finite_difference: *fv,
                            error: (gv - fv).abs() / fv.abs().max(1.0),
                        });
                    }
                }
            };
        compare(
            &["F_y", "F_p", "F_λ", "F_s"],
            &ode_blocks(problem, dims, pt)?,
            &ode_blocks(&reference, dims, pt)?,
            &mut all,
        );
        compare(
            &["G_ya", "G_yb", "G_p", "G_λ"],
            &bc_blocks(problem, dims, pt)?,
            &bc_blocks(&reference, dims, pt)?,
            &mut all,
        );
    }
    let checked = all.len();
    all.sort_by(|a, b| b.error.total_cmp(&a.error));
    let max_error = all.first().map_or(0.0, |e| e.error);
    all.truncate(10);
    Ok(JacobianReport {
        worst: all,
        max_error,
        checked,
    })
}
