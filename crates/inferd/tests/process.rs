//! The daemon as a real process: killed mid-dialogue and restarted it loses and duplicates
//! nothing; stopped by SIGTERM it exits cleanly; a Python client (eclipse-zenoh) can use it.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::time::Duration;

use common::{Proc, log_posterior, query_until, root, summaries, wait};
use inference::model::{Model, Params, Prior};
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
async fn a_python_zenoh_client_posts_a_dialogue_reads_a_summary_and_queries_the_plan() {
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
