//! The `huddle` command line. `main.rs` only parses.

use std::io::Write;

use anyhow::Result;
use clap::{Parser, Subcommand};

#[derive(Parser, Debug)]
#[command(name = "huddle", version, about = "huddle on one machine: a planning conversation in, robots executing its plan out")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// The whole system on one machine: replay a conversation into the daemon, commit its
    /// plan, execute it in the simulator, record everything to one .rrd.
    Demo(crate::demo::DemoArgs),
}

/// Runs a command, writing its account to `out`; ends early (with an error) on `shutdown`.
pub fn run(cli: Cli, shutdown: impl Future<Output = ()>, out: &mut impl Write) -> Result<()> {
    match cli.command {
        Command::Demo(a) => {
            let rt = inferd::cli::runtime()?;
            rt.block_on(crate::demo::run(a, shutdown, out)).map(|_| ())
        }
    }
}
