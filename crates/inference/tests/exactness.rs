//! The samplers against the exact posterior. On a mission small enough to enumerate every
//! plan (4 predicates in the universe: 150 plans, validity mattering), the exact posterior is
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
use inference::model::{LikelihoodBuf, Model, Params, PlanChecker, Prior};
use inference::plan_state::PlanState;
use inference::moves::{Move, MoveMix, PaperPredicate, PaperSwap, Ratio};
use inference::sampler::{self, Run, SamplerKind, Schedule};
use mission::Mission;
use protocol::Dialogue;

fn tiny(prior_pddl: bool, params: Params) -> Model {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny");
    let mission = Arc::new(Mission::load(&dir).unwrap());
    let prior = if prior_pddl { Prior::Pddl(mission.task().clone()) } else { Prior::Uniform };
    let mut model = Model::new(mission, prior, params);
    let dialogue: Dialogue = std::fs::read_to_string(dir.join("dialogue.txt")).unwrap().parse().unwrap();
    for u in dialogue.utterances() {
        model.add_utterance(u).unwrap();
    }
    assert_eq!(model.universe_len(), 4);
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

fn marginal_schedule() -> Schedule {
    Schedule { mh_steps: 400_000, mh_per_sweep: 0, thin: 10, chains: 4, warmup: 0.1, threads: 2 }
}

fn paper_schedule() -> Schedule {
    Schedule { mh_steps: 60_000 * 40, mh_per_sweep: 40, thin: 4, chains: 1, warmup: 0.0, threads: 1 }
}

#[test]
fn marginal_sampler_matches_the_exact_posterior() {
    check(SamplerKind::Marginal, &tiny(true, Params::default()), marginal_schedule(), 11);
}

#[test]
fn marginal_sampler_matches_without_the_pddl_prior_and_with_other_constants() {
    let params = Params { w_p: 0.6, alpha: 3.0, beta: 2.0 };
    check(SamplerKind::Marginal, &tiny(false, params), marginal_schedule(), 12);
    check(SamplerKind::Marginal, &tiny(true, params), marginal_schedule(), 13);
}

#[test]
fn paper_sampler_matches_the_exact_posterior() {
    let params = Params { w_p: 0.8, alpha: 3.0, beta: 2.0 };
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
    let model = tiny(true, Params { w_p: 0.8, alpha: 3.0, beta: 2.0 });
    let exact = exact(&model);
    let corrected = MoveMix::new(vec![(Box::new(PaperPredicate), 0.8), (Box::new(PaperSwap), 0.2)]);
    let run = sampler::run_marginal_with(&model, &marginal_schedule(), 31, &corrected);
    let (tv, bound, _) = tv_and_bound(&exact, &run);
    assert!(tv <= bound, "corrected: TV {tv:.4} > {bound:.4}");
    let uncorrected = MoveMix::new(vec![
        (Box::new(AssumedSymmetric(PaperPredicate)), 0.8),
        (Box::new(AssumedSymmetric(PaperSwap)), 0.2),
    ]);
    let run = sampler::run_marginal_with(&model, &marginal_schedule(), 32, &uncorrected);
    let (tv, bound, _) = tv_and_bound(&exact, &run);
    eprintln!("uncorrected: TV {tv:.4} vs bound {bound:.4}");
    assert!(tv > bound, "without the correction the chain should miss the posterior: TV {tv:.4} ≤ {bound:.4}");
}

/// `log_marginal` (the dynamic programme) and `log_conditional` against the paper's formulas
/// summed by brute force over every latent assignment, for every plan of the tiny mission.
#[test]
fn the_marginal_likelihood_is_the_brute_force_sum_over_latent_steps() {
    for params in [Params::default(), Params { w_p: 0.6, alpha: 3.0, beta: 2.0 }] {
        let model = tiny(true, params);
        let n = model.universe_len() as f64;
        let mut buf = LikelihoodBuf::default();
        for plan in PlanState::enumerate(model.universe_len()) {
            let fast = model.log_marginal(&plan, &mut buf);
            if plan.is_empty() {
                assert_eq!(fast, f64::NEG_INFINITY);
                continue;
            }
            let k = plan.num_steps();
            let t = plan.len() as f64;
            let mut brute = 0.0;
            for obs in model.observations() {
                let mentions: Vec<&inference::model::Mention> = obs.mentions().collect();
                let relative: Vec<usize> = obs.levels.iter().enumerate().flat_map(|(r, l)| std::iter::repeat_n(r, l.len())).collect();
                let mut sum = 0.0;
                let mut s = vec![0usize; mentions.len()];
                loop {
                    // p(s'|s) ∝ e^β when the dense ranking of s is the utterance's order.
                    let mut sorted: Vec<usize> = s.clone();
                    sorted.sort();
                    sorted.dedup();
                    let ranks: Vec<usize> = s.iter().map(|x| sorted.iter().position(|y| y == x).unwrap()).collect();
                    let mut term = if ranks == relative { params.beta.exp() } else { 1.0 };
                    for (m, &j) in mentions.iter().zip(&s) {
                        let size = plan.size(j) as f64;
                        let here = m.elements.iter().filter(|&&x| plan.step_of(x as usize) == Some(j)).count() as f64;
                        let p_s = size / t;
                        let p_p = params.w_p * here / size + (1.0 - params.w_p) * m.elements.len() as f64 / n;
                        term *= p_s * p_p;
                    }
                    sum += term;
                    // next assignment
                    let mut i = 0;
                    while i < s.len() {
                        s[i] += 1;
                        if s[i] < k {
                            break;
                        }
                        s[i] = 0;
                        i += 1;
                    }
                    if i == s.len() {
                        break;
                    }
                }
                brute += sum.ln();
            }
            assert!((fast - brute).abs() < 1e-9 * brute.abs().max(1.0), "{plan:?}: dp {fast} vs brute force {brute}");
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
    let mut model = Model::new(mission.clone(), Prior::Pddl(mission.task().clone()), Params::default());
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
