//! Reading PDDL text: the `pddl` crate does the parsing; this module gives its failures a
//! file, a line, a column and a sentence.
//!
//! The `pddl` crate is a nom parser over the whole file, so when one action is malformed it
//! reports the failure at the start of `(define`. To say *which* part is wrong we first split
//! the text into s-expressions (which also catches unbalanced parentheses, the most common
//! mistake, with the position of the unclosed one), then re-parse each top-level section
//! on its own and report every section that fails, at the position where it fails.
//!
//! PDDL is case-insensitive: text is lowercased (ASCII only, so byte offsets are unchanged)
//! before parsing, and every name the validator uses is lowercase.

use std::ops::Range;

use pddl::parsers::Span;
use protocol::{Diagnostic, Position};

/// One s-expression with the byte range it covers.
#[derive(Debug, Clone)]
pub struct Sexp {
    pub range: Range<usize>,
    pub kind: SexpKind,
}

#[derive(Debug, Clone)]
pub enum SexpKind {
    Atom,
    List(Vec<Sexp>),
}

impl Sexp {
    pub fn children(&self) -> &[Sexp] {
        match &self.kind {
            SexpKind::List(c) => c,
            SexpKind::Atom => &[],
        }
    }

    /// The first atom of a list (`:action`, `define`, ...), as text.
    pub fn head<'t>(&self, text: &'t str) -> Option<&'t str> {
        match self.children().first() {
            Some(Sexp { kind: SexpKind::Atom, range }) => Some(&text[range.clone()]),
            _ => None,
        }
    }

    /// Depth-first search for an atom equal to `needle`.
    pub fn find_atom(&self, text: &str, needle: &str) -> Option<usize> {
        match &self.kind {
            SexpKind::Atom => (&text[self.range.clone()] == needle).then_some(self.range.start),
            SexpKind::List(children) => children.iter().find_map(|c| c.find_atom(text, needle)),
        }
    }
}

/// Splits `text` into top-level s-expressions, skipping `;` comments. Unbalanced parentheses
/// are reported where they are: an unexpected `)`, or the `(` that is never closed.
pub fn sexps(text: &str) -> Result<Vec<Sexp>, Vec<Diagnostic>> {
    let bytes = text.as_bytes();
    let mut stack: Vec<(usize, Vec<Sexp>)> = Vec::new();
    let mut top = Vec::new();
    let mut diags = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        match bytes[i] {
            b';' => {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
                continue;
            }
            b'(' => stack.push((i, Vec::new())),
            b')' => match stack.pop() {
                Some((start, children)) => {
                    let node = Sexp { range: start..i + 1, kind: SexpKind::List(children) };
                    match stack.last_mut() {
                        Some((_, parent)) => parent.push(node),
                        None => top.push(node),
                    }
                }
                None => diags.push(Diagnostic::new(
                    Position::of_offset(text, i),
                    "unexpected ')' with no '(' to close".to_string(),
                )),
            },
            c if c.is_ascii_whitespace() => {}
            _ => {
                let start = i;
                while i < bytes.len()
                    && !bytes[i].is_ascii_whitespace()
                    && !matches!(bytes[i], b'(' | b')' | b';')
                {
                    i += 1;
                }
                let node = Sexp { range: start..i, kind: SexpKind::Atom };
                match stack.last_mut() {
                    Some((_, parent)) => parent.push(node),
                    None => top.push(node),
                }
                continue;
            }
        }
        i += 1;
    }
    for (start, _) in stack.iter().rev() {
        diags.push(Diagnostic::new(
            Position::of_offset(text, *start),
            "'(' is never closed".to_string(),
        ));
    }
    if diags.is_empty() { Ok(top) } else { Err(diags) }
}

/// A parsed PDDL file: its lowercased text and s-expressions, kept for locating later
/// (semantic) errors.
#[derive(Debug, Clone)]
pub struct Source {
    pub path: String,
    pub text: String,
    pub tree: Vec<Sexp>,
}

impl Source {
    pub fn position(&self, offset: usize) -> Position {
        Position::of_offset(&self.text, offset)
    }

    /// The position of the first atom `needle` inside the top-level section whose head is
    /// `section` and whose second atom is `name` (for `(:action name ...)`), or inside the
    /// whole file when no section matches.
    pub fn locate(&self, section: Option<(&str, &str)>, needle: &str) -> Position {
        let define = self.tree.iter().find(|s| s.head(&self.text) == Some("define"));
        let scope = define.and_then(|d| {
            let (head, name) = section?;
            d.children().iter().find(|s| {
                s.head(&self.text) == Some(head)
                    && s.children().get(1).is_some_and(|n| {
                        name.is_empty() || &self.text[n.range.clone()] == name
                    })
            })
        });
        let offset = scope
            .or(define)
            .and_then(|s| s.find_atom(&self.text, needle))
            .or_else(|| scope.map(|s| s.range.start))
            .unwrap_or(0);
        self.position(offset)
    }
}

impl Source {
    /// The first timed initial literal `(at <number> ...)` in `:init`.
    pub fn locate_timed_literal(&self) -> Position {
        let define = self.tree.iter().find(|s| s.head(&self.text) == Some("define"));
        let init = define.and_then(|d| d.children().iter().find(|s| s.head(&self.text) == Some(":init")));
        let til = init.and_then(|i| {
            i.children().iter().find(|c| {
                c.head(&self.text) == Some("at")
                    && c.children().get(1).is_some_and(|n| self.text[n.range.clone()].parse::<f64>().is_ok())
            })
        });
        self.position(til.or(init).map_or(0, |s| s.range.start))
    }
}

/// What kind of file is expected: the two differ in which sections they may hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileKind {
    Domain,
    Problem,
}

/// Parses a domain or problem. On failure every diagnostic found is returned.
pub fn parse_file(
    path: &str,
    raw: &str,
    kind: FileKind,
) -> Result<(Source, Parsed), Vec<Diagnostic>> {
    let text = raw.to_ascii_lowercase();
    let tree = sexps(&text)?;
    let define = match tree.iter().find(|s| s.head(&text) == Some("define")) {
        Some(d) => d,
        None => {
            return Err(vec![Diagnostic::new(
                Position::START,
                format!("expected a {} starting with (define", kind.noun()),
            )]);
        }
    };
    let source = Source { path: path.to_string(), text: text.clone(), tree: tree.clone() };
    let whole = &text[define.range.clone()];
    let result = match kind {
        FileKind::Domain => pddl::parsers::parse_domain(Span::new(whole)).map(|(r, d)| (r, Parsed::Domain(d))),
        FileKind::Problem => {
            pddl::parsers::parse_problem(Span::new(whole)).map(|(r, p)| (r, Parsed::Problem(p)))
        }
    };
    match result {
        Ok((rest, parsed)) if rest.fragment().trim().is_empty() => Ok((source, parsed)),
        Ok((rest, _)) => Err(vec![Diagnostic::new(
            source.position(define.range.start + rest.location_offset()),
            format!(
                "cannot read this part of the {}: {}",
                kind.noun(),
                snippet(rest.fragment())
            ),
        )]),
        Err(e) => {
            let mut diags = section_diagnostics(&source, define, kind);
            if diags.is_empty() {
                let offset = nom_offset(&e).unwrap_or(0);
                diags.push(Diagnostic::new(
                    source.position(define.range.start + offset),
                    format!(
                        "cannot read the {} here: {} (sections must come in the PDDL order, e.g. :requirements, :types, :constants, :predicates, then actions)",
                        kind.noun(),
                        snippet(&whole[offset.min(whole.len())..])
                    ),
                ));
            }
            Err(diags)
        }
    }
}

pub enum Parsed {
    Domain(pddl::Domain),
    Problem(pddl::Problem),
}

impl FileKind {
    fn noun(self) -> &'static str {
        match self {
            FileKind::Domain => "domain",
            FileKind::Problem => "problem",
        }
    }
}

fn nom_offset(e: &nom::Err<pddl::parsers::ParseError<'_>>) -> Option<usize> {
    match e {
        nom::Err::Error(e) | nom::Err::Failure(e) => Some(e.input.location_offset()),
        nom::Err::Incomplete(_) => None,
    }
}

fn snippet(s: &str) -> String {
    let line = s.trim_start().lines().next().unwrap_or("");
    let cut: String = line.chars().take(40).collect();
    if cut.is_empty() { "end of file".to_string() } else { format!("`{cut}`") }
}

/// Re-parses each section of `(define ...)` alone and reports the ones that fail.
fn section_diagnostics(source: &Source, define: &Sexp, kind: FileKind) -> Vec<Diagnostic> {
    let text = &source.text;
    let mut diags = Vec::new();
    for section in define.children().iter().skip(1) {
        let Some(head) = section.head(text) else { continue };
        let slice = &text[section.range.clone()];
        let name = section.children().get(1).map(|n| &text[n.range.clone()]).unwrap_or("");
        let (what, outcome): (String, Result<usize, Option<usize>>) = match (kind, head) {
            (_, "domain" | "problem" | ":domain") => continue,
            (FileKind::Domain, ":action" | ":durative-action" | ":derived") => (
                format!("{} `{}`", head.trim_start_matches(':'), name),
                run(pddl::parsers::parse_structure_def, slice),
            ),
            (FileKind::Domain, ":requirements") => {
                ("requirements".into(), run(pddl::parsers::parse_require_def, slice))
            }
            (FileKind::Domain, ":types") => ("types".into(), run(pddl::parsers::parse_types_def, slice)),
            (FileKind::Domain, ":constants") => {
                ("constants".into(), run(pddl::parsers::parse_constants_def, slice))
            }
            (FileKind::Domain, ":predicates") => {
                ("predicates".into(), run(pddl::parsers::parse_predicates_def, slice))
            }
            (FileKind::Domain, ":functions") => {
                ("functions".into(), run(pddl::parsers::parse_functions_def, slice))
            }
            (FileKind::Problem, ":objects") => (
                "objects".into(),
                run(pddl::parsers::parse_problem_objects_declaration, slice),
            ),
            (FileKind::Problem, ":init") => ("init".into(), run(pddl::parsers::parse_problem_init_def, slice)),
            (FileKind::Problem, ":goal") => ("goal".into(), run(pddl::parsers::parse_problem_goal_def, slice)),
            (FileKind::Problem, ":requirements") => {
                ("requirements".into(), run(pddl::parsers::parse_require_def, slice))
            }
            (FileKind::Problem, ":metric" | ":constraints" | ":length") => continue,
            (_, other) => {
                diags.push(Diagnostic::new(
                    source.position(section.range.start),
                    format!("unknown section `{other}` in a {}", kind.noun()),
                ));
                continue;
            }
        };
        if outcome.is_err()
            && let Some(d) = keyword_diagnostic(source, section, head) {
                diags.push(d);
                continue;
            }
        match outcome {
            Ok(consumed) if slice[consumed..].trim().is_empty() => {}
            Ok(consumed) | Err(Some(consumed)) => diags.push(Diagnostic::new(
                source.position(section.range.start + consumed),
                format!("cannot read the {what}: unexpected {}", snippet(&slice[consumed..])),
            )),
            Err(None) => diags.push(Diagnostic::new(
                source.position(section.range.start),
                format!("cannot read the {what}"),
            )),
        }
    }
    diags
}

/// An action's parts are keyword/value pairs; a misspelt or misplaced keyword is the most
/// common reason an action does not parse, and the `pddl` parser reports it only as a failure
/// at the start of the action.
fn keyword_diagnostic(source: &Source, section: &Sexp, head: &str) -> Option<Diagnostic> {
    let allowed: &[&str] = match head {
        ":action" => &[":parameters", ":precondition", ":effect"],
        ":durative-action" => &[":parameters", ":duration", ":condition", ":effect"],
        _ => return None,
    };
    let text = &source.text;
    let mut next = 0;
    for child in section.children().iter().skip(2) {
        let SexpKind::Atom = child.kind else { continue };
        let word = &text[child.range.clone()];
        if !word.starts_with(':') {
            continue;
        }
        let found = allowed.iter().position(|k| *k == word);
        let message = match found {
            Some(i) if i >= next => {
                next = i + 1;
                continue;
            }
            Some(_) => format!("`{word}` is out of order: write {}", allowed.join(", then ")),
            None => format!("unknown keyword `{word}`: {} takes {}", head, allowed.join(", ")),
        };
        return Some(Diagnostic::new(source.position(child.range.start), message));
    }
    None
}

/// Runs one `pddl` section parser; `Ok(bytes consumed)` or `Err(offset of the failure)`.
fn run<'a, O>(
    mut parser: impl FnMut(Span<'a>) -> pddl::parsers::ParseResult<'a, O>,
    slice: &'a str,
) -> Result<usize, Option<usize>> {
    match parser(Span::new(slice)) {
        Ok((rest, _)) => Ok(rest.location_offset()),
        Err(e) => Err(nom_offset(&e).filter(|&o| o > 0)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unbalanced_parentheses_are_located() {
        let check = |text: &str, expected: &[&str]| {
            let got: Vec<String> = match sexps(text) {
                Ok(_) => vec![],
                Err(d) => d.iter().map(ToString::to_string).collect(),
            };
            assert_eq!(got, expected, "text: {text:?}");
        };
        check("(define (domain x))", &[]);
        check("(define (domain x)", &["1:1: '(' is never closed"]);
        check("(a)\n  (b (c)\n(d)", &["2:3: '(' is never closed"]);
        check("(a))", &["1:4: unexpected ')' with no '(' to close"]);
        check("; (comment\n(a)", &[]);
    }
}
