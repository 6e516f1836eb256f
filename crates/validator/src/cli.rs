//! The `validate` command: what it reads, what it prints, and its exit status.

use std::io::Write;
use std::path::PathBuf;

use crate::{GroundTask, LoadError, StepPlan, Task};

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
    /// Threads validating plans (reports still print in the order given).
    pub threads: usize,
}

/// Validates plan files as `validate` does, on `threads` threads; for benchmarks.
pub fn validate_files(task: &Task, plans: &[PathBuf], threads: usize) -> Vec<Option<bool>> {
    let config = Config {
        domain: PathBuf::new(),
        problem: PathBuf::new(),
        plans: plans.to_vec(),
        json: false,
        tolerance: crate::DEFAULT_TOLERANCE,
        threads,
    };
    validate_all(task, &config)
        .into_iter()
        .map(|o| match o {
            Outcome::Report(r) => Some(r.is_valid()),
            Outcome::Error(_) => None,
        })
        .collect()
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
    let outcomes = validate_all(&task, config);
    let mut status = EXIT_VALID;
    for (path, outcome) in config.plans.iter().zip(outcomes) {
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

/// Validates every plan of the batch, split across `config.threads` threads, each with its
/// own ground task; the outcomes come back in the order of `config.plans`.
fn validate_all(task: &Task, config: &Config) -> Vec<Outcome> {
    let threads = config.threads.clamp(1, config.plans.len().max(1));
    let chunk = config.plans.len().div_ceil(threads).max(1);
    std::thread::scope(|scope| {
        let workers: Vec<_> = config
            .plans
            .chunks(chunk)
            .map(|paths| {
                scope.spawn(move || {
                    let mut ground = task.ground().with_tolerance(config.tolerance);
                    let mut buf = Vec::new();
                    paths.iter().map(|p| validate_file(&mut ground, p, &mut buf)).collect::<Vec<_>>()
                })
            })
            .collect();
        workers.into_iter().flat_map(|w| w.join().expect("a validation thread panicked")).collect()
    })
}

/// Reads a file into `buf`, reusing its allocation across a batch.
fn read_into<'b>(path: &std::path::Path, buf: &'b mut Vec<u8>) -> std::io::Result<&'b str> {
    use std::io::Read;
    buf.clear();
    std::fs::File::open(path)?.read_to_end(buf)?;
    std::str::from_utf8(buf).map_err(|e| std::io::Error::new(std::io::ErrorKind::InvalidData, e))
}

/// A `.json` file is a step plan; anything else is VAL's timed format.
fn validate_file(task: &mut GroundTask, path: &std::path::Path, buf: &mut Vec<u8>) -> Outcome {
    let name = path.display().to_string();
    let text = match read_into(path, buf) {
        Ok(t) => t,
        Err(e) => return Outcome::Error(format!("{name}: cannot read the plan: {e}")),
    };
    if path.extension().is_some_and(|x| x == "json") {
        match StepPlan::from_json(text) {
            Ok(plan) => Outcome::Report(task.validate_steps(&plan)),
            Err(d) => Outcome::Error(d.in_file(&name)),
        }
    } else {
        match task.validate_text(text) {
            Ok(report) => Outcome::Report(report),
            Err(ds) => Outcome::Error(ds.iter().map(|d| d.in_file(&name)).collect::<Vec<_>>().join("\n")),
        }
    }
}
