//! The paper's evaluation: the four specification conditions, its three accuracy metrics and
//! their mean, on a corpus of sessions with known final plans.
//!
//! - **% Inferred**: the share of inferred predicates that are in the true plan;
//! - **% Noise Rej**: the share of discussed predicates absent from the true plan that the
//!   inferred plan also leaves out;
//! - **% Seq**: the share of pairs of correctly inferred predicates whose relative order
//!   (before / same step / after) matches the true plan's;
//! - **Avg**: their mean.
//!
//! The paper measured the plans sampled (every 20th); [`Outcome::samples`] is that. The plan
//! `infer` returns is scored too ([`Outcome::returned`]), with the consensus plan, recall of
//! the true plan and exact matches.

use std::collections::{BTreeMap, BTreeSet};
use std::sync::Arc;
use std::time::Duration;

use mission::Mission;
use protocol::Plan;
use validator::ActionCall;

use crate::corpus::Session;
use crate::model::{LikelihoodBuf, Model, Params, PlanChecker, Prior};
use crate::plan_state::PlanState;
use crate::sampler::{self, SamplerKind, Schedule};
use crate::summary::summarize;

/// A specification condition of the paper's evaluation.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Condition {
    /// The mission's full domain and problem.
    Pddl,
    /// A degraded specification named in the mission (`pddl-1`, `pddl-2`).
    Degraded(String),
    /// No prior from PDDL: every plan equally likely.
    NoPddl,
}

impl std::str::FromStr for Condition {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "pddl" => Ok(Condition::Pddl),
            "none" | "no-pddl" | "nopddl" => Ok(Condition::NoPddl),
            other if !other.is_empty() => Ok(Condition::Degraded(other.to_string())),
            _ => Err("a condition is pddl, none, or a condition named in the mission".into()),
        }
    }
}

impl std::fmt::Display for Condition {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Condition::Pddl => f.write_str("PDDL"),
            Condition::Degraded(n) => f.write_str(&n.to_ascii_uppercase()),
            Condition::NoPddl => f.write_str("No PDDL"),
        }
    }
}

impl Condition {
    /// The paper's four conditions.
    pub fn paper() -> Vec<Condition> {
        vec![
            Condition::Pddl,
            Condition::Degraded("pddl-1".into()),
            Condition::Degraded("pddl-2".into()),
            Condition::NoPddl,
        ]
    }

    /// The condition's own number, for seeding: the paper's four are 0 to 3 in the paper's
    /// order, any other degraded specification a number from its name. A run's seed then does
    /// not depend on which other conditions were asked for with it.
    pub fn number(&self) -> u64 {
        match self {
            Condition::Pddl => 0,
            Condition::Degraded(n) if n == "pddl-1" => 1,
            Condition::Degraded(n) if n == "pddl-2" => 2,
            Condition::NoPddl => 3,
            // FNV-1a, fixed across builds and platforms, unlike the standard library's hasher.
            Condition::Degraded(n) => 4 + n.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)) % 1_000,
        }
    }

    /// The seed of one session's run under this condition, from the run's seed and the
    /// session's index in its whole corpus: the same whichever split and whichever other
    /// conditions are asked for.
    pub fn seed(&self, seed: u64, session: usize) -> u64 {
        seed.wrapping_mul(1_000_003).wrapping_add(self.number() * 10_000 + session as u64)
    }

    pub fn prior(&self, mission: &Mission) -> Result<Prior, String> {
        Ok(match self {
            Condition::Pddl => Prior::Pddl(mission.task().clone()),
            // A degraded specification checks what it knows (see `Prior::Partial`); the objects
            // it lacks are typed as the mission's vocabulary knows them.
            Condition::Degraded(name) => {
                let degraded =
                    mission.degraded(name).ok_or_else(|| format!("the mission has no condition `{name}`"))?;
                Prior::Partial {
                    task: degraded.task.with_objects_of(mission.task()).0,
                    domain: degraded.domain,
                    problem: degraded.problem,
                }
            }
            Condition::NoPddl => Prior::Uniform,
        })
    }

    /// The paper's Table 2 figures: % Inferred, % Noise Rej, % Seq, Avg.
    pub fn paper_figures(&self) -> Option<[f64; 4]> {
        match self {
            Condition::Pddl => Some([92.2, 71.0, 85.8, 83.0]),
            Condition::Degraded(n) if n == "pddl-1" => Some([91.4, 67.9, 84.1, 81.1]),
            Condition::Degraded(n) if n == "pddl-2" => Some([90.8, 68.5, 84.2, 81.1]),
            Condition::NoPddl => Some([88.8, 68.2, 73.4, 76.8]),
            Condition::Degraded(_) => None,
        }
    }
}

/// The paper's metrics for one plan, as fractions; `None` where undefined (no noise to
/// reject, fewer than two correct predicates to order).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Metrics {
    pub inferred: Option<f64>,
    pub noise_rejection: Option<f64>,
    pub sequence: Option<f64>,
    pub recall: f64,
    pub exact: bool,
}

impl Metrics {
    /// The mean of the three, over those defined.
    pub fn average(&self) -> Option<f64> {
        let v: Vec<f64> = [self.inferred, self.noise_rejection, self.sequence].into_iter().flatten().collect();
        (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
    }
}

/// A plan as its actions with their steps.
pub type Steps = BTreeMap<ActionCall, usize>;

pub fn steps_of(actions: &[Vec<ActionCall>]) -> Steps {
    let mut out = BTreeMap::new();
    for (j, step) in actions.iter().enumerate() {
        for a in step {
            out.insert(a.clone(), j);
        }
    }
    out
}

/// The paper's metrics of `inferred` against `truth`, `discussed` being the universe.
pub fn metrics(inferred: &Steps, truth: &Steps, discussed: &BTreeSet<ActionCall>) -> Metrics {
    let correct: Vec<&ActionCall> = inferred.keys().filter(|a| truth.contains_key(*a)).collect();
    let inferred_share = (!inferred.is_empty()).then(|| correct.len() as f64 / inferred.len() as f64);
    let noise: Vec<&ActionCall> = discussed.iter().filter(|a| !truth.contains_key(*a)).collect();
    let rejected = noise.iter().filter(|a| !inferred.contains_key(**a)).count();
    let noise_rejection = (!noise.is_empty()).then(|| rejected as f64 / noise.len() as f64);
    let mut pairs = 0usize;
    let mut ordered = 0usize;
    for (i, a) in correct.iter().enumerate() {
        for b in &correct[i + 1..] {
            pairs += 1;
            if inferred[*a].cmp(&inferred[*b]) == truth[*a].cmp(&truth[*b]) {
                ordered += 1;
            }
        }
    }
    let sequence = (pairs > 0).then(|| ordered as f64 / pairs as f64);
    let recall = if truth.is_empty() { 1.0 } else { correct.len() as f64 / truth.len() as f64 };
    // Exact: the same steps, with the same actions in each (steps compared in order).
    let as_steps = |s: &Steps| -> Vec<BTreeSet<ActionCall>> {
        let k = s.values().map(|j| j + 1).max().unwrap_or(0);
        (0..k).map(|j| s.iter().filter(|(_, v)| **v == j).map(|(a, _)| a.clone()).collect()).filter(|x: &BTreeSet<_>| !x.is_empty()).collect()
    };
    Metrics { inferred: inferred_share, noise_rejection, sequence, recall, exact: as_steps(inferred) == as_steps(truth) }
}

/// Means over plans (each metric over the plans where it is defined).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct Mean {
    pub inferred: f64,
    pub noise_rejection: f64,
    pub sequence: f64,
    pub average: f64,
    pub recall: f64,
    pub exact: f64,
}

impl Mean {
    pub fn of(ms: &[Metrics]) -> Mean {
        let mean = |f: &dyn Fn(&Metrics) -> Option<f64>| -> f64 {
            let v: Vec<f64> = ms.iter().filter_map(f).collect();
            if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 }
        };
        Mean {
            inferred: mean(&|m| m.inferred),
            noise_rejection: mean(&|m| m.noise_rejection),
            sequence: mean(&|m| m.sequence),
            average: mean(&|m| m.average()),
            recall: mean(&|m| Some(m.recall)),
            exact: mean(&|m| Some(if m.exact { 1.0 } else { 0.0 })),
        }
    }

    /// Averages of means (one per session), the paper's per-team averaging.
    pub fn of_means(ms: &[Mean]) -> Mean {
        let mean = |f: &dyn Fn(&Mean) -> f64| {
            let v: Vec<f64> = ms.iter().map(f).filter(|x| x.is_finite()).collect();
            if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 }
        };
        Mean {
            inferred: mean(&|m| m.inferred),
            noise_rejection: mean(&|m| m.noise_rejection),
            sequence: mean(&|m| m.sequence),
            average: mean(&|m| m.average),
            recall: mean(&|m| m.recall),
            exact: mean(&|m| m.exact),
        }
    }
}

/// What kind of loss a returned plan is, judged by the model itself: whether the true final
/// plan scores higher under the model than the plan returned (the search missed it) or lower
/// (the model prefers a wrong plan, and no search can fix that).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Loss {
    /// The returned plan is the true plan.
    Exact,
    /// The true plan has the higher log posterior: a search failure.
    Search,
    /// The returned plan has the higher log posterior: a model failure.
    Model,
    /// Different plans with the same log posterior (within [`TIE_NATS`]).
    Tie,
    /// The true plan uses a predicate outside the universe (never discussed, or only as a
    /// wildcard), so the model cannot express it.
    Outside,
}

impl Loss {
    pub const ALL: [Loss; 5] = [Loss::Exact, Loss::Search, Loss::Model, Loss::Tie, Loss::Outside];

    pub fn name(self) -> &'static str {
        match self {
            Loss::Exact => "exact",
            Loss::Search => "search",
            Loss::Model => "model",
            Loss::Tie => "tie",
            Loss::Outside => "outside",
        }
    }

    /// Classifies a returned plan against the truth by their log posteriors (`None`: the
    /// truth is outside the universe).
    pub fn classify(exact: bool, returned: f64, truth: Option<f64>) -> Loss {
        match truth {
            _ if exact => Loss::Exact,
            None => Loss::Outside,
            Some(t) if t > returned + TIE_NATS => Loss::Search,
            Some(t) if returned > t + TIE_NATS => Loss::Model,
            Some(_) => Loss::Tie,
        }
    }
}

/// Log posteriors closer than this are equal (the likelihood's rounding is far below it).
pub const TIE_NATS: f64 = 1e-6;

/// One session under one condition.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Outcome {
    pub session: String,
    pub condition: String,
    pub sampler: String,
    /// The model of the conversation (`paper`, `mixture`).
    pub model: String,
    /// Mean over the kept samples (the paper's protocol).
    pub samples: Mean,
    /// The plan `infer` returns.
    pub returned: Metrics,
    pub consensus: Metrics,
    pub returned_plan: Plan,
    pub truth: Plan,
    /// Log posteriors under the condition's model: of the plan returned, and of the true plan
    /// (`None` when the truth is outside the universe).
    pub returned_log_posterior: f64,
    pub truth_log_posterior: Option<f64>,
    pub loss: Loss,
    pub seconds: f64,
    pub rhat: Option<f64>,
    pub ess: Option<f64>,
    pub mh_steps: u64,
    pub acceptance: f64,
}

/// Runs one session under one condition.
pub fn evaluate(
    mission: &Arc<Mission>,
    session: &Session,
    condition: &Condition,
    kind: SamplerKind,
    schedule: &Schedule,
    params: Params,
    seed: u64,
) -> Result<Outcome, String> {
    let mut model = Model::new(mission.clone(), condition.prior(mission)?, params);
    for line in session.dialogue.lines() {
        model.add_utterance(&line.utterance).map_err(|e| format!("{} line {}: {e}", session.name, line.line))?;
    }
    let truth_actions: Vec<Vec<ActionCall>> = session
        .truth
        .steps()
        .iter()
        .map(|s| s.iter().map(|p| mission.resolve(p).map(|mut c| c.remove(0))).collect::<Result<Vec<_>, _>>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("{} truth: {e}", session.name))?;
    let truth = steps_of(&truth_actions);
    let discussed: BTreeSet<ActionCall> = model.universe().iter().cloned().collect();
    let run = sampler::run(kind, &model, schedule, seed);
    let score = |p: &PlanState| metrics(&steps_of(&model.to_actions(p)), &truth, &discussed);
    let per_sample: Vec<Metrics> = run.samples.iter().map(|s| score(&s.plan)).collect();
    let summarized = summarize(&model, &run, kind, mission.name(), 0);
    let mut checker = PlanChecker::new(&model);
    let mut buf = LikelihoodBuf::default();
    let returned_log_posterior = model.log_posterior(&summarized.best, &mut checker, &mut buf);
    let truth_log_posterior = model.from_plan(&session.truth).ok().map(|t| model.log_posterior(&t, &mut checker, &mut buf));
    let returned = score(&summarized.best);
    Ok(Outcome {
        session: session.name.clone(),
        condition: condition.to_string(),
        sampler: kind.to_string(),
        model: params.model.to_string(),
        samples: Mean::of(&per_sample),
        returned,
        consensus: score(&summarized.consensus),
        returned_plan: summarized.summary.plan.clone(),
        truth: session.truth.clone(),
        returned_log_posterior,
        truth_log_posterior,
        loss: Loss::classify(returned.exact, returned_log_posterior, truth_log_posterior),
        seconds: run.elapsed.as_secs_f64(),
        rhat: summarized.summary.diagnostics.rhat,
        ess: summarized.summary.diagnostics.ess,
        mh_steps: run.stats.mh_steps,
        acceptance: run.stats.acceptance(),
    })
}

/// The table of one sampler's results, with the paper's figures beside.
pub fn table(kind: SamplerKind, sessions: usize, rows: &[(Condition, Vec<Outcome>)]) -> String {
    let mut s = String::new();
    let pct = |x: f64| if x.is_finite() { format!("{:5.1}", 100.0 * x) } else { "    -".into() };
    s.push_str(&format!("sampler: {kind}, {sessions} sessions\n\n"));
    s.push_str("samples (the paper's protocol: mean over the kept samples), ours / paper\n");
    s.push_str("condition  | % Inferred    | % Noise Rej   | % Seq         | Avg           | s/session\n");
    s.push_str("-----------|---------------|---------------|---------------|---------------|----------\n");
    for (c, outs) in rows {
        let m = Mean::of_means(&outs.iter().map(|o| o.samples).collect::<Vec<_>>());
        let p = c.paper_figures().map(|f| f.map(|x| format!("{x:5.1}"))).unwrap_or_else(|| ["    -".to_string(), "    -".to_string(), "    -".to_string(), "    -".to_string()]);
        let secs = outs.iter().map(|o| o.seconds).sum::<f64>() / outs.len().max(1) as f64;
        s.push_str(&format!(
            "{:<10} | {} / {} | {} / {} | {} / {} | {} / {} | {:8.2}\n",
            c.to_string(),
            pct(m.inferred), p[0], pct(m.noise_rejection), p[1], pct(m.sequence), p[2], pct(m.average), p[3], secs
        ));
    }
    s.push_str("\nreturned plan (what infer prints) and consensus plan\n");
    s.push_str("condition  | % Inferred | % Noise Rej | % Seq | Avg   | recall | exact | consensus Avg\n");
    s.push_str("-----------|------------|-------------|-------|-------|--------|-------|--------------\n");
    for (c, outs) in rows {
        let r = Mean::of(&outs.iter().map(|o| o.returned).collect::<Vec<_>>());
        let k = Mean::of(&outs.iter().map(|o| o.consensus).collect::<Vec<_>>());
        s.push_str(&format!(
            "{:<10} |      {} |       {} | {} | {} |  {} |  {:2}/{:<2} | {}\n",
            c.to_string(),
            pct(r.inferred), pct(r.noise_rejection), pct(r.sequence), pct(r.average), pct(r.recall),
            outs.iter().filter(|o| o.returned.exact).count(), outs.len(), pct(k.average)
        ));
    }
    s.push_str("\nlosses of the returned plan, judged by the model (search: the true plan scores higher; model: lower)\n");
    s.push_str("condition  | exact | search | model | tie | outside | search gap (nats, max)\n");
    s.push_str("-----------|-------|--------|-------|-----|---------|-----------------------\n");
    for (c, outs) in rows {
        let count = |l: Loss| outs.iter().filter(|o| o.loss == l).count();
        let gap = outs
            .iter()
            .filter(|o| o.loss == Loss::Search)
            .filter_map(|o| o.truth_log_posterior.map(|t| t - o.returned_log_posterior))
            .fold(0.0f64, f64::max);
        s.push_str(&format!(
            "{:<10} | {:5} | {:6} | {:5} | {:3} | {:7} | {:.2}\n",
            c.to_string(),
            count(Loss::Exact), count(Loss::Search), count(Loss::Model), count(Loss::Tie), count(Loss::Outside), gap
        ));
    }
    for (c, outs) in rows {
        let search: Vec<String> = outs
            .iter()
            .filter(|o| o.loss == Loss::Search)
            .map(|o| format!("{} (+{:.2})", o.session, o.truth_log_posterior.unwrap_or(f64::NAN) - o.returned_log_posterior))
            .collect();
        if !search.is_empty() {
            s.push_str(&format!("{c} search losses (true plan's lead in nats): {}\n", search.join(", ")));
        }
    }
    s
}

/// Two models' returned plans side by side, condition by condition (the same sessions and
/// seeds): `inferd eval`'s comparison of the default model with the paper's.
pub fn side_by_side(before: &[(Condition, Vec<Outcome>)], after: &[(Condition, Vec<Outcome>)]) -> String {
    let name = |rows: &[(Condition, Vec<Outcome>)]| rows.first().and_then(|(_, o)| o.first()).map_or_else(|| "-".to_string(), |o| o.model.clone());
    let (a, b) = (name(before), name(after));
    let mut s = format!("\nreturned plan, {a} → {b} (same sessions, same seeds)\n");
    s.push_str("condition  | Avg           | % Seq         | recall        | exact       | model losses | steps (truth)\n");
    s.push_str("-----------|---------------|---------------|---------------|-------------|--------------|------------------\n");
    for ((c, x), (_, y)) in before.iter().zip(after) {
        let (mx, my) = (Mean::of(&x.iter().map(|o| o.returned).collect::<Vec<_>>()), Mean::of(&y.iter().map(|o| o.returned).collect::<Vec<_>>()));
        let exact = |o: &[Outcome]| o.iter().filter(|o| o.returned.exact).count();
        let losses = |o: &[Outcome]| o.iter().filter(|o| o.loss == Loss::Model).count();
        let steps = |o: &[Outcome], f: &dyn Fn(&Outcome) -> usize| o.iter().map(f).sum::<usize>() as f64 / o.len().max(1) as f64;
        let returned_steps = |o: &Outcome| o.returned_plan.steps().len();
        s.push_str(&format!(
            "{:<10} | {:5.1} → {:5.1} | {:5.1} → {:5.1} | {:5.1} → {:5.1} | {:2} → {:2}/{:<2} | {:4} → {:<4} | {:4.1} → {:4.1} ({:.1})\n",
            c.to_string(),
            100.0 * mx.average,
            100.0 * my.average,
            100.0 * mx.sequence,
            100.0 * my.sequence,
            100.0 * mx.recall,
            100.0 * my.recall,
            exact(x),
            exact(y),
            y.len(),
            losses(x),
            losses(y),
            steps(x, &returned_steps),
            steps(y, &returned_steps),
            steps(y, &|o| o.truth.steps().len()),
        ));
    }
    s
}

pub fn seconds(d: Duration) -> f64 {
    d.as_secs_f64()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn losses_are_classified_by_which_plan_the_model_prefers() {
        let check = |exact, returned, truth, want: Loss| assert_eq!(Loss::classify(exact, returned, truth), want, "{exact} {returned} {truth:?}");
        check(true, -10.0, Some(-10.0), Loss::Exact);
        check(false, -12.0, Some(-10.0), Loss::Search);
        check(false, -10.0, Some(-12.0), Loss::Model);
        check(false, -10.0, Some(-10.0 + 1e-9), Loss::Tie);
        check(false, -10.0, None, Loss::Outside);
    }

    fn steps(s: &[&[&str]]) -> Steps {
        steps_of(&s.iter().map(|st| st.iter().map(|a| ActionCall::new(a, Vec::<String>::new())).collect()).collect::<Vec<_>>())
    }

    #[test]
    fn the_papers_metrics() {
        let truth = steps(&[&["a", "b"], &["c"], &["d"]]);
        let discussed: BTreeSet<ActionCall> = ["a", "b", "c", "d", "x", "y"].iter().map(|a| ActionCall::new(a, Vec::<String>::new())).collect();
        let check = |inferred: Steps, want: (Option<f64>, Option<f64>, Option<f64>, f64, bool)| {
            let m = metrics(&inferred, &truth, &discussed);
            assert_eq!((m.inferred, m.noise_rejection, m.sequence, m.recall, m.exact), want, "{inferred:?}");
        };
        check(truth.clone(), (Some(1.0), Some(1.0), Some(1.0), 1.0, true));
        // x inferred (noise kept), d missing; of the pairs among a, b, c: (a,b) same ✓, (a,c) ✓, (b,c) ✓.
        check(steps(&[&["a", "b", "x"], &["c"]]), (Some(0.75), Some(0.5), Some(1.0), 0.75, false));
        // c before a and b: two of three pairs wrong.
        check(steps(&[&["c"], &["a", "b"]]), (Some(1.0), Some(1.0), Some(1.0 / 3.0), 0.75, false));
        check(steps(&[&["y"]]), (Some(0.0), Some(0.5), None, 0.0, false));
    }
}
