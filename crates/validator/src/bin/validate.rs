use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;

/// Validate PDDL 2.1 plans the way VAL does.
///
/// Plans are VAL's timed format (`0.000: (action args) [duration]`, any line order), or
/// step plans as JSON (`[["(a x)", "(b y)"], [], ...]`) when the file ends in `.json`.
/// Exit status: 0 every plan valid, 1 a plan is invalid, 2 an input could not be read.
#[derive(Parser)]
#[command(name = "validate", version)]
struct Args {
    /// The PDDL domain file.
    domain: PathBuf,
    /// The PDDL problem file.
    problem: PathBuf,
    /// Plan files to validate.
    #[arg(required = true)]
    plans: Vec<PathBuf>,
    /// Print one JSON report per plan, one per line.
    #[arg(long)]
    json: bool,
    /// VAL's tolerance: happenings less than a tenth of it apart are simultaneous.
    #[arg(long, short = 't', default_value_t = validator::DEFAULT_TOLERANCE)]
    tolerance: f64,
    /// Threads to validate with (default: every core).
    #[arg(long)]
    threads: Option<usize>,
}

fn main() -> ExitCode {
    let args = Args::parse();
    let config = validator::cli::Config {
        domain: args.domain,
        problem: args.problem,
        plans: args.plans,
        json: args.json,
        tolerance: args.tolerance,
        threads: args
            .threads
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())),
    };
    match validator::cli::run(&config, &mut std::io::stdout().lock(), &mut std::io::stderr().lock()) {
        Ok(code) => ExitCode::from(code),
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(validator::cli::EXIT_INPUT_ERROR)
        }
    }
}
