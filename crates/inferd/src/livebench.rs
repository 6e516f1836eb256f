//! `inferd bench --live`: the daemon's latency and convergence targets, measured end to end
//! over a real Zenoh session on loopback (an in-process daemon, a client session).
//!
//! For each corpus session (its own mission), utterances are put one by one at a chat-like
//! pace; the latency of an utterance is the time from its put to the first summary that
//! reflects it; convergence is the time from the last utterance's put to the first summary
//! with R-hat below 1.05. With `chat`, each utterance is put as a chat line written from it
//! (`inference::chat`, the dev phrasings) on `huddle/<m>/chat` instead, so the daemon tags it
//! first; a line the tagger cannot tag adds no utterance and is not timed.

use std::collections::HashMap;
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::{Result, anyhow};
use protocol::keys::{self, MissionName, Topic};
use protocol::messages::PosteriorSummary;

use crate::benchdaemon::{BenchDaemon, percentile};

pub async fn run(mission_dir: &Path, sessions: usize, pace_ms: u64, seed: u64, chat: bool) -> Result<serde_json::Value> {
    let mission = mission::Mission::load(mission_dir)?;
    let tagger = if chat { Some(tagger::Tagger::new(&mission)?) } else { None };
    let corpus = inference::corpus::generate(&mission, sessions, seed).map_err(anyhow::Error::msg)?;
    let daemon = BenchDaemon::start(mission_dir, |_| {}).await?;
    let s = bus::open(&bus::BusConfig::peer_connecting(&daemon.endpoint)).await?;
    // (mission → (utterances reflected, converged) first seen at)
    let seen: Arc<Mutex<HashMap<(String, usize, bool), Instant>>> = Arc::default();
    let sink = seen.clone();
    let _sub = s
        .declare_subscriber(keys::every_mission(Topic::Posterior))
        .callback(move |sample| {
            if let Ok(x) = serde_json::from_slice::<PosteriorSummary>(&sample.payload().to_bytes()) {
                let now = Instant::now();
                let mut m = sink.lock().unwrap();
                m.entry((x.mission.clone(), x.utterances, false)).or_insert(now);
                if x.diagnostics.rhat.is_some_and(|r| r < 1.05) {
                    m.entry((x.mission, x.utterances, true)).or_insert(now);
                }
            }
        })
        .await
        .map_err(|e| anyhow!("{e}"))?;
    tokio::time::sleep(Duration::from_millis(300)).await;
    let mut latencies = Vec::new();
    let mut convergence = Vec::new();
    let mut unconverged = 0;
    let mut worst: Vec<(f64, usize, usize)> = Vec::new();
    for (i, session) in corpus.iter().enumerate() {
        let name = format!("bench-{i}");
        let mission_name = MissionName::new(&name).expect("a valid mission name");
        // What to put, and whether the daemon will count it as an utterance.
        let inputs: Vec<(String, String, bool)> = match &tagger {
            None => session.dialogue.lines().iter().map(|l| (mission_name.key(Topic::Utterance), l.utterance.to_string(), true)).collect(),
            Some(t) => inference::chat::render(&mission, session, inference::chat::Phrasings::Dev, seed + i as u64)
                .into_iter()
                .map(|l| (mission_name.key(Topic::Chat), format!("{}: {}", l.speaker, l.text), t.tag(&l.text).is_ok()))
                .collect(),
        };
        let mut sent = Vec::new();
        for (key, payload, counts) in inputs {
            let t = Instant::now();
            s.put(&key, payload).await.map_err(|e| anyhow!("{e}"))?;
            if counts {
                sent.push(t);
            }
            tokio::time::sleep(Duration::from_millis(pace_ms)).await;
        }
        if sent.is_empty() {
            continue;
        }
        let n = sent.len();
        // Wait for convergence (at most 10 s) after the last utterance.
        let end = Instant::now() + Duration::from_secs(10);
        while Instant::now() < end && !seen.lock().unwrap().contains_key(&(name.clone(), n, true)) {
            tokio::time::sleep(Duration::from_millis(10)).await;
        }
        let m = seen.lock().unwrap();
        for (k, t) in sent.iter().enumerate() {
            // The first summary reflecting utterance k+1 (or a later one).
            let first = (k + 1..=n).filter_map(|u| m.get(&(name.clone(), u, false))).min();
            if let Some(at) = first {
                let ms = at.duration_since(*t).as_secs_f64() * 1e3;
                latencies.push(ms);
                worst.push((ms, i, k));
            }
        }
        match m.get(&(name.clone(), n, true)) {
            Some(at) => convergence.push(at.duration_since(sent[n - 1]).as_secs_f64()),
            None => unconverged += 1,
        }
    }
    daemon.stop().await?;
    s.close().await.map_err(|e| anyhow!("{e}"))?;
    latencies.sort_by(f64::total_cmp);
    worst.sort_by(|a, b| b.0.total_cmp(&a.0));
    worst.truncate(5);
    convergence.sort_by(f64::total_cmp);
    Ok(serde_json::json!({
        "bench": if chat { "live-chat" } else { "live" },
        "sessions": sessions,
        "utterances": latencies.len(),
        "pace_ms": pace_ms,
        "latency_ms": { "p50": percentile(&latencies, 0.5), "p90": percentile(&latencies, 0.9), "p99": percentile(&latencies, 0.99), "max": latencies.last() },
        "latency_target_p99_ms": 50.0,
        "convergence_s": { "median": percentile(&convergence, 0.5), "p90": percentile(&convergence, 0.9), "max": convergence.last() },
        "convergence_target_s": 2.0,
        "sessions_not_converged_in_10_s": unconverged,
        "slowest": worst.iter().map(|(ms, s, u)| serde_json::json!({"ms": ms, "session": s, "utterance": u + 1})).collect::<Vec<_>>(),
    }))
}
