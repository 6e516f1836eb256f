//! `inferd bench --load`: many missions at once over Zenoh, as a busy operations centre
//! would drive the daemon.
//!
//! An in-process daemon (embedded peer on a free loopback port, a fresh journal) and one
//! client session. Each of M missions replays its own corpus session, one utterance every
//! `pace_ms` (the missions start staggered over one pace, so the load is steady rather than
//! in bursts). Measured per run:
//!
//! - sustained throughput: utterances accepted and reflected per second of the run;
//! - latency from each utterance's put to the first summary reflecting it (percentiles);
//! - CPU: the process's user+system seconds per wall second (cores busy; the client is in
//!   the same process and is a small part of it);
//! - memory: resident set size at the end and its peak (`VmRSS`, `VmHWM`);
//! - completeness: every mission's final summary, asked for by query, reflects every
//!   utterance it was sent (`unreflected` counts those that do not: must be 0).
//!
//! A soak (`rounds` > 1) replays each mission's conversation several times over, each
//! utterance with a fresh id, against a per-mission utterance limit: the daemon must accept
//! up to the limit, refuse the rest with a `limit` error (`refused` counts them), and its
//! resident memory (`rss_timeline_mib`, sampled every 5 s) must level off once every mission
//! is full rather than keep growing.

use std::collections::HashMap;
use std::path::Path;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use anyhow::{Result, anyhow};
use protocol::keys::{self, MissionName, Topic};
use protocol::messages::PosteriorSummary;

use crate::benchdaemon::{BenchDaemon, percentile};

/// User + system CPU seconds of this process so far.
fn cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else { return f64::NAN };
    // Fields after the command name (which is in parentheses and may hold spaces).
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |i: usize| f.get(i).and_then(|x| x.parse::<f64>().ok()).unwrap_or(f64::NAN);
    // utime and stime are fields 14 and 15 of stat, 12 and 13 after the name.
    (ticks(11) + ticks(12)) / 100.0
}

/// (VmRSS, VmHWM) in MiB.
fn memory_mib() -> (f64, f64) {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let kib = |key: &str| {
        s.lines()
            .find(|l| l.starts_with(key))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse::<f64>().ok())
            .map_or(f64::NAN, |k| k / 1024.0)
    };
    (kib("VmRSS:"), kib("VmHWM:"))
}

/// What one load run drives.
#[derive(Debug, Clone, Copy)]
pub struct LoadSpec {
    pub missions: usize,
    /// Milliseconds between one mission's utterances.
    pub pace_ms: u64,
    pub seed: u64,
    /// Sampler threads of the daemon (`None`: one per core).
    pub threads: Option<usize>,
    /// How many times each mission's conversation is sent (fresh ids each time).
    pub rounds: usize,
    /// The daemon's per-mission utterance limit.
    pub max_utterances: usize,
    /// Missions the daemon holds in memory; fewer than `missions` makes it unload and reload.
    pub max_missions: usize,
}

/// One load run: `missions` missions, one utterance each every `pace_ms`.
pub async fn run(mission_dir: &Path, spec: LoadSpec) -> Result<serde_json::Value> {
    let LoadSpec { missions, pace_ms, seed, threads, .. } = spec;
    let rounds = spec.rounds.max(1);
    let mission = mission::Mission::load(mission_dir)?;
    // A few distinct conversations, reused round-robin: what matters is the load.
    let corpus = inference::corpus::generate(&mission, missions.min(23), seed).map_err(anyhow::Error::msg)?;
    let daemon = BenchDaemon::start(mission_dir, |config| {
        if let Some(t) = threads {
            config.threads = t.max(1);
        }
        config.limits.max_utterances_per_mission = spec.max_utterances;
        config.limits.max_missions = spec.max_missions;
    })
    .await?;
    let s = bus::open(&bus::BusConfig::peer_connecting(&daemon.endpoint)).await?;
    // (mission, utterances reflected) → first seen
    let seen: Arc<Mutex<HashMap<(String, usize), Instant>>> = Arc::default();
    let sink = seen.clone();
    let _sub = s
        .declare_subscriber(keys::every_mission(Topic::Posterior))
        .callback(move |sample| {
            if let Ok(x) = serde_json::from_slice::<PosteriorSummary>(&sample.payload().to_bytes()) {
                sink.lock().unwrap_or_else(|p| p.into_inner()).entry((x.mission, x.utterances)).or_insert_with(Instant::now);
            }
        })
        .await
        .map_err(|e| anyhow!("{e}"))?;
    let refused = Arc::new(std::sync::atomic::AtomicUsize::new(0));
    let refusals = refused.clone();
    let _errors = s
        .declare_subscriber(keys::every_mission(Topic::Errors))
        .callback(move |sample| {
            if let Ok(e) = serde_json::from_slice::<protocol::messages::ErrorMessage>(&sample.payload().to_bytes())
                && e.reason == "limit"
            {
                refusals.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            }
        })
        .await
        .map_err(|e| anyhow!("{e}"))?;
    tokio::time::sleep(Duration::from_millis(300)).await;
    let timeline: Arc<Mutex<Vec<(f64, f64)>>> = Arc::default();
    let sampler_start = Instant::now();
    let rss_sampler = {
        let timeline = timeline.clone();
        tokio::spawn(async move {
            loop {
                let (rss, _) = memory_mib();
                timeline.lock().unwrap_or_else(|p| p.into_inner()).push((sampler_start.elapsed().as_secs_f64().round(), rss));
                tokio::time::sleep(Duration::from_secs(5)).await;
            }
        })
    };

    // The schedule: mission i's j-th utterance at (i / missions + j) * pace, where j runs
    // over `rounds` copies of its conversation.
    let names: Vec<MissionName> = (0..missions).map(|i| MissionName::new(&format!("load-{i}")).expect("a valid mission name")).collect();
    let mut schedule: Vec<(Duration, usize, usize)> = Vec::new();
    for i in 0..missions {
        let n = corpus[i % corpus.len()].dialogue.len();
        for j in 0..n * rounds {
            let at = pace_ms as f64 * (i as f64 / missions as f64 + j as f64);
            schedule.push((Duration::from_secs_f64(at / 1e3), i, j));
        }
    }
    schedule.sort();
    let cpu0 = cpu_seconds();
    let start = Instant::now();
    let mut sent: Vec<(usize, usize, Instant)> = Vec::with_capacity(schedule.len());
    for (at, i, j) in &schedule {
        let due = start + *at;
        if due > Instant::now() {
            tokio::time::sleep_until(due.into()).await;
        }
        let lines = corpus[*i % corpus.len()].dialogue.lines();
        let u = &lines[*j % lines.len()].utterance;
        let body = serde_json::json!({ "id": format!("{i}-{j}"), "utterance": u }).to_string();
        let t = Instant::now();
        s.put(names[*i].key(Topic::Utterance), body).await.map_err(|e| anyhow!("{e}"))?;
        sent.push((*i, *j, t));
    }
    let send_seconds = start.elapsed().as_secs_f64();
    // Let the last utterances be reflected (at most 30 s).
    let wanted: Vec<usize> =
        (0..missions).map(|i| (corpus[i % corpus.len()].dialogue.len() * rounds).min(spec.max_utterances)).collect();
    let end = Instant::now() + Duration::from_secs(30);
    while Instant::now() < end {
        let m = seen.lock().unwrap_or_else(|p| p.into_inner());
        if (0..missions).all(|i| m.contains_key(&(names[i].to_string(), wanted[i]))) {
            break;
        }
        drop(m);
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let wall = start.elapsed().as_secs_f64();
    let cpu = cpu_seconds() - cpu0;
    let (rss, peak) = memory_mib();

    let m = seen.lock().unwrap_or_else(|p| p.into_inner()).clone();
    let mut latencies: Vec<f64> = Vec::with_capacity(sent.len());
    let mut missed_summaries = 0usize;
    // Only utterances under the limit are accepted; the rest are refused, not reflected.
    let accepted: Vec<&(usize, usize, Instant)> = sent.iter().filter(|(i, j, _)| *j < wanted[*i]).collect();
    for (i, j, t) in &accepted {
        // The first summary reflecting utterance j+1 of mission i, or a later one.
        match (j + 1..=wanted[*i]).filter_map(|u| m.get(&(names[*i].to_string(), u))).min() {
            Some(at) => latencies.push(at.saturating_duration_since(*t).as_secs_f64() * 1e3),
            None => missed_summaries += 1,
        }
    }
    latencies.sort_by(f64::total_cmp);
    let last_reflected = m.values().max().map_or(0.0, |t| t.duration_since(start).as_secs_f64());

    // Completeness, asked of the daemon itself. A mission it unloaded answers so; what it
    // accepted is counted from the summaries seen instead (each reflects all before it).
    let mut unreflected = 0usize;
    let mut unloaded = 0usize;
    for (i, name) in names.iter().enumerate() {
        let replies = s.get(names[i].key(Topic::Plan)).timeout(Duration::from_secs(5)).await.map_err(|e| anyhow!("{e}"))?;
        let got = match replies.recv_async().await.map(|r| r.into_result()) {
            Ok(Ok(x)) => serde_json::from_slice::<PosteriorSummary>(&x.payload().to_bytes()).map_or(0, |x| x.utterances),
            Ok(Err(e)) if serde_json::from_slice::<protocol::messages::ErrorMessage>(&e.payload().to_bytes()).is_ok_and(|e| e.reason == "unloaded") => {
                unloaded += 1;
                m.keys().filter(|(n, _)| n == name.as_str()).map(|(_, u)| *u).max().unwrap_or(0)
            }
            _ => 0,
        };
        unreflected += wanted[i].saturating_sub(got);
    }
    // Errors published just before the end may still be in flight.
    tokio::time::sleep(Duration::from_millis(500)).await;
    rss_sampler.abort();
    daemon.stop().await?;
    s.close().await.map_err(|e| anyhow!("{e}"))?;
    let p99 = percentile(&latencies, 0.99);
    Ok(serde_json::json!({
        "bench": "load",
        "missions": missions,
        "pace_ms": pace_ms,
        "rounds": rounds,
        "max_utterances_per_mission": spec.max_utterances,
        "max_missions": spec.max_missions,
        "unloaded_at_end": unloaded,
        "utterances": sent.len(),
        "accepted": accepted.len(),
        "refused": refused.load(std::sync::atomic::Ordering::Relaxed),
        "offered_per_s": sent.len() as f64 / send_seconds.max(1e-9),
        "sustained_per_s": (accepted.len() - missed_summaries) as f64 / last_reflected.max(send_seconds).max(1e-9),
        "latency_ms": {
            "p50": percentile(&latencies, 0.5),
            "p90": percentile(&latencies, 0.9),
            "p99": p99,
            "max": latencies.last(),
        },
        "latency_target_p99_ms": 50.0,
        "meets_latency_target": p99 < 50.0,
        "cpu_cores_busy": cpu / wall,
        "rss_mib": rss,
        "peak_rss_mib": peak,
        "unreflected": unreflected,
        "utterances_without_a_summary": missed_summaries,
        "wall_seconds": wall,
        "rss_timeline_mib": timeline.lock().unwrap_or_else(|p| p.into_inner()).clone(),
    }))
}
