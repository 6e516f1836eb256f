use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = inferd::cli::Cli::parse();
    let result = inferd::cli::run(cli, &mut std::io::stdout().lock());
    inferd::cli::exit_code("inferd", result)
}
