//! The samplers against the exact posterior. On a mission small enough to enumerate every
//! plan (5 predicates in the universe, one reached only through a wildcard: 1082 plans, validity
//! mattering), the exact posterior is
//! computed by enumeration, and each sampler's empirical distribution over plans must be
//! within a total-variation bound derived from its effective sample size:
//!
//! `TV ≤ ½ Σ_i √(p_i (1 − p_i) / n) + √(ln(1/δ) / (2n))`, δ = 10⁻⁴,
//!
//! the first term bounding the expected TV of `n` independent draws (Cauchy-Schwarz on each
//! cell's binomial error), the second McDiarmid's deviation (one draw moves TV by at most
//! 1/n). For chains, `n` is the smallest ESS among the indicators of the likeliest plans and
//! the log density.

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use inference::diagnostics::ess;
use inference::model::{free_noise_weight, insertions_into, Achieved, Enablers, LikelihoodBuf, Model, ModelKind, Params, PlanChecker, Prior, Wildcard};
use inference::plan_state::PlanState;
use inference::moves::{Exchange, MergeSplit, Move, MoveMix, PaperPredicate, PaperSwap, Ratio, Relocate, Substitute};
use inference::sampler::{self, Run, SamplerKind, Schedule};
use mission::{Mission, Part};
use protocol::{Dialogue, Plan};

fn tiny(prior_pddl: bool, params: Params) -> Model {
    let mission = tiny_mission();
    let prior = if prior_pddl { Prior::Pddl(mission.task().clone()) } else { Prior::Uniform };
    tiny_with(mission, prior, params)
}

fn tiny_mission() -> Arc<Mission> {
    Arc::new(Mission::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny")).unwrap())
}

/// The tiny mission under its degraded problem (no robot r2, no patient in A), extended with
/// what it lacks as `inferd eval` extends it.
fn tiny_degraded(params: Params) -> Model {
    let mission = tiny_mission();
    let degraded = mission.degraded("pddl-1").unwrap();
    let prior = Prior::Partial {
        task: degraded.task.with_objects_of(mission.task()).0,
        domain: degraded.domain,
        problem: degraded.problem,
    };
    tiny_with(mission.clone(), prior, params)
}

/// The tiny mission as under a replaced domain (the paper's PDDL-2), which may lack the rules
/// that order a plan: its own files, taken as a degraded specification that replaced the domain.
fn tiny_replaced_domain(params: Params) -> Model {
    let mission = tiny_mission();
    let prior = Prior::Partial { task: mission.task().clone(), domain: Part::Replaced, problem: Part::Kept };
    tiny_with(mission, prior, params)
}

fn tiny_with(mission: Arc<Mission>, prior: Prior, params: Params) -> Model {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny");
    let mut model = Model::new(mission, prior, params);
    let dialogue: Dialogue = std::fs::read_to_string(dir.join("dialogue.txt")).unwrap().parse().unwrap();
    for u in dialogue.utterances() {
        model.add_utterance(u).unwrap();
    }
    assert_eq!(model.universe_len(), 5);
    model
}

/// The exact posterior over every plan.
fn exact(model: &Model) -> Vec<(PlanState, f64)> {
    let mut checker = PlanChecker::new(model);
    let mut buf = LikelihoodBuf::default();
    let scored: Vec<(PlanState, f64)> = PlanState::enumerate(model.universe_len())
        .into_iter()
        .map(|p| {
            let valid = checker.is_valid(&p);
            let d = model.log_prior(valid) + model.log_marginal(&p, &mut buf);
            (p, d)
        })
        .collect();
    let max = scored.iter().map(|s| s.1).fold(f64::NEG_INFINITY, f64::max);
    let z: f64 = scored.iter().map(|s| (s.1 - max).exp()).sum();
    scored.into_iter().map(|(p, d)| (p, (d - max).exp() / z)).collect()
}

fn tv_and_bound(exact: &[(PlanState, f64)], run: &Run) -> (f64, f64, f64) {
    let n = run.samples.len() as f64;
    let mut counts: HashMap<&PlanState, f64> = HashMap::new();
    for s in &run.samples {
        *counts.entry(&s.plan).or_default() += 1.0;
    }
    let tv = 0.5 * exact.iter().map(|(p, q)| (counts.get(p).copied().unwrap_or(0.0) / n - q).abs()).sum::<f64>();
    // Effective sample size: the smallest among the log density and the top plans' indicators.
    let chains = run.traces.len();
    let per_chain = |f: &dyn Fn(&inference::sampler::Sample) -> f64| -> Vec<Vec<f64>> {
        (0..chains).map(|c| run.samples.iter().filter(|s| s.chain == c).map(f).collect()).collect()
    };
    let mut top: Vec<&(PlanState, f64)> = exact.iter().collect();
    top.sort_by(|a, b| b.1.total_cmp(&a.1));
    let mut n_eff = ess(&per_chain(&|s| s.log_post)).unwrap();
    for (p, _) in top.iter().take(3) {
        n_eff = n_eff.min(ess(&per_chain(&|s| f64::from(u8::from(s.plan == *p)))).unwrap());
    }
    let n_eff = n_eff.min(n);
    let delta: f64 = 1e-4;
    let bound = 0.5 * exact.iter().map(|(_, q)| (q * (1.0 - q) / n_eff).sqrt()).sum::<f64>()
        + ((1.0 / delta).ln() / (2.0 * n_eff)).sqrt();
    (tv, bound, n_eff)
}

fn check(kind: SamplerKind, model: &Model, schedule: Schedule, seed: u64) {
    let exact = exact(model);
    let run = sampler::run(kind, model, &schedule, seed);
    let (tv, bound, n_eff) = tv_and_bound(&exact, &run);
    eprintln!("{kind}: TV {tv:.4} ≤ bound {bound:.4} (n_eff {n_eff:.0} of {} samples)", run.samples.len());
    assert!(bound < 0.2, "{kind}: too few effective samples ({n_eff:.0}) for the test to mean anything");
    assert!(tv <= bound, "{kind}: TV {tv:.4} exceeds the bound {bound:.4} (n_eff {n_eff:.0})");
}

/// The whole budget, never stopped early: the bound is on a fixed number of samples.
fn marginal_schedule() -> Schedule {
    Schedule { mh_steps: 400_000, mh_per_sweep: 0, thin: 10, chains: 4, warmup: 0.1, threads: 2, stop_ess: None, ..Schedule::marginal() }
}

fn paper_schedule() -> Schedule {
    Schedule { mh_steps: 150_000 * 40, mh_per_sweep: 40, thin: 4, chains: 1, warmup: 0.0, threads: 1, ..Schedule::paper() }
}

#[test]
fn marginal_sampler_matches_the_exact_posterior() {
    check(SamplerKind::Marginal, &tiny(true, Params::paper()), marginal_schedule(), 11);
}

#[test]
fn marginal_sampler_matches_without_the_pddl_prior_and_with_other_constants() {
    // A flatter posterior over the 1082 plans: more samples for the same bound.
    let params = Params { w_p: 0.6, alpha: 3.0, beta: 2.0, ..Params::paper() };
    let longer = Schedule { mh_steps: 3 * marginal_schedule().mh_steps, ..marginal_schedule() };
    check(SamplerKind::Marginal, &tiny(false, params), longer, 12);
    check(SamplerKind::Marginal, &tiny(true, params), longer, 13);
}

#[test]
fn marginal_sampler_matches_with_wildcards_counted_once() {
    check(SamplerKind::Marginal, &tiny(true, Params { wildcard: Wildcard::Once, ..Params::paper() }), marginal_schedule(), 15);
}

#[test]
fn marginal_sampler_matches_the_mixture_models_exact_posterior() {
    check(SamplerKind::Marginal, &tiny(true, Params::mixture()), marginal_schedule(), 16);
}

#[test]
fn marginal_sampler_matches_the_mixture_model_without_the_pddl_prior_and_with_other_constants() {
    let params = Params { w_p: 0.6, beta: 2.0, relevance_first: -1.5, relevance_last: 2.0, step_weight: -0.7, ..Params::mixture() };
    check(SamplerKind::Marginal, &tiny(false, params), marginal_schedule(), 17);
}

#[test]
fn marginal_sampler_matches_the_mixture_model_with_the_schedule_prior() {
    let params = Params { late_weight: -1.5, ..Params::mixture() };
    check(SamplerKind::Marginal, &tiny(true, params), marginal_schedule(), 18);
}

#[test]
fn marginal_sampler_matches_the_mixture_model_under_a_degraded_problem() {
    let model = tiny_degraded(Params { late_weight: -1.5, ..Params::mixture() });
    assert!(model.schedule().is_some(), "a degraded problem keeps the domain's rules, and the schedule prior with them");
    check(SamplerKind::Marginal, &model, marginal_schedule(), 19);
}

#[test]
fn marginal_sampler_matches_the_mixture_model_with_the_shared_object_schedule_prior() {
    let model = tiny_replaced_domain(Params { shared_late_weight: -1.5, ..Params::mixture() });
    assert!(
        matches!(model.schedule().map(|s| s.enablers_from()), Some(Enablers::SharedObjects { .. })),
        "under a replaced domain the schedule prior reads the shared objects"
    );
    check(SamplerKind::Marginal, &model, marginal_schedule(), 20);
}

/// Without a domain, what may wait for what is what shares an object: the agent's previous
/// task, or another task in the same room. `(late, compacted)` for each plan.
#[test]
fn shared_objects_say_which_tasks_start_late_and_how_early_they_could() {
    let model = tiny_replaced_domain(Params { shared_late_weight: -1.0, ..Params::mixture() });
    let schedule = model.schedule().expect("the shared-object schedule acts under a replaced domain");
    let plan = |text: &str| model.from_plan(&text.parse::<Plan>().unwrap()).unwrap();
    let check = |text: &str, late: usize, compact: &str| {
        let p = plan(text);
        assert_eq!(schedule.late(&p), late, "late tasks in {text}");
        let c = schedule.compact(&p).expect("shared objects compact");
        assert_eq!(c, plan(compact), "{text} compacted");
        assert_eq!(schedule.late(&c), 0, "{compact} has no late task");
    };
    // The medic waits for the inspection of its room, in the step before: on time.
    check("({ST(r1,A)}, {ST(m1,A)})", 0, "({ST(r1,A)}, {ST(m1,A)})");
    // r2's inspection of B waits for nothing it shares an object with, nor does the medic's
    // visit a step after it: both could start a step earlier.
    check("({ST(r1,A)}, {ST(r2,B)}, {ST(m1,A)})", 2, "({ST(r1,A), ST(r2,B)}, {ST(m1,A)})");
    // r1's second room follows its first; the medic follows r1 into A.
    check("({ST(r1,A)}, {ST(r1,B), ST(m1,A)})", 0, "({ST(r1,A)}, {ST(r1,B), ST(m1,A)})");
    // r2 inspects B late; r1 then waits on r2's room B, not on its own route, and keeps its
    // place after both.
    check("({ST(r1,A)}, {ST(r2,B)}, {ST(r1,B)})", 1, "({ST(r1,A), ST(r2,B)}, {ST(r1,B)})");
    check("({ST(r1,A), ST(m1,A)})", 0, "({ST(r1,A), ST(m1,A)})");
    // Under a specification the domain says what enables what, and the validator reschedules.
    let full = tiny(true, Params { late_weight: -1.0, shared_late_weight: -1.0, ..Params::mixture() });
    let domain = full.schedule().expect("the domain's schedule acts under a specification");
    assert!(matches!(domain.enablers_from(), Enablers::Domain { .. }));
    assert!(domain.compact(&plan("({ST(r1,A)}, {ST(m1,A)})")).is_none());
    // Without any specification the schedule prior does not act.
    assert!(tiny(false, Params { late_weight: -1.0, shared_late_weight: -1.0, ..Params::mixture() }).schedule().is_none());
}

/// The shared-object schedule prior is exactly `shared_late_weight` per late task, counted
/// here from the plan's steps and the actions' arguments, for every plan of the tiny mission.
#[test]
fn the_shared_object_schedule_prior_is_its_weight_per_late_task() {
    let weight = -1.3;
    let with = tiny_replaced_domain(Params { shared_late_weight: weight, ..Params::mixture() });
    let without = tiny_replaced_domain(Params::mixture());
    assert!(without.schedule().is_none());
    let mut buf = LikelihoodBuf::default();
    let mut late_plans = 0;
    for plan in PlanState::enumerate(with.universe_len()).into_iter().filter(|p| !p.is_empty()) {
        let steps = plan.to_steps();
        let shares = |x: usize, y: usize| with.universe()[x].args().iter().any(|a| with.universe()[y].args().contains(a));
        let late = (1..steps.len()).flat_map(|j| steps[j].iter().map(move |&x| (j, x))).filter(|&(j, x)| !steps[j - 1].iter().any(|&y| shares(x, y))).count();
        late_plans += usize::from(late > 0);
        let difference = with.log_marginal(&plan, &mut buf) - without.log_marginal(&plan, &mut buf);
        assert!((difference - weight * late as f64).abs() < 1e-9, "{plan:?}: {difference} for {late} late tasks");
    }
    assert!(late_plans > 100, "the tiny mission has plans with late tasks ({late_plans})");
}

#[test]
fn marginal_sampler_matches_the_mixture_model_with_the_redundancy_prior() {
    let model = tiny(true, Params { redundant_weight: -1.5, ..Params::mixture() });
    assert!(model.achievements().is_some(), "the redundancy prior acts under a specification");
    check(SamplerKind::Marginal, &model, marginal_schedule(), 22);
}

/// A task is redundant when what it brings about a task before it already does: in the tiny
/// mission, a robot's inspection of a room another inspection of it precedes (in an earlier
/// step, or the same one).
#[test]
fn redundant_tasks_are_those_that_bring_about_nothing_new() {
    let model = tiny(true, Params { redundant_weight: -1.0, ..Params::mixture() });
    let achievements = model.achievements().expect("the redundancy prior acts under a specification");
    let check = |text: &str, redundant: usize| {
        let plan = model.from_plan(&text.parse::<Plan>().unwrap()).unwrap();
        assert_eq!(achievements.redundant(&plan), redundant, "redundant tasks in {text}");
    };
    check("({ST(r1,A)}, {ST(r1,B)}, {ST(m1,A)})", 0);
    // Two robots inspect B: in one step or two, one of them does nothing.
    check("({ST(r1,B), ST(r2,B)})", 1);
    check("({ST(r1,B)}, {ST(r2,B)})", 1);
    check("({ST(r2,B)}, {ST(m1,A)}, {ST(r1,B)})", 1);
    check("({ST(r1,A), ST(r2,B)}, {ST(m1,A), ST(r1,B)})", 1);
    // The medic's visit and the inspection of its room bring about different facts.
    check("({ST(r1,A), ST(m1,A)})", 0);
    let element = |p: &str| model.universe().iter().position(|c| c == &model.mission().resolve(&p.parse::<protocol::Predicate>().unwrap()).unwrap()[0]).unwrap();
    assert_eq!(achievements.achieved_by(element("ST(r2,B)")), ["(inspected b)"]);
    assert_eq!(achievements.achieved_by(element("ST(m1,A)")), ["(assessed a)"]);
    assert!(matches!(achievements.achieved_from(), Achieved::Domain(_)));
    // Without a specification, a task done to its objects is what a task brings about.
    let uniform = tiny(false, Params { redundant_weight: -1.0, ..Params::mixture() });
    let tasks = uniform.achievements().expect("the redundancy prior acts without a specification");
    assert!(matches!(tasks.achieved_from(), Achieved::Tasks));
    assert_eq!(tasks.achieved_by(element("ST(r2,B)")), ["(sendto-robot _ b)"]);
    assert!(tiny(true, Params { redundant_weight: 0.0, ..Params::mixture() }).achievements().is_none(), "off at weight 0");
}

/// The redundancy prior is exactly `redundant_weight` per redundant task, counted here from
/// the tasks' names (beyond the first inspection of each room, every robot's inspection of it;
/// the tiny mission has one medic), for every plan of the tiny mission, under the degraded
/// specifications and without one.
#[test]
fn the_redundancy_prior_is_its_weight_per_redundant_task() {
    let weight = -1.3;
    let (with, without) = (Params { redundant_weight: weight, ..Params::mixture() }, Params { redundant_weight: 0.0, ..Params::mixture() });
    for (with, without) in [
        (tiny(true, with), tiny(true, without)),
        (tiny_degraded(with), tiny_degraded(without)),
        (tiny_replaced_domain(with), tiny_replaced_domain(without)),
        (tiny(false, with), tiny(false, without)),
    ] {
        let mut buf = LikelihoodBuf::default();
        let mut redundant_plans = 0;
        for plan in PlanState::enumerate(with.universe_len()).into_iter().filter(|p| !p.is_empty()) {
            let inspections_of = |room: &str| {
                plan.to_steps().iter().flatten().filter(|&&x| with.universe()[x].name() == "sendto-robot" && with.universe()[x].args()[1] == room).count()
            };
            let redundant = inspections_of("a").saturating_sub(1) + inspections_of("b").saturating_sub(1);
            redundant_plans += usize::from(redundant > 0);
            let difference = with.log_marginal(&plan, &mut buf) - without.log_marginal(&plan, &mut buf);
            assert!((difference - weight * redundant as f64).abs() < 1e-9, "{plan:?}: {difference} for {redundant} redundant tasks");
        }
        assert!(redundant_plans > 100, "the tiny mission has plans with redundant tasks ({redundant_plans})");
    }
}

/// The tiny mission's delayed tasks, counted from the tasks' names: a task past the first
/// step whose agent has a step with nothing to do between the first step it was ready at and
/// its own. A robot's inspection is ready from the start; a medic's visit from the step after
/// the first inspection of its room before it, and never if none precedes it.
fn delayed_by_names(model: &Model, steps: &[Vec<usize>]) -> usize {
    let call = |x: usize| &model.universe()[x];
    let step_of = |x: usize| steps.iter().position(|s| s.contains(&x));
    let busy = |agent: &str, j: usize| steps[j].iter().any(|&y| call(y).args()[0] == agent);
    let mut delayed = 0;
    for (j, step) in steps.iter().enumerate().skip(1) {
        for &x in step {
            let ready = match call(x).name() {
                "sendto-robot" => Some(0),
                _ => (0..model.universe_len())
                    .filter(|&y| call(y).name() == "sendto-robot" && call(y).args()[1] == call(x).args()[1])
                    .filter_map(step_of)
                    .filter(|&sy| sy < j)
                    .min()
                    .map(|first| first + 1),
            };
            delayed += usize::from(ready.is_some_and(|ready| (ready..j).any(|i| !busy(&call(x).args()[0], i))));
        }
    }
    delayed
}

/// The delay prior is exactly `delay_weight` per delayed task, counted here from the tasks'
/// names, for every plan of the tiny mission, under the full and the degraded problem (which
/// lacks A's patient: the fact is the validator's to assume, not a wait); it does not act
/// without a domain that holds the mission's rules.
#[test]
fn the_delay_prior_is_its_weight_per_delayed_task() {
    let weight = -1.3;
    let (with, without) = (Params { delay_weight: weight, ..Params::mixture() }, Params { delay_weight: 0.0, ..Params::mixture() });
    for (with, without, acts) in [
        (tiny(true, with), tiny(true, without), true),
        (tiny_degraded(with), tiny_degraded(without), true),
        (tiny_replaced_domain(with), tiny_replaced_domain(without), false),
        (tiny(false, with), tiny(false, without), false),
    ] {
        let mut buf = LikelihoodBuf::default();
        let mut delayed_plans = 0;
        for plan in PlanState::enumerate(with.universe_len()).into_iter().filter(|p| !p.is_empty()) {
            let delayed = if acts { delayed_by_names(&with, &plan.to_steps()) } else { 0 };
            delayed_plans += usize::from(delayed > 0);
            assert_eq!(with.delayed(&plan), delayed, "{plan:?}");
            let difference = with.log_marginal(&plan, &mut buf) - without.log_marginal(&plan, &mut buf);
            assert!((difference - weight * delayed as f64).abs() < 1e-9, "{plan:?}: {difference} for {delayed} delayed tasks");
        }
        assert!(!acts || delayed_plans > 100, "the tiny mission has plans with delayed tasks ({delayed_plans})");
    }
}

/// A task is delayed when it was ready while its agent waited, though not necessarily in the
/// step just before its own (where the schedule prior would call it late).
#[test]
fn delayed_tasks_are_those_ready_while_their_agent_waits() {
    let model = tiny(true, Params { delay_weight: -1.0, ..Params::mixture() });
    let check = |text: &str, delayed: usize, late: usize| {
        let plan = model.from_plan(&text.parse::<Plan>().unwrap()).unwrap();
        assert_eq!(model.delayed(&plan), delayed, "delayed tasks in {text}");
        assert_eq!(model.schedule().unwrap().late(&plan), late, "late tasks in {text}");
    };
    check("({ST(r1,A), ST(r2,B)}, {ST(m1,A)})", 0, 0);
    check("({ST(r1,A)}, {ST(m1,A), ST(r1,B)})", 0, 0);
    // The medic could have gone to A while r1 inspected B.
    check("({ST(r1,A)}, {ST(r1,B)}, {ST(m1,A)})", 1, 1);
    // r2 sits out the first step.
    check("({ST(r1,A)}, {ST(r2,B)})", 1, 1);
    // The medic's two visits were both ready at the second step, where it did nothing: its
    // visit to A follows the one to B, so it is not late, and B's follows B's inspection.
    check("({ST(r1,A), ST(r2,B)}, {ST(r1,B)}, {ST(m1,B)}, {ST(m1,A)})", 2, 0);
    // A visit whose room no step before it inspects is never ready: the plan is invalid,
    // which is the validator's to say.
    check("({ST(r1,B)}, {ST(r1,A), ST(m1,A)})", 0, 1);
}

#[test]
fn marginal_sampler_matches_the_mixture_model_with_the_delay_prior() {
    let model = tiny(true, Params { delay_weight: -1.5, ..Params::mixture() });
    assert!(model.schedule().is_some(), "the delay prior reads the domain's schedule");
    check(SamplerKind::Marginal, &model, marginal_schedule(), 23);
}

/// What the degraded problem still checks. It knows no patient in A, so the medic's visit to A
/// needs a fact it denies: that fact is assumed, and the visit is still checked for the
/// inspection before it. Nor does it know r2, whose inspection of B still counts once r2 is
/// added; its goal asks nothing of A's patient.
#[test]
fn a_degraded_problem_assumes_the_facts_it_lacks_and_checks_the_rest() {
    let model = tiny_degraded(Params::mixture());
    let mut checker = PlanChecker::new(&model);
    let check = |checker: &mut PlanChecker, text: &str| checker.is_valid(&model.from_plan(&text.parse::<Plan>().unwrap()).unwrap());
    assert!(check(&mut checker, "({ST(r1,A)}, {ST(m1,A), ST(r2,B)})"));
    assert!(!check(&mut checker, "({ST(m1,A)}, {ST(r1,A), ST(r2,B)})"), "the medic enters A before it is inspected");
    assert!(check(&mut checker, "({ST(r1,A), ST(r2,B)})"));
    // Under the full problem, which knows where the patients are, the medic never goes to B.
    let full = tiny(true, Params::mixture());
    let mut full_checker = PlanChecker::new(&full);
    assert!(!full_checker.is_valid(&full.from_plan(&"({ST(r1,A), ST(r2,B)}, {ST(m1,B)})".parse::<Plan>().unwrap()).unwrap()));
}

#[test]
fn paper_sampler_matches_the_exact_posterior() {
    let params = Params { w_p: 0.8, alpha: 3.0, beta: 2.0, ..Params::paper() };
    check(SamplerKind::Paper, &tiny(true, params), paper_schedule(), 21);
}

/// The paper's moves as the paper took them: symmetric, no Hastings correction.
struct AssumedSymmetric<M>(M);

impl<M: Move> Move for AssumedSymmetric<M> {
    fn name(&self) -> &'static str {
        "assumed-symmetric"
    }
    fn propose(&self, plan: &PlanState, out: &mut PlanState, rng: &mut dyn rand::RngCore) -> Option<Ratio> {
        self.0.propose(plan, out, rng).map(|_| Ratio::SYMMETRIC)
    }
    fn outcomes(&self, plan: &PlanState) -> Vec<(PlanState, f64)> {
        self.0.outcomes(plan)
    }
}

/// With the Hastings correction the paper's moves sample the posterior; without it (as the
/// paper assumed the proposal symmetric) they do not — and this test can tell.
#[test]
fn the_paper_moves_need_their_hastings_correction() {
    let model = tiny(true, Params { w_p: 0.8, alpha: 3.0, beta: 2.0, ..Params::paper() });
    let exact = exact(&model);
    let corrected = MoveMix::new(vec![(Box::new(PaperPredicate), 0.8), (Box::new(PaperSwap), 0.2)]);
    let run = sampler::run_marginal_with(&model, &marginal_schedule(), 31, corrected);
    let (tv, bound, _) = tv_and_bound(&exact, &run);
    assert!(tv <= bound, "corrected: TV {tv:.4} > {bound:.4}");
    let uncorrected = MoveMix::new(vec![
        (Box::new(AssumedSymmetric(PaperPredicate)), 0.8),
        (Box::new(AssumedSymmetric(PaperSwap)), 0.2),
    ]);
    let run = sampler::run_marginal_with(&model, &marginal_schedule(), 32, uncorrected);
    let (tv, bound, _) = tv_and_bound(&exact, &run);
    eprintln!("uncorrected: TV {tv:.4} vs bound {bound:.4}");
    assert!(tv > bound, "without the correction the chain should miss the posterior: TV {tv:.4} ≤ {bound:.4}");
}

/// The paper's term for one utterance, by brute force over every latent assignment of its
/// mentions to steps: `Σ_s e^{β·[s' = f(s)]} Π_n p(s_n) p(p_n | s_n)`, the normaliser `Z` of
/// `p(s' | s)` left out (it is the same for every plan).
fn paper_term(plan: &PlanState, mentions: &[&[u32]], relative: &[usize], params: &Params, n: f64) -> f64 {
    let k = plan.num_steps();
    let t = plan.len() as f64;
    let mut sum = 0.0;
    let mut s = vec![0usize; mentions.len()];
    loop {
        let mut every = 1.0;
        for (m, &j) in mentions.iter().zip(&s) {
            let size = plan.size(j) as f64;
            let here = here(plan, m, j, params);
            every *= size / t * (params.w_p * here / size + (1.0 - params.w_p) * m.len() as f64 / n);
        }
        sum += order_weight(&s, relative, params) * every;
        if !next_assignment(&mut s, k) {
            break;
        }
    }
    sum
}

/// How many of mention `m`'s groundings count at step `j`.
fn here(plan: &PlanState, m: &[u32], j: usize, params: &Params) -> f64 {
    let here = m.iter().filter(|&&x| plan.step_of(x as usize) == Some(j)).count() as f64;
    if params.wildcard == Wildcard::Once { here.min(1.0) } else { here }
}

/// `e^β` when the dense ranking of the steps `s` is the order `relative`, `e^{β_c}` when it is
/// coarser (each set of the order — two sets or more — covers one step or two in a row, all
/// before the next set's), else 1.
fn order_weight(s: &[usize], relative: &[usize], params: &Params) -> f64 {
    let dense = |v: &[usize]| -> Vec<usize> {
        let mut sorted = v.to_vec();
        sorted.sort();
        sorted.dedup();
        v.iter().map(|x| sorted.iter().position(|y| y == x).unwrap()).collect()
    };
    let ordered = relative.iter().any(|&x| x != relative[0]);
    let coarse = ordered
        && (0..s.len()).all(|a| {
            (0..s.len()).all(|b| match relative[a].cmp(&relative[b]) {
                std::cmp::Ordering::Less => s[a] < s[b],
                std::cmp::Ordering::Equal => s[a].abs_diff(s[b]) <= 1,
                std::cmp::Ordering::Greater => true,
            })
        });
    if dense(s) == dense(relative) {
        params.beta.exp()
    } else if coarse {
        params.coarse_beta.exp()
    } else {
        1.0
    }
}

/// The next assignment of `s` to steps `0..k` (false after the last).
fn next_assignment(s: &mut [usize], k: usize) -> bool {
    for x in s.iter_mut() {
        *x += 1;
        if *x < k {
            return true;
        }
        *x = 0;
    }
    false
}

/// The unordered reading of one utterance ([`Params::unordered_share`]), by brute force over
/// every mention's cause — heard from its own step (`w_p·[p_n ∈ s_n]/T` at step `s_n`, over
/// every step) or noise (`γ·(1 − w_p)·|G_n|/N`, no step) — and the heard mentions' steps: the
/// order weight of the heard mentions' steps against the utterance's order restricted to
/// them, over the utterance's `Z`.
fn unordered_term(plan: &PlanState, mentions: &[&[u32]], relative: &[usize], params: &Params, n: f64) -> f64 {
    let k = plan.num_steps();
    let t = plan.len() as f64;
    let len = mentions.len();
    let gamma = free_noise_weight(len, params.beta.exp(), params.coarse_beta.exp() - 1.0);
    let mut total = 0.0;
    for pattern in 0..1usize << len {
        let heard: Vec<usize> = (0..len).filter(|i| pattern & (1 << i) != 0).collect();
        let noise: f64 = (0..len).filter(|i| pattern & (1 << i) == 0).map(|i| gamma * (1.0 - params.w_p) * mentions[i].len() as f64 / n).product();
        let restricted: Vec<usize> = heard.iter().map(|&i| relative[i]).collect();
        let mut s = vec![0usize; heard.len()];
        loop {
            let weight: f64 = heard.iter().zip(&s).map(|(&i, &j)| params.w_p * here(plan, mentions[i], j, params) / t).product();
            total += noise * weight * order_weight(&s, &restricted, params);
            if !next_assignment(&mut s, k) {
                break;
            }
        }
    }
    total / brute_z(len, params)
}

/// `Z(m)`: the normaliser of `p(s' | s)` for an utterance of `m` mentions — `e^β` for its own
/// order, 1 for each of the `R − 1` others, and the coarse orders' room (by brute force:
/// compositions of `m` into ones and twos, in two parts or more unless `m` is one, less the
/// exact one).
fn brute_z(m: usize, params: &Params) -> f64 {
    let r = brute_weak_orderings(m).len() as f64;
    let runs = (0..1u32 << m.saturating_sub(1))
        .filter(|&cuts| m == 1 || cuts != 0)
        .filter(|cuts| (0..m.saturating_sub(1)).all(|i| cuts & (1 << i) != 0 || i == 0 || cuts & (1 << (i - 1)) != 0))
        .count() as f64;
    params.beta.exp() + r - 1.0 + (params.coarse_beta.exp() - 1.0) * (runs - 1.0).max(0.0)
}

/// The number of weak orderings of `n` things, by brute force: the relative orders (dense
/// rankings) an utterance of `n` mentions can have.
fn brute_weak_orderings(n: usize) -> Vec<Vec<usize>> {
    let mut all = Vec::new();
    let mut r = vec![0usize; n];
    loop {
        let mut sorted = r.clone();
        sorted.sort();
        sorted.dedup();
        if sorted.iter().enumerate().all(|(i, &x)| i == x) {
            all.push(r.clone());
        }
        let mut i = 0;
        while i < n {
            r[i] += 1;
            if r[i] < n {
                break;
            }
            r[i] = 0;
            i += 1;
        }
        if i == n {
            break;
        }
    }
    all
}

/// One utterance's probability given the plan, by brute force: the paper's term over its
/// normaliser, or with the mixture model the mixture with an alternative's background
/// (every mention uniform over the universe, the order uniform over the weak orderings), with
/// the relevance of the utterance at `at` (0 the first of the conversation, 1 the last).
fn utterance_probability(plan: &PlanState, mentions: &[&[u32]], relative: &[usize], params: &Params, n: f64, at: f64) -> f64 {
    utterance_probability_shifted(plan, mentions, relative, params, n, at, 0.0)
}

/// [`utterance_probability`] with `shift` added to the utterance's relevance log-odds (a
/// revised utterance's `revised_weight`).
fn utterance_probability_shifted(plan: &PlanState, mentions: &[&[u32]], relative: &[usize], params: &Params, n: f64, at: f64, shift: f64) -> f64 {
    let r = brute_weak_orderings(mentions.len()).len() as f64;
    let z = brute_z(mentions.len(), params);
    let u = params.unordered_share;
    let paper = (1.0 - u) * paper_term(plan, mentions, relative, params, n) / z + u * unordered_term(plan, mentions, relative, params, n);
    match params.model {
        ModelKind::Paper => paper,
        ModelKind::Mixture => {
            let logit = params.relevance_first + (params.relevance_last - params.relevance_first) * at + shift;
            let lambda = 1.0 / (1.0 + (-logit).exp());
            let background: f64 = mentions.iter().map(|m| m.len() as f64 / n).product::<f64>() / r;
            lambda * paper + (1.0 - lambda) * background
        }
    }
}

/// The unordered reading's `p(s' | causes, steps)` summed over every order `s'` of an utterance
/// of one to four mentions, for every choice of noise mentions and every assignment of the
/// heard ones to steps: at most 1, so each noise mention's weight `γ` keeps it a probability;
/// and, without the coarse term (whose room it over-counts), exactly 1 for some, so `γ` is no
/// smaller than it needs to be.
#[test]
fn the_unordered_reading_spends_at_most_all_of_its_probability() {
    for (beta, coarse_beta) in [(5.0, 4.0), (5.0, 0.0), (2.0, 1.7), (0.5, 0.0)] {
        let params = Params { beta, coarse_beta, ..Params::mixture() };
        for n in 1..=4usize {
            let gamma = free_noise_weight(n, beta.exp(), coarse_beta.exp() - 1.0);
            let orders = brute_weak_orderings(n);
            let z = brute_z(n, &params);
            let mut most = 0.0f64;
            for x in 0..=n {
                let heard = n - x;
                let mut s = vec![0usize; heard];
                loop {
                    let spent: f64 = orders.iter().map(|relative| order_weight(&s, &relative[..heard], &params)).sum::<f64>() * gamma.powi(x as i32) / z;
                    assert!(spent <= 1.0 + 1e-9, "β {beta}, β_c {coarse_beta}: {n} mentions, {x} noise, heard at {s:?}: {spent}");
                    if x > 0 {
                        most = most.max(spent);
                    }
                    if !next_assignment(&mut s, n + 1) {
                        break;
                    }
                }
            }
            if coarse_beta == 0.0 {
                assert!((most - 1.0).abs() < 1e-9, "β {beta}: {n} mentions spend at most {most}");
            }
        }
    }
    // E(x, b), the ways to place x mentions in an order of b sets, against the count.
    for x in 0..=3 {
        for b in 0..=3 {
            let count = brute_weak_orderings(x + b).iter().filter(|r| (1..b).all(|i| r[i - 1] < r[i])).count() as f64;
            assert_eq!(insertions_into(x, b), count, "E({x}, {b})");
        }
    }
}

/// `log_marginal` (the dynamic programme) and `log_conditional` against the paper's formulas
/// summed by brute force over every latent assignment, for every plan of the tiny mission:
/// equal up to a constant that does not depend on the plan (the paper's model leaves out the
/// normalisers; the mixture model keeps them, and adds its prior on the number of steps).
#[test]
fn the_marginal_likelihood_is_the_brute_force_sum_over_latent_steps() {
    let once = Params { wildcard: Wildcard::Once, ..Params::paper() };
    let mixture = Params::mixture();
    let mixture_other = Params { w_p: 0.6, beta: 2.0, relevance_first: -1.5, relevance_last: 2.0, step_weight: -0.7, ..Params::mixture() };
    let scheduled = Params { late_weight: -1.3, step_weight: 0.4, ..mixture_other };
    let overlapping = Params { overlap_weight: -0.9, late_weight: 0.0, ..mixture_other };
    let coarse = Params { coarse_beta: 1.7, ..mixture_other };
    let coarse_paper = Params { coarse_beta: 2.5, wildcard: Wildcard::Once, ..Params::paper() };
    // The mixture model reads every utterance the unordered way; the paper's reading under it too.
    let placed = Params { unordered_share: 0.0, ..mixture };
    let placed_coarse = Params { unordered_share: 0.0, ..coarse };
    let half_unordered = Params { unordered_share: 0.4, wildcard: Wildcard::Once, ..coarse };
    let unordered_paper = Params { unordered_share: 0.7, ..Params::paper() };
    for params in [Params::paper(), Params { w_p: 0.6, alpha: 3.0, beta: 2.0, ..Params::paper() }, once, mixture, mixture_other, scheduled, overlapping, coarse, coarse_paper, placed, placed_coarse, half_unordered, unordered_paper] {
        assert_matches_brute_force(&tiny(true, params));
    }
}

/// The coarse order term on utterances whose sets of several mentions (one a wildcard) come
/// before and after others — where its dynamic programme over spans of steps does the work — by
/// the same brute force.
#[test]
fn the_coarse_order_term_is_the_brute_force_sum_over_latent_steps() {
    let mixture = Params { coarse_beta: 1.7, w_p: 0.6, beta: 2.0, relevance_first: -1.0, ..Params::mixture() };
    let paper = Params { coarse_beta: 2.5, ..Params::paper() };
    let once = Params { wildcard: Wildcard::Once, ..mixture };
    for params in [mixture, paper, once, Params { coarse_beta: 0.0, ..mixture }] {
        assert_matches_brute_force(&coarse_dialogue(Params { unordered_share: 0.0, ..params }));
        assert_matches_brute_force(&coarse_dialogue(Params { unordered_share: 1.0, ..params }));
        assert_matches_brute_force(&coarse_dialogue(Params { unordered_share: 0.3, ..params }));
    }
}

/// The tiny mission with a dialogue of sets of several mentions (one a wildcard) before and
/// after others, and a single set of three: where coarse readings differ from exact ones.
fn coarse_dialogue(params: Params) -> Model {
    tiny_talking(
        "U1: ({ST(r1,A), ST(r2,B)}, {ST(m1,A)})\nU2: ({ST(r1,A)}, {ST(r,B), ST(m1,B)}, {ST(m1,A)})\nU3: ({ST(r1,B), ST(r1,A)}, {ST(m1,A), ST(m1,B)})\nU4: ({ST(r1,A), ST(r2,B), ST(m1,A)})\n",
        params,
    )
}

/// The tiny mission under its full specification with `dialogue` instead of its own, over the
/// same five predicates.
fn tiny_talking(dialogue: &str, params: Params) -> Model {
    let dialogue: Dialogue = dialogue.parse().unwrap();
    let mission = tiny_mission();
    let mut model = Model::new(mission.clone(), Prior::Pddl(mission.task().clone()), params);
    for u in dialogue.utterances() {
        model.add_utterance(u).unwrap();
    }
    assert_eq!(model.universe_len(), 5);
    model
}

#[test]
fn marginal_sampler_matches_the_mixture_model_with_unordered_noise() {
    let params = Params { unordered_share: 1.0, coarse_beta: 2.0, ..Params::mixture() };
    check(SamplerKind::Marginal, &coarse_dialogue(params), marginal_schedule(), 27);
    check(SamplerKind::Marginal, &tiny(true, Params { unordered_share: 0.5, ..Params::mixture() }), marginal_schedule(), 28);
}

/// The mixture model with the paper's reading of a noise mention (its latent step ordered with
/// the others), which every other mixture test no longer reads.
#[test]
fn marginal_sampler_matches_the_mixture_model_with_placed_noise() {
    check(SamplerKind::Marginal, &tiny(true, Params { unordered_share: 0.0, ..Params::mixture() }), marginal_schedule(), 29);
}

#[test]
fn marginal_sampler_matches_the_mixture_model_with_coarse_orders() {
    check(SamplerKind::Marginal, &coarse_dialogue(Params { coarse_beta: 2.0, ..Params::mixture() }), marginal_schedule(), 21);
}

/// Whether a later utterance than `t` orders two of `t`'s one-grounding mentions the other way
/// round, by looking at every pair of them, in every set each is in, in every later utterance.
fn revised_by_brute_force(model: &Model, t: usize) -> bool {
    let observations = model.observations();
    // The sets a one-grounding element is in, in utterance `u`.
    let sets_of = |u: usize, x: u32| -> Vec<usize> {
        observations[u].levels.iter().enumerate().filter(|(_, set)| set.iter().any(|m| m.elements == [x])).map(|(r, _)| r).collect()
    };
    let before = |u: usize, x: u32, y: u32| sets_of(u, x).iter().any(|&a| sets_of(u, y).iter().any(|&b| a < b));
    let singles: Vec<u32> = observations[t].mentions().filter(|m| m.elements.len() == 1).map(|m| m.elements[0]).collect();
    singles.iter().any(|&x| singles.iter().any(|&y| x != y && before(t, x, y) && (t + 1..observations.len()).any(|later| before(later, y, x))))
}

/// A dialogue of the tiny mission in which later utterances revise earlier ones: U2 puts r1's
/// rooms the other way round from U1; U5 names r2's inspection again after the medic's visit to
/// A, which reverses U4's order by its second mention only; nothing reverses U3's.
fn revised_dialogue(params: Params) -> Model {
    tiny_talking(
        "U1: ({ST(r1,A)}, {ST(r1,B)}, {ST(m1,A)})\nU2: ({ST(r1,B)}, {ST(r1,A)})\nU3: ({ST(m1,B)}, {ST(r2,B)})\nU4: ({ST(r2,B)}, {ST(m1,A)})\nU5: ({ST(r2,B)}, {ST(m1,A)}, {ST(r2,B)})\n",
        params,
    )
}

/// A revised utterance's relevance shifted by `revised_weight`, by the same brute force; and
/// which utterances are revised, as the brute force sees them.
#[test]
fn a_revised_utterance_is_the_brute_force_sum_with_its_relevance_shifted() {
    let model = revised_dialogue(Params { revised_weight: -1.7, ..Params::mixture() });
    let expected = vec![true, false, false, true, false];
    assert_eq!(inference::model::revised_utterances(model.observations()), expected);
    assert_eq!((0..5).map(|t| revised_by_brute_force(&model, t)).collect::<Vec<_>>(), expected);
    for params in [Params { revised_weight: -1.7, ..Params::mixture() }, Params { revised_weight: 2.0, relevance_first: -1.0, ..Params::mixture() }] {
        assert_matches_brute_force(&revised_dialogue(params));
    }
    // Under the paper's model every utterance speaks of the final plan: nothing to shift.
    assert_matches_brute_force(&revised_dialogue(Params { revised_weight: -1.7, ..Params::paper() }));
}

#[test]
fn marginal_sampler_matches_the_mixture_model_with_revised_utterances() {
    check(SamplerKind::Marginal, &revised_dialogue(Params { revised_weight: -2.0, ..Params::mixture() }), marginal_schedule(), 31);
}

/// `log_marginal` against the brute-force formulas, for every plan of the model's universe, up
/// to a constant that does not depend on the plan.
fn assert_matches_brute_force(model: &Model) {
    let params = model.params();
    let mut ground = model.mission().task().ground();
    let n = model.universe_len() as f64;
    let u = model.observations().len();
    let ids: Vec<_> = model.universe().iter().map(|c| ground.action(c).unwrap()).collect();
    let mut buf = LikelihoodBuf::default();
    let mut offset: Option<f64> = None;
    for plan in PlanState::enumerate(model.universe_len()) {
        let fast = model.log_marginal(&plan, &mut buf);
        if plan.is_empty() {
            assert_eq!(fast, f64::NEG_INFINITY);
            continue;
        }
        // Late: past the first step, and nothing in the step before enables it.
        let steps = plan.to_steps();
        let late = (1..steps.len())
            .flat_map(|j| steps[j].iter().map(move |&x| (j, x)))
            .filter(|&(j, x)| !steps[j - 1].iter().any(|&y| ground.enables(ids[y], ids[x])))
            .count();
        // Overlapping: a task whose agent (first argument) has another task in its step.
        let overlaps: usize = steps
            .iter()
            .map(|step| {
                let agents: std::collections::HashSet<&String> = step.iter().map(|&x| &model.universe()[x].args()[0]).collect();
                step.len() - agents.len()
            })
            .sum();
        // Redundant: of the tasks that bring about one fact, all but the first (each task of
        // the tiny mission brings about one fact).
        let mut achievers: HashMap<validator::FactId, usize> = HashMap::new();
        for x in steps.iter().flatten() {
            let achieved = ground.achieves(ids[*x]);
            assert_eq!(achieved.len(), 1, "{:?} brings about one fact", model.universe()[*x]);
            *achievers.entry(achieved[0]).or_default() += 1;
        }
        let redundant: usize = achievers.values().map(|&k| k - 1).sum();
        let mut brute = params.step_weight * plan.num_steps() as f64
            + params.late_weight * late as f64
            + params.overlap_weight * overlaps as f64
            + params.redundant_weight * redundant as f64
            + params.delay_weight * delayed_by_names(model, &steps) as f64;
        for (t, obs) in model.observations().iter().enumerate() {
            let mentions: Vec<&[u32]> = obs.mentions().map(|m| m.elements.as_slice()).collect();
            let relative: Vec<usize> = obs.levels.iter().enumerate().flat_map(|(r, l)| std::iter::repeat_n(r, l.len())).collect();
            let at = t as f64 / (u - 1) as f64;
            let shift = if revised_by_brute_force(model, t) { params.revised_weight } else { 0.0 };
            brute += utterance_probability_shifted(&plan, &mentions, &relative, &params, n, at, shift).ln();
        }
        let gap = fast - brute;
        let offset = *offset.get_or_insert(gap);
        assert!((gap - offset).abs() < 1e-9 * brute.abs().max(1.0), "{} {plan:?}: dp {fast} vs brute force {brute} (+{offset})", params.model);
    }
}

/// Each model is a distribution over utterances: for every plan of the tiny mission, an
/// utterance of two mentions, summed over every pair of predicates of the universe and every
/// relative order of the two, has probability one — so the mixture model's mixture weighs
/// the final plan's term against the alternative's on one scale. The unordered reading (the
/// mixture model's default) keeps to at most one: what its noise mentions' weight leaves
/// unspent is the speaker's, on utterances never said.
#[test]
fn every_models_utterance_probabilities_sum_to_one() {
    for k in 0..6 {
        assert_eq!(inference::model::weak_orderings(k), brute_weak_orderings(k).len() as f64, "weak orderings of {k}");
    }
    let model = tiny(true, Params::paper());
    let n = model.universe_len();
    let placed = Params { unordered_share: 0.0, ..Params::mixture() };
    let unordered = [Params::mixture(), Params { unordered_share: 0.5, ..Params::mixture() }, Params { unordered_share: 1.0, ..Params::paper() }];
    for (params, whole) in [Params::paper(), Params { w_p: 0.6, beta: 2.0, ..Params::paper() }, placed].map(|p| (p, true)).into_iter().chain(unordered.map(|p| (p, false))) {
        for plan in PlanState::enumerate(n).into_iter().filter(|p| !p.is_empty()) {
            for at in [0.0, 0.5, 1.0] {
                let mut total = 0.0;
                for a in 0..n as u32 {
                    for b in 0..n as u32 {
                        for relative in brute_weak_orderings(2) {
                            total += utterance_probability(&plan, &[&[a], &[b]], &relative, &params, n as f64, at);
                        }
                    }
                }
                if whole {
                    assert!((total - 1.0).abs() < 1e-12, "{} {plan:?} at {at}: the utterances' probabilities sum to {total}", params.model);
                } else {
                    assert!(total <= 1.0 + 1e-12, "{} at share {} {plan:?} at {at}: the utterances' probabilities sum to {total}", params.model, params.unordered_share);
                }
            }
        }
    }
    // With coarse orders the normaliser keeps room for as many as a plan can have: two, for
    // three mentions in three steps (({a, b}, {c}) and ({a}, {b, c})). A latent assignment
    // with fewer leaves that room unspent: the sum is at most one, short of it by no more than
    // the room.
    for params in [Params { coarse_beta: 1.5, unordered_share: 0.0, ..Params::mixture() }, Params { coarse_beta: 2.5, ..Params::paper() }] {
        let z = params.beta.exp() + 13.0 - 1.0 + 2.0 * (params.coarse_beta.exp() - 1.0);
        let room = 2.0 * (params.coarse_beta.exp() - 1.0) / z;
        for plan in PlanState::enumerate(n).into_iter().filter(|p| !p.is_empty() && p.num_steps() <= 3) {
            let mut total = 0.0;
            for a in 0..n as u32 {
                for b in 0..n as u32 {
                    for c in 0..n as u32 {
                        for relative in brute_weak_orderings(3) {
                            total += utterance_probability(&plan, &[&[a], &[b], &[c]], &relative, &params, n as f64, 1.0);
                        }
                    }
                }
            }
            assert!(total <= 1.0 + 1e-12 && total >= 1.0 - room - 1e-12, "{} {plan:?}: {total} (room {room})", params.model);
        }
    }
}

/// The checker's incremental verdicts (from the first changed step, reusing the current
/// plan's step states) agree with checking each plan from scratch, along a long chain of
/// proposals on the rescue mission.
#[test]
fn incremental_validity_agrees_with_checking_from_scratch() {
    use rand::SeedableRng;
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mission = Arc::new(Mission::load(root.join("missions/rescue")).unwrap());
    let mut model = Model::new(mission.clone(), Prior::Pddl(mission.task().clone()), Params::paper());
    let d: Dialogue = std::fs::read_to_string(root.join("missions/rescue/dialogues/table1.dialogue")).unwrap().parse().unwrap();
    for u in d.utterances() {
        model.add_utterance(u).unwrap();
    }
    // Add the crews and the mechanic, so that valid plans exist.
    for u in ["({ST(rm,C)}, {ST(bm,F)}, {ST(bm,H)})", "({ST(mech,A)}, {ST(mech,D)}, {ST(mech,E)}, {ST(mech,G)})"] {
        model.add_utterance(&u.parse().unwrap()).unwrap();
    }
    let mut incremental = PlanChecker::new(&model).without_cache();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
    let mix = MoveMix::marginal();
    let full = "({ST(rr,B), ST(br,G)}, {ST(rr,D), ST(br,F), ST(rm,B), ST(mech,G)}, {ST(rr,C), ST(br,E), ST(bm,F), ST(mech,D)}, \
                {ST(rr,A), ST(br,H), ST(rm,C), ST(mech,E)}, {ST(bm,H), ST(mech,A)})";
    let start = model.from_plan(&full.parse().unwrap()).unwrap();
    let mut current = start.clone();
    assert!(incremental.set_current(&current), "the full rescue plan is valid");
    let mut proposal = current.clone();
    let (mut valid_seen, mut checked) = (0, 0);
    for i in 0..20_000 {
        if i % 100 == 0 {
            current = start.clone();
            incremental.set_current(&current);
        }
        let mv = mix.choose(&mut rng);
        if mv.propose(&current, &mut proposal, &mut rng).is_none() {
            continue;
        }
        let fast = incremental.check_proposal(&current, &proposal);
        let slow = PlanChecker::new(&model).without_cache().is_valid(&proposal);
        assert_eq!(fast, slow, "{proposal:?} from {current:?}");
        checked += 1;
        valid_seen += usize::from(slow);
        // Walk near the valid plans, so that both kinds are current and proposed.
        if rand::Rng::random_bool(&mut rng, if slow { 0.9 } else { 0.1 }) {
            std::mem::swap(&mut current, &mut proposal);
            incremental.accept();
        }
    }
    assert!(checked > 10_000 && valid_seen > 200, "{valid_seen} valid of {checked}");
}

/// Each move's Metropolis-Hastings kernel, built exactly over every plan of the tiny mission —
/// proposals from the move's enumerated outcomes, acceptance from the Hastings ratio the move
/// reports when it proposes — leaves the exact posterior stationary (`πP = π` to rounding); and
/// the move's own random proposals follow its enumerated outcomes, so that a wrong reverse
/// probability cannot hide behind `outcomes` agreeing with it. (A wrong merge/split reverse
/// probability moves π by far more than the 1e-12 allowed; the sampling tests' TV bound is too
/// coarse to see it.)
#[test]
fn every_moves_kernel_leaves_the_exact_posterior_stationary() {
    for params in [Params { w_p: 0.8, alpha: 3.0, beta: 2.0, ..Params::paper() }, Params { alpha: 3.0, ..Params::mixture() }] {
        kernels_leave_the_posterior_stationary(&tiny(true, params));
    }
}

fn kernels_leave_the_posterior_stationary(model: &Model) {
    use rand::SeedableRng;
    let exact = exact(model);
    let index: HashMap<&PlanState, usize> = exact.iter().enumerate().map(|(i, (p, _))| (p, i)).collect();
    let log_pi: Vec<f64> = exact.iter().map(|(_, p)| p.ln()).collect();
    let moves: Vec<Box<dyn Move>> =
        vec![Box::new(PaperPredicate), Box::new(PaperSwap), Box::new(Relocate), Box::new(MergeSplit), Box::new(Exchange), Box::new(Substitute)];
    let draws = 4_000u32;
    for mv in &moves {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let mut flow = vec![0.0f64; exact.len()];
        let mut out = PlanState::empty(model.universe_len());
        for (i, (x, px)) in exact.iter().enumerate() {
            let outcomes = mv.outcomes(x);
            // The move's own proposals: how often each plan, and the ratio reported for it.
            let mut drawn: HashMap<PlanState, (u32, f64)> = HashMap::new();
            for _ in 0..draws {
                let Some(r) = mv.propose(x, &mut out, &mut rng) else { continue };
                if out == *x {
                    continue;
                }
                let reported = r.log_reverse - r.log_forward;
                let e = drawn.entry(out.clone()).or_insert((0, reported));
                e.0 += 1;
                let same = (e.1 == reported) || (e.1 - reported).abs() < 1e-12;
                assert!(same, "{}: two ratios for {x:?} -> {out:?}", mv.name());
            }
            for y in drawn.keys() {
                assert!(outcomes.iter().any(|o| &o.0 == y), "{}: proposed {y:?} from {x:?}, not an outcome", mv.name());
            }
            // Binomial frequencies within 6 standard errors (+1/draws): over the ~30k cells of
            // all plans and moves, a false alarm has probability below 1e-4.
            let mut stay = 1.0;
            for (y, q) in &outcomes {
                let (count, ratio) = drawn.get(y).copied().unwrap_or_else(|| panic!("{}: {y:?} (q = {q}) never proposed from {x:?}", mv.name()));
                let f = f64::from(count) / f64::from(draws);
                let tolerance = 6.0 * (q * (1.0 - q) / f64::from(draws)).sqrt() + 1.0 / f64::from(draws);
                assert!((f - q).abs() <= tolerance, "{}: {x:?} -> {y:?} proposed {f:.4} of the time, enumerated {q:.4}", mv.name());
                let j = index[y];
                let a = if ratio == f64::NEG_INFINITY { 0.0 } else { (log_pi[j] - log_pi[i] + ratio).exp().min(1.0) };
                flow[j] += px * q * a;
                stay -= q * a;
            }
            flow[i] += px * stay;
        }
        let worst = flow.iter().zip(&exact).map(|(f, (_, p))| (f - p).abs()).fold(0.0, f64::max);
        eprintln!("{}: max |(πP − π)(y)| = {worst:.2e}", mv.name());
        assert!(worst < 1e-12, "{}: the kernel moves the posterior by {worst:.2e}", mv.name());
    }
}

/// The shape prior from each term's own count ([`Schedule::late`], [`Model::delayed`],
/// [`Model::overlaps`], [`Achievements::redundant`]), summed term by term in the documented
/// order, each where it can act.
fn shape_by_terms(model: &Model, plan: &PlanState) -> f64 {
    let p = model.params();
    let mut shape = p.step_weight * plan.num_steps() as f64;
    if let Some(schedule) = model.schedule() {
        let weight = match schedule.enablers_from() {
            Enablers::Domain { .. } => p.late_weight,
            Enablers::SharedObjects { .. } => p.shared_late_weight,
        };
        shape += weight * schedule.late(plan) as f64;
    }
    if p.delay_weight != 0.0 || p.overlap_weight != 0.0 {
        shape += p.delay_weight * model.delayed(plan) as f64;
        shape += p.overlap_weight * model.overlaps(plan) as f64;
    }
    if let Some(achievements) = model.achievements() {
        shape += p.redundant_weight * achievements.redundant(plan) as f64;
    }
    shape
}

/// The shape prior with a floor is the sum of its terms' counts, to the bit, where that is above
/// the floor, and `None` exactly where it is not: for every plan of the tiny mission, floors
/// around each plan's own value, under a domain and a replaced one (shared objects), with and
/// without the redundancy prior, with weights no binary fraction holds, and with bonuses
/// (positive weights), which bound nothing.
#[test]
fn the_shape_prior_above_a_floor_is_the_shape_prior_or_none() {
    let odd = Params { delay_weight: -0.7, overlap_weight: -1.3, late_weight: -0.1, redundant_weight: -2.9, ..Params::mixture() };
    let bonus = Params { step_weight: 0.5, overlap_weight: 1.0, ..Params::mixture() };
    let models = [
        tiny(true, Params::mixture()),
        tiny(true, odd),
        tiny(true, bonus),
        tiny(true, Params { redundant_weight: 0.0, ..Params::mixture() }),
        tiny_replaced_domain(Params { shared_late_weight: -1.5, ..Params::mixture() }),
    ];
    assert!(models[3].achievements().is_none() && models[4].schedule().is_some());
    for model in &models {
        let mut low = 0;
        for plan in PlanState::enumerate(model.universe_len()) {
            let shape = shape_by_terms(model, &plan);
            assert_eq!(model.log_shape_prior(&plan).to_bits(), shape.to_bits(), "{plan:?}");
            for floor in [f64::NEG_INFINITY, shape - 2.5, shape - 1e-9, shape, shape + 1e-9, shape + 0.25, shape + 3.0, -0.5, 0.0] {
                let above = model.log_shape_prior_above(&plan, floor);
                let expected = (shape > floor).then_some(shape);
                assert_eq!(above.map(f64::to_bits), expected.map(f64::to_bits), "{plan:?} at floor {floor}: {above:?}, not {expected:?}");
            }
            low += usize::from(shape < -2.0);
        }
        assert!(low > 0, "no plan has two penalties: no floor could cut a count short");
    }
}

/// The screened (delayed-acceptance) kernel itself, run from every plan of the tiny mission
/// under the mixture model, whose shape priors and valid-plan prior make stage one bite, at
/// `β = 1` and on a tempered rung's `π^½`: each transition's frequency matches `q(y|x)·a₁·a₂`,
/// the two stages' acceptance; that kernel leaves the exact target stationary; the accepted
/// plan's cached scores are its own; and the dialogue's likelihood is computed for exactly
/// the proposals stage one lets through, with the shape prior's floor cutting counts short on
/// the way. Somewhere `a₁·a₂` differs from the plain step's acceptance by more than the
/// frequencies' tolerance, so a kernel that ignored the stages would fail.
#[test]
fn the_screened_kernel_accepts_by_both_stages_and_leaves_the_posterior_stationary() {
    use inference::kernel::{ChainState, StepOutcome, mh_step_screened};
    use rand::SeedableRng;
    let model = tiny(true, Params { alpha: 3.0, ..Params::mixture() });
    let exact = exact(&model);
    let index: HashMap<&PlanState, usize> = exact.iter().enumerate().map(|(i, (p, _))| (p, i)).collect();
    let mut checker = PlanChecker::new(&model);
    let mut buf = LikelihoodBuf::default();
    let shape: Vec<f64> = exact.iter().map(|(p, _)| model.log_shape_prior(p)).collect();
    let prior: Vec<f64> = exact.iter().zip(&shape).map(|((p, _), s)| model.log_prior(checker.is_valid(p)) + s).collect();
    let dialogue: Vec<f64> = exact.iter().map(|(p, _)| model.log_dialogue(p, &mut buf)).collect();
    assert!(shape.iter().any(|&s| s != 0.0), "the shape prior never acts: stage one would test validity alone");
    let draws = 2_000u32;
    let moves: Vec<Box<dyn Move>> = vec![Box::new(Relocate), Box::new(MergeSplit)];
    // The posterior itself, and a tempered rung's `π^β`, which stage one divides by.
    for beta in [1.0, 0.5] {
        let z: f64 = exact.iter().map(|(_, p)| p.powf(beta)).sum();
        let target: Vec<f64> = exact.iter().map(|(_, p)| p.powf(beta) / z).collect();
        let mut widest_gap = 0.0f64;
        let mut cut_short = 0u32;
        for mv in &moves {
            let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
            let mut flow = vec![0.0f64; exact.len()];
            for (i, (x, _)) in exact.iter().enumerate() {
                let mut landed: HashMap<PlanState, u32> = HashMap::new();
                let (mut judged, mut computed) = (0u32, 0u32);
                for _ in 0..draws {
                    let mut state = ChainState::with_shape(x.clone(), dialogue[i] + shape[i], shape[i], &mut checker);
                    let mut proposal = x.clone();
                    let mut log_shape = |p: &PlanState, floor: f64| {
                        let above = model.log_shape_prior_above(p, floor);
                        cut_short += u32::from(above.is_none());
                        above
                    };
                    let mut log_dialogue = |p: &PlanState| {
                        computed += 1;
                        model.log_dialogue(p, &mut buf)
                    };
                    let outcome =
                        mh_step_screened(&mut state, &mut proposal, mv.as_ref(), &model, &mut checker, &mut log_shape, &mut log_dialogue, beta, &mut rng);
                    if matches!(outcome, StepOutcome::Accepted | StepOutcome::Rejected) {
                        judged += 1;
                    }
                    if state.plan != *x {
                        assert_eq!(outcome, StepOutcome::Accepted);
                        let j = index[&state.plan];
                        assert_eq!((state.log_lik, state.log_shape), (dialogue[j] + shape[j], shape[j]), "{}: the accepted plan's cached scores", mv.name());
                        *landed.entry(state.plan).or_default() += 1;
                    }
                }
                assert_eq!(computed, judged, "{}: likelihoods computed from {x:?} beyond the proposals stage one passed", mv.name());
                let mut stay = 1.0;
                for (y, q) in mv.outcomes(x) {
                    let j = index[&y];
                    let back: f64 = mv.outcomes(&y).iter().filter(|(z, _)| z == x).map(|(_, q)| q).sum();
                    let ratio = back.ln() - q.ln();
                    let stage_one = (beta * (prior[j] - prior[i]) + ratio).min(0.0);
                    let a = (stage_one + (beta * (dialogue[j] - dialogue[i])).min(0.0)).exp();
                    let plain = (beta * (prior[j] + dialogue[j] - prior[i] - dialogue[i]) + ratio).exp().min(1.0);
                    let f = f64::from(landed.get(&y).copied().unwrap_or(0)) / f64::from(draws);
                    let p = q * a;
                    let tolerance = 6.0 * (p * (1.0 - p) / f64::from(draws)).sqrt() + 1.0 / f64::from(draws);
                    assert!((f - p).abs() <= tolerance, "{} at β {beta}: {x:?} -> {y:?} taken {f:.4} of the time, q·a₁·a₂ = {p:.4}", mv.name());
                    widest_gap = widest_gap.max(q * (plain - a) - 2.0 * tolerance);
                    flow[j] += target[i] * p;
                    stay -= p;
                }
                flow[i] += target[i] * stay;
            }
            let worst = flow.iter().zip(&target).map(|(f, p)| (f - p).abs()).fold(0.0, f64::max);
            eprintln!("{} screened at β {beta}: max |(πP − π)(y)| = {worst:.2e}", mv.name());
            assert!(worst < 1e-12, "{} at β {beta}: the screened kernel moves the target by {worst:.2e}", mv.name());
        }
        assert!(widest_gap > 0.0, "β {beta}: two stages never accept visibly less than one: the test cannot tell the kernels apart");
        assert!(cut_short > 0, "β {beta}: the shape prior's floor never cut a count short: its shortcut went untested");
    }
}

/// The tempering swap's acceptance keeps the product target `π(x)·π(y)^β` exactly: for every
/// pair of plans of the tiny mission, what flows into `(y, x)` — the swap from `(x, y)`, and
/// `(y, x)` refusing its own swap — is its own mass.
#[test]
fn tempering_swaps_leave_the_tempered_product_stationary() {
    use inference::kernel::swap_log_acceptance;
    let model = tiny(true, Params { w_p: 0.8, alpha: 3.0, beta: 2.0, ..Params::paper() });
    let exact = exact(&model);
    let ld: Vec<f64> = exact.iter().map(|(_, p)| p.ln()).collect();
    for beta in [0.5, 0.1] {
        // Σ_{x,y} π(x) π(y)^β = Σ_y π(y)^β, since π sums to one.
        let z: f64 = ld.iter().map(|l| (beta * l).exp()).sum();
        let pi = |x: usize, y: usize| (ld[x] + beta * ld[y]).exp() / z;
        let mut worst = 0.0f64;
        for x in 0..ld.len() {
            for y in 0..ld.len() {
                let a_xy = swap_log_acceptance(1.0, ld[x], beta, ld[y]).exp();
                let a_yx = swap_log_acceptance(1.0, ld[y], beta, ld[x]).exp();
                let into_yx = pi(x, y) * a_xy + pi(y, x) * (1.0 - a_yx);
                worst = worst.max((into_yx - pi(y, x)).abs());
            }
        }
        assert!(worst < 1e-15, "β {beta}: the swap moves the product target by {worst:.2e}");
    }
}

#[test]
fn the_tempered_sampler_matches_the_exact_posterior_on_its_cold_chain() {
    let schedule = Schedule { rungs: 3, hottest: 0.2, ..marginal_schedule() };
    check(SamplerKind::Marginal, &tiny(true, Params::paper()), Schedule { mh_steps: 3 * schedule.mh_steps, ..schedule }, 14);
}

/// Each utterance's log likelihood, as `log_utterances` gives it, sums to the dialogue's, for
/// every plan of the tiny mission, under both models and at unordered shares 0, ½ and 1.
#[test]
fn the_utterances_log_likelihoods_sum_to_the_dialogues() {
    for params in [Params::mixture(), Params { unordered_share: 0.0, ..Params::mixture() }, Params { unordered_share: 0.5, ..Params::mixture() }, Params::paper()] {
        let model = coarse_dialogue(params);
        let mut buf = LikelihoodBuf::default();
        for plan in PlanState::enumerate(model.universe_len()).into_iter().filter(|p| !p.is_empty()) {
            let terms = model.log_utterances(&plan, &mut buf);
            assert_eq!(terms.len(), model.observations().len());
            let whole = model.log_dialogue(&plan, &mut buf);
            assert!((terms.iter().sum::<f64>() - whole).abs() < 1e-9 * whole.abs().max(1.0), "{plan:?}: {terms:?} vs {whole}");
        }
    }
}
