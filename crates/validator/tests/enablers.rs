//! What enables what in the rescue domain: an action enables another when it adds a fact the
//! other requires (`GroundTask::enables`, read by the inference model's schedule prior).

use std::path::Path;

use validator::{ActionCall, Task};

fn check(earlier: &str, later: &str, expected: bool) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../missions/rescue");
    let task = Task::load(dir.join("domain.pddl"), dir.join("problem.pddl")).unwrap();
    let mut ground = task.ground();
    let e = ground.action(&ActionCall::parse(earlier).unwrap()).unwrap();
    let l = ground.action(&ActionCall::parse(later).unwrap()).unwrap();
    assert_eq!(ground.enables(e, l), expected, "{earlier} enables {later}");
}

#[test]
fn an_inspection_enables_a_crew_entering_that_room() {
    check("(sendto-robot red_robot b)", "(sendto-medic red_medic b)", true);
    check("(sendto-robot blue_robot e)", "(sendto-mechanic mechanic1 e)", true);
}

#[test]
fn an_inspection_of_another_room_enables_no_crew() {
    check("(sendto-robot red_robot c)", "(sendto-medic red_medic b)", false);
}

#[test]
fn an_agents_task_enables_its_next_one() {
    // `(free ?a)` comes back at the end of each task.
    check("(sendto-robot red_robot b)", "(sendto-robot red_robot c)", true);
    check("(sendto-medic red_medic b)", "(sendto-medic red_medic c)", true);
}

#[test]
fn nothing_a_crew_does_enables_a_robot_or_another_agent() {
    check("(sendto-medic red_medic b)", "(sendto-robot red_robot b)", false);
    check("(sendto-robot red_robot b)", "(sendto-robot blue_robot c)", false);
    check("(sendto-medic red_medic b)", "(sendto-medic blue_medic b)", false);
}

/// What an action brings about (`GroundTask::achieves`, read by the inference model's
/// redundancy prior): the facts true when it ends because of it, less what it required.
fn check_achieves(domain: &str, problem: &str, call: &str, expected: &[&str]) {
    let task = Task::from_text("domain.pddl", domain, "problem.pddl", problem).unwrap();
    let mut ground = task.ground();
    let a = ground.action(&ActionCall::parse(call).unwrap()).unwrap();
    let mut achieved: Vec<String> = ground.achieves(a).into_iter().map(|f| ground.show_fact(f)).collect();
    achieved.sort();
    let mut expected = expected.to_vec();
    expected.sort();
    assert_eq!(achieved, expected, "{call} achieves");
}

fn rescue() -> (String, String) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../missions/rescue");
    (std::fs::read_to_string(dir.join("domain.pddl")).unwrap(), std::fs::read_to_string(dir.join("problem.pddl")).unwrap())
}

#[test]
fn a_task_achieves_its_lasting_effect_and_not_the_agent_it_gives_back() {
    let (domain, problem) = rescue();
    // `(free ?a)`, taken at the start and given back at the end, was required: not achieved.
    check_achieves(&domain, &problem, "(sendto-robot red_robot b)", &["(inspected b)"]);
    check_achieves(&domain, &problem, "(sendto-medic blue_medic c)", &["(assessed c)"]);
    check_achieves(&domain, &problem, "(sendto-mechanic mechanic1 e)", &["(fixed e)"]);
}

const TOGGLES: &str = "(define (domain toggles)
  (:requirements :strips :typing :durative-actions :conditional-effects)
  (:types lamp)
  (:predicates (on ?l - lamp) (warm ?l - lamp) (seen ?l - lamp) (lit ?l - lamp))
  (:durative-action flash
    :parameters (?l - lamp)
    :duration (= ?duration 1)
    :condition (at start (on ?l))
    :effect (and (at start (lit ?l)) (at end (not (lit ?l)))
                 (at start (warm ?l)) (at end (seen ?l)) (at end (on ?l))
                 (when (at end (warm ?l)) (at end (lit ?l)))))
  (:action touch
    :parameters (?l - lamp)
    :precondition (on ?l)
    :effect (and (on ?l) (seen ?l))))";

const TOGGLES_PROBLEM: &str = "(define (problem one) (:domain toggles) (:objects l1 - lamp)
  (:init (on l1)) (:goal (seen l1)))";

#[test]
fn what_an_action_undoes_requires_or_only_may_do_it_does_not_achieve() {
    // `lit` is added at the start and deleted at the end (undone); `on` was required; the
    // conditional `lit` depends on the state. `warm` lasts from the start, `seen` from the end.
    check_achieves(TOGGLES, TOGGLES_PROBLEM, "(flash l1)", &["(warm l1)", "(seen l1)"]);
    check_achieves(TOGGLES, TOGGLES_PROBLEM, "(touch l1)", &["(seen l1)"]);
}
