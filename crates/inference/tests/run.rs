//! What the marginal sampler's run does with its budget: chains that have converged stop short
//! of it, chains that have not run it out, and neither depends on how the run is cut.

use std::path::Path;
use std::sync::Arc;

use inference::corpus::Generator;
use inference::diagnostics::Convergence;
use inference::eval::Condition;
use inference::model::{Model, Params, Prior};
use inference::sampler::{self, MarginalRun, Run, STOP_ESS, Sample, Schedule};
use inference::summary::evidence;
use mission::Mission;
use protocol::Dialogue;

/// Models to run: the tiny mission of the exactness tests (1082 plans), whose posterior chains
/// agree on early, with and without its specification, and a corpus session (`inferd corpus
/// --generator teams`, seed 2) under No PDDL, whose wide posterior they do not.
fn models() -> Vec<(String, Model)> {
    let tiny = Arc::new(Mission::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny")).expect("the tiny mission"));
    let dialogue: Dialogue = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny/dialogue.txt"))
        .expect("its dialogue")
        .parse()
        .expect("it parses");
    let mut out = Vec::new();
    for (name, prior) in [("tiny under PDDL", Prior::Pddl(tiny.task().clone())), ("tiny under No PDDL", Prior::Uniform)] {
        let mut model = Model::new(tiny.clone(), prior, Params::mixture());
        for u in dialogue.utterances() {
            model.add_utterance(u).expect("a tiny utterance resolves");
        }
        out.push((name.to_string(), model));
    }
    let flood = Arc::new(Mission::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../missions/flood")).expect("the flood mission"));
    let session = Generator::Teams.generate(&flood, 1, 2).expect("sessions generate").remove(0);
    let mut model = Model::new(flood.clone(), Condition::NoPddl.prior(&flood).expect("its prior"), Params::mixture());
    for line in session.dialogue.lines() {
        model.add_utterance(&line.utterance).expect("a corpus utterance resolves");
    }
    out.push((format!("{} under No PDDL", session.name), model));
    out
}

fn schedule(stop_ess: Option<f64>) -> Schedule {
    Schedule { mh_steps: 240_000, thin: 40, threads: 2, stop_ess, ..Schedule::marginal() }
}

/// Whether the run's chains, as they ended, meet the rule they are stopped by.
fn converged_enough(run: &Run, stop_ess: f64) -> bool {
    let by_chain: Vec<Vec<&Sample>> = (0..run.chain_bests.len()).map(|c| run.samples.iter().filter(|s| s.chain == c).collect()).collect();
    let best = run.chain_bests.iter().max_by(|a, b| a.log_post.total_cmp(&b.log_post)).expect("chains");
    let assessment = Convergence::DEFAULT.assess(&evidence(&by_chain, &run.chain_bests), (best.log_post, best.valid));
    assessment.converged() && assessment.ess.is_some_and(|e| e >= stop_ess)
}

/// Chains stop early only once they meet the convergence rule with `STOP_ESS` effective
/// samples, and on the tiny mission, whose posterior they agree on early, they do.
#[test]
fn converged_chains_stop_short_of_the_budget_and_only_then() {
    let mut stopped = 0;
    for (name, model) in models() {
        let whole = sampler::run_marginal(&model, &schedule(None), 1);
        let run = sampler::run_marginal(&model, &schedule(Some(STOP_ESS)), 1);
        assert!(run.stats.mh_steps <= whole.stats.mh_steps, "{name}: {} chain steps with the stop, {} without", run.stats.mh_steps, whole.stats.mh_steps);
        if run.stats.mh_steps < whole.stats.mh_steps {
            stopped += usize::from(name.starts_with("tiny"));
            assert!(converged_enough(&run, STOP_ESS), "{name}: stopped at {} of {} steps unconverged", run.stats.mh_steps, whole.stats.mh_steps);
        }
    }
    assert_eq!(stopped, 2, "the tiny mission's chains, which agree early, did not both stop early");
}

/// A stop the chains never reach leaves the run exactly as without one: judging them does not
/// change what they do.
#[test]
fn an_unreachable_stop_changes_nothing() {
    for (name, model) in models() {
        let whole = sampler::run_marginal(&model, &schedule(None), 3);
        let judged = sampler::run_marginal(&model, &schedule(Some(f64::INFINITY)), 3);
        assert_eq!(judged.stats.mh_steps, whole.stats.mh_steps, "{name}");
        assert_eq!(judged.traces, whole.traces, "{name}");
        assert_eq!(judged.map, whole.map, "{name}");
    }
}

/// Where the chains stop does not depend on the pieces the run is cut into or the threads given
/// to each (the daemon runs it a slice at a time).
#[test]
fn the_early_stop_is_the_same_however_the_run_is_cut() {
    let mut stopped = 0;
    for (name, model) in models() {
        let s = schedule(Some(STOP_ESS));
        let whole = sampler::run_marginal(&model, &s, 5);
        stopped += usize::from(whole.stats.mh_steps < sampler::run_marginal(&model, &schedule(None), 5).stats.mh_steps);
        let mut run = MarginalRun::new(&model, &s, 5);
        while !run.step(&model, 7_919, 1) {}
        let cut = run.finish();
        assert_eq!(cut.stats.mh_steps, whole.stats.mh_steps, "{name}");
        assert_eq!(cut.traces, whole.traces, "{name}");
        assert_eq!(cut.map, whole.map, "{name}");
    }
    assert!(stopped > 0, "no run stopped early: the test shows nothing of where they stop");
}
