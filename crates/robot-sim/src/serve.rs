//! The simulator on the bus: every plan committed on `huddle/<name>/committed` is executed,
//! its events put on `huddle/<name>/sim/<kind>` and its report on `huddle/<name>/sim/report`.
//!
//! **Restarts.** With a state file, the run under way is written there as it goes (the
//! committed plan, the actions done, the simulated time of the last one; replaced atomically
//! after each). A simulator started on a state file whose run did not finish resumes it
//! before it listens for new commits: a `resumed` event says from where, the finished actions
//! keep their effects, each agent starts in the room of its last finished task, and actions
//! that were under way when it died start again. A state file it cannot read, or one that no
//! longer fits the mission, is reported on stderr and set aside (renamed `*.unreadable`),
//! never silently run.

use std::future::Future;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, Result, anyhow};
use mission::Mission;
use protocol::keys::{self, MissionName, Topic};
use protocol::messages::{CommittedPlan, SimEvent, SimEventKind, SimReport};
use serde::{Deserialize, Serialize};
use zenoh::bytes::Encoding;

use crate::cli::{actions_of, simulate};
use crate::sim::SimConfig;

/// How to serve.
#[derive(Debug, Clone, Default)]
pub struct ServeOptions {
    pub config: SimConfig,
    /// Stop after the first plan.
    pub once: bool,
    /// Where to keep the progress of the run under way (none: a restart forgets it).
    pub state: Option<PathBuf>,
}

/// The run under way, as the state file holds it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunState {
    pub committed: CommittedPlan,
    /// Indices, in plan order, of the actions done.
    pub done: Vec<usize>,
    /// Simulated time of the last action done.
    pub time_s: f64,
    pub finished: bool,
}

impl RunState {
    /// Reads a state file; `Ok(None)` when there is none.
    pub fn load(path: &Path) -> Result<Option<RunState>> {
        match std::fs::read(path) {
            Ok(bytes) => Ok(Some(serde_json::from_slice(&bytes).with_context(|| format!("{}: not a robot-sim state file", path.display()))?)),
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
            Err(e) => Err(anyhow!("cannot read {}: {e}", path.display())),
        }
    }

    /// Replaces the state file atomically (write aside, fsync, rename).
    pub fn save(&self, path: &Path) -> Result<()> {
        if let Some(dir) = path.parent() {
            std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        }
        let tmp = path.with_extension("json.tmp");
        let mut f = std::fs::File::create(&tmp).with_context(|| format!("cannot write {}", tmp.display()))?;
        std::io::Write::write_all(&mut f, &serde_json::to_vec(self)?)?;
        f.sync_data()?;
        std::fs::rename(&tmp, path).with_context(|| format!("cannot replace {}", path.display()))?;
        Ok(())
    }
}

/// Serves until `shutdown` (or after one plan with `once`), calling `on_report` for each.
pub async fn serve(
    session: &zenoh::Session,
    mission: &Arc<Mission>,
    name: &MissionName,
    rec: Option<recording::rerun::RecordingStream>,
    options: &ServeOptions,
    shutdown: impl Future<Output = ()>,
    mut on_report: impl FnMut(&SimReport) -> Result<()>,
) -> Result<Vec<SimReport>> {
    let sub = session.declare_subscriber(name.key(Topic::Committed)).await.map_err(|e| anyhow!("zenoh: {e}"))?;
    let _token = session
        .liveliness()
        .declare_token(keys::simulator_token(name, &session.zid().to_string()))
        .await
        .map_err(|e| anyhow!("zenoh: {e}"))?;
    // The report holds state: a dashboard that joins after a run gets its report at once.
    let report_publisher =
        bus::state::publisher(session, name.sim_key(keys::SIM_REPORT)).await.map_err(|e| anyhow!("zenoh: {e}"))?;
    let mut reports = Vec::new();

    // A run a previous simulator did not finish comes first.
    if let Some(path) = &options.state {
        match RunState::load(path) {
            Ok(Some(state)) if !state.finished && state.committed.mission == name.as_str() => {
                match run_plan(session, mission, name, rec.clone(), options, state.committed.clone(), Some(state)).await {
                    Ok(report) => {
                        publish_report(&report_publisher, &report).await;
                        on_report(&report)?;
                        reports.push(report);
                        if options.once {
                            return Ok(reports);
                        }
                    }
                    Err(e) => set_aside(path, &format!("cannot resume the interrupted run: {e:#}")),
                }
            }
            Ok(_) => {}
            Err(e) => set_aside(path, &format!("{e:#}")),
        }
    }

    tokio::pin!(shutdown);
    loop {
        let sample = tokio::select! {
            _ = &mut shutdown => break,
            s = sub.recv_async() => s.map_err(|e| anyhow!("zenoh: {e}"))?,
        };
        let committed: CommittedPlan = match serde_json::from_slice(&sample.payload().to_bytes()) {
            Ok(c) => c,
            Err(e) => {
                eprintln!("robot-sim: ignoring a committed message that does not parse: {e}");
                continue;
            }
        };
        let report = match run_plan(session, mission, name, rec.clone(), options, committed, None).await {
            Ok(r) => r,
            Err(e) => {
                eprintln!("robot-sim: {e:#}");
                continue;
            }
        };
        publish_report(&report_publisher, &report).await;
        on_report(&report)?;
        reports.push(report);
        if options.once {
            break;
        }
    }
    Ok(reports)
}

fn set_aside(path: &Path, why: &str) {
    let aside = path.with_extension("unreadable");
    let moved = std::fs::rename(path, &aside).is_ok();
    eprintln!(
        "robot-sim: {}: {why}; {}",
        path.display(),
        if moved { format!("moved to {} and not run", aside.display()) } else { "left in place and not run".to_string() }
    );
}

/// Runs one committed plan (resuming `from` when given), keeping the state file current.
async fn run_plan(
    session: &zenoh::Session,
    mission: &Arc<Mission>,
    name: &MissionName,
    rec: Option<recording::rerun::RecordingStream>,
    options: &ServeOptions,
    committed: CommittedPlan,
    from: Option<RunState>,
) -> Result<SimReport> {
    let plan = actions_of(&committed).with_context(|| format!("committed plan #{}", committed.seq))?;
    let flat: Vec<String> = plan.iter().flatten().map(ToString::to_string).collect();
    let mut progress = from.clone().unwrap_or(RunState { committed: committed.clone(), done: Vec::new(), time_s: 0.0, finished: false });
    if let Some(path) = &options.state {
        progress.save(path)?;
    }
    let put = |kind: &str, body: Vec<u8>| session.put(name.sim_key(kind), body).encoding(Encoding::APPLICATION_JSON);
    if let Some(s) = &from {
        let e = SimEvent {
            mission: name.to_string(),
            kind: SimEventKind::Resumed,
            time_s: s.time_s,
            agent: String::new(),
            action: String::new(),
            detail: format!("picked up committed plan #{} at {:.1} s with {} of {} actions done", s.committed.seq, s.time_s, s.done.len(), flat.len()),
        };
        let _ = put(e.kind.as_str(), serde_json::to_vec(&e)?).await;
    }

    let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel::<SimEvent>();
    let (m, n, cfg, r, state_path) = (mission.clone(), name.to_string(), options.config.clone(), rec, options.state.clone());
    let resume = from.map(|s| (s.done, s.time_s));
    // The progress comes back with the report, to be marked finished.
    let job = tokio::task::spawn_blocking(move || {
        let report = simulate(&m, &n, &plan, cfg, r, resume.as_ref().map(|(d, t)| (d.as_slice(), *t)), |e| {
            if e.kind == SimEventKind::Done {
                // Identical actions are interchangeable: mark the first not yet done.
                if let Some(i) = (0..flat.len()).find(|i| flat[*i] == e.action && !progress.done.contains(i)) {
                    progress.done.push(i);
                    progress.time_s = e.time_s;
                    if let Some(p) = &state_path {
                        if let Err(err) = progress.save(p) {
                            eprintln!("robot-sim: cannot save progress: {err:#}");
                        }
                    }
                }
            }
            let _ = tx.send(e.clone());
        });
        report.map(|r| (r, progress))
    });
    while let Some(e) = rx.recv().await {
        let _ = put(e.kind.as_str(), serde_json::to_vec(&e)?).await;
    }
    let (mut report, mut progress) = job.await??;
    report.plan_seq = Some(committed.seq);
    if let Some(path) = &options.state {
        progress.finished = true;
        progress.save(path)?;
    }
    Ok(report)
}

/// Puts a run's report through the report's state publisher. A bus that refuses it costs the
/// report's subscribers, not the simulator: the run is over and its state file says so.
async fn publish_report(publisher: &bus::zenoh_ext::AdvancedPublisher<'_>, report: &SimReport) {
    let body = serde_json::to_vec(report).expect("reports serialize");
    if let Err(e) = publisher.put(body).encoding(Encoding::APPLICATION_JSON).await {
        eprintln!("robot-sim: cannot publish the report on {}: {e}", publisher.key_expr());
    }
}
