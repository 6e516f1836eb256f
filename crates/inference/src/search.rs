//! Finding the posterior's mode. The chains sample; this module climbs.
//!
//! The plan a user is given is the MAP plan, so a search failure — the true plan scoring higher
//! under the model than what is returned — is a plan the user never sees. Chains find the
//! region of the mode but not always its top: a plan one exchange away can be better and
//! never proposed in the chain's last few thousand steps. [`climb`] takes a plan and climbs:
//! it scores every plan one move away — each element moved to every placement (the
//! [`Relocate`](crate::moves::Relocate) neighbourhood), two steps swapped, two adjacent steps
//! merged, a step moved elsewhere, two elements' steps exchanged, an element replaced by one
//! outside the plan at its step, an agent's whole sequence shifted by a step, and each
//! ordered utterance's order laid out as stated ([`stated_orders`]) — takes the best, and
//! repeats until no neighbour is better. Deterministic, no random choice: the same
//! plan in gives the same plan out.
//!
//! [`dialogue_starts`] builds plans from the dialogue itself — its longest utterance laid out
//! step by step, and every mentioned element ordered by where the talk puts it, and where no
//! schedule prior acts each of those compacted ([`Model::compaction`]) — as starting points for
//! chains and for the climb, alongside random ones.

use crate::model::{LikelihoodBuf, Model, PlanChecker};
use crate::plan_state::PlanState;

/// Climbs from `start` to a plan no single move improves; returns it, its log posterior, and
/// whether the climb reached the top (no neighbour better) within `max_rounds` improvements
/// (each round scores the whole neighbourhood), or stopped at the cap. Adds the likelihoods it
/// computed to `work` (the unit of a sampler's budget: one per MH step). A capped climb
/// continues by climbing from where it stopped: the climb is a function of the plan alone, so
/// in pieces it ends where it would have in one.
pub fn climb(
    model: &Model,
    checker: &mut PlanChecker,
    buf: &mut LikelihoodBuf,
    start: &PlanState,
    max_rounds: usize,
    work: &mut u64,
) -> (PlanState, f64, bool) {
    let groups = agent_groups(model);
    // With a schedule prior, one move that reorders an agent's route leaves the tasks that
    // hung on it late or invalid; the route's reorderings are tried rescheduled as a whole.
    let rescheduling = model.schedule().is_some();
    let mut current = start.clone();
    current.grow(model.universe_len());
    let mut current_lp = score(model, checker, buf, &current);
    let mut candidates = Vec::new();
    let bonus = model.log_prior(true).max(model.log_prior(false));
    for _ in 0..max_rounds {
        candidates.clear();
        neighbours(&current, &groups, &mut candidates);
        stated_orders(model, &current, &mut candidates);
        if rescheduling {
            route_neighbours(model, &current, &groups, checker, &mut candidates);
        }
        checker.set_current(&current);
        let mut best: Option<(usize, f64)> = None;
        for (i, n) in candidates.iter().enumerate() {
            if n.is_empty() {
                continue;
            }
            let lik = model.log_marginal(n, buf);
            *work += 1;
            let bar = best.map_or(current_lp, |b| b.1);
            // Not better even if valid: no need to ask the validator.
            if lik + bonus <= bar + IMPROVEMENT {
                continue;
            }
            let lp = model.log_prior(checker.check_proposal(&current, n)) + lik;
            if lp > bar + IMPROVEMENT {
                best = Some((i, lp));
            }
        }
        match best {
            Some((i, lp)) => {
                current = candidates.swap_remove(i);
                current_lp = lp;
            }
            None => return (current, current_lp, true),
        }
    }
    (current, current_lp, false)
}

/// Iterated local search from `from` (a plan no single move improves, with its log posterior):
/// `kicks` times, the best plan so far is shaken by `strength` random moves and climbed again,
/// and kept if the climb ends higher. Escapes a local top that one move cannot leave — two
/// crews' routes each half a step off, say — for a few more climbs.
pub fn kick_and_climb(
    model: &Model,
    checker: &mut PlanChecker,
    buf: &mut LikelihoodBuf,
    from: (PlanState, f64),
    kicks: usize,
    strength: usize,
    rng: &mut impl rand::Rng,
    work: &mut u64,
) -> (PlanState, f64) {
    let mix = crate::moves::MoveMix::marginal();
    let mut best = from;
    let mut shaken = best.0.clone();
    let mut next = best.0.clone();
    for _ in 0..kicks {
        shaken.clone_from(&best.0);
        for _ in 0..strength {
            if mix.choose(rng).propose(&shaken, &mut next, rng).is_some() && !next.is_empty() {
                std::mem::swap(&mut shaken, &mut next);
            }
        }
        let (plan, lp, _) = climb(model, checker, buf, &shaken, MAX_ROUNDS, work);
        if lp > best.1 + IMPROVEMENT {
            best = (plan, lp);
        }
    }
    best
}

/// Improvements one climb may make (each scores a whole neighbourhood): enough to cross a plan
/// of the sizes teams discuss from a dialogue-built start.
pub const MAX_ROUNDS: usize = 200;

/// How much better a neighbour must be to count (so that rounding never makes the climb cycle).
const IMPROVEMENT: f64 = 1e-9;

fn score(model: &Model, checker: &mut PlanChecker, buf: &mut LikelihoodBuf, plan: &PlanState) -> f64 {
    if plan.is_empty() {
        return f64::NEG_INFINITY;
    }
    model.log_posterior(plan, checker, buf)
}

/// The universe's elements grouped by the agent they name (an action's first argument), for the
/// block shift; groups of one are left out (a relocation moves those already).
pub fn agent_groups(model: &Model) -> Vec<Vec<usize>> {
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for x in 0..model.universe_len() {
        let Some(a) = model.agent_of(x) else { continue };
        if a >= groups.len() {
            groups.resize_with(a + 1, Vec::new);
        }
        groups[a].push(x);
    }
    groups.into_iter().filter(|g| g.len() > 1).collect()
}

/// Every plan one move away from `plan` (some may repeat; `plan` itself is not among them).
pub fn neighbours(plan: &PlanState, groups: &[Vec<usize>], out: &mut Vec<PlanState>) {
    let n = plan.universe_len();
    let k = plan.num_steps();
    // Each element, out of the plan and into every placement (Relocate's neighbourhood).
    for x in 0..n {
        let mut base = plan.clone();
        if base.step_of(x).is_some() {
            base.remove(x);
        }
        let kb = base.num_steps();
        for j in 0..kb {
            let mut p = base.clone();
            p.insert_into(x, j);
            push_new(out, plan, p);
        }
        for g in 0..=kb {
            let mut p = base.clone();
            p.insert_new(x, g);
            push_new(out, plan, p);
        }
        push_new(out, plan, base);
    }
    // Two steps swapped; a step moved to another position; two adjacent steps merged.
    for i in 0..k {
        for j in i + 1..k {
            let mut p = plan.clone();
            p.swap(i, j);
            out.push(p);
        }
        for j in 0..k {
            if j != i && j != i + 1 {
                out.push(move_step(plan, i, j));
            }
        }
        if i + 1 < k {
            let mut p = plan.clone();
            p.merge(i);
            out.push(p);
        }
    }
    // Two elements in different steps exchange steps; an element replaced by one outside the
    // plan, at its step.
    let inside: Vec<usize> = (0..n).filter(|&x| plan.step_of(x).is_some()).collect();
    let outside: Vec<usize> = (0..n).filter(|&x| plan.step_of(x).is_none()).collect();
    for (a, &x) in inside.iter().enumerate() {
        for &y in &inside[a + 1..] {
            let (sx, sy) = (plan.step_of(x).unwrap(), plan.step_of(y).unwrap());
            if sx != sy {
                out.push(exchange(plan, x, y));
            }
        }
        for &y in &outside {
            out.push(substitute(plan, x, y));
        }
    }
    // An agent's whole sequence one step later or earlier.
    for g in groups {
        for later in [true, false] {
            if let Some(p) = shift_group(plan, g, later) {
                push_new(out, plan, p);
            }
        }
    }
}

/// Plans in which one utterance's order holds as stated: for each utterance of two sets or
/// more whose mentions each name one element, all in the plan, the elements of each set are
/// taken out and put together at one step, the sets' steps in the utterance's order — each
/// set at the earliest step one of its elements held, or the latest, and at least one step
/// after the set before it. The rest of the plan stays where it was. A single move does not
/// get there: a summary ("the robots clear H and A, then G and C while the crews go in")
/// that the plan misses in three places is worth nothing until all three are mended.
pub fn stated_orders(model: &Model, plan: &PlanState, out: &mut Vec<PlanState>) {
    let n = plan.universe_len();
    'utterances: for obs in model.observations() {
        if obs.levels.len() < 2 {
            continue;
        }
        let mut sets: Vec<Vec<usize>> = Vec::with_capacity(obs.levels.len());
        for level in &obs.levels {
            let mut set = Vec::with_capacity(level.len());
            for m in level {
                match m.elements.as_slice() {
                    [x] if plan.step_of(*x as usize).is_some() => set.push(*x as usize),
                    _ => continue 'utterances,
                }
            }
            sets.push(set);
        }
        // An element named in two sets cannot keep both.
        let mut all: Vec<usize> = sets.iter().flatten().copied().collect();
        all.sort_unstable();
        if all.windows(2).any(|w| w[0] == w[1]) {
            continue;
        }
        for latest in [false, true] {
            // Emptied steps stay until the end, so that the plan's step numbers still hold.
            let mut steps = plan.to_steps();
            for step in &mut steps {
                step.retain(|x| all.binary_search(x).is_err());
            }
            let mut floor = 0usize;
            for set in &sets {
                let held = set.iter().map(|&x| plan.step_of(x).expect("in the plan"));
                let a = if latest { held.max() } else { held.min() }.expect("a set is not empty").max(floor);
                if a >= steps.len() {
                    steps.resize_with(a + 1, Vec::new);
                }
                steps[a].extend_from_slice(set);
                floor = a + 1;
            }
            steps.retain(|s| !s.is_empty());
            push_new(out, plan, PlanState::from_steps(n, &steps));
        }
    }
}

/// Plans with one agent's route reordered — two of its tasks exchanged, or one moved to
/// another place in the route — and then every task rescheduled as early as the validator
/// allows ([`PlanChecker::repair`]: list scheduling in the new order), so that the crews that
/// waited on a robot's inspection follow it to its new place; and the plan itself so
/// rescheduled. The schedule prior's neighbourhood: under it a plan whose tasks all start as
/// early as they can is a local top that no single element's move leaves.
pub fn route_neighbours(model: &Model, plan: &PlanState, groups: &[Vec<usize>], checker: &mut PlanChecker, out: &mut Vec<PlanState>) {
    // Without a domain to schedule by, the shared objects say what may wait for what.
    let mut reschedule = |p: &PlanState| match model.schedule().and_then(|s| s.compact(p)) {
        Some(compact) => Some(compact),
        None => checker.repair(p, &[]),
    };
    if let Some(p) = reschedule(plan) {
        push_new(out, plan, p);
    }
    let steps = plan.to_steps();
    for g in groups {
        let mut route: Vec<(usize, usize)> = g.iter().filter_map(|&x| plan.step_of(x).map(|s| (s, x))).collect();
        route.sort_unstable();
        let tasks: Vec<usize> = route.iter().map(|&(_, x)| x).collect();
        let m = tasks.len();
        let mut orders = Vec::new();
        for i in 0..m {
            for j in i + 1..m {
                let mut order = tasks.clone();
                order.swap(i, j);
                orders.push(order);
            }
            for j in 0..m {
                if j + 1 < i || j > i + 1 {
                    let mut order = tasks.clone();
                    let x = order.remove(i);
                    order.insert(j, x);
                    orders.push(order);
                }
            }
        }
        for order in orders {
            // The route's k-th step now holds the new order's k-th task.
            let mut moved = steps.clone();
            for step in &mut moved {
                step.retain(|y| !tasks.contains(y));
            }
            for (&(s, _), &x) in route.iter().zip(&order) {
                moved[s].push(x);
            }
            let p = PlanState::from_steps(plan.universe_len(), &moved);
            if let Some(r) = reschedule(&p) {
                push_new(out, plan, r);
            }
        }
    }
}

fn push_new(out: &mut Vec<PlanState>, plan: &PlanState, p: PlanState) {
    if p != *plan {
        out.push(p);
    }
}

/// Step `i` taken out and put back so that it lands at index `j` of the result.
pub fn move_step(plan: &PlanState, i: usize, j: usize) -> PlanState {
    let mut steps = plan.to_steps();
    let s = steps.remove(i);
    steps.insert(j.min(steps.len()), s);
    PlanState::from_steps(plan.universe_len(), &steps)
}

/// `x` and `y` (both in the plan) exchange steps.
pub fn exchange(plan: &PlanState, x: usize, y: usize) -> PlanState {
    let mut p = plan.clone();
    p.exchange(x, y);
    p
}

/// `x` (in the plan) replaced by `y` (outside it) at `x`'s step.
pub fn substitute(plan: &PlanState, x: usize, y: usize) -> PlanState {
    let mut p = plan.clone();
    let s = p.step_of(x).unwrap();
    // Insert first so that a step holding only `x` never empties.
    p.insert_into(y, s);
    p.remove(x);
    p
}

/// The group's elements in the plan each moved one step later (into the next step, or a new
/// last step) or earlier (into the previous, or a new first step); `None` if none is in it.
fn shift_group(plan: &PlanState, group: &[usize], later: bool) -> Option<PlanState> {
    let members: Vec<(usize, usize)> = group.iter().filter_map(|&x| plan.step_of(x).map(|s| (x, s))).collect();
    if members.is_empty() {
        return None;
    }
    let k = plan.num_steps();
    // Room for one new step at either end, then drop the empty ones.
    let mut steps: Vec<Vec<usize>> = vec![Vec::new(); k + 2];
    for (j, step) in plan.to_steps().into_iter().enumerate() {
        steps[j + 1] = step.into_iter().filter(|x| !group.contains(x)).collect();
    }
    for (x, s) in members {
        let to = if later { s + 2 } else { s };
        steps[to].push(x);
    }
    let steps: Vec<Vec<usize>> = steps.into_iter().filter(|s| !s.is_empty()).collect();
    Some(PlanState::from_steps(plan.universe_len(), &steps))
}

/// Adds to `plans` each of them compacted ([`Model::compaction`]: every task one step after the
/// latest earlier one it shares an agent or an object with) where that is a new plan; nothing
/// where a schedule prior acts. A plan strung out over many steps is often a top no single move
/// leaves, and the same tasks laid out in parallel are worth climbing from too.
pub fn add_compacted(model: &Model, plans: &mut Vec<PlanState>) {
    if let Some(compaction) = model.compaction() {
        let compacted: Vec<PlanState> = plans.iter().filter_map(|p| compaction.compact(p)).filter(|c| !plans.contains(c)).collect();
        plans.extend(compacted);
    }
}

/// Plans built from the dialogue, to start chains and climbs from: the utterance with the most
/// sets laid out as steps (a walkthrough, usually), and every mentioned element placed by where
/// the talk puts it relative to the rest (wildcards take their first grounding not already
/// used); where no schedule prior acts, each of those compacted by what its tasks share; then
/// each repaired into a valid plan ([`PlanChecker::repair`]) where it can be, so that some
/// chains start among the plans the prior favours.
pub fn dialogue_starts(model: &Model) -> Vec<PlanState> {
    let n = model.universe_len();
    let mut out = Vec::new();
    let longest = model.observations().iter().max_by_key(|o| (o.levels.len(), o.len()));
    if let Some(obs) = longest {
        let mut used = vec![false; n];
        let mut steps = Vec::new();
        for level in &obs.levels {
            let mut step = Vec::new();
            for m in level {
                if let Some(&x) = m.elements.iter().find(|&&x| !used[x as usize]) {
                    used[x as usize] = true;
                    step.push(x as usize);
                }
            }
            if !step.is_empty() {
                steps.push(step);
            }
        }
        if !steps.is_empty() {
            out.push(PlanState::from_steps(n, &steps));
        }
    }
    // Mean relative position of each concrete mention: its set's index over the utterance's
    // sets, in [0, 1]; elements said only in one-set utterances sit at the middle.
    let mut sum = vec![0.0; n];
    let mut count = vec![0.0; n];
    for obs in model.observations() {
        let k = obs.levels.len();
        for (r, level) in obs.levels.iter().enumerate() {
            let at = if k == 1 { 0.5 } else { r as f64 / (k - 1) as f64 };
            for m in level {
                if let [x] = m.elements.as_slice() {
                    sum[*x as usize] += at;
                    count[*x as usize] += 1.0;
                }
            }
        }
    }
    let mut placed: Vec<(usize, f64)> = (0..n).filter(|&x| count[x] > 0.0).map(|x| (x, sum[x] / count[x])).collect();
    let by_mentions = {
        let mut xs: Vec<usize> = (0..n).collect();
        xs.sort_by(|&a, &b| count[b].total_cmp(&count[a]).then(a.cmp(&b)));
        xs
    };
    placed.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    if !placed.is_empty() {
        // Elements within a tenth of each other's position share a step.
        let mut steps: Vec<Vec<usize>> = Vec::new();
        let mut last = f64::NEG_INFINITY;
        for (x, at) in placed {
            match steps.last_mut() {
                Some(s) if at - last < 0.1 => s.push(x),
                _ => steps.push(vec![x]),
            }
            last = at;
        }
        out.push(PlanState::from_steps(n, &steps));
    }
    // Where no schedule prior acts, each also compacted by what its tasks share: the two above
    // are strung out (one set, or one mean position, per step), the plans teams make are not.
    add_compacted(model, &mut out);
    // Each repaired into a valid plan where the validator can make one (the elements it needs
    // beyond the start's, most-mentioned first).
    // The valid ones come first: they are the chains' starts ([`crate::sampler::Starts`]).
    let mut checker = PlanChecker::new(model);
    let mut starts: Vec<PlanState> = Vec::new();
    for p in out.iter().filter_map(|p| checker.repair(p, &by_mentions)) {
        if !starts.contains(&p) {
            starts.push(p);
        }
    }
    for p in out {
        if !starts.contains(&p) {
            starts.push(p);
        }
    }
    starts
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan(steps: &[&[usize]], n: usize) -> PlanState {
        PlanState::from_steps(n, &steps.iter().map(|s| s.to_vec()).collect::<Vec<_>>())
    }

    #[test]
    fn block_edits_keep_plans_well_formed() {
        let p = plan(&[&[0, 1], &[2], &[3]], 6);
        assert_eq!(move_step(&p, 0, 2), plan(&[&[2], &[3], &[0, 1]], 6));
        assert_eq!(move_step(&p, 2, 0), plan(&[&[3], &[0, 1], &[2]], 6));
        assert_eq!(exchange(&p, 1, 3), plan(&[&[0, 3], &[2], &[1]], 6));
        assert_eq!(substitute(&p, 2, 5), plan(&[&[0, 1], &[5], &[3]], 6));
        // 0 and 3 one step later: 0 joins {2}, 3 gets a new last step; {1} stays first.
        assert_eq!(shift_group(&p, &[0, 3], true), Some(plan(&[&[1], &[2, 0], &[3]], 6)));
        assert_eq!(shift_group(&p, &[0, 3], false), Some(plan(&[&[0], &[1], &[2, 3]], 6)));
        assert_eq!(shift_group(&p, &[4, 5], true), None);
    }

    /// Where no schedule prior acts, the dialogue's starts include their layout compacted by
    /// what the tasks share, beside the strung-out one the talk's positions give.
    #[test]
    fn dialogue_starts_include_the_compacted_layout_where_no_schedule_prior_acts() {
        use crate::model::{Params, Prior};
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../missions/rescue");
        let mission = std::sync::Arc::new(mission::Mission::load(root).expect("the rescue mission"));
        let model_under = |prior: Prior| {
            let mut model = Model::new(mission.clone(), prior, Params::mixture());
            for u in ["({ST(rr,A)}, {ST(rr,B)}, {ST(br,C)})", "({ST(br,C)}, {ST(br,D)})"] {
                model.add_utterance(&u.parse().expect("an utterance")).expect("it resolves");
            }
            model
        };
        let model = model_under(Prior::Uniform);
        let plan = |text: &str| model.from_plan(&text.parse().expect("a plan")).expect("in the universe");
        let starts = dialogue_starts(&model);
        // By the talk's positions: rr,A first, rr,B and br,C halfway, br,D last.
        assert!(starts.contains(&plan("({ST(rr,A)}, {ST(rr,B), ST(br,C)}, {ST(br,D)})")), "{starts:?}");
        // Each robot's route from the first step, the two side by side.
        assert!(starts.contains(&plan("({ST(rr,A), ST(br,C)}, {ST(rr,B), ST(br,D)})")), "{starts:?}");
        // Under the specification the schedule prior acts, and reschedules by the validator.
        assert!(model_under(Prior::Pddl(mission.task().clone())).compaction().is_none());
    }

    #[test]
    fn the_neighbourhood_holds_every_relocation() {
        // Every plan Relocate can propose is a neighbour (the climb never misses a move the
        // chains could make).
        use crate::moves::{Move, Relocate};
        for p in PlanState::enumerate(4) {
            let mut out = Vec::new();
            neighbours(&p, &[], &mut out);
            for (q, _) in Relocate.outcomes(&p) {
                assert!(out.contains(&q), "{q:?} from {p:?}");
            }
            assert!(!out.contains(&p));
        }
    }
}
