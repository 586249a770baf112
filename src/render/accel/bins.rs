//! The one bin builder of the accelerators: a counting sort of items into
//! bins (the light grid's cells, the screen bins' bands). A caller's
//! `visit` names each item's bins; it runs twice, once to count
//! (`start[b + 1] += 1`, then prefix sums give each bin's first slot) and
//! once to fill, so that items keep their visiting order within a bin.

/// Where `visit` puts an item into a bin: counting on the first pass,
/// filling on the second.
pub(super) struct BinSink<'a, T> {
    start: &'a mut [u32],
    entries: &'a mut [T],
    counting: bool,
}

impl<T> BinSink<'_, T> {
    /// Put `item` into bin `bin`.
    #[inline(always)]
    pub(super) fn put(&mut self, bin: usize, item: T) {
        if self.counting {
            self.start[bin + 1] += 1;
        } else {
            let at = &mut self.start[bin];
            self.entries[*at as usize] = item;
            *at += 1;
        }
    }
}

/// Sort what `visit` puts into `bins` bins: afterwards bin `b` holds
/// `entries[start[b]..start[b + 1]]`. The buffers are reused (`unused`
/// fills `entries` before the items land).
pub(super) fn fill_bins<T: Copy>(
    bins: usize,
    start: &mut Vec<u32>,
    entries: &mut Vec<T>,
    unused: T,
    visit: impl Fn(&mut BinSink<'_, T>),
) {
    start.clear();
    start.resize(bins + 1, 0);
    visit(&mut BinSink {
        start,
        entries: &mut [],
        counting: true,
    });
    prefix_sums(start);
    entries.clear();
    entries.resize(start[bins] as usize, unused);
    let mut cursor = start[..bins].to_vec();
    visit(&mut BinSink {
        start: &mut cursor,
        entries,
        counting: false,
    });
}

/// Counts in `start[1..]` to offsets: `start[b] = Σ` of the counts before `b`.
pub(super) fn prefix_sums(start: &mut [u32]) {
    for b in 1..start.len() {
        start[b] += start[b - 1];
    }
}

/// `entries` cut into its bins' slices (offsets `start`, one more than bins).
pub(super) fn split_bins<'a, T>(entries: &'a mut [T], start: &[u32]) -> Vec<&'a mut [T]> {
    let mut out = Vec::with_capacity(start.len().saturating_sub(1));
    let mut rest = entries;
    for w in start.windows(2) {
        let (bin, tail) = rest.split_at_mut((w[1] - w[0]) as usize);
        out.push(bin);
        rest = tail;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn items_land_in_their_bins_in_visiting_order() {
        let (mut start, mut entries) = (Vec::new(), Vec::new());
        let items = [(2, 'a'), (0, 'b'), (2, 'c'), (3, 'd'), (0, 'e')];
        fill_bins(4, &mut start, &mut entries, ' ', |sink| {
            for &(b, c) in &items {
                sink.put(b, c);
            }
        });
        assert_eq!(start, [0, 2, 2, 4, 5]);
        let bins: Vec<String> = split_bins(&mut entries, &start)
            .iter()
            .map(|b| b.iter().collect())
            .collect();
        assert_eq!(bins, ["be", "", "ac", "d"]);
    }
}
