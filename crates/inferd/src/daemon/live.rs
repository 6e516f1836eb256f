//! A live mission: its model, its chains, and the window of samples since the model last
//! changed. The sampler pool runs it in slices; each slice may publish a summary.

use std::sync::Arc;
use std::time::{Duration, Instant};

use mission::Mission;
use protocol::keys::MissionName;
use protocol::messages::{PlanSample, PosteriorSummary};

use crate::diagnostics::{Convergence, ess, split_rhat};
use crate::model::{Model, Params, Prior};
use crate::moves::MoveMix;
use crate::plan_state::PlanState;
use crate::sampler::{MarginalChain, Sample, SamplerKind, Stats};
use crate::summary::{SummaryInput, summarize_input};

/// Samples per chain the convergence diagnostics look at.
const DIAGNOSTIC_WINDOW: usize = 400;
/// Samples a summary's marginals are computed from.
const MARGINAL_SAMPLES: usize = 1_200;

/// How the daemon samples.
#[derive(Debug, Clone)]
pub struct SamplingSettings {
    pub params: Params,
    pub seed: u64,
    pub chains: usize,
    /// MH steps per chain in a slice.
    pub slice: u64,
    /// MH steps per chain in the first slice after a change, so the first summary is quick.
    pub first_slice: u64,
    pub thin: u64,
    /// Samples per chain kept in the window.
    pub window: usize,
    /// What a summary calls converged.
    pub convergence: Convergence,
    /// Once converged, sampling goes on until this many effective samples (a better MAP and
    /// steadier marginals for little CPU), then stops until the next utterance.
    pub stop_ess: f64,
    /// Stop sampling after this many MH steps per chain without a change, converged or not.
    pub max_steps: u64,
    /// At most one summary per this interval while sampling (plus one per change).
    pub publish_every: Duration,
}

impl Default for SamplingSettings {
    fn default() -> Self {
        SamplingSettings {
            params: Params::default(),
            seed: 1,
            chains: 4,
            slice: 1_500,
            first_slice: 400,
            thin: 25,
            window: 2_000,
            convergence: Convergence::DEFAULT,
            stop_ess: 200.0,
            max_steps: 1_500_000,
            publish_every: Duration::from_millis(200),
        }
    }
}

/// What a slice produced for the bus.
#[derive(Debug, Default)]
pub struct SliceOutput {
    pub summary: Option<PosteriorSummary>,
    pub samples: Vec<PlanSample>,
    /// The slice ended sampling: converged, or the step cap was reached.
    pub idle: bool,
}

pub struct Live {
    pub name: MissionName,
    pub mission: Arc<Mission>,
    pub model: Model,
    chains: Vec<MarginalChain>,
    /// The model changed since the chains last looked at it.
    changed: bool,
    window: Vec<Vec<Sample>>,
    steps_since_change: u64,
    since_change: Instant,
    last_publish: Option<Instant>,
    stats: Stats,
    pub seq: u64,
    pub latest: Option<PosteriorSummary>,
    /// Total samples kept since the mission started (Rerun's `sample` timeline).
    pub sample_count: u64,
    pub settings: SamplingSettings,
}

impl Live {
    pub fn new(name: MissionName, mission: Arc<Mission>, settings: SamplingSettings) -> Live {
        let prior = Prior::Pddl(mission.task().clone());
        let model = Model::new(mission.clone(), prior, settings.params);
        Live {
            name,
            mission,
            model,
            chains: Vec::new(),
            changed: true,
            window: Vec::new(),
            steps_since_change: 0,
            since_change: Instant::now(),
            last_publish: None,
            stats: Stats::default(),
            seq: 0,
            latest: None,
            sample_count: 0,
            settings,
        }
    }

    /// Adds an utterance (already journalled); sampling restarts its window.
    pub fn apply(&mut self, u: &protocol::Utterance, _id: Option<&str>) -> Result<(), mission::ResolveError> {
        self.model.add_utterance(u)?;
        self.changed = true;
        Ok(())
    }

    pub fn utterances(&self) -> usize {
        self.model.observations().len()
    }

    fn seed(&self, chain: usize) -> u64 {
        let mut h: u64 = self.settings.seed ^ 0x51_7c_c1_b7_27_22_0a_95;
        for b in self.name.as_str().bytes() {
            h = (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
        }
        h.wrapping_add((chain as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15))
    }

    /// One slice of sampling: picks up a changed model, runs every chain, and says what to
    /// publish.
    pub fn slice(&mut self, mix: &MoveMix) -> SliceOutput {
        let mut out = SliceOutput::default();
        if self.model.observations().is_empty() {
            out.idle = true;
            return out;
        }
        let fresh = self.changed;
        if fresh {
            if self.chains.is_empty() {
                self.chains = (0..self.settings.chains).map(|c| MarginalChain::new(&self.model, self.seed(c))).collect();
            } else {
                for c in &mut self.chains {
                    c.resync(&self.model);
                }
            }
            self.window = vec![Vec::new(); self.chains.len()];
            self.steps_since_change = 0;
            self.since_change = Instant::now();
            self.changed = false;
        }
        let steps = if fresh { self.settings.first_slice } else { self.settings.slice };
        let thin = self.settings.thin.min(steps).max(1);
        for (c, chain) in self.chains.iter_mut().enumerate() {
            let before = chain.stats;
            let window = &mut self.window[c];
            chain.run(&self.model, mix, steps, thin, |p, d| window.push(Sample { chain: c, plan: p.clone(), log_post: d }));
            let after = chain.stats;
            self.stats.mh_steps += after.mh_steps - before.mh_steps;
            self.stats.proposed += after.proposed - before.proposed;
            self.stats.accepted += after.accepted - before.accepted;
            if window.len() > self.settings.window {
                let excess = window.len() - self.settings.window;
                window.drain(..excess);
            }
            if let Some(last) = window.last() {
                out.samples.push(PlanSample {
                    mission: self.name.to_string(),
                    seq: self.sample_count,
                    chain: c,
                    plan: self.model.to_plan(&last.plan),
                    log_posterior: last.log_post,
                });
            }
        }
        self.sample_count += (steps / thin) * self.chains.len() as u64;
        self.steps_since_change += steps;
        // Diagnostics on the latest samples of each chain (bounded, so a long run stays cheap).
        let traces: Vec<Vec<f64>> = self
            .window
            .iter()
            .map(|w| w[w.len().saturating_sub(DIAGNOSTIC_WINDOW)..].iter().map(|s| s.log_post).collect())
            .collect();
        let rhat = split_rhat(&traces);
        let ess_value = ess(&traces);
        let converged = self.settings.convergence.reached(rhat, ess_value);
        let enough = converged && ess_value.is_some_and(|e| e >= self.settings.stop_ess);
        out.idle = enough || self.steps_since_change >= self.settings.max_steps;
        let due = self.last_publish.is_none_or(|t| t.elapsed() >= self.settings.publish_every);
        if fresh || due || out.idle {
            out.summary = Some(self.summary(rhat, ess_value));
            self.last_publish = Some(Instant::now());
        }
        out
    }

    fn summary(&mut self, rhat: Option<f64>, ess_value: Option<f64>) -> PosteriorSummary {
        let map = self
            .chains
            .iter()
            .map(|c| &c.best)
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .cloned()
            .expect("a live mission has chains");
        // Marginals from at most MARGINAL_SAMPLES samples, spread over the window.
        let all: Vec<&PlanState> = self.window.iter().flatten().map(|s| &s.plan).collect();
        let stride = all.len().div_ceil(MARGINAL_SAMPLES).max(1);
        let plans: Vec<&PlanState> = all.into_iter().step_by(stride).collect();
        let input = SummaryInput {
            plans: &plans,
            map: &map,
            chains: self.chains.len(),
            rhat,
            ess: ess_value,
            stats: self.stats,
            seconds: self.since_change.elapsed().as_secs_f64(),
            convergence: self.settings.convergence,
        };
        self.seq += 1;
        let s = summarize_input(&self.model, &input, SamplerKind::Marginal, self.name.as_str(), self.seq).summary;
        self.latest = Some(s.clone());
        s
    }
}
