//! The sparse symmetric positive-definite solves of the FE catenary: `faer`'s sparse Cholesky
//! (fill-reducing ordering, then LLᵀ), run on one thread so that every solve gives the same bits.
use faer::prelude::SpSolver;
use faer::sparse::linalg::solvers::Cholesky;
use faer::sparse::SparseColMat;

/// A factorized SPD matrix.
#[derive(Clone, Debug)]
pub struct Factor {
    n: usize,
    llt: Cholesky<usize, f64>,
}

impl Factor {
    /// Factorize the n × n symmetric matrix given by (row, column, value) triplets (duplicates
    /// are summed; both triangles may be given, only the lower one is read).
    pub fn new(n: usize, triplets: &[(usize, usize, f64)]) -> Result<Self, String> {
        faer::set_global_parallelism(faer::Parallelism::None);
        let lower: Vec<(usize, usize, f64)> = triplets.iter().copied().filter(|&(r, c, _)| r >= c).collect();
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &lower).map_err(|e| format!("sparse matrix: {e:?}"))?;
        let llt = a.as_ref().sp_cholesky(faer::Side::Lower).map_err(|e| format!("the matrix is not positive definite: {e:?}"))?;
        Ok(Factor { n, llt })
    }

    pub fn n(&self) -> usize {
        self.n
    }

    /// x ← A⁻¹ x.
    pub fn solve_in_place(&self, x: &mut [f64]) {
        assert_eq!(x.len(), self.n);
        self.llt.solve_in_place(faer::col::from_slice_mut(x));
    }

    /// Each column of the column-major block `x` (n × k) ← A⁻¹ column.
    pub fn solve_block_in_place(&self, x: &mut [f64]) {
        assert_eq!(x.len() % self.n, 0);
        let k = x.len() / self.n;
        if k > 0 {
            self.llt.solve_in_place(faer::mat::from_column_major_slice_mut::<f64, _, _>(x, self.n, k));
        }
    }
}
