//! Data at an evaluation pass's points that depend only on where the points
//! lie (the user's Jacobians at a fixed point, a base solution and a tangent
//! there), kept between the evaluations of an augmented problem: on a fixed
//! mesh every Newton iteration's passes ask for the same points.

use std::sync::{Mutex, PoisonError};

use bvp_core::{PointError, Points};

/// Most point sets a cache keeps; the oldest goes first.
const KEPT_POINT_SETS: usize = 4;

/// The data at one set of points.
struct PointSet {
    /// The points in the order the pass that made the set asked for them.
    s: Vec<f64>,
    /// The same points in increasing s, each with its index in `s`.
    sorted: Vec<(f64, usize)>,
    /// Entries per point.
    len: usize,
    /// Point-major, in the order of `s`.
    data: Vec<f64>,
}

impl PointSet {
    /// The data at `s`, if the set has that point.
    fn at(&self, s: f64) -> Option<&[f64]> {
        let k = self.sorted.binary_search_by(|x| x.0.total_cmp(&s)).ok()?;
        let i = self.sorted[k].1;
        Some(&self.data[i * self.len..(i + 1) * self.len])
    }

    /// Whether the set has every point of `s`: a pass over the mesh's
    /// nodes asks for a subset of the collocation points.
    fn covers(&self, s: &[f64]) -> bool {
        s.iter().all(|&x| self.at(x).is_some())
    }
}

/// The data of the last few point sets, `len` entries per point.
pub(crate) struct PointCache {
    len: usize,
    sets: Mutex<Vec<PointSet>>,
}

impl PointCache {
    /// An empty cache of `len` entries per point.
    pub fn new(len: usize) -> Self {
        Self {
            len,
            sets: Mutex::new(Vec::new()),
        }
    }

    /// `eval(i, s, x, data, out)` at each point i of `points` (as
    /// [`Points::for_each_indexed`]), with the data at s. The first time a
    /// pass asks for points that no kept set covers, `compute` gives their
    /// data (point-major, `len` per point, in the order of `points`).
    pub fn each_point(
        &self,
        points: &Points<'_>,
        out: &mut [f64],
        compute: impl FnOnce(&Points<'_>) -> Result<Vec<f64>, PointError>,
        eval: impl Fn(usize, f64, &[f64], &[f64], &mut [f64]) + Sync,
    ) -> Result<(), PointError> {
        let mut sets = self.sets.lock().unwrap_or_else(PoisonError::into_inner);
        // A set with the points in the order asked for (a new set has
        // them so) needs no search.
        let (k, same_order) = match sets.iter().position(|set| set.s == points.s()) {
            Some(k) => (k, true),
            None => match sets.iter().position(|set| set.covers(points.s())) {
                Some(k) => (k, false),
                None => {
                    let set = self.make_set(points, compute(points)?);
                    if sets.len() == KEPT_POINT_SETS {
                        sets.remove(0);
                    }
                    sets.push(set);
                    (sets.len() - 1, true)
                }
            },
        };
        let set = &sets[k];
        let len = self.len;
        points.for_each_indexed(out, |i, s, x, chunk| {
            let data = if same_order {
                Some(&set.data[i * len..(i + 1) * len])
            } else {
                set.at(s)
            };
            if let Some(data) = data {
                eval(i, s, x, data, chunk);
            }
            Ok(())
        })
    }

    fn make_set(&self, points: &Points<'_>, data: Vec<f64>) -> PointSet {
        let s = points.s().to_vec();
        let mut sorted: Vec<(f64, usize)> = s.iter().copied().zip(0..).collect();
        sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
        PointSet {
            s,
            sorted,
            len: self.len,
            data,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    /// Squares of s as the data; counts how often they are computed.
    fn squares(points: &Points<'_>, computed: &AtomicUsize) -> Result<Vec<f64>, PointError> {
        computed.fetch_add(1, Ordering::Relaxed);
        Ok(points.s().iter().map(|s| s * s).collect())
    }

    fn run(cache: &PointCache, s: &[f64], computed: &AtomicUsize) -> Vec<f64> {
        let y = vec![0.0; s.len()];
        let points = Points::new(s, &y, 1);
        let mut out = vec![f64::NAN; s.len()];
        cache
            .each_point(
                &points,
                &mut out,
                |p| squares(p, computed),
                |_, _, _, data, o| o[0] = data[0],
            )
            .unwrap();
        out
    }

    #[test]
    fn data_are_computed_once_per_point_set_and_found_for_subsets() {
        let cache = PointCache::new(1);
        let computed = AtomicUsize::new(0);
        // Binary fractions, whose squares are exact.
        let all = [0.125, 0.25, 0.5, 0.75];
        let squared = [0.015625, 0.0625, 0.25, 0.5625];
        assert_eq!(run(&cache, &all, &computed), squared);
        assert_eq!(run(&cache, &all, &computed), squared);
        assert_eq!(computed.load(Ordering::Relaxed), 1);
        // A subset in another order is looked up by s.
        assert_eq!(run(&cache, &[0.75, 0.125], &computed), [0.5625, 0.015625]);
        assert_eq!(computed.load(Ordering::Relaxed), 1);
        // A new point makes a new set.
        assert_eq!(run(&cache, &[0.375], &computed), [0.140625]);
        assert_eq!(computed.load(Ordering::Relaxed), 2);
    }

    #[test]
    fn the_oldest_set_goes_when_the_cache_is_full() {
        let cache = PointCache::new(1);
        let computed = AtomicUsize::new(0);
        for k in 0..=KEPT_POINT_SETS {
            run(&cache, &[k as f64], &computed);
        }
        assert_eq!(computed.load(Ordering::Relaxed), KEPT_POINT_SETS + 1);
        // The newest are kept, the first is computed again.
        run(&cache, &[KEPT_POINT_SETS as f64], &computed);
        assert_eq!(computed.load(Ordering::Relaxed), KEPT_POINT_SETS + 1);
        run(&cache, &[0.0], &computed);
        assert_eq!(computed.load(Ordering::Relaxed), KEPT_POINT_SETS + 2);
    }
}
