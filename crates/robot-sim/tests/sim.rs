//! The simulator on the rescue mission: valid and invalid plans, the safety rule, the bus,
//! the recording.

use std::path::{Path, PathBuf};
use std::time::Duration;

use mission::Mission;
use protocol::messages::{CommittedPlan, SimEvent, SimEventKind, SimOutcome, SimReport};
use robot_sim::cli::{resolve, simulate};
use robot_sim::sim::SimConfig;

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn mission() -> Mission {
    Mission::load(root().join("missions/rescue")).unwrap()
}

fn run(plan: &str) -> (SimReport, Vec<SimEvent>) {
    run_with(plan, SimConfig::default())
}

fn run_with(plan: &str, config: SimConfig) -> (SimReport, Vec<SimEvent>) {
    let m = mission();
    let steps = resolve(&m, &plan.parse().unwrap()).unwrap();
    let mut events = Vec::new();
    let report = simulate(&m, "rescue", &steps, config, None, None, |e| events.push(e.clone())).unwrap();
    (report, events)
}

const FULL: &str = "({ST(rr,B), ST(br,G)}, {ST(rr,D), ST(br,F), ST(rm,B), ST(mech,G)}, {ST(rr,C), ST(br,E), ST(bm,F), ST(mech,D)}, \
                    {ST(rr,A), ST(br,H), ST(rm,C), ST(mech,E)}, {ST(bm,H), ST(mech,A)})";

#[test]
fn a_valid_plan_meets_every_goal_with_no_violation() {
    let (r, events) = run(FULL);
    assert_eq!(r.outcome, SimOutcome::Finished);
    assert_eq!((r.done, r.actions), (16, 16));
    assert_eq!(r.violations, 0);
    assert!(r.goals_unmet.is_empty(), "{:?}", r.goals_unmet);
    assert_eq!(r.goals_met.len(), 16);
    assert!(r.makespan_s > 30.0 && r.makespan_s < 600.0, "makespan {}", r.makespan_s);
    assert_eq!(events.iter().filter(|e| e.kind == SimEventKind::Done).count(), 16);
    let red = r.agents.iter().find(|a| a.agent == "red_robot").unwrap();
    assert_eq!(red.actions_done, 4);
    assert!(red.distance_m > 10.0);
}

#[test]
fn a_crew_sent_before_the_robot_waits_at_the_door() {
    // The medical crew is sent first (and in the same step): it must wait for the robot.
    for plan in ["({ST(rm,B)}, {ST(rr,B)})", "({ST(rr,B), ST(rm,B)})"] {
        let (r, events) = run(plan);
        assert_eq!(r.violations, 0, "{plan}");
        assert_eq!(r.done, 2, "{plan}: both done in the end: {:?}", r.not_done);
        let waited = events.iter().any(|e| e.kind == SimEventKind::Waiting && e.agent == "red_medic");
        assert!(waited, "{plan}: the crew waited");
        let inspected = events.iter().position(|e| e.kind == SimEventKind::Done && e.agent == "red_robot").unwrap();
        let entered = events.iter().position(|e| e.kind == SimEventKind::Arrived && e.agent == "red_medic" && e.detail.starts_with("in room")).unwrap();
        assert!(inspected < entered, "{plan}: the crew went in only after the inspection");
        let medic = r.agents.iter().find(|a| a.agent == "red_medic").unwrap();
        assert!(medic.waiting_s > 1.0, "{plan}: waited {} s", medic.waiting_s);
    }
}

#[test]
fn a_plan_with_an_unmet_goal_says_which() {
    let partial = FULL.replace("ST(bm,H), ", "");
    assert_ne!(partial, FULL);
    let (r, _) = run(&partial);
    assert_eq!(r.outcome, SimOutcome::Finished);
    assert_eq!(r.goals_unmet, ["(assessed h)"]);
    assert_eq!(r.violations, 0);
}

#[test]
fn a_crew_the_plan_sends_into_a_room_no_robot_inspects_is_blocked() {
    // Under the full domain the crew's condition (inspected b) can never hold: blocked.
    let (r, events) = run("({ST(rm,B)})");
    assert_eq!(r.outcome, SimOutcome::Finished);
    let b = events.iter().find(|e| e.kind == SimEventKind::Blocked).unwrap();
    assert!(b.detail.contains("(inspected b) is false and no remaining action makes it true"), "{}", b.detail);
}

#[test]
fn a_plan_that_cannot_proceed_is_a_deadlock_within_bounded_time() {
    // PDDL-2 has no inspect-before-enter rule, so its plan sends the crew in; the building
    // still will not let it in, and nothing will inspect the room.
    let config = SimConfig { condition: Some("pddl-2".into()), ..SimConfig::default() };
    let (r, _) = run_with("({ST(rm,B)}, {ST(rm,C)})", config);
    assert_eq!(r.outcome, SimOutcome::Deadlock);
    assert!(r.sim_seconds < 120.0, "detected after {} s", r.sim_seconds);
    assert_eq!(r.violations, 0);
    assert!(r.not_done.iter().any(|n| n.action == "(sendto-medic red_medic b)" && n.reason.contains("no remaining action inspects")), "{:?}", r.not_done);
}

#[test]
fn an_action_that_can_never_run_is_reported_blocked() {
    // No patient in A: the medic cannot assess anything there, whatever happens.
    let (r, events) = run("({ST(rr,A)}, {ST(rm,A)})");
    assert_eq!(r.outcome, SimOutcome::Finished);
    let blocked = events.iter().find(|e| e.kind == SimEventKind::Blocked).unwrap();
    assert_eq!(blocked.action, "(sendto-medic red_medic a)");
    assert!(blocked.detail.contains("(has-patient a) is false"), "{}", blocked.detail);
    assert_eq!(r.not_done.len(), 1);
}

#[test]
fn runs_are_deterministic_and_faster_than_real_time() {
    let (a, ea) = run(FULL);
    let (b, eb) = run(FULL);
    assert_eq!(ea, eb, "the same events at the same simulated times");
    assert_eq!((a.makespan_s, a.violations), (b.makespan_s, b.violations));
    assert!(a.real_time_factor > 10.0, "real-time factor {}", a.real_time_factor);
}

#[test]
fn the_recording_has_the_scene_on_the_simulation_timeline() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sim.rrd");
    let m = mission();
    let steps = resolve(&m, &"({ST(rr,B)}, {ST(rm,B)})".parse().unwrap()).unwrap();
    let sinks = recording::RerunSinks { save: Some(path.clone()), ..Default::default() };
    let rec = recording::open(&sinks).unwrap().stream;
    simulate(&m, "rescue", &steps, SimConfig::default(), Some(rec), None, |_| {}).unwrap();
    use recording::rerun::external::re_log_encoding::DecoderApp;
    use recording::rerun::log::{Chunk, LogMsg};
    let mut seen: std::collections::BTreeMap<String, std::collections::BTreeSet<String>> = Default::default();
    let mut it = DecoderApp::decode_eager(std::io::BufReader::new(std::fs::File::open(&path).unwrap())).unwrap();
    for msg in &mut it {
        if let LogMsg::ArrowMsg(_, arrow) = msg.unwrap() {
            let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
            seen.entry(chunk.entity_path().to_string()).or_default().extend(chunk.timelines().keys().map(|t| t.as_str().to_string()));
        }
    }
    assert!(!it.rrd_manifests().unwrap().is_empty(), "footer written");
    assert!(seen.contains_key("/missions/rescue/sim/walls"), "{:?}", seen.keys());
    for e in ["rooms", "agents", "trails", "events", "report"] {
        let tl = seen.get(&format!("/missions/rescue/sim/{e}")).unwrap_or_else(|| panic!("no {e}: {:?}", seen.keys()));
        assert!(tl.contains("sim_time"), "{e}: {tl:?}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_plan_over_zenoh_gives_events_and_a_report() {
    let endpoint = format!("tcp/127.0.0.1:{}", bus::free_loopback_port());
    // The test's own session is the listening peer; the simulator connects to it.
    let s = bus::open(&bus::BusConfig::peer_listening(&endpoint)).await.unwrap();
    let (tx, rx) = std::sync::mpsc::channel::<(String, Vec<u8>)>();
    let _sub = s
        .declare_subscriber("huddle/zulu/sim/**")
        .callback(move |sample| {
            let _ = tx.send((sample.key_expr().as_str().to_string(), sample.payload().to_bytes().into_owned()));
        })
        .await
        .unwrap();
    let cli = <robot_sim::cli::Cli as clap::Parser>::parse_from([
        "robot-sim", "run", "--zenoh", "--name", "zulu", "--json", "--no-state",
        "--mission", root().join("missions/rescue").to_str().unwrap(),
        "--connect", &endpoint,
    ]);
    let sim = tokio::spawn(async move {
        let mut out = Vec::new();
        robot_sim::cli::run(cli, std::future::pending(), &mut out).await.map(|_| out)
    });
    tokio::time::sleep(Duration::from_millis(1500)).await;
    let m = mission();
    let plan: protocol::Plan = "({ST(rr,B)}, {ST(rm,B)})".parse().unwrap();
    let steps = resolve(&m, &plan).unwrap();
    let committed = CommittedPlan {
        mission: "zulu".into(),
        seq: 7,
        id: None,
        by: Some("test".into()),
        source: protocol::messages::PlanSource::Operator,
        actions: steps.iter().map(|s| s.iter().map(ToString::to_string).collect()).collect(),
        plan,
        report: m.task().ground().validate_steps(&validator::StepPlan { steps: steps.clone() }),
        utterances: 0,
        committed_at_unix_ms: 0,
    };
    s.put("huddle/zulu/committed", serde_json::to_vec(&committed).unwrap()).await.unwrap();
    let out = tokio::time::timeout(Duration::from_secs(60), sim).await.expect("the simulator finishes").unwrap().unwrap();
    let printed: SimReport = serde_json::from_slice(&out).unwrap();
    assert_eq!(printed.plan_seq, Some(7));
    tokio::time::sleep(Duration::from_millis(300)).await;
    let got: Vec<(String, Vec<u8>)> = rx.try_iter().collect();
    let keys: Vec<&str> = got.iter().map(|(k, _)| k.as_str()).collect();
    for k in ["huddle/zulu/sim/started", "huddle/zulu/sim/arrived", "huddle/zulu/sim/done", "huddle/zulu/sim/report"] {
        assert!(keys.contains(&k), "no {k} in {keys:?}");
    }
    let (_, report) = got.iter().find(|(k, _)| k == "huddle/zulu/sim/report").unwrap();
    let report: SimReport = serde_json::from_slice(report).unwrap();
    assert_eq!((report.done, report.violations, report.plan_seq), (2, 0, Some(7)));
    let done: Vec<SimEvent> = got.iter().filter(|(k, _)| k.ends_with("/done")).map(|(_, p)| serde_json::from_slice(p).unwrap()).collect();
    assert_eq!(done.len(), 2);
    s.close().await.unwrap();
}
