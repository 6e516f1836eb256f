//! Faults, with the daemon as a real process: a torn journal record after a crash, the link to
//! the router dropping and coming back, and a router that refuses an unauthorised commit.

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::{Proc, open_router, query_until, root, summaries, wait};
use protocol::messages::CommittedPlan;

fn inferd(journal: &Path, bus_args: &[&str]) -> Proc {
    Proc(
        Command::new(env!("CARGO_BIN_EXE_inferd"))
            .args(["run", "--journal", journal.to_str().unwrap(), "--mission", root().join("missions/rescue").to_str().unwrap()])
            .args(bus_args)
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start inferd"),
    )
}

fn utterance(i: usize) -> String {
    let rooms = ["A", "B", "C", "D", "E", "F", "G", "H"];
    serde_json::json!({ "id": format!("u{i}"), "utterance": [[format!("ST(rr,{})", rooms[i % 8])]] }).to_string()
}

/// Waits for the daemon's liveliness token.
async fn wait_alive(s: &zenoh::Session) {
    let end = Instant::now() + Duration::from_secs(30);
    loop {
        let replies = s.liveliness().get("huddle/@daemons/inferd/*").timeout(Duration::from_millis(500)).await.unwrap();
        if replies.recv_async().await.is_ok() {
            return;
        }
        assert!(Instant::now() < end, "the daemon never came up");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

fn journal_ids(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .filter_map(|l| l.split_once(' ').and_then(|(_, j)| serde_json::from_str::<serde_json::Value>(j).ok()))
        .filter_map(|v| v["id"].as_str().map(str::to_string))
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_record_torn_by_a_crash_is_dropped_on_restart_and_nothing_before_it_is_lost() {
    let journal = tempfile::tempdir().unwrap();
    let endpoint = format!("tcp/127.0.0.1:{}", bus::free_loopback_port());
    let daemon = inferd(journal.path(), &["--listen", &endpoint]);
    tokio::time::sleep(Duration::from_millis(800)).await;
    let s = bus::open(&bus::BusConfig::peer_connecting(&endpoint)).await.unwrap();
    let (rx, _sub) = summaries(&s, "huddle/tango/posterior").await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    for i in 0..4 {
        s.put("huddle/tango/utterance", utterance(i)).await.unwrap();
    }
    wait(&rx, 20, "four utterances", |x| x.utterances == 4);
    daemon.signal("-KILL");
    drop(daemon);

    // What a SIGKILL in the middle of writing the last record leaves: half a line.
    let path = journal.path().join("tango.journal");
    let bytes = std::fs::read(&path).unwrap();
    let last_start = bytes[..bytes.len() - 1].iter().rposition(|&b| b == b'\n').unwrap() + 1;
    let torn = last_start + (bytes.len() - last_start) / 2;
    std::fs::write(&path, &bytes[..torn]).unwrap();

    let daemon = inferd(journal.path(), &["--listen", &endpoint]);
    let resumed = query_until(&s, "tango", 30, |x| x.utterances > 0).await;
    assert_eq!(resumed.utterances, 3, "the three intact records, and not the torn fourth");
    assert_eq!(journal_ids(&path), ["u0", "u1", "u2"], "the torn tail was cut off the file");
    // The sender never saw u3 reflected; it sends it again, and everything once more for luck.
    for i in 0..5 {
        s.put("huddle/tango/utterance", utterance(i)).await.unwrap();
    }
    query_until(&s, "tango", 30, |x| x.utterances == 5).await;
    assert_eq!(journal_ids(&path), ["u0", "u1", "u2", "u3", "u4"]);
    s.close().await.unwrap();
    let stderr = daemon.stop();
    assert!(stderr.contains("tango: dropped a torn last journal record"), "the drop is reported: {stderr}");
}

async fn router(port: u16, acl: Option<&Path>) -> zenoh::Session {
    let mut b = bus::BusConfig::router_listening(&format!("tcp/127.0.0.1:{port}"));
    let config = match acl {
        Some(users) => {
            b.file = Some(root().join("deploy/zenohd-acl.json5"));
            let mut c = bus::zenoh_config(&b).unwrap();
            c.insert_json5("transport/auth/usrpwd/dictionary_file", &serde_json::to_string(users.to_str().unwrap()).unwrap()).unwrap();
            c
        }
        None => bus::zenoh_config(&b).unwrap(),
    };
    open_router(config).await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_link_to_the_router_drops_and_comes_back_and_nothing_is_lost_or_applied_twice() {
    let journal = tempfile::tempdir().unwrap();
    let port = bus::free_loopback_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let r = router(port, None).await;
    let daemon = inferd(journal.path(), &["--mode", "client", "--connect", &endpoint]);
    let s = bus::open(&bus::BusConfig::client_of(&endpoint)).await.unwrap();
    let (rx, _sub) = summaries(&s, "huddle/lima/posterior").await;
    wait_alive(&s).await;
    for i in 0..3 {
        s.put("huddle/lima/utterance", utterance(i)).await.unwrap();
    }
    wait(&rx, 20, "three utterances", |x| x.utterances == 3);

    // The router goes away, and with it every link.
    r.close().await.unwrap();
    tokio::time::sleep(Duration::from_secs(2)).await;
    let r = router(port, None).await;
    let back = Instant::now();
    // The clients reconnect on their own; the subscriber on the daemon's side resumes. The
    // sender, unsure what got through, replays everything with the same ids, plus two more.
    let end = Instant::now() + Duration::from_secs(60);
    let last = loop {
        for i in 0..5 {
            let _ = s.put("huddle/lima/utterance", utterance(i)).await;
        }
        if let Ok(x) = rx.recv_timeout(Duration::from_millis(500)) {
            if x.utterances == 5 {
                break x;
            }
        }
        assert!(Instant::now() < end, "the daemon never took utterances again after the router came back");
    };
    eprintln!("reconnected and reflected {:?} after the router came back", back.elapsed());
    assert_eq!(last.utterances, 5);
    tokio::time::sleep(Duration::from_millis(500)).await;
    assert!(rx.try_iter().all(|x| x.utterances == 5), "replayed ids are applied once");
    assert_eq!(journal_ids(&journal.path().join("lima.journal")), ["u0", "u1", "u2", "u3", "u4"]);
    s.close().await.unwrap();
    daemon.stop();
    r.close().await.unwrap();
}

fn client_as(endpoint: &str, user: &str, password: &str) -> bus::BusConfig {
    let mut b = bus::BusConfig::client_of(endpoint);
    b.user = Some((user.into(), password.into()));
    b
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn behind_the_hardened_router_only_the_operator_commits_and_only_the_daemon_publishes() {
    let dir = tempfile::tempdir().unwrap();
    let users = dir.path().join("users.txt");
    std::fs::write(&users, "operator:op-secret\ninferd:inferd-secret\nrobot:robot-secret\ntagger:tagger-secret\n").unwrap();
    let port = bus::free_loopback_port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let r = router(port, Some(&users)).await;
    let daemon = inferd(&dir.path().join("journal"), &["--mode", "client", "--connect", &endpoint, "--user", "inferd:inferd-secret"]);

    // Without credentials, or with a wrong password, there is no session at all.
    assert!(bus::open(&bus::BusConfig::client_of(&endpoint)).await.is_err(), "anonymous clients are refused");
    assert!(bus::open(&client_as(&endpoint, "operator", "guess")).await.is_err(), "a wrong password is refused");

    let operator = bus::open(&client_as(&endpoint, "operator", "op-secret")).await.unwrap();
    let tagger = bus::open(&client_as(&endpoint, "tagger", "tagger-secret")).await.unwrap();
    let (committed_tx, committed) = std::sync::mpsc::channel::<CommittedPlan>();
    let _c = operator
        .declare_subscriber("huddle/mike/committed")
        .callback(move |x| {
            if let Ok(v) = serde_json::from_slice(&x.payload().to_bytes()) {
                let _ = committed_tx.send(v);
            }
        })
        .await
        .unwrap();
    let (rx, _sub) = summaries(&operator, "huddle/mike/posterior").await;

    // Anyone authenticated may tag utterances and read the plan.
    let end = Instant::now() + Duration::from_secs(30);
    while rx.try_recv().is_err() {
        tagger.put("huddle/mike/utterance", utterance(1)).await.unwrap();
        assert!(Instant::now() < end, "the tagger's utterance never reached the daemon");
        tokio::time::sleep(Duration::from_millis(300)).await;
    }
    let theirs = query_until(&tagger, "mike", 10, |x| x.utterances == 1).await;

    // The tagger tries to commit, every way it can, and to forge a posterior.
    let commit = serde_json::json!({ "id": "forged", "by": "tagger", "force": true }).to_string();
    tagger.put("huddle/mike/commit", commit.clone()).await.unwrap();
    tagger.put("huddle/**", commit.clone()).await.unwrap();
    let replies = tagger.get("huddle/mike/commit").payload(commit.clone()).timeout(Duration::from_secs(2)).await.unwrap();
    assert!(replies.recv_async().await.is_err(), "no one answers the tagger's commit query");
    let replies = tagger.get("huddle/**").payload(commit).timeout(Duration::from_secs(2)).await.unwrap();
    assert!(replies.recv_async().await.is_err(), "nor a wildcard query");
    let mut forged = theirs.clone();
    forged.seq = 999_999;
    tagger.put("huddle/mike/posterior", serde_json::to_vec(&forged).unwrap()).await.unwrap();
    tokio::time::sleep(Duration::from_secs(1)).await;
    assert!(committed.try_recv().is_err(), "nothing was committed");
    assert!(rx.try_iter().all(|x| x.seq != 999_999), "the forged posterior never reached the operator");

    // The operator's commit goes through, and it is the first.
    let replies = operator.get("huddle/mike/commit").payload(r#"{"id":"op","by":"operator","force":true}"#).timeout(Duration::from_secs(10)).await.unwrap();
    let reply = replies.recv_async().await.expect("the daemon answers the operator");
    let c: CommittedPlan = serde_json::from_slice(&reply.result().expect("committed").payload().to_bytes()).unwrap();
    assert_eq!(c.seq, 1, "the first commit of the mission");
    assert_eq!(c.by.as_deref(), Some("operator"));
    let published = committed.recv_timeout(Duration::from_secs(5)).expect("the daemon publishes committed");
    assert_eq!(published.seq, 1);

    // A dashboard that joins now catches up through the router's rules — and only on what the
    // daemon published: the tagger's own state publisher, cache and all, is refused.
    let forger = bus::state::publisher(&tagger, "huddle/mike/posterior".into()).await.unwrap();
    forged.seq = 999_998;
    forger.put(serde_json::to_vec(&forged).unwrap()).await.unwrap();
    let dashboard = bus::open(&client_as(&endpoint, "tagger", "tagger-secret")).await.unwrap();
    let late = bus::state::subscriber(&dashboard, "huddle/mike/posterior".into()).await.unwrap();
    let late_commits = bus::state::subscriber(&dashboard, "huddle/mike/committed".into()).await.unwrap();
    let mut caught_up = Vec::new();
    let end = Instant::now() + Duration::from_secs(3);
    while let Ok(Ok(x)) = tokio::time::timeout(end.saturating_duration_since(Instant::now()), late.recv_async()).await {
        caught_up.push(serde_json::from_slice::<protocol::messages::PosteriorSummary>(&x.payload().to_bytes()).unwrap().seq);
    }
    assert!(!caught_up.is_empty(), "a late dashboard gets the posterior through the hardened router");
    assert!(caught_up.iter().all(|&seq| seq < 999_998), "and never a forged one: {caught_up:?}");
    let c = tokio::time::timeout(Duration::from_secs(3), late_commits.recv_async()).await.expect("the committed plan, late").unwrap();
    assert_eq!(serde_json::from_slice::<CommittedPlan>(&c.payload().to_bytes()).unwrap().seq, 1);
    drop((late, late_commits, forger));
    dashboard.close().await.unwrap();

    operator.close().await.unwrap();
    tagger.close().await.unwrap();
    daemon.stop();
    r.close().await.unwrap();
}
