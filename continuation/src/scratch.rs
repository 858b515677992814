//! Scratch space for problem callbacks that the BVP solver may run on
//! several threads at once.

use std::ops::{Deref, DerefMut};
use std::sync::Mutex;

/// A pool of scratch values: a callback takes one (a copy of the template
/// when the pool is empty) and it returns to the pool when the guard drops.
/// The pool grows to one value per thread that ever ran a callback at the
/// same time as another, and allocates nothing after that.
#[derive(Debug)]
pub(crate) struct Pool<T> {
    template: T,
    free: Mutex<Vec<T>>,
}

impl<T: Clone + Default> Pool<T> {
    /// A pool whose values start as copies of `template`.
    pub fn new(template: T) -> Self {
        Self {
            template,
            free: Mutex::new(Vec::new()),
        }
    }

    /// A value for the caller's exclusive use until the guard drops.
    pub fn take(&self) -> Taken<'_, T> {
        // A poisoned lock (a panic while pushing) only costs a fresh copy.
        let item = self
            .free
            .lock()
            .ok()
            .and_then(|mut free| free.pop())
            .unwrap_or_else(|| self.template.clone());
        Taken { pool: self, item }
    }
}

impl<T: Clone + Default> Clone for Pool<T> {
    fn clone(&self) -> Self {
        Self::new(self.template.clone())
    }
}

/// A value taken from a [`Pool`], put back on drop.
pub(crate) struct Taken<'a, T: Clone + Default> {
    pool: &'a Pool<T>,
    item: T,
}

impl<T: Clone + Default> Deref for Taken<'_, T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.item
    }
}

impl<T: Clone + Default> DerefMut for Taken<'_, T> {
    fn deref_mut(&mut self) -> &mut T {
        &mut self.item
    }
}

impl<T: Clone + Default> Drop for Taken<'_, T> {
    fn drop(&mut self) {
        if let Ok(mut free) = self.pool.free.lock() {
            free.push(std::mem::take(&mut self.item));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_are_reused_and_exclusive() {
        let pool = Pool::new(vec![0.0; 3]);
        {
            let mut a = pool.take();
            let b = pool.take();
            a[0] = 1.0;
            assert_eq!(*b, [0.0; 3]);
        }
        // Both went back; a later take sees a used value, of the same size.
        let (c, d) = (pool.take(), pool.take());
        assert_eq!(c.len() + d.len(), 6);
        assert!(c[0] == 1.0 || d[0] == 1.0);
    }

    #[test]
    fn threads_share_a_pool() {
        let pool = Pool::new(vec![0usize; 1]);
        std::thread::scope(|s| {
            for t in 0..4 {
                let pool = &pool;
                s.spawn(move || {
                    for _ in 0..100 {
                        let mut v = pool.take();
                        v[0] = t;
                        std::thread::yield_now();
                        assert_eq!(v[0], t);
                    }
                });
            }
        });
        assert!(pool.free.lock().map(|f| f.len()).unwrap_or(0) <= 4);
    }
}
