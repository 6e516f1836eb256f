//! What the marginal sampler's search guarantees of the plan it returns, whatever its seed.

use std::path::Path;
use std::sync::Arc;

use inference::corpus::Generator;
use inference::eval::Condition;
use inference::model::{LikelihoodBuf, Model, Params, PlanChecker};
use inference::sampler::{self, Schedule};
use inference::search;
use mission::Mission;

/// The returned plan scores at least as high as every top climbed from the dialogue's starts,
/// on a budget too small for the chains to find them all: only two chains start from those
/// tops, and the final climbs start from every one of them again.
#[test]
fn the_returned_plan_is_never_below_a_top_climbed_from_the_dialogue() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../missions");
    let cases = [("rescue", Generator::Teams, "pddl-2"), ("flood", Generator::Teams, "none"), ("rescue", Generator::Paper, "pddl")];
    for (name, generator, condition) in cases {
        let mission = Arc::new(Mission::load(root.join(name)).expect("the mission loads"));
        let condition: Condition = condition.parse().expect("a condition");
        for session in generator.generate(&mission, 3, 2).expect("sessions generate") {
            let mut model = Model::new(mission.clone(), condition.prior(&mission).expect("its prior"), Params::mixture());
            for line in session.dialogue.lines() {
                model.add_utterance(&line.utterance).expect("a corpus utterance resolves");
            }
            let schedule = Schedule { mh_steps: 4_000, threads: 1, ..Schedule::marginal() };
            let run = sampler::run_marginal(&model, &schedule, 1);
            let (mut checker, mut buf, mut work) = (PlanChecker::new(&model), LikelihoodBuf::default(), 0);
            for start in search::dialogue_starts(&model) {
                let (top, lp, _) = search::climb(&model, &mut checker, &mut buf, &start, search::MAX_ROUNDS, &mut work);
                assert!(
                    run.map.1 >= lp - 1e-9,
                    "{} under {condition}: returned {:.3}, but {:?} climbs to {:.3}",
                    session.name,
                    run.map.1,
                    top.to_steps(),
                    lp
                );
            }
        }
    }
}

/// Why the final climbs also start from each plan compacted: a plan strung out over many steps
/// can be a top that no single move improves while the same tasks laid out in parallel climb
/// higher. Sessions of the corpora `inferd corpus` writes (seed 1) where the dialogue's starts
/// climb to such a top, under the conditions without a schedule prior.
#[test]
fn a_strung_out_top_compacted_and_climbed_again_ends_higher() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../missions");
    let check = |name: &str, generator: Generator, session: &str, condition: &str| {
        let mission = Arc::new(Mission::load(root.join(name)).expect("the mission loads"));
        let condition: Condition = condition.parse().expect("a condition");
        let sessions = generator.generate(&mission, 10, 1).expect("sessions generate");
        let session = sessions.iter().find(|s| s.name == session).expect("the session");
        let mut model = Model::new(mission.clone(), condition.prior(&mission).expect("its prior"), Params::mixture());
        for line in session.dialogue.lines() {
            model.add_utterance(&line.utterance).expect("a corpus utterance resolves");
        }
        let compaction = model.compaction().expect("no schedule prior acts, so the climb compacts");
        let (mut checker, mut buf, mut work) = (PlanChecker::new(&model), LikelihoodBuf::default(), 0);
        let escaped = search::dialogue_starts(&model).iter().any(|start| {
            let (top, lp, reached) = search::climb(&model, &mut checker, &mut buf, start, search::MAX_ROUNDS, &mut work);
            assert!(reached, "{} climbs to a top", session.name);
            let compact = compaction.compact(&top).expect("shared objects compact");
            let (_, higher, _) = search::climb(&model, &mut checker, &mut buf, &compact, search::MAX_ROUNDS, &mut work);
            higher > lp + 1.0
        });
        assert!(escaped, "{} under {condition}: no top of the dialogue's starts climbs higher compacted", session.name);
    };
    check("rescue", Generator::Teams, "teams-02", "none");
    check("rescue", Generator::Teams, "teams-08", "pddl-2");
    check("flood", Generator::Teams, "teams-07", "pddl-2");
    check("rescue", Generator::Paper, "session-02", "none");
}
