//! The Cholesky factorisation A = L Lᵀ of the small symmetric positive-definite matrices the plant
//! and the controllers solve with at every tick: an arm's 7 × 7 mass matrix, the 12 × 12 closure
//! system, the IK's 6 × 6 J W⁻¹ Jᵀ.

use nalgebra::{SMatrix, SVector};

/// The Cholesky factor L of a symmetric positive-definite A = L Lᵀ, with its reciprocal diagonal
/// for the substitutions. Factor and substitutions are fixed-size loops that multiply by the
/// stored reciprocals, where nalgebra's walk dynamic views and divide in series: the solve takes
/// less than half nalgebra's time, and the three factors of a derivative evaluation 0.2 µs less.
#[derive(Clone, Copy, Debug)]
pub struct Cholesky<const N: usize> {
    /// L in the lower triangle (the upper one keeps A's entries, unused).
    l: SMatrix<f64, N, N>,
    inv_diag: SVector<f64, N>,
}

/// The factor of the identity: a placeholder for a workspace before its first factorisation.
impl<const N: usize> Default for Cholesky<N> {
    fn default() -> Self {
        Self {
            l: SMatrix::identity(),
            inv_diag: SVector::repeat(1.0),
        }
    }
}

impl<const N: usize> Cholesky<N> {
    /// The factor of `a` (its lower triangle is read), or `None` if `a` is not positive definite.
    pub fn new(a: SMatrix<f64, N, N>) -> Option<Self> {
        let mut c = Self {
            l: a,
            inv_diag: SVector::zeros(),
        };
        c.factor_in_place().then_some(c)
    }

    /// Refactors in place for the matrix that `fill` writes over the old factor (its lower
    /// triangle is read): a workspace's factor renewed at every evaluation, without the matrix
    /// and the factor moved through the stack (1.2 kB each for the 12 × 12 closure matrix).
    /// False, and the factor unusable until the next success, if the matrix is not positive
    /// definite.
    pub fn refactor(&mut self, fill: impl FnOnce(&mut SMatrix<f64, N, N>)) -> bool {
        fill(&mut self.l);
        self.factor_in_place()
    }

    /// Factors the matrix held in `l`.
    fn factor_in_place(&mut self) -> bool {
        // Column by column, each updated by the columns before it (contiguous in column-major
        // storage): L_jj² = A_jj − Σ_k L_jk², L_ij = (A_ij − Σ_k L_ik L_jk) / L_jj.
        for j in 0..N {
            let (done, rest) = self.l.as_mut_slice().split_at_mut(j * N);
            let column = &mut rest[j..N];
            for k in 0..j {
                let before = &done[k * N + j..(k + 1) * N];
                let ljk = before[0];
                for (x, lik) in column.iter_mut().zip(before) {
                    *x -= lik * ljk;
                }
            }
            let d = column[0];
            // Not positive, or NaN: no factor.
            if d.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
                return false;
            }
            let ljj = d.sqrt();
            let inv = 1.0 / ljj;
            column[0] = ljj;
            self.inv_diag[j] = inv;
            for x in &mut column[1..] {
                *x *= inv;
            }
        }
        true
    }

    /// tr(A⁻¹) = ‖L⁻¹‖_F² = Σ 1/λ_i: A's smallest eigenvalue is at least its reciprocal, a bound
    /// from the factor alone.
    pub fn inverse_trace(&self) -> f64 {
        self.forward(&SMatrix::<f64, N, N>::identity())
            .norm_squared()
    }

    /// L (its strict upper triangle zero).
    pub fn factor(&self) -> SMatrix<f64, N, N> {
        self.l.lower_triangle()
    }

    /// Column `k` of L from the diagonal down.
    fn column(&self, k: usize) -> &[f64] {
        &self.l.as_slice()[k * N + k..(k + 1) * N]
    }

    /// L⁻¹ B (forward substitution), all columns at once.
    pub fn forward<const C: usize>(&self, b: &SMatrix<f64, N, C>) -> SMatrix<f64, N, C> {
        // Column-oriented: once x_k is final, its share leaves every row below it. Each x_i still
        // takes its terms in the order k = 0, 1, …, i − 1, as the row-oriented sum would.
        let mut x = *b;
        for c in x.as_mut_slice().chunks_exact_mut(N) {
            for k in 0..N {
                let xk = c[k] * self.inv_diag[k];
                c[k] = xk;
                for (xi, lik) in c[k + 1..].iter_mut().zip(&self.column(k)[1..]) {
                    *xi -= lik * xk;
                }
            }
        }
        x
    }

    /// L⁻ᵀ B (back substitution), all columns at once.
    pub fn back<const C: usize>(&self, b: &SMatrix<f64, N, C>) -> SMatrix<f64, N, C> {
        let mut x = *b;
        for c in x.as_mut_slice().chunks_exact_mut(N) {
            for i in (0..N).rev() {
                let (head, solved) = c.split_at_mut(i + 1);
                let mut xi = head[i];
                for (xk, lki) in solved.iter().zip(&self.column(i)[1..]) {
                    xi -= lki * xk;
                }
                c[i] = xi * self.inv_diag[i];
            }
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cholesky_factor_reproduces_its_matrix_and_refuses_what_is_not_positive_definite() {
        // A full-rank matrix from a fixed pseudo-random sequence, made well conditioned.
        let mut seed = 9u64;
        let j = SMatrix::<f64, 12, 12>::from_fn(|_, _| {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        });
        let a = j * j.transpose() + SMatrix::<f64, 12, 12>::identity() * 0.1;
        let c = Cholesky::new(a).expect("positive definite");
        let l = c.factor();
        assert!((l * l.transpose() - a).norm() < 1e-14 * a.norm());
        let x = SMatrix::<f64, 12, 2>::from_fn(|i, k| (i + 3 * k) as f64 - 4.0);
        let solved = c.back(&c.forward(&x));
        assert!((a * solved - x).norm() < 1e-11 * x.norm());
        let mut indefinite = a;
        indefinite[(5, 5)] = -1.0;
        assert!(Cholesky::new(indefinite).is_none());
        // Positive semi-definite, singular: a zero pivot.
        let v = SMatrix::<f64, 12, 1>::from_fn(|i, _| i as f64 + 1.0);
        assert!(Cholesky::new(v * v.transpose()).is_none());
        // One NaN below the diagonal reaches a later pivot.
        let mut poisoned = a;
        poisoned[(7, 2)] = f64::NAN;
        assert!(Cholesky::new(poisoned).is_none());
    }
}
