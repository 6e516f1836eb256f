//! The whole system end to end.
//!
//! - The daemon and the simulator as separate processes (the real binaries) that talk only
//!   over Zenoh on loopback: a dialogue goes in, the inferred plan is committed, the simulator
//!   achieves every goal with zero safety violations, and both recordings pass `rerun rrd verify`.
//! - `huddle demo`, the README's main command: one recording holding the talk, the posterior,
//!   the commit and the execution, verified by the `rerun` CLI.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use huddle_tests::{Proc, rescue_dir, rrd_entities, verify_rrd};
use protocol::messages::{CommitRequest, CommittedPlan, PosteriorSummary, SimOutcome, SimReport};

fn zenoh_err(e: zenoh::Error) -> String {
    format!("zenoh: {e}")
}

/// Waits until a liveliness token under `key` is alive.
async fn wait_alive(s: &zenoh::Session, key: &str) {
    let end = Instant::now() + Duration::from_secs(30);
    loop {
        let replies = s.liveliness().get(key).timeout(Duration::from_millis(500)).await.map_err(zenoh_err).unwrap();
        if replies.recv_async().await.is_ok() {
            return;
        }
        assert!(Instant::now() < end, "nothing came alive on {key}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

fn inferd(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_e2e-inferd"));
    c.args(args).env("RERUN_ANALYTICS", "0");
    c
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn daemon_and_simulator_processes_carry_a_dialogue_over_zenoh_to_robots_that_meet_every_goal() {
    let dir = tempfile::tempdir().unwrap();
    let endpoint = format!("tcp/127.0.0.1:{}", bus::free_loopback_port());
    let (daemon_rrd, sim_rrd) = (dir.path().join("daemon.rrd"), dir.path().join("sim.rrd"));
    let mission = rescue_dir();
    let mission = mission.to_str().unwrap();
    let journal = dir.path().join("journal");

    let mut daemon = Proc(
        inferd(&["run", "--listen", &endpoint, "--mission", mission, "--missions-root", dir.path().to_str().unwrap()])
            .args(["--journal", journal.to_str().unwrap(), "--save", daemon_rrd.to_str().unwrap(), "--threads", "2"])
            .stdout(Stdio::null())
            .spawn()
            .expect("start inferd"),
    );
    let mut sim = Proc(
        Command::new(env!("CARGO_BIN_EXE_e2e-robot-sim"))
            .args(["run", "--mission", mission, "--zenoh", "--connect", &endpoint, "--name", "field-1", "--json"])
            .args(["--save", sim_rrd.to_str().unwrap(), "--state", dir.path().join("sim-state.json").to_str().unwrap()])
            .env("RERUN_ANALYTICS", "0")
            .stdout(Stdio::piped())
            .spawn()
            .expect("start robot-sim"),
    );

    // The operator: a third party on the bus.
    let s = bus::open(&bus::BusConfig::peer_connecting(&endpoint)).await.unwrap();
    let (summaries_tx, summaries) = std::sync::mpsc::channel::<PosteriorSummary>();
    let _posterior = s
        .declare_subscriber("huddle/field-1/posterior")
        .callback(move |x| {
            if let Ok(v) = serde_json::from_slice(&x.payload().to_bytes()) {
                let _ = summaries_tx.send(v);
            }
        })
        .await
        .unwrap();
    let (reports_tx, reports) = std::sync::mpsc::channel::<SimReport>();
    let _report = s
        .declare_subscriber("huddle/field-1/sim/report")
        .callback(move |x| {
            if let Ok(v) = serde_json::from_slice(&x.payload().to_bytes()) {
                let _ = reports_tx.send(v);
            }
        })
        .await
        .unwrap();
    wait_alive(&s, "huddle/@daemons/inferd/*").await;
    wait_alive(&s, "huddle/@daemons/robot-sim/field-1/*").await;

    // The talk, as plain notation text (the form a tagging tool would most simply send).
    let text = std::fs::read_to_string(rescue_dir().join("dialogues/walkthrough.dialogue")).unwrap();
    let dialogue: protocol::Dialogue = text.parse().unwrap();
    for line in dialogue.lines() {
        s.put("huddle/field-1/utterance", line.utterance.to_string()).await.unwrap();
        tokio::time::sleep(Duration::from_millis(150)).await;
    }
    let n = dialogue.len();
    let end = Instant::now() + Duration::from_secs(60);
    let converged = loop {
        if let Ok(x) = summaries.recv_timeout(Duration::from_millis(200))
            && x.utterances == n && x.diagnostics.settled() {
                break x;
            }
        assert!(Instant::now() < end, "no settled summary of all {n} utterances within 60 s");
    };
    assert!(converged.validation.as_ref().is_some_and(|v| v.is_valid()), "the best plan is valid: {:?}", converged.validation);

    // The commit, as the operator's one action.
    let request = CommitRequest { id: Some("e2e".into()), by: Some("operator".into()), ..Default::default() };
    let replies = s.get("huddle/field-1/commit").payload(serde_json::to_vec(&request).unwrap()).timeout(Duration::from_secs(10)).await.unwrap();
    let reply = replies.recv_async().await.expect("the daemon answers the commit");
    let committed: CommittedPlan = match reply.result() {
        Ok(sample) => serde_json::from_slice(&sample.payload().to_bytes()).unwrap(),
        Err(e) => panic!("commit refused: {}", e.payload().try_to_string().unwrap()),
    };
    assert!(committed.report.is_valid(), "{}", committed.report);
    assert_eq!(committed.utterances, n);
    assert_eq!(committed.actions.iter().map(Vec::len).sum::<usize>(), 16, "every room, patient and valve: {}", committed.plan);

    // The robots: the report on the bus, and the same on the simulator's stdout.
    let report = reports.recv_timeout(Duration::from_secs(120)).expect("a simulation report");
    assert_eq!(report.plan_seq, Some(committed.seq));
    assert_eq!(report.outcome, SimOutcome::Finished, "{report:?}");
    assert_eq!(report.violations, 0, "no crew ever overlapped an uninspected room");
    assert!(report.goals_unmet.is_empty(), "unmet: {:?}", report.goals_unmet);
    assert_eq!(report.done, report.actions);
    assert!(report.makespan_s > 0.0);

    let status = sim.0.wait().unwrap();
    assert!(status.success(), "robot-sim exits 0 after its one plan");
    let stdout = BufReader::new(sim.0.stdout.take().unwrap());
    let printed: Vec<String> = stdout.lines().map(Result::unwrap).collect();
    let printed: SimReport = serde_json::from_str(printed.last().expect("a JSON report line")).unwrap();
    assert_eq!(printed, report, "--json prints the report it published");

    daemon.signal("TERM");
    assert!(daemon.0.wait().unwrap().success(), "inferd exits 0 on SIGTERM");
    s.close().await.unwrap();

    for rrd in [&daemon_rrd, &sim_rrd] {
        verify_rrd(rrd);
    }
    let daemon_entities = rrd_entities(&daemon_rrd);
    for e in ["/missions/field-1/dialogue", "/missions/field-1/trace/rhat", "/missions/field-1/committed_text"] {
        assert!(daemon_entities.contains(e), "{e} in the daemon's recording: {daemon_entities:?}");
    }
    let sim_entities = rrd_entities(&sim_rrd);
    for e in ["/missions/field-1/sim/agents", "/missions/field-1/sim/rooms", "/missions/field-1/sim/report"] {
        assert!(sim_entities.contains(e), "{e} in the simulator's recording: {sim_entities:?}");
    }
}

/// Runs `huddle demo --fast` in `cwd` and returns its account.
fn demo(cwd: &Path, args: &[&str]) -> String {
    let mission = rescue_dir();
    let out = Command::new(env!("CARGO_BIN_EXE_e2e-huddle"))
        .args(["demo", "--fast", "--mission", mission.to_str().unwrap()])
        .args(args)
        .env("RERUN_ANALYTICS", "0")
        .current_dir(cwd)
        .output()
        .expect("run huddle demo");
    let account = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(out.status.success(), "huddle demo {args:?} failed:\n{account}\n{}", String::from_utf8_lossy(&out.stderr));
    account
}

#[test]
fn the_demo_records_talk_posterior_commit_and_execution_in_one_verified_recording() {
    let dir = tempfile::tempdir().unwrap();
    let account = demo(dir.path(), &["--session", "corpus"]);
    let rrd = dir.path().join("huddle-demo.rrd");
    assert!(account.contains("committed plan #1"), "{account}");
    assert!(account.contains(" 0 safety violations"), "{account}");
    assert!(account.lines().any(|l| l.starts_with("U1 ")), "the account shows each utterance:\n{account}");
    assert!(account.contains("replay the recording:  rerun huddle-demo.rrd"), "{account}");
    verify_rrd(&rrd);
    let entities = rrd_entities(&rrd);
    for e in [
        "/missions/rescue/dialogue",
        "/missions/rescue/trace/log_posterior",
        "/missions/rescue/step_marginal/cells",
        "/missions/rescue/inclusion/bars",
        "/missions/rescue/plan/actions",
        "/missions/rescue/committed/actions",
        "/missions/rescue/sim/agents",
        "/missions/rescue/sim/report",
    ] {
        assert!(entities.contains(e), "{e} in the demo's recording: {entities:?}");
    }
}

#[test]
fn the_demo_on_table_1_commits_the_excerpts_plan_and_the_simulator_names_the_goals_it_leaves() {
    // The excerpt discusses only the robots and one crew: no plan over its predicates meets
    // the mission's goals, so the validator refuses the commit, the operator forces it, and the
    // simulator runs it safely and names what is left undone.
    let dir = tempfile::tempdir().unwrap();
    let account = demo(dir.path(), &["--session", "table1", "--save", "t1.rrd"]);
    assert!(account.contains("\"Oops I meant (B, D, C, A) for Red.\""), "the excerpt's English is shown:\n{account}");
    assert!(account.contains("commit refused by the validator"), "{account}");
    assert!(account.contains(" 0 safety violations"), "{account}");
    assert!(account.contains("goals unmet:") && account.contains("(fixed a)"), "{account}");
    verify_rrd(&dir.path().join("t1.rrd"));
}
