use clap::Parser;

fn main() -> anyhow::Result<()> {
    let cli = robot_sim::cli::Cli::parse();
    let rt = tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build()?;
    rt.block_on(robot_sim::cli::run(cli, robot_sim::cli::shutdown_signal(), &mut std::io::stdout()))
}
