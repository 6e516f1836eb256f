//! Deployment behind a real `zenohd` 1.10 router with huddle's hardened configuration
//! (`deploy/zenohd-acl.json5`): two daemons split the missions between them, the simulator
//! executes one mission's committed plan, and every party is an authenticated client.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use huddle_tests::{Proc, rescue_dir, root, zenohd};
use protocol::messages::{CommittedPlan, PosteriorSummary, SimOutcome, SimReport};

fn client(endpoint: &str, user: &str, password: &str) -> bus::BusConfig {
    let mut b = bus::BusConfig::client_of(endpoint);
    b.user = Some((user.into(), password.into()));
    b
}

fn daemon(endpoint: &str, journal: &Path, missions: &str) -> Proc {
    Proc(
        Command::new(env!("CARGO_BIN_EXE_e2e-inferd"))
            .args(["run", "--mode", "client", "--connect", endpoint, "--user", "inferd:inferd-secret", "--missions", missions])
            .args(["--journal", journal.to_str().unwrap(), "--mission", rescue_dir().to_str().unwrap(), "--threads", "1"])
            .stdout(Stdio::null())
            .spawn()
            .expect("start inferd"),
    )
}

async fn alive(s: &zenoh::Session, key: &str, n: usize) {
    let end = Instant::now() + Duration::from_secs(30);
    loop {
        let replies = s.liveliness().get(key).timeout(Duration::from_millis(500)).await.unwrap();
        let mut seen = 0;
        while replies.recv_async().await.is_ok() {
            seen += 1;
        }
        if seen >= n {
            return;
        }
        assert!(Instant::now() < end, "{n} tokens on {key} never came up ({seen})");
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
}

/// Every reply to a query on `key`, parsed.
async fn ask(s: &zenoh::Session, key: &str) -> Vec<PosteriorSummary> {
    let replies = s.get(key).timeout(Duration::from_secs(2)).await.unwrap();
    let mut out = Vec::new();
    while let Ok(r) = replies.recv_async().await {
        if let Ok(x) = r.result() {
            out.push(serde_json::from_slice(&x.payload().to_bytes()).unwrap());
        }
    }
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_daemons_split_the_missions_and_the_simulator_runs_one_all_behind_zenohd() {
    let dir = tempfile::tempdir().unwrap();
    let users = dir.path().join("users.txt");
    std::fs::write(&users, "operator:op-secret\ninferd:inferd-secret\nrobot:robot-secret\ntagger:tagger-secret\n").unwrap();
    let port = bus::free_loopback_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let _router = Proc(
        Command::new(zenohd())
            .arg("-c")
            .arg(root().join("deploy/zenohd-acl.json5"))
            .arg("--no-multicast-scouting")
            .arg(format!("--cfg=listen/endpoints:[\"{endpoint}\"]"))
            .arg(format!("--cfg=transport/auth/usrpwd/dictionary_file:{}", serde_json::to_string(users.to_str().unwrap()).unwrap()))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start zenohd"),
    );
    // The router is up when a client can join it.
    let end = Instant::now() + Duration::from_secs(20);
    let operator = loop {
        match bus::open(&client(&endpoint, "operator", "op-secret")).await {
            Ok(s) => break s,
            Err(e) => {
                assert!(Instant::now() < end, "zenohd never accepted a client: {e}");
                tokio::time::sleep(Duration::from_millis(200)).await;
            }
        }
    };
    let tagger = bus::open(&client(&endpoint, "tagger", "tagger-secret")).await.unwrap();

    let a = daemon(&endpoint, &dir.path().join("journal-a"), "huddle/alpha-$*");
    let b = daemon(&endpoint, &dir.path().join("journal-b"), "huddle/bravo-$*");
    let mut sim = Proc(
        Command::new(env!("CARGO_BIN_EXE_e2e-robot-sim"))
            .args(["run", "--mission", rescue_dir().to_str().unwrap(), "--zenoh", "--name", "alpha-1", "--json"])
            .args(["--mode", "client", "--connect", &endpoint, "--user", "robot:robot-secret"])
            .args(["--state", dir.path().join("sim-state.json").to_str().unwrap()])
            .stdout(Stdio::piped())
            .spawn()
            .expect("start robot-sim"),
    );
    alive(&operator, "huddle/@daemons/inferd/*", 2).await;
    alive(&operator, "huddle/@daemons/robot-sim/alpha-1/*", 1).await;

    let (reports_tx, reports) = std::sync::mpsc::channel::<SimReport>();
    let _r = operator
        .declare_subscriber("huddle/alpha-1/sim/report")
        .callback(move |x| {
            if let Ok(v) = serde_json::from_slice(&x.payload().to_bytes()) {
                let _ = reports_tx.send(v);
            }
        })
        .await
        .unwrap();

    // Two conversations, one per daemon.
    let walkthrough: protocol::Dialogue = std::fs::read_to_string(rescue_dir().join("dialogues/walkthrough.dialogue")).unwrap().parse().unwrap();
    let table1: protocol::Dialogue = std::fs::read_to_string(rescue_dir().join("dialogues/table1.dialogue")).unwrap().parse().unwrap();
    for (i, u) in walkthrough.utterances().enumerate() {
        tagger.put("huddle/alpha-1/utterance", serde_json::json!({ "id": format!("a{i}"), "utterance": u }).to_string()).await.unwrap();
    }
    for (i, u) in table1.utterances().enumerate() {
        tagger.put("huddle/bravo-1/utterance", serde_json::json!({ "id": format!("b{i}"), "utterance": u }).to_string()).await.unwrap();
    }
    let end = Instant::now() + Duration::from_secs(60);
    loop {
        let alpha = ask(&operator, "huddle/alpha-1/plan").await;
        let bravo = ask(&operator, "huddle/bravo-1/plan").await;
        assert!(alpha.len() <= 1 && bravo.len() <= 1, "one daemon answers for each mission");
        let done = |v: &[PosteriorSummary], n: usize| v.first().is_some_and(|x| x.utterances == n && x.diagnostics.settled());
        if done(&alpha, walkthrough.len()) && done(&bravo, table1.len()) {
            break;
        }
        assert!(Instant::now() < end, "the two missions did not converge: {:?} {:?}", alpha.first().map(|x| x.utterances), bravo.first().map(|x| x.utterances));
        tokio::time::sleep(Duration::from_millis(300)).await;
    }
    // Each daemon journalled only its own missions.
    let files = |d: &str| -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir.path().join(d)).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        v.sort();
        v
    };
    assert_eq!(files("journal-a"), ["alpha-1.journal"]);
    assert_eq!(files("journal-b"), ["bravo-1.journal"]);

    // The operator commits alpha-1; the robots carry it out.
    let replies = operator.get("huddle/alpha-1/commit").payload(r#"{"id":"go","by":"operator"}"#).timeout(Duration::from_secs(10)).await.unwrap();
    let committed: CommittedPlan = serde_json::from_slice(&replies.recv_async().await.unwrap().result().expect("committed").payload().to_bytes()).unwrap();
    assert!(committed.report.is_valid(), "{}", committed.report);
    let report = reports.recv_timeout(Duration::from_secs(120)).expect("the simulator's report, through the router");
    assert_eq!(report.outcome, SimOutcome::Finished);
    assert_eq!(report.violations, 0);
    assert!(report.goals_unmet.is_empty(), "{:?}", report.goals_unmet);
    assert!(sim.0.wait().unwrap().success());

    operator.close().await.unwrap();
    tagger.close().await.unwrap();
    for d in [a, b] {
        d.signal("TERM");
        let mut d = d;
        assert!(d.0.wait().unwrap().success());
    }
}
