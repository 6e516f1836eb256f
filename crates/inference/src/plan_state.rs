//! The sampler's plan: which step (if any) each element of the universe is in.
//!
//! A plan is an ordered tuple of non-empty, disjoint sets of universe elements. Stored as
//! `step_of[x]` (or [`ABSENT`]) plus the size of every step, it is cheap to copy, compare,
//! hash and edit; steps are numbered `0..K` left to right and are never empty.

use std::fmt;
use std::hash::{Hash, Hasher};

/// `step_of` value of an element that is not in the plan.
pub const ABSENT: i16 = -1;

#[derive(PartialEq, Eq)]
pub struct PlanState {
    step_of: Vec<i16>,
    sizes: Vec<u16>,
}

impl Clone for PlanState {
    fn clone(&self) -> Self {
        PlanState { step_of: self.step_of.clone(), sizes: self.sizes.clone() }
    }

    /// Reuses the buffers: every move proposes by copying the chain's plan into its scratch
    /// plan, a million times a run, and the derived `clone_from` would free and allocate both.
    fn clone_from(&mut self, source: &Self) {
        self.step_of.clone_from(&source.step_of);
        self.sizes.clone_from(&source.sizes);
    }
}

impl Hash for PlanState {
    fn hash<H: Hasher>(&self, state: &mut H) {
        // `sizes` is determined by `step_of`.
        self.step_of.hash(state);
    }
}

impl fmt::Debug for PlanState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("(")?;
        for (j, step) in self.steps().enumerate() {
            if j > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{step:?}")?;
        }
        f.write_str(")")
    }
}

impl PlanState {
    /// The empty plan over a universe of `n` elements.
    pub fn empty(n: usize) -> Self {
        PlanState { step_of: vec![ABSENT; n], sizes: Vec::new() }
    }

    /// A plan from explicit steps of element indexes (each non-empty, disjoint).
    pub fn from_steps(n: usize, steps: &[Vec<usize>]) -> Self {
        let mut p = PlanState::empty(n);
        for (j, step) in steps.iter().enumerate() {
            assert!(!step.is_empty(), "plan steps are non-empty");
            for &x in step {
                assert_eq!(p.step_of[x], ABSENT, "element {x} twice");
                p.step_of[x] = j as i16;
            }
            p.sizes.push(step.len() as u16);
        }
        p
    }

    /// Elements of the universe (in the plan or not).
    pub fn universe_len(&self) -> usize {
        self.step_of.len()
    }

    /// Grows the universe; new elements are absent.
    pub fn grow(&mut self, n: usize) {
        if n > self.step_of.len() {
            self.step_of.resize(n, ABSENT);
        }
    }

    pub fn num_steps(&self) -> usize {
        self.sizes.len()
    }

    /// Predicates in the plan.
    pub fn len(&self) -> usize {
        self.sizes.iter().map(|&s| s as usize).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.sizes.is_empty()
    }

    #[inline]
    pub fn step_of(&self, x: usize) -> Option<usize> {
        let s = self.step_of[x];
        (s >= 0).then_some(s as usize)
    }

    pub fn raw_steps(&self) -> &[i16] {
        &self.step_of
    }

    #[inline]
    pub fn size(&self, j: usize) -> usize {
        self.sizes[j] as usize
    }

    pub fn sizes(&self) -> &[u16] {
        &self.sizes
    }

    /// The elements of each step, in universe order.
    pub fn steps(&self) -> impl Iterator<Item = Vec<usize>> + '_ {
        (0..self.num_steps()).map(move |j| {
            (0..self.step_of.len()).filter(|&x| self.step_of[x] == j as i16).collect()
        })
    }

    pub fn to_steps(&self) -> Vec<Vec<usize>> {
        self.steps().collect()
    }

    /// Takes `x` out; a step left empty disappears and later steps move down.
    pub fn remove(&mut self, x: usize) {
        let j = self.step_of[x];
        debug_assert!(j >= 0, "removing an absent element");
        self.step_of[x] = ABSENT;
        let ju = j as usize;
        self.sizes[ju] -= 1;
        if self.sizes[ju] == 0 {
            self.sizes.remove(ju);
            for s in &mut self.step_of {
                if *s > j {
                    *s -= 1;
                }
            }
        }
    }

    /// Exchanges the steps of `x` and `y` (both in the plan); step sizes do not change.
    pub fn exchange(&mut self, x: usize, y: usize) {
        debug_assert!(self.step_of[x] >= 0 && self.step_of[y] >= 0);
        self.step_of.swap(x, y);
    }

    /// Puts absent `x` into existing step `j`.
    pub fn insert_into(&mut self, x: usize, j: usize) {
        debug_assert_eq!(self.step_of[x], ABSENT);
        self.step_of[x] = j as i16;
        self.sizes[j] += 1;
    }

    /// Puts absent `x` alone in a new step at position `g` (`0..=K`); later steps move up.
    pub fn insert_new(&mut self, x: usize, g: usize) {
        debug_assert_eq!(self.step_of[x], ABSENT);
        let g16 = g as i16;
        for s in &mut self.step_of {
            if *s >= g16 {
                *s += 1;
            }
        }
        self.step_of[x] = g16;
        self.sizes.insert(g, 1);
    }

    /// Exchanges steps `i` and `j`.
    pub fn swap(&mut self, i: usize, j: usize) {
        let (i16_, j16) = (i as i16, j as i16);
        for s in &mut self.step_of {
            if *s == i16_ {
                *s = j16;
            } else if *s == j16 {
                *s = i16_;
            }
        }
        self.sizes.swap(i, j);
    }

    /// Joins step `i + 1` into step `i`.
    pub fn merge(&mut self, i: usize) {
        let next = i as i16 + 1;
        for s in &mut self.step_of {
            if *s >= next {
                *s -= 1;
            }
        }
        let moved = self.sizes.remove(i + 1);
        self.sizes[i] += moved;
    }

    /// Splits step `j` into two consecutive steps: the elements for which `first` is true
    /// come first. Both parts must be non-empty.
    pub fn split(&mut self, j: usize, first: impl Fn(usize) -> bool) {
        let j16 = j as i16;
        let mut firsts = 0u16;
        for x in 0..self.step_of.len() {
            let s = self.step_of[x];
            if s > j16 {
                self.step_of[x] = s + 1;
            } else if s == j16 {
                if first(x) {
                    firsts += 1;
                } else {
                    self.step_of[x] = j16 + 1;
                }
            }
        }
        let total = self.sizes[j];
        debug_assert!(firsts > 0 && firsts < total, "both parts of a split are non-empty");
        self.sizes[j] = firsts;
        self.sizes.insert(j + 1, total - firsts);
    }

    /// Every plan over `n` elements: each subset, in each ordered partition into steps.
    /// For exact posteriors on tiny problems (n ≤ 6).
    pub fn enumerate(n: usize) -> Vec<PlanState> {
        assert!(n <= 7, "the plan space grows too fast to enumerate beyond 7 elements");
        let mut out = Vec::new();
        // Assign each element a label in 0..=n (n = absent), keep those whose used labels
        // are exactly 0..K; each such labelling is one plan.
        let mut labels = vec![0usize; n];
        loop {
            let mut used = vec![false; n];
            for &l in &labels {
                if l < n {
                    used[l] = true;
                }
            }
            let k = used.iter().take_while(|u| **u).count();
            if used.iter().skip(k).all(|u| !u) {
                let mut p = PlanState::empty(n);
                for (x, &l) in labels.iter().enumerate() {
                    if l < n {
                        p.step_of[x] = l as i16;
                    }
                }
                p.sizes = (0..k).map(|j| labels.iter().filter(|&&l| l == j).count() as u16).collect();
                out.push(p);
            }
            // next labelling (base n+1 counter)
            let mut i = 0;
            loop {
                if i == n {
                    return out;
                }
                labels[i] += 1;
                if labels[i] <= n {
                    break;
                }
                labels[i] = 0;
                i += 1;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(steps: &[&[usize]], n: usize) -> PlanState {
        PlanState::from_steps(n, &steps.iter().map(|s| s.to_vec()).collect::<Vec<_>>())
    }

    #[test]
    fn edits_keep_steps_dense_and_non_empty() {
        let mut p = plan(&[&[0, 1], &[2], &[3]], 5);
        p.remove(2);
        assert_eq!(p, plan(&[&[0, 1], &[3]], 5));
        p.insert_new(2, 0);
        assert_eq!(p, plan(&[&[2], &[0, 1], &[3]], 5));
        p.insert_into(4, 2);
        assert_eq!(p, plan(&[&[2], &[0, 1], &[3, 4]], 5));
        p.swap(0, 2);
        assert_eq!(p, plan(&[&[3, 4], &[0, 1], &[2]], 5));
        p.merge(1);
        assert_eq!(p, plan(&[&[3, 4], &[0, 1, 2]], 5));
        p.split(1, |x| x == 1);
        assert_eq!(p, plan(&[&[3, 4], &[1], &[0, 2]], 5));
        assert_eq!(p.len(), 5);
        assert_eq!(p.sizes(), &[2, 1, 2]);
    }

    #[test]
    fn enumeration_counts_ordered_partitions_of_subsets() {
        // Σ_k C(n,k)·Fubini(k): 1, 2, 6, 26, 150 for n = 0..4.
        let counts: Vec<usize> = (0..5).map(|n| PlanState::enumerate(n).len()).collect();
        assert_eq!(counts, [1, 2, 6, 26, 150]);
        let all = PlanState::enumerate(3);
        let distinct: std::collections::HashSet<_> = all.iter().cloned().collect();
        assert_eq!(distinct.len(), all.len());
    }
}
