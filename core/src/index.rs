//! A spatial index over bounding boxes, bucketed along `y`.
//!
//! Policies are local in `y` (Fig. 9): a domain or goal region spans about a metre.
//! Each entry is stored in every bucket its box overlaps, so a point query reads
//! one bucket and a box query a few. Entries can be inserted and removed in place,
//! which the online planner needs; a query costs `O(entries in the buckets read)`,
//! independent of the terrain length.

use crate::model::Apex;
use crate::region::Box3;
use std::collections::HashMap;

/// Bucket width, m. A quarter of a typical region's extent.
pub const DEFAULT_BUCKET: f64 = 0.25;

/// Boxes keyed by `K`, bucketed along `y`.
#[derive(Debug, Clone)]
pub struct BoxIndex<K> {
    width: f64,
    buckets: HashMap<i64, Vec<(K, Box3)>>,
    len: usize,
}

impl<K: Copy + PartialEq> Default for BoxIndex<K> {
    fn default() -> Self {
        Self::new(DEFAULT_BUCKET)
    }
}

impl<K: Copy + PartialEq> BoxIndex<K> {
    /// An empty index with buckets `width` metres wide.
    pub fn new(width: f64) -> Self {
        BoxIndex {
            width,
            buckets: HashMap::new(),
            len: 0,
        }
    }

    fn bucket(&self, y: f64) -> i64 {
        (y / self.width).floor() as i64
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the index is empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Adds an entry.
    pub fn insert(&mut self, key: K, b: Box3) {
        for k in self.bucket(b.y.lo)..=self.bucket(b.y.hi) {
            self.buckets.entry(k).or_default().push((key, b));
        }
        self.len += 1;
    }

    /// Removes the entry `key` whose box is `b` (as inserted). Returns whether it was there.
    pub fn remove(&mut self, key: K, b: &Box3) -> bool {
        let mut found = false;
        for k in self.bucket(b.y.lo)..=self.bucket(b.y.hi) {
            if let Some(v) = self.buckets.get_mut(&k) {
                if let Some(i) = v.iter().position(|(e, _)| *e == key) {
                    v.swap_remove(i);
                    found = true;
                }
                if v.is_empty() {
                    self.buckets.remove(&k);
                }
            }
        }
        if found {
            self.len -= 1;
        }
        found
    }

    /// Calls `f` for every entry whose box contains the point.
    pub fn for_each_containing(&self, z: Apex, mut f: impl FnMut(K, &Box3)) {
        if let Some(v) = self.buckets.get(&self.bucket(z.y)) {
            for (k, b) in v {
                if b.contains(z) {
                    f(*k, b);
                }
            }
        }
    }

    /// Calls `f` once for every entry whose box intersects `q`.
    pub fn for_each_intersecting(&self, q: &Box3, mut f: impl FnMut(K, &Box3)) {
        for k in self.bucket(q.y.lo)..=self.bucket(q.y.hi) {
            if let Some(v) = self.buckets.get(&k) {
                for (key, b) in v {
                    // Report each entry in one bucket only: the one holding the lower
                    // end of the overlap.
                    if self.bucket(b.y.lo.max(q.y.lo)) == k && b.intersects(q) {
                        f(*key, b);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::template::Interval;

    fn bx(y0: f64, y1: f64) -> Box3 {
        Box3 {
            y: Interval::new(y0, y1),
            z: Interval::new(0.0, 1.0),
            ydot: Interval::new(-1.0, 1.0),
        }
    }

    #[test]
    fn box_query_reports_each_overlap_once_and_matches_brute_force() {
        let mut idx = BoxIndex::new(0.3);
        let boxes: Vec<Box3> = (0..200)
            .map(|i| bx(i as f64 * 0.07, i as f64 * 0.07 + 0.9))
            .collect();
        for (i, b) in boxes.iter().enumerate() {
            idx.insert(i, *b);
        }
        for q in [bx(1.0, 1.1), bx(-5.0, 0.2), bx(3.0, 9.0)] {
            let mut got = vec![];
            idx.for_each_intersecting(&q, |k, _| got.push(k));
            got.sort();
            let want: Vec<usize> = (0..200).filter(|i| boxes[*i].intersects(&q)).collect();
            assert_eq!(got, want);
        }
        assert!(idx.remove(5, &boxes[5]));
        assert!(!idx.remove(5, &boxes[5]));
        assert_eq!(idx.len(), 199);
        let mut got = vec![];
        idx.for_each_containing(Apex::new(0.5, 0.5, 0.0), |k, _| got.push(k));
        assert!(!got.contains(&5) && got.contains(&4));
    }
}
