//! Small PDDL tasks and plans, one per semantic rule, with VAL's outcome for each. Shared by
//! `semantics.rs` (our validator must give these outcomes) and `val_differential.rs` (VAL
//! itself must give these verdicts, so the expectations are VAL's, not ours).
#![allow(dead_code)]

use protocol::{FailureKind, ValidationReport};
use validator::{GroundTask, Task, TimedPlan};

pub const TOY_DOMAIN: &str = "
(define (domain toy)
  (:requirements :strips :typing :negative-preconditions :equality
                 :disjunctive-preconditions :quantified-preconditions :conditional-effects)
  (:types block - object small - block)
  (:constants table - object)
  (:predicates (on ?x - block ?y - object) (clear ?x - object) (holding ?x - block)
               (handempty) (painted ?x - block) (wet ?x - block))
  (:action pick
    :parameters (?x - block ?y - object)
    :precondition (and (on ?x ?y) (clear ?x) (handempty))
    :effect (and (holding ?x) (clear ?y) (not (on ?x ?y)) (not (clear ?x)) (not (handempty))))
  (:action put
    :parameters (?x - block ?y - object)
    :precondition (and (holding ?x) (clear ?y) (not (= ?x ?y)))
    :effect (and (on ?x ?y) (clear ?x) (handempty) (not (holding ?x))
                 (when (not (= ?y table)) (not (clear ?y)))))
  (:action paint
    :parameters (?x - block)
    :precondition (or (holding ?x) (clear ?x))
    :effect (and (painted ?x) (wet ?x)))
  (:action dry-all
    :parameters ()
    :precondition (exists (?b - block) (wet ?b))
    :effect (forall (?b - block) (not (wet ?b))))
  (:action inspect
    :parameters (?x - small)
    :precondition (and (not (wet ?x)) (forall (?b - block) (not (holding ?b))))
    :effect (and (painted ?x))))
";

pub const TOY_PROBLEM: &str = "
(define (problem stack) (:domain toy)
  (:objects a b - block c - small)
  (:init (on a table) (on b table) (on c table) (clear a) (clear b) (clear c) (clear table) (handempty))
  (:goal (on a b)))
";

pub const TOY_PROBLEM_PAINT: &str = "
(define (problem paint) (:domain toy)
  (:objects a b - block c - small)
  (:init (on a table) (on b table) (on c table) (clear a) (clear b) (clear c) (clear table) (handempty))
  (:goal (and (painted a) (forall (?b - block) (not (wet ?b))))))
";

pub const TIMED_DOMAIN: &str = "
(define (domain timed)
  (:requirements :typing :durative-actions :duration-inequalities)
  (:types agent place)
  (:predicates (at ?a - agent ?p - place) (free ?a - agent) (lit ?p - place)
               (visited ?p - place) (safe ?p - place))
  (:durative-action go
    :parameters (?a - agent ?from ?to - place)
    :duration (= ?duration 2)
    :condition (and (at start (at ?a ?from)) (at start (free ?a)) (over all (safe ?to)))
    :effect (and (at start (not (at ?a ?from))) (at start (not (free ?a)))
                 (at end (at ?a ?to)) (at end (free ?a)) (at end (visited ?to))))
  (:durative-action light
    :parameters (?a - agent ?p - place)
    :duration (<= ?duration 5)
    :condition (and (at start (at ?a ?p)) (at end (at ?a ?p)))
    :effect (and (at start (lit ?p)) (at end (not (lit ?p)))))
  (:action unsafe
    :parameters (?p - place)
    :precondition (safe ?p)
    :effect (not (safe ?p))))
";

pub const TIMED_PROBLEM: &str = "
(define (problem walk) (:domain timed)
  (:objects r1 r2 - agent p q s - place)
  (:init (at r1 p) (at r2 p) (free r1) (free r2) (safe p) (safe q))
  (:goal (visited q)))
";

pub fn task(domain: &str, problem: &str) -> GroundTask {
    Task::from_text("domain.pddl", domain, "problem.pddl", problem)
        .unwrap_or_else(|e| panic!("{e}"))
        .ground()
}

/// A one-line summary of a report, stable enough to compare.
pub fn summary(r: &ValidationReport) -> String {
    let Some(f) = &r.failure else { return "valid".into() };
    let action = f.action.clone().unwrap_or_default();
    let at = f.time.map(protocol::report::trim_float).unwrap_or_default();
    match &f.kind {
        FailureKind::UnsatisfiedPrecondition { condition } => format!("precondition {condition} of {action} at {at}"),
        FailureKind::InvariantViolated { condition } => format!("invariant {condition} of {action} at {at}"),
        FailureKind::Mutex { other_action, fact } => format!("mutex {action} with {other_action} on {fact} at {at}"),
        FailureKind::GoalNotMet { unmet } => format!("goal {}", unmet.join(" ")),
        FailureKind::BadDuration { given, constraint } => format!("duration {action} {given:?} {constraint}"),
        FailureKind::UnknownAction { name } => format!("unknown action {name}"),
        FailureKind::UnknownObject { object } => format!("unknown object {object}"),
        FailureKind::WrongType { object, expected_type, .. } => format!("wrong type {object} not {expected_type}"),
        FailureKind::WrongArity { expected, given } => format!("arity {given} for {expected}"),
    }
}

pub fn check(task: &mut GroundTask, plan: &str, expected: &str) {
    let plan_parsed = TimedPlan::parse(plan).unwrap_or_else(|e| panic!("{plan:?}: {e:?}"));
    let report = task.validate_timed(&plan_parsed);
    assert_eq!(summary(&report), expected, "plan:\n{plan}\nreport: {report}");
}

/// (problem, plan, VAL's outcome) for the STRIPS toy domain.
pub const TOY_CASES: &[(&str, &str, &str)] = &[
    ("stack", "1: (pick a table)\n2: (put a b)", "valid"),
    // Untimed lines get times 1, 2, 3 in file order.
    ("stack", "(pick a table)\n(put a b)", "valid"),
    ("stack", "2: (put a b)\n1: (pick a table)", "valid"),
    ("stack", "1: (put a b)", "precondition (holding a) of (put a b) at 1.000"),
    ("stack", "1: (pick a table)", "goal (on a b)"),
    ("stack", "", "goal (on a b)"),
    // Negative precondition.
    ("paint", "1: (paint c)\n2: (inspect c)", "precondition (not (wet c)) of (inspect c) at 2.000"),
    // Equality.
    ("stack", "1: (pick a table)\n2: (put a a)", "precondition false (an equality test or a quantifier over no objects) of (put a a) at 2.000"),
    // Disjunction.
    ("stack", "1: (pick a table)\n2: (put a b)\n3: (paint b)", "precondition (or (holding b) (clear b)) of (paint b) at 3.000"),
    // Existential precondition and universal effect.
    ("paint", "1: (dry-all)", "precondition (or (wet a) (wet b) (wet c)) of (dry-all) at 1.000"),
    ("paint", "1: (paint a)\n2: (dry-all)", "valid"),
    ("paint", "1: (paint a)\n2: (paint b)", "goal (not (wet a)) (not (wet b))"),
    // Universal precondition.
    ("paint", "1: (pick a table)\n2: (inspect c)\n3: (put a table)\n4: (paint a)\n5: (dry-all)", "precondition (not (holding a)) of (inspect c) at 2.000"),
    // Conditional effect: putting on the table keeps the table clear.
    ("stack", "1: (pick a table)\n2: (put a table)\n3: (pick b table)\n4: (put b table)\n5: (pick a table)\n6: (put a b)", "valid"),
    // Typing, unknown names, arity.
    ("paint", "1: (inspect a)", "wrong type a not small"),
    ("stack", "1: (pick z table)", "unknown object z"),
    ("stack", "1: (jump a)", "unknown action jump"),
    ("stack", "1: (pick a)", "arity 1 for 2"),
    ("stack", "1: (pick a table b)", "arity 3 for 2"),
    // Simultaneous happenings: two picks both need and delete (handempty).
    ("stack", "1: (pick a table)\n1: (pick b table)", "mutex (pick a table) with (pick b table) on (handempty) at 1.000"),
    // Within tolerance/10 = 0.001 the two lines are one happening: put cannot use pick's effects.
    ("stack", "1: (pick a table)\n1.0005: (put a b)", "precondition (holding a) of (put a b) at 1.000"),
    ("stack", "1: (pick a table)\n1.001: (put a b)", "precondition (holding a) of (put a b) at 1.000"),
    ("stack", "1: (pick a table)\n1.0011: (put a b)", "valid"),
    // Non-interfering actions may share a happening.
    ("paint", "1: (paint a)\n1: (paint b)\n2: (dry-all)", "valid"),
    // One reads what the other deletes: mutex.
    ("paint", "1: (paint a)\n1: (pick a table)\n2: (put a table)\n3: (dry-all)", "mutex (pick a table) with (paint a) on (holding a) at 1.000"),
];

/// (plan, VAL's outcome) for the durative domain.
pub const TIMED_CASES: &[(&str, &str)] = &[
    ("0: (go r1 p q) [2]", "valid"),
    ("0: (go r1 p q) [2.005]", "valid"),
    ("0: (go r1 p q) [2.5]", "duration (go r1 p q) Some(2.5) (= ?duration 2)"),
    // 2.01 - 2 < 0.01 in doubles, so VAL accepts it; 2.011 is out.
    ("0: (go r1 p q) [2.01]", "valid"),
    ("0: (go r1 p q) [2.011]", "duration (go r1 p q) Some(2.011) (= ?duration 2)"),
    ("0: (go r1 p q)", "duration (go r1 p q) None (= ?duration 2)"),
    // Over-all: checked after each happening from the start to before the end.
    ("0: (go r1 p q) [2]\n1: (unsafe q)", "invariant (safe q) of (go r1 p q) at 1.000"),
    ("0: (go r1 p q) [2]\n0: (unsafe q)", "invariant (safe q) of (go r1 p q) at 0.000"),
    ("0: (go r1 p q) [2]\n2: (unsafe q)", "valid"),
    // An agent is busy until its end; a start at the end's time cannot use the end's effects.
    ("0: (go r1 p q) [2]\n1: (go r1 q s) [2]", "precondition (at r1 q) of (go r1 q s) at 1.000"),
    ("0: (go r1 p q) [2]\n2: (go r1 q p) [2]", "precondition (at r1 q) of (go r1 q p) at 2.000"),
    ("0: (go r1 p q) [2]\n2.001: (go r1 q p) [2]", "precondition (at r1 q) of (go r1 q p) at 2.000"),
    ("0: (go r1 p q) [2]\n2.0011: (go r1 q p) [2]", "valid"),
    // Inequality durations allow the tolerance.
    ("0: (light r2 p) [5.009]\n0: (go r1 p q) [2]", "valid"),
    ("0: (light r2 p) [5.02]\n0: (go r1 p q) [2]", "duration (light r2 p) Some(5.02) (<= ?duration 5)"),
    // At-end conditions are checked before the end's effects.
    ("0: (light r2 p) [3]\n1: (go r2 p q) [2]", "precondition (at r2 p) (at end) of (light r2 p) at 3.000"),
    // The same agent twice at once: both starts delete what both need.
    ("0: (go r1 p q) [2]\n0: (go r1 p q) [2]", "mutex (go r1 p q) with (go r1 p q) on (at r1 p) at 0.000"),
    // Lines in any order.
    ("2.5: (go r1 q p) [2]\n0: (go r1 p q) [2]", "valid"),
    // Two agents visiting together add the same fact at once: allowed.
    ("0: (go r1 p q) [2]\n0: (go r2 p q) [2]", "valid"),
];

