//! The validation report: what the validator says about one plan, in a form a person can act
//! on and a program can read.

use std::fmt;

use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    Valid,
    Invalid,
}

/// Why a plan is invalid. Actions and facts are written in PDDL, e.g.
/// `(sendto-medic red_medic b)` and `(inspected b)`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum FailureKind {
    /// A precondition of the action is false when it is applied.
    UnsatisfiedPrecondition { condition: String },
    /// An `over all` condition stopped holding while the action ran.
    InvariantViolated { condition: String },
    /// Two actions in one happening interfere: one deletes what the other needs or adds.
    Mutex { other_action: String, fact: String },
    /// The plan ends with goals false.
    GoalNotMet { unmet: Vec<String> },
    /// The duration written in the plan breaks the action's duration constraint.
    BadDuration { given: Option<f64>, constraint: String },
    /// No action schema has this name.
    UnknownAction { name: String },
    /// An argument names no object of the problem.
    UnknownObject { object: String },
    /// An argument's object is not of the parameter's type.
    WrongType { parameter: String, object: String, expected_type: String },
    /// The action has the wrong number of arguments.
    WrongArity { expected: usize, given: usize },
}

/// The first thing that made the plan invalid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Failure {
    #[serde(flatten)]
    pub kind: FailureKind,
    /// The action at fault, in PDDL: `(sendto-medic red_medic b)`.
    pub action: Option<String>,
    /// The plan time of the happening where it failed.
    pub time: Option<f64>,
    /// The plan step (0-based) for step plans.
    pub step: Option<usize>,
    /// A suggestion for a repair.
    pub hint: String,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ValidationReport {
    pub verdict: Verdict,
    /// Absent exactly when the plan is valid.
    pub failure: Option<Failure>,
    /// Actions in the plan.
    pub actions: usize,
    /// Time from the first happening to the last.
    pub makespan: f64,
}

impl ValidationReport {
    pub fn is_valid(&self) -> bool {
        self.verdict == Verdict::Valid
    }
}

impl fmt::Display for FailureKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            FailureKind::UnsatisfiedPrecondition { condition } => {
                write!(f, "unsatisfied precondition {condition}")
            }
            FailureKind::InvariantViolated { condition } => {
                write!(f, "over-all condition {condition} broken while the action runs")
            }
            FailureKind::Mutex { other_action, fact } => {
                write!(f, "mutex with {other_action} at the same happening (both touch {fact})")
            }
            FailureKind::GoalNotMet { unmet } => write!(f, "goal not met: {}", unmet.join(" ")),
            FailureKind::BadDuration { given: Some(d), constraint } => {
                write!(f, "duration {d} breaks the constraint {constraint}")
            }
            FailureKind::BadDuration { given: None, constraint } => {
                write!(f, "no duration given; the action needs {constraint}")
            }
            FailureKind::UnknownAction { name } => write!(f, "unknown action {name}"),
            FailureKind::UnknownObject { object } => write!(f, "unknown object {object}"),
            FailureKind::WrongType { parameter, object, expected_type } => {
                write!(f, "{object} is not a {expected_type} (parameter {parameter})")
            }
            FailureKind::WrongArity { expected, given } => {
                write!(f, "{given} arguments given, the action takes {expected}")
            }
        }
    }
}

impl fmt::Display for ValidationReport {
    /// A short readable report: the verdict, then the failure, where and why, and the hint.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.failure {
            None => write!(
                f,
                "plan valid: {} actions, makespan {}",
                self.actions,
                trim_float(self.makespan)
            ),
            Some(fail) => {
                write!(f, "plan invalid: {}", fail.kind)?;
                if let Some(a) = &fail.action {
                    write!(f, "\n  action: {a}")?;
                }
                match (fail.step, fail.time) {
                    (Some(s), Some(t)) => write!(f, "\n  at: step {} (time {})", s + 1, trim_float(t))?,
                    (None, Some(t)) => write!(f, "\n  at: time {}", trim_float(t))?,
                    (Some(s), None) => write!(f, "\n  at: step {}", s + 1)?,
                    (None, None) => {}
                }
                write!(f, "\n  hint: {}", fail.hint)
            }
        }
    }
}

/// `1.01` rather than `1.0100000000000000089`; at least three decimals, as VAL prints times.
pub fn trim_float(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0');
    let (int, frac) = s.split_once('.').unwrap_or((s, ""));
    format!("{int}.{frac:0<3}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_print_like_val_times() {
        for (x, s) in [(0.0, "0.000"), (1.01, "1.010"), (2.0015, "2.0015"), (10.5, "10.500")] {
            assert_eq!(trim_float(x), s);
        }
    }

    #[test]
    fn report_json_is_flat_and_tagged() {
        let r = ValidationReport {
            verdict: Verdict::Invalid,
            failure: Some(Failure {
                kind: FailureKind::UnsatisfiedPrecondition { condition: "(inspected b)".into() },
                action: Some("(sendto-medic red_medic b)".into()),
                time: Some(0.0),
                step: Some(0),
                hint: "inspect b with a robot in an earlier step".into(),
            }),
            actions: 1,
            makespan: 1.0,
        };
        let v = serde_json::to_value(&r).unwrap();
        assert_eq!(v["verdict"], "invalid");
        assert_eq!(v["failure"]["kind"], "unsatisfied_precondition");
        assert_eq!(v["failure"]["condition"], "(inspected b)");
        let back: ValidationReport = serde_json::from_value(v).unwrap();
        assert_eq!(back, r);
        assert_eq!(
            r.to_string(),
            "plan invalid: unsatisfied precondition (inspected b)\n  action: (sendto-medic red_medic b)\n  at: step 1 (time 0.000)\n  hint: inspect b with a robot in an earlier step"
        );
    }
}
