//! The two samplers.
//!
//! - **paper** ([`PaperChain`]): the seed paper's schedule — Gibbs sweeps alternating the
//!   latent steps `s_t` (drawn exactly, see [`crate::latent`]) and the plan, the plan updated
//!   by 400 Metropolis-Hastings steps of the paper's moves per sweep, 3000 sweeps, every 20th
//!   sweep's plan kept. One chain.
//! - **marginal** ([`MarginalChain`], the default): the latent steps summed out exactly, so
//!   each MH step scores a plan by its marginal likelihood; richer moves ([`MoveMix::marginal`]);
//!   several chains from dispersed starting plans, on threads, so that split R-hat and ESS
//!   can say whether they agree.

use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use crate::kernel::{ChainState, StepOutcome, mh_step};
use crate::latent::sample_latents;
use crate::model::{Latents, LikelihoodBuf, Model, PlanChecker};
use crate::moves::MoveMix;
use crate::plan_state::PlanState;

#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SamplerKind {
    /// The seed paper's Gibbs + Metropolis-Hastings schedule, reproduced faithfully.
    Paper,
    /// Latent steps summed out, richer moves, several chains (the default).
    Marginal,
}

impl SamplerKind {
    /// Every sampler, by the name the command line and JSON use.
    pub const ALL: [SamplerKind; 2] = [SamplerKind::Paper, SamplerKind::Marginal];

    pub fn name(self) -> &'static str {
        match self {
            SamplerKind::Paper => "paper",
            SamplerKind::Marginal => "marginal",
        }
    }
}

impl std::str::FromStr for SamplerKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        SamplerKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| format!("no sampler `{s}` (paper or marginal)"))
    }
}

impl std::fmt::Display for SamplerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// How much sampling to do.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Schedule {
    /// Total MH steps over all chains (the paper: 3000 × 400 = 1.2 M).
    pub mh_steps: u64,
    /// Paper sampler: MH steps per Gibbs sweep (400).
    pub mh_per_sweep: u64,
    /// Keep one sample every `thin` sweeps (paper) or MH steps (marginal).
    pub thin: u64,
    /// Marginal sampler: chains, and the fraction of each chain discarded as warm-up.
    pub chains: usize,
    pub warmup: f64,
    /// Threads the chains share.
    pub threads: usize,
}

impl Schedule {
    /// The paper's schedule: 3000 sweeps × 400 MH steps, every 20th sweep kept.
    pub fn paper() -> Schedule {
        Schedule { mh_steps: 1_200_000, mh_per_sweep: 400, thin: 20, chains: 1, warmup: 0.0, threads: 1 }
    }

    /// The marginal sampler with the same number of MH steps as the paper's schedule.
    pub fn marginal() -> Schedule {
        Schedule {
            mh_steps: 1_200_000,
            mh_per_sweep: 0,
            thin: 500,
            chains: 4,
            warmup: 0.25,
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
        }
    }

    pub fn for_kind(kind: SamplerKind) -> Schedule {
        match kind {
            SamplerKind::Paper => Schedule::paper(),
            SamplerKind::Marginal => Schedule::marginal(),
        }
    }

    /// The same schedule with the MH-step budget scaled by `factor` (for a `--budget`).
    pub fn scaled(mut self, factor: f64) -> Schedule {
        self.mh_steps = ((self.mh_steps as f64) * factor).max(1.0) as u64;
        self.thin = ((self.thin as f64) * factor.min(1.0)).max(1.0) as u64;
        self
    }
}

/// A kept sample.
#[derive(Debug, Clone)]
pub struct Sample {
    pub chain: usize,
    pub plan: PlanState,
    /// Marginal log posterior (prior + marginal likelihood), comparable across samplers.
    pub log_post: f64,
}

/// Counts of what the chains did.
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct Stats {
    pub mh_steps: u64,
    pub proposed: u64,
    pub accepted: u64,
    pub validations: u64,
    pub cache_hits: u64,
}

impl Stats {
    pub fn add(&mut self, o: &Stats) {
        self.mh_steps += o.mh_steps;
        self.proposed += o.proposed;
        self.accepted += o.accepted;
        self.validations += o.validations;
        self.cache_hits += o.cache_hits;
    }

    pub fn acceptance(&self) -> f64 {
        if self.proposed == 0 { 0.0 } else { self.accepted as f64 / self.proposed as f64 }
    }
}

/// The result of sampling.
#[derive(Debug, Clone)]
pub struct Run {
    pub samples: Vec<Sample>,
    /// The marginal log posterior of each chain's kept samples, in order.
    pub traces: Vec<Vec<f64>>,
    /// The best plan any chain visited, with its log posterior.
    pub map: (PlanState, f64),
    pub stats: Stats,
    pub elapsed: Duration,
}

/// A dispersed starting plan: each element in with probability ¾, in a random number of
/// random steps.
pub fn random_plan(n: usize, rng: &mut impl Rng) -> PlanState {
    loop {
        let members: Vec<usize> = (0..n).filter(|_| rng.random_bool(0.75)).collect();
        if members.is_empty() {
            if n == 0 {
                return PlanState::empty(0);
            }
            continue;
        }
        let k = rng.random_range(1..=members.len());
        let mut steps = vec![Vec::new(); k];
        // Every step gets one element, the rest go anywhere.
        let mut shuffled = members.clone();
        for i in (1..shuffled.len()).rev() {
            shuffled.swap(i, rng.random_range(0..=i));
        }
        for (i, x) in shuffled.into_iter().enumerate() {
            let j = if i < k { i } else { rng.random_range(0..k) };
            steps[j].push(x);
        }
        return PlanState::from_steps(n, &steps);
    }
}

/// One chain of the marginal sampler. It can be extended as the model grows (the daemon adds
/// utterances to a running chain): see [`MarginalChain::resync`].
#[derive(Debug, Clone)]
pub struct MarginalChain {
    pub state: ChainState,
    proposal: PlanState,
    rng: Pcg64,
    checker: PlanChecker,
    buf: LikelihoodBuf,
    pub best: (PlanState, f64),
    pub stats: Stats,
}

impl MarginalChain {
    pub fn new(model: &Model, seed: u64) -> MarginalChain {
        let mut rng = Pcg64::seed_from_u64(seed);
        // Incremental checks make revisits cheap already; a cache would cost more than it saves.
        let mut checker = PlanChecker::new(model).without_cache();
        let mut buf = LikelihoodBuf::default();
        let plan = random_plan(model.universe_len(), &mut rng);
        let log_lik = model.log_marginal(&plan, &mut buf);
        let state = ChainState::new(plan, log_lik, &mut checker);
        let best = (state.plan.clone(), state.log_density(model));
        MarginalChain { proposal: state.plan.clone(), state, rng, checker, buf, best, stats: Stats::default() }
    }

    /// Picks up a changed model (an utterance added, the universe grown): the plan keeps its
    /// steps, new elements start outside it, and the cached scores are recomputed.
    pub fn resync(&mut self, model: &Model) {
        self.checker.sync(model);
        self.state.plan.grow(model.universe_len());
        if self.state.plan.is_empty() && model.universe_len() > 0 {
            self.state.plan = random_plan(model.universe_len(), &mut self.rng);
        }
        self.state.log_lik = model.log_marginal(&self.state.plan, &mut self.buf);
        self.state.valid = self.checker.set_current(&self.state.plan);
        self.best.0.grow(model.universe_len());
        let best_lik = model.log_marginal(&self.best.0, &mut self.buf);
        let best_valid = self.checker.is_valid(&self.best.0);
        self.best.1 = model.log_prior(best_valid) + best_lik;
        let here = self.state.log_density(model);
        if here > self.best.1 {
            self.best = (self.state.plan.clone(), here);
        }
    }

    pub fn log_density(&self, model: &Model) -> f64 {
        self.state.log_density(model)
    }

    /// Runs `steps` MH steps, calling `keep` with the plan and its log posterior every
    /// `thin` steps.
    pub fn run(&mut self, model: &Model, mix: &MoveMix, steps: u64, thin: u64, mut keep: impl FnMut(&PlanState, f64)) {
        let buf = &mut self.buf;
        let mut log_lik = |p: &PlanState| model.log_marginal(p, buf);
        let before = (self.checker.misses, self.checker.hits);
        for i in 1..=steps {
            let mv = mix.choose(&mut self.rng);
            let outcome =
                mh_step(&mut self.state, &mut self.proposal, mv, model, &mut self.checker, &mut log_lik, &mut self.rng);
            self.stats.mh_steps += 1;
            match outcome {
                StepOutcome::Accepted => {
                    self.stats.proposed += 1;
                    self.stats.accepted += 1;
                    let d = self.state.log_density(model);
                    if d > self.best.1 {
                        self.best = (self.state.plan.clone(), d);
                    }
                }
                StepOutcome::Rejected => self.stats.proposed += 1,
                StepOutcome::Stayed => {}
            }
            if i % thin == 0 {
                keep(&self.state.plan, self.state.log_density(model));
            }
        }
        self.stats.validations += self.checker.misses - before.0;
        self.stats.cache_hits += self.checker.hits - before.1;
    }
}

/// Runs the marginal sampler: `schedule.chains` chains on `schedule.threads` threads.
pub fn run_marginal(model: &Model, schedule: &Schedule, seed: u64) -> Run {
    run_marginal_with(model, schedule, seed, &MoveMix::marginal())
}

/// The marginal sampler's chains with another proposal (for tests of the moves).
pub fn run_marginal_with(model: &Model, schedule: &Schedule, seed: u64, mix: &MoveMix) -> Run {
    let start = Instant::now();
    let per_chain = schedule.mh_steps / schedule.chains as u64;
    let warmup = (per_chain as f64 * schedule.warmup) as u64;
    let chains: Vec<MarginalChain> = (0..schedule.chains)
        .map(|c| MarginalChain::new(model, seed.wrapping_add(0x9e37_79b9_7f4a_7c15u64.wrapping_mul(c as u64 + 1))))
        .collect();
    let threads = schedule.threads.clamp(1, schedule.chains.max(1));
    let results: Vec<(MarginalChain, Vec<Sample>, Vec<f64>)> = std::thread::scope(|scope| {
        let mut groups: Vec<Vec<(usize, MarginalChain)>> = (0..threads).map(|_| Vec::new()).collect();
        for (c, chain) in chains.into_iter().enumerate() {
            groups[c % threads].push((c, chain));
        }
        let handles: Vec<_> = groups
            .into_iter()
            .map(|group| {
                scope.spawn(move || {
                    group
                        .into_iter()
                        .map(|(c, mut chain)| {
                            chain.run(model, mix, warmup, u64::MAX, |_, _| {});
                            let mut samples = Vec::new();
                            let mut trace = Vec::new();
                            chain.run(model, mix, per_chain - warmup, schedule.thin, |p, d| {
                                samples.push(Sample { chain: c, plan: p.clone(), log_post: d });
                                trace.push(d);
                            });
                            (c, chain, samples, trace)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        let mut all: Vec<_> = handles.into_iter().flat_map(|h| h.join().expect("a chain panicked")).collect();
        all.sort_by_key(|r| r.0);
        all.into_iter().map(|(_, ch, s, t)| (ch, s, t)).collect()
    });
    let mut stats = Stats::default();
    let mut samples = Vec::new();
    let mut traces = Vec::new();
    let mut map: Option<(PlanState, f64)> = None;
    for (chain, s, t) in results {
        stats.add(&chain.stats);
        samples.extend(s);
        traces.push(t);
        if map.as_ref().is_none_or(|m| chain.best.1 > m.1) {
            map = Some(chain.best.clone());
        }
    }
    Run { samples, traces, map: map.unwrap_or((PlanState::empty(0), f64::NEG_INFINITY)), stats, elapsed: start.elapsed() }
}

/// The paper sampler's chain: the plan and the latent steps.
#[derive(Debug, Clone)]
pub struct PaperChain {
    pub state: ChainState,
    proposal: PlanState,
    pub latents: Latents,
    rng: Pcg64,
    checker: PlanChecker,
    buf: LikelihoodBuf,
    pub best: (PlanState, f64),
    pub stats: Stats,
}

impl PaperChain {
    pub fn new(model: &Model, seed: u64) -> PaperChain {
        let mut rng = Pcg64::seed_from_u64(seed);
        let mut checker = PlanChecker::new(model);
        let plan = random_plan(model.universe_len(), &mut rng);
        let latents = sample_latents(model, &plan, &mut rng);
        let log_lik = model.log_conditional(&plan, &latents);
        let state = ChainState::new(plan, log_lik, &mut checker);
        let mut buf = LikelihoodBuf::default();
        let d = model.log_prior(state.valid) + model.log_marginal(&state.plan, &mut buf);
        PaperChain { best: (state.plan.clone(), d), proposal: state.plan.clone(), state, latents, rng, checker, buf, stats: Stats::default() }
    }

    /// One Gibbs sweep: the latent steps given the plan, then `mh` MH steps on the plan given
    /// the latent steps. Returns the plan's marginal log posterior afterwards.
    pub fn sweep(&mut self, model: &Model, mix: &MoveMix, mh: u64) -> f64 {
        self.latents = sample_latents(model, &self.state.plan, &mut self.rng);
        self.state.log_lik = model.log_conditional(&self.state.plan, &self.latents);
        let latents = &self.latents;
        let mut log_lik = |p: &PlanState| model.log_conditional(p, latents);
        let before = (self.checker.misses, self.checker.hits);
        for _ in 0..mh {
            let mv = mix.choose(&mut self.rng);
            let outcome =
                mh_step(&mut self.state, &mut self.proposal, mv, model, &mut self.checker, &mut log_lik, &mut self.rng);
            self.stats.mh_steps += 1;
            match outcome {
                StepOutcome::Accepted => {
                    self.stats.proposed += 1;
                    self.stats.accepted += 1;
                }
                StepOutcome::Rejected => self.stats.proposed += 1,
                StepOutcome::Stayed => {}
            }
        }
        self.stats.validations += self.checker.misses - before.0;
        self.stats.cache_hits += self.checker.hits - before.1;
        let d = model.log_prior(self.state.valid) + model.log_marginal(&self.state.plan, &mut self.buf);
        if d > self.best.1 {
            self.best = (self.state.plan.clone(), d);
        }
        d
    }
}

/// Runs the paper sampler on one thread.
pub fn run_paper(model: &Model, schedule: &Schedule, seed: u64) -> Run {
    let start = Instant::now();
    let mix = MoveMix::paper();
    let mut chain = PaperChain::new(model, seed);
    let sweeps = (schedule.mh_steps / schedule.mh_per_sweep.max(1)).max(1);
    let mut samples = Vec::new();
    let mut trace = Vec::new();
    for g in 1..=sweeps {
        let d = chain.sweep(model, &mix, schedule.mh_per_sweep);
        if g % schedule.thin == 0 {
            samples.push(Sample { chain: 0, plan: chain.state.plan.clone(), log_post: d });
            trace.push(d);
        }
    }
    Run {
        samples,
        traces: vec![trace],
        map: chain.best.clone(),
        stats: chain.stats,
        elapsed: start.elapsed(),
    }
}

/// Runs the chosen sampler.
pub fn run(kind: SamplerKind, model: &Model, schedule: &Schedule, seed: u64) -> Run {
    match kind {
        SamplerKind::Paper => run_paper(model, schedule, seed),
        SamplerKind::Marginal => run_marginal(model, schedule, seed),
    }
}
