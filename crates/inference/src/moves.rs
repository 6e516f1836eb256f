//! Proposals over plans. Each move proposes a new plan and knows its proposal probability in
//! both directions, `q(new | old)` and `q(old | new)`, summed over every way the move can
//! make the one plan from the other; the kernel ([`crate::kernel`]) only accepts or rejects.
//!
//! - [`PaperPredicate`], [`PaperSwap`]: the seed paper's moves. Pick a predicate: if it is in
//!   the plan, move it to the next step, the previous step, or out of the plan; if not, into
//!   one of the existing steps. Or swap two steps. The paper took this proposal to be
//!   symmetric; it is not at the boundaries (moving past the last step creates a step, moving
//!   a predicate out of its step may empty it), so the reverse probability is computed, and a
//!   move that cannot be undone in one step (emptying a middle step) is always rejected.
//! - [`Relocate`], [`PaperSwap`], [`MergeSplit`], [`Exchange`], [`Substitute`]: the marginal
//!   sampler's moves. `Relocate` takes a predicate out and puts it anywhere — into any step,
//!   alone in a new step at any position, or nowhere — which is symmetric; `MergeSplit` joins
//!   two adjacent steps or splits one in two; `Exchange` swaps two predicates' steps and
//!   `Substitute` puts a predicate outside the plan in place of one inside, both symmetric.

use rand::Rng;

use crate::plan_state::PlanState;

/// `ln q(new | old)` and `ln q(old | new)` of a proposal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ratio {
    pub log_forward: f64,
    pub log_reverse: f64,
}

impl Ratio {
    pub const SYMMETRIC: Ratio = Ratio { log_forward: 0.0, log_reverse: 0.0 };
}

/// A proposal distribution over plans.
pub trait Move: Send + Sync {
    fn name(&self) -> &'static str;

    /// Writes a proposed plan into `out` (whose allocation is reused) and returns its
    /// proposal probabilities, or `None` when the move does not apply (the chain stays).
    fn propose(&self, plan: &PlanState, out: &mut PlanState, rng: &mut dyn rand::RngCore) -> Option<Ratio>;

    /// Every plan the move can propose from `plan`, with its total probability (the rest of
    /// the mass stays put). For checking proposals on tiny problems.
    fn outcomes(&self, plan: &PlanState) -> Vec<(PlanState, f64)>;
}

/// Sums the probabilities of equal outcomes.
fn merge_outcomes(list: Vec<(PlanState, f64)>) -> Vec<(PlanState, f64)> {
    let mut out: Vec<(PlanState, f64)> = Vec::new();
    for (p, q) in list {
        match out.iter_mut().find(|(o, _)| *o == p) {
            Some((_, total)) => *total += q,
            None => out.push((p, q)),
        }
    }
    out
}

// ---- the paper's moves ----

thread_local! {
    /// A plan to try candidate moves in, so proposing allocates nothing once warm.
    static SCRATCH: std::cell::RefCell<PlanState> = std::cell::RefCell::new(PlanState::empty(0));
}

/// The paper's predicate move.
#[derive(Debug, Clone, Copy, Default)]
pub struct PaperPredicate;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Shift {
    Next,
    Prev,
    Remove,
}

impl PaperPredicate {
    /// The plan after one predicate move of `x`, written into `p`.
    fn shift_into(plan: &PlanState, x: usize, shift: Shift, p: &mut PlanState) {
        let i = plan.step_of(x).expect("x is in the plan");
        let alone = plan.size(i) == 1;
        let last = plan.num_steps() - 1;
        p.clone_from(plan);
        p.remove(x);
        match shift {
            Shift::Remove => {}
            Shift::Next if i == last => {
                let k = p.num_steps();
                p.insert_new(x, k);
            }
            // Step i vanished if x was alone, so the next step is now at index i.
            Shift::Next => p.insert_into(x, if alone { i } else { i + 1 }),
            Shift::Prev if i == 0 => p.insert_new(x, 0),
            Shift::Prev => p.insert_into(x, i - 1),
        }
    }

    fn apply_shift(plan: &PlanState, x: usize, shift: Shift) -> PlanState {
        let mut p = plan.clone();
        Self::shift_into(plan, x, shift, &mut p);
        p
    }

    /// Every outcome of moving `x`, each with its probability.
    fn outcomes_of(plan: &PlanState, x: usize) -> Vec<(PlanState, f64)> {
        let n = plan.universe_len() as f64;
        match plan.step_of(x) {
            Some(_) => [Shift::Next, Shift::Prev, Shift::Remove]
                .into_iter()
                .map(|s| (Self::apply_shift(plan, x, s), 1.0 / (3.0 * n)))
                .collect(),
            None => {
                let k = plan.num_steps();
                (0..k)
                    .map(|j| {
                        let mut p = plan.clone();
                        p.insert_into(x, j);
                        (p, 1.0 / (n * k as f64))
                    })
                    .collect()
            }
        }
    }

    /// Elements whose moves might also turn `a` into `b` when a move of `x` does: `x` and
    /// the predicates alone in a step next to `x`'s, in either plan (two singleton steps
    /// merged can be merged from either side).
    fn candidates(a: &PlanState, b: &PlanState, x: usize) -> Vec<usize> {
        let mut out = vec![x];
        for p in [a, b] {
            let Some(sx) = p.step_of(x) else { continue };
            for y in 0..p.universe_len() {
                if y == x || out.contains(&y) {
                    continue;
                }
                if let Some(sy) = p.step_of(y)
                    && (p.size(sy) == 1 && sy.abs_diff(sx) <= 1 || sy == sx && p.size(sx) == 2) {
                        out.push(y);
                    }
            }
        }
        out
    }

    /// `q(to | from)`, summed over the moves of the candidate elements (`tmp` is scratch).
    fn probability(from: &PlanState, to: &PlanState, candidates: &[usize], tmp: &mut PlanState) -> f64 {
        let n = from.universe_len() as f64;
        let mut total = 0.0;
        for &c in candidates {
            match from.step_of(c) {
                Some(_) => {
                    for shift in [Shift::Next, Shift::Prev, Shift::Remove] {
                        Self::shift_into(from, c, shift, tmp);
                        if tmp == to {
                            total += 1.0 / (3.0 * n);
                        }
                    }
                }
                None => {
                    // Only an insertion into the step `c` holds in `to` can make `to`.
                    if let Some(j) = to.step_of(c)
                        && j < from.num_steps() {
                            tmp.clone_from(from);
                            tmp.insert_into(c, j);
                            if tmp == to {
                                total += 1.0 / (n * from.num_steps() as f64);
                            }
                        }
                }
            }
        }
        total
    }
}

impl Move for PaperPredicate {
    fn name(&self) -> &'static str {
        "paper-predicate"
    }

    fn propose(&self, plan: &PlanState, out: &mut PlanState, rng: &mut dyn rand::RngCore) -> Option<Ratio> {
        let n = plan.universe_len();
        if n == 0 {
            return None;
        }
        let x = rng.random_range(0..n);
        match plan.step_of(x) {
            Some(_) => {
                let shift = [Shift::Next, Shift::Prev, Shift::Remove][rng.random_range(0..3)];
                Self::shift_into(plan, x, shift, out);
            }
            None => {
                let k = plan.num_steps();
                if k == 0 {
                    return None;
                }
                out.clone_from(plan);
                out.insert_into(x, rng.random_range(0..k));
            }
        }
        if out == plan {
            return None; // x alone in the last step moved "next": nothing changes
        }
        let candidates = Self::candidates(plan, out, x);
        let (forward, reverse) = SCRATCH.with_borrow_mut(|tmp| {
            (Self::probability(plan, out, &candidates, tmp), Self::probability(out, plan, &candidates, tmp))
        });
        Some(Ratio { log_forward: forward.ln(), log_reverse: reverse.ln() })
    }

    fn outcomes(&self, plan: &PlanState) -> Vec<(PlanState, f64)> {
        let all = (0..plan.universe_len()).flat_map(|x| Self::outcomes_of(plan, x)).filter(|(p, _)| p != plan);
        merge_outcomes(all.collect())
    }
}

/// The paper's step swap: two steps chosen uniformly exchange places. Symmetric.
#[derive(Debug, Clone, Copy, Default)]
pub struct PaperSwap;

impl Move for PaperSwap {
    fn name(&self) -> &'static str {
        "swap"
    }

    fn propose(&self, plan: &PlanState, out: &mut PlanState, rng: &mut dyn rand::RngCore) -> Option<Ratio> {
        let k = plan.num_steps();
        if k < 2 {
            return None;
        }
        let (i, j) = distinct_pair(k, rng);
        out.clone_from(plan);
        out.swap(i, j);
        Some(Ratio::SYMMETRIC)
    }

    fn outcomes(&self, plan: &PlanState) -> Vec<(PlanState, f64)> {
        let k = plan.num_steps();
        let mut out = Vec::new();
        for i in 0..k {
            for j in i + 1..k {
                let mut p = plan.clone();
                p.swap(i, j);
                out.push((p, 2.0 / (k * (k - 1)) as f64));
            }
        }
        out
    }
}


// ---- the marginal sampler's moves ----

/// Takes one predicate out of the plan and puts it back anywhere: into any of the `K'`
/// remaining steps, alone in a new step at any of the `K' + 1` positions, or nowhere — each of
/// the `2K' + 2` placements equally likely. Undoing it is the same kind of move from the same
/// reduced plan, so the proposal is symmetric.
#[derive(Debug, Clone, Copy, Default)]
pub struct Relocate;

impl Relocate {
    fn placements(plan: &PlanState, x: usize) -> Vec<PlanState> {
        let mut base = plan.clone();
        if base.step_of(x).is_some() {
            base.remove(x);
        }
        let k = base.num_steps();
        let mut out = Vec::with_capacity(2 * k + 2);
        for j in 0..k {
            let mut p = base.clone();
            p.insert_into(x, j);
            out.push(p);
        }
        for g in 0..=k {
            let mut p = base.clone();
            p.insert_new(x, g);
            out.push(p);
        }
        out.push(base);
        out
    }
}

impl Move for Relocate {
    fn name(&self) -> &'static str {
        "relocate"
    }

    fn propose(&self, plan: &PlanState, out: &mut PlanState, rng: &mut dyn rand::RngCore) -> Option<Ratio> {
        let n = plan.universe_len();
        if n == 0 {
            return None;
        }
        let x = rng.random_range(0..n);
        out.clone_from(plan);
        if out.step_of(x).is_some() {
            out.remove(x);
        }
        let k = out.num_steps();
        let choice = rng.random_range(0..2 * k + 2);
        if choice < k {
            out.insert_into(x, choice);
        } else if choice < 2 * k + 1 {
            out.insert_new(x, choice - k);
        }
        if out == plan {
            return None;
        }
        Some(Ratio::SYMMETRIC)
    }

    fn outcomes(&self, plan: &PlanState) -> Vec<(PlanState, f64)> {
        let n = plan.universe_len() as f64;
        let all = (0..plan.universe_len()).flat_map(|x| {
            let options = Self::placements(plan, x);
            let q = 1.0 / (n * options.len() as f64);
            options.into_iter().map(move |p| (p, q))
        });
        merge_outcomes(all.filter(|(p, _)| p != plan).collect())
    }
}

/// With probability ½ joins two adjacent steps (chosen uniformly), else splits a uniformly
/// chosen step into two consecutive non-empty parts (the ordered bipartition uniform among
/// the `2^m − 2`).
#[derive(Debug, Clone, Copy, Default)]
pub struct MergeSplit;

impl MergeSplit {
    /// `ln` of the probability of splitting into exactly one given bipartition of a step of
    /// `m` elements in a plan of `k` steps.
    fn log_split(k: usize, m: usize) -> f64 {
        0.5f64.ln() - (k as f64).ln() - ((2f64).powi(m as i32) - 2.0).ln()
    }

    fn log_merge(k: usize) -> f64 {
        0.5f64.ln() - ((k - 1) as f64).ln()
    }
}

impl Move for MergeSplit {
    fn name(&self) -> &'static str {
        "merge-split"
    }

    fn propose(&self, plan: &PlanState, out: &mut PlanState, rng: &mut dyn rand::RngCore) -> Option<Ratio> {
        let k = plan.num_steps();
        if rng.random_bool(0.5) {
            if k < 2 {
                return None;
            }
            let i = rng.random_range(0..k - 1);
            let m = plan.size(i) + plan.size(i + 1);
            out.clone_from(plan);
            out.merge(i);
            Some(Ratio { log_forward: Self::log_merge(k), log_reverse: Self::log_split(k - 1, m) })
        } else {
            if k == 0 {
                return None;
            }
            let j = rng.random_range(0..k);
            let m = plan.size(j);
            if m < 2 {
                return None;
            }
            let members: Vec<usize> = (0..plan.universe_len()).filter(|&x| plan.step_of(x) == Some(j)).collect();
            // A uniform non-trivial ordered bipartition: uniform subsets, rejecting the two
            // trivial ones.
            let first = loop {
                let bits: Vec<bool> = (0..m).map(|_| rng.random_bool(0.5)).collect();
                let ones = bits.iter().filter(|b| **b).count();
                if ones > 0 && ones < m {
                    break bits;
                }
            };
            out.clone_from(plan);
            out.split(j, |x| members.iter().position(|&y| y == x).is_some_and(|i| first[i]));
            Some(Ratio { log_forward: Self::log_split(k, m), log_reverse: Self::log_merge(k + 1) })
        }
    }

    fn outcomes(&self, plan: &PlanState) -> Vec<(PlanState, f64)> {
        let k = plan.num_steps();
        let mut out = Vec::new();
        if k >= 2 {
            for i in 0..k - 1 {
                let mut p = plan.clone();
                p.merge(i);
                out.push((p, Self::log_merge(k).exp()));
            }
        }
        for j in 0..k {
            let members: Vec<usize> = (0..plan.universe_len()).filter(|&x| plan.step_of(x) == Some(j)).collect();
            let m = members.len();
            if m < 2 {
                continue;
            }
            for mask in 1..(1u32 << m) - 1 {
                let mut p = plan.clone();
                p.split(j, |x| members.iter().position(|&y| y == x).is_some_and(|i| mask & (1 << i) != 0));
                out.push((p, Self::log_split(k, m).exp()));
            }
        }
        merge_outcomes(out)
    }
}

/// Two predicates of the plan in different steps exchange their steps (the rooms of two agents
/// swapped, an agent's two tasks put the other way round). The pair is uniform among the
/// `T(T−1)/2` pairs of the plan's `T` predicates (a pair in one step stays); the reverse is the
/// same pair from a plan with the same `T`, so the proposal is symmetric.
#[derive(Debug, Clone, Copy, Default)]
pub struct Exchange;

impl Move for Exchange {
    fn name(&self) -> &'static str {
        "exchange"
    }

    fn propose(&self, plan: &PlanState, out: &mut PlanState, rng: &mut dyn rand::RngCore) -> Option<Ratio> {
        let t = plan.len();
        if t < 2 {
            return None;
        }
        let (a, b) = distinct_pair(t, rng);
        let (x, y) = (nth_inside(plan, a), nth_inside(plan, b));
        let (sx, sy) = (plan.step_of(x)?, plan.step_of(y)?);
        if sx == sy {
            return None;
        }
        out.clone_from(plan);
        out.exchange(x, y);
        Some(Ratio::SYMMETRIC)
    }

    fn outcomes(&self, plan: &PlanState) -> Vec<(PlanState, f64)> {
        let inside: Vec<usize> = (0..plan.universe_len()).filter(|&x| plan.step_of(x).is_some()).collect();
        let t = inside.len();
        let mut out = Vec::new();
        for (i, &x) in inside.iter().enumerate() {
            for &y in &inside[i + 1..] {
                let (sx, sy) = (plan.step_of(x).unwrap(), plan.step_of(y).unwrap());
                if sx != sy {
                    let mut p = plan.clone();
                    p.exchange(x, y);
                    out.push((p, 2.0 / (t * (t - 1)) as f64));
                }
            }
        }
        out
    }
}

/// A predicate of the plan replaced, at its step, by one outside it (another robot for the room,
/// the other crew for the patient): the alternatives a team discusses and drops. `x` uniform
/// among the plan's `T` predicates, `y` among the `N − T` others; the reverse picks `y` and `x`
/// from a plan with the same `T`, so the proposal is symmetric.
#[derive(Debug, Clone, Copy, Default)]
pub struct Substitute;

impl Move for Substitute {
    fn name(&self) -> &'static str {
        "substitute"
    }

    fn propose(&self, plan: &PlanState, out: &mut PlanState, rng: &mut dyn rand::RngCore) -> Option<Ratio> {
        let (n, t) = (plan.universe_len(), plan.len());
        if t == 0 || t == n {
            return None;
        }
        let x = nth_inside(plan, rng.random_range(0..t));
        let y = nth_outside(plan, rng.random_range(0..n - t));
        let s = plan.step_of(x)?;
        out.clone_from(plan);
        out.insert_into(y, s);
        out.remove(x);
        Some(Ratio::SYMMETRIC)
    }

    fn outcomes(&self, plan: &PlanState) -> Vec<(PlanState, f64)> {
        let (n, t) = (plan.universe_len(), plan.len());
        let mut out = Vec::new();
        if t == 0 || t == n {
            return out;
        }
        for x in (0..n).filter(|&x| plan.step_of(x).is_some()) {
            for y in (0..n).filter(|&y| plan.step_of(y).is_none()) {
                let mut p = plan.clone();
                p.insert_into(y, plan.step_of(x).unwrap());
                p.remove(x);
                out.push((p, 1.0 / (t * (n - t)) as f64));
            }
        }
        out
    }
}

/// The `i`-th element (in universe order) of the plan.
/// Two distinct indices below `n` (at least 2), the ordered pair uniform.
fn distinct_pair(n: usize, rng: &mut dyn rand::RngCore) -> (usize, usize) {
    let a = rng.random_range(0..n);
    let b = rng.random_range(0..n - 1);
    (a, if b >= a { b + 1 } else { b })
}

fn nth_inside(plan: &PlanState, i: usize) -> usize {
    (0..plan.universe_len()).filter(|&x| plan.step_of(x).is_some()).nth(i).expect("i < the plan's size")
}

/// The `i`-th element (in universe order) outside the plan.
fn nth_outside(plan: &PlanState, i: usize) -> usize {
    (0..plan.universe_len()).filter(|&x| plan.step_of(x).is_none()).nth(i).expect("i < the elements outside")
}

/// A move chosen at random, with fixed weights, from several; each step of the chain is an
/// MH step of the chosen move, so the mixture keeps every move's stationary distribution.
pub struct MoveMix {
    moves: Vec<(Box<dyn Move>, f64)>,
    total: f64,
}

impl MoveMix {
    pub fn new(moves: Vec<(Box<dyn Move>, f64)>) -> Self {
        let total = moves.iter().map(|m| m.1).sum();
        MoveMix { moves, total }
    }

    /// The paper's proposal: a predicate move, or (one time in five) a swap of two steps.
    pub fn paper() -> Self {
        MoveMix::new(vec![(Box::new(PaperPredicate), 0.8), (Box::new(PaperSwap), 0.2)])
    }

    /// The marginal sampler's first proposal, without the exchange and substitution moves.
    pub fn classic() -> Self {
        MoveMix::new(vec![(Box::new(Relocate), 0.6), (Box::new(PaperSwap), 0.15), (Box::new(MergeSplit), 0.25)])
    }

    /// The marginal sampler's proposal.
    pub fn marginal() -> Self {
        MoveMix::new(vec![
            (Box::new(Relocate), 0.5),
            (Box::new(PaperSwap), 0.1),
            (Box::new(MergeSplit), 0.2),
            (Box::new(Exchange), 0.1),
            (Box::new(Substitute), 0.1),
        ])
    }

    pub fn choose(&self, rng: &mut impl Rng) -> &dyn Move {
        let mut u = rng.random::<f64>() * self.total;
        for (m, w) in &self.moves {
            if u < *w {
                return m.as_ref();
            }
            u -= w;
        }
        self.moves.last().expect("a mix has moves").0.as_ref()
    }

    pub fn moves(&self) -> impl Iterator<Item = (&dyn Move, f64)> {
        self.moves.iter().map(|(m, w)| (m.as_ref(), *w / self.total))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// For every plan of a small universe and every proposal a move makes from it, the
    /// probabilities the move reports must be the enumerated ones: `q(new | old)` summed over
    /// every way to make `new`, and `q(old | new)` likewise from `new`.
    fn check_reverse_probabilities(m: &dyn Move, n: usize) {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(1);
        for plan in PlanState::enumerate(n) {
            let outcomes = m.outcomes(&plan);
            let total: f64 = outcomes.iter().map(|o| o.1).sum();
            assert!(total <= 1.0 + 1e-12, "{} from {plan:?}: mass {total}", m.name());
            let mut new = plan.clone();
            for _ in 0..40 {
                let Some(p) = m.propose(&plan, &mut new, &mut rng) else { continue };
                let fwd = outcomes.iter().find(|o| o.0 == new).map(|o| o.1).unwrap_or(0.0);
                let rev = m.outcomes(&new).iter().find(|o| o.0 == plan).map(|o| o.1).unwrap_or(0.0);
                assert!(fwd > 0.0, "{}: proposed {new:?} from {plan:?}, not an outcome", m.name());
                // The kernel uses ln q(old|new) − ln q(new|old): that must be the
                // enumerated ratio (and −∞ exactly when no move leads back).
                let reported = p.log_reverse - p.log_forward;
                let truth = rev.ln() - fwd.ln();
                let agree = (reported == f64::NEG_INFINITY && rev == 0.0) || (reported - truth).abs() < 1e-9;
                assert!(agree, "{} {plan:?} -> {new:?}: reported ratio {reported}, enumerated {truth}", m.name());
            }
        }
    }

    #[test]
    fn every_move_reports_its_true_reverse_probability() {
        for n in 1..=4 {
            check_reverse_probabilities(&PaperPredicate, n);
            check_reverse_probabilities(&PaperSwap, n);
            check_reverse_probabilities(&Relocate, n);
            check_reverse_probabilities(&MergeSplit, n);
            check_reverse_probabilities(&Exchange, n);
            check_reverse_probabilities(&Substitute, n);
        }
    }

    #[test]
    fn emptying_a_middle_step_cannot_be_undone_by_the_paper_moves() {
        // ({0}, {1}, {2}, {3}) → 1 moved next joins {2}: no single paper move re-creates {1}
        // between {0} and {2}, so the reverse probability is 0 and the kernel must reject.
        let a = PlanState::from_steps(4, &[vec![0], vec![1], vec![2], vec![3]]);
        let b = PlanState::from_steps(4, &[vec![0], vec![1, 2], vec![3]]);
        let candidates = PaperPredicate::candidates(&a, &b, 1);
        let mut tmp = a.clone();
        assert!(PaperPredicate::probability(&a, &b, &candidates, &mut tmp) > 0.0);
        assert_eq!(PaperPredicate::probability(&b, &a, &candidates, &mut tmp), 0.0);
    }
}
