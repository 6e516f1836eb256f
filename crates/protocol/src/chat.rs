//! Chat: a team's own lines, before any tagging. A transcript file holds one message per line,
//! with an optional `speaker:` prefix (one word, then a colon and a space) and `#` comment
//! lines; on the bus a chat message is plain text or JSON `{"speaker", "text", "id"}`.
//! What the tagger made of a line travels as [`TaggedLine`]; the questions worth asking the
//! team as [`Questions`].

use serde::{Deserialize, Serialize};

use crate::dialogue::Act;
use crate::messages::DecodeError;
use crate::notation::{Predicate, Utterance};

/// One message of a transcript file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChatLine {
    /// 1-based line in the file.
    pub line: u32,
    pub speaker: Option<String>,
    pub text: String,
}

/// Each line of a transcript: a message, or `None` for a blank or comment line (so that a
/// tool printing one line per input line keeps the count).
pub fn transcript(text: &str) -> Vec<Option<ChatLine>> {
    text.lines()
        .enumerate()
        .map(|(i, raw)| {
            let trimmed = raw.trim();
            if trimmed.is_empty() || trimmed.starts_with('#') {
                return None;
            }
            let (speaker, text) = split_speaker(trimmed);
            Some(ChatLine { line: i as u32 + 1, speaker: speaker.map(str::to_string), text: text.to_string() })
        })
        .collect()
}

/// `alice: send the red robot to B` → (`alice`, the rest). A speaker is one word of letters,
/// digits, `_`, `-` or `.`, at most 32 characters, followed by `: `.
pub fn split_speaker(line: &str) -> (Option<&str>, &str) {
    if let Some(colon) = line.find(": ") {
        let name = &line[..colon];
        let ok = !name.is_empty()
            && name.len() <= 32
            && name.chars().next().is_some_and(char::is_alphabetic)
            && name.chars().all(|c| c.is_alphanumeric() || matches!(c, '_' | '-' | '.'));
        if ok {
            return (Some(name), line[colon + 2..].trim_start());
        }
    }
    (None, line)
}

/// A chat line put on `huddle/<mission>/chat`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ChatMessage {
    /// Chosen by the sender; the tagged utterance keeps it, so a person can correct the tag by
    /// putting an utterance with the same id on `huddle/<mission>/utterance`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub id: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speaker: Option<String>,
    pub text: String,
}

/// The largest chat payload read: a line, not a document.
pub const MAX_CHAT_BYTES: usize = 4096;

impl ChatMessage {
    /// Reads a payload: JSON when it starts with `{`, else the text itself (one line, an
    /// optional `speaker:` prefix).
    pub fn decode(payload: &[u8]) -> Result<ChatMessage, DecodeError> {
        if payload.len() > MAX_CHAT_BYTES {
            return Err(DecodeError::TooLarge { bytes: payload.len(), limit: MAX_CHAT_BYTES });
        }
        let s = std::str::from_utf8(payload).map_err(|e| DecodeError::NotText(e.valid_up_to()))?;
        if s.trim_start().starts_with('{') {
            return serde_json::from_str(s).map_err(crate::messages::json_error);
        }
        let mut lines = s.lines().filter(|l| !l.trim().is_empty());
        let first = lines.next().unwrap_or("");
        if lines.next().is_some() {
            return Err(DecodeError::Chat("one chat line per message: found more than one line".into()));
        }
        let (speaker, text) = split_speaker(first.trim());
        Ok(ChatMessage { id: None, speaker: speaker.map(str::to_string), text: text.to_string() })
    }
}

/// Published on `huddle/<mission>/tagged`: what the tagger made of one chat line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TaggedLine {
    pub mission: String,
    /// The id the utterance was fed under (the chat message's, or one the daemon gave it):
    /// put a corrected utterance with this id on `huddle/<mission>/utterance` to replace it.
    pub id: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speaker: Option<String>,
    pub line: String,
    /// The tags, or `None` when the line gave none (see `untagged`).
    pub utterance: Option<Utterance>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub act: Option<Act>,
    /// Byte ranges of the line each predicate came from, set by set.
    #[serde(default)]
    pub spans: Vec<Vec<(usize, usize)>>,
    pub confidence: f64,
    /// Why the line gave no utterance.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub untagged: Option<String>,
    /// Words not understood.
    #[serde(default)]
    pub unknown: Vec<String>,
}

/// What a question asks about the plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum QuestionAbout {
    /// Whether a predicate is in the plan at all.
    Inclusion { predicate: Predicate },
    /// Whether `first` comes before `then` (given both are in the plan).
    Order { first: Predicate, then: Predicate },
}

/// One question for the team, in the mission's words.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Question {
    pub text: String,
    pub about: QuestionAbout,
    /// Expected information gain of its answer about the plan, in bits (the answer's entropy
    /// under the posterior samples).
    pub gain_bits: f64,
    /// The posterior's probability of "yes".
    pub yes: f64,
}

/// Published on `huddle/<mission>/questions`: the questions whose answers would most reduce the
/// uncertainty about the plan, best first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Questions {
    pub mission: String,
    /// The summary these were computed with.
    pub seq: u64,
    pub questions: Vec<Question>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transcripts_keep_one_entry_per_line() {
        let t = transcript("# the team\nalice: send the red robot to B\n\nscratch that: blue robot to C\nbob:no space\n");
        let got: Vec<Option<(u32, Option<&str>, &str)>> =
            t.iter().map(|l| l.as_ref().map(|l| (l.line, l.speaker.as_deref(), l.text.as_str()))).collect();
        assert_eq!(got, [
            None,
            Some((2, Some("alice"), "send the red robot to B")),
            None,
            // Two words before the colon: not a speaker.
            Some((4, None, "scratch that: blue robot to C")),
            Some((5, None, "bob:no space")),
        ]);
    }

    fn check(payload: &[u8], expected: Result<(Option<&str>, Option<&str>, &str), &str>) {
        let got = ChatMessage::decode(payload).map_err(|e| e.to_string());
        let got = got.as_ref().map(|m| (m.id.as_deref(), m.speaker.as_deref(), m.text.as_str())).map_err(String::as_str);
        assert_eq!(got, expected, "{:?}", String::from_utf8_lossy(payload));
    }

    #[test]
    fn chat_payloads_in_json_or_text() {
        check(b"alice: red robot to B", Ok((None, Some("alice"), "red robot to B")));
        check(br#"{"id":"c1","speaker":"bob","text":"blue robot to G"}"#, Ok((Some("c1"), Some("bob"), "blue robot to G")));
        check(br#"{"text":"x","colour":1}"#, Err("malformed JSON at line 1, column 20: unknown field `colour`, expected one of `id`, `speaker`, `text`"));
        check(b"one\ntwo", Err("bad chat message: one chat line per message: found more than one line"));
        check(&[b'a', 0xff], Err("the payload is not UTF-8 text (byte 1)"));
        check(&vec![b'a'; 70_000], Err("the payload is 70000 bytes; at most 4096 are read"));
    }
}
