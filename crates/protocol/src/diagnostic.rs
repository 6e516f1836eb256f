//! Positions and diagnostics shared by every huddle parser.

use std::fmt;

use serde::{Deserialize, Serialize};

/// A 1-based line and column (columns count characters, not bytes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
pub struct Position {
    pub line: u32,
    pub column: u32,
}

impl Position {
    pub const START: Position = Position { line: 1, column: 1 };

    /// The position of byte `offset` in `text`.
    pub fn of_offset(text: &str, offset: usize) -> Position {
        let before = &text[..offset.min(text.len())];
        let line = before.matches('\n').count() as u32 + 1;
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        let column = before[line_start..].chars().count() as u32 + 1;
        Position { line, column }
    }
}

impl fmt::Display for Position {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

/// One problem found in an input, with where it is.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Diagnostic {
    position: Position,
    message: String,
}

impl Diagnostic {
    pub fn new(position: Position, message: String) -> Self {
        Self { position, message }
    }

    pub fn position(&self) -> Position {
        self.position
    }

    pub fn message(&self) -> &str {
        &self.message
    }

    /// For text parsed on its own that really starts at `line` (1-based), `column_offset`
    /// characters in.
    pub(crate) fn shift(&mut self, line: u32, column_offset: u32) {
        if self.position.line == 1 {
            self.position.column += column_offset;
        }
        self.position.line += line - 1;
    }

    pub(crate) fn set_position(&mut self, at: Position) {
        self.position = at;
    }

    /// `file:line:column: message`, the form editors and terminals link to.
    pub fn in_file(&self, file: &str) -> String {
        format!("{file}:{self}")
    }
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.position, self.message)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offsets_map_to_lines_and_character_columns() {
        let text = "ab\ncdé\nf";
        let check = |offset, line, column| {
            assert_eq!(Position::of_offset(text, offset), Position { line, column }, "offset {offset}")
        };
        check(0, 1, 1);
        check(2, 1, 3);
        check(3, 2, 1);
        check(5, 2, 3);
        check(7, 2, 4); // after the two-byte é
        check(9, 3, 2);
        check(100, 3, 2);
    }
}
