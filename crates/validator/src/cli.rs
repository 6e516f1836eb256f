//! The `validate` command: what it reads, what it prints, and its exit status.

use std::io::Write;
use std::path::PathBuf;

use crate::{GroundTask, LoadError, StepPlan, Task, TimedPlan};

/// Exit status: every plan valid.
pub const EXIT_VALID: u8 = 0;
/// Exit status: some plan invalid (and no input error).
pub const EXIT_INVALID: u8 = 1;
/// Exit status: an input could not be read.
pub const EXIT_INPUT_ERROR: u8 = 2;

#[derive(Debug, Clone)]
pub struct Config {
    pub domain: PathBuf,
    pub problem: PathBuf,
    pub plans: Vec<PathBuf>,
    pub json: bool,
    pub tolerance: f64,
}

/// What one plan file came to.
enum Outcome {
    Report(protocol::ValidationReport),
    Error(String),
}

/// Validates every plan, printing one report per plan; returns the exit status.
pub fn run(config: &Config, out: &mut impl Write, err: &mut impl Write) -> std::io::Result<u8> {
    let task = match Task::load(&config.domain, &config.problem) {
        Ok(t) => t,
        Err(e) => {
            report_load_error(&e, config, out, err)?;
            return Ok(EXIT_INPUT_ERROR);
        }
    };
    let mut ground = task.ground().with_tolerance(config.tolerance);
    let mut status = EXIT_VALID;
    for path in &config.plans {
        let outcome = validate_file(&mut ground, path);
        let name = path.display().to_string();
        match &outcome {
            Outcome::Report(r) if !r.is_valid() => status = status.max(EXIT_INVALID),
            Outcome::Error(_) => status = EXIT_INPUT_ERROR,
            Outcome::Report(_) => {}
        }
        if config.json {
            let line = match &outcome {
                Outcome::Report(r) => serde_json::json!({ "plan": name, "report": r }),
                Outcome::Error(e) => serde_json::json!({ "plan": name, "error": e }),
            };
            writeln!(out, "{line}")?;
        } else {
            match &outcome {
                Outcome::Report(r) => writeln!(out, "{name}: {r}")?,
                Outcome::Error(e) => writeln!(err, "{e}")?,
            }
        }
    }
    Ok(status)
}

fn report_load_error(
    e: &LoadError,
    config: &Config,
    out: &mut impl Write,
    err: &mut impl Write,
) -> std::io::Result<()> {
    if config.json {
        let line = serde_json::json!({
            "domain": config.domain.display().to_string(),
            "problem": config.problem.display().to_string(),
            "error": e.to_string(),
            "unsupported": matches!(e, LoadError::Unsupported { .. }),
        });
        writeln!(out, "{line}")
    } else {
        writeln!(err, "error: cannot load the task\n{e}")
    }
}

/// A `.json` file is a step plan; anything else is VAL's timed format.
fn validate_file(task: &mut GroundTask, path: &std::path::Path) -> Outcome {
    let name = path.display().to_string();
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => return Outcome::Error(format!("{name}: cannot read the plan: {e}")),
    };
    if path.extension().is_some_and(|x| x == "json") {
        match StepPlan::from_json(&text) {
            Ok(plan) => Outcome::Report(task.validate_steps(&plan)),
            Err(d) => Outcome::Error(d.in_file(&name)),
        }
    } else {
        match TimedPlan::parse(&text) {
            Ok(plan) => Outcome::Report(task.validate_timed(&plan)),
            Err(ds) => Outcome::Error(ds.iter().map(|d| d.in_file(&name)).collect::<Vec<_>>().join("\n")),
        }
    }
}
