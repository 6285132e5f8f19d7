//! Dense LU factorisation with partial pivoting (Golub & Van Loan,
//! "Matrix Computations", algorithm 3.4.1), f64, for the net radiation
//! method's systems: one unknown per surface, so a few hundred at most,
//! where a dense O(n^3) factorisation is milliseconds and needs no crate.
//!
//! Invariant (tested below): `solve` returns x with A x = b to rounding for
//! a well-conditioned A; a singular A is refused, not divided by zero.

/// An LU factorisation `P A = L U`, L unit lower, both stored in one matrix.
#[derive(Debug, Clone)]
pub struct Lu {
    n: usize,
    lu: Vec<f64>,
    perm: Vec<usize>,
}

impl Lu {
    /// Factorises the row-major `n x n` matrix `a`. `None` when a pivot is
    /// below `1e-13` times the largest entry of `a` (singular to working
    /// precision).
    pub fn new(n: usize, mut a: Vec<f64>) -> Option<Lu> {
        debug_assert_eq!(a.len(), n * n);
        let scale = a.iter().fold(0f64, |m, v| m.max(v.abs()));
        if !scale.is_finite() || (n > 0 && scale == 0.0) {
            return None;
        }
        let mut perm: Vec<usize> = (0..n).collect();
        for k in 0..n {
            let p = (k..n)
                .max_by(|&i, &j| a[i * n + k].abs().total_cmp(&a[j * n + k].abs()))
                .unwrap_or(k);
            if a[p * n + k].abs() <= 1e-13 * scale {
                return None;
            }
            if p != k {
                for c in 0..n {
                    a.swap(k * n + c, p * n + c);
                }
                perm.swap(k, p);
            }
            let pivot = a[k * n + k];
            for i in k + 1..n {
                let m = a[i * n + k] / pivot;
                a[i * n + k] = m;
                if m != 0.0 {
                    for c in k + 1..n {
                        a[i * n + c] -= m * a[k * n + c];
                    }
                }
            }
        }
        Some(Lu { n, lu: a, perm })
    }

    /// Solves `A x = b`.
    pub fn solve(&self, b: &[f64]) -> Vec<f64> {
        let n = self.n;
        let mut x: Vec<f64> = self.perm.iter().map(|&p| b[p]).collect();
        for i in 0..n {
            let s: f64 = (0..i).map(|c| self.lu[i * n + c] * x[c]).sum();
            x[i] -= s;
        }
        for i in (0..n).rev() {
            let s: f64 = (i + 1..n).map(|c| self.lu[i * n + c] * x[c]).sum();
            x[i] = (x[i] - s) / self.lu[i * n + i];
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_system_that_needs_pivoting() {
        // a[0][0] = 0: without row exchanges the first pivot is zero.
        let a = vec![0.0, 2.0, 1.0, 1.0, 1.0, 1.0, 2.0, 1.0, 3.0];
        let x_true = [1.0, -2.0, 3.0];
        let b: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| a[i * 3 + j] * x_true[j]).sum())
            .collect();
        let x = Lu::new(3, a).unwrap().solve(&b);
        for (got, want) in x.iter().zip(x_true) {
            assert!((got - want).abs() < 1e-14, "{x:?}");
        }
    }

    #[test]
    fn a_singular_matrix_is_refused() {
        // Rows summing to one, as I - F of a closed enclosure: singular.
        let f = [[0.0, 0.5, 0.5], [0.5, 0.0, 0.5], [0.5, 0.5, 0.0]];
        let a: Vec<f64> = (0..9)
            .map(|k| f64::from(u8::from(k / 3 == k % 3)) - f[k / 3][k % 3])
            .collect();
        assert!(Lu::new(3, a).is_none());
    }
}
