//! One small case per semantic rule; the cases and VAL's outcomes are in `cases/mod.rs`.

mod cases;

use cases::*;
use validator::{GroundTask, StepPlan};

#[test]
fn strips_rules() {
    let mut stack = task(TOY_DOMAIN, TOY_PROBLEM);
    let mut paint = task(TOY_DOMAIN, TOY_PROBLEM_PAINT);
    for (problem, plan, expected) in TOY_CASES {
        let t = if *problem == "stack" { &mut stack } else { &mut paint };
        check(t, plan, expected);
    }
}

#[test]
fn durative_rules() {
    let mut t = task(TIMED_DOMAIN, TIMED_PROBLEM);
    for (plan, expected) in TIMED_CASES {
        check(&mut t, plan, expected);
    }
}

#[test]
fn a_larger_tolerance_widens_simultaneity() {
    let mut t = task(TOY_DOMAIN, TOY_PROBLEM).with_tolerance(0.1);
    check(&mut t, "1: (pick a table)\n1.005: (put a b)", "precondition (holding a) of (put a b) at 1.000");
    check(&mut t, "1: (pick a table)\n1.02: (put a b)", "valid");
}

#[test]
fn step_plans_start_each_step_after_the_previous_ends() {
    let mut t = task(TIMED_DOMAIN, TIMED_PROBLEM);
    let step = |json: &str, t: &mut GroundTask| summary(&t.validate_steps(&StepPlan::from_json(json).unwrap()));
    assert_eq!(step(r#"[["(go r1 p q)"], ["(go r1 q p)"]]"#, &mut t), "valid");
    assert_eq!(step(r#"[["(go r1 p q)", "(go r2 p q)"], [], ["(go r1 q p)"]]"#, &mut t), "valid");
    // Step 2 begins after the 5-unit light ends, so r2 is back in time for nothing to fail.
    assert_eq!(step(r#"[["(light r2 p)", "(go r1 p q)"], ["(go r2 p q)"]]"#, &mut t), "valid");
    assert_eq!(
        step(r#"[["(go r1 p q)", "(go r1 p q)"]]"#, &mut t),
        "mutex (go r1 p q) with (go r1 p q) on (at r1 p) at 0.000"
    );
    let report = t.validate_steps(&StepPlan::from_json(r#"[["(go r1 p q)"], ["(go r1 p s)"]]"#).unwrap());
    let f = report.failure.unwrap();
    assert_eq!(f.step, Some(1), "failure in step 2");
    assert!(f.hint.contains("(go r1 p q) makes") || f.hint.contains("make (at r1 p) true"), "{}", f.hint);
}

#[test]
fn hot_loop_check_matches_the_report() {
    let mut t = task(TIMED_DOMAIN, TIMED_PROBLEM);
    let calls = ["(go r1 p q)", "(go r1 q p)", "(go r2 p q)", "(light r2 p)", "(unsafe q)"];
    let ids: Vec<_> = calls.iter().map(|c| t.action(&validator::ActionCall::parse(c).unwrap()).unwrap()).collect();
    let mut scratch = validator::Scratch::new();
    let cases: &[&[&[usize]]] = &[
        &[&[0], &[1]],
        &[&[0, 2]],
        &[&[0, 0]],
        &[&[4], &[0]],
        &[&[0, 4]],
        &[&[3, 0], &[2]],
        &[],
    ];
    for plan in cases {
        let steps: Vec<Vec<_>> = plan.iter().map(|s| s.iter().map(|&i| ids[i]).collect()).collect();
        let fast = t.check_steps(steps.iter().map(Vec::as_slice), &mut scratch);
        let report = t.report_steps(&steps);
        assert_eq!(fast, report.is_valid(), "{plan:?}: {report}");
    }
}
