use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = huddle::cli::Cli::parse();
    let result = huddle::cli::run(cli, inferd::cli::shutdown_signal(), &mut std::io::stdout().lock());
    inferd::cli::exit_code("huddle", result)
}
