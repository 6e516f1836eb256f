use std::process::ExitCode;

use clap::Parser;

/// Parses the command line and runs it; a failure is printed once, as `robot-sim: …` (causes
/// joined by `: `, no `Caused by:` list and no backtrace, whatever `RUST_BACKTRACE` says), and
/// exits non-zero.
fn main() -> ExitCode {
    let cli = robot_sim::cli::Cli::parse();
    let result = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(anyhow::Error::from)
        .and_then(|rt| rt.block_on(robot_sim::cli::run(cli, robot_sim::cli::shutdown_signal(), &mut std::io::stdout())));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("robot-sim: {e:#}");
            ExitCode::FAILURE
        }
    }
}
