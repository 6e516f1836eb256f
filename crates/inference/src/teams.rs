//! A second corpus generator, written apart from [`crate::corpus`] and for any mission, so
//! that a model can be shown better on conversations it was not designed around.
//!
//! Where `corpus` knows the rescue scenario (robots, crews, rooms) and imitates the seed paper's
//! tagged excerpts, this generator knows only what the mission's PDDL says: the ground actions
//! the full problem can apply (an action's first argument is its agent), the goal, and which
//! actions achieve which facts. A final plan is the goal's achievers, spread over the agents
//! able to do them, list-scheduled by the validator's step check (so every precondition — a
//! scouted zone before a dive, an inspected room before a crew — is met by an earlier step),
//! now and then (≈5%) with one action moved into the step of its enabler, as teams sometimes
//! agree on a plan that is not valid.
//!
//! The conversation follows other team habits than the paper's excerpts:
//!
//! - a first full proposal that is wrong in places (two agents' targets swapped, an action given
//!   to another agent that could do it, two of an agent's actions the other way round), then one
//!   to three revisions, each righting some of it, each said again as a walkthrough;
//! - rejections, tagged as what they mention: "not d2 to the mill";
//! - allocations in bulk, for the agents of one kind at a time (every crew at once);
//! - an agent's own route, and "meanwhile" pairs from two agents' parallel actions;
//! - a summary half-way through and, usually, one at the end — summaries drop some of the plan
//!   and say two consecutive steps as one;
//! - questions about alternatives never taken up;
//! - sessions short (a handful of utterances) and long (up to about forty).
//!
//! Each session is assigned to the train or the test split by its index ([`split_of`]).

use std::collections::BTreeMap;

use mission::{AliasUse, Mission};
use protocol::{Plan, Predicate};
use rand::seq::{IndexedRandom, SliceRandom};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;
use validator::{ActionCall, ActionId, FactId, GroundTask, Scratch};

use crate::corpus::{Session, Split};

/// Every session whose index is 0 or 1 modulo 5 is a training session, the rest test sessions:
/// 40% to fit constants on, 60% to report on, fixed by the index so that every generator, seed
/// and size gives the same split.
pub fn split_of(index: usize) -> Split {
    if index % 5 < 2 { Split::Train } else { Split::Test }
}

/// One ground action the mission can apply.
#[derive(Debug, Clone)]
struct Act {
    id: ActionId,
    agent: String,
    /// The agent's kind: the schema (robots inspect, crews treat, boats scout and pump…).
    kind: String,
    pred: Predicate,
    adds: Vec<FactId>,
}

struct World {
    ground: GroundTask,
    acts: Vec<Act>,
    goal: Vec<FactId>,
}

impl World {
    fn of(mission: &Mission) -> Result<World, String> {
        let model = mission.task().model();
        let mut ground = mission.task().ground();
        let mut acts = Vec::new();
        for schema in &model.schemas {
            let mut tuples: Vec<Vec<String>> = vec![Vec::new()];
            for p in &schema.params {
                let objects: Vec<String> = model.objects_of(&p.types).map(|o| model.objects.name(o).to_string()).collect();
                tuples = tuples.into_iter().flat_map(|t| objects.iter().map(move |o| [t.clone(), vec![o.clone()]].concat())).collect();
            }
            for args in tuples {
                let call = ActionCall::new(&schema.name, &args);
                let Ok(id) = ground.action(&call) else { continue };
                let mut adds = Vec::new();
                match &ground.ground_action(id).parts {
                    validator::ground::Parts::Instant(p) => adds.extend(&p.eff.adds),
                    validator::ground::Parts::Durative { start, end, .. } => {
                        adds.extend(&start.eff.adds);
                        adds.extend(&end.eff.adds);
                    }
                }
                let Some(agent) = args.first().cloned() else { continue };
                let pred = mission.notation(&call, &AliasUse::default());
                acts.push(Act { id, agent, kind: schema.name.clone(), pred, adds });
            }
        }
        let goal: Vec<FactId> = ground.goal_condition().literals().into_iter().filter(|&(_, positive)| positive).map(|(f, _)| f).collect();
        if acts.is_empty() || goal.is_empty() {
            return Err("the teams generator needs actions with agents and a goal of facts".into());
        }
        Ok(World { ground, acts, goal })
    }

    /// The actions that achieve `f`.
    fn achievers(&self, f: FactId) -> Vec<usize> {
        (0..self.acts.len()).filter(|&i| self.acts[i].adds.contains(&f) && !self.acts[i].adds.is_empty()).collect()
    }

    /// List-schedules `chosen` (indexes into `acts`, in priority order): each step takes every
    /// waiting action that keeps it executable. `None` if some action never fits.
    fn schedule(&self, chosen: &[usize]) -> Option<Vec<Vec<usize>>> {
        let mut scratch = Scratch::new();
        self.ground.begin(&mut scratch);
        let mut state = scratch.state().to_vec();
        let mut waiting = chosen.to_vec();
        let mut steps = Vec::new();
        while !waiting.is_empty() {
            let mut step: Vec<usize> = Vec::new();
            let mut ids: Vec<ActionId> = Vec::new();
            for &i in &waiting {
                ids.push(self.acts[i].id);
                self.ground.resume(&state, &mut scratch);
                if self.ground.advance(&ids, &mut scratch) {
                    step.push(i);
                } else {
                    ids.pop();
                }
            }
            if step.is_empty() {
                return None;
            }
            self.ground.resume(&state, &mut scratch);
            self.ground.advance(&ids, &mut scratch);
            state = scratch.state().to_vec();
            waiting.retain(|i| !step.contains(i));
            steps.push(step);
        }
        self.ground.resume(&state, &mut scratch);
        self.ground.goal_holds(&scratch).then_some(steps)
    }
}

/// Generates `n` sessions for `mission` from `seed`.
pub fn generate(mission: &Mission, n: usize, seed: u64) -> Result<Vec<Session>, String> {
    let world = World::of(mission)?;
    let mut rng = Pcg64::seed_from_u64(seed ^ 0x7465_616d_7321);
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut tries = 0;
        let session = loop {
            tries += 1;
            if let Some(s) = session(&world, &format!("teams-{:02}", i + 1), &mut rng) {
                break s;
            }
            if tries > 50 {
                return Err(format!("no valid final plan found for session {} of mission {}", i + 1, mission.name()));
            }
        };
        out.push(Session { split: split_of(i), ..session });
    }
    Ok(out)
}

/// The final plan: every goal fact's achiever, the agents' loads kept even; then scheduled.
fn final_plan(world: &World, rng: &mut Pcg64) -> Option<Vec<Vec<usize>>> {
    let mut goal = world.goal.clone();
    goal.shuffle(rng);
    let mut chosen: Vec<usize> = Vec::new();
    let mut load: BTreeMap<String, usize> = BTreeMap::new();
    for f in goal {
        if chosen.iter().any(|&i| world.acts[i].adds.contains(&f)) {
            continue;
        }
        let options = world.achievers(f);
        let least = options.iter().map(|&i| load.get(&world.acts[i].agent).copied().unwrap_or(0)).min()?;
        let fewest: Vec<usize> = options.into_iter().filter(|&i| load.get(&world.acts[i].agent).copied().unwrap_or(0) == least).collect();
        let pick = *fewest.choose(rng)?;
        *load.entry(world.acts[pick].agent.clone()).or_default() += 1;
        chosen.push(pick);
    }
    chosen.shuffle(rng);
    world.schedule(&chosen)
}

fn session(world: &World, name: &str, rng: &mut Pcg64) -> Option<Session> {
    let mut steps = final_plan(world, rng)?;
    let pred = |i: usize| world.acts[i].pred.clone();
    // Now and then the team agrees on an invalid plan: an action moved into the step before.
    let mut truth_valid = true;
    if rng.random_bool(0.05) && steps.len() > 1 {
        let from = rng.random_range(1..steps.len());
        let k = rng.random_range(0..steps[from].len());
        let a = steps[from].remove(k);
        steps[from - 1].push(a);
        steps.retain(|s| !s.is_empty());
        truth_valid = false;
    }
    let truth = Plan::new(steps.iter().map(|s| s.iter().map(|&i| pred(i)).collect()).collect());
    let in_plan: Vec<usize> = steps.iter().flatten().copied().collect();
    // Each agent's route, in order.
    let mut routes: BTreeMap<String, Vec<usize>> = BTreeMap::new();
    for s in &steps {
        for &i in s {
            routes.entry(world.acts[i].agent.clone()).or_default().push(i);
        }
    }
    // Alternatives: the same kind of action with another agent, or the same agent elsewhere.
    let alternative = |i: usize, rng: &mut Pcg64| -> Option<usize> {
        let a = &world.acts[i];
        let options: Vec<usize> = (0..world.acts.len())
            .filter(|&j| j != i && !in_plan.contains(&j))
            .filter(|&j| {
                let b = &world.acts[j];
                b.kind == a.kind && (b.agent != a.agent && b.adds == a.adds || b.agent == a.agent && b.adds != a.adds)
            })
            .collect();
        options.choose(rng).copied()
    };

    let mut utts: Vec<Vec<Vec<Predicate>>> = Vec::new();
    let walkthrough = |plan: &[Vec<usize>], keep: f64, merge: f64, rng: &mut Pcg64| -> Vec<Vec<Predicate>> {
        let mut sets: Vec<Vec<Predicate>> = Vec::new();
        let mut merged = false;
        for s in plan {
            let set: Vec<Predicate> = s.iter().filter(|_| rng.random_bool(keep)).map(|&i| pred(i)).collect();
            if set.is_empty() {
                continue;
            }
            match sets.last_mut() {
                Some(last) if !merged && rng.random_bool(merge) => {
                    last.extend(set);
                    merged = true;
                }
                _ => {
                    sets.push(set);
                    merged = false;
                }
            }
        }
        sets
    };
    let long = rng.random_bool(0.5);

    // A first proposal, wrong in places, and its revisions.
    let revisions = if long { rng.random_range(1..=3) } else { rng.random_range(0..=1) };
    let mut proposal: Vec<Vec<usize>> = steps.clone();
    let mut wrong: Vec<(usize, usize)> = Vec::new(); // (true action, what was said instead)
    for _ in 0..rng.random_range(1..=3) {
        let flat: Vec<usize> = proposal.iter().flatten().copied().collect();
        let Some(&i) = flat.choose(rng) else { break };
        if let Some(j) = alternative(i, rng) {
            for s in proposal.iter_mut() {
                for x in s.iter_mut() {
                    if *x == i {
                        *x = j;
                    }
                }
            }
            wrong.push((i, j));
        }
    }
    if proposal.len() > 2 && rng.random_bool(0.5) {
        let k = rng.random_range(0..proposal.len() - 1);
        proposal.swap(k, k + 1);
    }
    utts.push(walkthrough(&proposal, 0.9, 0.15, rng));
    for r in 0..revisions {
        // Someone objects to part of it; the corrected proposal follows.
        let fixes = (wrong.len() * (r + 1)).div_ceil(revisions).min(wrong.len());
        for &(_, said) in wrong.iter().take(fixes) {
            if rng.random_bool(0.6) {
                utts.push(vec![vec![pred(said)]]);
            }
        }
        let mut revised = steps.clone();
        for &(truth_i, said) in wrong.iter().skip(fixes) {
            for s in revised.iter_mut() {
                for x in s.iter_mut() {
                    if *x == truth_i {
                        *x = said;
                    }
                }
            }
        }
        utts.push(walkthrough(&revised, 0.8, 0.2, rng));
    }
    // Allocations in bulk, one kind of agent at a time.
    let mut kinds: Vec<String> = in_plan.iter().map(|&i| world.acts[i].kind.clone()).collect();
    kinds.sort();
    kinds.dedup();
    for kind in &kinds {
        if rng.random_bool(0.45) {
            let mut set: Vec<Predicate> = in_plan.iter().filter(|&&i| &world.acts[i].kind == kind).map(|&i| pred(i)).collect();
            set.shuffle(rng);
            utts.push(vec![set]);
        }
    }
    // Routes, meanwhile pairs, questions about alternatives.
    for route in routes.values() {
        if route.len() > 1 && rng.random_bool(if long { 0.7 } else { 0.4 }) {
            let from = if rng.random_bool(0.7) { 0 } else { rng.random_range(0..route.len() - 1) };
            utts.push(route[from..].iter().map(|&i| vec![pred(i)]).collect());
        }
    }
    for _ in 0..rng.random_range(0..=if long { 4 } else { 1 }) {
        let s = rng.random_range(0..steps.len());
        if steps[s].len() >= 2 {
            let mut pair = steps[s].clone();
            pair.shuffle(rng);
            utts.push(vec![pair[..2].iter().map(|&i| pred(i)).collect()]);
        }
    }
    for _ in 0..rng.random_range(0..=if long { 4 } else { 2 }) {
        if let Some(&i) = in_plan.choose(rng)
            && let Some(j) = alternative(i, rng)
        {
            utts.push(vec![vec![pred(j)]]);
        }
    }
    // A summary half-way, and usually one at the end.
    if long && rng.random_bool(0.6) {
        let half = steps.len().div_ceil(2);
        utts.push(walkthrough(&steps[..half], 0.75, 0.2, rng));
    }
    if rng.random_bool(0.75) {
        let keep = rng.random_range(0.7..0.95);
        utts.push(walkthrough(&steps, keep, 0.25, rng));
    }
    // Every action of the final plan is said at least once.
    let said = |utts: &Vec<Vec<Vec<Predicate>>>, p: &Predicate| utts.iter().flatten().flatten().any(|q| q == p);
    for &i in &in_plan {
        if !said(&utts, &pred(i)) {
            let at = rng.random_range(0..=utts.len());
            utts.insert(at, vec![vec![pred(i)]]);
        }
    }
    Some(Session { name: name.to_string(), dialogue: crate::corpus::dialogue_of(utts), truth, truth_valid, split: Split::Test })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mission(name: &str) -> Mission {
        Mission::load(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../missions").join(name)).unwrap()
    }

    #[test]
    fn sessions_are_reproducible_valid_as_said_and_fully_discussed() {
        for m in ["rescue", "flood"] {
            let mission = mission(m);
            let a = generate(&mission, 12, 3).unwrap();
            let b = generate(&mission, 12, 3).unwrap();
            assert_eq!(a.iter().map(|s| s.dialogue.to_string()).collect::<Vec<_>>(), b.iter().map(|s| s.dialogue.to_string()).collect::<Vec<_>>());
            let world = World::of(&mission).unwrap();
            for s in &a {
                // The truth's validity is what the session says it is.
                let steps: Vec<Vec<ActionCall>> =
                    s.truth.steps().iter().map(|st| st.iter().map(|p| mission.resolve(p).unwrap().remove(0)).collect()).collect();
                let report = world.ground.clone().validate_steps(&validator::StepPlan { steps });
                assert_eq!(report.is_valid(), s.truth_valid, "{m} {}: {}", s.name, s.truth);
                // Every action of the final plan is discussed.
                let said: Vec<&Predicate> = s.dialogue.utterances().flat_map(|u| u.steps().iter().flatten()).collect();
                for (_, p) in s.truth.actions() {
                    assert!(said.contains(&p), "{m} {}: {p} never said", s.name);
                }
            }
            assert_eq!(a.iter().filter(|s| s.split == Split::Train).count(), 6, "indexes 0, 1, 5, 6, 10, 11");
        }
    }
}
