//! The `robot-sim` command line.

use std::future::Future;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, Parser, Subcommand};
use mission::Mission;
use protocol::keys::MissionName;
use protocol::messages::{CommittedPlan, SimEvent, SimReport};
use validator::ActionCall;

use crate::scene::Scene;
pub use crate::serve::{ServeOptions, serve};
use crate::sim::{Pace, SimConfig, Simulation};

#[derive(Parser, Debug)]
#[command(name = "robot-sim", version, about = "Execute a committed plan with simulated robots and crews")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Run a plan: from a file, or each plan committed on the bus.
    Run(RunArgs),
    /// Measure the real-time factor on a plan (JSON).
    Bench(BenchArgs),
}

#[derive(Args, Debug, Clone)]
pub struct RunArgs {
    /// The mission directory (its [world] section describes the building).
    #[arg(long, default_value = "missions/rescue")]
    pub mission: PathBuf,
    /// A plan in the paper's notation (as `inferd infer` prints it), or committed-plan JSON.
    #[arg(long, conflicts_with = "zenoh")]
    pub plan: Option<PathBuf>,
    /// Wait on the bus for committed plans (huddle/<name>/committed) and run them.
    #[arg(long)]
    pub zenoh: bool,
    /// The mission's name on the bus (default: the mission's own name).
    #[arg(long)]
    pub name: Option<String>,
    /// With --zenoh: keep running plans as they are committed, instead of exiting after one.
    #[arg(long)]
    pub keep: bool,
    /// Zenoh endpoints (default tcp/127.0.0.1:7447, inferd's embedded peer), or a Rerun
    /// viewer (rerun+http://HOST:PORT/proxy).
    #[arg(long, help_heading = "Bus (Zenoh)")]
    pub connect: Vec<String>,
    /// Record the scene to this .rrd file.
    #[arg(long)]
    pub save: Option<PathBuf>,
    /// Serve the recording over gRPC on 127.0.0.1 (default port 9877).
    #[arg(long, num_args = 0..=1, default_missing_value = "9877")]
    pub serve: Option<u16>,
    /// Join this Rerun recording (the daemon's --recording-id) to share its timeline view.
    #[arg(long)]
    pub recording_id: Option<String>,
    /// Pace the simulation to the wall clock.
    #[arg(long)]
    pub realtime: bool,
    /// With --realtime: simulated seconds per wall-clock second.
    #[arg(long, default_value_t = 1.0, requires = "realtime")]
    pub speedup: f64,
    /// Print the final report as one JSON line.
    #[arg(long)]
    pub json: bool,
    /// With --zenoh: where to keep the progress of the run under way, so that a restarted
    /// simulator resumes it (default: <user data dir>/huddle/robot-sim/<name>.json).
    #[arg(long)]
    pub state: Option<PathBuf>,
    /// With --zenoh: keep no progress file (a restarted simulator waits for a new commit).
    #[arg(long, conflicts_with = "state")]
    pub no_state: bool,
    /// Physics step, seconds.
    #[arg(long, default_value_t = 0.05)]
    pub dt: f64,
    /// Stop after this much simulated time.
    #[arg(long, default_value_t = 3600.0)]
    pub max_sim_seconds: f64,
    /// Check actions against one of the mission's degraded specifications (e.g. pddl-2).
    #[arg(long)]
    pub condition: Option<String>,
    // With no Zenoh --connect and no --zenoh-config, the simulator connects to tcp/127.0.0.1:7447.
    #[command(flatten)]
    pub bus: bus::BusArgs,
}

#[derive(Args, Debug, Clone)]
pub struct BenchArgs {
    #[arg(long, default_value = "missions/rescue")]
    pub mission: PathBuf,
    /// The plan (default: the rescue mission's example in missions/rescue/plans/full.plan).
    #[arg(long)]
    pub plan: Option<PathBuf>,
}

impl RunArgs {
    pub fn pace(&self) -> Pace {
        if self.realtime { Pace::WallClock { speedup: self.speedup.max(1e-3) } } else { Pace::FlatOut }
    }

    pub fn state_file(&self, name: &MissionName) -> Option<PathBuf> {
        if self.no_state {
            return None;
        }
        Some(self.state.clone().unwrap_or_else(|| {
            directories::ProjectDirs::from("", "", "huddle")
                .map(|d| d.data_dir().join("robot-sim"))
                .unwrap_or_else(|| PathBuf::from(".huddle/robot-sim"))
                .join(format!("{name}.json"))
        }))
    }

    pub fn sim_config(&self) -> SimConfig {
        SimConfig { dt: self.dt, max_sim_seconds: self.max_sim_seconds, pace: self.pace(), condition: self.condition.clone(), ..SimConfig::default() }
    }

    pub fn sinks(&self) -> recording::RerunSinks {
        let (rerun_urls, _) = recording::split_connect(&self.connect);
        recording::RerunSinks {
            save: self.save.clone(),
            connect: rerun_urls.first().cloned(),
            serve: self.serve,
            recording_id: self.recording_id.clone(),
            ..Default::default()
        }
    }

    pub fn bus_config(&self) -> bus::BusConfig {
        let (_, endpoints) = recording::split_connect(&self.connect);
        self.bus.config(endpoints, bus::DefaultEndpoint::Connect)
    }
}

/// A plan from a file: committed-plan JSON (its PDDL actions), or the paper's notation
/// resolved through the mission. Every problem is reported as `file:line:column: …`, every
/// predicate the mission cannot resolve at once.
pub fn load_plan(mission: &Mission, path: &Path) -> Result<(Vec<Vec<ActionCall>>, Option<u64>)> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let file = path.display().to_string();
    if text.trim_start().starts_with('{') {
        let c: CommittedPlan = serde_json::from_str(&text)
            .map_err(|e| anyhow!("{file}:{}:{}: not a committed plan: {e:#}", e.line(), e.column()))?;
        return Ok((actions_of(&c).map_err(|e| anyhow!("{file}: {e:#}"))?, Some(c.seq)));
    }
    let (plan, positions) = protocol::Plan::parse_located(&text).map_err(|e: protocol::NotationError| {
        anyhow!(e.diagnostics().iter().map(|d| d.in_file(&file)).collect::<Vec<_>>().join("\n"))
    })?;
    resolve_located(mission, &plan, |j, k| format!("{file}:{}", positions[j][k])).map(|steps| (steps, None))
}

pub fn actions_of(c: &CommittedPlan) -> Result<Vec<Vec<ActionCall>>> {
    c.actions
        .iter()
        .map(|s| s.iter().map(|a| ActionCall::parse(a).map_err(|d| anyhow!("{a}: {}", d.message()))).collect())
        .collect()
}

pub fn resolve(mission: &Mission, plan: &protocol::Plan) -> Result<Vec<Vec<ActionCall>>> {
    resolve_located(mission, plan, |j, k| format!("step {}, action {}", j + 1, k + 1))
}

/// Each predicate as the one PDDL action it stands for; `at(step, index)` says where a
/// predicate is, for the errors (all of them, one a line).
fn resolve_located(mission: &Mission, plan: &protocol::Plan, at: impl Fn(usize, usize) -> String) -> Result<Vec<Vec<ActionCall>>> {
    let mut steps = Vec::new();
    let mut errors = Vec::new();
    for (j, step) in plan.steps().iter().enumerate() {
        let mut calls = Vec::new();
        for (k, p) in step.iter().enumerate() {
            match mission.resolve(p) {
                Ok(mut c) if c.len() == 1 => calls.push(c.remove(0)),
                Ok(_) => errors.push(format!("{}: {p} stands for several actions; a plan to execute names one", at(j, k))),
                Err(e) => errors.push(format!("{}: {e}", at(j, k))),
            }
        }
        if !calls.is_empty() {
            steps.push(calls);
        }
    }
    if !errors.is_empty() {
        bail!("{}", errors.join("\n"));
    }
    Ok(steps)
}

/// Runs one plan, logging the scene to `rec` and each event to `on_event`.
pub fn simulate(
    mission: &Mission,
    name: &str,
    plan: &[Vec<ActionCall>],
    config: SimConfig,
    rec: Option<recording::rerun::RecordingStream>,
    resume: Option<(&[usize], f64)>,
    mut on_event: impl FnMut(&SimEvent),
) -> Result<SimReport> {
    let mut sim = Simulation::new(mission, name, plan, config).map_err(anyhow::Error::msg)?;
    if let Some((done, time)) = resume {
        sim.resume(done, time).map_err(anyhow::Error::msg)?;
    }
    let scene = rec.map(|r| Scene::new(r, name, &sim)).transpose()?;
    let rooms = sim.building.rooms.clone();
    let report = sim.run(
        |e| {
            if let Some(s) = &scene {
                let _ = s.event(e);
            }
            on_event(e);
        },
        |f| {
            if let Some(s) = &scene {
                let _ = s.draw(&rooms, f);
            }
        },
    );
    if let Some(s) = scene {
        s.report(&report)?;
        s.finish();
    }
    Ok(report)
}

fn print_report(out: &mut impl Write, r: &SimReport, json: bool) -> Result<()> {
    if json {
        writeln!(out, "{}", serde_json::to_string(r)?)?;
    } else {
        writeln!(
            out,
            "{:?}: {}/{} actions done, makespan {:.0} s, {} violations, goals unmet: {}",
            r.outcome,
            r.done,
            r.actions,
            r.makespan_s,
            r.violations,
            if r.goals_unmet.is_empty() { "none".to_string() } else { r.goals_unmet.join(" ") }
        )?;
        for n in &r.not_done {
            writeln!(out, "  not done: {} — {}", n.action, n.reason)?;
        }
    }
    Ok(())
}

/// Runs the command until done or `shutdown`.
pub async fn run(cli: Cli, shutdown: impl Future<Output = ()>, out: &mut (impl Write + Send)) -> Result<()> {
    match cli.command {
        Command::Run(a) => run_cmd(a, shutdown, out).await,
        Command::Bench(b) => bench(b, out),
    }
}

async fn run_cmd(a: RunArgs, shutdown: impl Future<Output = ()>, out: &mut (impl Write + Send)) -> Result<()> {
    let a = &a;
    let mission = Arc::new(Mission::load(&a.mission).with_context(|| format!("cannot load {}", a.mission.display()))?);
    let name = a.name.clone().unwrap_or_else(|| mission.name().to_string());
    let name = MissionName::new(&name).map_err(|e| anyhow!("{e}"))?;
    let sinks = a.sinks();
    let rec = if sinks.any() {
        let opened = recording::open(&sinks)?;
        if let (Some(asked), Some(file)) = (&sinks.save, &opened.file)
            && asked != file
        {
            eprintln!("robot-sim: {} exists; recording to {} instead", asked.display(), file.display());
        }
        Some(opened.stream)
    } else {
        None
    };
    if let Some(path) = &a.plan {
        let (plan, seq) = load_plan(&mission, path)?;
        let mut report = simulate(&mission, name.as_str(), &plan, a.sim_config(), rec, None, |_| {})?;
        report.plan_seq = seq;
        return print_report(out, &report, a.json);
    }
    if !a.zenoh {
        bail!("give a --plan FILE, or --zenoh to take committed plans from the bus");
    }
    let session = bus::open(&a.bus_config()).await?;
    let options = ServeOptions { config: a.sim_config(), once: !a.keep, state: a.state_file(&name) };
    let reports = serve(&session, &mission, &name, rec, &options, shutdown, |r| print_report(out, r, a.json)).await;
    session.close().await.map_err(|e| anyhow!("zenoh: {e}"))?;
    reports.map(|_| ())
}

fn bench(b: BenchArgs, out: &mut impl Write) -> Result<()> {
    let mission = Mission::load(&b.mission)?;
    let path = b.plan.unwrap_or_else(|| b.mission.join("plans/full.plan"));
    let (plan, _) = load_plan(&mission, &path)?;
    let t = std::time::Instant::now();
    let report = simulate(&mission, mission.name(), &plan, SimConfig::default(), None, None, |_| {})?;
    let wall = t.elapsed().as_secs_f64();
    writeln!(
        out,
        "{}",
        serde_json::json!({
            "bench": "robot-sim",
            "plan": path.display().to_string(),
            "actions": report.actions,
            "sim_seconds": report.sim_seconds,
            "wall_seconds": wall,
            "real_time_factor": report.sim_seconds / wall,
            "dt": SimConfig::default().dt,
            "violations": report.violations,
        })
    )?;
    Ok(())
}

/// Completes on SIGINT or SIGTERM.
pub async fn shutdown_signal() {
    let mut term = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()).expect("a SIGTERM handler");
    tokio::select! {
        _ = tokio::signal::ctrl_c() => {}
        _ = term.recv() => {}
    }
}
