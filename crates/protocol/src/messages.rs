//! The JSON messages huddle's processes exchange. Field names are part of the contract:
//! add fields, never rename them.

use std::fmt;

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

impl fmt::Display for BestKind {
    /// How an operator's screen names it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            BestKind::Map => "the most probable plan seen",
            BestKind::Consensus => "the consensus of the marginals",
        })
    }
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
    /// The model of the conversation sampled: `mixture` (the default) or `paper`. Absent
    /// from summaries written before there was a choice, which were the paper's.
    #[serde(default = "paper_model")]
    pub model: String,
    pub chains: usize,
    pub samples: usize,
    pub mh_steps: u64,
    pub acceptance: f64,
    /// Split R-hat of the log posterior across chains (absent with too few samples).
    pub rhat: Option<f64>,
    /// Effective sample size of the log posterior.
    pub ess: Option<f64>,
    /// Whether the chains count as converged: R-hat of the log posterior below 1.05 with enough
    /// effective samples, the chains agreeing on the plan's validity and on each predicate's
    /// inclusion, their best plans within a nat of each other, and the best plan valid unless
    /// no valid plan has been seen. `not_converged` says what is missing.
    pub converged: bool,
    /// Why the chains do not count as converged, one sentence a reason; empty when they do.
    #[serde(default)]
    pub not_converged: Vec<String>,
    /// Split R-hat of the validity indicator across chains.
    #[serde(default)]
    pub validity_rhat: Option<f64>,
    /// The largest split R-hat of a predicate's inclusion indicator, and that predicate.
    #[serde(default)]
    pub inclusion_rhat: Option<f64>,
    #[serde(default)]
    pub inclusion_rhat_predicate: Option<Predicate>,
    /// The best log posterior each chain has visited.
    #[serde(default)]
    pub chain_best: Vec<f64>,
    /// The best log posterior of a valid plan seen (absent when none was).
    #[serde(default)]
    pub best_valid_log_posterior: Option<f64>,
    /// Sampling has stopped until the next utterance: this is the mission's last summary
    /// for now. Stopped and not converged means the sampler reached its step cap without
    /// converging — the plan is the best it found, and less to be trusted.
    #[serde(default)]
    pub stopped: bool,
    pub seconds: f64,
}

fn paper_model() -> String {
    "paper".to_string()
}

impl Diagnostics {
    /// Worth acting on: sampling has stopped and no better estimate is coming before the next
    /// utterance. (A converged summary may still be followed by a better plan: the daemon runs
    /// the offline sampler before it stops.)
    pub fn settled(&self) -> bool {
        self.stopped
    }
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
                model: "mixture".into(),
                chains: 4,
                samples: 100,
                mh_steps: 1000,
                acceptance: 0.2,
                rhat: Some(1.01),
                ess: None,
                converged: true,
                not_converged: vec![],
                validity_rhat: Some(1.0),
                inclusion_rhat: Some(1.02),
                inclusion_rhat_predicate: Some("ST(rr,B)".parse().unwrap()),
                chain_best: vec![-12.5, -12.5, -12.6, -12.5],
                best_valid_log_posterior: Some(-12.5),
                stopped: false,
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

// ---- the daemon's inputs and outputs (see `crate::keys`) ----

/// An utterance put on `huddle/<mission>/utterance`. The payload may also be plain text in
/// the paper's notation, optionally labelled: `U4: ({ST(rr,B)}, {ST(rr,D)})`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UtteranceMessage {
    /// Chosen by the sender; a second utterance with the same id is ignored, so replays
    /// after a reconnect are harmless.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub id: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speaker: Option<String>,
    /// The dialogue act, when the sender knows it (`propose`, `accept`, `reject`, `summary`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub act: Option<crate::dialogue::Act>,
    pub utterance: crate::notation::Utterance,
}

/// Why a payload could not be read, and where.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum DecodeError {
    #[error("the payload is not UTF-8 text (byte {0})")]
    NotText(usize),
    #[error("malformed JSON at line {line}, column {column}: {message}")]
    Json { line: usize, column: usize, message: String },
    #[error("bad notation at {0}")]
    Notation(crate::diagnostic::Diagnostic),
    #[error("the payload is {bytes} bytes; at most {limit} are read")]
    TooLarge { bytes: usize, limit: usize },
    #[error("bad chat message: {0}")]
    Chat(String),
}

impl DecodeError {
    /// A short machine-readable kind, for [`ErrorMessage::reason`].
    pub fn kind(&self) -> &'static str {
        match self {
            DecodeError::NotText(_) => "not_text",
            DecodeError::Json { .. } => "malformed_json",
            DecodeError::Notation(_) => "bad_notation",
            DecodeError::TooLarge { .. } => "too_large",
            DecodeError::Chat(_) => "bad_chat",
        }
    }
}

fn text(payload: &[u8]) -> Result<&str, DecodeError> {
    std::str::from_utf8(payload).map_err(|e| DecodeError::NotText(e.valid_up_to()))
}

pub(crate) fn json_error(e: serde_json::Error) -> DecodeError {
    // serde_json's message ends with " at line L column C"; the position is given apart.
    let full = e.to_string();
    let message = match full.rfind(" at line ") {
        Some(i) => full[..i].to_string(),
        None => full,
    };
    DecodeError::Json { line: e.line(), column: e.column(), message }
}

impl UtteranceMessage {
    /// Reads a payload: JSON when it starts with `{`, else notation text.
    pub fn decode(payload: &[u8]) -> Result<UtteranceMessage, DecodeError> {
        let s = text(payload)?;
        if s.trim_start().starts_with('{') {
            return serde_json::from_str(s).map_err(json_error);
        }
        let (dialogue, diags) = crate::dialogue::Dialogue::parse_lenient(s);
        if let Some(d) = diags.into_iter().next() {
            return Err(DecodeError::Notation(d));
        }
        match dialogue.lines() {
            [line] => Ok(UtteranceMessage { id: None, label: line.label.clone(), speaker: None, act: line.act, utterance: line.utterance.clone() }),
            [] => Err(DecodeError::Notation(crate::diagnostic::Diagnostic::new(
                crate::diagnostic::Position::START,
                "expected an utterance, found nothing".into(),
            ))),
            _ => Err(DecodeError::Notation(crate::diagnostic::Diagnostic::new(
                crate::diagnostic::Position { line: dialogue.lines()[1].line, column: 1 },
                "one utterance per message: found another on this line".into(),
            ))),
        }
    }
}

/// A request on `huddle/<mission>/commit`: commit the current best plan (no `plan`), or an
/// operator's edited plan. An empty payload commits the best plan; a text payload is a plan
/// in notation.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CommitRequest {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub id: Option<String>,
    /// Who commits (for the record).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub by: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plan: Option<Plan>,
    /// Commit even if the validator rejects the plan.
    #[serde(default)]
    pub force: bool,
}

impl CommitRequest {
    pub fn decode(payload: &[u8]) -> Result<CommitRequest, DecodeError> {
        let s = text(payload)?;
        let t = s.trim();
        if t.is_empty() {
            return Ok(CommitRequest::default());
        }
        if t.starts_with('{') {
            return serde_json::from_str(t).map_err(json_error);
        }
        let plan: Plan = t.parse().map_err(|e: crate::notation::NotationError| {
            DecodeError::Notation(e.diagnostics()[0].clone())
        })?;
        Ok(CommitRequest { plan: Some(plan), ..Default::default() })
    }
}

/// Where a committed plan came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PlanSource {
    /// The posterior's best plan at the moment of the commit.
    Posterior,
    /// A plan the operator wrote or edited.
    Operator,
}

impl fmt::Display for PlanSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            PlanSource::Posterior => "the posterior's best plan",
            PlanSource::Operator => "the operator's plan",
        })
    }
}

/// Published on `huddle/<mission>/committed`: the plan robots are to execute.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CommittedPlan {
    pub mission: String,
    /// Increases with every commit of this mission.
    pub seq: u64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub id: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub by: Option<String>,
    pub source: PlanSource,
    pub plan: Plan,
    /// The plan's PDDL actions, step by step: what the simulator dispatches.
    pub actions: Vec<Vec<String>>,
    pub report: ValidationReport,
    /// Utterances the posterior reflected when the plan was committed.
    pub utterances: usize,
    pub committed_at_unix_ms: u64,
}

/// Published on `huddle/<mission>/errors` for every rejected input.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ErrorMessage {
    /// The key the input came on.
    pub key: String,
    /// A machine-readable kind: `malformed_json`, `bad_notation`, `unknown_predicate`,
    /// `oversize`, `bad_key`, `invalid_plan`, `no_plan`, `limit`, `journal`, …
    pub reason: String,
    /// A sentence saying what was wrong and where.
    pub detail: String,
    /// Who sent it, when the sender said (the sample's attachment).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub source: Option<String>,
    /// The start of the offending payload.
    pub payload: String,
    pub at_unix_ms: u64,
}

/// Published on `huddle/<mission>/samples`: one plan drawn from the posterior.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlanSample {
    pub mission: String,
    pub seq: u64,
    pub chain: usize,
    pub plan: Plan,
    pub log_posterior: f64,
}

#[cfg(test)]
mod decode_tests {
    use super::*;

    fn check(payload: &str, expected: Result<&str, &str>) {
        let got = UtteranceMessage::decode(payload.as_bytes()).map(|m| format!("{:?} {}", m.label, m.utterance)).map_err(|e| e.to_string());
        assert_eq!(got, expected.map(str::to_string).map_err(str::to_string), "{payload:?}");
    }

    #[test]
    fn utterance_payloads_in_json_or_notation() {
        check(r#"{"id":"u1","utterance":[["ST(rr,B)"],["ST(rm,B)"]]}"#, Ok("None ({ST(rr,B)}, {ST(rm,B)})"));
        check("U4: ({ST(rr,B)}, {ST(rr,D)})", Ok("Some(\"U4\") ({ST(rr,B)}, {ST(rr,D)})"));
        check("  ({ST(rr,B)})\n", Ok("None ({ST(rr,B)})"));
        check(r#"{"utterance":[["ST(rr,B"]]}"#, Err("malformed JSON at line 1, column 25: bad predicate \"ST(rr,B\": 1:8: expected ',' or ')' after a predicate argument, found end of input"));
        check(r#"{"utterance": [["ST(rr,B)"]], "colour": 1}"#, Err("malformed JSON at line 1, column 38: unknown field `colour`, expected one of `id`, `label`, `speaker`, `act`, `utterance`"));
        check("({ST(rr,B)}", Err("bad notation at 1:12: expected ',' or ')' after a set, found end of input"));
        check("({ST(rr,B)})\n({ST(rm,B)})", Err("bad notation at 2:1: one utterance per message: found another on this line"));
        check("", Err("bad notation at 1:1: expected an utterance, found nothing"));
        assert_eq!(UtteranceMessage::decode(&[0x28, 0xff]).unwrap_err(), DecodeError::NotText(1));
        // The act, in JSON or as the notation's tag; an unknown act names the four.
        assert_eq!(UtteranceMessage::decode(br#"{"act":"reject","utterance":[["ST(rr,B)"]]}"#).unwrap().act, Some(crate::Act::Reject));
        assert_eq!(UtteranceMessage::decode(b"U9 [summary]: ({ST(rr,B)})").unwrap().act, Some(crate::Act::Summary));
        assert_eq!(UtteranceMessage::decode(b"({ST(rr,B)})").unwrap().act, None);
        check(r#"{"act":"maybe","utterance":[["ST(rr,B)"]]}"#, Err("malformed JSON at line 1, column 14: unknown variant `maybe`, expected one of `propose`, `accept`, `reject`, `summary`"));
    }

    #[test]
    fn commit_payloads() {
        assert_eq!(CommitRequest::decode(b"").unwrap(), CommitRequest::default());
        let r = CommitRequest::decode(br#"{"by":"ops","plan":[["ST(rr,B)"]]}"#).unwrap();
        assert_eq!(r.by.as_deref(), Some("ops"));
        assert_eq!(r.plan.unwrap().to_string(), "({ST(rr,B)})");
        assert_eq!(CommitRequest::decode(b"({ST(rr,B)}, {ST(rm,B)})").unwrap().plan.unwrap().len(), 2);
        assert!(CommitRequest::decode(b"({ST(rr,B)").is_err());
    }
}

// ---- the simulator's outputs ----

/// What happened to an action in the simulator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SimEventKind {
    /// The agent set off for the room.
    Started,
    /// The agent reached the room (or, for a crew, the doorway).
    Arrived,
    /// A crew is waiting at the doorway for the room's inspection.
    Waiting,
    /// The task is finished; its effects hold.
    Done,
    /// The action cannot be done; `detail` says why.
    Blocked,
    /// The simulator restarted and picked up an interrupted run; `detail` says from where.
    Resumed,
}

impl SimEventKind {
    pub fn as_str(self) -> &'static str {
        match self {
            SimEventKind::Started => "started",
            SimEventKind::Arrived => "arrived",
            SimEventKind::Waiting => "waiting",
            SimEventKind::Done => "done",
            SimEventKind::Blocked => "blocked",
            SimEventKind::Resumed => "resumed",
        }
    }
}

/// Published on `huddle/<mission>/sim/<kind>`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimEvent {
    pub mission: String,
    pub kind: SimEventKind,
    /// Simulated seconds since the start.
    pub time_s: f64,
    pub agent: String,
    /// The PDDL action, `(sendto-robot red_robot b)`.
    pub action: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub detail: String,
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SimOutcome {
    /// Every action was done or reported blocked; nothing was left waiting.
    Finished,
    /// Actions were left waiting for something that will never happen.
    Deadlock,
    /// The simulated time limit was reached.
    Timeout,
}

/// What one agent did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentSummary {
    pub agent: String,
    pub actions_done: usize,
    pub distance_m: f64,
    pub busy_s: f64,
    pub waiting_s: f64,
}

/// An action that could not be done, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NotDone {
    pub action: String,
    pub reason: String,
}

/// Published on `huddle/<mission>/sim/report`, and printed by `robot-sim run --json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimReport {
    pub mission: String,
    /// The committed plan's sequence number, when the plan came from the bus.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub plan_seq: Option<u64>,
    pub outcome: SimOutcome,
    /// Simulated seconds until the last action was done.
    pub makespan_s: f64,
    pub sim_seconds: f64,
    /// Physics steps in which a crew overlapped a room not yet inspected (must be 0).
    pub violations: u64,
    pub actions: usize,
    pub done: usize,
    pub not_done: Vec<NotDone>,
    pub goals_met: Vec<String>,
    pub goals_unmet: Vec<String>,
    pub agents: Vec<AgentSummary>,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
    /// When this run picked up an interrupted one: the simulated time it resumed at.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub resumed_at_s: Option<f64>,
}
