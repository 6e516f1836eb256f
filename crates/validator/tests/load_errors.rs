//! Bad domains and problems: every problem is reported, with file, line, column and a
//! sentence; unsupported PDDL is refused as unsupported.

use validator::{LoadError, Task};

const DOMAIN: &str = "(define (domain d)
  (:requirements :strips :typing)
  (:types place thing)
  (:predicates (at ?t - thing ?p - place) (open ?p - place))
  (:action move
    :parameters (?t - thing ?from ?to - place)
    :precondition (and (at ?t ?from) (open ?to))
    :effect (and (not (at ?t ?from)) (at ?t ?to))))
";

const PROBLEM: &str = "(define (problem p) (:domain d)
  (:objects box - thing x y - place)
  (:init (at box x) (open y))
  (:goal (at box y)))
";

/// Loads with `edit` applied to the domain (`Ok`) or problem (`Err`) text and returns the
/// diagnostics, one per line.
fn load(domain: &str, problem: &str) -> Result<(), (bool, Vec<String>)> {
    match Task::from_text("d.pddl", domain, "p.pddl", problem) {
        Ok(_) => Ok(()),
        Err(e) => Err((
            matches!(e, LoadError::Unsupported { .. }),
            e.diagnostics().iter().map(ToString::to_string).collect(),
        )),
    }
}

fn check_domain(from: &str, to: &str, expected: &[&str]) {
    assert!(DOMAIN.contains(from), "{from:?} not in the domain");
    let got = load(&DOMAIN.replacen(from, to, 1), PROBLEM);
    assert_eq!(got, Err((false, expected.iter().map(|s| s.to_string()).collect())), "edit {from:?} -> {to:?}");
}

fn check_problem(from: &str, to: &str, expected: &[&str]) {
    assert!(PROBLEM.contains(from), "{from:?} not in the problem");
    let got = load(DOMAIN, &PROBLEM.replacen(from, to, 1));
    assert_eq!(got, Err((false, expected.iter().map(|s| s.to_string()).collect())), "edit {from:?} -> {to:?}");
}

fn check_unsupported(domain: &str, problem: &str, expected: &[&str]) {
    let got = load(domain, problem);
    assert_eq!(got, Err((true, expected.iter().map(|s| s.to_string()).collect())));
}

#[test]
fn the_base_task_loads() {
    assert_eq!(load(DOMAIN, PROBLEM), Ok(()));
}

#[test]
fn syntax_errors_point_at_the_broken_part() {
    check_domain("(open ?to))\n", "(open ?to)\n", &["d.pddl:1:1: '(' is never closed"]);
    check_domain("(and (at ?t ?from) (open ?to))", "(and (at ?t ?from) (open ?to)))", &[
        "d.pddl:8:51: unexpected ')' with no '(' to close",
    ]);
    check_domain(":effect (and", ":effects (and", &[
        "d.pddl:8:5: unknown keyword `:effects`: :action takes :parameters, :precondition, :effect",
    ]);
    check_domain("(:types place thing)", "(:typez place thing)", &["d.pddl:3:3: unknown section `:typez` in a domain"]);
    check_problem("(:goal (at box y))", "(:goal at box y)", &["p.pddl:4:10: cannot read the goal: unexpected `at box y)`"]);
    assert_eq!(load("", PROBLEM), Err((false, vec!["d.pddl:1:1: expected a domain starting with (define".into()])));
}

#[test]
fn meaning_errors_are_all_reported_where_they_are() {
    check_domain("(open ?to))\n    :effect", "(opened ?to))\n    :effect", &["d.pddl:7:39: undeclared predicate `opened`"]);
    check_domain("(at ?t ?to))))", "(at ?t ?there))))", &["d.pddl:8:45: variable `?there` is not declared"]);
    check_domain("(open ?to))\n    :effect", "(open ?to ?t))\n    :effect", &["d.pddl:7:39: predicate `open` takes 1 arguments, 2 given"]);
    check_domain("?from ?to - place)", "?from ?to - room)", &["d.pddl:6:41: unknown type `room`"]);
    // Two errors in two actions: both are reported.
    check_domain(
        "(:action move",
        "(:action jump :parameters (?t - thing) :precondition (up ?t) :effect (down ?t))\n  (:action move",
        &["d.pddl:5:57: undeclared predicate `up`", "d.pddl:5:73: undeclared predicate `down`"],
    );
    check_problem("(:domain d)", "(:domain e)", &["p.pddl:1:30: the problem is for domain `e` but the domain file defines `d`"]);
    check_problem("(at box x)", "(at crate x)", &["p.pddl:3:14: unknown object `crate` in :init"]);
    check_problem("(open y))", "(shut y))", &["p.pddl:3:22: undeclared predicate `shut` in :init"]);
    check_problem("x y - place", "x y - room", &["p.pddl:2:31: unknown type `room`"]);
}

#[test]
fn unsupported_pddl_is_refused_not_guessed() {
    let with_functions = DOMAIN.replace("(:action move", "(:functions (fuel ?t - thing))\n  (:action move");
    check_unsupported(&with_functions, PROBLEM, &[
        "d.pddl:5:4: unsupported: numeric fluents (:functions); the validator will not guess a verdict for it",
    ]);
    let derived = DOMAIN.replace("(at ?t ?to))))", "(at ?t ?to)))\n  (:derived (reach ?p - place) (open ?p)))");
    check_unsupported(&derived, PROBLEM, &[
        "d.pddl:9:4: unsupported: derived predicates (:derived); the validator will not guess a verdict for it",
    ]);
    let til = PROBLEM.replace("(open y))", "(open y) (at 10 (open x)))");
    check_unsupported(DOMAIN, &til, &[
        "p.pddl:3:30: unsupported: timed initial literals; the validator will not guess a verdict for it",
    ]);
    let continuous = "(define (domain d) (:requirements :durative-actions :fluents)
  (:predicates (on))
  (:functions (level))
  (:durative-action fill :parameters () :duration (= ?duration 1)
    :condition (at start (on))
    :effect (increase (level) (* #t 2))))";
    let prob = "(define (problem p) (:domain d) (:init (on) (= (level) 0)) (:goal (on)))";
    let got = load(continuous, prob).unwrap_err();
    assert!(got.0, "unsupported, not invalid: {got:?}");
    assert!(got.1.iter().any(|d| d.contains("unsupported: continuous effects")), "{got:?}");
}
