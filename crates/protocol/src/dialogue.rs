//! Dialogue files: one utterance per line in the paper's notation, optionally labelled
//! (`U4: ({ST(rr,B)}, {ST(rr,D)})`) and optionally tagged with its dialogue act
//! (`U4 [reject]: ({ST(rr,B)})`, or `[summary]: (…)` without a label), with `#` comments and
//! blank lines ignored.

use std::fmt;
use std::str::FromStr;

use crate::diagnostic::{Diagnostic, Position};
use crate::notation::{NotationError, Utterance, is_name};

/// What an utterance does in the conversation, when it says: puts a plan or part of one
/// forward, agrees to what was put forward, turns it down (a rejection is tagged as what it
/// mentions: "not the red robot to B" is `[reject]: ({ST(rr,B)})`), or sums the plan up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Act {
    Propose,
    Accept,
    Reject,
    Summary,
}

impl Act {
    pub const ALL: [Act; 4] = [Act::Propose, Act::Accept, Act::Reject, Act::Summary];

    pub fn name(self) -> &'static str {
        match self {
            Act::Propose => "propose",
            Act::Accept => "accept",
            Act::Reject => "reject",
            Act::Summary => "summary",
        }
    }
}

impl fmt::Display for Act {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Act {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Act::ALL
            .into_iter()
            .find(|a| a.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| format!("no dialogue act `{}` (propose, accept, reject or summary)", s.trim()))
    }
}

/// One accepted utterance and where it came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DialogueLine {
    pub label: Option<String>,
    /// The dialogue act, when the line is tagged with one.
    pub act: Option<Act>,
    pub utterance: Utterance,
    /// 1-based line in the file.
    pub line: u32,
}

/// The utterances of a dialogue file, in file order.
#[derive(Debug, Clone, Default)]
pub struct Dialogue {
    lines: Vec<DialogueLine>,
    /// Where each predicate of each line begins in the text it was read from (empty for a
    /// dialogue built in memory).
    positions: Vec<Vec<Vec<Position>>>,
}

impl Dialogue {
    pub fn new(lines: Vec<DialogueLine>) -> Self {
        Self { lines, positions: Vec::new() }
    }

    /// Where predicate `k` of set `set` of line `line` (an index into [`Dialogue::lines`])
    /// begins in the text the dialogue was read from; `None` for a dialogue built in memory.
    pub fn position(&self, line: usize, set: usize, k: usize) -> Option<Position> {
        self.positions.get(line)?.get(set)?.get(k).copied()
    }

    pub fn lines(&self) -> &[DialogueLine] {
        &self.lines
    }

    pub fn utterances(&self) -> impl Iterator<Item = &Utterance> {
        self.lines.iter().map(|l| &l.utterance)
    }

    pub fn len(&self) -> usize {
        self.lines.len()
    }

    pub fn is_empty(&self) -> bool {
        self.lines.is_empty()
    }

    /// Reads every line it can: the good lines are kept and each bad line gives a diagnostic,
    /// so one typo does not hide the rest of the file.
    pub fn parse_lenient(text: &str) -> (Dialogue, Vec<Diagnostic>) {
        let mut lines = Vec::new();
        let mut positions = Vec::new();
        let mut diagnostics = Vec::new();
        for (index, raw) in text.lines().enumerate() {
            let line_no = index as u32 + 1;
            let content = raw.split('#').next().unwrap_or("");
            if content.trim().is_empty() {
                continue;
            }
            let (label, act, body, body_column) = match split_label(content) {
                Ok(split) => split,
                Err((column, message)) => {
                    diagnostics.push(Diagnostic::new(Position { line: line_no, column }, message));
                    continue;
                }
            };
            match Utterance::parse_located(body) {
                Ok((utterance, at)) => {
                    lines.push(DialogueLine { label, act, utterance, line: line_no });
                    // The body was parsed alone: its first line sits `body_column` in.
                    positions.push(
                        at.into_iter()
                            .map(|s| {
                                s.into_iter()
                                    .map(|p| Position {
                                        line: p.line + line_no - 1,
                                        column: p.column + if p.line == 1 { body_column } else { 0 },
                                    })
                                    .collect()
                            })
                            .collect(),
                    );
                }
                Err(e) => diagnostics.extend(
                    e.at_line(line_no, body_column).diagnostics().iter().cloned(),
                ),
            }
        }
        (Dialogue { lines, positions }, diagnostics)
    }
}

/// Splits `U4 [reject]: (...)` into the label, the act and the utterance text, with the
/// character column at which the utterance text starts (0-based); an unknown act is an error
/// at its 1-based column.
fn split_label(content: &str) -> Result<(Option<String>, Option<Act>, &str, u32), (u32, String)> {
    if let Some(colon) = content.find(':') {
        let head = &content[..colon];
        let (name, act) = match (head.find('['), head.trim_end().strip_suffix(']')) {
            (Some(open), Some(_)) => {
                let close = head.rfind(']').expect("ends with ]");
                let tag = &head[open + 1..close];
                let act = tag.parse::<Act>().map_err(|e| (head[..open + 1].chars().count() as u32 + 1, e))?;
                (head[..open].trim(), Some(act))
            }
            _ => (head.trim(), None),
        };
        if is_name(name) || (name.is_empty() && act.is_some()) {
            let body = &content[colon + 1..];
            let column = content[..colon + 1].chars().count() as u32;
            let label = (!name.is_empty()).then(|| name.to_string());
            return Ok((label, act, body, column));
        }
    }
    Ok((None, None, content, 0))
}

/// Two dialogues are equal when they say the same; where their text put it does not count.
impl PartialEq for Dialogue {
    fn eq(&self, other: &Self) -> bool {
        self.lines == other.lines
    }
}

impl Eq for Dialogue {}

impl FromStr for Dialogue {
    type Err = NotationError;

    /// Strict reading: any bad line is an error naming every bad line.
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let (dialogue, diagnostics) = Dialogue::parse_lenient(text);
        if diagnostics.is_empty() { Ok(dialogue) } else { Err(NotationError::many(diagnostics)) }
    }
}

impl fmt::Display for Dialogue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for l in &self.lines {
            match (&l.label, l.act) {
                (Some(label), Some(act)) => writeln!(f, "{label} [{act}]: {}", l.utterance)?,
                (Some(label), None) => writeln!(f, "{label}: {}", l.utterance)?,
                (None, Some(act)) => writeln!(f, "[{act}]: {}", l.utterance)?,
                (None, None) => writeln!(f, "{}", l.utterance)?,
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TABLE1: &str = "\
# The paper's Table 1 excerpt
U1: ({ST(rr,A), ST(br,E), ST(rr,B), ST(br,F), ST(rr,C), ST(br,G), ST(rr,D), ST(br,H)})
U2: ({ST(rr,B), ST(br,G)})

U4: ({ST(rr,B)}, {ST(rr,D)}, {ST(rr,C)}, {ST(rr,A)})   # a revision, out of context
({ST(m,B), ST(r,C)})
";

    #[test]
    fn labels_comments_and_blank_lines() {
        let d: Dialogue = TABLE1.parse().unwrap();
        let got: Vec<(Option<&str>, u32, usize)> =
            d.lines().iter().map(|l| (l.label.as_deref(), l.line, l.utterance.len())).collect();
        assert_eq!(got, [(Some("U1"), 2, 8), (Some("U2"), 3, 2), (Some("U4"), 5, 4), (None, 6, 2)]);
        // Printing gives a file that reads back the same.
        let again: Dialogue = d.to_string().parse().unwrap();
        let strip = |d: &Dialogue| -> Vec<(Option<String>, Utterance)> {
            d.lines().iter().map(|l| (l.label.clone(), l.utterance.clone())).collect()
        };
        assert_eq!(strip(&again), strip(&d));
    }

    fn check(text: &str, expected_good: usize, expected_errors: &[&str]) {
        let (d, diags) = Dialogue::parse_lenient(text);
        let msgs: Vec<String> = diags.iter().map(ToString::to_string).collect();
        assert_eq!(msgs, expected_errors, "text: {text:?}");
        assert_eq!(d.len(), expected_good, "good lines kept");
    }

    #[test]
    fn bad_lines_are_reported_with_file_positions_and_good_lines_kept() {
        check("U1: ({ST(rr,A)})\nU2: ({ST(rr,B)\nU3: ({ST(rm,B)})", 2, &[
            "2:15: expected ',' or '}' after a predicate, found end of input",
        ]);
        check("U1 ({ST(rr,A)})", 0, &["1:1: expected '(' to open the tuple, found 'U'"]);
        check("U7: ({ST(rr,A) ST(rm,A)})\n  bad: {ST(x,y)}", 0, &[
            "1:16: expected ',' or '}' after a predicate, found 'S'",
            "2:8: expected '(' to open the tuple, found '{'",
        ]);
        check("U5: ()", 0, &["1:5: an utterance needs at least one set of predicates"]);
    }

    #[test]
    fn a_read_dialogue_knows_where_each_predicate_is() {
        let d: Dialogue = TABLE1.parse().unwrap();
        // Line 5 (index 2): `U4: ({ST(rr,B)}, {ST(rr,D)}, …`: set 2's predicate begins at column 19.
        assert_eq!(d.position(2, 1, 0), Some(Position { line: 5, column: 19 }));
        assert_eq!(d.position(0, 0, 1), Some(Position { line: 2, column: 17 }));
        assert_eq!(d.position(3, 0, 0), Some(Position { line: 6, column: 3 }));
        assert_eq!(d.position(9, 0, 0), None);
        assert_eq!(Dialogue::new(d.lines().to_vec()).position(0, 0, 0), None);
    }

    #[test]
    fn acts_are_read_after_the_label_or_alone_and_printed_back() {
        let d: Dialogue = "U1 [propose]: ({ST(rr,B)})\nU2 [Reject] : ({ST(rr,C)})\n[summary]: ({ST(rr,B)})\nU4: ({ST(rr,D)})\n"
            .parse()
            .unwrap();
        let got: Vec<(Option<&str>, Option<Act>)> = d.lines().iter().map(|l| (l.label.as_deref(), l.act)).collect();
        assert_eq!(got, [(Some("U1"), Some(Act::Propose)), (Some("U2"), Some(Act::Reject)), (None, Some(Act::Summary)), (Some("U4"), None)]);
        let again: Dialogue = d.to_string().parse().unwrap();
        assert_eq!(again, d);
    }

    #[test]
    fn an_unknown_act_is_reported_where_it_is() {
        check("U1 [maybe]: ({ST(rr,B)})\nU2: ({ST(rr,C)})", 1, &["1:5: no dialogue act `maybe` (propose, accept, reject or summary)"]);
    }

    #[test]
    fn strict_parse_names_every_bad_line() {
        let err = "({A(x)})\n(\n({B(y)}\n".parse::<Dialogue>().unwrap_err();
        assert_eq!(err.diagnostics().len(), 2);
        assert_eq!(err.diagnostics()[0].position().line, 2);
        assert_eq!(err.diagnostics()[1].position().line, 3);
    }
}
