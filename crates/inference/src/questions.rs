//! What to ask the team: the yes/no question about the plan whose answer would most reduce the
//! posterior's uncertainty, computed from its samples.
//!
//! The uncertainty is the summed entropy of the plan's *features*: each predicate's inclusion
//! (in or out) and, for each pair of predicates the samples often hold together, their relative
//! order (before, same step, after). A question is one feature turned into yes/no — "is the
//! mechanic going to E at all?", "does the blue medic go to C before H?" — and its expected
//! information gain is the features' entropy now minus its expectation after the answer, the
//! answer's probabilities and the features' conditional distributions both read off the samples.
//! Because the features are correlated (a robot's route settles the crews that follow it), the
//! best question is not simply the most uncertain feature. Gains are in bits.

use protocol::{Question, QuestionAbout};

use crate::model::Model;
use crate::plan_state::PlanState;

/// Candidate questions scored in full: the most uncertain features alone.
const CANDIDATES: usize = 24;

/// Pairs count as features when the samples hold both at least this often.
const PAIR_SUPPORT: f64 = 0.2;

/// One yes/no feature of a plan.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Feature {
    In(usize),
    /// `x` strictly before `y`, among samples that hold both.
    Before(usize, usize),
}

/// The `k` best questions, best first, each with its gain; none when every sample agrees.
pub fn ask(model: &Model, samples: &[&PlanState], k: usize) -> Vec<Question> {
    let n = model.universe_len();
    let total = samples.len();
    if total < 2 || n == 0 {
        return Vec::new();
    }
    // Features: every element, and every pair held together often enough.
    let count = total as f64;
    let inclusion: Vec<f64> = (0..n).map(|x| samples.iter().filter(|p| p.step_of(x).is_some()).count() as f64 / count).collect();
    let mut pairs: Vec<(usize, usize)> = Vec::new();
    for x in 0..n {
        for y in x + 1..n {
            if inclusion[x].min(inclusion[y]) < PAIR_SUPPORT {
                continue;
            }
            let both = samples.iter().filter(|p| p.step_of(x).is_some() && p.step_of(y).is_some()).count() as f64 / count;
            if both >= PAIR_SUPPORT {
                pairs.push((x, y));
            }
        }
    }
    let uncertainty = |subset: &[&PlanState]| -> f64 {
        if subset.is_empty() {
            return 0.0;
        }
        let m = subset.len() as f64;
        let mut h = 0.0;
        for x in 0..n {
            let p = subset.iter().filter(|s| s.step_of(x).is_some()).count() as f64 / m;
            h += entropy(&[p, 1.0 - p]);
        }
        for &(x, y) in &pairs {
            let (mut before, mut same, mut after, mut both) = (0.0, 0.0, 0.0, 0.0);
            for s in subset {
                if let (Some(a), Some(b)) = (s.step_of(x), s.step_of(y)) {
                    both += 1.0;
                    match a.cmp(&b) {
                        std::cmp::Ordering::Less => before += 1.0,
                        std::cmp::Ordering::Equal => same += 1.0,
                        std::cmp::Ordering::Greater => after += 1.0,
                    }
                }
            }
            if both > 0.0 {
                // The order's entropy where it exists, weighted by how often it does.
                h += (both / m) * entropy(&[before / both, same / both, after / both]);
            }
        }
        h
    };
    let answer = |f: Feature, s: &PlanState| -> Option<bool> {
        match f {
            Feature::In(x) => Some(s.step_of(x).is_some()),
            Feature::Before(x, y) => match (s.step_of(x), s.step_of(y)) {
                (Some(a), Some(b)) => Some(a < b),
                _ => None,
            },
        }
    };
    // Candidates: the features whose own answer is most uncertain.
    let mut candidates: Vec<(Feature, f64)> = (0..n).map(|x| (Feature::In(x), entropy(&[inclusion[x], 1.0 - inclusion[x]]))).collect();
    for &(x, y) in &pairs {
        for f in [Feature::Before(x, y), Feature::Before(y, x)] {
            let answered: Vec<bool> = samples.iter().filter_map(|s| answer(f, s)).collect();
            let yes = answered.iter().filter(|&&a| a).count() as f64 / answered.len().max(1) as f64;
            candidates.push((f, entropy(&[yes, 1.0 - yes])));
        }
    }
    candidates.retain(|c| c.1 > 1e-9);
    candidates.sort_by(|a, b| b.1.total_cmp(&a.1));
    candidates.truncate(CANDIDATES);
    let now = uncertainty(samples);
    let mut scored: Vec<(Feature, f64, f64)> = candidates
        .into_iter()
        .map(|(f, _)| {
            // Samples the question says nothing about (an order question when one of the two
            // is left out) stay with both answers' worlds: the answer does not touch them.
            let yes: Vec<&PlanState> = samples.iter().copied().filter(|s| answer(f, s) != Some(false)).collect();
            let no: Vec<&PlanState> = samples.iter().copied().filter(|s| answer(f, s) != Some(true)).collect();
            let answered = samples.iter().filter(|s| answer(f, s).is_some()).count() as f64;
            let p_yes = samples.iter().filter(|s| answer(f, s) == Some(true)).count() as f64 / answered.max(1.0);
            let after = p_yes * uncertainty(&yes) + (1.0 - p_yes) * uncertainty(&no);
            (f, (now - after).max(0.0), p_yes)
        })
        .collect();
    scored.sort_by(|a, b| b.1.total_cmp(&a.1));
    scored.into_iter().take(k).map(|(f, gain, yes)| question(model, f, gain, yes)).collect()
}

fn entropy(ps: &[f64]) -> f64 {
    ps.iter().filter(|&&p| p > 0.0).map(|&p| -p * p.log2()).sum()
}

fn question(model: &Model, f: Feature, gain_bits: f64, yes: f64) -> Question {
    let words = Phrasing { model };
    let (text, about) = match f {
        Feature::In(x) => {
            let p = model.notation(x);
            (format!("Is {} at all?", words.doing(&p, Tense::Going)), QuestionAbout::Inclusion { predicate: p })
        }
        Feature::Before(x, y) => {
            let (a, b) = (model.notation(x), model.notation(y));
            let text = if a.args().first() == b.args().first() && a.name() == b.name() {
                // One agent's route: "Does the blue medic go to C before H?"
                format!("Does {} before {}?", words.doing(&a, Tense::Does), words.place(&b))
            } else {
                format!("Does {} before {}?", words.doing(&a, Tense::Does), words.doing(&b, Tense::Third))
            };
            (text, QuestionAbout::Order { first: a, then: b })
        }
    };
    Question { text, about, gain_bits, yes }
}

#[derive(Clone, Copy)]
enum Tense {
    /// "the mechanic going to E"
    Going,
    /// "the mechanic go to E" (after "does")
    Does,
    /// "the mechanic goes to E"
    Third,
}

/// Questions in the mission's words: each object by its first vocabulary phrase (an agent with
/// "the" before it unless the phrase has a determiner), each task by its first task word ("go to" where the mission has a single task, as the rescue's `ST`).
struct Phrasing<'a> {
    model: &'a Model,
}

impl Phrasing<'_> {
    /// An object's phrase: its first in the vocabulary (the mission's own name for it), else
    /// the alias.
    fn name(&self, alias: &str) -> String {
        let v = self.model.mission().vocabulary();
        v.objects
            .iter()
            .chain(&v.wildcards)
            .find(|(a, _)| a.eq_ignore_ascii_case(alias))
            .and_then(|(_, p)| p.first().cloned())
            .unwrap_or_else(|| alias.to_string())
    }

    fn agent(&self, alias: &str) -> String {
        let name = self.name(alias);
        let determined = ["the ", "a ", "an ", "some ", "either ", "any ", "one of "].iter().any(|d| name.to_lowercase().starts_with(d));
        if determined || self.model.mission().is_wildcard(alias) { name } else { format!("the {name}") }
    }

    fn place(&self, p: &protocol::Predicate) -> String {
        p.args().get(1).map(|a| self.name(a)).unwrap_or_default()
    }

    fn doing(&self, p: &protocol::Predicate, tense: Tense) -> String {
        let agent = p.args().first().map(|a| self.agent(a)).unwrap_or_default();
        let place = self.place(p);
        let mission = self.model.mission();
        let verb = if mission.abbreviations().len() <= 1 {
            None
        } else {
            let v = mission.vocabulary();
            v.predicates.iter().find(|(a, _)| a.eq_ignore_ascii_case(p.name())).and_then(|(_, w)| w.first().cloned())
        };
        match (verb, tense) {
            (None, Tense::Going) => format!("{agent} going to {place}"),
            (None, Tense::Does) => format!("{agent} go to {place}"),
            (None, Tense::Third) => format!("{agent} goes to {place}"),
            (Some(v), Tense::Going) => format!("{agent} to {v} {place}"),
            (Some(v), Tense::Does) => format!("{agent} {v} {place}"),
            (Some(v), Tense::Third) => format!("{agent} {v}s {place}"),
        }
    }
}
