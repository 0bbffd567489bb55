//! The full-factorial grid of a budget: the baseline an optimiser must
//! beat. Per variable, `k_i` evenly spaced values with both bounds (the
//! midpoint when `k_i = 1`), the `k_i` as equal as possible with
//! `∏ k_i ≤ budget` (every `k_i = ⌊budget^{1/n}⌋`, then one more for the
//! first variables while the product stays within the budget). Candidates
//! come in lexicographic order, the last variable fastest.

use super::{Fitness, Optimizer};

/// The grid and how far it has been asked.
#[derive(Debug, Clone)]
pub struct Grid {
    counts: Vec<usize>,
    next: usize,
}

impl Grid {
    /// The grid of at most `budget` candidates in `n` dimensions.
    pub fn new(n: usize, budget: usize) -> Self {
        let budget = budget.max(1);
        let mut k = (budget as f64).powf(1.0 / n.max(1) as f64).floor().max(1.0) as usize;
        // Guard the floating-point root.
        while k > 1 && k.checked_pow(n as u32).is_none_or(|p| p > budget) {
            k -= 1;
        }
        while (k + 1).checked_pow(n as u32).is_some_and(|p| p <= budget) {
            k += 1;
        }
        let mut counts = vec![k; n];
        for i in 0..n {
            let p: usize = counts.iter().product();
            if p / counts[i] * (counts[i] + 1) <= budget {
                counts[i] += 1;
            }
        }
        Self { counts, next: 0 }
    }

    /// Values per variable.
    pub fn counts(&self) -> &[usize] {
        &self.counts
    }

    /// Number of grid points.
    pub fn len(&self) -> usize {
        self.counts.iter().product()
    }

    /// Whether the grid has no point (never: every count is ≥ 1).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Grid point `id`, in `[0, 1]ⁿ`.
    pub fn point(&self, id: usize) -> Vec<f64> {
        let mut rem = id;
        let mut x = vec![0.0; self.counts.len()];
        for (i, &k) in self.counts.iter().enumerate().rev() {
            let j = rem % k;
            rem /= k;
            x[i] = if k == 1 {
                0.5
            } else {
                j as f64 / (k - 1) as f64
            };
        }
        x
    }
}

impl Optimizer for Grid {
    fn ask(&mut self, max: usize) -> Vec<Vec<f64>> {
        let end = (self.next + max).min(self.len());
        let out = (self.next..end).map(|id| self.point(id)).collect();
        self.next = end;
        out
    }

    fn tell(&mut self, _fitness: &[Fitness]) {}
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_fill_the_budget() {
        assert_eq!(Grid::new(5, 600).counts(), &[4, 4, 4, 3, 3]);
        assert_eq!(Grid::new(5, 600).len(), 576);
        assert_eq!(Grid::new(2, 100).counts(), &[10, 10]);
        assert_eq!(Grid::new(3, 7).counts(), &[2, 2, 1]);
        let g = Grid::new(2, 9);
        assert_eq!(g.point(0), vec![0.0, 0.0]);
        assert_eq!(g.point(5), vec![0.5, 1.0]);
        let mut g = Grid::new(3, 30);
        let n = g.len();
        let a = g.ask(20);
        let b = g.ask(20);
        assert_eq!(a.len() + b.len(), n);
        assert!(g.ask(5).is_empty());
    }
}
