//! Small dense solves with H_uu (m×m, m a handful of controls).

/// Solves A X = B in place (X overwrites B) by Gaussian elimination with
/// partial pivoting. `a` is m×m and `b` is m×r, both row-major; `a` is
/// destroyed. Returns the pivot column where A is singular to working
/// precision (pivot below m·ε·max|Aᵢⱼ|).
pub(crate) fn solve_in_place(
    m: usize,
    a: &mut [f64],
    r: usize,
    b: &mut [f64],
) -> Result<(), usize> {
    let scale = a[..m * m].iter().fold(0.0_f64, |s, v| s.max(v.abs()));
    let threshold = scale * f64::EPSILON * m as f64;
    for col in 0..m {
        let (pivot_row, pivot) =
            (col..m)
                .map(|row| (row, a[row * m + col].abs()))
                .fold(
                    (col, -1.0),
                    |best, cand| if cand.1 > best.1 { cand } else { best },
                );
        if pivot.is_nan() || pivot <= threshold {
            return Err(col);
        }
        if pivot_row != col {
            for j in 0..m {
                a.swap(col * m + j, pivot_row * m + j);
            }
            for j in 0..r {
                b.swap(col * r + j, pivot_row * r + j);
            }
        }
        let d = a[col * m + col];
        for row in col + 1..m {
            let factor = a[row * m + col] / d;
            if factor != 0.0 {
                for j in col..m {
                    a[row * m + j] -= factor * a[col * m + j];
                }
                for j in 0..r {
                    b[row * r + j] -= factor * b[col * r + j];
                }
            }
        }
    }
    for col in (0..m).rev() {
        let d = a[col * m + col];
        for j in 0..r {
            let mut v = b[col * r + j];
            for k in col + 1..m {
                v -= a[col * m + k] * b[k * r + j];
            }
            b[col * r + j] = v / d;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::solve_in_place;

    #[test]
    fn solves_a_pivoting_system() {
        // [[0, 2], [1, 1]] x = [4, 3] needs a row swap; x = [1, 2].
        let mut a = [0.0, 2.0, 1.0, 1.0];
        let mut b = [4.0, 3.0];
        assert_eq!(solve_in_place(2, &mut a, 1, &mut b), Ok(()));
        assert!((b[0] - 1.0).abs() < 1e-15 && (b[1] - 2.0).abs() < 1e-15);
    }

    #[test]
    fn reports_a_singular_matrix() {
        let mut a = [1.0, 2.0, 2.0, 4.0];
        let mut b = [1.0, 1.0];
        assert_eq!(solve_in_place(2, &mut a, 1, &mut b), Err(1));
    }
}
