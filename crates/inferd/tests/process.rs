//! The daemon as a real process: killed mid-dialogue and restarted it loses and duplicates
//! nothing; stopped by SIGTERM it exits cleanly; a Python client (eclipse-zenoh) can use it.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::time::Duration;

use common::{Proc, log_posterior, query_until, root, summaries, wait};
use inference::model::{Model, Params, Prior};
use protocol::messages::CommittedPlan;
use mission::Mission;

fn spawn(endpoint: &str, journal: &Path) -> Proc {
    Proc(
        Command::new(env!("CARGO_BIN_EXE_inferd"))
            .args(["run", "--listen", endpoint, "--journal", journal.to_str().unwrap()])
            .args(["--mission", root().join("missions/rescue").to_str().unwrap()])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start inferd"),
    )
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn killed_mid_dialogue_and_restarted_it_loses_and_duplicates_nothing() {
    let mission = Mission::load(root().join("missions/rescue")).unwrap();
    let dialogue = inference::corpus::generate(&mission, 1, 11).unwrap().remove(0).dialogue;
    let n = dialogue.len();
    let half = n / 2;
    let journal = tempfile::tempdir().unwrap();
    let endpoint = format!("tcp/127.0.0.1:{}", bus::free_loopback_port());
    let msg = |i: usize| serde_json::json!({ "id": format!("u{i}"), "utterance": dialogue.lines()[i].utterance }).to_string();

    let mut daemon = spawn(&endpoint, journal.path());
    tokio::time::sleep(Duration::from_millis(800)).await;
    let s = bus::open(&bus::BusConfig::peer_connecting(&endpoint)).await.unwrap();
    let (rx, _sub) = summaries(&s, "huddle/kilo/posterior").await;
    tokio::time::sleep(Duration::from_millis(400)).await;
    for i in 0..half {
        s.put("huddle/kilo/utterance", msg(i)).await.unwrap();
    }
    wait(&rx, 20, "half the dialogue", |x| x.utterances == half);
    daemon.signal("-KILL");
    daemon.0.wait().unwrap();
    drop(daemon);

    // Restarted, it resumes from the journal (its first summaries may come before this client
    // has reconnected, so ask); the client, unsure what landed, sends the whole dialogue again.
    let mut daemon = spawn(&endpoint, journal.path());
    query_until(&s, "kilo", 30, |x| x.utterances == half).await;
    for i in 0..n {
        s.put("huddle/kilo/utterance", msg(i)).await.unwrap();
    }
    let last = wait(&rx, 90, "a settled summary of the whole dialogue", |x| x.utterances == n && x.diagnostics.settled());
    let journalled = std::fs::read_to_string(journal.path().join("kilo.journal")).unwrap();
    assert_eq!(journalled.lines().count(), n, "every utterance once");
    for i in 0..n {
        assert_eq!(journalled.matches(&format!("\"id\":\"u{i}\"")).count(), 1, "utterance u{i} exactly once");
    }
    // The same answer as an uninterrupted batch run (or one as probable, within MC error).
    let model_mission = Arc::new(mission.clone());
    let mut model = Model::new(model_mission.clone(), Prior::Pddl(model_mission.task().clone()), Params::default());
    for u in dialogue.utterances() {
        model.add_utterance(u).unwrap();
    }
    let batch = model.to_plan(&inference::sampler::run_marginal(&model, &inference::sampler::Schedule::marginal(), 2).map.0);
    let (a, b) = (log_posterior(&dialogue, &last.plan), log_posterior(&dialogue, &batch));
    assert!(last.plan == batch || (a - b).abs() < 1.0, "restarted {} ({a:.2}) vs batch {batch} ({b:.2})", last.plan);
    s.close().await.unwrap();
    daemon.signal("-TERM");
    let status = daemon.0.wait().unwrap();
    assert!(status.success(), "SIGTERM: a clean exit, not {status}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_python_zenoh_client_posts_a_dialogue_reads_a_summary_queries_the_plan_and_catches_up_late() {
    let python = std::env::var("HUDDLE_PYTHON").map(PathBuf::from).unwrap_or_else(|_| root().join(".venv/bin/python"));
    assert!(python.exists(), "{} not found: run scripts/test.sh, which installs eclipse-zenoh==1.10.2 into .venv", python.display());
    let journal = tempfile::tempdir().unwrap();
    let endpoint = format!("tcp/127.0.0.1:{}", bus::free_loopback_port());
    let mut daemon = spawn(&endpoint, journal.path());
    tokio::time::sleep(Duration::from_millis(800)).await;
    let out = Command::new(&python)
        .arg(root().join("tests/interop/zenoh_client.py"))
        .args([&endpoint, "papa", root().join("missions/rescue/dialogues/table1.dialogue").to_str().unwrap()])
        .output()
        .unwrap();
    daemon.signal("-TERM");
    assert!(daemon.0.wait().unwrap().success());
    assert!(out.status.success(), "python: {}", String::from_utf8_lossy(&out.stderr));
    let seen: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(seen["sent"], 8, "7 utterances as text and one as JSON");
    assert_eq!(seen["last_utterances"], 8, "{seen}");
    assert_eq!(seen["queried_utterances"], 8);
    assert_eq!(seen["queried_mission"], "papa");
    assert_eq!(seen["late_joiner_utterances"], 8, "an advanced subscriber joining late gets the latest posterior: {seen}");
    assert_eq!(seen["late_joiner_missed"], 0, "joining late is not a miss");
    assert!(seen["plan"].as_array().is_some_and(|p| !p.is_empty()));
}

#[test]
fn eval_into_a_pipe_closed_early_exits_quietly() {
    let corpus = tempfile::tempdir().unwrap();
    let mission = root().join("missions/rescue");
    let made = Command::new(env!("CARGO_BIN_EXE_inferd"))
        .args(["corpus", "--sessions", "3", "--out", corpus.path().to_str().unwrap(), "--mission", mission.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(made.status.success(), "{}", String::from_utf8_lossy(&made.stderr));
    // `inferd eval --json | head -1`: read one line, then close the pipe.
    let mut eval = Command::new(env!("CARGO_BIN_EXE_inferd"))
        .args(["eval", "--json", "--quiet", "--corpus", corpus.path().to_str().unwrap(), "--mission", mission.to_str().unwrap()])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = String::new();
    std::io::BufRead::read_line(&mut std::io::BufReader::new(eval.stdout.take().unwrap()), &mut first).unwrap();
    assert!(first.starts_with('{'), "a JSON line: {first}");
    let out = eval.wait_with_output().unwrap();
    assert!(out.status.success(), "exit {}", out.status);
    assert_eq!(String::from_utf8_lossy(&out.stderr), "", "nothing on stderr");
}

/// A valid plan of the whole rescue, for commits.
const FULL: &str = "({ST(rr,B), ST(br,G)}, {ST(rr,D), ST(br,F), ST(rm,B), ST(mech,G)}, {ST(rr,C), ST(br,E), ST(bm,F), ST(mech,D)}, \
                    {ST(rr,A), ST(br,H), ST(rm,C), ST(mech,E)}, {ST(bm,H), ST(mech,A)})";

/// Waits for a daemon's liveliness token on this client's bus.
async fn until_alive(s: &zenoh::Session) {
    let end = std::time::Instant::now() + Duration::from_secs(30);
    loop {
        let replies = s.liveliness().get("huddle/@daemons/inferd/*").timeout(Duration::from_millis(300)).await.unwrap();
        if replies.recv_async().await.is_ok() {
            return;
        }
        assert!(std::time::Instant::now() < end, "the daemon never came up");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// A commit by query: `Some(Ok)` committed, `Some(Err)` refused with a reason, `None` no answer.
async fn commit_get(s: &zenoh::Session, mission: &str, id: &str) -> Option<Result<CommittedPlan, String>> {
    let req = serde_json::json!({ "id": id, "by": "campaign", "plan": FULL.parse::<protocol::Plan>().unwrap() }).to_string();
    let replies = s.get(format!("huddle/{mission}/commit")).payload(req).timeout(Duration::from_secs(10)).await.ok()?;
    let reply = replies.recv_async().await.ok()?;
    Some(match reply.result() {
        Ok(sample) => Ok(serde_json::from_slice(&sample.payload().to_bytes()).expect("CommittedPlan JSON")),
        Err(e) => Err(e.payload().try_to_string().map(|s| s.into_owned()).unwrap_or_default()),
    })
}

/// The ids a mission's journal holds, in order.
fn journalled_ids(journal: &Path, mission: &str) -> Vec<String> {
    use inferd::daemon::journal::{Record, read};
    let Some(read) = read(journal, &protocol::keys::MissionName::new(mission).unwrap()).unwrap() else { return Vec::new() };
    read.records
        .into_iter()
        .filter_map(|r| match r {
            Record::Utterance { id, .. } | Record::Commit { id, .. } => id,
            Record::Untagged { id, .. } => Some(id),
        })
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn commits_sent_as_the_daemon_shuts_down_are_journalled_and_answered_or_refused_never_lost() {
    let journal = tempfile::tempdir().unwrap();
    let endpoint = format!("tcp/127.0.0.1:{}", bus::free_loopback_port());
    let daemon = spawn(&endpoint, journal.path());
    let s = Arc::new(bus::open(&bus::BusConfig::peer_connecting(&endpoint)).await.unwrap());
    until_alive(&s).await;
    let asks: Vec<_> = (0..20)
        .map(|i| {
            let s = s.clone();
            tokio::spawn(async move { (format!("c{i}"), commit_get(&s, "lima", &format!("c{i}")).await) })
        })
        .collect();
    tokio::time::sleep(Duration::from_millis(5)).await;
    daemon.signal("-TERM");
    let mut answered = std::collections::BTreeMap::new();
    for a in asks {
        let (id, got) = a.await.unwrap();
        answered.insert(id, got);
    }
    let mut daemon = daemon;
    assert!(daemon.0.wait().unwrap().success(), "a clean exit");
    let journalled = journalled_ids(journal.path(), "lima");
    for (id, got) in &answered {
        let times = journalled.iter().filter(|j| *j == id).count();
        match got {
            Some(Ok(c)) => assert_eq!((times, c.id.as_deref()), (1, Some(id.as_str())), "{id}: answered committed, journalled once"),
            // Refused (the daemon stopping), or never received: then it must not be journalled.
            _ => assert_eq!(times, 0, "{id}: journalled but its sender was not told: {got:?}"),
        }
    }
    assert!(answered.values().any(|g| matches!(g, Some(Ok(_)))), "some commits got through before the signal: {answered:?}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn journal_show_prints_each_commits_audit_record() {
    let journal = tempfile::tempdir().unwrap();
    let endpoint = format!("tcp/127.0.0.1:{}", bus::free_loopback_port());
    let daemon = spawn(&endpoint, journal.path());
    let s = bus::open(&bus::BusConfig::peer_connecting(&endpoint)).await.unwrap();
    until_alive(&s).await;
    s.put("huddle/mike/utterance", r#"{"id":"u0","label":"U1","utterance":[["ST(rr,B)"]]}"#).await.unwrap();
    tokio::time::sleep(Duration::from_millis(300)).await;
    let c = commit_get(&s, "mike", "c-77").await.unwrap().unwrap();
    let forced = serde_json::json!({ "id": "c-78", "by": "night shift", "plan": [["ST(rm,B)"]], "force": true }).to_string();
    s.get("huddle/mike/commit").payload(forced).await.unwrap().recv_async().await.unwrap();
    s.close().await.unwrap();
    daemon.stop();
    let show = |json: bool| {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_inferd"));
        cmd.args(["journal", "show", "mike", "--journal", journal.path().to_str().unwrap()]);
        if json {
            cmd.arg("--json");
        }
        let out = cmd.output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    let text = show(false);
    let lines: Vec<&str> = text.lines().filter(|l| !l.starts_with("    ")).collect();
    assert_eq!(lines.len(), 3, "{text}");
    assert!(lines[0].contains("utterance 1 id=u0 label=U1") && lines[0].contains("({ST(rr,B)})"), "{text}");
    assert!(lines[1].contains(&format!("COMMIT {} id=c-77 by=campaign", c.seq)) && lines[1].contains("the operator's plan, valid, against 1 utterances"), "{text}");
    assert!(lines[2].contains("id=c-78 by=night shift") && lines[2].contains("INVALID (plan invalid: unsatisfied precondition") && lines[2].ends_with(", forced"), "{text}");
    let records: Vec<serde_json::Value> = show(true).lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(records[2]["force"], true);
    assert_eq!(records[2]["committed"]["report"]["verdict"], "invalid", "{}", records[2]);
    // A mission with no journal is an error that says so.
    let out = Command::new(env!("CARGO_BIN_EXE_inferd")).args(["journal", "show", "nobody", "--journal", journal.path().to_str().unwrap()]).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).starts_with("inferd: no journal for mission nobody"), "{}", String::from_utf8_lossy(&out.stderr));
}

/// SIGKILLs at random points of streamed conversations with commits. Each round starts the
/// daemon on the same journal and streams a new mission's conversation with a commit after
/// every fourth utterance, while resending the previous round's mission whole under the same
/// ids (a client unsure what landed before the crash); the kill lands anywhere in that. After
/// every kill, for every mission so far: each acknowledged utterance (reflected in a summary)
/// and each acknowledged commit (answered) is in the journal, and no id is there twice.
/// `kills` rounds; the kill times come from `seed`.
async fn crash_campaign(kills: usize, seed: u64) {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let mission = Mission::load(root().join("missions/rescue")).unwrap();
    let dialogue = inference::corpus::generate(&mission, 1, 5).unwrap().remove(0).dialogue;
    let utterances: Arc<Vec<String>> = Arc::new(
        (0..dialogue.len())
            .map(|i| serde_json::json!({ "id": format!("u{i}"), "utterance": dialogue.lines()[i].utterance }).to_string())
            .collect(),
    );
    let journal = tempfile::tempdir().unwrap();
    let endpoint = format!("tcp/127.0.0.1:{}", bus::free_loopback_port());
    let s = Arc::new(bus::open(&bus::BusConfig::peer_connecting(&endpoint)).await.unwrap());
    let (rx, _sub) = summaries(&s, "huddle/*/posterior").await;
    // Per mission: how many utterances a summary reflected, and the commits acknowledged.
    let mut acked: Vec<(usize, std::collections::BTreeSet<String>)> = Vec::new();
    let (mut total_utterances, mut total_commits, mut killed_mid_stream) = (0, 0, 0);
    let stream = |s: Arc<zenoh::Session>, m: String, utterances: Arc<Vec<String>>| {
        tokio::spawn(async move {
            let mut commits = Vec::new();
            for (i, u) in utterances.iter().enumerate() {
                if s.put(format!("huddle/{m}/utterance"), u.clone()).await.is_err() {
                    break;
                }
                if i % 4 == 3
                    && let Some(Ok(c)) = commit_get(&s, &m, &format!("c{i}")).await
                {
                    commits.push(c.id.unwrap_or_default());
                }
                tokio::time::sleep(Duration::from_millis(15)).await;
            }
            commits
        })
    };
    for round in 0..kills {
        let daemon = spawn(&endpoint, journal.path());
        until_alive(&s).await;
        let kill_after = Duration::from_millis(rng.random_range(0..700));
        let fresh = stream(s.clone(), format!("oscar-{round}"), utterances.clone());
        let again = (round > 0).then(|| stream(s.clone(), format!("oscar-{}", round - 1), utterances.clone()));
        tokio::time::sleep(kill_after).await;
        killed_mid_stream += usize::from(!fresh.is_finished());
        daemon.signal("-KILL");
        let mut daemon = daemon;
        daemon.0.wait().unwrap();
        acked.push((0, Default::default()));
        acked[round].1.extend(fresh.await.unwrap());
        if let Some(again) = again {
            acked[round - 1].1.extend(again.await.unwrap());
        }
        for x in rx.try_iter() {
            if let Some(r) = x.mission.strip_prefix("oscar-").and_then(|r| r.parse::<usize>().ok()).filter(|r| *r < acked.len()) {
                acked[r].0 = acked[r].0.max(x.utterances);
            }
        }
        for (r, (utterances_acked, commits_acked)) in acked.iter().enumerate() {
            let ids = journalled_ids(journal.path(), &format!("oscar-{r}"));
            let mut seen = std::collections::BTreeSet::new();
            for id in &ids {
                assert!(seen.insert(id), "after kill {round}: oscar-{r}: {id} journalled twice: {ids:?}");
            }
            // A summary counts the utterances it reflects; which ones is not said, and a put
            // sent before the new daemon's subscription reached the client is lost unheard (no
            // acknowledgement, so no loss), so they need not be a prefix of the sends.
            let journalled = ids.iter().filter(|id| id.starts_with('u')).count();
            assert!(
                journalled >= *utterances_acked,
                "after kill {round}: oscar-{r}: a summary reflected {utterances_acked} utterances but the journal holds {journalled}: {ids:?}"
            );
            for c in commits_acked {
                assert!(seen.contains(c), "after kill {round}: oscar-{r}: commit {c} was answered but is not in the journal");
            }
        }
    }
    for (u, c) in &acked {
        total_utterances += u;
        total_commits += c.len();
    }
    eprintln!(
        "{kills} kills ({killed_mid_stream} mid-stream): {total_utterances} utterances and {total_commits} commits acknowledged over {} missions, every one journalled once",
        acked.len()
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_few_kills_at_random_points_lose_and_duplicate_nothing_acknowledged() {
    crash_campaign(5, 20_261_216).await;
}

/// The full campaign, by hand (release build): `cargo test --release -p inferd --test process
/// -- --ignored crash_campaign_of_a_hundred_kills --nocapture` (`HUDDLE_CRASH_KILLS`,
/// `HUDDLE_CRASH_SEED` to change it).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore]
async fn crash_campaign_of_a_hundred_kills() {
    let kills = std::env::var("HUDDLE_CRASH_KILLS").ok().and_then(|k| k.parse().ok()).unwrap_or(100);
    let seed = std::env::var("HUDDLE_CRASH_SEED").ok().and_then(|k| k.parse().ok()).unwrap_or(1);
    crash_campaign(kills, seed).await;
}

/// `GET path` over HTTP/1.0 on 127.0.0.1:`port`: the status line, the headers and the body.
fn http_get(port: u16, path: &str) -> (String, String, Vec<u8>) {
    use std::io::{Read, Write};
    let mut s = std::net::TcpStream::connect(("127.0.0.1", port)).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(20))).unwrap();
    write!(s, "GET {path} HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n").unwrap();
    let mut raw = Vec::new();
    s.read_to_end(&mut raw).unwrap();
    let split = raw.windows(4).position(|w| w == b"\r\n\r\n").expect("a header block");
    let head = String::from_utf8_lossy(&raw[..split]).into_owned();
    let (status, headers) = head.split_once("\r\n").unwrap_or((&head, ""));
    (status.to_string(), headers.to_lowercase(), raw[split + 4..].to_vec())
}

#[test]
fn inferd_run_web_serves_the_viewer_on_loopback_and_says_where() {
    let journal = tempfile::tempdir().unwrap();
    let endpoint = format!("tcp/127.0.0.1:{}", bus::free_loopback_port());
    let (web, grpc) = (bus::free_loopback_port(), bus::free_loopback_port());
    let mut daemon = Proc(
        Command::new(env!("CARGO_BIN_EXE_inferd"))
            .args(["run", "--listen", &endpoint, "--journal", journal.path().to_str().unwrap()])
            .args(["--mission", root().join("missions/rescue").to_str().unwrap()])
            .args(["--web", &web.to_string(), "--serve", &grpc.to_string()])
            .env("RERUN_ANALYTICS", "0")
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .expect("start inferd"),
    );
    let stderr = daemon.0.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for line in std::io::BufRead::lines(std::io::BufReader::new(stderr)).map_while(Result::ok) {
            let _ = tx.send(line);
        }
    });
    let said = loop {
        let line = rx.recv_timeout(Duration::from_secs(20)).expect("inferd names the dashboard's URL on stderr");
        if let Some(url) = line.strip_prefix("inferd: the dashboard is at ") {
            break url.to_string();
        }
    };
    assert_eq!(said, format!("http://127.0.0.1:{web}/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A{grpc}%2Fproxy"));
    let (status, _, page) = http_get(web, "/");
    assert!(status.contains(" 200"), "{status}");
    let page = String::from_utf8_lossy(&page);
    assert!(page.contains("re_viewer"), "the page loads the viewer: {page}");
    let (status, headers, wasm) = http_get(web, "/re_viewer_bg.wasm");
    assert!(status.contains(" 200"), "{status}");
    assert!(headers.contains("content-type: application/wasm"), "{headers}");
    assert!(wasm.starts_with(b"\0asm") && wasm.len() > 1 << 20, "the viewer's wasm, {} bytes", wasm.len());
    daemon.signal("-TERM");
    assert!(daemon.0.wait().unwrap().success());
    assert!(std::net::TcpStream::connect(("127.0.0.1", web)).is_err(), "the web server stops with the daemon");
}
