//! Executing actions one at a time against a fact state, for simulators: the same ground
//! actions and facts as validation, without a plan's timeline.

use crate::engine::{ActionId, EventKind, Scratch, part};
use crate::ground::{FactId, GCond, Parts};
use crate::task::GroundTask;

/// A state of the world: one bit per fact.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FactState(Vec<u64>);

impl FactState {
    pub fn holds(&self, f: FactId) -> bool {
        Scratch::test(&self.0, f)
    }

    fn set(&mut self, f: FactId, on: bool) {
        let i = f.index();
        if self.0.len() <= i / 64 {
            self.0.resize(i / 64 + 1, 0);
        }
        if on {
            self.0[i / 64] |= 1 << (i % 64);
        } else {
            self.0[i / 64] &= !(1 << (i % 64));
        }
    }
}

/// Which instant of an action.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Moment {
    Start,
    End,
}

impl GroundTask {
    /// The problem's initial state.
    pub fn initial_state(&self) -> FactState {
        let mut s = Scratch::new();
        self.begin(&mut s);
        FactState(s.state().to_vec())
    }

    fn kind(&self, a: ActionId, m: Moment) -> EventKind {
        match (&self.ground_action(a).parts, m) {
            (Parts::Instant(_), _) => EventKind::Instant,
            (Parts::Durative { .. }, Moment::Start) => EventKind::Start,
            (Parts::Durative { .. }, Moment::End) => EventKind::End,
        }
    }

    /// The literals of the action's condition at `m` that are false in `s` (empty: it may run).
    /// For a condition that is not a plain conjunction, the whole condition if it fails.
    pub fn unsatisfied(&self, a: ActionId, m: Moment, s: &FactState) -> Vec<(FactId, bool)> {
        let p = part(self.ground_action(a), self.kind(a, m));
        let test = |f: FactId| s.holds(f);
        let mut out = Vec::new();
        match &p.pre {
            GCond::And(cs) => {
                for c in cs {
                    match c {
                        GCond::Lit { fact, positive } if test(*fact) != *positive => out.push((*fact, *positive)),
                        GCond::Lit { .. } => {}
                        other if !other.holds(&test) => {
                            let mut facts = Vec::new();
                            other.facts(&mut facts);
                            out.extend(facts.into_iter().map(|f| (f, !test(f))));
                        }
                        _ => {}
                    }
                }
            }
            GCond::Lit { fact, positive } if test(*fact) != *positive => out.push((*fact, *positive)),
            other if !other.holds(&test) => {
                let mut facts = Vec::new();
                other.facts(&mut facts);
                out.extend(facts.into_iter().map(|f| (f, !test(f))));
            }
            _ => {}
        }
        out
    }

    /// Applies the action's effect at `m` (conditional effects decided in `s` first).
    pub fn apply(&self, a: ActionId, m: Moment, s: &mut FactState) {
        let p = part(self.ground_action(a), self.kind(a, m));
        let mut adds = p.eff.adds.clone();
        let mut dels = p.eff.dels.clone();
        for w in &p.eff.whens {
            if w.cond.holds(&|f| s.holds(f)) {
                adds.extend_from_slice(&w.adds);
                dels.extend_from_slice(&w.dels);
            }
        }
        for f in dels {
            s.set(f, false);
        }
        for f in adds {
            s.set(f, true);
        }
    }

    /// The facts the action makes true at any moment.
    pub fn adds(&self, a: ActionId) -> Vec<FactId> {
        match &self.ground_action(a).parts {
            Parts::Instant(p) => p.eff.adds.clone(),
            Parts::Durative { start, end, .. } => start.eff.adds.iter().chain(&end.eff.adds).copied().collect(),
        }
    }

    /// The facts the action's conditions mention.
    pub fn requires(&self, a: ActionId) -> Vec<FactId> {
        match &self.ground_action(a).parts {
            Parts::Instant(p) => p.required.clone(),
            Parts::Durative { start, end, .. } => start.required.iter().chain(&end.required).copied().collect(),
        }
    }

    /// The facts the action makes false at any moment.
    pub fn deletes(&self, a: ActionId) -> Vec<FactId> {
        match &self.ground_action(a).parts {
            Parts::Instant(p) => p.eff.dels.clone(),
            Parts::Durative { start, end, .. } => start.eff.dels.iter().chain(&end.eff.dels).copied().collect(),
        }
    }

    /// The goals, each as `(shown, met in s)`; a goal that is not a conjunction is one goal.
    pub fn goals(&self, s: &FactState) -> Vec<(String, bool)> {
        let goal = self.goal_condition();
        let parts: Vec<&GCond> = match goal {
            GCond::And(cs) => cs.iter().collect(),
            GCond::True => Vec::new(),
            g => vec![g],
        };
        parts
            .into_iter()
            .map(|c| (c.show_with(self), c.holds(&|f| s.holds(f))))
            .collect()
    }
}

impl GCond {
    fn show_with(&self, t: &GroundTask) -> String {
        match self {
            GCond::Lit { fact, positive: true } => t.show_fact(*fact),
            GCond::Lit { fact, positive: false } => format!("(not {})", t.show_fact(*fact)),
            other => {
                let mut facts = Vec::new();
                other.facts(&mut facts);
                format!("({})", facts.iter().map(|f| t.show_fact(*f)).collect::<Vec<_>>().join(" "))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::{ActionCall, Task};

    use super::*;

    #[test]
    fn actions_run_one_at_a_time_against_the_state() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/val-vectors");
        let task = Task::load(dir.join("domains/rescue-domain.pddl"), dir.join("problems/rescue-problem.pddl")).unwrap();
        let mut g = task.ground();
        let medic = g.action(&ActionCall::new("sendto-medic", ["red_medic", "b"])).unwrap();
        let robot = g.action(&ActionCall::new("sendto-robot", ["red_robot", "b"])).unwrap();
        let mut s = g.initial_state();
        let why: Vec<String> = g.unsatisfied(medic, Moment::Start, &s).iter().map(|(f, _)| g.show_fact(*f)).collect();
        assert_eq!(why, ["(inspected b)"]);
        assert!(g.adds(robot).iter().any(|f| g.show_fact(*f) == "(inspected b)"));
        g.apply(robot, Moment::Start, &mut s);
        g.apply(robot, Moment::End, &mut s);
        assert!(g.unsatisfied(medic, Moment::Start, &s).is_empty());
        g.apply(medic, Moment::Start, &mut s);
        g.apply(medic, Moment::End, &mut s);
        let goals = g.goals(&s);
        assert_eq!(goals.len(), 16);
        let met: Vec<&str> = goals.iter().filter(|g| g.1).map(|g| g.0.as_str()).collect();
        assert_eq!(met, ["(inspected b)", "(assessed b)"]);
    }
}
