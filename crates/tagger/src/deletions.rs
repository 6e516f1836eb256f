//! Finding the words a misspelt word may be, without comparing it with every word.
//!
//! The symmetric-deletion scheme of SymSpell: two words within `k` edits of each other —
//! optimal string alignment, a swap of two letters being one edit — always leave a common
//! string when at most `k` letters are deleted from each (a replaced letter is deleted from
//! both, an added one from one, a swap by deleting one of its two letters from each). So each
//! word is indexed by what is left of it with up to its allowed number of letters deleted, and a
//! line's word is compared only with the words it shares one of those with. The strings are kept
//! as hashes: a collision only adds a candidate, which the edit distance then turns down.

use rustc_hash::FxHashMap;

#[derive(Debug, Clone, Default)]
pub(crate) struct DeletionIndex {
    by_deletion: FxHashMap<u64, Vec<usize>>,
    /// One bit per value of a hash's low bits, set for each indexed deletion: nearly every
    /// deletion of a word the vocabulary does not hold is turned down by one bit, in a table
    /// small enough to stay in cache, before the map is asked.
    seen: Vec<u64>,
    /// Each indexed word's length in letters and the edits it may be misspelt by, by id.
    entries: FxHashMap<usize, (usize, usize)>,
    /// The most edits allowed any word of each length.
    most_by_len: FxHashMap<usize, usize>,
}

impl DeletionIndex {
    /// Indexes word `id`, which may be misspelt by up to `allowed` edits (two at most).
    pub(crate) fn insert(&mut self, id: usize, word: &str, allowed: usize) {
        assert!(allowed <= 2, "the index deletes at most two letters");
        let n = word.chars().count();
        self.entries.insert(id, (n, allowed));
        let most = self.most_by_len.entry(n).or_default();
        *most = (*most).max(allowed);
        let mut hashes = Vec::new();
        deletions(word, n, allowed, |h| hashes.push(h));
        hashes.sort_unstable();
        hashes.dedup();
        if self.seen.is_empty() {
            self.seen = vec![0; SEEN_BITS / 64];
        }
        for h in hashes {
            let bit = h as usize % SEEN_BITS;
            self.seen[bit / 64] |= 1 << (bit % 64);
            self.by_deletion.entry(h).or_default().push(id);
        }
    }

    /// The words `word` may be a misspelling of — those it shares a deletion with, of a length
    /// within their allowed edits of its own — each with the edits it is allowed, by length
    /// and then id. Whether each is one is for the edit distance to say.
    pub(crate) fn candidates(&self, word: &str) -> Vec<(usize, usize)> {
        let n = word.chars().count();
        // Within `a` edits of an indexed word of `m` letters, `word` leaves a string both share
        // with `d` of its letters deleted and `d + m − n` of the other's, each at most `a`. So
        // `d` deletions are worth looking up only if some length has a word that allows them:
        // a word under eight letters needs no second deletion, since only words of eight or
        // more allow two edits and none of them is within two deletions of a shorter word's.
        let most = (0..=2usize).rev().find(|&d| {
            (n.saturating_sub(d)..=n - d.min(n) + 2).any(|m| self.most_by_len.get(&m).is_some_and(|&a| d <= a && d + m >= n && d + m - n <= a))
        });
        let Some(most) = most else { return Vec::new() };
        // Looked up as they are made: a line's every unknown word comes here, so nothing is
        // allocated unless a candidate is found.
        let mut found: Vec<(usize, usize, usize)> = Vec::new();
        deletions(word, n, most, |h| {
            let bit = h as usize % SEEN_BITS;
            if self.seen[bit / 64] & (1 << (bit % 64)) == 0 {
                return;
            }
            for &id in self.by_deletion.get(&h).map(Vec::as_slice).unwrap_or(&[]) {
                let (m, allowed) = self.entries[&id];
                if n.abs_diff(m) <= allowed {
                    found.push((m, id, allowed));
                }
            }
        });
        found.sort_unstable();
        found.dedup();
        found.into_iter().map(|(_, id, allowed)| (id, allowed)).collect()
    }
}

/// The bits of [`DeletionIndex::seen`]: 32 KiB, a few times the deletions a mission's words
/// and the cues leave.
const SEEN_BITS: usize = 1 << 18;

/// Calls `f` with the hash of `word` (of `n` letters) with up to `most` (at most two) of its
/// letters deleted, the word itself included.
///
/// A word's hash is `Σ_k c_k·B^k` over its letters (wrapping), so each deletion's is a sum of
/// precomputed prefix and suffix sums, with the letters after a deleted one shifted down a
/// power: `O(1)` a deletion instead of a pass over the word, and a long word has dozens.
fn deletions(word: &str, n: usize, most: usize, mut f: impl FnMut(u64)) {
    const B: u64 = 0x9E37_79B9_7F4A_7C15; // odd, so every power is invertible
    thread_local! {
        /// The sums below, kept between calls: a line's every unknown word comes here twice.
        static SUMS: std::cell::RefCell<Sums> = std::cell::RefCell::default();
    }
    SUMS.with_borrow_mut(|sums| {
        let Sums { letters, prefix, powers, shifted } = sums;
        letters.clear();
        letters.extend(word.chars().map(|c| u64::from(c) + 1));
        // prefix[i] = Σ_{k<i} c_k·B^k; shifted[s][i] = Σ_{k≥i} c_k·B^(k−1−s), s = 0, 1.
        prefix.clear();
        prefix.push(0);
        powers.clear();
        let mut power = 1u64;
        for (k, &c) in letters.iter().enumerate() {
            powers.push(power);
            prefix.push(prefix[k].wrapping_add(c.wrapping_mul(power)));
            power = power.wrapping_mul(B);
        }
        for (s, sums) in shifted.iter_mut().enumerate() {
            sums.clear();
            sums.resize(n + 1, 0);
            for k in (0..n).rev() {
                // B^(k−1−s), for k > s; the letters it is used for always are.
                let p = if k > s { powers[k - 1 - s] } else { 0 };
                sums[k] = sums[k + 1].wrapping_add(letters[k].wrapping_mul(p));
            }
        }
        let (prefix, shifted) = (&*prefix, &*shifted);
        // The length is part of the key, and a final mix spreads the bits the map's buckets use.
        let key = |h: u64, len: usize| {
            let x = (h ^ (len as u64).wrapping_mul(0xD6E8_FEB8_6659_FD93)).wrapping_mul(0xFF51_AFD7_ED55_8CCD);
            x ^ (x >> 32)
        };
        f(key(prefix[n], n));
        for i in 0..n {
            if most >= 1 {
                f(key(prefix[i].wrapping_add(shifted[0][i + 1]), n - 1));
            }
            if most >= 2 {
                for j in i + 1..n {
                    let between = shifted[0][i + 1].wrapping_sub(shifted[0][j]);
                    f(key(prefix[i].wrapping_add(between).wrapping_add(shifted[1][j + 1]), n - 2));
                }
            }
        }
    });
}

/// [`deletions`]' buffers.
#[derive(Default)]
struct Sums {
    letters: Vec<u64>,
    prefix: Vec<u64>,
    powers: Vec<u64>,
    shifted: [Vec<u64>; 2],
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Each deletion's hash is the hash of the word with those letters removed.
    #[test]
    fn a_deletions_hash_is_the_hash_of_what_is_left() {
        let whole = |w: &str| {
            let mut out = Vec::new();
            deletions(w, w.chars().count(), 0, |h| out.push(h));
            out[0]
        };
        for word in ["mechanic", "blu", "a", "robot", "evacuation", "médic"] {
            let c: Vec<char> = word.chars().collect();
            let n = c.len();
            let mut expected = vec![whole(word)];
            for i in 0..n {
                let one: String = c.iter().enumerate().filter(|&(k, _)| k != i).map(|(_, &x)| x).collect();
                expected.push(whole(&one));
                for j in i + 1..n {
                    let two: String = c.iter().enumerate().filter(|&(k, _)| k != i && k != j).map(|(_, &x)| x).collect();
                    expected.push(whole(&two));
                }
            }
            let mut got = Vec::new();
            deletions(word, n, 2, |h| got.push(h));
            assert_eq!(got, expected, "{word}");
        }
    }
}
