//! The paper's notation for utterances and plans: an ordered tuple of sets of grounded
//! predicates, `({ST(rr,A), ST(br,E)}, {ST(rm,B)})`.
//!
//! Grammar (whitespace is allowed between any two tokens):
//!
//! ```text
//! tuple     := '(' [ set { ',' set } ] ')'
//! set       := '{' [ predicate { ',' predicate } ] '}'
//! predicate := name '(' [ name { ',' name } ] ')'
//! name      := (letter | digit | '_') { letter | digit | '_' | '-' | '.' }
//! ```
//!
//! Printing is canonical — `, ` between sets and between predicates, `,` between arguments —
//! and `parse(print(x)) == x` for every value. The order of predicates inside a set is kept as
//! written, so a tagged utterance prints back the way the analyst wrote it.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use winnow::combinator::{cut_err, opt};
use winnow::error::{ContextError, ErrMode, StrContext, StrContextValue};
use winnow::prelude::*;
use winnow::token::{one_of, take_while};

use crate::diagnostic::{Diagnostic, Position};

/// A grounded predicate as the dialogue writes it: `ST(rr,B)`.
///
/// Names are the dialogue's own vocabulary (abbreviations and aliases); a mission maps them
/// to PDDL actions and objects.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Predicate {
    name: String,
    args: Vec<String>,
}

impl Predicate {
    /// Builds a predicate, checking that every name is a valid notation name.
    pub fn new(
        name: impl Into<String>,
        args: impl IntoIterator<Item = impl Into<String>>,
    ) -> Result<Self, NotationError> {
        let name = name.into();
        let args: Vec<String> = args.into_iter().map(Into::into).collect();
        for n in std::iter::once(&name).chain(&args) {
            if !is_name(n) {
                return Err(NotationError::single(Diagnostic::new(
                    Position::START,
                    format!("invalid name {n:?}: expected letters, digits, '_', '-' or '.'"),
                )));
            }
        }
        Ok(Self { name, args })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn args(&self) -> &[String] {
        &self.args
    }
}

impl fmt::Display for Predicate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}(", self.name)?;
        for (i, a) in self.args.iter().enumerate() {
            if i > 0 {
                f.write_str(",")?;
            }
            f.write_str(a)?;
        }
        f.write_str(")")
    }
}

impl FromStr for Predicate {
    type Err = NotationError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        parse_all(s, predicate)
    }
}

/// One set of a tuple: predicates that happen in parallel.
pub type Step = Vec<Predicate>;

/// What went wrong while reading notation: one or more diagnostics with positions.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}", display_diagnostics(.diagnostics))]
pub struct NotationError {
    diagnostics: Vec<Diagnostic>,
}

fn display_diagnostics(d: &[Diagnostic]) -> String {
    d.iter().map(ToString::to_string).collect::<Vec<_>>().join("; ")
}

impl NotationError {
    pub(crate) fn single(d: Diagnostic) -> Self {
        Self { diagnostics: vec![d] }
    }

    pub(crate) fn many(diagnostics: Vec<Diagnostic>) -> Self {
        Self { diagnostics }
    }

    pub fn diagnostics(&self) -> &[Diagnostic] {
        &self.diagnostics
    }

    /// Places positions in a file, for text parsed on its own that starts at `line`,
    /// `column_offset` characters in.
    pub(crate) fn at_line(mut self, line: u32, column_offset: u32) -> Self {
        for d in &mut self.diagnostics {
            d.shift(line, column_offset);
        }
        self
    }
}

/// An utterance: an ordered tuple of non-empty sets, giving only the *relative* order of the
/// predicates it mentions.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Utterance {
    steps: Vec<Step>,
}

impl Utterance {
    /// An utterance has at least one set, and every set at least one predicate.
    pub fn new(steps: Vec<Step>) -> Result<Self, NotationError> {
        if steps.is_empty() {
            return Err(NotationError::single(Diagnostic::new(
                Position::START,
                "an utterance needs at least one set of predicates".to_string(),
            )));
        }
        if let Some(i) = steps.iter().position(Vec::is_empty) {
            return Err(NotationError::single(Diagnostic::new(
                Position::START,
                format!("set {} of the utterance is empty: every set needs a predicate", i + 1),
            )));
        }
        Ok(Self { steps })
    }

    pub fn steps(&self) -> &[Step] {
        &self.steps
    }

    /// Every mention in the utterance with its relative set index (0-based).
    pub fn mentions(&self) -> impl Iterator<Item = (usize, &Predicate)> {
        self.steps.iter().enumerate().flat_map(|(i, s)| s.iter().map(move |p| (i, p)))
    }

    pub fn len(&self) -> usize {
        self.steps.iter().map(Vec::len).sum()
    }

    pub fn is_empty(&self) -> bool {
        false
    }
}

/// A plan: an ordered tuple of sets with *absolute* step order. Empty sets are idle steps.
#[derive(Debug, Clone, PartialEq, Eq, Hash, Default)]
pub struct Plan {
    steps: Vec<Step>,
}

impl Plan {
    pub fn new(steps: Vec<Step>) -> Self {
        Self { steps }
    }

    pub fn steps(&self) -> &[Step] {
        &self.steps
    }

    pub fn into_steps(self) -> Vec<Step> {
        self.steps
    }

    /// Every predicate with its absolute step index (0-based).
    pub fn actions(&self) -> impl Iterator<Item = (usize, &Predicate)> {
        self.steps.iter().enumerate().flat_map(|(i, s)| s.iter().map(move |p| (i, p)))
    }

    pub fn len(&self) -> usize {
        self.steps.iter().map(Vec::len).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

fn fmt_steps(steps: &[Step], f: &mut fmt::Formatter<'_>) -> fmt::Result {
    f.write_str("(")?;
    for (i, step) in steps.iter().enumerate() {
        if i > 0 {
            f.write_str(", ")?;
        }
        f.write_str("{")?;
        for (j, p) in step.iter().enumerate() {
            if j > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{p}")?;
        }
        f.write_str("}")?;
    }
    f.write_str(")")
}

impl fmt::Display for Utterance {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt_steps(&self.steps, f)
    }
}

impl fmt::Display for Plan {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt_steps(&self.steps, f)
    }
}

impl FromStr for Utterance {
    type Err = NotationError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Utterance::parse_located(s).map(|(u, _)| u)
    }
}

impl Utterance {
    /// Parses an utterance and says where each predicate begins in `text`, set by set (as
    /// [`Plan::parse_located`]).
    pub fn parse_located(text: &str) -> Result<(Utterance, Vec<Vec<Position>>), NotationError> {
        let sets = parse_all(text, located_tuple)?;
        let positions = locate(text, &sets);
        let steps = sets.into_iter().map(|s| s.into_iter().map(|(_, p)| p).collect()).collect();
        let start = Position::of_offset(text, text.len() - text.trim_start().len());
        Utterance::new(steps).map(|u| (u, positions)).map_err(|e| e.relocate(start))
    }
}

fn locate(text: &str, sets: &[Vec<(usize, Predicate)>]) -> Vec<Vec<Position>> {
    sets.iter().map(|s| s.iter().map(|(left, _)| Position::of_offset(text, text.len() - left)).collect()).collect()
}

impl FromStr for Plan {
    type Err = NotationError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        parse_all(s, tuple).map(Plan::new)
    }
}

impl Plan {
    /// Parses a plan and says where each predicate is in `text`: `positions[j][k]` is where
    /// the `k`-th predicate of step `j` begins, so that a later check (an unknown agent, an
    /// action the mission cannot resolve) can point at it.
    pub fn parse_located(text: &str) -> Result<(Plan, Vec<Vec<Position>>), NotationError> {
        let sets = parse_all(text, located_tuple)?;
        let positions = locate(text, &sets);
        let steps = sets.into_iter().map(|s| s.into_iter().map(|(_, p)| p).collect()).collect();
        Ok((Plan::new(steps), positions))
    }
}

impl NotationError {
    fn relocate(mut self, at: Position) -> Self {
        for d in &mut self.diagnostics {
            d.set_position(at);
        }
        self
    }
}

// ---- serde: predicates as notation strings, tuples as arrays of arrays ----

impl Serialize for Predicate {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for Predicate {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(|e: NotationError| {
            serde::de::Error::custom(format!("bad predicate {s:?}: {e}"))
        })
    }
}

impl Serialize for Utterance {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.steps.serialize(s)
    }
}

impl<'de> Deserialize<'de> for Utterance {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let steps = Vec::<Step>::deserialize(d)?;
        Utterance::new(steps).map_err(|e| {
            serde::de::Error::custom(
                e.diagnostics().first().map(|d| d.message().to_string()).unwrap_or_default(),
            )
        })
    }
}

impl Serialize for Plan {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.steps.serialize(s)
    }
}

impl<'de> Deserialize<'de> for Plan {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        Vec::<Step>::deserialize(d).map(Plan::new)
    }
}

// ---- the parser ----

pub(crate) fn is_name(s: &str) -> bool {
    let mut chars = s.chars();
    matches!(chars.next(), Some(c) if is_name_start(c)) && chars.all(is_name_char)
}

fn is_name_start(c: char) -> bool {
    c.is_alphanumeric() || c == '_'
}

fn is_name_char(c: char) -> bool {
    c.is_alphanumeric() || matches!(c, '_' | '-' | '.')
}

fn expected(what: &'static str) -> StrContext {
    StrContext::Expected(StrContextValue::Description(what))
}

fn ws(i: &mut &str) -> ModalResult<()> {
    take_while(0.., char::is_whitespace).void().parse_next(i)
}

fn name<'s>(i: &mut &'s str) -> ModalResult<&'s str> {
    (one_of(is_name_start), take_while(0.., is_name_char)).take().parse_next(i)
}

/// A comma-separated list closed by `close` (which is not consumed); empty when `close` comes
/// first. Every item after a comma is required, so `{A(x), }` reports the missing predicate.
fn list<'s, O>(
    i: &mut &'s str,
    mut item: impl Parser<&'s str, O, ErrMode<ContextError>>,
    close: char,
) -> ModalResult<Vec<O>> {
    let mut items = Vec::new();
    if i.starts_with(close) {
        return Ok(items);
    }
    loop {
        items.push(cut_err(item.by_ref()).parse_next(i)?);
        ws(i)?;
        if opt(',').parse_next(i)?.is_none() {
            return Ok(items);
        }
        ws(i)?;
    }
}

pub(crate) fn predicate(i: &mut &str) -> ModalResult<Predicate> {
    let pred_name = name.context(expected("a predicate name such as ST")).parse_next(i)?;
    ws(i)?;
    cut_err('(').context(expected("'(' after the predicate name")).parse_next(i)?;
    ws(i)?;
    let args = list(i, name.context(expected("an argument name")), ')')?;
    cut_err(')')
        .context(expected("',' or ')' after a predicate argument"))
        .parse_next(i)?;
    Ok(Predicate { name: pred_name.to_string(), args: args.into_iter().map(String::from).collect() })
}

/// A predicate with the input left when it began (`text.len() - left` is its offset).
fn located_predicate(i: &mut &str) -> ModalResult<(usize, Predicate)> {
    let left = i.len();
    predicate(i).map(|p| (left, p))
}

fn set(i: &mut &str) -> ModalResult<Vec<(usize, Predicate)>> {
    '{'.context(expected("'{' to open a set")).parse_next(i)?;
    ws(i)?;
    let preds = list(i, located_predicate, '}')?;
    cut_err('}').context(expected("',' or '}' after a predicate")).parse_next(i)?;
    Ok(preds)
}

/// A tuple of sets, each predicate with the input left where it began.
fn located_tuple(i: &mut &str) -> ModalResult<Vec<Vec<(usize, Predicate)>>> {
    ws(i)?;
    cut_err('(').context(expected("'(' to open the tuple")).parse_next(i)?;
    ws(i)?;
    let sets = list(i, set, ')')?;
    cut_err(')').context(expected("',' or ')' after a set")).parse_next(i)?;
    Ok(sets)
}

pub(crate) fn tuple(i: &mut &str) -> ModalResult<Vec<Step>> {
    located_tuple(i).map(|sets| sets.into_iter().map(|s| s.into_iter().map(|(_, p)| p).collect()).collect())
}

/// Runs `parser` over the whole of `text`; on failure reports line, column, what was expected
/// and what was found.
pub(crate) fn parse_all<O>(
    text: &str,
    mut parser: impl for<'s> FnMut(&mut &'s str) -> ModalResult<O>,
) -> Result<O, NotationError> {
    let mut rest = text;
    match parser(&mut rest) {
        Ok(value) => {
            let trailing = rest.trim_start();
            if trailing.is_empty() {
                Ok(value)
            } else {
                let at = text.len() - trailing.len();
                Err(NotationError::single(Diagnostic::new(
                    Position::of_offset(text, at),
                    format!("unexpected {} after the end", found(trailing)),
                )))
            }
        }
        Err(e) => {
            let at = text.len() - rest.len();
            let ctx = match e {
                ErrMode::Backtrack(c) | ErrMode::Cut(c) => c,
                ErrMode::Incomplete(_) => ContextError::new(),
            };
            let wanted: Vec<String> = ctx
                .context()
                .filter_map(|c| match c {
                    StrContext::Expected(v) => Some(v.to_string()),
                    _ => None,
                })
                .collect();
            let wanted = if wanted.is_empty() { "a name".to_string() } else { wanted.join(" or ") };
            Err(NotationError::single(Diagnostic::new(
                Position::of_offset(text, at),
                format!("expected {wanted}, found {}", found(rest)),
            )))
        }
    }
}

fn found(rest: &str) -> String {
    match rest.chars().next() {
        None => "end of input".to_string(),
        Some(c) => format!("{c:?}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Parses `input` as an utterance; `expected` is the canonical print, or `Err(message)`
    /// with `line:column: message`.
    fn check(input: &str, expected: Result<&str, &str>) {
        let got = input.parse::<Utterance>().map(|u| u.to_string()).map_err(|e| e.to_string());
        assert_eq!(got.as_deref().map_err(String::as_str), expected, "input: {input:?}");
        if let Ok(canon) = &got {
            let again: Utterance = canon.parse().unwrap();
            assert_eq!(&again.to_string(), canon, "print/parse round trip");
        }
    }

    #[test]
    fn utterances_parse_and_print_canonically() {
        check("({ST(rr,B), ST(br,G)}, {ST(rm,B)})", Ok("({ST(rr,B), ST(br,G)}, {ST(rm,B)})"));
        check("({ST(rr,B),ST(br,G)})", Ok("({ST(rr,B), ST(br,G)})"));
        check("  (  { ST ( rr , B ) } ,{ST(rm,B)}  )  ", Ok("({ST(rr,B)}, {ST(rm,B)})"));
        check("({ST(r,C), ST(m,B)})", Ok("({ST(r,C), ST(m,B)})"));
        check("({sendto-robot(red_robot,a)})", Ok("({sendto-robot(red_robot,a)})"));
        check("({DONE()})", Ok("({DONE()})"));
        check("(\t{ST(rr,A)}\n)", Ok("({ST(rr,A)})"));
    }

    #[test]
    fn utterance_errors_say_where_and_what_was_expected() {
        check("", Err("1:1: expected '(' to open the tuple, found end of input"));
        check("{ST(rr,A)}", Err("1:1: expected '(' to open the tuple, found '{'"));
        check("({ST(rr,A)}", Err("1:12: expected ',' or ')' after a set, found end of input"));
        check("({ST(rr,A)", Err("1:11: expected ',' or '}' after a predicate, found end of input"));
        check("({ST(rr A)})", Err("1:9: expected ',' or ')' after a predicate argument, found 'A'"));
        check("({ST rr})", Err("1:6: expected '(' after the predicate name, found 'r'"));
        check("({ST(rr,A)}) x", Err("1:14: unexpected 'x' after the end"));
        check("({ST(rr,A)}, ST(rm,B))", Err("1:14: expected '{' to open a set, found 'S'"));
        check("()", Err("1:1: an utterance needs at least one set of predicates"));
        check("({})", Err("1:1: set 1 of the utterance is empty: every set needs a predicate"));
        check("({ST(rr,A)},\n {ST(rm,})", Err("2:9: expected an argument name, found '}'"));
    }

    #[test]
    fn a_located_plan_says_where_each_predicate_begins() {
        let text = "\n  ({ST(rr,A), ST(br,G)},\n   {ST(rm,A)})";
        let (plan, at) = Plan::parse_located(text).unwrap();
        assert_eq!(plan, "({ST(rr,A), ST(br,G)}, {ST(rm,A)})".parse().unwrap());
        let at: Vec<Vec<String>> = at.iter().map(|s| s.iter().map(ToString::to_string).collect()).collect();
        assert_eq!(at, [vec!["2:5", "2:15"], vec!["3:5"]]);
        let err = Plan::parse_located("\n({ST(rr,A)}, {ST(rr B)})").unwrap_err();
        assert_eq!(err.to_string(), "2:21: expected ',' or ')' after a predicate argument, found 'B'");
    }

    #[test]
    fn plans_allow_idle_steps_and_the_empty_plan() {
        for (input, canon) in [
            ("()", "()"),
            ("({ST(rr,B)}, {}, {ST(rm,B)})", "({ST(rr,B)}, {}, {ST(rm,B)})"),
            ("( { } )", "({})"),
        ] {
            let plan: Plan = input.parse().unwrap();
            assert_eq!(plan.to_string(), canon);
            assert_eq!(canon.parse::<Plan>().unwrap(), plan);
        }
    }

    #[test]
    fn plan_actions_carry_absolute_steps() {
        let plan: Plan = "({ST(rr,B), ST(br,G)}, {ST(rm,B)})".parse().unwrap();
        let steps: Vec<(usize, String)> = plan.actions().map(|(s, p)| (s, p.to_string())).collect();
        assert_eq!(
            steps,
            [(0, "ST(rr,B)".into()), (0, "ST(br,G)".into()), (1, "ST(rm,B)".into())]
        );
        assert_eq!(plan.len(), 3);
    }

    #[test]
    fn json_forms_use_notation_strings() {
        let u: Utterance = "({ST(rr,B), ST(br,G)}, {ST(rm,B)})".parse().unwrap();
        let json = serde_json::to_string(&u).unwrap();
        assert_eq!(json, r#"[["ST(rr,B)","ST(br,G)"],["ST(rm,B)"]]"#);
        assert_eq!(serde_json::from_str::<Utterance>(&json).unwrap(), u);
        let bad = serde_json::from_str::<Utterance>(r#"[["ST(rr,B"]]"#).unwrap_err();
        assert!(bad.to_string().contains("bad predicate \"ST(rr,B\""), "{bad}");
        let empty = serde_json::from_str::<Utterance>("[[]]").unwrap_err();
        assert!(empty.to_string().contains("set 1 of the utterance is empty"), "{empty}");
    }

    #[test]
    fn predicate_new_rejects_bad_names() {
        assert!(Predicate::new("ST", ["rr", "B"]).is_ok());
        assert!(Predicate::new("ST", ["r r"]).is_err());
        assert!(Predicate::new("", Vec::<String>::new()).is_err());
    }
}
