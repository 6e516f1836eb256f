//! Plans as the validator reads them.
//!
//! - **Timed plans**, VAL's format, as planners print them: `0.000: (sendto-robot red_robot a) [1.000]`.
//!   Lines may come in any order; a line without `T:` gets the times 1, 2, 3, … in file order
//!   (as VAL does); `;` starts a comment; names are case-insensitive.
//! - **Step plans**: an ordered tuple of sets of actions. Step k+1 begins after every action
//!   of step k has ended, separated by more than the tolerance. As JSON: an array of steps,
//!   each an array of action strings, `[]` for an idle step.

use std::fmt;

use protocol::{Diagnostic, Position};

/// An action as a plan writes it: a name and argument names, lowercased.
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ActionCall {
    name: String,
    args: Vec<String>,
}

impl ActionCall {
    pub fn new(name: &str, args: impl IntoIterator<Item = impl AsRef<str>>) -> Self {
        Self {
            name: name.to_ascii_lowercase(),
            args: args.into_iter().map(|a| a.as_ref().to_ascii_lowercase()).collect(),
        }
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn args(&self) -> &[String] {
        &self.args
    }

    /// Parses `(name arg ...)`.
    pub fn parse(text: &str) -> Result<ActionCall, Diagnostic> {
        let mut lexer = Lexer::new(text);
        let call = lexer.action()?;
        match lexer.next()? {
            None => Ok(call),
            Some(t) => Err(lexer.unexpected(&t, "nothing after the action")),
        }
    }
}

impl fmt::Display for ActionCall {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "({}", self.name)?;
        for a in &self.args {
            write!(f, " {a}")?;
        }
        f.write_str(")")
    }
}

/// One line of a timed plan.
#[derive(Debug, Clone, PartialEq)]
pub struct TimedAction {
    pub time: f64,
    pub call: ActionCall,
    /// `[D]`; `None` when the line has none (VAL then takes the duration as 0).
    pub duration: Option<f64>,
    /// Where the action is written, for reports.
    pub position: Position,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct TimedPlan {
    pub actions: Vec<TimedAction>,
}

impl TimedPlan {
    /// Reads VAL's plan format, collecting every syntax error.
    pub fn parse(text: &str) -> Result<TimedPlan, Vec<Diagnostic>> {
        let mut lexer = Lexer::new(text);
        let mut actions = Vec::new();
        let mut errors = Vec::new();
        let mut untimed = 0u32;
        loop {
            match lexer.step(&mut untimed) {
                Ok(Some(a)) => actions.push(a),
                Ok(None) => break,
                Err(d) => {
                    errors.push(d);
                    lexer.skip_line();
                }
            }
        }
        if errors.is_empty() { Ok(TimedPlan { actions }) } else { Err(errors) }
    }
}

impl fmt::Display for TimedPlan {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for a in &self.actions {
            write!(f, "{}: {}", protocol::report::trim_float(a.time), a.call)?;
            if let Some(d) = a.duration {
                write!(f, " [{}]", protocol::report::trim_float(d))?;
            }
            writeln!(f)?;
        }
        Ok(())
    }
}

/// An ordered tuple of sets of actions.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct StepPlan {
    pub steps: Vec<Vec<ActionCall>>,
}

impl StepPlan {
    /// Reads the JSON form: `[["(sendto-robot red_robot c)"], [], ...]`.
    pub fn from_json(text: &str) -> Result<StepPlan, Diagnostic> {
        let raw: Vec<Vec<String>> = serde_json::from_str(text).map_err(|e| {
            Diagnostic::new(
                Position { line: e.line() as u32, column: e.column() as u32 },
                format!("a step plan is a JSON array of steps, each an array of actions: {e}"),
            )
        })?;
        let mut steps = Vec::with_capacity(raw.len());
        for (k, step) in raw.iter().enumerate() {
            let mut calls = Vec::with_capacity(step.len());
            for (j, s) in step.iter().enumerate() {
                let call = ActionCall::parse(s).map_err(|d| {
                    Diagnostic::new(
                        Position::START,
                        format!("step {}, action {}: {}", k + 1, j + 1, d.message()),
                    )
                })?;
                calls.push(call);
            }
            steps.push(calls);
        }
        Ok(StepPlan { steps })
    }

    pub fn len(&self) -> usize {
        self.steps.iter().map(Vec::len).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// A fast scan of VAL's plan format for the batch path: calls `f(time, name, args, duration)`
/// per action without allocating (beyond growing `args`), stopping early when `f` returns
/// false. Any irregularity is `Err(())`: the caller re-reads with [`TimedPlan::parse`],
/// which explains it.
pub(crate) fn scan(text: &str, mut f: impl FnMut(f64, &str, &[&str], Option<f64>) -> bool) -> Result<(), ()> {
    let b = text.as_bytes();
    let mut i = 0;
    let mut untimed = 0u32;
    let mut args: Vec<&str> = Vec::new();
    let skip = |i: &mut usize| loop {
        while *i < b.len() && b[*i].is_ascii_whitespace() {
            *i += 1;
        }
        if *i < b.len() && b[*i] == b';' {
            while *i < b.len() && b[*i] != b'\n' {
                *i += 1;
            }
            continue;
        }
        break;
    };
    let word = |i: &mut usize| {
        let start = *i;
        while *i < b.len() && !b[*i].is_ascii_whitespace() && !matches!(b[*i], b':' | b'(' | b')' | b'[' | b']' | b';') {
            *i += 1;
        }
        &text[start..*i]
    };
    let number = |w: &str| -> Result<f64, ()> {
        let digits = w.strip_prefix('-').unwrap_or(w);
        let (int, frac) = digits.split_once('.').unwrap_or((digits, ""));
        let ok = !int.is_empty() && int.bytes().all(|c| c.is_ascii_digit()) && frac.bytes().all(|c| c.is_ascii_digit());
        if !ok {
            return Err(());
        }
        Ok(decimal(int, frac).map_or_else(|| w.parse().unwrap_or(f64::NAN), |v| if w.starts_with('-') { -v } else { v }))
    };
    loop {
        skip(&mut i);
        if i >= b.len() {
            return Ok(());
        }
        let time = if b[i] == b'(' {
            untimed += 1;
            f64::from(untimed)
        } else {
            let t = number(word(&mut i))?;
            skip(&mut i);
            if b.get(i) != Some(&b':') {
                return Err(());
            }
            i += 1;
            skip(&mut i);
            t
        };
        if b.get(i) != Some(&b'(') {
            return Err(());
        }
        i += 1;
        skip(&mut i);
        let name = word(&mut i);
        if name.is_empty() {
            return Err(());
        }
        args.clear();
        loop {
            skip(&mut i);
            match b.get(i) {
                Some(b')') => {
                    i += 1;
                    break;
                }
                Some(b'(' | b'[' | b']' | b':') | None => return Err(()),
                Some(_) => args.push(word(&mut i)),
            }
        }
        skip(&mut i);
        let duration = if b.get(i) == Some(&b'[') {
            i += 1;
            skip(&mut i);
            let d = number(word(&mut i))?;
            skip(&mut i);
            if b.get(i) != Some(&b']') {
                return Err(());
            }
            i += 1;
            Some(d)
        } else {
            None
        };
        if !f(time, name, &args, duration) {
            return Ok(());
        }
    }
}

/// `int.frac` as the correctly rounded f64 when that is cheap to get exactly: a mantissa
/// below 2^53 divided by a power of ten up to 10^22 (both exact in f64, so the one IEEE
/// division rounds correctly — Clinger's fast path). `None` otherwise.
fn decimal(int: &str, frac: &str) -> Option<f64> {
    const POW10: [f64; 23] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
        1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
    ];
    if int.len() + frac.len() > 15 {
        return None;
    }
    let mut m: u64 = 0;
    for c in int.bytes().chain(frac.bytes()) {
        m = m * 10 + u64::from(c - b'0');
    }
    Some(m as f64 / POW10[frac.len()])
}

// ---- a small lexer for VAL's plan syntax ----

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Number(f64),
    Name(String),
    Colon,
    Open,
    Close,
    OpenSq,
    CloseSq,
}

#[derive(Debug, Clone)]
struct Token {
    tok: Tok,
    at: usize,
}

struct Lexer<'t> {
    text: &'t str,
    pos: usize,
    peeked: Option<Token>,
    /// The line being read (1-based) and where it starts, kept as the lexer goes so that
    /// positions cost nothing per action.
    line: u32,
    line_start: usize,
}

impl<'t> Lexer<'t> {
    fn new(text: &'t str) -> Self {
        Lexer { text, pos: 0, peeked: None, line: 1, line_start: 0 }
    }

    /// The position of `at`, which must be on the current line.
    fn here(&self, at: usize) -> Position {
        let column = self.text[self.line_start..at].chars().count() as u32 + 1;
        Position { line: self.line, column }
    }

    fn position(&self, at: usize) -> Position {
        Position::of_offset(self.text, at)
    }

    fn describe(t: &Tok) -> String {
        match t {
            Tok::Number(n) => format!("the number {n}"),
            Tok::Name(n) => format!("`{n}`"),
            Tok::Colon => "':'".into(),
            Tok::Open => "'('".into(),
            Tok::Close => "')'".into(),
            Tok::OpenSq => "'['".into(),
            Tok::CloseSq => "']'".into(),
        }
    }

    fn unexpected(&self, t: &Token, wanted: &str) -> Diagnostic {
        Diagnostic::new(
            self.position(t.at),
            format!("expected {wanted}, found {}", Self::describe(&t.tok)),
        )
    }

    fn end(&self, wanted: &str) -> Diagnostic {
        Diagnostic::new(self.position(self.text.len()), format!("expected {wanted}, found end of file"))
    }

    fn next(&mut self) -> Result<Option<Token>, Diagnostic> {
        if let Some(t) = self.peeked.take() {
            return Ok(Some(t));
        }
        let bytes = self.text.as_bytes();
        loop {
            while self.pos < bytes.len() && bytes[self.pos].is_ascii_whitespace() {
                if bytes[self.pos] == b'\n' {
                    self.line += 1;
                    self.line_start = self.pos + 1;
                }
                self.pos += 1;
            }
            if self.pos < bytes.len() && bytes[self.pos] == b';' {
                while self.pos < bytes.len() && bytes[self.pos] != b'\n' {
                    self.pos += 1;
                }
                continue;
            }
            break;
        }
        let at = self.pos;
        let Some(&c) = bytes.get(at) else { return Ok(None) };
        let single = match c {
            b':' => Some(Tok::Colon),
            b'(' => Some(Tok::Open),
            b')' => Some(Tok::Close),
            b'[' => Some(Tok::OpenSq),
            b']' => Some(Tok::CloseSq),
            _ => None,
        };
        if let Some(tok) = single {
            self.pos += 1;
            return Ok(Some(Token { tok, at }));
        }
        let start = at;
        while self.pos < bytes.len()
            && !bytes[self.pos].is_ascii_whitespace()
            && !matches!(bytes[self.pos], b':' | b'(' | b')' | b'[' | b']' | b';')
        {
            self.pos += 1;
        }
        let word = &self.text[start..self.pos];
        let mut chars = word.chars();
        let numeric = match (chars.next(), chars.next()) {
            (Some(c), _) if c.is_ascii_digit() => true,
            (Some('-' | '.'), Some(c)) => c.is_ascii_digit(),
            _ => false,
        };
        if numeric {
            // VAL's lexer: -?digits(.digits*)? — no exponents.
            let ok = {
                let w = word.strip_prefix('-').unwrap_or(word);
                let (int, frac) = w.split_once('.').unwrap_or((w, ""));
                !int.is_empty() && int.bytes().all(|b| b.is_ascii_digit()) && frac.bytes().all(|b| b.is_ascii_digit())
            };
            return match (ok, word.parse::<f64>()) {
                (true, Ok(n)) => Ok(Some(Token { tok: Tok::Number(n), at })),
                _ => Err(Diagnostic::new(
                    self.position(at),
                    format!("`{word}` is not a number VAL accepts (digits with an optional decimal point, no exponent)"),
                )),
            };
        }
        Ok(Some(Token { tok: Tok::Name(word.to_ascii_lowercase()), at }))
    }

    fn peek(&mut self) -> Result<Option<&Token>, Diagnostic> {
        if self.peeked.is_none() {
            self.peeked = self.next()?;
        }
        Ok(self.peeked.as_ref())
    }

    fn skip_line(&mut self) {
        self.peeked = None;
        let bytes = self.text.as_bytes();
        while self.pos < bytes.len() && bytes[self.pos] != b'\n' {
            self.pos += 1;
        }
    }

    /// `(name arg ...)`
    fn action(&mut self) -> Result<ActionCall, Diagnostic> {
        let open = match self.next()? {
            Some(Token { tok: Tok::Open, at }) => at,
            Some(t) => return Err(self.unexpected(&t, "'(' to start an action")),
            None => return Err(self.end("'(' to start an action")),
        };
        let name = match self.next()? {
            Some(Token { tok: Tok::Name(n), .. }) => n,
            Some(t) => return Err(self.unexpected(&t, "an action name")),
            None => return Err(self.end("an action name")),
        };
        let mut args = Vec::new();
        loop {
            match self.next()? {
                Some(Token { tok: Tok::Name(n), .. }) => args.push(n),
                Some(Token { tok: Tok::Close, .. }) => break,
                Some(t) => {
                    let opened = self.position(open);
                    return Err(self.unexpected(&t, &format!("')' to close the action opened at {opened}")));
                }
                None => {
                    let opened = self.position(open);
                    return Err(self.end(&format!("')' to close the action opened at {opened}")));
                }
            }
        }
        Ok(ActionCall { name, args })
    }

    /// `[T:] (action) [[D]]`, or `None` at the end.
    fn step(&mut self, untimed: &mut u32) -> Result<Option<TimedAction>, Diagnostic> {
        let Some(first) = self.peek()?.cloned() else { return Ok(None) };
        let time = match first.tok {
            Tok::Number(t) => {
                self.next()?;
                match self.next()? {
                    Some(Token { tok: Tok::Colon, .. }) => t,
                    Some(t) => return Err(self.unexpected(&t, "':' after the time")),
                    None => return Err(self.end("':' after the time")),
                }
            }
            _ => {
                *untimed += 1;
                f64::from(*untimed)
            }
        };
        let position = match self.peek()?.map(|t| t.at) {
            Some(at) => self.here(at),
            None => return Err(self.end("an action")),
        };
        let call = self.action()?;
        let duration = match self.peek()? {
            Some(Token { tok: Tok::OpenSq, .. }) => {
                self.next()?;
                let d = match self.next()? {
                    Some(Token { tok: Tok::Number(d), .. }) => d,
                    Some(t) => return Err(self.unexpected(&t, "a duration")),
                    None => return Err(self.end("a duration")),
                };
                match self.next()? {
                    Some(Token { tok: Tok::CloseSq, .. }) => Some(d),
                    Some(t) => return Err(self.unexpected(&t, "']' after the duration")),
                    None => return Err(self.end("']' after the duration")),
                }
            }
            _ => None,
        };
        Ok(Some(TimedAction { time, call, duration, position }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(text: &str, expected: Result<&str, &[&str]>) {
        let got = TimedPlan::parse(text)
            .map(|p| p.to_string())
            .map_err(|ds| ds.iter().map(ToString::to_string).collect::<Vec<_>>());
        match expected {
            Ok(s) => assert_eq!(got, Ok(s.to_string()), "text: {text:?}"),
            Err(e) => assert_eq!(got, Err(e.iter().map(|s| s.to_string()).collect()), "text: {text:?}"),
        }
    }

    #[test]
    fn timed_plans_as_planners_print_them() {
        check("0.000: (sendto-robot red_robot a) [1.000]\n", Ok("0.000: (sendto-robot red_robot a) [1.000]\n"));
        check("1.01: (Sendto-Robot RED_ROBOT b) [1]\n0: (sendto-robot red_robot a) [1]", Ok(
            "1.010: (sendto-robot red_robot b) [1.000]\n0.000: (sendto-robot red_robot a) [1.000]\n",
        ));
        check("; a comment\n0.0015:(a x)[2.5] ; trailing\n", Ok("0.0015: (a x) [2.500]\n"));
        check("(drive t a b)\n(lift h c p a)\n", Ok("1.000: (drive t a b)\n2.000: (lift h c p a)\n"));
        check("-1: (noop)\n3.: (noop)", Ok("-1.000: (noop)\n3.000: (noop)\n"));
        check("", Ok(""));
    }

    #[test]
    fn plan_syntax_errors_name_the_line_and_what_was_expected() {
        check("0.000: (sendto-medic red_medic f [1.000]\n1.01: (sendto-robot red_robot a) [1]", Err(&[
            "1:34: expected ')' to close the action opened at 1:8, found '['",
        ]));
        check("0.000 (a x)", Err(&["1:7: expected ':' after the time, found '('"]));
        check("1e0: (a)", Err(&["1:1: `1e0` is not a number VAL accepts (digits with an optional decimal point, no exponent)"]));
        check("0: (a) [x]\n1: a\n2: (b)", Err(&[
            "1:9: expected a duration, found `x`",
            "2:4: expected '(' to start an action, found `a`",
        ]));
        check("0: (a", Err(&["1:6: expected ')' to close the action opened at 1:4, found end of file"]));
    }

    #[test]
    fn fast_decimals_are_the_correctly_rounded_values() {
        for s in ["0", "1.01", "2.0015", "1.0011", "3.", "12345.678901", "0.1", "9007199254740.99", "5.009"] {
            let (int, frac) = s.split_once('.').unwrap_or((s, ""));
            assert_eq!(decimal(int, frac), Some(s.parse::<f64>().unwrap()), "{s}");
        }
        assert_eq!(decimal("1", "0000000000000001"), None, "too long for the fast path");
    }

    #[test]
    fn step_plans_from_json() {
        let p = StepPlan::from_json(r#"[["(sendto-robot red_robot c)"], [], ["(a x)", "(b)"]]"#).unwrap();
        assert_eq!(p.steps.len(), 3);
        assert_eq!(p.steps[2][1].to_string(), "(b)");
        let e = StepPlan::from_json(r#"[["(a x"]]"#).unwrap_err();
        assert_eq!(e.message(), "step 1, action 1: expected ')' to close the action opened at 1:1, found end of file");
        assert!(StepPlan::from_json("{}").is_err());
    }
}
