//! Errors in the validator's inputs. A plan that is merely invalid is not an error: it gets a
//! [`protocol::ValidationReport`].

use std::fmt;

use protocol::Diagnostic;

/// A diagnostic in a named file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FileDiagnostic {
    pub file: String,
    pub diagnostic: Diagnostic,
}

impl fmt::Display for FileDiagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.file, self.diagnostic)
    }
}

fn lines(d: &[FileDiagnostic]) -> String {
    d.iter().map(ToString::to_string).collect::<Vec<_>>().join("\n")
}

/// Why a domain, problem or plan could not be read.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    // The reason is part of the message, not a `source`: a chain printed whole (`{:#}`) would
    // say it twice.
    #[error("cannot read {path}: {reason}")]
    Io { path: String, reason: std::io::Error },
    /// Syntax or meaning errors: every one found, each with file, line and column.
    #[error("{}", lines(.diagnostics))]
    Invalid { diagnostics: Vec<FileDiagnostic> },
    /// The input is well formed but uses PDDL the validator does not implement; it will not
    /// guess a verdict.
    #[error("{}", lines(.diagnostics))]
    Unsupported { diagnostics: Vec<FileDiagnostic> },
}

impl LoadError {
    pub fn diagnostics(&self) -> &[FileDiagnostic] {
        match self {
            LoadError::Io { .. } => &[],
            LoadError::Invalid { diagnostics } | LoadError::Unsupported { diagnostics } => diagnostics,
        }
    }

    pub(crate) fn in_file(file: &str, diagnostics: Vec<Diagnostic>) -> LoadError {
        LoadError::Invalid {
            diagnostics: diagnostics
                .into_iter()
                .map(|diagnostic| FileDiagnostic { file: file.to_string(), diagnostic })
                .collect(),
        }
    }
}
