//! Differential test against VAL: every (plan, domain, problem) row of the VAL vectors in
//! `tests/data/val-vectors` (see its README) must get VAL's verdict. Where VAL says invalid,
//! the reason must also be of the same kind (precondition, mutex, goal, duration, or an input
//! problem), and name the same action or fact where VAL names one.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use protocol::{FailureKind, ValidationReport};
use validator::{GroundTask, StepPlan, Task, TimedPlan};

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/val-vectors")
}

struct Row {
    plan: String,
    domain: String,
    problem: String,
    verdict: String,
    reason: String,
}

fn rows() -> Vec<Row> {
    let text = std::fs::read_to_string(data().join("verdicts.tsv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            Row {
                plan: f[0].into(),
                domain: f[1].into(),
                problem: f[2].into(),
                verdict: f[3].into(),
                reason: f[4].into(),
            }
        })
        .collect()
}

/// Our outcome as VAL's reason column would write it.
fn reason_of(outcome: &Result<ValidationReport, String>) -> String {
    let report = match outcome {
        Err(_) => return "syntax".into(),
        Ok(r) => r,
    };
    let Some(f) = &report.failure else { return "ok".into() };
    let action = f.action.clone().unwrap_or_default();
    match &f.kind {
        FailureKind::UnsatisfiedPrecondition { .. } | FailureKind::InvariantViolated { .. } => {
            format!("precondition:{action}")
        }
        FailureKind::Mutex { .. } => format!("mutex:{action}"),
        FailureKind::GoalNotMet { unmet } => format!("goal:{}", unmet[0]),
        FailureKind::BadDuration { .. } => format!("duration:{action}"),
        FailureKind::UnknownObject { object } => format!("type:{object}"),
        FailureKind::WrongType { .. } => "type:".into(),
        FailureKind::UnknownAction { .. } => "syntax".into(),
        FailureKind::WrongArity { .. } => "other:crash-signal11".into(),
    }
}

/// Two reasons agree when they are of the same kind and, where both name something, name
/// the same thing. (VAL names the action at fault only by how it dumps it, so wrong-type
/// rows are compared by kind.)
fn same_reason(ours: &str, vals: &str) -> bool {
    let kind = |s: &str| s.split(':').next().unwrap_or("").to_string();
    if kind(ours) != kind(vals) {
        return false;
    }
    match kind(vals).as_str() {
        "type" if ours == "type:" => true,
        _ => ours == vals,
    }
}

/// When several actions of one happening have false preconditions, VAL names the first in
/// its own order (it breaks ties by memory address), which need not be file order. The
/// reasons then still agree if, with our named action taken out, VAL's named action fails
/// its precondition at the same happening.
fn also_fails_there(task: &mut GroundTask, text: &str, ours: &str, vals: &str) -> bool {
    let (Some(our_action), Some(val_action)) =
        (ours.strip_prefix("precondition:"), vals.strip_prefix("precondition:"))
    else {
        return false;
    };
    let mut plan = TimedPlan::parse(text).unwrap();
    let first = task.validate_timed(&plan).failure.unwrap();
    let mut removed = our_action.to_string();
    for _ in 0..plan.actions.len() {
        let Some(i) = plan.actions.iter().position(|a| a.call.to_string() == removed) else { return false };
        plan.actions.remove(i);
        let f = task.validate_timed(&plan).failure;
        match f {
            Some(f) if f.time == first.time && matches!(f.kind, FailureKind::UnsatisfiedPrecondition { .. }) => {
                let named = f.action.unwrap_or_default();
                if named == val_action {
                    return true;
                }
                removed = named;
            }
            _ => return false,
        }
    }
    false
}

#[test]
fn every_vector_gets_vals_verdict_and_reason() {
    let mut tasks: HashMap<(String, String), GroundTask> = HashMap::new();
    let mut verdict_mismatches = Vec::new();
    let mut reason_mismatches = Vec::new();
    let rows = rows();
    for row in &rows {
        let task = tasks.entry((row.domain.clone(), row.problem.clone())).or_insert_with(|| {
            Task::load(data().join("domains").join(&row.domain), data().join("problems").join(&row.problem))
                .unwrap_or_else(|e| panic!("{} / {}: {e}", row.domain, row.problem))
                .ground()
        });
        let text = std::fs::read_to_string(data().join("plans").join(&row.plan)).unwrap();
        let outcome = TimedPlan::parse(&text)
            .map(|plan| task.validate_timed(&plan))
            .map_err(|d| format!("{d:?}"));
        let ours = match &outcome {
            Ok(r) if r.is_valid() => "valid",
            _ => "invalid",
        };
        if ours != row.verdict {
            verdict_mismatches.push(format!(
                "{} {} {}: VAL {} ({}), ours {ours}: {:?}",
                row.plan, row.domain, row.problem, row.verdict, row.reason, outcome
            ));
        }
        let reason = reason_of(&outcome);
        if !same_reason(&reason, &row.reason) && !also_fails_there(task, &text, &reason, &row.reason) {
            reason_mismatches.push(format!("{} {} {}: VAL {}, ours {reason}", row.plan, row.domain, row.problem, row.reason));
        }
    }
    assert!(rows.len() >= 1012, "all rows read");
    assert!(verdict_mismatches.is_empty(), "{} verdicts differ from VAL:\n{}", verdict_mismatches.len(), verdict_mismatches.join("\n"));
    assert!(reason_mismatches.is_empty(), "{} reasons differ from VAL:\n{}", reason_mismatches.len(), reason_mismatches.join("\n"));
}

/// The step-plan JSON form of the 1.01-spaced rescue plans must give the verdict of the
/// timed file it renders to.
#[test]
fn step_plans_agree_with_their_timed_rendering() {
    let mut tasks: HashMap<(String, String), GroundTask> = HashMap::new();
    let mut checked = 0;
    for row in rows() {
        let json = data().join("plans-steps").join(row.plan.replace(".plan", ".json"));
        let Ok(text) = std::fs::read_to_string(&json) else { continue };
        let task = tasks.entry((row.domain.clone(), row.problem.clone())).or_insert_with(|| {
            Task::load(data().join("domains").join(&row.domain), data().join("problems").join(&row.problem))
                .unwrap()
                .ground()
        });
        // Malformed plans keep their malformed action strings in the JSON too.
        let ours = match StepPlan::from_json(&text) {
            Ok(plan) => {
                let report = task.validate_steps(&plan);
                if report.is_valid() { "valid" } else { "invalid" }
            }
            Err(_) => "invalid",
        };
        assert_eq!(ours, row.verdict, "{} {} {}", row.plan, row.domain, row.problem);
        checked += 1;
    }
    assert!(checked > 300, "only {checked} step plans found");
}
