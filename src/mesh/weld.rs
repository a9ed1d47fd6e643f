//! Vertex welding: positions with bit-identical coordinates (`+0.0` and `−0.0` equal) become
//! one vertex, numbered in order of first appearance.
//!
//! One pass over the positions with a flat open-addressing table of vertex numbers (linear
//! probing, load ≤ ½, keys compared against the vertices' own coordinate bits): each position is
//! looked up once and a new vertex is appended when it is not found, so the numbering is the
//! order of first appearance whatever the hash — deterministic, with no general-purpose hash map
//! and no per-vertex allocation. The value kept for a vertex is that of its first appearance, so
//! a `−0.0` read first stays `−0.0`.
//!
//! A radix-partitioned parallel weld (scatter into cache-sized partitions, group each in
//! parallel) was built and measured first: on the 2-core machine this project is benchmarked on
//! (the cores behave like one) it took 0.85–1.0 s for 15.7M STL corners against this table's
//! time (README, import), because it touches about 2.5× more fresh memory, and a fresh page costs
//! more here than a cache miss.

use rayon::prelude::*;

/// A position's coordinates as raw bits, compared with `−0.0 == +0.0`.
pub(crate) trait WeldKey: Copy + Default {
    /// The same bits with every `−0.0` made `+0.0`.
    fn canonical(self) -> Self;
    /// Equality of the canonical forms.
    fn same(self, other: Self) -> bool;
    /// A 64-bit hash of the canonical form.
    fn hash(self) -> u64;
}

/// Multiplicative hashing (Knuth; the constant is 2^64/φ): the top bits of the product mix
/// every input bit, so tables index with the top bits.
const K: u64 = 0x9e37_79b9_7f4a_7c15;

impl WeldKey for [u32; 3] {
    fn canonical(self) -> Self {
        self.map(|b| if b == 0x8000_0000 { 0 } else { b })
    }
    fn same(self, other: Self) -> bool {
        self.canonical() == other.canonical()
    }
    fn hash(self) -> u64 {
        let [a, b, c] = self.canonical();
        let h = (u64::from(a) | u64::from(b) << 32).wrapping_mul(K);
        (h.rotate_left(29) ^ u64::from(c)).wrapping_mul(K)
    }
}

impl WeldKey for [u64; 3] {
    fn canonical(self) -> Self {
        self.map(|b| if b == 1 << 63 { 0 } else { b })
    }
    fn same(self, other: Self) -> bool {
        self.canonical() == other.canonical()
    }
    fn hash(self) -> u64 {
        let [a, b, c] = self.canonical();
        let h = (a.wrapping_mul(K).rotate_left(29) ^ b).wrapping_mul(K);
        (h.rotate_left(29) ^ c).wrapping_mul(K)
    }
}

/// The welding table: vertex keys in order of first appearance and a slot array of their
/// numbers.
pub(crate) struct Welder<K> {
    /// Vertex numbers, `u32::MAX` for an empty slot; a power-of-two length.
    slots: Vec<u32>,
    /// Each vertex's key (raw bits of its first appearance).
    pub keys: Vec<K>,
    /// Recently used vertices (key, number) by hash (see [`Welder::ids`]); number `u32::MAX`
    /// when empty.
    recent: Vec<(K, u32)>,
}

impl<K: WeldKey> Welder<K> {
    /// A table sized for about `expected` distinct vertices (it grows as needed).
    pub fn new(expected: usize) -> Self {
        let size = (2 * expected).max(16).next_power_of_two();
        Self {
            slots: vec![u32::MAX; size],
            keys: Vec::with_capacity(expected),
            recent: Vec::new(),
        }
    }

    /// The home slot of a hash: its top bits.
    #[inline]
    fn slot(&self, h: u64) -> usize {
        (h >> (64 - self.slots.len().trailing_zeros())) as usize
    }

    /// The vertex number of `k`, appending a new vertex when it has not been seen.
    #[inline]
    pub fn id(&mut self, k: K) -> u32 {
        let mask = self.slots.len() - 1;
        let mut s = self.slot(k.hash());
        loop {
            let v = self.slots[s];
            if v == u32::MAX {
                let id = self.keys.len() as u32;
                self.slots[s] = id;
                self.keys.push(k);
                if 2 * self.keys.len() > self.slots.len() {
                    self.grow();
                }
                return id;
            }
            if self.keys[v as usize].same(k) {
                return v;
            }
            s = (s + 1) & mask;
        }
    }

    /// The vertex numbers of `keys`, into `out`: [`Welder::id`] for each, in order. A mesh file
    /// uses a vertex again soon after its first use (its neighbouring triangles come close
    /// together), so a small direct-mapped cache of recent vertices (in L2) answers most
    /// lookups; the rest have their slots prefetched a batch at a time, so that their cache
    /// misses overlap.
    pub fn ids(&mut self, keys: &[K], out: &mut [u32]) {
        const RECENT: usize = 1 << 14;
        if self.recent.is_empty() {
            self.recent = vec![(K::default(), u32::MAX); RECENT];
        }
        // The recent cache indexes with the bits below the table's.
        let slot = |h: u64| (h >> 20) as usize & (RECENT - 1);
        for (ks, os) in keys.chunks(64).zip(out.chunks_mut(64)) {
            let mut hashes = [0u64; 64];
            for (k, h) in ks.iter().zip(hashes.iter_mut()) {
                *h = k.hash();
                let (rk, r) = self.recent[slot(*h)];
                if r == u32::MAX || !rk.same(*k) {
                    prefetch(&self.slots[self.slot(*h)]);
                }
            }
            for ((k, o), h) in ks.iter().zip(os.iter_mut()).zip(hashes) {
                let e = &mut self.recent[slot(h)];
                *o = if e.1 != u32::MAX && e.0.same(*k) {
                    e.1
                } else {
                    let id = self.id(*k);
                    self.recent[slot(h)] = (*k, id);
                    id
                };
            }
        }
    }

    /// The vertex numbers of `keys`, appended to `out`, exactly as [`Welder::ids`] would give
    /// them, computed in parallel: the keys are split into parts welded each with its own small
    /// table (in cache), and the parts' vertices — in their first-appearance order — are then
    /// looked up in this table in part order, which numbers new vertices in the order a single
    /// pass would.
    pub fn extend_ids(&mut self, keys: &[K], out: &mut Vec<u32>)
    where
        K: Send + Sync,
    {
        let parts = 2 * rayon::current_num_threads();
        if keys.len() < 8192 || parts <= 2 {
            let n = out.len();
            out.resize(n + keys.len(), 0);
            self.ids(keys, &mut out[n..]);
            return;
        }
        let locals: Vec<(Welder<K>, Vec<u32>)> = keys
            .par_chunks(keys.len().div_ceil(parts))
            .map(|ks| {
                let mut w = Welder::new(ks.len() / 4);
                let mut ids = vec![0; ks.len()];
                w.ids(ks, &mut ids);
                (w, ids)
            })
            .collect();
        for (w, ids) in locals {
            let mut global = vec![0; w.keys.len()];
            self.ids(&w.keys, &mut global);
            out.extend(ids.iter().map(|&l| global[l as usize]));
        }
    }

    /// Doubles the slot array and re-inserts every vertex.
    fn grow(&mut self) {
        let size = 2 * self.slots.len();
        let mask = size - 1;
        self.slots = vec![u32::MAX; size];
        for (id, k) in self.keys.iter().enumerate() {
            let mut s = self.slot(k.hash());
            while self.slots[s] != u32::MAX {
                s = (s + 1) & mask;
            }
            self.slots[s] = id as u32;
        }
    }
}

/// Asks the CPU to bring the cache line of `x` in (a hint; nothing on other targets).
#[inline(always)]
fn prefetch<T>(x: &T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch is a hint that never faults and has no visible effect.
    unsafe {
        std::arch::x86_64::_mm_prefetch(
            (x as *const T).cast::<i8>(),
            std::arch::x86_64::_MM_HINT_T0,
        );
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = x;
}

/// The class of each position (classes numbered in order of first appearance) and the number
/// of classes.
pub(crate) fn classes<K: WeldKey>(keys: impl ExactSizeIterator<Item = K>) -> (Vec<u32>, usize) {
    let mut w = Welder::new(keys.len());
    let class = keys.map(|k| w.id(k)).collect();
    (class, w.keys.len())
}

/// Numbers the `classes` (of the positions; `n` of them) in the order the `corners` (indices
/// into the positions) first use them, rewriting `corners` to vertex numbers. Returns, for each
/// vertex, the position index of its first use (whose value the vertex keeps).
pub(crate) fn number_by_first_use(class: &[u32], n: usize, corners: &mut [u32]) -> Vec<u32> {
    let mut id = vec![u32::MAX; n];
    let mut order = Vec::with_capacity(n);
    for c in corners.iter_mut() {
        let k = class[*c as usize] as usize;
        if id[k] == u32::MAX {
            id[k] = order.len() as u32;
            order.push(*c);
        }
        *c = id[k];
    }
    order
}

/// The raw bits of a position, as the welding key.
pub(crate) fn key64(p: glam::DVec3) -> [u64; 3] {
    p.to_array().map(f64::to_bits)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_a_hash_map_weld_with_signed_zeros() {
        // 300k keys over 5000 values with ±0 mixed in: the table grows several times.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut rnd = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let values: Vec<[u32; 3]> = (0..5000)
            .map(|_| [rnd() as u32 % 7, rnd() as u32, rnd() as u32 % 3].map(|v| v * 0x0100_0000))
            .collect();
        let keys: Vec<[u32; 3]> = (0..300_000)
            .map(|_| {
                let mut k = values[rnd() as usize % values.len()];
                for c in &mut k {
                    if *c == 0 && rnd() % 2 == 0 {
                        *c = 0x8000_0000;
                    }
                }
                k
            })
            .collect();
        // The reference: a standard hash map over canonical keys, first appearance wins.
        let mut map = std::collections::HashMap::new();
        let mut first = Vec::new();
        let expected: Vec<u32> = keys
            .iter()
            .map(|k| {
                let n = map.len() as u32;
                *map.entry(k.canonical()).or_insert_with(|| {
                    first.push(*k);
                    n
                })
            })
            .collect();
        let mut w = Welder::new(10);
        let got: Vec<u32> = keys.iter().map(|&k| w.id(k)).collect();
        assert_eq!(got, expected);
        // Each vertex keeps its first appearance's raw bits (a −0.0 read first stays −0.0).
        assert_eq!(w.keys, first);
        assert!(first.iter().flatten().any(|&b| b == 0x8000_0000));
    }

    #[test]
    fn first_use_order_follows_the_corners() {
        // Positions 0 and 3 are equal; corners use 2, then 3, then 0, then 1.
        let (class, n) = classes([[1u32, 2, 3], [4, 5, 6], [7, 8, 9], [1, 2, 3]].into_iter());
        assert_eq!((class.clone(), n), (vec![0, 1, 2, 0], 3));
        let mut corners = vec![2, 3, 0, 1, 3];
        let order = number_by_first_use(&class, n, &mut corners);
        assert_eq!(corners, vec![0, 1, 1, 2, 1]);
        assert_eq!(order, vec![2, 3, 1]);
    }
}
