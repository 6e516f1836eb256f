//! `huddle demo`: the whole system on one machine, in about half a minute.
//!
//! Three parties meet on an embedded Zenoh bus on loopback (a free `127.0.0.1` port, so a
//! daemon already running on 7447 is left alone), each with its own session, exactly as they
//! would on a field network:
//!
//! - the **daemon** (`daemon::run`, in process) serving the one demo mission, with a fresh
//!   journal in a temporary directory;
//! - the **simulator** (`robot_sim::cli::serve`, in process) waiting for the committed plan;
//! - the **operator**, this module: it replays a dialogue utterance by utterance on
//!   `huddle/<m>/utterance`, follows `posterior`, commits on `commit` when the talk has ended
//!   and the chains have converged, and follows `sim/**` until the simulator's report.
//!
//! The daemon and the simulator log into one shared Rerun recording (`--save`, `--connect`,
//! `--serve`), so the `.rrd` holds the dialogue, the posterior as it evolved, the committed
//! plan and the execution on their own timelines. The account printed as it goes is what an
//! operator would want to read: each utterance, the best plan and its probability, the commit
//! and its validation, each agent's progress and the final report.

use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, anyhow, bail};
use clap::{Args, ValueEnum};
use mission::Mission;
use protocol::keys::{self, MissionName, Topic};
use protocol::messages::{CommitRequest, CommittedPlan, ErrorMessage, PosteriorSummary, SimEvent, SimEventKind, SimReport, UtteranceMessage};
use protocol::Dialogue;
use robot_sim::sim::{Pace, SimConfig};
use zenoh::bytes::Encoding;

use inferd::daemon::{self, Config};

/// Which conversation to replay.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SessionChoice {
    /// The seed paper's Table 1 excerpt (robots only: the plan leaves goals unmet).
    Table1,
    /// A synthetic session from `inferd corpus` (a whole mission).
    Corpus,
}

/// `huddle demo`.
#[derive(Args, Debug, Clone)]
pub struct DemoArgs {
    /// The mission directory.
    #[arg(long, default_value = "missions/rescue")]
    pub mission: PathBuf,
    /// The conversation to replay.
    #[arg(long, value_enum, default_value_t = SessionChoice::Corpus)]
    pub session: SessionChoice,
    /// Replay this dialogue file instead.
    #[arg(long, conflicts_with = "session")]
    pub dialogue: Option<PathBuf>,
    /// Replay this chat transcript instead (one message per line, an optional `speaker:`
    /// prefix, `#` comments): each line goes on `huddle/<mission>/chat`, the daemon tags it.
    #[arg(long, conflicts_with_all = ["session", "dialogue"])]
    pub chat: Option<PathBuf>,
    /// With --session corpus: the corpus seed and which of its sessions (1-based).
    #[arg(long, default_value_t = 1)]
    pub corpus_seed: u64,
    #[arg(long, default_value_t = 1)]
    pub corpus_session: usize,
    /// No pauses: the next utterance as soon as the last is reflected, the simulator flat out.
    #[arg(long)]
    pub fast: bool,
    /// Milliseconds between utterances (readable pace).
    #[arg(long, default_value_t = 1500)]
    pub pace_ms: u64,
    /// Simulated seconds per wall-clock second (readable pace).
    #[arg(long, default_value_t = 12.0)]
    pub sim_speedup: f64,
    /// Write the recording here.
    #[arg(long, default_value = "huddle-demo.rrd")]
    pub save: PathBuf,
    /// Also stream to a running viewer (rerun+http://127.0.0.1:9876/proxy).
    #[arg(long)]
    pub connect: Option<String>,
    /// Also serve the recording over gRPC on 127.0.0.1 for viewers to join.
    #[arg(long, num_args = 0..=1, default_missing_value = "9876")]
    pub serve: Option<u16>,
    /// Serve the dashboard in the browser: the Rerun web viewer on http://127.0.0.1:PORT
    /// (default 9090), connected to the recording's gRPC server (--serve's port, or 9876).
    /// When the demo is over the dashboard stays up until Ctrl-C.
    #[arg(long, num_args = 0..=1, default_missing_value = "9090")]
    pub web: Option<u16>,
    /// The Zenoh endpoint of the embedded bus (default: a free port on 127.0.0.1).
    #[arg(long)]
    pub listen: Option<String>,
    /// Seed of the daemon's chains.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Give up waiting for convergence after this many seconds and commit what there is.
    #[arg(long, default_value_t = 15.0)]
    pub converge_timeout_s: f64,
}

/// One utterance to replay, with the English it was tagged from when the file gives it — or
/// a chat line for the daemon to tag.
struct Line {
    label: String,
    gloss: Option<String>,
    input: Input,
}

enum Input {
    Utterance(UtteranceMessage),
    Chat(protocol::ChatMessage),
}

/// What the demo ended with, for callers that check it (the tests).
#[derive(Debug, Clone)]
pub struct Outcome {
    pub mission: String,
    pub committed: CommittedPlan,
    pub report: SimReport,
    pub recording: PathBuf,
}

fn load_lines(a: &DemoArgs, mission: &Mission) -> Result<(String, Vec<Line>)> {
    if let Some(path) = &a.chat {
        let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
        let lines = protocol::chat::transcript(&text)
            .into_iter()
            .flatten()
            .enumerate()
            .map(|(i, l)| Line {
                label: format!("L{}", l.line),
                gloss: None,
                input: Input::Chat(protocol::ChatMessage { id: Some(format!("demo-chat-{}", i + 1)), speaker: l.speaker, text: l.text }),
            })
            .collect();
        return Ok((format!("chat transcript {}", path.display()), lines));
    }
    let (title, text, dialogue) = match (&a.dialogue, a.session) {
        (Some(path), _) => {
            let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
            let d = inferd::cli::load_dialogue(path)?;
            (path.display().to_string(), text, d)
        }
        (None, SessionChoice::Table1) => {
            let path = mission.dir().join("dialogues/table1.dialogue");
            let text = std::fs::read_to_string(&path).with_context(|| format!("cannot read {}", path.display()))?;
            let d = inferd::cli::load_dialogue(&path)?;
            ("the seed paper's Table 1 excerpt".to_string(), text, d)
        }
        (None, SessionChoice::Corpus) => {
            let n = a.corpus_session.max(1);
            let sessions = inference::corpus::generate(mission, n, a.corpus_seed).map_err(anyhow::Error::msg)?;
            let s = sessions.into_iter().nth(n - 1).ok_or_else(|| anyhow!("the corpus has no session {n}"))?;
            (format!("corpus session {n} (seed {})", a.corpus_seed), String::new(), s.dialogue)
        }
    };
    Ok((title, lines_of(&text, &dialogue)))
}

/// The replayable lines; a `# "…"` comment right above an utterance is its English.
fn lines_of(text: &str, dialogue: &Dialogue) -> Vec<Line> {
    let source: Vec<&str> = text.lines().collect();
    dialogue
        .lines()
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let label = l.label.clone().unwrap_or_else(|| format!("U{}", i + 1));
            let gloss = (l.line as usize)
                .checked_sub(2)
                .and_then(|k| source.get(k))
                .and_then(|s| s.trim().strip_prefix('#'))
                .map(str::trim)
                .filter(|s| s.starts_with('"'))
                .map(str::to_string);
            let message = UtteranceMessage { id: Some(format!("demo-{}", i + 1)), label: Some(label.clone()), speaker: None, act: l.act, utterance: l.utterance.clone() };
            Line { label, gloss, input: Input::Utterance(message) }
        })
        .collect()
}

fn zerr(e: zenoh::Error) -> anyhow::Error {
    anyhow!("zenoh: {e}")
}

/// Waits until a liveliness token matching `key` is alive.
async fn wait_alive(session: &zenoh::Session, key: &str, within: Duration) -> Result<()> {
    let end = Instant::now() + within;
    while Instant::now() < end {
        let replies = session.liveliness().get(key).timeout(Duration::from_millis(300)).await.map_err(zerr)?;
        if replies.recv_async().await.is_ok() {
            return Ok(());
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    bail!("nothing answered on {key} within {within:?}")
}

/// The best plan with how sure the posterior is of it: the exact plan's share of the samples
/// (small when the talk leaves much open), and on average over its actions the probability
/// that the action is in the plan and that it is at its step.
fn plan_line(s: &PosteriorSummary) -> String {
    let (mut n, mut inclusion, mut at_step) = (0usize, 0.0, 0.0);
    for (k, step) in s.plan.steps().iter().enumerate() {
        for p in step {
            if let Some(m) = s.marginals.iter().find(|m| &m.predicate == p) {
                n += 1;
                inclusion += m.inclusion;
                at_step += m.steps.get(k).copied().unwrap_or(0.0);
            }
        }
    }
    let mean = |x: f64| if n == 0 { 0.0 } else { 100.0 * x / n as f64 };
    format!(
        "{} steps, {} actions; exact plan {:.1}% of samples, actions in plan {:.0}%, at their step {:.0}% (means)\n      {}",
        s.plan.steps().len(),
        s.plan.steps().iter().map(|x| x.len()).sum::<usize>(),
        100.0 * s.map_probability,
        mean(inclusion),
        mean(at_step),
        s.plan
    )
}

/// The demo; returns what was committed and how the simulator fared.
pub async fn run(a: DemoArgs, shutdown: impl Future<Output = ()>, out: &mut impl Write) -> Result<Outcome> {
    let mission = Arc::new(Mission::load(&a.mission).with_context(|| format!("cannot load the mission in {}", a.mission.display()))?);
    let (title, lines) = load_lines(&a, &mission)?;
    if lines.is_empty() {
        bail!("the dialogue has no utterances");
    }
    let name = MissionName::new(mission.name()).map_err(|e| anyhow!("{e}"))?;
    let endpoint = a.listen.clone().unwrap_or_else(|| format!("tcp/127.0.0.1:{}", bus::free_loopback_port()));
    let sinks = recording::RerunSinks {
        save: Some(a.save.clone()),
        connect: a.connect.clone(),
        serve: a.serve,
        web: a.web,
        ..Default::default()
    };
    let opened = recording::open(&sinks)?;
    let (stream, saved, web) = (opened.stream, opened.file.unwrap_or_else(|| a.save.clone()), opened.web);
    let journal = tempfile::tempdir().context("cannot make a temporary journal")?;

    writeln!(out, "huddle demo: mission {name}, {title}, {} utterances", lines.len())?;
    let kept = if saved != a.save { format!(" ({} exists and is kept)", a.save.display()) } else { String::new() };
    writeln!(out, "  bus: Zenoh peer on {endpoint} (loopback, no scouting); recording: {}{kept}", saved.display())?;
    if let Some(web) = &web {
        writeln!(out, "  dashboard: open {} in a browser", web.url())?;
    }

    // The daemon.
    let mut config = Config::embedded(journal.path().to_path_buf());
    config.bus = bus::BusConfig::peer_listening(&endpoint);
    config.missions = format!("{}/{name}", keys::ROOT);
    config.definition = a.mission.clone();
    config.missions_root = None;
    config.rerun_stream = Some(stream.clone());
    config.sampling.seed = a.seed;
    let (stop_daemon, daemon_stopped) = tokio::sync::oneshot::channel::<()>();
    let daemon = tokio::spawn(daemon::run(config, async move {
        let _ = daemon_stopped.await;
    }));

    // The simulator, on its own session.
    let sim_config = SimConfig {
        pace: if a.fast { Pace::FlatOut } else { Pace::WallClock { speedup: a.sim_speedup.max(0.1) } },
        max_sim_seconds: 1_800.0,
        ..SimConfig::default()
    };
    let (stop_sim, sim_stopped) = tokio::sync::oneshot::channel::<()>();
    let sim = {
        let (mission, name, stream, endpoint) = (mission.clone(), name.clone(), stream.clone(), endpoint.clone());
        tokio::spawn(async move {
            let session = bus::open(&bus::BusConfig::peer_connecting(&endpoint)).await?;
            let options = robot_sim::cli::ServeOptions { config: sim_config, once: true, state: None };
            let served = robot_sim::cli::serve(&session, &mission, &name, Some(stream), &options, async move {
                let _ = sim_stopped.await;
            }, |_| Ok(()))
            .await;
            session.close().await.map_err(zerr)?;
            served
        })
    };

    // The operator.
    let operator = bus::open(&bus::BusConfig::peer_connecting(&endpoint)).await?;
    tokio::pin!(shutdown);
    let result = tokio::select! {
        r = operate(&a, &operator, &name, &lines, out) => r,
        _ = &mut shutdown => Err(anyhow!("interrupted")),
    };

    // Wind down in order: the simulator and the daemon finish their recording, then ours
    // (the last handle) writes the file's footer.
    let _ = stop_sim.send(());
    let _ = stop_daemon.send(());
    let sim_result = sim.await.map_err(|e| anyhow!("the simulator task failed: {e}"))?;
    let daemon_result = daemon.await.map_err(|e| anyhow!("the daemon task failed: {e}"))?;
    operator.close().await.map_err(zerr)?;
    stream.flush_blocking().map_err(|e| anyhow!("rerun: {e}"))?;
    // The gRPC server the browser reads from goes with the stream; so does the file's footer.
    if let (Some(web), Ok(_)) = (&web, &result) {
        writeln!(out, "the demo is over; the dashboard stays at {} until Ctrl-C", web.url())?;
        out.flush()?;
        shutdown.await;
    }
    drop(stream);
    drop(web);
    daemon_result.context("the daemon stopped with an error")?;
    sim_result.context("the simulator stopped with an error")?;
    let (committed, report) = result?;
    writeln!(out, "replay the recording:  rerun {}", saved.display())?;
    Ok(Outcome { mission: name.to_string(), committed, report, recording: saved })
}

/// The operator's side: replay, watch, commit, follow the robots.
async fn operate(
    a: &DemoArgs,
    session: &zenoh::Session,
    name: &MissionName,
    lines: &[Line],
    out: &mut impl Write,
) -> Result<(CommittedPlan, SimReport)> {
    let (latest_tx, mut latest) = tokio::sync::watch::channel::<Option<PosteriorSummary>>(None);
    let _posterior = session
        .declare_subscriber(name.key(Topic::Posterior))
        .callback(move |s| {
            if let Ok(x) = serde_json::from_slice::<PosteriorSummary>(&s.payload().to_bytes()) {
                latest_tx.send_replace(Some(x));
            }
        })
        .await
        .map_err(zerr)?;
    let (error_tx, mut errors) = tokio::sync::mpsc::unbounded_channel::<ErrorMessage>();
    let _errors = session
        .declare_subscriber(name.key(Topic::Errors))
        .callback(move |s| {
            if let Ok(e) = serde_json::from_slice::<ErrorMessage>(&s.payload().to_bytes()) {
                let _ = error_tx.send(e);
            }
        })
        .await
        .map_err(zerr)?;
    let (tagged_tx, mut tagged) = tokio::sync::mpsc::unbounded_channel::<protocol::TaggedLine>();
    let _tagged = session
        .declare_subscriber(name.key(Topic::Tagged))
        .callback(move |s| {
            if let Ok(t) = serde_json::from_slice::<protocol::TaggedLine>(&s.payload().to_bytes()) {
                let _ = tagged_tx.send(t);
            }
        })
        .await
        .map_err(zerr)?;
    let (questions_tx, questions) = tokio::sync::watch::channel::<Option<protocol::Questions>>(None);
    let _questions = session
        .declare_subscriber(name.key(Topic::Questions))
        .callback(move |s| {
            if let Ok(q) = serde_json::from_slice::<protocol::Questions>(&s.payload().to_bytes()) {
                questions_tx.send_replace(Some(q));
            }
        })
        .await
        .map_err(zerr)?;
    let (sim_tx, mut sim_events) = tokio::sync::mpsc::unbounded_channel::<(String, Vec<u8>)>();
    let _sim = session
        .declare_subscriber(name.sim_key("**"))
        .callback(move |s| {
            let _ = sim_tx.send((s.key_expr().as_str().to_string(), s.payload().to_bytes().into_owned()));
        })
        .await
        .map_err(zerr)?;

    wait_alive(session, &keys::daemon_token("*"), Duration::from_secs(15)).await?;
    wait_alive(session, &keys::simulator_token(name, "*"), Duration::from_secs(15)).await?;
    writeln!(out, "  daemon and simulator are up\n")?;

    // The talk.
    let utterance_key = name.key(Topic::Utterance);
    let chat_key = name.key(Topic::Chat);
    let talk_started = Instant::now();
    // Utterances the daemon holds: a chat line it cannot tag adds none.
    let mut n = 0;
    for line in lines {
        let put_at = Instant::now();
        if let Input::Chat(chat) = &line.input {
            session.put(&chat_key, serde_json::to_vec(chat)?).encoding(Encoding::APPLICATION_JSON).await.map_err(zerr)?;
            let who = chat.speaker.as_ref().map(|s| format!("{s}: ")).unwrap_or_default();
            writeln!(out, "{:<4}{who}{}", line.label, chat.text)?;
            let id = chat.id.clone();
            let t = tokio::time::timeout(Duration::from_secs(10), async {
                loop {
                    match tagged.recv().await {
                        Some(t) if Some(&t.id) == id.as_ref() => return Some(t),
                        Some(_) => continue,
                        None => return None,
                    }
                }
            })
            .await
            .ok()
            .flatten()
            .ok_or_else(|| anyhow!("the daemon did not tag {} within 10 s", line.label))?;
            match (&t.utterance, &t.untagged) {
                (Some(u), _) => writeln!(out, "    tagged [{}] {u} (confidence {:.2})", t.act.map_or("?".into(), |a| a.to_string()), t.confidence)?,
                (None, why) => {
                    writeln!(out, "    untagged: {}", why.as_deref().unwrap_or("no reason given"))?;
                    continue;
                }
            }
        } else if let Input::Utterance(message) = &line.input {
            session
                .put(&utterance_key, serde_json::to_vec(message)?)
                .encoding(Encoding::APPLICATION_JSON)
                .await
                .map_err(zerr)?;
            match &line.gloss {
                Some(g) => writeln!(out, "{:<4}{g}\n    {}", line.label, message.utterance)?,
                None => writeln!(out, "{:<4}{}", line.label, message.utterance)?,
            }
        }
        n += 1;
        let reflected = tokio::time::timeout(Duration::from_secs(10), latest.wait_for(|s| s.as_ref().is_some_and(|s| s.utterances >= n))).await;
        match reflected {
            Ok(Ok(s)) => {
                let s = s.clone().expect("waited for a summary");
                writeln!(out, "    best plan after {} ms: {}", put_at.elapsed().as_millis(), plan_line(&s))?;
            }
            _ => {
                while let Ok(e) = errors.try_recv() {
                    writeln!(out, "    rejected ({}): {}", e.reason, e.detail)?;
                }
                bail!("no summary reflected {} within 10 s", line.label);
            }
        }
        if !a.fast {
            tokio::time::sleep(Duration::from_millis(a.pace_ms).saturating_sub(put_at.elapsed())).await;
        }
    }
    while let Ok(e) = errors.try_recv() {
        writeln!(out, "    the daemon rejected an input ({}): {}", e.reason, e.detail)?;
    }

    // Convergence.
    let last_put = Instant::now();
    let settled = tokio::time::timeout(
        Duration::from_secs_f64(a.converge_timeout_s.max(0.0)),
        latest.wait_for(|s| s.as_ref().is_some_and(|s| s.utterances >= n && s.diagnostics.settled())),
    )
    .await
    .map(|r| r.is_ok())
    .unwrap_or(false);
    let summary = latest.borrow().clone().ok_or_else(|| anyhow!("no summary at all"))?;
    let d = &summary.diagnostics;
    let converged = settled && d.converged;
    let rhat = d.rhat.map_or("n/a".to_string(), |r| format!("{r:.3}"));
    let ess = d.ess.map_or("n/a".to_string(), |e| format!("{e:.0}"));
    let talk = talk_started.elapsed().as_secs_f64() - last_put.elapsed().as_secs_f64();
    match (settled, converged) {
        (true, true) => writeln!(out, "\nthe talk ended after {talk:.1} s; the posterior settled {:.1} s later, converged (R-hat {rhat}, ESS {ess})", last_put.elapsed().as_secs_f64())?,
        (true, false) => writeln!(out, "\nthe talk ended after {talk:.1} s; the posterior settled {:.1} s later without converging (R-hat {rhat}, ESS {ess}): committing the best plan found", last_put.elapsed().as_secs_f64())?,
        _ => writeln!(out, "\nthe talk ended; not settled after {:.0} s (R-hat {rhat}, ESS {ess}): committing the best plan so far", a.converge_timeout_s)?,
    }
    if !converged {
        for why in &d.not_converged {
            writeln!(out, "    not converged: {why}")?;
        }
    }
    writeln!(out, "    best plan: {}", plan_line(&summary))?;
    if let Some(q) = questions.borrow().as_ref()
        && let Some(best) = q.questions.first()
    {
        writeln!(out, "    ask the team: {} ({:.2} bits; the posterior says yes with {:.0}%)", best.text, best.gain_bits, 100.0 * best.yes)?;
    }

    // The commit: the best plan, as the operator's one action. If the validator rejects it
    // the operator may still send it (`force`): the simulator runs it as far as it can and
    // reports what it could not do, and the building keeps crews out of uninspected rooms.
    let commit_key = name.key(Topic::Commit);
    let mut request = CommitRequest { id: Some("demo-commit".into()), by: Some("demo operator".into()), plan: None, force: false };
    let committed = loop {
        match commit(session, &commit_key, &request).await? {
            Ok(c) => break c,
            Err(e) if e.reason == "invalid_plan" && !request.force => {
                writeln!(out, "commit refused by the validator: {}", e.detail)?;
                writeln!(out, "    committing it anyway, as an operator may: the simulator will show what cannot be done")?;
                request.force = true;
            }
            Err(e) => bail!("commit refused ({}): {}", e.reason, e.detail),
        }
    };
    writeln!(
        out,
        "committed plan #{} ({} actions, {}): {}",
        committed.seq,
        committed.actions.iter().map(Vec::len).sum::<usize>(),
        committed.source,
        if committed.report.is_valid() { "valid".to_string() } else { committed.report.to_string() }
    )?;
    writeln!(out, "\nthe robots and crews:")?;

    // Execution.
    let report = loop {
        let Some((key, payload)) = tokio::time::timeout(Duration::from_secs(600), sim_events.recv()).await.ok().flatten() else {
            bail!("the simulator went quiet");
        };
        if key.ends_with("/sim/report") {
            break serde_json::from_slice::<SimReport>(&payload).context("the simulator's report does not parse")?;
        }
        let Ok(e) = serde_json::from_slice::<SimEvent>(&payload) else { continue };
        if e.kind == SimEventKind::Arrived {
            continue;
        }
        let detail = if e.detail.is_empty() { String::new() } else { format!("  ({})", e.detail) };
        writeln!(out, "  {:>6.1} s  {:<15} {:<8} {}{detail}", e.time_s, e.agent, e.kind.as_str(), e.action)?;
    };
    writeln!(
        out,
        "\nreport: {:?}, {}/{} actions done, makespan {:.0} s, {} safety violations",
        report.outcome, report.done, report.actions, report.makespan_s, report.violations
    )?;
    writeln!(out, "    goals met: {}/{}", report.goals_met.len(), report.goals_met.len() + report.goals_unmet.len())?;
    if !report.goals_unmet.is_empty() {
        writeln!(out, "    goals unmet: {}", report.goals_unmet.join(" "))?;
    }
    for nd in &report.not_done {
        writeln!(out, "    not done: {} ({})", nd.action, nd.reason)?;
    }
    for ag in &report.agents {
        writeln!(out, "    {:<15} {} actions, {:.0} m, busy {:.0} s, waited {:.0} s", ag.agent, ag.actions_done, ag.distance_m, ag.busy_s, ag.waiting_s)?;
    }
    Ok((committed, report))
}

/// Asks the daemon's `commit` queryable; its refusal comes back as an [`ErrorMessage`].
async fn commit(session: &zenoh::Session, key: &str, request: &CommitRequest) -> Result<Result<CommittedPlan, ErrorMessage>> {
    let replies = session
        .get(key)
        .payload(serde_json::to_vec(request)?)
        .encoding(Encoding::APPLICATION_JSON)
        .timeout(Duration::from_secs(10))
        .await
        .map_err(zerr)?;
    let reply = replies.recv_async().await.map_err(|_| anyhow!("no daemon answered on {key}"))?;
    Ok(match reply.result() {
        Ok(sample) => Ok(serde_json::from_slice(&sample.payload().to_bytes()).context("the committed plan does not parse")?),
        Err(e) => match serde_json::from_slice::<ErrorMessage>(&e.payload().to_bytes()) {
            Ok(m) => Err(m),
            Err(_) => bail!("the daemon refused the commit: {}", e.payload().try_to_string().unwrap_or_default()),
        },
    })
}
