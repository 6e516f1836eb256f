//! Posterior summaries from a run's samples: the MAP plan seen, per-predicate inclusion and
//! step distributions, pairwise order probabilities, and a consensus plan built from them.

use protocol::messages::{BestKind, Diagnostics, PairOrder, PosteriorSummary, PredicateMarginal};

use crate::diagnostics::{Assessment, ChainEvidence, Convergence};
use crate::model::{Model, PlanChecker};
use crate::plan_state::PlanState;
use crate::sampler::{Best, Run, SamplerKind, Sample};

/// Marginals of the samples, over universe elements.
#[derive(Debug, Clone)]
pub struct Marginals {
    /// Share of samples holding each element.
    pub inclusion: Vec<f64>,
    /// `steps[x][j]`: share of the samples holding `x` that hold it at step `j`.
    pub steps: Vec<Vec<f64>>,
    /// `order[x][y] = (before, same, after)` of `x` relative to `y`, over samples holding both.
    pub order: Vec<Vec<(f64, f64, f64)>>,
    /// How many samples hold both `x` and `y`.
    pub both: Vec<Vec<u32>>,
}

impl Marginals {
    pub fn of(samples: &[&PlanState], n: usize) -> Marginals {
        let count = samples.len().max(1) as f64;
        let mut inclusion = vec![0.0; n];
        let mut steps: Vec<Vec<f64>> = vec![Vec::new(); n];
        let mut order = vec![vec![(0.0, 0.0, 0.0); n]; n];
        let mut both = vec![vec![0u32; n]; n];
        for p in samples {
            for x in 0..n.min(p.universe_len()) {
                let Some(sx) = p.step_of(x) else { continue };
                inclusion[x] += 1.0;
                if steps[x].len() <= sx {
                    steps[x].resize(sx + 1, 0.0);
                }
                steps[x][sx] += 1.0;
                for y in 0..n.min(p.universe_len()) {
                    let Some(sy) = p.step_of(y) else { continue };
                    if x == y {
                        continue;
                    }
                    both[x][y] += 1;
                    let o = &mut order[x][y];
                    match sx.cmp(&sy) {
                        std::cmp::Ordering::Less => o.0 += 1.0,
                        std::cmp::Ordering::Equal => o.1 += 1.0,
                        std::cmp::Ordering::Greater => o.2 += 1.0,
                    }
                }
            }
        }
        for x in 0..n {
            let held = inclusion[x];
            if held > 0.0 {
                steps[x].iter_mut().for_each(|s| *s /= held);
            }
            inclusion[x] /= count;
            for y in 0..n {
                let b = both[x][y] as f64;
                if b > 0.0 {
                    let o = &mut order[x][y];
                    *o = (o.0 / b, o.1 / b, o.2 / b);
                }
            }
        }
        Marginals { inclusion, steps, order, both }
    }

    /// The consensus plan: the elements in more than half the samples; ordered by how often
    /// each comes after the others minus before them; consecutive elements share a step
    /// when "same step" is, on average over the step so far, their likeliest relation.
    pub fn consensus(&self, n: usize) -> PlanState {
        let included: Vec<usize> = (0..n).filter(|&x| self.inclusion[x] > 0.5).collect();
        let score = |x: usize| -> f64 {
            included.iter().filter(|&&y| y != x).map(|&y| self.order[x][y].2 - self.order[x][y].0).sum()
        };
        let mut sorted = included.clone();
        sorted.sort_by(|&a, &b| score(a).total_cmp(&score(b)).then(a.cmp(&b)));
        let mut steps: Vec<Vec<usize>> = Vec::new();
        for x in sorted {
            let join = steps.last().is_some_and(|step| {
                let (mut before, mut same, mut after) = (0.0, 0.0, 0.0);
                for &y in step {
                    let o = self.order[x][y];
                    before += o.0;
                    same += o.1;
                    after += o.2;
                }
                same > before && same > after
            });
            match steps.last_mut() {
                Some(step) if join => step.push(x),
                _ => steps.push(vec![x]),
            }
        }
        PlanState::from_steps(n, &steps)
    }
}

/// The summary of a run: what `infer` prints and the daemon publishes.
pub struct Summarized {
    pub summary: PosteriorSummary,
    pub best: PlanState,
    pub map: PlanState,
    pub consensus: PlanState,
    pub marginals: Marginals,
}

/// The estimate `infer` returns. Measured on the evaluation corpus (see the README), the
/// MAP plan scores higher than the consensus plan on the paper's metrics, chiefly on noise
/// rejection (PDDL: 74.6% against 6.6%; ordering 82.9% against 79.7%): the consensus keeps
/// every predicate whose inclusion passes one half, which a broad posterior gives to most
/// discussed alternatives, while the MAP is one coherent (and usually valid) plan.
pub const BEST: BestKind = BestKind::Map;

pub fn summarize(model: &Model, run: &Run, kind: SamplerKind, mission: &str, seq: u64) -> Summarized {
    let plans: Vec<&PlanState> = run.samples.iter().map(|s| &s.plan).collect();
    let convergence = Convergence::DEFAULT;
    let by_chain: Vec<Vec<&Sample>> = (0..run.chain_bests.len()).map(|c| run.samples.iter().filter(|s| s.chain == c).collect()).collect();
    let mut checker = PlanChecker::new(model);
    let returned = (run.map.1, checker.is_valid(&run.map.0));
    let assessment = convergence.assess(&evidence(&by_chain, &run.chain_bests), returned);
    let input = SummaryInput {
        plans: &plans,
        map: &run.map,
        chains: run.traces.len(),
        assessment: &assessment,
        stats: run.stats,
        seconds: run.elapsed.as_secs_f64(),
        convergence,
        stopped: true,
    };
    summarize_input(model, &input, kind, mission, seq)
}

/// What the convergence rule needs of chains: each one's samples, in order, and its best plans.
pub fn evidence<'a>(samples: &[Vec<&'a Sample>], bests: &[Best]) -> Vec<ChainEvidence<'a>> {
    samples
        .iter()
        .zip(bests)
        .map(|(s, b)| ChainEvidence {
            samples: s.iter().map(|s| (&s.plan, s.log_post, s.valid)).collect(),
            best: b.log_post,
            best_is_valid: b.valid,
            best_valid: b.best_valid.as_ref().map(|v| v.1),
        })
        .collect()
}

/// What a summary is made from, borrowed (the daemon summarizes its window in place).
pub struct SummaryInput<'a> {
    pub plans: &'a [&'a PlanState],
    pub map: &'a (PlanState, f64),
    pub chains: usize,
    pub assessment: &'a Assessment,
    pub stats: crate::sampler::Stats,
    pub seconds: f64,
    pub convergence: Convergence,
    /// No more samples will come (a finished run, or a daemon mission gone idle).
    pub stopped: bool,
}

pub fn summarize_input(model: &Model, input: &SummaryInput<'_>, kind: SamplerKind, mission: &str, seq: u64) -> Summarized {
    let n = model.universe_len();
    let plans = input.plans;
    let marginals = Marginals::of(plans, n);
    let consensus = marginals.consensus(n);
    let map = input.map.0.clone();
    let map_probability = if plans.is_empty() {
        0.0
    } else {
        plans.iter().filter(|p| ***p == map).count() as f64 / plans.len() as f64
    };
    let best = match BEST {
        BestKind::Map => map.clone(),
        BestKind::Consensus => consensus.clone(),
    };
    let a = input.assessment;
    let name = |x: usize| model.notation(x).to_string();
    let diagnostics = Diagnostics {
        sampler: kind.to_string(),
        model: model.params().model.to_string(),
        chains: input.chains,
        samples: plans.len(),
        mh_steps: input.stats.mh_steps,
        acceptance: input.stats.acceptance(),
        rhat: a.rhat,
        ess: a.ess,
        converged: a.converged(),
        not_converged: a.reasons.iter().map(|r| r.explain(&input.convergence, &name)).collect(),
        validity_rhat: a.validity_rhat,
        inclusion_rhat: a.inclusion_rhat.map(|w| w.1),
        inclusion_rhat_predicate: a.inclusion_rhat.map(|w| model.notation(w.0)),
        chain_best: a.chain_best.clone(),
        best_valid_log_posterior: a.best_valid,
        stopped: input.stopped,
        seconds: input.seconds,
    };
    let marginal_rows = (0..n)
        .map(|x| PredicateMarginal {
            predicate: model.notation(x),
            action: model.universe()[x].to_string(),
            inclusion: marginals.inclusion[x],
            steps: marginals.steps[x].clone(),
        })
        .collect();
    let mut pairs = Vec::new();
    for a in 0..n {
        for b in a + 1..n {
            if marginals.both[a][b] > 0 {
                let (before, same, after) = marginals.order[a][b];
                pairs.push(PairOrder { a: model.notation(a), b: model.notation(b), before, same, after });
            }
        }
    }
    let checker = PlanChecker::new(model);
    let summary = PosteriorSummary {
        mission: mission.to_string(),
        seq,
        utterances: model.observations().len(),
        plan: model.to_plan(&best),
        plan_kind: BEST,
        actions: model.to_actions(&best).iter().map(|s| s.iter().map(ToString::to_string).collect()).collect(),
        map: model.to_plan(&map),
        map_log_posterior: input.map.1,
        map_probability,
        consensus: model.to_plan(&consensus),
        marginals: marginal_rows,
        pairs,
        diagnostics,
        validation: checker.report(model, &best),
    };
    Summarized { summary, best, map, consensus, marginals }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn consensus_keeps_what_most_samples_hold_in_their_order() {
        let n = 4;
        let a = PlanState::from_steps(n, &[vec![0], vec![1, 2]]);
        let b = PlanState::from_steps(n, &[vec![0], vec![1, 2], vec![3]]);
        let c = PlanState::from_steps(n, &[vec![0, 1], vec![2]]);
        let samples = [&a, &a, &b, &c];
        let m = Marginals::of(&samples, n);
        assert_eq!(m.inclusion, [1.0, 1.0, 1.0, 0.25]);
        assert_eq!(m.steps[1], [0.25, 0.75]);
        assert_eq!(m.order[0][1], (0.75, 0.25, 0.0));
        assert_eq!(m.consensus(n), PlanState::from_steps(n, &[vec![0], vec![1, 2]]));
    }
}
