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
    check("rescue", Generator::Teams, "teams-08", "none");
    check("rescue", Generator::Teams, "teams-08", "pddl-2");
    check("flood", Generator::Teams, "teams-06", "pddl-2");
    check("rescue", Generator::Paper, "session-10", "none");
    // (Flood's teams-07 under PDDL-2 and the paper generator's session-02 under No PDDL were
    // such sessions until the climb tried the utterances' stated orders; rescue's teams-02 under
    // No PDDL, flood's teams-03 under PDDL-2 and the paper generator's session-05 under No PDDL
    // until the mixture model read noise mentions without a step (stop 38). Each set was found
    // by scanning sessions 01–10 of each generator for the property this test states.)
}

/// The tiny mission (robots r1, r2; medic m1; rooms A, B) under No PDDL, with `dialogue` after
/// a first utterance that names every task in one set (which states no order).
fn tiny_talking(dialogue: &str) -> Model {
    let dialogue = format!("U0: ({{ST(r1,A), ST(r2,A), ST(m1,A), ST(r2,B), ST(r1,B)}})\n{dialogue}");
    let mission = Arc::new(Mission::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/tiny")).expect("the tiny mission loads"));
    let mut model = Model::new(mission, inference::model::Prior::Uniform, Params::mixture());
    for u in dialogue.parse::<protocol::Dialogue>().expect("a dialogue").utterances() {
        model.add_utterance(u).expect("the tiny mission's words");
    }
    model
}

/// `stated_orders` of `plan` under `dialogue`: exactly the plans `expected` lists (in the
/// notation, in any order).
fn check_stated(dialogue: &str, plan: &str, expected: &[&str]) {
    let model = tiny_talking(dialogue);
    let plan = model.from_plan(&plan.parse().expect("a plan")).expect("the plan's words are the dialogue's");
    let mut out = Vec::new();
    search::stated_orders(&model, &plan, &mut out);
    let mut got: Vec<String> = out.iter().map(|p| model.to_plan(p).to_string()).collect();
    got.sort();
    got.dedup();
    let mut want: Vec<String> = expected.iter().map(|p| model.to_plan(&model.from_plan(&p.parse().expect("a plan")).unwrap()).to_string()).collect();
    want.sort();
    assert_eq!(got, want, "under {dialogue:?}");
}

#[test]
fn a_stated_order_is_laid_out_at_the_earliest_or_the_latest_step_its_sets_held() {
    let talk = "U1: ({ST(r1,A)}, {ST(m1,A)}, {ST(r2,B)})\n";
    // The plan has the medic first: each set goes to its elements' step, one after another.
    check_stated(
        talk,
        "({ST(m1,A)}, {ST(r1,A)}, {ST(r2,B)})",
        &["({ST(r1,A)}, {ST(m1,A)}, {ST(r2,B)})"],
    );
    // Already as stated: nothing new.
    check_stated(talk, "({ST(r1,A)}, {ST(m1,A)}, {ST(r2,B)})", &[]);
    // The rest of the plan stays where it was; a set past the plan's end gets a step of its own.
    check_stated(
        talk,
        "({ST(r2,B), ST(r2,A)}, {ST(r1,A), ST(m1,A)})",
        &["({ST(r2,A)}, {ST(r1,A)}, {ST(m1,A)}, {ST(r2,B)})"],
    );
    // A set of two held at two steps: together at the earlier, or at the later, around what
    // stays.
    check_stated(
        "U1: ({ST(r1,A), ST(r2,B)}, {ST(m1,A)})\n",
        "({ST(r1,A)}, {ST(r2,A)}, {ST(r2,B)}, {ST(m1,A)})",
        &["({ST(r1,A), ST(r2,B)}, {ST(r2,A)}, {ST(m1,A)})", "({ST(r2,A)}, {ST(r1,A), ST(r2,B)}, {ST(m1,A)})"],
    );
    // A later set held before an earlier one: at least a step after it.
    check_stated(
        "U1: ({ST(r1,A), ST(r2,B)}, {ST(m1,A)})\n",
        "({ST(m1,A)}, {ST(r1,A)}, {ST(r2,B)})",
        &["({ST(r1,A), ST(r2,B)}, {ST(m1,A)})"],
    );
}

#[test]
fn an_order_the_plan_cannot_take_as_stated_is_left_alone() {
    let plan = "({ST(m1,A)}, {ST(r1,A)}, {ST(r2,B)})";
    // One set: no order.
    check_stated("U1: ({ST(r1,A), ST(m1,A)})\n", plan, &[]);
    // A mention outside the plan.
    check_stated("U1: ({ST(r1,B)}, {ST(m1,A)})\n", plan, &[]);
    // A wildcard: which of its groundings the team meant is not said.
    check_stated("U1: ({ST(r,A)}, {ST(m1,A)})\n", plan, &[]);
    // One element in two sets.
    check_stated("U1: ({ST(r1,A)}, {ST(m1,A)}, {ST(r1,A)})\n", plan, &[]);
}
