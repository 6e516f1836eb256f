//! Dialogue files: one utterance per line in the paper's notation, optionally labelled
//! (`U4: ({ST(rr,B)}, {ST(rr,D)})`), with `#` comments and blank lines ignored.

use std::fmt;
use std::str::FromStr;

use crate::diagnostic::{Diagnostic, Position};
use crate::notation::{NotationError, Utterance, is_name};

/// One accepted utterance and where it came from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DialogueLine {
    pub label: Option<String>,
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
            let (label, body, body_column) = split_label(content);
            match Utterance::parse_located(body) {
                Ok((utterance, at)) => {
                    lines.push(DialogueLine { label, utterance, line: line_no });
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

/// Splits `U4: (...)` into the label and the utterance text, with the character column at
/// which the utterance text starts (0-based).
fn split_label(content: &str) -> (Option<String>, &str, u32) {
    if let Some(colon) = content.find(':') {
        let candidate = content[..colon].trim();
        if is_name(candidate) {
            let body = &content[colon + 1..];
            let column = content[..colon + 1].chars().count() as u32;
            return (Some(candidate.to_string()), body, column);
        }
    }
    (None, content, 0)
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
            match &l.label {
                Some(label) => writeln!(f, "{label}: {}", l.utterance)?,
                None => writeln!(f, "{}", l.utterance)?,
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
    fn strict_parse_names_every_bad_line() {
        let err = "({A(x)})\n(\n({B(y)}\n".parse::<Dialogue>().unwrap_err();
        assert_eq!(err.diagnostics().len(), 2);
        assert_eq!(err.diagnostics()[0].position().line, 2);
        assert_eq!(err.diagnostics()[1].position().line, 3);
    }
}
