//! The JSON messages huddle's processes exchange. Field names are part of the contract:
//! add fields, never rename them.

use serde::{Deserialize, Serialize};

use crate::notation::{Plan, Predicate};
use crate::report::ValidationReport;

/// What the inference returns as "the plan", and why it is that one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BestKind {
    /// The most probable plan any chain visited.
    Map,
    /// Built from the marginals: predicates in more than half the samples, ordered by their
    /// pairwise order probabilities.
    Consensus,
}

/// One predicate's marginals.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PredicateMarginal {
    pub predicate: Predicate,
    /// PDDL action, `(sendto-robot red_robot b)`.
    pub action: String,
    /// Share of samples whose plan holds it.
    pub inclusion: f64,
    /// Given that it is in the plan, the probability of each absolute step (0-based).
    pub steps: Vec<f64>,
}

/// Order of two predicates, given both are in the plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairOrder {
    pub a: Predicate,
    pub b: Predicate,
    pub before: f64,
    pub same: f64,
    pub after: f64,
}

/// How far the sampler can be trusted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    pub sampler: String,
    pub chains: usize,
    pub samples: usize,
    pub mh_steps: u64,
    pub acceptance: f64,
    /// Split R-hat of the log posterior across chains (absent with too few samples).
    pub rhat: Option<f64>,
    /// Effective sample size of the log posterior.
    pub ess: Option<f64>,
    /// R-hat below 1.05 with enough effective samples.
    pub converged: bool,
    pub seconds: f64,
}

/// A posterior summary: what `inferd infer --json` prints and the daemon publishes on
/// `huddle/<mission>/posterior`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PosteriorSummary {
    pub mission: String,
    /// Increases with every summary of this mission.
    pub seq: u64,
    /// Utterances the summary reflects.
    pub utterances: usize,
    /// The plan returned, and which estimate it is.
    pub plan: Plan,
    pub plan_kind: BestKind,
    /// The plan's PDDL actions, step by step.
    pub actions: Vec<Vec<String>>,
    pub map: Plan,
    pub map_log_posterior: f64,
    /// Share of samples equal to the MAP plan: its posterior probability, estimated.
    pub map_probability: f64,
    pub consensus: Plan,
    pub marginals: Vec<PredicateMarginal>,
    pub pairs: Vec<PairOrder>,
    pub diagnostics: Diagnostics,
    /// The validator's report on the returned plan (absent with no PDDL prior).
    pub validation: Option<ValidationReport>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_summary_round_trips_through_json() {
        let s = PosteriorSummary {
            mission: "rescue".into(),
            seq: 3,
            utterances: 2,
            plan: "({ST(rr,B)}, {ST(rm,B)})".parse().unwrap(),
            plan_kind: BestKind::Map,
            actions: vec![vec!["(sendto-robot red_robot b)".into()], vec!["(sendto-medic red_medic b)".into()]],
            map: "({ST(rr,B)}, {ST(rm,B)})".parse().unwrap(),
            map_log_posterior: -12.5,
            map_probability: 0.4,
            consensus: "({ST(rr,B)})".parse().unwrap(),
            marginals: vec![PredicateMarginal {
                predicate: "ST(rr,B)".parse().unwrap(),
                action: "(sendto-robot red_robot b)".into(),
                inclusion: 0.9,
                steps: vec![0.8, 0.2],
            }],
            pairs: vec![],
            diagnostics: Diagnostics {
                sampler: "marginal".into(),
                chains: 4,
                samples: 100,
                mh_steps: 1000,
                acceptance: 0.2,
                rhat: Some(1.01),
                ess: None,
                converged: true,
                seconds: 0.1,
            },
            validation: None,
        };
        let json = serde_json::to_string(&s).unwrap();
        assert!(json.contains(r#""plan":[["ST(rr,B)"],["ST(rm,B)"]]"#), "{json}");
        assert!(json.contains(r#""plan_kind":"map""#));
        assert_eq!(serde_json::from_str::<PosteriorSummary>(&json).unwrap(), s);
    }
}
