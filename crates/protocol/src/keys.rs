//! The Zenoh key space. Everything huddle puts on the bus lives under `huddle/<mission>/…`:
//!
//! | key | direction (from inferd's side) | payload |
//! |---|---|---|
//! | `huddle/<mission>/utterance` | in | [`crate::messages::UtteranceMessage`] JSON, or the paper's notation as text (`U4: ({ST(rr,B)}, …)`) |
//! | `huddle/<mission>/chat` | in | [`crate::chat::ChatMessage`] JSON, or one plain text line (`alice: send the red robot to B`) |
//! | `huddle/<mission>/tagged` | out | [`crate::chat::TaggedLine`]: what the tagger made of each chat line |
//! | `huddle/<mission>/questions` | out | [`crate::chat::Questions`]: what to ask the team next, with each summary that changes it |
//! | `huddle/<mission>/posterior` | out | [`crate::messages::PosteriorSummary`] |
//! | `huddle/<mission>/samples` | out | [`crate::messages::PlanSample`], thinned |
//! | `huddle/<mission>/plan` | queryable | replies with the latest [`crate::messages::PosteriorSummary`] |
//! | `huddle/<mission>/commit` | in (put), and queryable | [`crate::messages::CommitRequest`]; the query's reply is the [`crate::messages::CommittedPlan`] |
//! | `huddle/<mission>/committed` | out | [`crate::messages::CommittedPlan`] |
//! | `huddle/<mission>/errors` | out | [`crate::messages::ErrorMessage`] for every rejected input |
//! | `huddle/<mission>/sim/<event>` | robot-sim out | [`crate::messages::SimEvent`]; `sim/report` the [`crate::messages::SimReport`] |
//! | `huddle/@daemons/inferd/<zid>` | liveliness token of each daemon ([`daemon_token`]) | — |
//! | `huddle/@daemons/robot-sim/<mission>/<zid>` | liveliness token of each simulator ([`simulator_token`]) | — |
//! | `huddle/@daemons/errors` | out | [`crate::messages::ErrorMessage`] for input on a key outside the key space ([`DAEMON_ERRORS`]) |
//!
//! A mission name is one key chunk of letters, digits, `_`, `-` and `.`. `@daemons` is a
//! verbatim chunk, so `huddle/*/…` never matches it.
//!
//! `posterior`, `committed` and `sim/report` hold state (each sample replaces the one before;
//! [`Delivery::State`]): their publishers keep the latest sample for subscribers that join
//! late and say when a subscriber missed one, by Zenoh's advanced publish/subscribe under the
//! key's `@adv/…` suffix (`bus::state`). A plain subscriber gets the same samples without the
//! history.

use std::fmt;

pub const ROOT: &str = "huddle";

/// The key the daemons' and simulators' liveliness tokens live under.
pub const DAEMONS: &str = "huddle/@daemons";

/// Where errors about keys that name no mission go.
pub const DAEMON_ERRORS: &str = "huddle/@daemons/errors";

/// `topic` of every mission (`huddle/*/posterior`), for subscribers that watch them all.
pub fn every_mission(topic: Topic) -> String {
    format!("{ROOT}/*/{}", topic.as_str())
}

/// A daemon's liveliness token; `daemon_token("*")` matches every daemon.
pub fn daemon_token(zid: &str) -> String {
    format!("{DAEMONS}/inferd/{zid}")
}

/// The liveliness token of a simulator executing `mission`'s plans.
pub fn simulator_token(mission: &MissionName, zid: &str) -> String {
    format!("{DAEMONS}/robot-sim/{mission}/{zid}")
}

/// The last chunk(s) of a mission key: what the message is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Topic {
    Utterance,
    Chat,
    Tagged,
    Questions,
    Posterior,
    Samples,
    Plan,
    Commit,
    Committed,
    Errors,
    /// `sim/<event>`: the simulator's events.
    Sim,
}

impl Topic {
    pub const ALL: [Topic; 11] = [
        Topic::Utterance,
        Topic::Chat,
        Topic::Tagged,
        Topic::Questions,
        Topic::Posterior,
        Topic::Samples,
        Topic::Plan,
        Topic::Commit,
        Topic::Committed,
        Topic::Errors,
        Topic::Sim,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            Topic::Utterance => "utterance",
            Topic::Chat => "chat",
            Topic::Tagged => "tagged",
            Topic::Questions => "questions",
            Topic::Posterior => "posterior",
            Topic::Samples => "samples",
            Topic::Plan => "plan",
            Topic::Commit => "commit",
            Topic::Committed => "committed",
            Topic::Errors => "errors",
            Topic::Sim => "sim",
        }
    }
}

/// How a topic's samples are published.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Delivery {
    /// A stream of events: what was missed is gone.
    Stream,
    /// A state that each sample replaces: the latest is kept for late joiners, and a
    /// subscriber is told when it missed a sample.
    State,
}

impl Topic {
    pub fn delivery(self) -> Delivery {
        match self {
            Topic::Posterior | Topic::Committed => Delivery::State,
            _ => Delivery::Stream,
        }
    }
}

/// The simulator's event that holds state: its report on the plan it ran (`sim/report`).
pub const SIM_REPORT: &str = "report";

impl fmt::Display for Topic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A valid mission name.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct MissionName(String);

impl MissionName {
    pub fn new(name: &str) -> Result<MissionName, KeyError> {
        let ok = !name.is_empty()
            && name.len() <= 64
            && !name.starts_with(['@', '.'])
            && name.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
        if ok {
            Ok(MissionName(name.to_string()))
        } else {
            Err(KeyError::BadMission(name.to_string()))
        }
    }

    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// `huddle/<mission>/<topic>`
    pub fn key(&self, topic: Topic) -> String {
        format!("{ROOT}/{}/{}", self.0, topic.as_str())
    }

    /// `huddle/<mission>/sim/<event>`
    pub fn sim_key(&self, event: &str) -> String {
        format!("{ROOT}/{}/sim/{event}", self.0)
    }
}

impl fmt::Display for MissionName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum KeyError {
    #[error("key `{0}` is not under `huddle/<mission>/`")]
    OutsideKeySpace(String),
    #[error("`{0}` is not a mission name (letters, digits, `_`, `-`, `.`; at most 64)")]
    BadMission(String),
    #[error("key `{key}`: no topic `{topic}` (topics: utterance, chat, tagged, questions, posterior, samples, plan, commit, committed, errors, sim/…)")]
    UnknownTopic { key: String, topic: String },
}

/// Splits `huddle/<mission>/<topic>[/…]` into its mission and topic.
pub fn parse(key: &str) -> Result<(MissionName, Topic), KeyError> {
    let mut parts = key.splitn(3, '/');
    let (Some(ROOT), Some(mission), Some(rest)) = (parts.next(), parts.next(), parts.next()) else {
        return Err(KeyError::OutsideKeySpace(key.to_string()));
    };
    let mission = MissionName::new(mission)?;
    let topic = match rest {
        "utterance" => Topic::Utterance,
        "chat" => Topic::Chat,
        "tagged" => Topic::Tagged,
        "questions" => Topic::Questions,
        "posterior" => Topic::Posterior,
        "samples" => Topic::Samples,
        "plan" => Topic::Plan,
        "commit" => Topic::Commit,
        "committed" => Topic::Committed,
        "errors" => Topic::Errors,
        s if s.starts_with("sim/") && s.len() > 4 => Topic::Sim,
        other => return Err(KeyError::UnknownTopic { key: key.to_string(), topic: other.to_string() }),
    };
    Ok((mission, topic))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(key: &str, expected: Result<(&str, Topic), &str>) {
        let got = parse(key).map(|(m, t)| (m.to_string(), t)).map_err(|e| e.to_string());
        assert_eq!(got, expected.map(|(m, t)| (m.to_string(), t)).map_err(str::to_string), "{key}");
    }

    #[test]
    fn keys_name_a_mission_and_a_topic() {
        check("huddle/rescue/utterance", Ok(("rescue", Topic::Utterance)));
        check("huddle/alpha-2.b/commit", Ok(("alpha-2.b", Topic::Commit)));
        check("huddle/rescue/sim/done", Ok(("rescue", Topic::Sim)));
        check("huddle/rescue/bogus", Err("key `huddle/rescue/bogus`: no topic `bogus` (topics: utterance, chat, tagged, questions, posterior, samples, plan, commit, committed, errors, sim/…)"));
        check("huddle/rescue", Err("key `huddle/rescue` is not under `huddle/<mission>/`"));
        check("other/rescue/utterance", Err("key `other/rescue/utterance` is not under `huddle/<mission>/`"));
        check("huddle/@daemons/inferd", Err("`@daemons` is not a mission name (letters, digits, `_`, `-`, `.`; at most 64)"));
        check("huddle/**", Err("key `huddle/**` is not under `huddle/<mission>/`"));
        check("huddle/*/utterance", Err("`*` is not a mission name (letters, digits, `_`, `-`, `.`; at most 64)"));
        let m = MissionName::new("rescue").unwrap();
        assert_eq!(m.key(Topic::Posterior), "huddle/rescue/posterior");
        assert_eq!(m.sim_key("report"), "huddle/rescue/sim/report");
        for t in Topic::ALL {
            if t != Topic::Sim {
                assert_eq!(parse(&m.key(t)).unwrap().1, t);
                // A subscriber to every mission's topic is one wildcard chunk away from each key.
                assert_eq!(every_mission(t).replace('*', "rescue"), m.key(t));
            }
        }
        assert_eq!(every_mission(Topic::Errors), "huddle/*/errors");
    }
}
