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
use std::hash::{BuildHasherDefault, Hasher};

/// A multiply-rotate hasher for the planners' small integer keys (bucket numbers,
/// slotmap ids, pair shapes): std's SipHash was a third of a goal choice's time.
/// Not for keys an adversary picks.
#[derive(Debug, Clone, Copy, Default)]
pub struct FastHasher(u64);

impl Hasher for FastHasher {
    fn finish(&self) -> u64 {
        self.0
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(u64::from(b));
        }
    }

    fn write_u64(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x517c_c1b7_2722_0a95);
    }

    fn write_u32(&mut self, x: u32) {
        self.write_u64(u64::from(x));
    }

    fn write_usize(&mut self, x: usize) {
        self.write_u64(x as u64);
    }

    fn write_i64(&mut self, x: i64) {
        self.write_u64(x as u64);
    }
}

/// A `HashMap` with [`FastHasher`].
pub type FastMap<K, V> = HashMap<K, V, BuildHasherDefault<FastHasher>>;

/// Bucket width along `y`, m. A quarter of a typical region's extent.
pub const DEFAULT_BUCKET: f64 = 0.25;

/// Bucket width along `ẏ` of [`BoxIndex::with_ydot_buckets`] indexes of points, m/s:
/// a query by a domain box (one velocity band of (33), 1–1.5 m/s wide) then reads
/// only the points of its band.
pub const POINT_YDOT_BUCKET: f64 = 0.5;

/// A bucket: its numbers along `y` and `ẏ`.
type Cell = (i64, i64);

/// Boxes keyed by `K`, bucketed along `y` and `ẏ`.
#[derive(Debug, Clone)]
pub struct BoxIndex<K> {
    width: f64,
    ydot_width: f64,
    /// Each entry with the `(y, ẏ)` bucket of its box's lower corner.
    buckets: FastMap<Cell, Vec<(K, Box3, Cell)>>,
    /// The `ẏ` buckets any entry occupies, `lo..=hi`: unbounded queries read these.
    ydot_span: (i64, i64),
    len: usize,
}

impl<K: Copy + PartialEq> Default for BoxIndex<K> {
    fn default() -> Self {
        Self::new(DEFAULT_BUCKET)
    }
}

impl<K: Copy + PartialEq> BoxIndex<K> {
    /// An empty index with buckets `width` metres wide in `y`, one bucket in `ẏ`.
    pub fn new(width: f64) -> Self {
        Self::with_ydot_buckets(width, f64::INFINITY)
    }

    /// An empty index with buckets `width` metres wide in `y` and `ydot_width` m/s
    /// in `ẏ`. Small boxes and points gain from `ẏ` buckets; boxes spanning many
    /// of them are visited once per bucket by box queries.
    pub fn with_ydot_buckets(width: f64, ydot_width: f64) -> Self {
        BoxIndex {
            width,
            ydot_width,
            buckets: FastMap::default(),
            ydot_span: (i64::MAX, i64::MIN),
            len: 0,
        }
    }

    /// Bucket number of `x` for width `w`, saturating for unbounded `x`.
    fn cell(x: f64, w: f64) -> i64 {
        (x / w)
            .floor()
            .clamp(-(1i64 << 52) as f64, (1i64 << 52) as f64) as i64
    }

    fn bucket(&self, y: f64) -> i64 {
        Self::cell(y, self.width)
    }

    fn ydot_bucket(&self, ydot: f64) -> i64 {
        Self::cell(ydot, self.ydot_width)
    }

    /// The `ẏ` buckets a box covers, clipped to those holding entries.
    fn ydot_range(&self, b: &Box3) -> (i64, i64) {
        (
            self.ydot_bucket(b.ydot.lo).max(self.ydot_span.0),
            self.ydot_bucket(b.ydot.hi).min(self.ydot_span.1),
        )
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
        let (v0, v1) = (self.ydot_bucket(b.ydot.lo), self.ydot_bucket(b.ydot.hi));
        self.ydot_span = (self.ydot_span.0.min(v0), self.ydot_span.1.max(v1));
        let k0 = self.bucket(b.y.lo);
        for k in k0..=self.bucket(b.y.hi) {
            for v in v0..=v1 {
                self.buckets
                    .entry((k, v))
                    .or_default()
                    .push((key, b, (k0, v0)));
            }
        }
        self.len += 1;
    }

    /// Removes, in one pass over each bucket, every entry whose key is `doomed`,
    /// given the boxes of those entries as inserted (`boxes`: every doomed entry's
    /// box must be among them, or it is left in buckets they do not cover).
    /// [`BoxIndex::remove`] scans a bucket once per entry; retiring thousands of
    /// entries from a few buckets this way scans each bucket once. Returns how
    /// many entries were removed.
    pub fn remove_all(&mut self, boxes: &[Box3], doomed: impl Fn(K) -> bool) -> usize {
        let mut cells: Vec<Cell> = Vec::new();
        for b in boxes {
            let (v0, v1) = (self.ydot_bucket(b.ydot.lo), self.ydot_bucket(b.ydot.hi));
            for k in self.bucket(b.y.lo)..=self.bucket(b.y.hi) {
                cells.extend((v0..=v1).map(|v| (k, v)));
            }
        }
        let mut removed = 0;
        drop_from(&mut self.buckets, cells, |c, (x, _, home)| {
            let gone = doomed(*x);
            // An entry lies in every bucket its box covers: count it at its own.
            removed += usize::from(gone && *home == c);
            gone
        });
        self.len -= removed;
        removed
    }

    /// Removes the entry `key` whose box is `b` (as inserted). Returns whether it was there.
    pub fn remove(&mut self, key: K, b: &Box3) -> bool {
        let mut found = false;
        let (v0, v1) = (self.ydot_bucket(b.ydot.lo), self.ydot_bucket(b.ydot.hi));
        for k in self.bucket(b.y.lo)..=self.bucket(b.y.hi) {
            for v in v0..=v1 {
                found |= take_from(&mut self.buckets, (k, v), |(x, _, _)| *x == key);
            }
        }
        if found {
            self.len -= 1;
        }
        found
    }

    /// Calls `f` for every entry whose box contains the point.
    pub fn for_each_containing(&self, z: Apex, mut f: impl FnMut(K, &Box3)) {
        let cell = (self.bucket(z.y), self.ydot_bucket(z.ydot));
        if let Some(v) = self.buckets.get(&cell) {
            for (k, b, _) in v {
                if b.contains(z) {
                    f(*k, b);
                }
            }
        }
    }

    /// Calls `f` once for every entry whose box intersects `q`.
    pub fn for_each_intersecting(&self, q: &Box3, mut f: impl FnMut(K, &Box3)) {
        let (v0, v1) = self.ydot_range(q);
        let k0 = self.bucket(q.y.lo);
        for k in k0..=self.bucket(q.y.hi) {
            for v in v0..=v1 {
                if let Some(e) = self.buckets.get(&(k, v)) {
                    for (key, b, corner) in e {
                        // Report each entry in one bucket only: the one holding the
                        // lower corner of the overlap (the query's first bucket, or
                        // the entry's own first one after it).
                        if (k == k0 || corner.0 == k)
                            && (v == v0 || corner.1 == v)
                            && b.intersects(q)
                        {
                            f(*key, b);
                        }
                    }
                }
            }
        }
    }
}

/// Removes the first entry of bucket `cell` that `is` picks, and the bucket once
/// empty. Returns whether an entry was removed.
fn take_from<C: std::hash::Hash + Eq, E>(
    buckets: &mut FastMap<C, Vec<E>>,
    cell: C,
    is: impl Fn(&E) -> bool,
) -> bool {
    let Some(e) = buckets.get_mut(&cell) else {
        return false;
    };
    let found = e.iter().position(is).map(|i| e.swap_remove(i)).is_some();
    if e.is_empty() {
        buckets.remove(&cell);
    }
    found
}

/// Points keyed by `K`, bucketed along `y` and `ẏ`: what a [`BoxIndex`] of
/// degenerate boxes answers, in 32 bytes an entry where the box index keeps 72
/// (a box and its home bucket), as a point lies in one bucket. The online
/// planner's goal points (one per instance: most of its entries) are these.
#[derive(Debug, Clone)]
pub struct PointIndex<K> {
    width: f64,
    ydot_width: f64,
    buckets: FastMap<Cell, Vec<(K, Apex)>>,
    /// The `y` and `ẏ` buckets any entry occupies, `lo..=hi`: queries read no others.
    y_span: (i64, i64),
    ydot_span: (i64, i64),
    len: usize,
}

impl<K: Copy + PartialEq> PointIndex<K> {
    /// An empty index with buckets `width` metres wide in `y` and `ydot_width`
    /// m/s in `ẏ`.
    pub fn new(width: f64, ydot_width: f64) -> Self {
        PointIndex {
            width,
            ydot_width,
            buckets: FastMap::default(),
            y_span: (i64::MAX, i64::MIN),
            ydot_span: (i64::MAX, i64::MIN),
            len: 0,
        }
    }

    fn cell_of(&self, p: &Apex) -> Cell {
        (
            BoxIndex::<K>::cell(p.y, self.width),
            BoxIndex::<K>::cell(p.ydot, self.ydot_width),
        )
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
    pub fn insert(&mut self, key: K, p: Apex) {
        let c = self.cell_of(&p);
        self.y_span = (self.y_span.0.min(c.0), self.y_span.1.max(c.0));
        self.ydot_span = (self.ydot_span.0.min(c.1), self.ydot_span.1.max(c.1));
        self.buckets.entry(c).or_default().push((key, p));
        self.len += 1;
    }

    /// Removes the entry `key` at `p` (as inserted). Returns whether it was there.
    pub fn remove(&mut self, key: K, p: &Apex) -> bool {
        let c = self.cell_of(p);
        let found = take_from(&mut self.buckets, c, |(x, _)| *x == key);
        self.len -= usize::from(found);
        found
    }

    /// Removes, in one pass over each bucket, every entry whose key is `doomed`,
    /// given the points of those entries as inserted (as
    /// [`BoxIndex::remove_all`]). Returns how many entries were removed.
    pub fn remove_all(&mut self, points: &[Apex], doomed: impl Fn(K) -> bool) -> usize {
        let cells: Vec<Cell> = points.iter().map(|p| self.cell_of(p)).collect();
        let mut removed = 0;
        drop_from(&mut self.buckets, cells, |_, (x, _)| {
            let gone = doomed(*x);
            removed += usize::from(gone);
            gone
        });
        self.len -= removed;
        removed
    }

    /// Calls `f` for every entry whose point lies in `q` (bounds included).
    pub fn for_each_in(&self, q: &Box3, mut f: impl FnMut(K, Apex)) {
        let cell = |x: f64, w: f64| BoxIndex::<K>::cell(x, w);
        let (k0, k1) = (
            cell(q.y.lo, self.width).max(self.y_span.0),
            cell(q.y.hi, self.width).min(self.y_span.1),
        );
        let (v0, v1) = (
            cell(q.ydot.lo, self.ydot_width).max(self.ydot_span.0),
            cell(q.ydot.hi, self.ydot_width).min(self.ydot_span.1),
        );
        for k in k0..=k1 {
            for v in v0..=v1 {
                for &(key, p) in self.buckets.get(&(k, v)).into_iter().flatten() {
                    if q.contains(p) {
                        f(key, p);
                    }
                }
            }
        }
    }
}

/// Drops from each of the buckets `cells` (repeats allowed) the entries `gone`
/// picks (given the bucket), in one pass over each, and the bucket once empty:
/// the bulk form of [`take_from`].
fn drop_from<C: std::hash::Hash + Eq + Ord + Copy, E>(
    buckets: &mut FastMap<C, Vec<E>>,
    mut cells: Vec<C>,
    mut gone: impl FnMut(C, &E) -> bool,
) {
    cells.sort_unstable();
    cells.dedup();
    for c in cells {
        let Some(e) = buckets.get_mut(&c) else {
            continue;
        };
        e.retain(|x| !gone(c, x));
        if e.is_empty() {
            buckets.remove(&c);
        }
    }
}

/// Boxes keyed by `K`, each lying in one of a fixed set of `ẏ` bands, bucketed
/// along `y` and by band: for point queries over boxes that are short in `y` and
/// whose `ẏ` extents come in a few classes (the templates' domain boxes: a point
/// lies in one band's boxes of a bucket, a quarter of them).
#[derive(Debug, Clone)]
pub struct BandIndex<K> {
    width: f64,
    bands: Vec<crate::template::Interval>,
    buckets: FastMap<(i64, usize), Vec<(K, Box3)>>,
    len: usize,
}

impl<K: Copy + PartialEq> BandIndex<K> {
    /// An empty index with buckets `width` metres wide in `y`, over `bands`.
    pub fn new(width: f64, bands: Vec<crate::template::Interval>) -> Self {
        BandIndex {
            width,
            bands,
            buckets: FastMap::default(),
            len: 0,
        }
    }

    /// The band holding `ẏ` interval `i` (the first such), if any.
    pub fn band_of(&self, i: crate::template::Interval) -> Option<usize> {
        self.bands.iter().position(|b| b.lo <= i.lo && i.hi <= b.hi)
    }

    fn buckets_of(&self, b: &Box3) -> std::ops::RangeInclusive<i64> {
        BoxIndex::<K>::cell(b.y.lo, self.width)..=BoxIndex::<K>::cell(b.y.hi, self.width)
    }

    /// Number of entries.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether the index is empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Adds an entry in band `band` (which must hold the box's `ẏ` extent).
    pub fn insert(&mut self, key: K, band: usize, b: Box3) {
        debug_assert!(self.bands[band].lo <= b.ydot.lo && b.ydot.hi <= self.bands[band].hi);
        for k in self.buckets_of(&b) {
            self.buckets.entry((k, band)).or_default().push((key, b));
        }
        self.len += 1;
    }

    /// Removes the entry `key` of band `band` whose box is `b` (as inserted).
    /// Returns whether it was there.
    pub fn remove(&mut self, key: K, band: usize, b: &Box3) -> bool {
        let mut found = false;
        for k in self.buckets_of(b) {
            found |= take_from(&mut self.buckets, (k, band), |(x, _)| *x == key);
        }
        if found {
            self.len -= 1;
        }
        found
    }

    /// Calls `f` for every entry whose box contains the point.
    pub fn for_each_containing(&self, z: Apex, mut f: impl FnMut(K, &Box3)) {
        let k = BoxIndex::<K>::cell(z.y, self.width);
        for (band, i) in self.bands.iter().enumerate() {
            if !i.contains(z.ydot) {
                continue;
            }
            if let Some(v) = self.buckets.get(&(k, band)) {
                for (key, b) in v {
                    if b.contains(z) {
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

    /// Removing a set at once leaves what removing its entries one by one leaves:
    /// the same answers to box queries over every bucket, and the same count.
    #[test]
    fn removing_many_at_once_equals_removing_them_one_by_one() {
        let (mut all, mut one) = (
            BoxIndex::with_ydot_buckets(0.3, 0.25),
            BoxIndex::with_ydot_buckets(0.3, 0.25),
        );
        let boxes: Vec<Box3> = (0..300)
            .map(|i| {
                let f = i as f64;
                let y0 = (f * 0.037) % 6.0;
                let v0 = -1.0 + (f * 0.13) % 1.5;
                Box3 {
                    y: Interval::new(y0, y0 + (f * 0.011) % 0.8),
                    z: Interval::new(0.0, 1.0),
                    ydot: Interval::new(v0, v0 + (f * 0.07) % 0.6),
                }
            })
            .collect();
        for (i, b) in boxes.iter().enumerate() {
            all.insert(i, *b);
            one.insert(i, *b);
        }
        let doomed = |i: usize| i.is_multiple_of(3) || (100..140).contains(&i);
        let gone: Vec<Box3> = (0..300).filter(|&i| doomed(i)).map(|i| boxes[i]).collect();
        for i in (0..300).filter(|&i| doomed(i)) {
            assert!(one.remove(i, &boxes[i]));
        }
        assert_eq!(all.remove_all(&gone, doomed), gone.len());
        assert_eq!((all.len(), one.len()), (300 - gone.len(), 300 - gone.len()));
        for q in 0..60 {
            let y = q as f64 * 0.1;
            let b = Box3 {
                y: Interval::new(y, y + 0.5),
                z: Interval::new(0.0, 1.0),
                ydot: Interval::new(-1.0, 1.0),
            };
            let (mut a, mut o) = (vec![], vec![]);
            all.for_each_intersecting(&b, |k, _| a.push(k));
            one.for_each_intersecting(&b, |k, _| o.push(k));
            a.sort();
            o.sort();
            assert!(a.iter().all(|&i| !doomed(i)));
            assert_eq!(a, o, "query {b:?}");
        }
    }

    /// The point index answers as a box index of the same points as degenerate
    /// boxes, through inserts, single and bulk removals.
    #[test]
    fn point_index_answers_as_a_box_index_of_points() {
        let point = |i: usize| {
            let f = i as f64;
            Apex::new(
                (f * 0.037) % 6.0,
                0.8 + (f * 0.05) % 0.9,
                -1.0 + (f * 0.13) % 2.5,
            )
        };
        let as_box = |p: Apex| Box3 {
            y: Interval::new(p.y, p.y),
            z: Interval::new(p.z, p.z),
            ydot: Interval::new(p.ydot, p.ydot),
        };
        let (mut pts, mut boxes) = (
            PointIndex::new(0.25, 0.5),
            BoxIndex::with_ydot_buckets(0.25, 0.5),
        );
        for i in 0..400 {
            pts.insert(i, point(i));
            boxes.insert(i, as_box(point(i)));
        }
        assert!(pts.remove(7, &point(7)) && boxes.remove(7, &as_box(point(7))));
        assert!(!pts.remove(7, &point(7)));
        let doomed = |i: usize| i.is_multiple_of(5) && i != 0;
        let gone: Vec<Apex> = (1..400).filter(|&i| doomed(i)).map(point).collect();
        let gone_boxes: Vec<Box3> = gone.iter().map(|&p| as_box(p)).collect();
        assert_eq!(pts.remove_all(&gone, doomed), gone.len());
        assert_eq!(boxes.remove_all(&gone_boxes, doomed), gone.len());
        assert_eq!(pts.len(), boxes.len());
        let unbounded = Interval::new(f64::NEG_INFINITY, f64::INFINITY);
        let queries = (0..40).map(|q| {
            let (y, v) = (q as f64 * 0.15, -1.2 + q as f64 * 0.06);
            Box3 {
                y: Interval::new(y, y + 0.7),
                z: if q % 3 == 0 {
                    unbounded
                } else {
                    Interval::new(1.0, 1.4)
                },
                ydot: if q % 4 == 0 {
                    unbounded
                } else {
                    Interval::new(v, v + 0.8)
                },
            }
        });
        let mut hits = 0;
        for q in queries {
            let (mut a, mut b) = (vec![], vec![]);
            pts.for_each_in(&q, |k, p| {
                assert!(q.contains(p));
                a.push(k);
            });
            boxes.for_each_intersecting(&q, |k, _| b.push(k));
            // The same order too: a point's bucket holds it as the box index's does.
            assert_eq!(a, b, "query {q:?}");
            hits += a.len();
        }
        assert!(hits > 200, "only {hits} hits: the queries miss the points");
    }

    #[test]
    fn band_index_finds_exactly_the_boxes_holding_a_point() {
        let bands = vec![
            Interval::new(-2.5, -1.0),
            Interval::new(-1.0, 0.0),
            Interval::new(0.0, 1.0),
            Interval::new(1.0, 2.5),
        ];
        let mut idx = BandIndex::new(0.25, bands.clone());
        let mut boxes = Vec::new();
        for i in 0..400 {
            let f = i as f64;
            let band = i % 4;
            let y0 = (f * 0.29) % 8.0;
            let b = Box3 {
                y: Interval::new(y0, y0 + 0.3 + (f * 0.13) % 0.6),
                z: Interval::new(1.0 + (f * 0.07) % 0.5, 1.6 + (f * 0.11) % 0.8),
                ydot: bands[band],
            };
            assert_eq!(idx.band_of(b.ydot), Some(band));
            idx.insert(i, band, b);
            boxes.push((band, b));
        }
        assert!(idx.remove(7, boxes[7].0, &boxes[7].1));
        assert!(!idx.remove(7, boxes[7].0, &boxes[7].1));
        let mut hits = 0;
        for q in 0..300 {
            let f = q as f64;
            // Points on band boundaries (ẏ = −1, 0, 1) included.
            let z = Apex::new(
                (f * 0.041) % 8.5,
                1.0 + (f * 0.017) % 1.5,
                -2.0 + (q % 9) as f64 * 0.5,
            );
            let mut got = vec![];
            idx.for_each_containing(z, |k, _| got.push(k));
            got.sort();
            let want: Vec<usize> = (0..400)
                .filter(|&i| i != 7 && boxes[i].1.contains(z))
                .collect();
            hits += want.len();
            assert_eq!(got, want, "point {z:?}");
        }
        assert!(hits > 100);
    }
}
