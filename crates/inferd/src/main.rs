use clap::Parser;

fn main() -> anyhow::Result<()> {
    let cli = inferd::cli::Cli::parse();
    inferd::cli::run(cli, &mut std::io::stdout().lock())
}
