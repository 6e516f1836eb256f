//! Likelihood speed: `cargo bench -p inference --bench likelihood` prints one JSON object per
//! model.
//!
//! `Model::log_marginal` is most of the marginal sampler's time (three quarters of it on the
//! teams corpora's sessions), so a change to it is best timed alone, without the chains' noise.
//! Timed on the first sessions of the three corpora the README reports (paper-rescue,
//! teams-rescue, teams-flood, as `inferd corpus` writes them), under PDDL, each at the same
//! plans — half of them the true plan with a few elements moved, as a chain near the mode
//! proposes, half random — for the paper's model, the mixture without the coarse-order term,
//! and the mixture. The models alternate within each round; the figures are medians over
//! rounds of the time per call and of its ratio to the paper's model in the same round. A line
//! of its own times the mixture's plan-shape priors (`log_shape_prior`, part of each of its
//! `log_marginal` calls) at the same plans, so that their share of a call shows.

use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

use inference::corpus::Generator;
use inference::eval::Condition;
use inference::model::{LikelihoodBuf, Model, Params};
use inference::plan_state::PlanState;
use inference::sampler::random_plan;
use mission::Mission;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

const SESSIONS_PER_CORPUS: usize = 6;
const PLANS_PER_SESSION: usize = 300;
const ROUNDS: usize = 15;

/// The true plan with one to three elements moved (to a step, a new step, or out): the
/// kind of plan a chain near the mode proposes.
fn near(truth: &PlanState, rng: &mut Pcg64) -> PlanState {
    let mut plan = truth.clone();
    for _ in 0..rng.random_range(1..=3) {
        let x = rng.random_range(0..plan.universe_len());
        if plan.step_of(x).is_some() {
            plan.remove(x);
        }
        match rng.random_range(0..4) {
            0 => {}
            1 => plan.insert_new(x, rng.random_range(0..=plan.num_steps())),
            _ if plan.num_steps() > 0 => plan.insert_into(x, rng.random_range(0..plan.num_steps())),
            _ => plan.insert_new(x, 0),
        }
    }
    plan
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

/// Every session's model under `params`, its dialogue added utterance by utterance.
fn models(cases: &[(Arc<Mission>, inference::corpus::Session)], params: Params) -> Vec<Model> {
    cases
        .iter()
        .map(|(mission, session)| {
            let prior = Condition::Pddl.prior(mission).expect("the full specification");
            let mut model = Model::new(mission.clone(), prior, params);
            for line in session.dialogue.lines() {
                model.add_utterance(&line.utterance).expect("a corpus utterance resolves");
            }
            model
        })
        .collect()
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../missions");
    let rescue = Arc::new(Mission::load(root.join("rescue")).expect("missions/rescue"));
    let flood = Arc::new(Mission::load(root.join("flood")).expect("missions/flood"));
    let mut cases = Vec::new();
    for (mission, generator, n) in [(&rescue, Generator::Paper, 23), (&rescue, Generator::Teams, 30), (&flood, Generator::Teams, 30)] {
        let sessions = generator.generate(mission, n, 1).expect("the corpus generates");
        cases.extend(sessions.into_iter().take(SESSIONS_PER_CORPUS).map(|s| (mission.clone(), s)));
    }
    let configs = [
        ("paper", Params::paper()),
        ("mixture, no coarse-order term", Params { coarse_beta: 0.0, ..Params::mixture() }),
        ("mixture", Params::mixture()),
    ];
    let all: Vec<Vec<Model>> = configs.iter().map(|&(_, p)| models(&cases, p)).collect();
    let mut rng = Pcg64::seed_from_u64(1);
    let plans: Vec<Vec<PlanState>> = all[0]
        .iter()
        .zip(&cases)
        .map(|(m, (_, session))| {
            let truth = m.from_plan(&session.truth).expect("the true plan is in the universe");
            (0..PLANS_PER_SESSION)
                .map(|i| if i % 2 == 0 { near(&truth, &mut rng) } else { random_plan(m.universe_len(), &mut rng) })
                .collect()
        })
        .collect();
    let calls = plans.iter().map(Vec::len).sum::<usize>() as f64;
    let mut buf = LikelihoodBuf::default();
    let mut per_call = vec![Vec::new(); configs.len()];
    let mut checksum = 0.0;
    for _ in 0..ROUNDS {
        for (c, models) in all.iter().enumerate() {
            let started = Instant::now();
            for (model, plans) in models.iter().zip(&plans) {
                for plan in plans {
                    checksum += std::hint::black_box(model.log_marginal(std::hint::black_box(plan), &mut buf));
                }
            }
            per_call[c].push(started.elapsed().as_secs_f64() * 1e9 / calls);
        }
    }
    // The mixture's plan-shape priors alone (inside every `log_marginal` of the mixture), in
    // rounds of their own after the pass's.
    let mixture = all.last().expect("the mixture's models");
    let mut shape = Vec::new();
    for _ in 0..ROUNDS {
        let started = Instant::now();
        for (model, plans) in mixture.iter().zip(&plans) {
            for plan in plans {
                checksum += std::hint::black_box(model.log_shape_prior(std::hint::black_box(plan)));
            }
        }
        shape.push(started.elapsed().as_secs_f64() * 1e9 / calls);
    }
    println!("{}", serde_json::json!({ "bench": "log_shape_prior", "model": "mixture", "sessions": cases.len(), "plans_per_session": PLANS_PER_SESSION, "rounds": ROUNDS, "ns_per_call_median": median(shape) }));
    for (c, (name, _)) in configs.iter().enumerate() {
        let ratio = median(per_call[c].iter().zip(&per_call[0]).map(|(x, p)| x / p).collect());
        let line = serde_json::json!({
            "bench": "log_marginal",
            "model": name,
            "sessions": cases.len(),
            "plans_per_session": PLANS_PER_SESSION,
            "rounds": ROUNDS,
            "ns_per_call_median": median(per_call[c].clone()),
            "ratio_to_paper_median": ratio,
        });
        println!("{line}");
    }
    std::hint::black_box(checksum);
}
