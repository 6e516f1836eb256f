//! A live mission: its model, its chains, and the window of samples since the model last
//! changed. The sampler pool runs it in slices; each slice may publish a summary.

use std::sync::Arc;
use std::time::{Duration, Instant};

use mission::Mission;
use protocol::keys::MissionName;
use protocol::messages::{PlanSample, PosteriorSummary};

use inference::diagnostics::{Assessment, Convergence};
use inference::model::{Model, Params, PlanChecker, Prior};
use inference::moves::MoveMix;
use inference::plan_state::PlanState;
use inference::sampler::{MarginalChain, MarginalRun, STOP_ESS, Sample, SamplerKind, Schedule, Stats};
use inference::search::dialogue_starts;
use inference::summary::{SummaryInput, evidence, summarize, summarize_input};

/// Samples per chain the convergence diagnostics look at.
const DIAGNOSTIC_WINDOW: usize = 400;
/// Samples a summary's marginals are computed from.
const MARGINAL_SAMPLES: usize = 1_200;
/// Samples the questions are computed from (their cost grows with samples × features).
const QUESTION_SAMPLES: usize = 400;
/// Questions published per update.
const QUESTIONS: usize = 3;
/// While sampling, questions are recomputed at most this often (and with the last summary).
const QUESTIONS_EVERY: Duration = Duration::from_secs(1);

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
    /// Stop the live chains after this many MH steps per chain without a change, converged or
    /// not, and start the offline run. Chains that have not agreed by then mostly hold modes
    /// they do not cross, and the offline run is what the conversation ends on: past this, live
    /// steps only delay it (stop 36: at 500k rather than 1.5M, agreement after the last
    /// utterance came 2–3× sooner in `inferd bench --live`).
    pub max_steps: u64,
    /// At most one summary per this interval while sampling (plus one per change).
    pub publish_every: Duration,
    /// Once the chains have converged (or reached the step cap), the offline sampler's run
    /// before the mission rests — exactly `inferd infer`'s with this schedule and `seed`, so the
    /// plan a settled conversation ends on is the offline one or better; `None`: rest at once.
    pub final_run: Option<Schedule>,
    /// Work (MH steps, likelihoods) per slice of the final run: a new utterance waits at most one.
    pub final_slice: u64,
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
            stop_ess: STOP_ESS,
            max_steps: 500_000,
            publish_every: Duration::from_millis(200),
            final_run: Some(Schedule::marginal()),
            final_slice: 20_000,
        }
    }
}

/// What a slice produced for the bus.
#[derive(Debug, Default)]
pub struct SliceOutput {
    pub summary: Option<PosteriorSummary>,
    /// What to ask the team, when it changed with this summary.
    pub questions: Option<protocol::Questions>,
    pub samples: Vec<PlanSample>,
    /// The slice ended sampling: converged, or the step cap was reached.
    pub idle: bool,
}

pub struct Live {
    pub name: MissionName,
    pub mission: Arc<Mission>,
    pub model: Model,
    /// The utterances the model holds, in order, with their ids (a correction replaces one).
    dialogue: Vec<(Option<String>, protocol::Utterance)>,
    chains: Vec<MarginalChain>,
    /// The model changed since the chains last looked at it.
    changed: bool,
    /// The offline run, once the chains have converged on the current dialogue.
    final_run: Option<MarginalRun>,
    /// Validity of the plan to be returned, for the convergence rule.
    checker: Option<PlanChecker>,
    window: Vec<Vec<Sample>>,
    /// Sampling stopped for want of a change; the window has been released.
    resting: bool,
    steps_since_change: u64,
    since_change: Instant,
    last_publish: Option<Instant>,
    stats: Stats,
    pub seq: u64,
    pub latest: Option<PosteriorSummary>,
    /// Total samples kept since the mission started (Rerun's `sample` timeline).
    pub sample_count: u64,
    /// The questions last published, and when they were computed.
    questions: Option<(protocol::Questions, Instant)>,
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
            dialogue: Vec::new(),
            chains: Vec::new(),
            changed: true,
            final_run: None,
            checker: None,
            window: Vec::new(),
            resting: false,
            steps_since_change: 0,
            since_change: Instant::now(),
            last_publish: None,
            stats: Stats::default(),
            seq: 0,
            latest: None,
            sample_count: 0,
            questions: None,
            settings,
        }
    }

    /// Adds an utterance (already journalled); sampling restarts its window.
    pub fn apply(&mut self, u: &protocol::Utterance, id: Option<&str>) -> Result<(), mission::ResolveError> {
        self.model.add_utterance(u)?;
        self.dialogue.push((id.map(str::to_string), u.clone()));
        self.changed = true;
        Ok(())
    }

    /// Replaces the utterance with id `id` (a chat line's tags, corrected by a person): the
    /// model is rebuilt on the corrected dialogue and the chains start again, since the
    /// universe may have lost elements. An id it does not hold is added as a new utterance.
    pub fn correct(&mut self, u: &protocol::Utterance, id: Option<&str>) -> Result<(), mission::ResolveError> {
        let Some(at) = self.dialogue.iter().position(|(i, _)| i.is_some() && i.as_deref() == id) else {
            return self.apply(u, id);
        };
        let mut dialogue = self.dialogue.clone();
        dialogue[at].1 = u.clone();
        let mut model = Model::new(self.mission.clone(), self.model.prior().clone(), self.model.params());
        for (_, u) in &dialogue {
            model.add_utterance(u)?;
        }
        self.model = model;
        self.dialogue = dialogue;
        self.chains.clear();
        self.checker = None;
        self.final_run = None;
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

    /// One slice of sampling: picks up a changed model, runs every chain — on up to
    /// `threads` threads, when the pool has cores to spare — and says what to publish. The
    /// result does not depend on `threads`: each chain has its own seeded generator.
    pub fn slice(&mut self, mix: &MoveMix, threads: usize) -> SliceOutput {
        let mut out = SliceOutput::default();
        if self.model.observations().is_empty() {
            out.idle = true;
            return out;
        }
        let fresh = self.changed;
        if !fresh && self.resting {
            out.idle = true;
            return out;
        }
        if fresh {
            // A new utterance: the offline run of the old dialogue is moot.
            self.final_run = None;
        } else if self.final_run.is_some() {
            return self.finish_slice(threads);
        }
        if fresh {
            // As offline (`sampler::run_marginal`): every other chain from a plan built from the
            // dialogue as it now stands, the rest where they were (or from a random plan), so
            // that chains carried into a wrong region by early utterances meet chains that were
            // not, and agreement means something.
            let built = dialogue_starts(&self.model);
            if self.chains.is_empty() {
                self.chains = (0..self.settings.chains).map(|c| MarginalChain::new(&self.model, self.seed(c))).collect();
            }
            for (c, chain) in self.chains.iter_mut().enumerate() {
                chain.resync(&self.model);
                if c % 2 == 1
                    && let Some(start) = built.get(c / 2 % built.len().max(1))
                {
                    chain.jump_to(&self.model, start.clone());
                }
            }
            match &mut self.checker {
                Some(c) => c.sync(&self.model),
                None => self.checker = Some(PlanChecker::new(&self.model)),
            }
            self.window = vec![Vec::new(); self.chains.len()];
            self.resting = false;
            self.steps_since_change = 0;
            self.since_change = Instant::now();
            self.changed = false;
        }
        let steps = if fresh { self.settings.first_slice } else { self.settings.slice };
        let thin = self.settings.thin.min(steps).max(1);
        let before: Vec<Stats> = self.chains.iter().map(|c| c.stats).collect();
        let model = &self.model;
        let run = |c: usize, chain: &mut MarginalChain, window: &mut Vec<Sample>| {
            chain.run(model, mix, steps, thin, |p, d, valid| window.push(Sample { chain: c, plan: p.clone(), log_post: d, valid }));
        };
        let threads = threads.clamp(1, self.chains.len().max(1));
        if threads == 1 {
            for (c, (chain, window)) in self.chains.iter_mut().zip(&mut self.window).enumerate() {
                run(c, chain, window);
            }
        } else {
            let per = self.chains.len().div_ceil(threads);
            std::thread::scope(|scope| {
                for (g, (chains, windows)) in self.chains.chunks_mut(per).zip(self.window.chunks_mut(per)).enumerate() {
                    scope.spawn(move || {
                        for (k, (chain, window)) in chains.iter_mut().zip(windows).enumerate() {
                            run(g * per + k, chain, window);
                        }
                    });
                }
            });
        }
        for (c, chain) in self.chains.iter().enumerate() {
            let (before, after) = (before[c], chain.stats);
            self.stats.mh_steps += after.mh_steps - before.mh_steps;
            self.stats.proposed += after.proposed - before.proposed;
            self.stats.accepted += after.accepted - before.accepted;
            self.stats.screened += after.screened - before.screened;
            let window = &mut self.window[c];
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
        let assessment = self.assess();
        let enough = assessment.converged_with_ess(self.settings.stop_ess);
        let done = enough || self.steps_since_change >= self.settings.max_steps;
        // Converged (or at the cap): before resting, the offline run, unless there is none.
        if done && let Some(schedule) = &self.settings.final_run {
            self.final_run = Some(MarginalRun::new(&self.model, schedule, self.settings.seed));
        }
        out.idle = done && self.final_run.is_none();
        let due = self.last_publish.is_none_or(|t| t.elapsed() >= self.settings.publish_every);
        if fresh || due || done {
            out.summary = Some(self.summary(&assessment, out.idle));
            self.last_publish = Some(Instant::now());
            let stale = self.questions.as_ref().is_none_or(|(_, at)| at.elapsed() >= QUESTIONS_EVERY);
            if stale || out.idle {
                let plans: Vec<&PlanState> = self.window.iter().flatten().map(|s| &s.plan).collect();
                out.questions = next_questions(&self.model, &self.name, self.seq, &plans, &mut self.questions);
            }
        }
        if out.idle {
            self.rest();
        }
        out
    }

    /// One piece of the offline run; once it is complete, the mission's last summary — the
    /// offline run's, or the live chains' best plan where that is better — and rest.
    fn finish_slice(&mut self, threads: usize) -> SliceOutput {
        let mut out = SliceOutput::default();
        let run = self.final_run.as_mut().expect("a final run is under way");
        if !run.step(&self.model, self.settings.final_slice, threads) {
            return out;
        }
        let mut run = self.final_run.take().expect("a final run is under way").finish();
        let live = self.map();
        if live.1 > run.map.1 {
            run.map = live;
        }
        run.elapsed = self.since_change.elapsed();
        run.stats.add(&self.stats);
        self.seq += 1;
        let s = summarize(&self.model, &run, SamplerKind::Marginal, self.name.as_str(), self.seq).summary;
        self.latest = Some(s.clone());
        out.summary = Some(s);
        let plans: Vec<&PlanState> = run.samples.iter().map(|s| &s.plan).collect();
        out.questions = next_questions(&self.model, &self.name, self.seq, &plans, &mut self.questions);
        self.last_publish = Some(Instant::now());
        out.idle = true;
        self.rest();
        out
    }

    /// The last summary is made; until the next utterance the window is dead weight (up to
    /// `window` plans per chain), and a daemon holds many idle missions.
    fn rest(&mut self) {
        self.window = Vec::new();
        self.resting = true;
    }

    /// The questions last published.
    pub fn questions(&self) -> Option<&protocol::Questions> {
        self.questions.as_ref().map(|(q, _)| q)
    }

    /// The best plan any chain visited.
    fn map(&self) -> (PlanState, f64) {
        self.chains.iter().map(|c| c.best.pair()).max_by(|a, b| a.1.total_cmp(&b.1)).expect("a live mission has chains")
    }

    /// The convergence rule on each chain's latest samples (bounded, so a long run stays cheap).
    fn assess(&mut self) -> Assessment {
        let (plan, lp) = self.map();
        let valid = self.checker.get_or_insert_with(|| PlanChecker::new(&self.model)).is_valid(&plan);
        let recent: Vec<Vec<&Sample>> = self.window.iter().map(|w| w[w.len().saturating_sub(DIAGNOSTIC_WINDOW)..].iter().collect()).collect();
        let bests: Vec<_> = self.chains.iter().map(|c| c.best.clone()).collect();
        self.settings.convergence.assess(&evidence(&recent, &bests), (lp, valid))
    }

    fn summary(&mut self, assessment: &Assessment, stopped: bool) -> PosteriorSummary {
        let map = self.map();
        // Marginals from at most MARGINAL_SAMPLES samples, spread over the window.
        let all: Vec<&PlanState> = self.window.iter().flatten().map(|s| &s.plan).collect();
        let stride = all.len().div_ceil(MARGINAL_SAMPLES).max(1);
        let plans: Vec<&PlanState> = all.into_iter().step_by(stride).collect();
        let input = SummaryInput {
            plans: &plans,
            map: &map,
            chains: self.chains.len(),
            assessment,
            stats: self.stats,
            seconds: self.since_change.elapsed().as_secs_f64(),
            convergence: self.settings.convergence,
            stopped,
        };
        self.seq += 1;
        let s = summarize_input(&self.model, &input, SamplerKind::Marginal, self.name.as_str(), self.seq).summary;
        self.latest = Some(s.clone());
        s
    }
}

/// The questions the samples ask, if they differ from the `last` published (other questions,
/// or a gain that moved by a tenth of a bit); `last` is updated.
fn next_questions(model: &Model, name: &MissionName, seq: u64, plans: &[&PlanState], last: &mut Option<(protocol::Questions, Instant)>) -> Option<protocol::Questions> {
    let stride = plans.len().div_ceil(QUESTION_SAMPLES).max(1);
    let thinned: Vec<&PlanState> = plans.iter().copied().step_by(stride).collect();
    let asked = inference::questions::ask(model, &thinned, QUESTIONS);
    let q = protocol::Questions { mission: name.to_string(), seq, questions: asked };
    let same = last.as_ref().is_some_and(|(old, _)| {
        old.questions.len() == q.questions.len()
            && old.questions.iter().zip(&q.questions).all(|(a, b)| a.about == b.about && (a.gain_bits - b.gain_bits).abs() < 0.1)
    });
    let at = Instant::now();
    if same {
        if let Some((_, t)) = last {
            *t = at;
        }
        return None;
    }
    *last = Some((q.clone(), at));
    Some(q)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rescue() -> Arc<Mission> {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../missions/rescue");
        Arc::new(Mission::load(&dir).expect("the rescue mission loads"))
    }

    fn utterance(text: &str) -> protocol::Utterance {
        text.parse().expect("valid notation")
    }

    /// Slices until the mission rests, returning the last summary.
    fn run_until_idle(live: &mut Live, mix: &MoveMix) -> PosteriorSummary {
        let mut last = None;
        for _ in 0..1_000 {
            let out = live.slice(mix, 1);
            last = out.summary.or(last);
            if out.idle {
                return last.expect("a slice that ends sampling publishes a summary");
            }
        }
        panic!("the mission never came to rest");
    }

    #[test]
    fn a_slice_on_several_threads_draws_the_same_samples_as_on_one() {
        let mix = MoveMix::marginal();
        let runs: Vec<(Vec<PlanSample>, PosteriorSummary)> = [1, 2, 3]
            .iter()
            .map(|&threads| {
                let mut live = Live::new(MissionName::new("same").unwrap(), rescue(), SamplingSettings::default());
                live.apply(&utterance("({ST(rr,B), ST(br,G)}, {ST(rm,B)})"), None).unwrap();
                live.apply(&utterance("({ST(mech,G)}, {ST(bm,G)})"), None).unwrap();
                let mut samples = Vec::new();
                let mut summary = None;
                for _ in 0..3 {
                    let out = live.slice(&mix, threads);
                    samples.extend(out.samples);
                    summary = out.summary.or(summary);
                }
                (samples, summary.expect("the first slice publishes"))
            })
            .collect();
        for (samples, summary) in &runs[1..] {
            assert_eq!(samples, &runs[0].0);
            assert_eq!(summary.plan, runs[0].1.plan);
            assert_eq!(summary.marginals, runs[0].1.marginals);
            assert_eq!(summary.diagnostics.rhat, runs[0].1.diagnostics.rhat);
        }
        assert!(runs[0].0.len() >= 4, "every chain's latest sample of the first slice");
    }

    #[test]
    fn a_mission_at_its_step_cap_stops_and_says_it_did_not_converge() {
        // One first slice of 400 steps per chain keeps 16 samples each: fewer effective
        // samples than convergence asks for, so the cap, not convergence, stops it.
        let settings = SamplingSettings { max_steps: 400, final_run: None, ..SamplingSettings::default() };
        let mut live = Live::new(MissionName::new("cap").unwrap(), rescue(), settings);
        live.apply(&utterance("({ST(rr,B), ST(br,G)}, {ST(rm,B)})"), None).unwrap();
        let out = live.slice(&MoveMix::marginal(), 1);
        assert!(out.idle);
        let d = out.summary.expect("a stopping slice publishes").diagnostics;
        assert!(d.stopped && !d.converged && d.settled(), "{d:?}");
    }

    #[test]
    fn a_resting_mission_holds_no_samples_and_wakes_on_its_next_utterance() {
        // A short offline run before resting, so the test exercises it without waiting long.
        let final_run = Some(Schedule { mh_steps: 40_000, ..Schedule::marginal() });
        let settings = SamplingSettings { max_steps: 6_000, final_run, ..SamplingSettings::default() };
        let mut live = Live::new(MissionName::new("rest").unwrap(), rescue(), settings);
        let mix = MoveMix::marginal();
        live.apply(&utterance("({ST(rr,B)}, {ST(rm,B)})"), None).unwrap();
        let first = run_until_idle(&mut live, &mix);
        assert_eq!(first.utterances, 1);
        assert!(first.diagnostics.stopped, "the last summary says sampling stopped");
        assert!(live.window.is_empty(), "the window is released once sampling stops");

        // Asked again without a change: still at rest, nothing new to publish.
        let again = live.slice(&mix, 2);
        assert!(again.idle && again.summary.is_none() && again.samples.is_empty());
        assert_eq!(live.seq, first.seq);

        live.apply(&utterance("({ST(br,G)})"), None).unwrap();
        let woken = live.slice(&mix, 2);
        let summary = woken.summary.expect("the first slice after a change publishes");
        assert_eq!(summary.utterances, 2);
        assert_eq!(summary.seq, first.seq + 1);
        assert!(!summary.diagnostics.stopped);
        assert!(!live.window.is_empty());
    }

    #[test]
    fn an_answer_put_back_as_an_utterance_settles_the_question() {
        // Whatever the seed: the claim is about the posterior, not one chain's luck.
        for seed in 1..=3 {
            answer_settles_the_question(seed);
        }
    }

    fn answer_settles_the_question(seed: u64) {
        // Settled: the plan follows the answer, the asked order is what the posterior believes
        // (above 0.9), and the question is worth less than before. (Not less than half as much,
        // as when a noise mention's step was ordered too and the answer put the order at 0.975:
        // read the other way a contradicted order costs one noise mention, cheap in a universe of
        // two tasks, and about 5% of the posterior leaves one of the two out or puts them
        // together, which no answer about their order moves; twice, it puts the order at 0.93.)
        // With 60k final steps and ~90 samples one chain's luck could cross that margin; 240k
        // steps kept every 100th (1,800 samples) estimate the share well within it.
        let final_run = Some(Schedule { mh_steps: 240_000, thin: 100, ..Schedule::marginal() });
        let settings = SamplingSettings { seed, final_run, max_steps: 20_000, ..SamplingSettings::default() };
        let mut live = Live::new(MissionName::new("ask").unwrap(), rescue(), settings);
        let mix = MoveMix::marginal();
        // The team said the red robot's route both ways.
        live.apply(&utterance("({ST(rr,B)}, {ST(rr,C)})"), None).unwrap();
        live.apply(&utterance("({ST(rr,C)}, {ST(rr,B)})"), None).unwrap();
        run_until_idle(&mut live, &mix);
        // The order is the question; whether the robot goes to B at all may come before it (a
        // noise mention explains either utterance, so the plan without B explains both).
        let questions = &live.questions().expect("questions with the last summary").questions;
        let asked = questions.iter().find(|q| matches!(q.about, protocol::QuestionAbout::Order { .. })).unwrap_or_else(|| panic!("an order question: {questions:?}")).clone();
        let protocol::QuestionAbout::Order { first, then } = &asked.about else { unreachable!("found as an order question") };
        assert!(asked.gain_bits > 0.2, "{asked:?}");
        // The answer: yes, `first` before `then` — said as the team would, twice.
        let answer: protocol::Utterance = format!("({{{first}}}, {{{then}}})").parse().unwrap();
        live.apply(&answer, None).unwrap();
        live.apply(&answer, None).unwrap();
        let summary = run_until_idle(&mut live, &mix);
        let step = |p: &protocol::Predicate| summary.plan.steps().iter().position(|s| s.contains(p));
        assert!(step(first) < step(then), "the plan follows the answer: {}", summary.plan);
        let after = live.questions().expect("questions again");
        let same = after.questions.iter().find(|q| q.about == asked.about);
        assert!(same.is_none_or(|q| q.yes > 0.9 && q.gain_bits < asked.gain_bits), "seed {seed}: settled: {asked:?} then {after:?}");
    }
}
