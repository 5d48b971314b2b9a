//! Order statistics for the tables and benchmarks.

/// The `q`-quantile (0 ≤ q ≤ 1) by nearest rank on the sorted values; NaN when empty.
/// Sorts `v` in place (total order, so NaNs sort last).
pub fn quantile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize]
}

/// The sum of no values, as `Iterator::sum` gives it: a running sum started from this
/// adds its values in the same order and gives the same bits as `sum()` over them.
pub fn empty_sum() -> f64 {
    std::iter::empty::<f64>().sum()
}

/// Values kept in memory before a sorted run of them goes to a temporary file (512 KiB;
/// a result set keeps about fifteen at once).
pub const SPILL_CHUNK: usize = 1 << 16;

/// Values whose order statistics are needed, in bounded memory whatever their count: up
/// to [`SPILL_CHUNK`] in memory, the rest as sorted runs in unlinked temporary files,
/// merged on reading. The order statistics are exactly those of [`quantile`] over all of
/// them (the same total order, the same nearest rank).
#[derive(Debug, Default)]
pub struct Spill {
    buf: Vec<f64>,
    runs: Vec<std::fs::File>,
    len: usize,
}

/// What [`Spill::summarise`] reads off the sorted values.
#[derive(Clone, Debug, PartialEq)]
pub struct Sorted {
    /// The requested quantiles, in order (NaN when there are no values).
    pub quantiles: Vec<f64>,
    /// The smallest value (NaN when there are none).
    pub first: f64,
    /// The values summed in sorted order (as `sum()` over the sorted slice).
    pub sum: f64,
    /// How many.
    pub len: usize,
}

impl Spill {
    /// No values yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// How many values were pushed.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether none was pushed.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Adds a value.
    pub fn push(&mut self, v: f64) -> std::io::Result<()> {
        self.buf.push(v);
        self.len += 1;
        if self.buf.len() >= SPILL_CHUNK {
            self.spill()?;
        }
        Ok(())
    }

    fn spill(&mut self) -> std::io::Result<()> {
        use std::io::Write;
        self.buf.sort_by(f64::total_cmp);
        let mut f = unlinked_temp()?;
        {
            let mut w = std::io::BufWriter::new(&mut f);
            for v in &self.buf {
                w.write_all(&v.to_le_bytes())?;
            }
            w.flush()?;
        }
        self.runs.push(f);
        self.buf.clear();
        Ok(())
    }

    /// The quantiles `qs` (nearest rank, as [`quantile`]), the first value and the sum in
    /// sorted order, in one merge over the values.
    pub fn summarise(&mut self, qs: &[f64]) -> std::io::Result<Sorted> {
        let n = self.len;
        let ranks: Vec<usize> = qs
            .iter()
            .map(|q| ((n.max(1) - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize)
            .collect();
        let mut out = Sorted {
            quantiles: vec![f64::NAN; qs.len()],
            first: f64::NAN,
            sum: empty_sum(),
            len: n,
        };
        let mut k = 0usize;
        self.for_each_sorted(|v| {
            if k == 0 {
                out.first = v;
            }
            for (slot, &r) in out.quantiles.iter_mut().zip(&ranks) {
                if r == k {
                    *slot = v;
                }
            }
            out.sum += v;
            k += 1;
        })?;
        Ok(out)
    }

    /// How many values are below `x` (one merge over them).
    pub fn count_below(&mut self, x: f64) -> std::io::Result<usize> {
        let mut n = 0;
        self.for_each_sorted(|v| n += (v < x) as usize)?;
        Ok(n)
    }

    /// Calls `f` with every value in ascending total order.
    fn for_each_sorted(&mut self, mut f: impl FnMut(f64)) -> std::io::Result<()> {
        use std::cmp::Reverse;
        use std::io::{Read, Seek};
        self.buf.sort_by(f64::total_cmp);
        if self.runs.is_empty() {
            self.buf.iter().for_each(|&v| f(v));
            return Ok(());
        }
        let mut readers = Vec::with_capacity(self.runs.len());
        for r in &mut self.runs {
            r.rewind()?;
            readers.push(std::io::BufReader::new(&*r));
        }
        let next = |r: &mut std::io::BufReader<&std::fs::File>| -> std::io::Result<Option<f64>> {
            let mut b = [0u8; 8];
            match r.read_exact(&mut b) {
                Ok(()) => Ok(Some(f64::from_le_bytes(b))),
                Err(e) if e.kind() == std::io::ErrorKind::UnexpectedEof => Ok(None),
                Err(e) => Err(e),
            }
        };
        // A min-heap of (value, source); the in-memory chunk is the last source.
        let mem = readers.len();
        let mut heap = std::collections::BinaryHeap::new();
        for (i, r) in readers.iter_mut().enumerate() {
            if let Some(v) = next(r)? {
                heap.push(Reverse((Total(v), i)));
            }
        }
        let mut at = 0usize;
        if let Some(&v) = self.buf.first() {
            heap.push(Reverse((Total(v), mem)));
            at = 1;
        }
        while let Some(Reverse((Total(v), i))) = heap.pop() {
            f(v);
            let more = if i == mem {
                let v = self.buf.get(at).copied();
                at += 1;
                v
            } else {
                next(&mut readers[i])?
            };
            if let Some(v) = more {
                heap.push(Reverse((Total(v), i)));
            }
        }
        Ok(())
    }
}

/// An f64 ordered by `total_cmp`, for the merge heap.
#[derive(Clone, Copy, Debug)]
struct Total(f64);

impl PartialEq for Total {
    fn eq(&self, o: &Self) -> bool {
        self.0.total_cmp(&o.0).is_eq()
    }
}
impl Eq for Total {}
impl PartialOrd for Total {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Total {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}

/// A temporary file that no path names (removed as soon as it is created, so nothing is
/// left behind however the process ends).
fn unlinked_temp() -> std::io::Result<std::fs::File> {
    use std::sync::atomic::{AtomicU64, Ordering};
    static NEXT: AtomicU64 = AtomicU64::new(0);
    let path = std::env::temp_dir().join(format!(
        "smoothpath-spill-{}-{}",
        std::process::id(),
        NEXT.fetch_add(1, Ordering::Relaxed)
    ));
    let f = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create_new(true)
        .open(&path)?;
    std::fs::remove_file(&path)?;
    Ok(f)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_rank() {
        let mut v = vec![5.0, 1.0, 3.0, 2.0, 4.0];
        assert_eq!(quantile(&mut v, 0.0), 1.0);
        assert_eq!(quantile(&mut v, 0.5), 3.0);
        assert_eq!(quantile(&mut v, 1.0), 5.0);
        assert!(quantile(&mut [], 0.5).is_nan());
    }

    #[test]
    fn spilled_order_statistics_equal_the_in_memory_ones() {
        // More than two chunks, with ties, negatives and a NaN: the same quantiles, first
        // value and sorted sum as quantile() over one sorted vector.
        let n = 2 * SPILL_CHUNK + 1234;
        let mut rng = crate::rng::Rng::new(7, 0);
        let mut all: Vec<f64> = (0..n)
            .map(|k| {
                if k % 97 == 0 {
                    0.25
                } else {
                    rng.uniform(-1.0, 3.0)
                }
            })
            .collect();
        all[5] = f64::NAN;
        let mut s = Spill::new();
        for &v in &all {
            s.push(v).unwrap();
        }
        let qs = [0.0, 0.05, 0.5, 0.9, 1.0];
        let got = s.summarise(&qs).unwrap();
        all.sort_by(f64::total_cmp);
        for (q, g) in qs.iter().zip(&got.quantiles) {
            assert_eq!(g.to_bits(), quantile(&mut all, *q).to_bits(), "q {q}");
        }
        assert_eq!(got.first.to_bits(), all[0].to_bits());
        let want: f64 = all.iter().sum();
        assert_eq!(got.sum.to_bits(), want.to_bits());
        let mut empty = Spill::new();
        let e = empty.summarise(&[0.5]).unwrap();
        assert!(e.quantiles[0].is_nan() && e.first.is_nan() && e.len == 0);
        let below = all.iter().filter(|&&v| v < 0.25).count();
        assert_eq!(s.count_below(0.25).unwrap(), below);
    }
}
