//! The simulator killed in the middle of executing a plan, and started again on its state
//! file: it resumes the run, redoes no finished action, and still meets every goal safely; a
//! dashboard that joins after the run gets the run's report.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use mission::Mission;
use protocol::messages::{CommittedPlan, SimEvent, SimEventKind, SimOutcome, SimReport};
use robot_sim::cli::resolve;
use robot_sim::serve::RunState;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

struct Proc(Child);

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn simulator(endpoint: &str, state: &Path, extra: &[&str]) -> Proc {
    Proc(
        Command::new(env!("CARGO_BIN_EXE_robot-sim"))
            .args(["run", "--zenoh", "--name", "romeo", "--connect", endpoint, "--state", state.to_str().unwrap()])
            .args(["--mission", root().join("missions/rescue").to_str().unwrap()])
            .args(extra)
            .stdout(Stdio::null())
            .spawn()
            .expect("start robot-sim"),
    )
}

async fn alive(s: &zenoh::Session) {
    let end = Instant::now() + Duration::from_secs(30);
    loop {
        let replies = s.liveliness().get("huddle/@daemons/robot-sim/romeo/*").timeout(Duration::from_millis(500)).await.unwrap();
        if replies.recv_async().await.is_ok() {
            return;
        }
        assert!(Instant::now() < end, "the simulator never came up");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn killed_mid_plan_it_resumes_from_its_state_file_and_finishes_the_plan_safely() {
    let dir = tempfile::tempdir().unwrap();
    let state = dir.path().join("romeo.json");
    let endpoint = format!("tcp/127.0.0.1:{}", bus::free_loopback_port());
    let s = bus::open(&bus::BusConfig::peer_listening(&endpoint)).await.unwrap();
    let (tx, rx) = std::sync::mpsc::channel::<(String, Vec<u8>)>();
    let _sub = s
        .declare_subscriber("huddle/romeo/sim/**")
        .callback(move |x| {
            let _ = tx.send((x.key_expr().as_str().to_string(), x.payload().to_bytes().into_owned()));
        })
        .await
        .unwrap();

    // Paced, so that it can be killed part-way.
    let sim = simulator(&endpoint, &state, &["--realtime", "--speedup", "25"]);
    alive(&s).await;
    let m = Mission::load(root().join("missions/rescue")).unwrap();
    let plan: protocol::Plan = std::fs::read_to_string(root().join("missions/rescue/plans/full.plan")).unwrap().trim().parse().unwrap();
    let steps = resolve(&m, &plan).unwrap();
    let total: usize = steps.iter().map(Vec::len).sum();
    let committed = CommittedPlan {
        mission: "romeo".into(),
        seq: 3,
        id: None,
        by: Some("test".into()),
        source: protocol::messages::PlanSource::Operator,
        actions: steps.iter().map(|s| s.iter().map(ToString::to_string).collect()).collect(),
        plan,
        report: m.task().ground().validate_steps(&validator::StepPlan { steps: steps.clone() }),
        utterances: 0,
        committed_at_unix_ms: 0,
    };
    s.put("huddle/romeo/committed", serde_json::to_vec(&committed).unwrap()).await.unwrap();
    let end = Instant::now() + Duration::from_secs(60);
    let mut done_before = 0;
    while done_before < 5 {
        let (k, _) = rx.recv_timeout(end.saturating_duration_since(Instant::now())).expect("the first five actions");
        done_before += usize::from(k.ends_with("/done"));
    }
    let mut sim = sim;
    sim.0.kill().unwrap();
    sim.0.wait().unwrap();
    drop(sim);
    tokio::time::sleep(Duration::from_millis(200)).await;
    let _ = rx.try_iter().count();

    let saved = RunState::load(&state).unwrap().expect("a state file");
    assert!(!saved.finished);
    assert!(saved.done.len() >= 5 && saved.done.len() < total, "killed part-way: {} of {total} done", saved.done.len());
    assert_eq!(saved.committed.seq, 3);

    // Started again on the same state file, with nothing new committed (and kept running
    // after the run, for the late joiner below).
    let _sim = simulator(&endpoint, &state, &["--keep"]);
    let end = Instant::now() + Duration::from_secs(60);
    let mut after: Vec<SimEvent> = Vec::new();
    let report = loop {
        let (k, p) = rx.recv_timeout(end.saturating_duration_since(Instant::now())).expect("the resumed run's report");
        if k.ends_with("/report") {
            break serde_json::from_slice::<SimReport>(&p).unwrap();
        }
        after.push(serde_json::from_slice(&p).unwrap());
    };
    let resumed = after.first().expect("events after the restart");
    assert_eq!(resumed.kind, SimEventKind::Resumed, "the first event says it resumed: {resumed:?}");
    assert!(resumed.detail.contains(&format!("{} of {total} actions done", saved.done.len())), "{}", resumed.detail);
    let redone: Vec<&SimEvent> = after.iter().filter(|e| e.kind == SimEventKind::Done).collect();
    assert_eq!(redone.len(), total - saved.done.len(), "no finished action is done again");
    assert!(redone.iter().all(|e| e.time_s >= saved.time_s), "the clock goes on from where it stopped");
    assert_eq!(report.outcome, SimOutcome::Finished);
    assert_eq!(report.plan_seq, Some(3));
    assert_eq!(report.done, total);
    assert_eq!(report.violations, 0);
    assert!(report.goals_unmet.is_empty(), "{:?}", report.goals_unmet);
    assert_eq!(report.resumed_at_s, Some(saved.time_s));
    assert!(RunState::load(&state).unwrap().unwrap().finished);

    // A dashboard that joins after the run gets its report at once: the report holds state.
    let late = bus::open(&bus::BusConfig::peer_connecting(&endpoint)).await.unwrap();
    let reports = bus::state::subscriber(&late, "huddle/romeo/sim/report".into()).await.unwrap();
    let got = tokio::time::timeout(Duration::from_secs(10), reports.recv_async()).await.expect("the report, to a late joiner").unwrap();
    assert_eq!(serde_json::from_slice::<SimReport>(&got.payload().to_bytes()).unwrap(), report);
    drop(reports);
    late.close().await.unwrap();
    s.close().await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_state_file_it_cannot_read_is_set_aside_not_run() {
    let dir = tempfile::tempdir().unwrap();
    let state = dir.path().join("romeo.json");
    std::fs::write(&state, "{\"committed\": 12").unwrap();
    let endpoint = format!("tcp/127.0.0.1:{}", bus::free_loopback_port());
    let s = bus::open(&bus::BusConfig::peer_listening(&endpoint)).await.unwrap();
    let _sim = simulator(&endpoint, &state, &[]);
    alive(&s).await;
    let aside = dir.path().join("romeo.unreadable");
    let end = Instant::now() + Duration::from_secs(10);
    while !aside.exists() {
        assert!(Instant::now() < end, "the unreadable state file was not set aside");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    assert!(!state.exists());
    assert_eq!(std::fs::read_to_string(&aside).unwrap(), "{\"committed\": 12");
    s.close().await.unwrap();
}
