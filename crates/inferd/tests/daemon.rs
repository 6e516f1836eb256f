//! The daemon over real Zenoh sessions on loopback: dialogues in, summaries and commits out,
//! bad input reported without harm, missions kept apart, the recording readable.

mod common;

use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};

use common::{log_posterior, query_until, root};
use inferd::benchdaemon::BenchDaemon;
use inferd::daemon::Config;
use inference::model::{Model, Params, Prior};
use mission::Mission;
use protocol::Dialogue;
use protocol::messages::{CommittedPlan, ErrorMessage, PosteriorSummary};
use zenoh::Session;

/// The bench daemon on the rescue mission, with the tests' conveniences.
struct Daemon(BenchDaemon);

impl Daemon {
    async fn start(tweak: impl FnOnce(&mut Config)) -> Daemon {
        Daemon(BenchDaemon::start(&root().join("missions/rescue"), tweak).await.unwrap())
    }

    /// A daemon on an existing journal directory (another daemon's, stopped).
    async fn start_on(journal: tempfile::TempDir, tweak: impl FnOnce(&mut Config)) -> Daemon {
        Daemon(BenchDaemon::start_on(&root().join("missions/rescue"), journal, tweak).await.unwrap())
    }

    async fn client(&self) -> Session {
        bus::open(&bus::BusConfig::peer_connecting(&self.0.endpoint)).await.unwrap()
    }

    async fn stop(self) {
        self.0.stop().await.unwrap();
    }

    /// Stops the daemon, handing back its journal directory.
    async fn stop_keeping_journal(self) -> tempfile::TempDir {
        self.0.stop_keeping_journal().await.unwrap()
    }

    fn journal_lines(&self, mission: &str) -> usize {
        std::fs::read_to_string(self.0.journal().join(format!("{mission}.journal"))).map_or(0, |s| s.lines().count())
    }
}

/// Collects JSON messages from a key.
struct Inbox<T> {
    rx: std::sync::mpsc::Receiver<T>,
    _sub: zenoh::pubsub::Subscriber<()>,
}

async fn inbox<T: serde::de::DeserializeOwned + Send + 'static>(s: &Session, key: &str) -> Inbox<T> {
    let (tx, rx) = std::sync::mpsc::channel();
    let sub = s
        .declare_subscriber(key)
        .callback(move |sample| {
            if let Ok(v) = serde_json::from_slice::<T>(&sample.payload().to_bytes()) {
                let _ = tx.send(v);
            }
        })
        .await
        .unwrap();
    Inbox { rx, _sub: sub }
}

impl<T> Inbox<T> {
    /// Waits until a message satisfies `f`, returning it.
    async fn wait_for(&self, what: &str, timeout: Duration, mut f: impl FnMut(&T) -> bool) -> T {
        let end = Instant::now() + timeout;
        loop {
            while let Ok(v) = self.rx.try_recv() {
                if f(&v) {
                    return v;
                }
            }
            assert!(Instant::now() < end, "timed out waiting for {what}");
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }

    fn drain(&self) -> Vec<T> {
        self.rx.try_iter().collect()
    }
}

/// Puts as a client that must not lose its input would: Zenoh's default drops a message whose
/// transmission queue stays full for a millisecond, which on a loaded machine (the suite's
/// other daemons sampling) lost the lines sent right behind a large one. The tests are of the
/// daemon, not of the transport's drop policy.
async fn put(s: &Session, key: &str, payload: impl Into<zenoh::bytes::ZBytes>) {
    s.put(key, payload).congestion_control(zenoh::qos::CongestionControl::Block).await.unwrap();
}

fn corpus_session() -> (Dialogue, protocol::Plan) {
    let mission = Mission::load(root().join("missions/rescue")).unwrap();
    let s = inference::corpus::generate(&mission, 1, 3).unwrap().remove(0);
    (s.dialogue, s.truth)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_dialogue_in_gives_the_batch_answer_out_then_a_commit() {
    let d = Daemon::start(|_| {}).await;
    let s = d.client().await;
    let summaries: Inbox<PosteriorSummary> = inbox(&s, "huddle/alpha/posterior").await;
    let committed: Inbox<CommittedPlan> = inbox(&s, "huddle/alpha/committed").await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    let (dialogue, _truth) = corpus_session();
    for (i, line) in dialogue.lines().iter().enumerate() {
        let msg = serde_json::json!({ "id": format!("u{i}"), "label": line.label, "utterance": line.utterance });
        put(&s, "huddle/alpha/utterance", &msg.to_string()).await;
        summaries.wait_for("a summary reflecting it", Duration::from_secs(10), |x| x.utterances == i + 1).await;
    }
    let last = summaries
        .wait_for("a settled summary", Duration::from_secs(60), |x| x.utterances == dialogue.len() && x.diagnostics.settled())
        .await;
    // The batch answer on the whole dialogue, with the same model.
    let mission = Arc::new(Mission::load(root().join("missions/rescue")).unwrap());
    let mut model = Model::new(mission.clone(), Prior::Pddl(mission.task().clone()), Params::default());
    for u in dialogue.utterances() {
        model.add_utterance(u).unwrap();
    }
    let run = inference::sampler::run_marginal(&model, &inference::sampler::Schedule::marginal(), 1);
    let batch = model.to_plan(&run.map.0);
    let (live_lp, batch_lp) = (log_posterior(&dialogue, &last.plan), log_posterior(&dialogue, &batch));
    assert!(
        last.plan == batch || (live_lp - batch_lp).abs() < 1.0,
        "live {} ({live_lp:.2}) vs batch {batch} ({batch_lp:.2})",
        last.plan
    );
    // The plan can be queried.
    let replies = s.get("huddle/alpha/plan").await.unwrap();
    let reply = replies.recv_async().await.unwrap();
    let queried: PosteriorSummary = serde_json::from_slice(&reply.result().unwrap().payload().to_bytes()).unwrap();
    assert_eq!(queried.utterances, dialogue.len());
    // Commit the best plan, as a query that answers with the commit.
    let replies = s.get("huddle/alpha/commit").payload(r#"{"by":"test","force":true}"#).await.unwrap();
    let reply = replies.recv_async().await.unwrap();
    let c: CommittedPlan = serde_json::from_slice(&reply.result().unwrap().payload().to_bytes()).unwrap();
    assert_eq!(c.plan, queried.plan);
    assert_eq!(c.by.as_deref(), Some("test"));
    let published = committed.wait_for("committed", Duration::from_secs(5), |x| x.seq == c.seq).await;
    assert_eq!(published.actions.len(), c.plan.steps().len());
    s.close().await.unwrap();
    d.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_plan_query_it_cannot_answer_gets_an_error_message_only_the_asker_sees() {
    let d = Daemon::start(|_| {}).await;
    let s = d.client().await;
    let errors: Inbox<ErrorMessage> = inbox(&s, "huddle/**/errors").await;
    let at_daemons: Inbox<ErrorMessage> = inbox(&s, "huddle/@daemons/errors").await;
    tokio::time::sleep(Duration::from_millis(200)).await;
    for (key, reason, detail) in [
        ("huddle/zulu/plan", "no_summary", "no summary of mission zulu yet"),
    ] {
        let replies = s.get(key).await.unwrap();
        let reply = replies.recv_async().await.unwrap_or_else(|_| panic!("{key}: no reply"));
        let err = reply.result().expect_err("an error reply");
        let e: ErrorMessage = serde_json::from_slice(&err.payload().to_bytes()).expect("ErrorMessage JSON");
        assert_eq!((e.key.as_str(), e.reason.as_str()), (key, reason));
        assert!(e.detail.contains(detail), "{key}: {}", e.detail);
    }
    // A question is not an input: nothing on `errors`. A bad put after the queries is; the
    // daemon publishes in order, so an error about the queries would arrive before its error.
    put(&s, "huddle/zulu/utterance", "({ST(zz,B)})").await;
    let mut before = Vec::new();
    let published = errors
        .wait_for("the bad put's error", Duration::from_secs(5), |e| {
            let ours = e.key == "huddle/zulu/utterance";
            if !ours {
                before.push(e.key.clone());
            }
            ours
        })
        .await;
    assert_eq!(published.reason, "unknown_predicate");
    assert!(before.is_empty(), "errors published for queries: {before:?}");
    assert!(at_daemons.drain().is_empty());
    s.close().await.unwrap();
    d.stop().await;
}

/// A plan query's error reply, as an `ErrorMessage`.
async fn plan_query_error(s: &Session, mission: &str) -> ErrorMessage {
    let key = format!("huddle/{mission}/plan");
    let replies = s.get(&key).await.unwrap();
    let reply = replies.recv_async().await.unwrap_or_else(|_| panic!("{key}: no reply"));
    let err = reply.result().expect_err("an error reply");
    serde_json::from_slice(&err.payload().to_bytes()).expect("ErrorMessage JSON")
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_daemon_unloads_the_mission_idle_longest_and_reloads_it_whole_on_its_next_input() {
    let d = Daemon::start(|c| c.limits.max_missions = 2).await;
    let s = d.client().await;
    let errors: Inbox<ErrorMessage> = inbox(&s, "huddle/**/errors").await;
    let summaries: Inbox<PosteriorSummary> = inbox(&s, "huddle/*/posterior").await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    // `stopped`: the mission's last summary until its next input — it is idle, so unloadable.
    let settled = |mission: &'static str, utterances: usize| move |x: &PosteriorSummary| x.mission == mission && x.utterances == utterances && x.diagnostics.stopped;
    // alpha, then beta, each at rest before the next arrives.
    put(&s, "huddle/alpha/utterance", "({ST(rr,B), ST(br,G)}, {ST(rm,B)})").await;
    summaries.wait_for("alpha at rest", Duration::from_secs(60), settled("alpha", 1)).await;
    put(&s, "huddle/beta/utterance", "({ST(rr,D)})").await;
    summaries.wait_for("beta at rest", Duration::from_secs(60), settled("beta", 1)).await;
    // The daemon is full: gamma is taken, and alpha, idle longest, is unloaded to make room.
    put(&s, "huddle/gamma/utterance", "({ST(br,E)})").await;
    summaries.wait_for("gamma at rest", Duration::from_secs(60), settled("gamma", 1)).await;
    let e = plan_query_error(&s, "alpha").await;
    assert_eq!(e.reason, "unloaded");
    assert!(e.detail.contains("mission alpha is unloaded"), "{}", e.detail);
    // A bad utterance for a new mission is refused before it takes a place: beta stays.
    put(&s, "huddle/zulu/utterance", "({ST(zz,B)})").await;
    errors.wait_for("zulu refused", Duration::from_secs(10), |e| e.key == "huddle/zulu/utterance" && e.reason == "unknown_predicate").await;
    query_until(&s, "beta", 5, |x| x.utterances == 1).await;
    // alpha's next utterance reloads it from its journal with what it had: both utterances
    // count, and the first one's predicates are in its universe. beta, idle longest now, goes.
    put(&s, "huddle/alpha/utterance", "({ST(rr,D)})").await;
    let alpha = summaries.wait_for("alpha reloaded", Duration::from_secs(60), settled("alpha", 2)).await;
    let universe: std::collections::BTreeSet<String> = alpha.marginals.iter().map(|m| m.predicate.to_string()).collect();
    for p in ["ST(rr,B)", "ST(br,G)", "ST(rm,B)", "ST(rr,D)"] {
        assert!(universe.contains(p), "{p} in alpha's reloaded universe {universe:?}");
    }
    assert_eq!(plan_query_error(&s, "beta").await.reason, "unloaded");
    let replies = s.get("huddle/gamma/plan").await.unwrap();
    assert!(replies.recv_async().await.unwrap().result().is_ok(), "gamma stayed in memory");
    // Nothing was refused, and the journals hold every input once.
    assert!(errors.drain().is_empty());
    assert_eq!((d.journal_lines("alpha"), d.journal_lines("beta"), d.journal_lines("gamma")), (2, 1, 1));
    s.close().await.unwrap();
    d.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_daemon_whose_missions_all_sample_refuses_a_new_one_and_takes_it_once_one_rests() {
    let d = Daemon::start(|c| c.limits.max_missions = 1).await;
    let s = d.client().await;
    let errors: Inbox<ErrorMessage> = inbox(&s, "huddle/**/errors").await;
    let summaries: Inbox<PosteriorSummary> = inbox(&s, "huddle/*/posterior").await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    // A whole conversation at once: alpha samples for a good while after its last utterance.
    let (dialogue, _) = corpus_session();
    for line in dialogue.lines() {
        put(&s, "huddle/alpha/utterance", &line.utterance.to_string()).await;
    }
    put(&s, "huddle/bravo/utterance", "({ST(rr,B)})").await;
    let e = errors.wait_for("bravo refused", Duration::from_secs(10), |e| e.key == "huddle/bravo/utterance").await;
    assert_eq!(e.reason, "limit");
    assert!(e.detail.contains("every one is busy"), "{}", e.detail);
    let n = dialogue.len();
    summaries.wait_for("alpha at rest", Duration::from_secs(90), |x| x.mission == "alpha" && x.utterances == n && x.diagnostics.stopped).await;
    // The sender saw the refusal and sends again: now alpha is idle and gives up its place.
    put(&s, "huddle/bravo/utterance", "({ST(rr,B)})").await;
    summaries.wait_for("bravo's summary", Duration::from_secs(30), |x| x.mission == "bravo" && x.utterances == 1).await;
    assert_eq!((d.journal_lines("alpha"), d.journal_lines("bravo")), (n, 1));
    s.close().await.unwrap();
    d.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_daemon_restarted_on_more_journalled_missions_than_it_holds_resumes_the_newest_and_loads_the_rest_on_demand() {
    let d = Daemon::start(|_| {}).await;
    let s = d.client().await;
    let summaries: Inbox<PosteriorSummary> = inbox(&s, "huddle/*/posterior").await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    for (mission, utterance) in [("alpha", "({ST(rr,B)})"), ("beta", "({ST(br,G)})"), ("gamma", "({ST(rm,B)})")] {
        put(&s, &format!("huddle/{mission}/utterance"), utterance).await;
        summaries.wait_for(mission, Duration::from_secs(30), |x| x.mission == mission && x.utterances == 1).await;
        tokio::time::sleep(Duration::from_millis(20)).await; // journal times order the missions
    }
    s.close().await.unwrap();
    let journal = d.stop_keeping_journal().await;

    let d = Daemon::start_on(journal, |c| c.limits.max_missions = 2).await;
    let s = d.client().await;
    let summaries: Inbox<PosteriorSummary> = inbox(&s, "huddle/*/posterior").await;
    let errors: Inbox<ErrorMessage> = inbox(&s, "huddle/**/errors").await;
    // beta and gamma, the newest, are resumed; alpha waits on disk.
    for mission in ["beta", "gamma"] {
        // Until both stop sampling neither may be unloaded, and alpha would be refused.
        let x = query_until(&s, mission, 30, |x| x.diagnostics.stopped).await;
        assert_eq!(x.utterances, 1, "{mission} resumed from its journal");
    }
    assert_eq!(plan_query_error(&s, "alpha").await.reason, "unloaded");
    put(&s, "huddle/alpha/utterance", "({ST(rr,D)})").await;
    let alpha = summaries.wait_for("alpha loaded", Duration::from_secs(30), |x| x.mission == "alpha" && x.utterances == 2).await;
    assert!(alpha.marginals.iter().any(|m| m.predicate.to_string() == "ST(rr,B)"), "alpha's journalled utterance is in");
    assert!(errors.drain().is_empty());
    s.close().await.unwrap();
    d.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_wildcard_plan_query_gets_one_summary_per_mission_it_covers() {
    let d = Daemon::start(|_| {}).await;
    let s = d.client().await;
    let errors: Inbox<ErrorMessage> = inbox(&s, "huddle/**/errors").await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    for (mission, utterance) in [("alpha-1", "({ST(rr,B)})"), ("alpha-2", "({ST(br,G)})"), ("bravo", "({ST(rm,B)})")] {
        put(&s, &format!("huddle/{mission}/utterance"), utterance).await;
        query_until(&s, mission, 30, |x| x.utterances == 1).await;
    }
    // (query, the missions whose summaries come back)
    for (query, want) in [
        ("huddle/*/plan", &["alpha-1", "alpha-2", "bravo"][..]),
        ("huddle/alpha-$*/plan", &["alpha-1", "alpha-2"][..]),
        ("huddle/charlie-$*/plan", &[][..]),
    ] {
        let replies = s.get(query).timeout(Duration::from_secs(5)).await.unwrap();
        let mut got = Vec::new();
        while let Ok(r) = replies.recv_async().await {
            let sample = r.result().unwrap_or_else(|e| panic!("{query}: an error reply {e:?}"));
            let x: PosteriorSummary = serde_json::from_slice(&sample.payload().to_bytes()).unwrap();
            assert_eq!(sample.key_expr().as_str(), format!("huddle/{}/plan", x.mission), "each reply on its mission's key");
            got.push(x.mission);
        }
        got.sort();
        assert_eq!(got, want, "{query}");
    }
    assert!(errors.drain().is_empty(), "a question is not an input");
    s.close().await.unwrap();
    d.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn two_missions_at_once_stay_apart() {
    let d = Daemon::start(|_| {}).await;
    let s = d.client().await;
    let a: Inbox<PosteriorSummary> = inbox(&s, "huddle/alpha/posterior").await;
    let b: Inbox<PosteriorSummary> = inbox(&s, "huddle/bravo/posterior").await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    put(&s, "huddle/alpha/utterance", "({ST(rr,B)}, {ST(rm,B)})").await;
    put(&s, "huddle/bravo/utterance", "({ST(br,G)})").await;
    put(&s, "huddle/bravo/utterance", "({ST(br,F)}, {ST(mech,G)})").await;
    let sa = a.wait_for("alpha", Duration::from_secs(10), |x| x.utterances == 1).await;
    let sb = b.wait_for("bravo", Duration::from_secs(10), |x| x.utterances == 2).await;
    let names = |s: &PosteriorSummary| s.marginals.iter().map(|m| m.predicate.to_string()).collect::<Vec<_>>();
    assert_eq!(names(&sa), ["ST(rr,B)", "ST(rm,B)"]);
    assert_eq!(names(&sb), ["ST(br,G)", "ST(br,F)", "ST(mech,G)"]);
    assert_eq!((sa.mission.as_str(), sb.mission.as_str()), ("alpha", "bravo"));
    s.close().await.unwrap();
    d.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_kind_of_bad_input_gets_an_error_and_changes_nothing() {
    let d = Daemon::start(|c| c.limits.max_payload_bytes = 2048).await;
    let s = d.client().await;
    let errors: Inbox<ErrorMessage> = inbox(&s, "huddle/**/errors").await;
    let summaries: Inbox<PosteriorSummary> = inbox(&s, "huddle/alpha/posterior").await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    put(&s, "huddle/alpha/utterance", "({ST(rr,B)})").await;
    let before = summaries.wait_for("the first summary", Duration::from_secs(10), |x| x.utterances == 1).await;
    let journal_before = d.journal_lines("alpha");
    let big = format!("({{{}}})", vec!["ST(rr,B)"; 400].join(", "));
    let cases: &[(&str, &str, &str)] = &[
        ("huddle/alpha/utterance", r#"{"utterance": [["ST(rr,B)"]"#, "malformed_json"),
        ("huddle/alpha/utterance", r#"{"utterance": [["ST(rr,B)"]], "extra": 1}"#, "malformed_json"),
        ("huddle/alpha/utterance", "({ST(rr,B)}", "bad_notation"),
        ("huddle/alpha/utterance", "({GO(rr,B)})", "unknown_predicate"),
        ("huddle/alpha/utterance", "({ST(zz,B)})", "unknown_predicate"),
        ("huddle/alpha/utterance", &big, "oversize"),
        ("huddle/alpha/utternace", "({ST(rr,B)})", "bad_key"),
        ("huddle/alpha/commit", "({ST(rr,Q)})", "unknown_predicate"),
        ("huddle/alpha/commit", "({ST(rm,B)})", "invalid_plan"),
    ];
    for (key, payload, reason) in cases {
        put(&s, key, *payload).await;
        let e = errors.wait_for(reason, Duration::from_secs(5), |e| e.reason == *reason).await;
        assert_eq!(e.key, *key);
        assert!(!e.detail.is_empty());
    }
    // The daemon goes on: a good utterance is still taken, and nothing bad was journalled.
    assert_eq!(d.journal_lines("alpha"), journal_before);
    put(&s, "huddle/alpha/utterance", "({ST(rm,B)})").await;
    let after = summaries.wait_for("the next summary", Duration::from_secs(10), |x| x.utterances == 2).await;
    assert!(after.seq > before.seq);
    assert_eq!(d.journal_lines("alpha"), journal_before + 1);
    s.close().await.unwrap();
    d.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_limit_is_enforced_with_an_error_that_names_it_and_keeps_what_was_accepted() {
    let d = Daemon::start(|c| {
        c.limits.max_predicates_per_utterance = 3;
        c.limits.max_utterances_per_mission = 3;
        c.limits.max_universe = 5;
    })
    .await;
    let s = d.client().await;
    let errors: Inbox<ErrorMessage> = inbox(&s, "huddle/**/errors").await;
    let summaries: Inbox<PosteriorSummary> = inbox(&s, "huddle/*/posterior").await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    // (key, payload, the error's detail must contain this; None: accepted)
    let cases: &[(&str, &str, Option<&str>)] = &[
        ("huddle/alpha/utterance", "({ST(rr,A), ST(rr,B), ST(rr,C), ST(rr,D)})", Some("the limit is 3")),
        ("huddle/alpha/utterance", "({ST(rr,A), ST(rr,B)}, {ST(rr,C)})", None),
        ("huddle/alpha/utterance", "({ST(br,E), ST(br,F)}, {ST(br,G), ST(br,H)})", Some("the limit is 3")),
        ("huddle/alpha/utterance", "({ST(br,E), ST(br,F)}, {ST(br,G)})", Some("the universe would grow to 6 predicates; the limit is 5")),
        ("huddle/alpha/utterance", "({ST(br,E), ST(br,F)})", None),
        ("huddle/alpha/utterance", "({ST(rr,A)})", None),
        ("huddle/alpha/utterance", "({ST(rr,B)})", Some("has 3 utterances, its limit")),
        ("huddle/beta/utterance", "({ST(rr,B)})", None),
    ];
    for (key, payload, refusal) in cases {
        put(&s, key, *payload).await;
        let mission = protocol::keys::parse(key).unwrap().0.to_string();
        match refusal {
            Some(want) => {
                let e = errors.wait_for(want, Duration::from_secs(5), |e| e.key == *key).await;
                assert_eq!(e.reason, "limit", "{key} {payload}: {e:?}");
                assert!(e.detail.contains(want), "{key} {payload}: {}", e.detail);
            }
            None => {
                let _ = summaries.wait_for(payload, Duration::from_secs(10), |x| x.mission == mission && x.diagnostics.samples > 0).await;
            }
        }
    }
    // What was accepted is all there: three utterances of alpha, one of beta.
    assert_eq!(d.journal_lines("alpha"), 3);
    assert_eq!(d.journal_lines("beta"), 1);
    let replies = s.get("huddle/alpha/plan").timeout(Duration::from_secs(5)).await.unwrap();
    let alpha: PosteriorSummary = serde_json::from_slice(&replies.recv_async().await.unwrap().result().unwrap().payload().to_bytes()).unwrap();
    assert_eq!(alpha.utterances, 3);
    assert_eq!(alpha.marginals.len(), 5, "the universe stopped at its limit");
    s.close().await.unwrap();
    d.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_disk_refuses_utterances_with_an_error_and_takes_them_again_when_space_returns() {
    let d = Daemon::start(|_| {}).await;
    // The kernel's "disk full": every write to /dev/full fails with ENOSPC.
    let path = d.0.journal().join("delta.journal");
    std::os::unix::fs::symlink("/dev/full", &path).unwrap();
    let s = d.client().await;
    let errors: Inbox<ErrorMessage> = inbox(&s, "huddle/delta/errors").await;
    let summaries: Inbox<PosteriorSummary> = inbox(&s, "huddle/*/posterior").await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    put(&s, "huddle/delta/utterance", r#"{"id":"d1","utterance":[["ST(rr,B)"]]}"#).await;
    let e = errors.wait_for("the journal error", Duration::from_secs(10), |e| e.reason == "journal").await;
    assert!(e.detail.contains("not accepted") && e.detail.to_lowercase().contains("space"), "{}", e.detail);
    assert!(e.payload.contains("d1"), "the error carries the refused input");
    // Other missions, on other files, go on.
    put(&s, "huddle/echo/utterance", "({ST(br,G)})").await;
    summaries.wait_for("echo's summary", Duration::from_secs(10), |x| x.mission == "echo" && x.utterances == 1).await;
    assert!(summaries.drain().iter().all(|x| x.mission != "delta"), "nothing refused is reflected");
    // Space returns: the same utterance (its sender saw the error) is taken, once.
    std::fs::remove_file(&path).unwrap();
    put(&s, "huddle/delta/utterance", r#"{"id":"d1","utterance":[["ST(rr,B)"]]}"#).await;
    summaries.wait_for("delta's summary", Duration::from_secs(10), |x| x.mission == "delta" && x.utterances == 1).await;
    assert_eq!(d.journal_lines("delta"), 1);
    s.close().await.unwrap();
    d.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_replayed_utterance_id_is_applied_once() {
    let d = Daemon::start(|_| {}).await;
    let s = d.client().await;
    let summaries: Inbox<PosteriorSummary> = inbox(&s, "huddle/alpha/posterior").await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    for _ in 0..3 {
        put(&s, "huddle/alpha/utterance", r#"{"id":"same","utterance":[["ST(rr,B)"]]}"#).await;
    }
    put(&s, "huddle/alpha/utterance", r#"{"id":"other","utterance":[["ST(br,G)"]]}"#).await;
    summaries.wait_for("two utterances", Duration::from_secs(10), |x| x.utterances == 2).await;
    tokio::time::sleep(Duration::from_millis(500)).await;
    assert!(summaries.drain().iter().all(|x| x.utterances <= 2));
    assert_eq!(d.journal_lines("alpha"), 2);
    s.close().await.unwrap();
    d.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_recording_holds_the_operators_entities_and_timelines() {
    let rrd = tempfile::tempdir().unwrap();
    let path = rrd.path().join("live.rrd");
    let p2 = path.clone();
    let d = Daemon::start(move |c| c.rerun.save = Some(p2)).await;
    let s = d.client().await;
    let summaries: Inbox<PosteriorSummary> = inbox(&s, "huddle/alpha/posterior").await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    put(&s, "huddle/alpha/utterance", "U1: ({ST(rr,B), ST(br,G)}, {ST(rm,B)})").await;
    put(&s, "huddle/alpha/utterance", "U2: ({ST(rr,D)})").await;
    summaries.wait_for("a summary", Duration::from_secs(10), |x| x.utterances == 2).await;
    put(&s, "huddle/alpha/commit", r#"{"force": true}"#).await;
    tokio::time::sleep(Duration::from_millis(800)).await;
    s.close().await.unwrap();
    d.stop().await;
    let (entities, has_footer) = read_rrd(&path);
    assert!(has_footer, "the recording is complete");
    for (entity, timeline) in [
        ("/missions/alpha/dialogue", "utterance"),
        ("/missions/alpha/trace/log_posterior", "sample"),
        ("/missions/alpha/trace/acceptance", "wall_time"),
        ("/missions/alpha/inclusion/bars", "utterance"),
        ("/missions/alpha/inclusion/predicates", "utterance"),
        ("/missions/alpha/step_marginal/cells", "sample"),
        ("/missions/alpha/step_marginal/predicates", "sample"),
        ("/missions/alpha/step_marginal/steps", "sample"),
        ("/missions/alpha/plan/actions", "utterance"),
        ("/missions/alpha/plan_text", "utterance"),
        ("/missions/alpha/questions", "utterance"),
        ("/missions/alpha/committed/actions", "utterance"),
        ("/missions/alpha/committed_text", "utterance"),
    ] {
        let tl = entities.get(&(false, entity.to_string())).unwrap_or_else(|| panic!("no {entity} in {:?}", entities.keys()));
        assert!(tl.contains(timeline), "{entity} lacks timeline {timeline}: {tl:?}");
    }
    assert!(entities.keys().any(|(blueprint, _)| *blueprint), "a blueprint is in the recording");
}

/// (is blueprint, entity path) → timeline names, and whether the footer is there.
fn read_rrd(path: &Path) -> (std::collections::BTreeMap<(bool, String), std::collections::BTreeSet<String>>, bool) {
    use recording::rerun::external::re_log_encoding::DecoderApp;
    use recording::rerun::log::{Chunk, LogMsg};
    let mut out: std::collections::BTreeMap<(bool, String), std::collections::BTreeSet<String>> = Default::default();
    let file = std::io::BufReader::new(std::fs::File::open(path).unwrap());
    let mut it = DecoderApp::decode_eager(file).unwrap();
    for msg in &mut it {
        if let LogMsg::ArrowMsg(store, arrow) = msg.unwrap() {
            let chunk = Chunk::from_arrow_msg(&arrow).unwrap();
            out.entry((store.is_blueprint(), chunk.entity_path().to_string()))
                .or_default()
                .extend(chunk.timelines().keys().map(|t| t.as_str().to_string()));
        }
    }
    let footer = !it.rrd_manifests().unwrap().is_empty();
    (out, footer)
}

/// Streams `dialogue` into mission `m` of a daemon `gap` apart without waiting for summaries, and
/// returns every summary up to the one that says sampling stopped with all of it.
async fn stream_until_stopped(s: &Session, m: &str, dialogue: &Dialogue, gap: Duration) -> Vec<PosteriorSummary> {
    let summaries: Inbox<PosteriorSummary> = inbox(s, &format!("huddle/{m}/posterior")).await;
    tokio::time::sleep(Duration::from_millis(200)).await;
    for (i, line) in dialogue.lines().iter().enumerate() {
        let msg = serde_json::json!({ "id": format!("u{i}"), "utterance": line.utterance });
        put(s, &format!("huddle/{m}/utterance"), &msg.to_string()).await;
        tokio::time::sleep(gap).await;
    }
    let mut seen = Vec::new();
    let end = Instant::now() + Duration::from_secs(120);
    loop {
        seen.extend(summaries.drain());
        if seen.last().is_some_and(|x| x.utterances == dialogue.len() && x.diagnostics.stopped) {
            return seen;
        }
        assert!(Instant::now() < end, "mission {m} never stopped sampling");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// `inferd infer`'s answer (the default sampler and budget) on the whole dialogue, and its log
/// posterior.
fn offline(dialogue: &Dialogue) -> (protocol::Plan, f64) {
    let mission = Arc::new(Mission::load(root().join("missions/rescue")).unwrap());
    let mut model = Model::new(mission.clone(), Prior::Pddl(mission.task().clone()), Params::default());
    for u in dialogue.utterances() {
        model.add_utterance(u).unwrap();
    }
    let run = inference::sampler::run_marginal(&model, &inference::sampler::Schedule::marginal(), 1);
    let plan = model.to_plan(&run.map.0);
    let lp = log_posterior(dialogue, &plan);
    (plan, lp)
}

/// A summary that calls itself converged never holds an invalid plan while a valid one has been
/// seen (the s07 failure: four chains agreeing on an invalid region, reported converged).
fn assert_never_converged_on_an_invalid_plan(summaries: &[PosteriorSummary]) {
    for x in summaries {
        let d = &x.diagnostics;
        let invalid = x.validation.as_ref().is_some_and(|r| !r.is_valid());
        assert!(
            !(d.converged && invalid && d.best_valid_log_posterior.is_some()),
            "summary {} calls an invalid plan converged while a valid one ({:?}) was seen: {}",
            x.seq,
            d.best_valid_log_posterior,
            x.plan
        );
        assert_eq!(d.converged, d.not_converged.is_empty(), "converged exactly when no reason says otherwise: {:?}", d.not_converged);
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn streamed_fast_the_live_plan_is_as_good_as_the_offline_one() {
    let d = Daemon::start(|_| {}).await;
    let s = d.client().await;
    let mission = Mission::load(root().join("missions/rescue")).unwrap();
    let sessions = inference::corpus::generate(&mission, 4, 2).unwrap();
    for (i, session) in sessions.iter().enumerate() {
        let m = format!("fast-{i}");
        let summaries = stream_until_stopped(&s, &m, &session.dialogue, Duration::from_millis(20)).await;
        assert_never_converged_on_an_invalid_plan(&summaries);
        let last = summaries.last().unwrap();
        let live = log_posterior(&session.dialogue, &last.plan);
        let (batch, batch_lp) = offline(&session.dialogue);
        assert!(live >= batch_lp - 0.1, "{m}: live {} ({live:.2}) is worse than offline {batch} ({batch_lp:.2})", last.plan);
    }
    s.close().await.unwrap();
    d.stop().await;
}

/// The chains are led into an invalid region first — the crews' routes alone, which no valid
/// plan can hold without the inspections — and only then hear the inspections. Warm chains
/// would stay where the first utterances put them; the daemon must still end on a valid plan
/// (one exists, and the offline sampler finds it) and never call an invalid one converged.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn chains_that_start_in_an_invalid_region_are_not_reported_converged_there() {
    let d = Daemon::start(|_| {}).await;
    let s = d.client().await;
    let text = "\
        ({ST(rm,B), ST(bm,F)}, {ST(rm,C), ST(bm,H)})\n\
        ({ST(mech,G)}, {ST(mech,D)}, {ST(mech,E)}, {ST(mech,A)})\n\
        ({ST(rm,B)}, {ST(rm,C)})\n\
        ({ST(bm,F)}, {ST(bm,H)})\n\
        ({ST(mech,G), ST(rm,B)}, {ST(mech,D), ST(bm,F)})\n\
        ({ST(rr,B), ST(br,G)}, {ST(rr,D), ST(br,F)}, {ST(rr,C), ST(br,E)}, {ST(rr,A), ST(br,H)})\n";
    let dialogue: Dialogue = text.parse().unwrap();
    let summaries = stream_until_stopped(&s, "invalid-first", &dialogue, Duration::from_millis(20)).await;
    assert_never_converged_on_an_invalid_plan(&summaries);
    let (batch, batch_lp) = offline(&dialogue);
    let last = summaries.last().unwrap();
    let live = log_posterior(&dialogue, &last.plan);
    assert!(live >= batch_lp - 0.1, "live {} ({live:.2}) is worse than offline {batch} ({batch_lp:.2})", last.plan);
    s.close().await.unwrap();
    d.stop().await;
}

/// Asks the daemon's commit queryable; the committed plan, or the error it answered with.
async fn commit_get(s: &Session, mission: &str, request: &str) -> Result<CommittedPlan, ErrorMessage> {
    let replies = s.get(format!("huddle/{mission}/commit")).payload(request.to_string()).await.unwrap();
    let reply = replies.recv_async().await.expect("a reply to the commit");
    match reply.result() {
        Ok(sample) => Ok(serde_json::from_slice(&sample.payload().to_bytes()).expect("CommittedPlan JSON")),
        Err(e) => Err(serde_json::from_slice(&e.payload().to_bytes()).expect("ErrorMessage JSON")),
    }
}

/// A valid plan of the whole rescue, in notation.
const FULL: &str = "({ST(rr,B), ST(br,G)}, {ST(rr,D), ST(br,F), ST(rm,B), ST(mech,G)}, {ST(rr,C), ST(br,E), ST(bm,F), ST(mech,D)}, \
                    {ST(rr,A), ST(br,H), ST(rm,C), ST(mech,E)}, {ST(bm,H), ST(mech,A)})";

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_delete_on_an_input_key_is_refused_by_its_kind_and_commits_nothing() {
    let d = Daemon::start(|_| {}).await;
    let s = d.client().await;
    let errors: Inbox<ErrorMessage> = inbox(&s, "huddle/**/errors").await;
    let committed: Inbox<CommittedPlan> = inbox(&s, "huddle/alpha/committed").await;
    let summaries: Inbox<PosteriorSummary> = inbox(&s, "huddle/alpha/posterior").await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    put(&s, "huddle/alpha/utterance", "({ST(rr,B)})").await;
    summaries.wait_for("a posterior, so that there is a best plan to commit", Duration::from_secs(10), |x| x.utterances == 1).await;
    let journal_before = d.journal_lines("alpha");
    for (key, what) in [("huddle/alpha/commit", "a commit request"), ("huddle/alpha/utterance", "an utterance")] {
        s.delete(key).await.unwrap();
        let e = errors.wait_for("the refusal", Duration::from_secs(5), |e| e.key == key).await;
        assert_eq!(e.reason, "bad_kind", "{key}");
        assert!(e.detail.contains("a delete") && e.detail.contains(what), "{key}: {}", e.detail);
    }
    tokio::time::sleep(Duration::from_millis(300)).await;
    assert!(committed.drain().is_empty(), "a delete committed nothing");
    assert_eq!(d.journal_lines("alpha"), journal_before, "and journalled nothing");
    s.close().await.unwrap();
    d.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_repeated_commit_id_gets_the_first_answer_and_moves_no_robot_twice_even_after_a_restart() {
    let d = Daemon::start(|_| {}).await;
    let s = d.client().await;
    let committed: Inbox<CommittedPlan> = inbox(&s, "huddle/alpha/committed").await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    let request = serde_json::json!({ "id": "c-1", "by": "ops-desk", "plan": FULL.parse::<protocol::Plan>().unwrap() }).to_string();
    let first = commit_get(&s, "alpha", &request).await.expect("the plan is valid");
    for _ in 0..2 {
        assert_eq!(commit_get(&s, "alpha", &request).await.expect("the same answer"), first);
    }
    // A put with the same id is the same commit too.
    put(&s, "huddle/alpha/commit", &request).await;
    tokio::time::sleep(Duration::from_millis(500)).await;
    let published = committed.drain();
    assert_eq!(published.len(), 1, "published once: {published:?}");
    assert_eq!((first.seq, first.id.as_deref(), first.by.as_deref()), (1, Some("c-1"), Some("ops-desk")));
    let other = commit_get(&s, "alpha", &serde_json::json!({ "id": "c-2", "plan": FULL.parse::<protocol::Plan>().unwrap() }).to_string()).await.unwrap();
    assert_eq!(other.seq, 2, "a new id is a new commit");
    assert_eq!(d.journal_lines("alpha"), 2);
    s.close().await.unwrap();

    // Restarted on its journal, the daemon still knows c-1's answer.
    let d = Daemon::start_on(d.stop_keeping_journal().await, |_| {}).await;
    let s = d.client().await;
    let committed: Inbox<CommittedPlan> = inbox(&s, "huddle/alpha/committed").await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    assert_eq!(commit_get(&s, "alpha", &request).await.unwrap(), first);
    tokio::time::sleep(Duration::from_millis(300)).await;
    assert!(committed.drain().is_empty(), "nothing re-published after the restart");
    assert_eq!(d.journal_lines("alpha"), 2);
    s.close().await.unwrap();
    d.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_journal_keeps_inputs_in_the_order_they_arrived() {
    let d = Daemon::start(|_| {}).await;
    let s = d.client().await;
    let committed: Inbox<CommittedPlan> = inbox(&s, "huddle/alpha/committed").await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    // Utterances and commits interleaved, put back to back so that the daemon's ingest thread
    // takes several at a time: its group commit must not reorder them.
    let rooms = ["A", "B", "C", "D", "E", "F", "G", "H"];
    let mut sent = Vec::new();
    for i in 0..24 {
        if i % 3 == 2 {
            let id = format!("c{i}");
            let req = serde_json::json!({ "id": id, "plan": FULL.parse::<protocol::Plan>().unwrap() });
            put(&s, "huddle/alpha/commit", &req.to_string()).await;
            sent.push(id);
        } else {
            let id = format!("u{i}");
            let msg = serde_json::json!({ "id": id, "utterance": [[format!("ST(rr,{})", rooms[i % 8])]] });
            put(&s, "huddle/alpha/utterance", &msg.to_string()).await;
            sent.push(id);
        }
    }
    committed.wait_for("the last commit", Duration::from_secs(10), |c| c.id.as_deref() == Some("c23")).await;
    let journal = inferd::daemon::journal::read(d.0.journal(), &protocol::keys::MissionName::new("alpha").unwrap()).unwrap().unwrap();
    let order: Vec<String> = journal
        .records
        .iter()
        .map(|r| match r {
            inferd::daemon::journal::Record::Utterance { id, .. } | inferd::daemon::journal::Record::Commit { id, .. } => id.clone().unwrap(),
            inferd::daemon::journal::Record::Untagged { id, .. } => id.clone(),
        })
        .collect();
    assert_eq!(order, sent, "journal order = arrival order");
    // Each commit was made against every utterance that came before it.
    for c in committed.drain() {
        let i: usize = c.id.as_ref().unwrap()[1..].parse().unwrap();
        assert_eq!(c.utterances, sent[..i].iter().filter(|x| x.starts_with('u')).count(), "{:?}", c.id);
    }
    s.close().await.unwrap();
    d.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn what_a_client_sent_is_echoed_in_an_error_only_as_an_excerpt() {
    let d = Daemon::start(|_| {}).await;
    let s = d.client().await;
    let errors: Inbox<ErrorMessage> = inbox(&s, "huddle/**/errors").await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    let attachment = "x".repeat(1 << 20);
    let name = "Q".repeat(10_000);
    // A megabyte goes out in many fragments, and Zenoh's default drops a message whose queue is
    // full: on a loaded machine (the suite's other daemons sampling) that lost this one. The
    // test is of the daemon's excerpt, not of the transport, so the put waits for the queue.
    s.put("huddle/alpha/utterance", format!("({{ST({name},B)}})"))
        .attachment(attachment.as_str())
        .congestion_control(zenoh::qos::CongestionControl::Block)
        .await
        .unwrap();
    let e = errors.wait_for("the refusal", Duration::from_secs(30), |e| e.key == "huddle/alpha/utterance").await;
    let source = e.source.expect("the attachment is named");
    assert!(source.chars().count() <= 201 && source.starts_with("xxx"), "{} characters of attachment echoed", source.len());
    assert!(e.payload.chars().count() <= 201, "{} characters of payload echoed", e.payload.len());
    assert!(e.detail.chars().count() <= 1_001, "{} characters of detail", e.detail.len());
    s.close().await.unwrap();
    d.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_recording_saved_where_one_exists_goes_beside_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ops.rrd");
    std::fs::write(&path, b"the recording of the run before the crash").unwrap();
    let p2 = path.clone();
    let d = Daemon::start(move |c| c.rerun.save = Some(p2)).await;
    let s = d.client().await;
    put(&s, "huddle/alpha/utterance", "({ST(rr,B)})").await;
    tokio::time::sleep(Duration::from_millis(500)).await;
    s.close().await.unwrap();
    d.stop().await;
    assert_eq!(std::fs::read(&path).unwrap(), b"the recording of the run before the crash", "the old recording is intact");
    let (_, has_footer) = read_rrd(&dir.path().join("ops-1.rrd"));
    assert!(has_footer, "the new recording went to ops-1.rrd");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn chat_lines_are_tagged_and_fed_and_a_correction_replaces_the_tags_also_after_a_restart() {
    let d = Daemon::start(|_| {}).await;
    let s = d.client().await;
    let tagged: Inbox<protocol::TaggedLine> = inbox(&s, "huddle/alpha/tagged").await;
    let summaries: Inbox<PosteriorSummary> = inbox(&s, "huddle/alpha/posterior").await;
    let questions: Inbox<protocol::Questions> = inbox(&s, "huddle/alpha/questions").await;
    let errors: Inbox<ErrorMessage> = inbox(&s, "huddle/**/errors").await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    put(&s, "huddle/alpha/chat", "alice: first send the red robot to B, then the red medic to B").await;
    put(&s, "huddle/alpha/chat", r#"{"id":"c2","speaker":"bob","text":"the blue one checks G"}"#).await;
    let first = tagged.wait_for("the first line's tags", Duration::from_secs(10), |t| t.line.starts_with("first send")).await;
    assert_eq!(first.speaker.as_deref(), Some("alice"));
    assert_eq!(first.utterance.as_ref().map(ToString::to_string).as_deref(), Some("({ST(rr,B)}, {ST(rm,B)})"));
    assert_eq!(first.act, Some(protocol::Act::Propose));
    let second = tagged.wait_for("the second line's tags", Duration::from_secs(10), |t| t.id == "c2").await;
    assert_eq!(second.utterance.as_ref().map(ToString::to_string).as_deref(), Some("({ST(br,G)})"));
    let (a, b) = second.spans[0][0];
    assert_eq!(&second.line[a..b], "the blue one checks G");
    let fed = summaries.wait_for("both lines fed", Duration::from_secs(30), |x| x.utterances == 2).await;
    assert!(fed.marginals.iter().any(|m| m.predicate.to_string() == "ST(br,G)"));
    questions.wait_for("questions for the dialogue", Duration::from_secs(60), |q| q.mission == "alpha").await;

    // A person corrects the second line: the blue robot was to go to E. Same id: it replaces.
    put(&s, "huddle/alpha/utterance", r#"{"id":"c2","utterance":[["ST(br,E)"]]}"#).await;
    let corrected = summaries
        .wait_for("the corrected dialogue", Duration::from_secs(30), |x| x.marginals.iter().any(|m| m.predicate.to_string() == "ST(br,E)"))
        .await;
    assert_eq!(corrected.utterances, 2, "a correction replaces, it does not add");
    assert!(!corrected.marginals.iter().any(|m| m.predicate.to_string() == "ST(br,G)"), "the wrong tag is gone: {:?}", corrected.marginals);
    summaries.wait_for("at rest", Duration::from_secs(60), |x| x.diagnostics.stopped && x.marginals.iter().any(|m| m.predicate.to_string() == "ST(br,E)")).await;
    assert!(errors.drain().is_empty());
    s.close().await.unwrap();

    // The journal keeps the lines, their tags and the correction; a restart honours it.
    let journal = d.stop_keeping_journal().await;
    let d = Daemon::start_on(journal, |_| {}).await;
    let s = d.client().await;
    let x = query_until(&s, "alpha", 60, |x| x.diagnostics.stopped).await;
    assert_eq!(x.utterances, 2);
    let universe: Vec<String> = x.marginals.iter().map(|m| m.predicate.to_string()).collect();
    assert!(universe.contains(&"ST(br,E)".to_string()) && !universe.contains(&"ST(br,G)".to_string()), "{universe:?}");
    let records = inferd::daemon::journal::read(d.0.journal(), &protocol::keys::MissionName::new("alpha").unwrap()).unwrap().unwrap().records;
    let chats: Vec<Option<&str>> = records
        .iter()
        .map(|r| match r {
            inferd::daemon::journal::Record::Utterance { chat, .. } => chat.as_deref(),
            _ => None,
        })
        .collect();
    assert_eq!(chats, [Some("first send the red robot to B, then the red medic to B"), Some("the blue one checks G"), None]);
    s.close().await.unwrap();
    d.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_chat_lines_get_an_error_naming_what_was_wrong_and_lose_nothing() {
    let d = Daemon::start(|_| {}).await;
    let s = d.client().await;
    let errors: Inbox<ErrorMessage> = inbox(&s, "huddle/**/errors").await;
    let tagged: Inbox<protocol::TaggedLine> = inbox(&s, "huddle/alpha/tagged").await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    put(&s, "huddle/alpha/chat", "send the red robot to B").await;
    query_until(&s, "alpha", 30, |x| x.utterances == 1).await;
    put(&s, "huddle/alpha/chat", vec![0x73, 0x65, 0xff, 0xfe]).await;
    put(&s, "huddle/alpha/chat", "red robot to B ".repeat(64 * 1024 / 15 + 1)).await;
    put(&s, "huddle/alpha/chat", "envoyez le robot rouge dans la salle C").await;
    s.delete("huddle/alpha/chat").congestion_control(zenoh::qos::CongestionControl::Block).await.unwrap();
    // The delete is refused on arrival; the lines after the ingest thread has read them.
    let mut seen = std::collections::BTreeMap::new();
    errors.wait_for("four errors", Duration::from_secs(10), |e| {
        seen.insert(e.reason.clone(), (e.key.clone(), e.detail.clone()));
        seen.len() == 4
    }).await;
    for (reason, detail) in [
        ("not_text", "not UTF-8"),
        ("too_large", "at most 4096"),
        ("untagged", "did not understand most of the line"),
        ("bad_kind", "put a chat line instead"),
    ] {
        let (key, got) = &seen[reason];
        assert!(got.contains(detail), "{reason}: {got}");
        assert_eq!(key, "huddle/alpha/chat");
    }
    let french = tagged.wait_for("the untagged line", Duration::from_secs(10), |t| t.line.starts_with("envoyez")).await;
    assert!(french.utterance.is_none() && french.untagged.is_some() && french.unknown.contains(&"envoyez".to_string()), "{french:?}");
    // Still one utterance, and the daemon still takes chat.
    put(&s, "huddle/alpha/chat", "then the red medic to B").await;
    let x = query_until(&s, "alpha", 30, |x| x.utterances == 2).await;
    assert!(x.marginals.iter().any(|m| m.predicate.to_string() == "ST(rr,B)"));
    s.close().await.unwrap();
    d.stop().await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_correction_sent_right_behind_its_chat_line_replaces_it() {
    let d = Daemon::start(|_| {}).await;
    let s = d.client().await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    // Back to back: the two often reach the ingest thread in one batch, before the line is
    // journalled; the correction must still replace it, not be taken for a replay.
    put(&s, "huddle/alpha/chat", r#"{"id":"c1","text":"the blue one checks G"}"#).await;
    put(&s, "huddle/alpha/utterance", r#"{"id":"c1","utterance":[["ST(br,E)"]]}"#).await;
    let x = query_until(&s, "alpha", 60, |x| x.diagnostics.stopped && x.marginals.iter().any(|m| m.predicate.to_string() == "ST(br,E)")).await;
    assert_eq!(x.utterances, 1);
    assert!(!x.marginals.iter().any(|m| m.predicate.to_string() == "ST(br,G)"), "{:?}", x.marginals);
    s.close().await.unwrap();
    let journal = d.stop_keeping_journal().await;
    let records = inferd::daemon::journal::read(journal.path(), &protocol::keys::MissionName::new("alpha").unwrap()).unwrap().unwrap().records;
    let seqs: Vec<(u64, bool)> = records
        .iter()
        .filter_map(|r| match r {
            inferd::daemon::journal::Record::Utterance { seq, correction, .. } => Some((*seq, *correction)),
            _ => None,
        })
        .collect();
    assert_eq!(seqs, [(1, false), (1, true)], "the correction keeps the line's position");
}
