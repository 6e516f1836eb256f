//! State topics over real Zenoh sessions on loopback: a dashboard that joins after the
//! conversation gets the current posterior and committed plan at once, and one whose link
//! drops mid-stream is told what it missed and catches up — while plain subscribers go on
//! receiving the same samples as before.

mod common;

use std::sync::mpsc;
use std::time::{Duration, Instant};

use common::{open_router, query_until, root, summaries, wait};
use inferd::benchdaemon::BenchDaemon;
use protocol::messages::{CommittedPlan, PosteriorSummary};
use zenoh::Session;

const UTTERANCES: [&str; 4] = [
    "U1: ({ST(rr,B), ST(br,G)}, {ST(rm,B)})",
    "U2: ({ST(rr,C)}, {ST(bm,C)})",
    "U3: ({ST(br,H)}, {ST(rm,H)})",
    "U4: ({ST(mech,E)})",
];

/// What an advanced subscriber receives on a state key, and what it is told it missed.
struct StateInbox {
    samples: mpsc::Receiver<Vec<u8>>,
    missed: mpsc::Receiver<u32>,
    _sub: bus::zenoh_ext::AdvancedSubscriber<()>,
    _misses: bus::zenoh_ext::SampleMissListener<()>,
}

async fn state_inbox(s: &Session, key: &str) -> StateInbox {
    let (tx, samples) = mpsc::channel();
    let (miss_tx, missed) = mpsc::channel();
    // `bus::state::subscriber` with a callback instead of a channel: the same options.
    use bus::zenoh_ext::AdvancedSubscriberBuilderExt;
    let sub = s
        .declare_subscriber(key.to_string())
        .history(bus::zenoh_ext::HistoryConfig::default().detect_late_publishers())
        .recovery(bus::zenoh_ext::RecoveryConfig::default().heartbeat())
        .subscriber_detection()
        .callback(move |x| {
            let _ = tx.send(x.payload().to_bytes().into_owned());
        })
        .await
        .unwrap();
    let misses = sub
        .sample_miss_listener()
        .callback(move |m| {
            let _ = miss_tx.send(m.nb());
        })
        .await
        .unwrap();
    StateInbox { samples, missed, _sub: sub, _misses: misses }
}

/// The first message of type `T` from `rx` that satisfies `f`, within `secs`.
fn first<T: serde::de::DeserializeOwned>(rx: &mpsc::Receiver<Vec<u8>>, secs: f64, f: impl Fn(&T) -> bool) -> Option<T> {
    let end = Instant::now() + Duration::from_secs_f64(secs);
    while let Some(left) = end.checked_duration_since(Instant::now()) {
        if let Ok(bytes) = rx.recv_timeout(left)
            && let Ok(x) = serde_json::from_slice::<T>(&bytes)
            && f(&x)
        {
            return Some(x);
        }
    }
    None
}

async fn daemon() -> BenchDaemon {
    BenchDaemon::start(&root().join("missions/rescue"), |_| {}).await.unwrap()
}

async fn peer_of(endpoint: &str) -> Session {
    bus::open(&bus::BusConfig::peer_connecting(endpoint)).await.unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_dashboard_that_joins_after_the_conversation_gets_the_posterior_and_the_committed_plan_at_once() {
    let d = daemon().await;
    let team = peer_of(&d.endpoint).await;
    // A plain subscriber from the start: it must go on receiving summaries as it always did.
    let (plain, _plain_sub) = summaries(&team, "huddle/late/posterior").await;
    for u in UTTERANCES {
        team.put("huddle/late/utterance", u).await.unwrap();
    }
    let latest = query_until(&team, "late", 60, |s| s.utterances == UTTERANCES.len()).await;
    wait(&plain, 10, "a plain subscriber's summary of every utterance", |s| s.utterances == UTTERANCES.len());
    let replies = team.get("huddle/late/commit").payload(r#"{"id":"c1","force":true}"#).timeout(Duration::from_secs(10)).await.unwrap();
    let committed: CommittedPlan = serde_json::from_slice(&replies.recv_async().await.unwrap().result().unwrap().payload().to_bytes()).unwrap();

    // The dashboard opens its session after all of that.
    let dashboard = peer_of(&d.endpoint).await;
    let joined = Instant::now();
    let posterior = state_inbox(&dashboard, "huddle/late/posterior").await;
    let commits = state_inbox(&dashboard, "huddle/*/committed").await;
    let got: PosteriorSummary = first(&posterior.samples, 5.0, |s: &PosteriorSummary| s.utterances == UTTERANCES.len())
        .expect("a late advanced subscriber gets the current posterior");
    assert!(got.utterances >= latest.utterances);
    let got: CommittedPlan =
        first(&commits.samples, 5.0, |_: &CommittedPlan| true).expect("a late advanced subscriber gets the committed plan");
    assert_eq!((got.seq, got.plan.to_string()), (committed.seq, committed.plan.to_string()));
    eprintln!("caught up {:?} after joining", joined.elapsed());
    assert!(posterior.missed.try_recv().is_err(), "joining late is not a miss");

    for s in [dashboard, team] {
        s.close().await.unwrap();
    }
    d.stop().await.unwrap();
}

/// A router that connects to the daemon; the dashboard is its client, so closing the router
/// cuts the dashboard off while the daemon and the team go on.
async fn router(port: u16, daemon: &str) -> Session {
    let mut b = bus::BusConfig::router_listening(&format!("tcp/127.0.0.1:{port}"));
    b.connect = vec![daemon.to_string()];
    open_router(bus::zenoh_config(&b).unwrap()).await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_dashboard_cut_off_mid_stream_is_told_it_missed_summaries_and_catches_up() {
    let d = daemon().await;
    let team = peer_of(&d.endpoint).await;
    let port = bus::free_loopback_port();
    let r = router(port, &d.endpoint).await;
    let dashboard = bus::open(&bus::BusConfig::client_of(&format!("tcp/127.0.0.1:{port}"))).await.unwrap();
    let posterior = state_inbox(&dashboard, "huddle/cut/posterior").await;
    let (plain, _plain_sub) = summaries(&dashboard, "huddle/cut/posterior").await;

    team.put("huddle/cut/utterance", UTTERANCES[0]).await.unwrap();
    first(&posterior.samples, 30.0, |s: &PosteriorSummary| s.utterances == 1).expect("the first summary, while connected");
    wait(&plain, 10, "the first summary, on the plain subscriber", |s| s.utterances == 1);

    // The dashboard's link goes; the conversation goes on without it.
    r.close().await.unwrap();
    for u in &UTTERANCES[1..] {
        team.put("huddle/cut/utterance", *u).await.unwrap();
        query_until(&team, "cut", 30, |s| s.utterances >= 2).await;
    }
    query_until(&team, "cut", 60, |s| s.utterances == UTTERANCES.len()).await;
    while posterior.samples.try_recv().is_ok() {}

    // The link comes back: the dashboard's client reconnects on its own.
    let r = router(port, &d.endpoint).await;
    let back = Instant::now();
    let caught_up = first(&posterior.samples, 30.0, |s: &PosteriorSummary| s.utterances == UTTERANCES.len());
    assert!(caught_up.is_some(), "after the link came back the advanced subscriber has the current posterior");
    let missed = posterior.missed.recv_timeout(Duration::from_secs(10)).expect("the dashboard is told it missed summaries");
    assert!(missed >= 1, "a miss counts the samples missed: {missed}");
    eprintln!("caught up {:?} after the link came back; told of {missed} missed summaries", back.elapsed());

    for s in [dashboard, team, r] {
        s.close().await.unwrap();
    }
    d.stop().await.unwrap();
}
