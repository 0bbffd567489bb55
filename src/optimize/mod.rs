//! Derivative-free optimisers for design synthesis, on the unit box
//! `[0, 1]ⁿ` (the study maps it onto the search bounds and choices).
//!
//! Every optimiser is generational and ask/tell: [`Optimizer::ask`] gives
//! the candidates of the next generation, the caller evaluates them (in
//! parallel, in any order) and [`Optimizer::tell`] gives back their fitness
//! in candidate order. All randomness comes from one seeded generator
//! advanced only in `ask` and `tell`, so a run depends only on its seed,
//! never on the thread count, and a run can be resumed by replaying the
//! recorded fitness of its finished generations.
//!
//! * [`cmaes`]: CMA-ES for one objective (Hansen's tutorial) with the
//!   active covariance update and IPOP restarts, Deb's feasibility rules
//!   for constraints and a periodic fold of the unbounded samples onto the
//!   box (flat beyond each bound, so a bound can be reached exactly);
//! * [`nsga2`]: NSGA-II for two or more objectives (Deb et al. 2002), with
//!   constrained domination;
//! * [`grid`]: the full-factorial grid search of a given budget
//!   ([`grid::GridSearch`]), the baseline;
//! * [`pareto`]: domination, non-dominated sorting, crowding distance and
//!   the hypervolume indicator.
//!
//! [`Batches`] hands an optimiser's generations out in batches of a fixed
//! size (a study's work units), so that a generation may be larger than a
//! batch (CMA-ES doubles its population at each restart).

pub(crate) mod cmaes;
pub(crate) mod grid;
pub(crate) mod nsga2;
pub(crate) mod pareto;

use std::cmp::Ordering;

/// What an optimiser sees of one evaluated candidate.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Fitness {
    /// Objective values, every one to be minimised (a maximised metric is
    /// negated by the caller). NaN for a design that could not be evaluated.
    pub objectives: Vec<f64>,
    /// Total constraint violation: 0 when every constraint holds, larger
    /// the further off; ∞ for a design that could not be built.
    pub violation: f64,
}

impl Fitness {
    /// Whether every constraint holds (and the objectives are numbers).
    pub(crate) fn feasible(&self) -> bool {
        self.violation == 0.0 && self.objectives.iter().all(|v| !v.is_nan())
    }

    /// The violation with a failed evaluation (NaN objective) counted as ∞.
    pub(crate) fn effective_violation(&self) -> f64 {
        if self.objectives.iter().any(|v| v.is_nan()) || self.violation.is_nan() {
            f64::INFINITY
        } else {
            self.violation
        }
    }
}

/// Deb's feasibility rules for one objective: a feasible candidate beats an
/// infeasible one; two feasible ones compare by objective; two infeasible
/// ones by total violation. (K. Deb, "An efficient constraint handling
/// method for genetic algorithms", CMAME 186, 2000.)
pub(crate) fn feasibility_order(a: &Fitness, b: &Fitness) -> Ordering {
    match (a.feasible(), b.feasible()) {
        (true, false) => Ordering::Less,
        (false, true) => Ordering::Greater,
        (true, true) => a.objectives[0].total_cmp(&b.objectives[0]),
        (false, false) => a.effective_violation().total_cmp(&b.effective_violation()),
    }
}

/// A generational ask/tell optimiser on `[0, 1]ⁿ`.
pub(crate) trait Optimizer: Send {
    /// The candidates of the next generation (at most `max`; fewer only for
    /// the last generation of a budget), each in `[0, 1]ⁿ`.
    fn ask(&mut self, max: usize) -> Vec<Vec<f64>>;
    /// The fitness of the candidates of the last `ask`, in their order.
    fn tell(&mut self, fitness: &[Fitness]);
}

/// An optimiser's candidates in batches of a fixed size: a generation is
/// asked of the optimiser when the last one is used up, handed out a batch
/// at a time, and told back once all its candidates are. A generation
/// whose size is a multiple of the batch size (or the last of a budget)
/// thus spans whole batches, and the batches, like the generations, depend
/// only on the seed and the fitness told.
pub(crate) struct Batches {
    optimizer: Box<dyn Optimizer>,
    /// The current generation's candidates.
    pending: Vec<Vec<f64>>,
    /// How many of them were handed out.
    handed: usize,
    /// The fitness told of them so far.
    told: Vec<Fitness>,
    /// The current generation's number, from 0.
    generation: usize,
}

impl Batches {
    /// The batches of an optimiser.
    pub(crate) fn new(optimizer: Box<dyn Optimizer>) -> Self {
        Self {
            optimizer,
            pending: Vec::new(),
            handed: 0,
            told: Vec::new(),
            generation: 0,
        }
    }

    /// The next batch of at most `size` candidates, with their generation;
    /// `left` is the budget left (evaluations not yet handed out), which
    /// bounds a new generation.
    pub(crate) fn ask(&mut self, size: usize, left: usize) -> (usize, Vec<Vec<f64>>) {
        if self.handed == self.pending.len() {
            if !self.pending.is_empty() {
                self.generation += 1;
            }
            self.pending = self.optimizer.ask(left);
            self.handed = 0;
            self.told.clear();
        }
        let end = (self.handed + size).min(self.pending.len());
        let batch = self.pending[self.handed..end].to_vec();
        self.handed = end;
        (self.generation, batch)
    }

    /// The fitness of the last batch, in its order; the generation is told
    /// to the optimiser once its last batch is.
    pub(crate) fn tell(&mut self, fitness: &[Fitness]) {
        self.told.extend_from_slice(fitness);
        if self.told.len() == self.pending.len() && self.handed == self.pending.len() {
            self.optimizer.tell(&self.told);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Asks a generation of its fixed size and records what it was told.
    struct Recorder {
        size: usize,
        next: f64,
        told: std::sync::Arc<std::sync::Mutex<Vec<usize>>>,
    }

    impl Optimizer for Recorder {
        fn ask(&mut self, max: usize) -> Vec<Vec<f64>> {
            let m = self.size.min(max);
            self.size *= 2;
            (0..m)
                .map(|_| {
                    self.next += 1.0;
                    vec![self.next]
                })
                .collect()
        }
        fn tell(&mut self, fitness: &[Fitness]) {
            self.told.lock().unwrap().push(fitness.len());
        }
    }

    #[test]
    fn a_generation_larger_than_a_batch_is_told_whole() {
        // Generations of 4, 8, 16 candidates (then the budget's 2), in
        // batches of 4.
        let told = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
        let mut b = Batches::new(Box::new(Recorder {
            size: 4,
            next: 0.0,
            told: told.clone(),
        }));
        let (total, size) = (30, 4);
        let mut gens = Vec::new();
        let mut values = Vec::new();
        let mut used = 0;
        while used < total {
            let (g, xs) = b.ask(size, total - used);
            used += xs.len();
            gens.push((g, xs.len()));
            values.extend(xs.iter().map(|x| x[0]));
            let fit = vec![
                Fitness {
                    objectives: vec![0.0],
                    violation: 0.0
                };
                xs.len()
            ];
            b.tell(&fit);
        }
        assert_eq!(
            gens,
            vec![
                (0, 4),
                (1, 4),
                (1, 4),
                (2, 4),
                (2, 4),
                (2, 4),
                (2, 4),
                (3, 2)
            ]
        );
        assert_eq!(values, (1..=30).map(f64::from).collect::<Vec<_>>());
        assert_eq!(*told.lock().unwrap(), vec![4, 8, 16, 2]);
    }
}
