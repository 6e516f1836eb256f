//! What a degraded problem can still check: the rescue mission's PDDL-1 problem lacks the blue
//! robot and the patient in H (`missions/rescue/problem-pddl1.pddl`).

use std::path::{Path, PathBuf};

use validator::{ActionCall, StepPlan, Task};

fn rescue(file: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../missions/rescue").join(file)
}

fn tasks() -> (Task, Task) {
    let full = Task::load(rescue("domain.pddl"), rescue("problem.pddl")).unwrap();
    let degraded = Task::load(rescue("domain.pddl"), rescue("problem-pddl1.pddl")).unwrap();
    (full, degraded)
}

/// `valid`, or the failing step (`goal` when every step ran) and what failed.
fn verdict(task: &Task, steps: &[&[&str]]) -> String {
    let plan = StepPlan { steps: steps.iter().map(|s| s.iter().map(|c| ActionCall::parse(c).unwrap()).collect()).collect() };
    let report = task.ground().validate_steps(&plan);
    match report.failure {
        None => "valid".to_string(),
        Some(f) => match f.step {
            Some(k) => format!("step {k}: {:?} {}", f.kind, f.action.unwrap_or_default()),
            None => format!("goal: {:?}", f.kind),
        },
    }
}

#[test]
fn a_problem_extended_with_the_objects_it_lacks_lists_them_and_their_optimistic_facts() {
    let (full, degraded) = tasks();
    let (extended, notes) = degraded.with_objects_of(&full);
    assert_eq!(notes, ["blue_robot - robot", "(free blue_robot)"]);
    // What it knew is kept: the red robot, the patients it knows of, its goal.
    let (again, none) = extended.with_objects_of(&full);
    assert!(none.is_empty(), "nothing left to add: {none:?}");
    assert_eq!(again.model().objects.len(), full.model().objects.len());
}

#[test]
fn a_plan_with_the_missing_robot_is_checked_for_the_rest_of_the_plan() {
    let (full, degraded) = tasks();
    let (extended, _) = degraded.with_objects_of(&full);
    let inspect_then_treat: &[&[&str]] = &[&["(sendto-robot blue_robot b)"], &["(sendto-medic red_medic b)"]];
    assert!(verdict(&degraded, inspect_then_treat).contains("blue_robot"), "the degraded problem knows no blue robot");
    // Extended, the blue robot's inspection of B counts: the medic may enter after it, not before.
    let extended_verdict = verdict(&extended, inspect_then_treat);
    assert!(extended_verdict.starts_with("goal:"), "every step runs, only the goal is unmet: {extended_verdict}");
    let treat_first: &[&[&str]] = &[&["(sendto-medic red_medic b)"], &["(sendto-robot blue_robot b)"]];
    let treat_first_verdict = verdict(&extended, treat_first);
    assert!(treat_first_verdict.starts_with("step 0:") && treat_first_verdict.contains("red_medic"), "{treat_first_verdict}");
}

#[test]
fn only_actions_that_a_static_fact_forbids_are_statically_blocked() {
    let (full, degraded) = tasks();
    let check = |task: &Task, call: &str| {
        let mut g = task.ground();
        let a = g.action(&ActionCall::parse(call).unwrap()).unwrap();
        g.statically_blocked(a)
    };
    // No patient in H in the degraded problem, and no action makes one.
    assert!(check(&degraded, "(sendto-medic red_medic h)"));
    assert!(!check(&full, "(sendto-medic red_medic h)"));
    // `free` and `inspected` change during a plan: never static, whatever the initial state.
    assert!(!check(&degraded, "(sendto-medic red_medic b)"));
    assert!(!check(&degraded, "(sendto-robot red_robot h)"));
    // A valve where there is none.
    assert!(check(&full, "(sendto-mechanic mechanic1 b)"));
}

#[test]
fn a_static_fact_the_problem_lacks_is_assumed_and_the_rest_still_checked() {
    let (_, degraded) = tasks();
    let mut g = degraded.ground();
    let treat_h = g.action(&ActionCall::parse("(sendto-medic red_medic h)").unwrap()).unwrap();
    assert!(g.statically_blocked(treat_h));
    assert_eq!(g.assume_static_facts(treat_h), ["(has-patient h)"]);
    assert!(!g.statically_blocked(treat_h));
    assert!(g.assume_static_facts(treat_h).is_empty(), "nothing left to assume");
    let plan = |steps: &[&[&str]]| StepPlan {
        steps: steps.iter().map(|s| s.iter().map(|c| ActionCall::parse(c).unwrap()).collect()).collect(),
    };
    // The medic still waits for the inspection of H.
    let early = g.validate_steps(&plan(&[&["(sendto-medic red_medic h)"], &["(sendto-robot red_robot h)"]]));
    assert_eq!(early.failure.and_then(|f| f.step), Some(0));
    let after = g.validate_steps(&plan(&[&["(sendto-robot red_robot h)"], &["(sendto-medic red_medic h)"]]));
    assert!(after.failure.is_none_or(|f| f.step.is_none()), "every step runs");
}
