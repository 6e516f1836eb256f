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

use crate::diagnostics::Convergence;
use crate::kernel::{ChainState, StepOutcome, mh_step, mh_step_screened, swap_log_acceptance};
use crate::latent::sample_latents;
use crate::model::{Latents, LikelihoodBuf, Model, PlanChecker};
use crate::moves::MoveMix;
use crate::plan_state::PlanState;
use crate::summary::evidence;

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
    /// Marginal sampler: where chains start — random plans only, or every other chain from a
    /// plan built from the dialogue.
    pub starts: Starts,
    /// Marginal sampler: climb from the chains' best plans to the best plan no single move
    /// improves, then shake and climb again, for the MAP (the samples are the chains' own).
    pub polish: bool,
    /// Marginal sampler: rungs of each chain's tempering ladder (1: no tempering), and the
    /// hottest rung's inverse temperature.
    pub rungs: usize,
    pub hottest: f64,
    /// Marginal sampler: the first move mix ([`MoveMix::classic`]) instead of the default.
    pub classic_moves: bool,
    /// Marginal sampler: end the chains before their share of `mh_steps` is spent once they
    /// meet the convergence rule ([`Convergence::DEFAULT`], on the chains' own best plan: the
    /// climbs come after) with at least this effective sample size and as many samples kept,
    /// judged every `1/STOP_CHECKS` of each chain's share once its warm-up is over;
    /// `None`: every chain runs its whole share. The climbs that follow are not cut.
    pub stop_ess: Option<f64>,
}

/// Where the marginal sampler's chains start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Starts {
    /// Every chain from its own random plan (over-dispersed).
    Random,
    /// Odd-numbered chains from the plans [`crate::search::dialogue_starts`] builds, the rest
    /// from random plans.
    Mixed,
}

impl Schedule {
    /// The paper's schedule: 3000 sweeps × 400 MH steps, every 20th sweep kept.
    pub fn paper() -> Schedule {
        Schedule {
            mh_steps: 1_200_000,
            mh_per_sweep: 400,
            thin: 20,
            chains: 1,
            warmup: 0.0,
            threads: 1,
            starts: Starts::Random,
            polish: false,
            rungs: 1,
            hottest: 1.0,
            classic_moves: false,
            stop_ess: None,
        }
    }

    /// The marginal sampler with the same number of MH steps as the paper's schedule, at most
    /// (its chains stop early once converged).
    pub fn marginal() -> Schedule {
        Schedule {
            mh_steps: 1_200_000,
            mh_per_sweep: 0,
            thin: 500,
            chains: 4,
            warmup: 0.25,
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            starts: Starts::Mixed,
            polish: true,
            rungs: 1,
            hottest: 0.25,
            classic_moves: false,
            stop_ess: Some(STOP_ESS),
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
    /// Whether the validator accepts the plan (always true under a uniform prior).
    pub valid: bool,
}

/// The best plan a chain has visited, and the best valid one.
#[derive(Debug, Clone)]
pub struct Best {
    pub plan: PlanState,
    pub log_post: f64,
    pub valid: bool,
    /// The best valid plan visited, with its log posterior.
    pub best_valid: Option<(PlanState, f64)>,
}

impl Best {
    pub fn new(plan: &PlanState, log_post: f64, valid: bool) -> Best {
        let best_valid = valid.then(|| (plan.clone(), log_post));
        Best { plan: plan.clone(), log_post, valid, best_valid }
    }

    /// Keeps `plan` if it beats what was kept.
    pub fn offer(&mut self, plan: &PlanState, log_post: f64, valid: bool) {
        if log_post > self.log_post {
            self.plan.clone_from(plan);
            self.log_post = log_post;
            self.valid = valid;
        }
        if valid && self.best_valid.as_ref().is_none_or(|b| log_post > b.1) {
            self.best_valid = Some((plan.clone(), log_post));
        }
    }

    /// Re-scores the kept plans under a changed model (their log posteriors change with every
    /// utterance).
    fn rescore(&mut self, model: &Model, checker: &mut PlanChecker, buf: &mut LikelihoodBuf) {
        self.plan.grow(model.universe_len());
        self.valid = checker.is_valid(&self.plan);
        self.log_post = model.log_prior(self.valid) + model.log_marginal(&self.plan, buf);
        if let Some((p, lp)) = &mut self.best_valid {
            p.grow(model.universe_len());
            if checker.is_valid(p) {
                *lp = model.log_prior(true) + model.log_marginal(p, buf);
            } else {
                self.best_valid = None;
            }
        }
        if self.valid && self.best_valid.as_ref().is_none_or(|b| self.log_post > b.1) {
            self.best_valid = Some((self.plan.clone(), self.log_post));
        }
    }

    /// The plan and its log posterior.
    pub fn pair(&self) -> (PlanState, f64) {
        (self.plan.clone(), self.log_post)
    }
}

/// Counts of what the chains did.
#[derive(Debug, Clone, Copy, Default, serde::Serialize)]
pub struct Stats {
    pub mh_steps: u64,
    pub proposed: u64,
    pub accepted: u64,
    pub validations: u64,
    pub cache_hits: u64,
    /// Proposals rejected on the prior alone, without their likelihood
    /// ([`StepOutcome::Screened`]; marginal chains only).
    pub screened: u64,
    /// Likelihoods computed by climbs ([`crate::search::climb`]), outside any chain.
    pub climb_evaluations: u64,
}

impl Stats {
    pub fn add(&mut self, o: &Stats) {
        self.mh_steps += o.mh_steps;
        self.proposed += o.proposed;
        self.accepted += o.accepted;
        self.validations += o.validations;
        self.cache_hits += o.cache_hits;
        self.screened += o.screened;
        self.climb_evaluations += o.climb_evaluations;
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
    /// The best plan found (visited by a chain, or reached by climbing from one), with its log
    /// posterior.
    pub map: (PlanState, f64),
    /// What each chain found, for the convergence rule.
    pub chain_bests: Vec<Best>,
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
    pub best: Best,
    pub stats: Stats,
    /// The chain samples `π^beta` (1: the posterior).
    beta: f64,
    /// Steps since the last kept sample (thinning carries across calls to `run`).
    since_kept: u64,
}

impl MarginalChain {
    /// A chain from a random plan.
    pub fn new(model: &Model, seed: u64) -> MarginalChain {
        Self::starting_at(model, seed, None)
    }

    /// A chain from `start`, or from a random plan.
    pub fn starting_at(model: &Model, seed: u64, start: Option<PlanState>) -> MarginalChain {
        let mut rng = Pcg64::seed_from_u64(seed);
        // Incremental checks make revisits cheap already; a cache would cost more than it saves.
        let mut checker = PlanChecker::new(model).without_cache();
        let mut buf = LikelihoodBuf::default();
        let random = random_plan(model.universe_len(), &mut rng);
        let plan = start.filter(|p| !p.is_empty()).unwrap_or(random);
        let (log_lik, log_shape) = scores(model, &plan, &mut buf);
        let state = ChainState::with_shape(plan, log_lik, log_shape, &mut checker);
        let best = Best::new(&state.plan, state.log_density(model), state.valid);
        MarginalChain { proposal: state.plan.clone(), state, rng, checker, buf, best, stats: Stats::default(), beta: 1.0, since_kept: 0 }
    }

    /// The same chain sampling `π^beta` instead (a hotter rung of a tempering ladder).
    pub fn tempered(mut self, beta: f64) -> MarginalChain {
        self.beta = beta;
        self
    }

    pub fn beta(&self) -> f64 {
        self.beta
    }

    /// Exchanges current plans with `other` (a tempering swap); each keeps its temperature.
    pub fn swap_states(&mut self, other: &mut MarginalChain) {
        std::mem::swap(&mut self.state, &mut other.state);
        self.checker.set_current(&self.state.plan);
        other.checker.set_current(&other.state.plan);
    }

    /// Moves the chain to `plan` (a restart from a fresh start, or a plan found by climbing),
    /// keeping what it has seen.
    pub fn jump_to(&mut self, model: &Model, plan: PlanState) {
        self.state.plan = plan;
        self.state.plan.grow(model.universe_len());
        (self.state.log_lik, self.state.log_shape) = scores(model, &self.state.plan, &mut self.buf);
        self.state.valid = self.checker.set_current(&self.state.plan);
        let here = self.state.log_density(model);
        self.best.offer(&self.state.plan, here, self.state.valid);
    }

    /// The chain's own random generator, for choices made on its behalf (a fresh start).
    pub fn rng(&mut self) -> &mut Pcg64 {
        &mut self.rng
    }

    /// Picks up a changed model (an utterance added, the universe grown): the plan keeps its
    /// steps, new elements start outside it, and the cached scores are recomputed.
    pub fn resync(&mut self, model: &Model) {
        self.checker.sync(model);
        self.state.plan.grow(model.universe_len());
        if self.state.plan.is_empty() && model.universe_len() > 0 {
            self.state.plan = random_plan(model.universe_len(), &mut self.rng);
        }
        (self.state.log_lik, self.state.log_shape) = scores(model, &self.state.plan, &mut self.buf);
        self.state.valid = self.checker.set_current(&self.state.plan);
        self.best.rescore(model, &mut self.checker, &mut self.buf);
        let here = self.state.log_density(model);
        self.best.offer(&self.state.plan, here, self.state.valid);
    }

    pub fn log_density(&self, model: &Model) -> f64 {
        self.state.log_density(model)
    }

    /// Runs `steps` MH steps, calling `keep` with the plan, its log posterior and its validity
    /// every `thin` steps.
    pub fn run(&mut self, model: &Model, mix: &MoveMix, steps: u64, thin: u64, mut keep: impl FnMut(&PlanState, f64, bool)) {
        let buf = &mut self.buf;
        let mut log_shape = |p: &PlanState, floor: f64| model.log_shape_prior_above(p, floor);
        let mut log_dialogue = |p: &PlanState| model.log_dialogue(p, buf);
        let before = (self.checker.misses, self.checker.hits);
        for _ in 0..steps {
            let mv = mix.choose(&mut self.rng);
            let outcome = mh_step_screened(
                &mut self.state,
                &mut self.proposal,
                mv,
                model,
                &mut self.checker,
                &mut log_shape,
                &mut log_dialogue,
                self.beta,
                &mut self.rng,
            );
            self.stats.mh_steps += 1;
            match outcome {
                StepOutcome::Accepted => {
                    self.stats.proposed += 1;
                    self.stats.accepted += 1;
                    let d = self.state.log_density(model);
                    self.best.offer(&self.state.plan, d, self.state.valid);
                }
                StepOutcome::Rejected => self.stats.proposed += 1,
                StepOutcome::Screened => {
                    self.stats.proposed += 1;
                    self.stats.screened += 1;
                }
                StepOutcome::Stayed => {}
            }
            self.since_kept += 1;
            if self.since_kept >= thin {
                self.since_kept = 0;
                keep(&self.state.plan, self.state.log_density(model), self.state.valid);
            }
        }
        self.stats.validations += self.checker.misses - before.0;
        self.stats.cache_hits += self.checker.hits - before.1;
    }
}

/// A plan's `log_lik` for a marginal chain, and the shape prior's part of it.
fn scores(model: &Model, plan: &PlanState, buf: &mut LikelihoodBuf) -> (f64, f64) {
    let shape = model.log_shape_prior(plan);
    (model.log_dialogue(plan, buf) + shape, shape)
}

/// Runs the marginal sampler: `schedule.chains` chains on `schedule.threads` threads.
pub fn run_marginal(model: &Model, schedule: &Schedule, seed: u64) -> Run {
    let mut run = MarginalRun::new(model, schedule, seed);
    run.step(model, u64::MAX, schedule.threads);
    run.finish()
}

/// The marginal sampler's chains with another proposal (for tests of the moves).
pub fn run_marginal_with(model: &Model, schedule: &Schedule, seed: u64, mix: MoveMix) -> Run {
    let mut run = MarginalRun::with_mix(model, schedule, seed, mix);
    run.step(model, u64::MAX, schedule.threads);
    run.finish()
}

/// The marginal sampler as a computation that can be advanced a piece at a time — all at once
/// for `inferd infer` ([`run_marginal`]), a slice at a time by the daemon, which runs exactly
/// this once a conversation has settled, so that its plan is the offline one or better. Each
/// piece is a fixed amount of work (likelihoods computed: one per MH step, one per neighbour
/// scored by a climb), and the result does not depend on how the work was cut into pieces, nor
/// on the threads given to each: every chain has its own seeded generator, and a climb cut short
/// goes on from where it stopped.
///
/// The phases:
/// 1. climb from the plans built from the dialogue ([`crate::search::dialogue_starts`]), so the
///    chains that start there start near a top (with [`Starts::Mixed`] and polishing);
/// 2. the chains (each a [`Ladder`], one rung unless tempering): warm-up, then kept samples;
/// 3. climb from each chain's best plan and its two best distinct samples, from the tops of
///    phase 1 again (only two chains start there), and, where no schedule prior acts, from each
///    of those plans compacted ([`Model::compaction`]);
/// 4. shake the best plan and climb again, within the budget set aside for it.
///
/// The climbs' work comes out of the chains' budget, so the whole run does `schedule.mh_steps`,
/// or less where the chains stop early ([`Schedule::stop_ess`]).
pub struct MarginalRun {
    schedule: Schedule,
    seed: u64,
    mix: MoveMix,
    phase: Phase,
    climbs: Climbs,
    checker: PlanChecker,
    buf: LikelihoodBuf,
    built: Vec<PlanState>,
    ladders: Vec<Ladder>,
    samples: Vec<Vec<Sample>>,
    traces: Vec<Vec<f64>>,
    per_rung: u64,
    warmup: u64,
    /// Steps each rung has run.
    done: u64,
    /// The work set aside for the last phase, and what the climbs have used.
    reserve: u64,
    work: u64,
    final_work: u64,
    climbed: Option<(PlanState, f64)>,
    kicks: usize,
    rng: Pcg64,
    elapsed: Duration,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    StartClimbs,
    Chains,
    FinalClimbs,
    Kicks,
    Done,
}

/// Climbs in progress, one after another, each a few rounds at a time.
#[derive(Debug, Clone, Default)]
struct Climbs {
    queue: std::collections::VecDeque<PlanState>,
    current: Option<PlanState>,
    results: Vec<(PlanState, f64)>,
}

/// Rounds of a climb per piece of work (a round scores a whole neighbourhood, ~1000 plans).
const ROUNDS_PER_PIECE: usize = 2;

impl Climbs {
    fn of(starts: &[PlanState]) -> Climbs {
        let mut queue = std::collections::VecDeque::new();
        for s in starts {
            if !s.is_empty() && !queue.contains(s) {
                queue.push_back(s.clone());
            }
        }
        Climbs { queue, current: None, results: Vec::new() }
    }

    /// Climbs until `budget` work is used or every climb has reached its top; true then.
    fn advance(&mut self, model: &Model, checker: &mut PlanChecker, buf: &mut LikelihoodBuf, budget: u64, work: &mut u64) -> bool {
        let start = *work;
        loop {
            if self.current.is_none() {
                self.current = self.queue.pop_front();
            }
            let Some(from) = self.current.take() else { return true };
            let (plan, lp, top) = crate::search::climb(model, checker, buf, &from, ROUNDS_PER_PIECE, work);
            if top {
                self.results.push((plan, lp));
            } else {
                self.current = Some(plan);
            }
            if *work - start >= budget {
                return self.current.is_none() && self.queue.is_empty();
            }
        }
    }

    fn best(&self) -> Option<(PlanState, f64)> {
        self.results.iter().max_by(|a, b| a.1.total_cmp(&b.1)).cloned()
    }
}

impl MarginalRun {
    pub fn new(model: &Model, schedule: &Schedule, seed: u64) -> MarginalRun {
        let mix = if schedule.classic_moves { MoveMix::classic() } else { MoveMix::marginal() };
        Self::with_mix(model, schedule, seed, mix)
    }

    pub fn with_mix(model: &Model, schedule: &Schedule, seed: u64, mix: MoveMix) -> MarginalRun {
        let (phase, climbs, built) = match (schedule.starts, schedule.polish) {
            (Starts::Random, _) => (Phase::Chains, Climbs::default(), Vec::new()),
            (Starts::Mixed, true) => (Phase::StartClimbs, Climbs::of(&crate::search::dialogue_starts(model)), Vec::new()),
            (Starts::Mixed, false) => (Phase::Chains, Climbs::default(), crate::search::dialogue_starts(model)),
        };
        let mut run = MarginalRun {
            schedule: *schedule,
            seed,
            mix,
            phase,
            climbs,
            checker: PlanChecker::new(model),
            buf: LikelihoodBuf::default(),
            built,
            ladders: Vec::new(),
            samples: Vec::new(),
            traces: Vec::new(),
            per_rung: 0,
            warmup: 0,
            done: 0,
            reserve: if schedule.polish { schedule.mh_steps / CLIMB_SHARE } else { 0 },
            work: 0,
            final_work: 0,
            climbed: None,
            kicks: 0,
            rng: Pcg64::seed_from_u64(seed ^ 0x6b69_636b),
            elapsed: Duration::ZERO,
        };
        if run.phase == Phase::Chains {
            run.start_chains(model);
        }
        run
    }

    pub fn is_done(&self) -> bool {
        self.phase == Phase::Done
    }

    /// Work done so far: MH steps plus likelihoods computed by climbs.
    pub fn work_done(&self) -> u64 {
        self.work + self.done * (self.ladders.len() * self.schedule.rungs.max(1)) as u64
    }

    fn start_chains(&mut self, model: &Model) {
        let s = &self.schedule;
        let rungs = s.rungs.max(1);
        let left = s.mh_steps.saturating_sub(self.work + self.reserve).max(s.mh_steps / 2);
        self.per_rung = left / (s.chains * rungs) as u64;
        self.warmup = (self.per_rung as f64 * s.warmup) as u64;
        let built = &self.built;
        self.ladders = (0..s.chains)
            .map(|c| {
                let start = (c % 2 == 1).then(|| built.get(c / 2 % built.len().max(1)).cloned()).flatten();
                let seed = self.seed.wrapping_add(0x9e37_79b9_7f4a_7c15u64.wrapping_mul(c as u64 + 1));
                Ladder::new(model, seed, start, rungs, s.hottest)
            })
            .collect();
        self.samples = vec![Vec::new(); s.chains];
        self.traces = vec![Vec::new(); s.chains];
        self.phase = Phase::Chains;
    }

    /// Does about `budget` work (MH steps, likelihoods), the chains' share on up to `threads`
    /// threads; true once the run is complete.
    pub fn step(&mut self, model: &Model, budget: u64, threads: usize) -> bool {
        let began = Instant::now();
        let mut left = budget;
        while left > 0 && self.phase != Phase::Done {
            let before = self.work_done();
            match self.phase {
                Phase::StartClimbs => {
                    if self.climbs.advance(model, &mut self.checker, &mut self.buf, left, &mut self.work) {
                        let mut built = Vec::new();
                        for (p, _) in std::mem::take(&mut self.climbs).results {
                            if !built.contains(&p) {
                                built.push(p);
                            }
                        }
                        self.built = built;
                        self.start_chains(model);
                    }
                }
                Phase::Chains => self.run_chains(model, left, threads),
                Phase::FinalClimbs => {
                    let mut used = 0;
                    let finished = self.climbs.advance(model, &mut self.checker, &mut self.buf, left, &mut used);
                    self.work += used;
                    self.final_work += used;
                    if finished {
                        self.climbed = self.climbs.best();
                        self.phase = if self.climbed.is_some() { Phase::Kicks } else { Phase::Done };
                    }
                }
                Phase::Kicks => {
                    let enough = self.kicks >= MIN_KICKS && self.final_work >= self.reserve;
                    match self.climbed.take() {
                        Some(best) if !enough && self.kicks < KICKS => {
                            let mut used = 0;
                            let b = crate::search::kick_and_climb(model, &mut self.checker, &mut self.buf, best, 1, KICK_STRENGTH, &mut self.rng, &mut used);
                            self.work += used;
                            self.final_work += used;
                            self.kicks += 1;
                            self.climbed = Some(b);
                        }
                        other => {
                            self.climbed = other;
                            self.phase = Phase::Done;
                        }
                    }
                }
                Phase::Done => {}
            }
            left = left.saturating_sub((self.work_done() - before).max(1));
        }
        self.elapsed += began.elapsed();
        self.phase == Phase::Done
    }

    fn run_chains(&mut self, model: &Model, budget: u64, threads: usize) {
        let per_step = (self.ladders.len() * self.schedule.rungs.max(1)).max(1) as u64;
        let mut n = (budget / per_step).max(1).min(self.per_rung - self.done);
        // Up to the next point where the chains are judged, and no further.
        let every = self.check_every();
        if let Some(every) = every {
            n = n.min(every - self.done % every);
        }
        let (done, warmup, thin) = (self.done, self.warmup, self.schedule.thin);
        let mix = &self.mix;
        let work = |c: usize, ladder: &mut Ladder, samples: &mut Vec<Sample>, trace: &mut Vec<f64>| {
            let warm = n.min(warmup.saturating_sub(done));
            if warm > 0 {
                ladder.run(model, mix, warm, u64::MAX, |_, _, _| {});
            }
            if done + warm == warmup && n > warm {
                // Sampling starts here: thinning counts from the first step after warm-up.
                ladder.start_keeping();
            }
            ladder.run(model, mix, n - warm, thin, |p, d, valid| {
                samples.push(Sample { chain: c, plan: p.clone(), log_post: d, valid });
                trace.push(d);
            });
        };
        let threads = threads.clamp(1, self.ladders.len().max(1));
        if threads == 1 {
            for (c, ((l, s), t)) in self.ladders.iter_mut().zip(&mut self.samples).zip(&mut self.traces).enumerate() {
                work(c, l, s, t);
            }
        } else {
            let per = self.ladders.len().div_ceil(threads);
            std::thread::scope(|scope| {
                for (g, ((ls, ss), ts)) in
                    self.ladders.chunks_mut(per).zip(self.samples.chunks_mut(per)).zip(self.traces.chunks_mut(per)).enumerate()
                {
                    let work = &work;
                    scope.spawn(move || {
                        for (k, ((l, s), t)) in ls.iter_mut().zip(ss.iter_mut()).zip(ts.iter_mut()).enumerate() {
                            work(g * per + k, l, s, t);
                        }
                    });
                }
            });
        }
        self.done += n;
        let judged = every.is_some_and(|e| self.done % e == 0 && self.done > self.warmup);
        if self.done >= self.per_rung || (judged && self.converged_enough()) {
            self.end_chains(model);
        }
    }

    /// The steps per rung between the points where the chains are judged for an early stop;
    /// `None` when they run their whole share.
    fn check_every(&self) -> Option<u64> {
        self.schedule.stop_ess.map(|_| (self.per_rung / STOP_CHECKS).max(1))
    }

    /// Whether the chains have converged, with the effective sample size the schedule asks
    /// for: the rule of every summary, on what they have kept so far and their best plan.
    /// As many samples as that are needed too: the ESS estimate can exceed the sample count.
    fn converged_enough(&self) -> bool {
        let Some(stop_ess) = self.schedule.stop_ess else { return false };
        if (self.samples.iter().map(Vec::len).sum::<usize>() as f64) < stop_ess {
            return false;
        }
        let bests: Vec<Best> = self.ladders.iter().map(Ladder::best).collect();
        let Some(best) = bests.iter().max_by(|a, b| a.log_post.total_cmp(&b.log_post)) else { return false };
        let by_chain: Vec<Vec<&Sample>> = self.samples.iter().map(|s| s.iter().collect()).collect();
        Convergence::DEFAULT.assess(&evidence(&by_chain, &bests), (best.log_post, best.valid)).converged_with_ess(stop_ess)
    }

    fn end_chains(&mut self, model: &Model) {
        if !self.schedule.polish {
            self.phase = Phase::Done;
            return;
        }
        // Each chain's best, and its two best distinct samples: other tops than the one it
        // found best. (The dialogue's starts were climbed from already.)
        let mut starts = Vec::new();
        for (l, samples) in self.ladders.iter().zip(&self.samples) {
            starts.push(l.best().plan);
            let mut mine: Vec<&Sample> = samples.iter().collect();
            mine.sort_by(|a, b| b.log_post.total_cmp(&a.log_post));
            mine.dedup_by(|a, b| a.plan == b.plan);
            starts.extend(mine.iter().take(2).map(|s| s.plan.clone()));
        }
        // The tops climbed from the dialogue's starts, which only some chains start from.
        starts.extend(self.built.iter().cloned());
        // Where no schedule prior acts, each of them compacted too.
        crate::search::add_compacted(model, &mut starts);
        self.climbs = Climbs::of(&starts);
        self.phase = Phase::FinalClimbs;
    }

    /// The finished run's samples, traces, best plan and statistics.
    pub fn finish(self) -> Run {
        let mut stats = Stats::default();
        let mut map: Option<(PlanState, f64)> = None;
        let mut chain_bests = Vec::new();
        for ladder in &self.ladders {
            stats.add(&ladder.stats());
            let best = ladder.best();
            if map.as_ref().is_none_or(|m| best.log_post > m.1) {
                map = Some(best.pair());
            }
            chain_bests.push(best);
        }
        if let Some(c) = self.climbed
            && map.as_ref().is_none_or(|m| c.1 > m.1)
        {
            map = Some(c);
        }
        stats.climb_evaluations = self.work;
        Run {
            samples: self.samples.into_iter().flatten().collect(),
            traces: self.traces,
            map: map.unwrap_or((PlanState::empty(0), f64::NEG_INFINITY)),
            chain_bests,
            stats,
            elapsed: self.elapsed,
        }
    }
}

/// One chain of the marginal sampler with hotter copies of itself (parallel tempering): rung 0
/// samples the posterior and gives every sample; rung `k` samples `π^β_k`, the `β_k` spaced
/// geometrically from 1 down to `hottest`; every [`SWAP_EVERY`] steps neighbouring rungs offer
/// to exchange plans, alternately the even and the odd pairs, each exchange accepted with its
/// Metropolis probability ([`swap_log_acceptance`]), so the joint chain keeps `Π_k π^β_k` and
/// rung 0 the posterior. Hot rungs cross the valid-plan prior's cliff (`e^{αβ}`) and the
/// likelihood's valleys that the cold chain would wait long to cross. One rung is a plain chain.
#[derive(Debug, Clone)]
pub struct Ladder {
    rungs: Vec<MarginalChain>,
    round: u64,
    /// Steps since the last swap offer (carries across calls to `run`).
    since_swap: u64,
    pub swaps_tried: u64,
    pub swaps_accepted: u64,
}

/// Steps each rung runs between swap offers.
pub const SWAP_EVERY: u64 = 100;

impl Ladder {
    pub fn new(model: &Model, seed: u64, start: Option<PlanState>, rungs: usize, hottest: f64) -> Ladder {
        let rungs = (0..rungs.max(1))
            .map(|k| {
                let beta = if k == 0 { 1.0 } else { hottest.powf(k as f64 / (rungs - 1) as f64) };
                // Rung 0 has the ladder's seed, so that one rung is exactly a plain chain.
                let s = seed.wrapping_add((k as u64).wrapping_mul(0xd1b5_4a32_d192_ed03));
                MarginalChain::starting_at(model, s, start.clone()).tempered(beta)
            })
            .collect();
        Ladder { rungs, round: 0, since_swap: 0, swaps_tried: 0, swaps_accepted: 0 }
    }

    /// Runs `steps` MH steps on every rung, calling `keep` with rung 0's plan every `thin` of its
    /// steps.
    pub fn run(&mut self, model: &Model, mix: &MoveMix, steps: u64, thin: u64, mut keep: impl FnMut(&PlanState, f64, bool)) {
        if self.rungs.len() == 1 {
            self.rungs[0].run(model, mix, steps, thin, keep);
            return;
        }
        let mut left = steps;
        while left > 0 {
            let n = left.min(SWAP_EVERY - self.since_swap);
            self.rungs[0].run(model, mix, n, thin, &mut keep);
            for r in &mut self.rungs[1..] {
                r.run(model, mix, n, u64::MAX, |_, _, _| {});
            }
            left -= n;
            self.since_swap += n;
            if self.since_swap == SWAP_EVERY {
                self.since_swap = 0;
                self.swap(model);
            }
        }
    }

    /// Sampling begins: the cold rung's thinning counts from here.
    pub fn start_keeping(&mut self) {
        self.rungs[0].since_kept = 0;
    }

    fn swap(&mut self, model: &Model) {
        let first = (self.round % 2) as usize;
        self.round += 1;
        for k in (first..self.rungs.len() - 1).step_by(2) {
            let (lo, hi) = self.rungs.split_at_mut(k + 1);
            let (a, b) = (&mut lo[k], &mut hi[0]);
            let log_a = swap_log_acceptance(a.beta(), a.log_density(model), b.beta(), b.log_density(model));
            self.swaps_tried += 1;
            if a.rng().random::<f64>().ln() < log_a {
                a.swap_states(b);
                self.swaps_accepted += 1;
                let (da, db) = (a.log_density(model), b.log_density(model));
                let (va, vb) = (a.state.valid, b.state.valid);
                let (pa, pb) = (a.state.plan.clone(), b.state.plan.clone());
                a.best.offer(&pa, da, va);
                b.best.offer(&pb, db, vb);
            }
        }
    }

    /// The best plan any rung visited (and the best valid one).
    pub fn best(&self) -> Best {
        let mut best = self.rungs[0].best.clone();
        for r in &self.rungs[1..] {
            best.offer(&r.best.plan, r.best.log_post, r.best.valid);
            if let Some((p, lp)) = &r.best.best_valid {
                best.offer(p, *lp, true);
            }
        }
        best
    }

    pub fn stats(&self) -> Stats {
        let mut s = Stats::default();
        for r in &self.rungs {
            s.add(&r.stats);
        }
        s
    }

    /// The cold rung.
    pub fn cold(&self) -> &MarginalChain {
        &self.rungs[0]
    }
}

/// Shakes of the climbed plan in a run's last phase (at least, at most), and random moves per
/// shake.
pub const KICKS: usize = 12;
pub const MIN_KICKS: usize = 2;
pub const KICK_STRENGTH: usize = 3;

/// The final climb's share of a run's budget: one part in this many.
pub const CLIMB_SHARE: u64 = 8;

/// The effective sample size at which converged chains stop early ([`Schedule::stop_ess`]):
/// the daemon's live chains stop at the same figure.
pub const STOP_ESS: f64 = 200.0;

/// How often the chains are judged for an early stop: at the end of every one of this many
/// equal parts of each chain's share (rounded down) that ends after its warm-up, about 15 with
/// the default warm-up. Fixed points of each chain's own run, so the result does not depend on
/// how a caller cuts the run into pieces.
pub const STOP_CHECKS: u64 = 20;

/// The paper sampler's chain: the plan and the latent steps.
#[derive(Debug, Clone)]
pub struct PaperChain {
    pub state: ChainState,
    proposal: PlanState,
    pub latents: Latents,
    rng: Pcg64,
    checker: PlanChecker,
    buf: LikelihoodBuf,
    pub best: Best,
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
        PaperChain { best: Best::new(&state.plan, d, state.valid), proposal: state.plan.clone(), state, latents, rng, checker, buf, stats: Stats::default() }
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
                mh_step(&mut self.state, &mut self.proposal, mv, model, &mut self.checker, &mut log_lik, 1.0, &mut self.rng);
            self.stats.mh_steps += 1;
            match outcome {
                StepOutcome::Accepted => {
                    self.stats.proposed += 1;
                    self.stats.accepted += 1;
                }
                StepOutcome::Rejected | StepOutcome::Screened => self.stats.proposed += 1,
                StepOutcome::Stayed => {}
            }
        }
        self.stats.validations += self.checker.misses - before.0;
        self.stats.cache_hits += self.checker.hits - before.1;
        let d = model.log_prior(self.state.valid) + model.log_marginal(&self.state.plan, &mut self.buf);
        self.best.offer(&self.state.plan, d, self.state.valid);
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
            samples.push(Sample { chain: 0, plan: chain.state.plan.clone(), log_post: d, valid: chain.state.valid });
            trace.push(d);
        }
    }
    Run {
        samples,
        traces: vec![trace],
        map: chain.best.pair(),
        chain_bests: vec![chain.best.clone()],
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
