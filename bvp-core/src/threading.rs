//! Spreading the solver's per-point and per-interval passes over threads.
//!
//! A pass (F at every collocation point, the Jacobians at every point, the
//! condensation of every interval, the stage corrections of every interval,
//! the error indicator of every interval)
//! computes each item by the same arithmetic on whichever thread runs it and
//! reduces nothing across items, so its result is bit for bit the same in
//! every mode; errors are reported for the first failing item in mesh
//! order, as a sequential pass would.

use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

/// How the solver runs its passes over the collocation points and mesh
/// intervals: on the calling thread, or on rayon's global pool
/// (`RAYON_NUM_THREADS` threads, by default one per core).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Threading {
    /// Every pass on the calling thread.
    Sequential,
    /// Every pass on the pool, however small.
    Parallel,
    /// A pass goes to the pool once a sequential run of it on the same
    /// workspace has taken [`AUTO_MIN_PASS`] or more: below that, waking the
    /// pool costs more than the second core saves (the standard test
    /// problems take microseconds per pass, the rolling ball milliseconds).
    /// The default.
    #[default]
    Auto,
}

/// The sequential run time from which [`Threading::Auto`] parallelizes a
/// pass: 0.5 ms.
pub const AUTO_MIN_PASS: Duration = Duration::from_micros(500);

/// The solver's passes, each gated on its own cost.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Pass {
    /// F at the nodes and interior stages.
    Residual,
    /// F_y, F_p at the nodes and interior stages.
    Jacobians,
    /// The per-interval elimination of the interior stages.
    Condensation,
    /// The per-interval stage parts of a Newton correction: D⁻¹ r before
    /// the global solve, the stages from the node corrections after it.
    StageCorrection,
    /// The defect quadrature of the error indicators.
    Estimate,
}

/// Whether each pass runs on the pool, under a [`Threading`] mode.
#[derive(Clone, Debug)]
pub(crate) struct Gates {
    threading: Threading,
    parallel: [bool; 5],
}

impl Gates {
    pub fn new(threading: Threading) -> Self {
        Self {
            threading,
            parallel: [false; 5],
        }
    }

    /// Switches the mode; under a new mode every pass is measured afresh.
    pub fn set_threading(&mut self, threading: Threading) {
        if threading != self.threading {
            *self = Self::new(threading);
        }
    }

    /// Runs `body` with the least number of items a pool task may take: 1
    /// (rayon splits freely) on the pool, `usize::MAX` (one task, on the
    /// calling thread) when sequential.
    pub fn run<R>(&mut self, pass: Pass, body: impl FnOnce(usize) -> R) -> R {
        let on_pool = match self.threading {
            Threading::Sequential => false,
            Threading::Parallel => true,
            Threading::Auto => self.parallel[pass as usize],
        };
        if on_pool {
            return body(1);
        }
        let start = Instant::now();
        let result = body(usize::MAX);
        if self.threading == Threading::Auto
            && start.elapsed() >= AUTO_MIN_PASS
            && rayon::current_num_threads() > 1
        {
            self.parallel[pass as usize] = true;
        }
        result
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rayon::prelude::*;

    #[test]
    fn sequential_pass_stays_on_the_calling_thread() {
        let mut gates = Gates::new(Threading::Sequential);
        let caller = std::thread::current().id();
        let mut items = vec![0u8; 1000];
        let threads: Vec<_> = gates.run(Pass::Residual, |min_len| {
            items
                .par_iter_mut()
                .with_min_len(min_len)
                .map(|_| std::thread::current().id())
                .collect()
        });
        assert!(threads.iter().all(|&t| t == caller));
    }

    #[test]
    fn auto_moves_a_slow_pass_to_the_pool_and_keeps_a_fast_one() {
        let mut gates = Gates::new(Threading::Auto);
        let min_lens: Vec<usize> = (0..2)
            .map(|_| {
                gates.run(Pass::Jacobians, |min_len| {
                    std::thread::sleep(AUTO_MIN_PASS);
                    min_len
                })
            })
            .collect();
        let expected = if rayon::current_num_threads() > 1 {
            1
        } else {
            usize::MAX
        };
        assert_eq!(min_lens, [usize::MAX, expected]);
        let fast: Vec<usize> = (0..2)
            .map(|_| gates.run(Pass::Residual, |min_len| min_len))
            .collect();
        assert_eq!(fast, [usize::MAX, usize::MAX]);
        gates.set_threading(Threading::Parallel);
        assert_eq!(gates.run(Pass::Residual, |min_len| min_len), 1);
    }
}
