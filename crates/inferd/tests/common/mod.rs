//! What inferd's integration tests share: the repository root, a daemon process that cannot
//! outlive its test, summaries as they arrive or by query, and the model's log posterior.
// Each test binary uses its own part of this module.
#![allow(dead_code)]

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command};
use std::sync::Arc;
use std::time::{Duration, Instant};

use inference::model::{LikelihoodBuf, Model, Params, PlanChecker, Prior};
use mission::Mission;
use protocol::Dialogue;
use protocol::messages::PosteriorSummary;

pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A daemon process, killed if the test ends without stopping it.
pub struct Proc(pub Child);

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

impl Proc {
    pub fn signal(&self, sig: &str) {
        assert!(Command::new("kill").args([sig, &self.0.id().to_string()]).status().unwrap().success());
    }

    /// Stops it with SIGTERM and returns what it wrote on stderr (when that was piped).
    pub fn stop(mut self) -> String {
        self.signal("-TERM");
        let status = self.0.wait().unwrap();
        let mut err = String::new();
        if let Some(mut e) = self.0.stderr.take() {
            e.read_to_string(&mut err).unwrap();
        }
        assert!(status.success(), "inferd exits 0 on SIGTERM, not {status}: {err}");
        err
    }
}

/// A Zenoh router opened in this process on `config`, retried for ten seconds while the port
/// is still held by one just closed. It gives up its port at once when closed, as zenohd does
/// after a crash.
pub async fn open_router(mut config: zenoh::Config) -> zenoh::Session {
    config.insert_json5("listen/exit_on_failure", "true").unwrap();
    let end = Instant::now() + Duration::from_secs(10);
    loop {
        match zenoh::open(config.clone()).await {
            Ok(s) => return s,
            Err(e) if Instant::now() < end => {
                eprintln!("router not up yet: {e}");
                tokio::time::sleep(Duration::from_millis(200)).await;
            }
            Err(e) => panic!("cannot start the router: {e}"),
        }
    }
}

/// Every summary put on `key`, as it arrives.
pub async fn summaries(s: &zenoh::Session, key: &str) -> (std::sync::mpsc::Receiver<PosteriorSummary>, zenoh::pubsub::Subscriber<()>) {
    let (tx, rx) = std::sync::mpsc::channel();
    let sub = s
        .declare_subscriber(key)
        .callback(move |x| {
            if let Ok(v) = serde_json::from_slice(&x.payload().to_bytes()) {
                let _ = tx.send(v);
            }
        })
        .await
        .unwrap();
    (rx, sub)
}

/// The first summary from `rx` that satisfies `f`, within `secs`.
pub fn wait(rx: &std::sync::mpsc::Receiver<PosteriorSummary>, secs: u64, what: &str, f: impl Fn(&PosteriorSummary) -> bool) -> PosteriorSummary {
    let end = Instant::now() + Duration::from_secs(secs);
    loop {
        if let Ok(s) = rx.recv_timeout(Duration::from_millis(50))
            && f(&s)
        {
            return s;
        }
        assert!(Instant::now() < end, "timed out waiting for {what}");
    }
}

/// The daemon's current summary of `mission`, asked for until it satisfies `f`.
pub async fn query_until(s: &zenoh::Session, mission: &str, secs: u64, f: impl Fn(&PosteriorSummary) -> bool) -> PosteriorSummary {
    let end = Instant::now() + Duration::from_secs(secs);
    loop {
        if let Ok(replies) = s.get(format!("huddle/{mission}/plan")).timeout(Duration::from_secs(1)).await {
            while let Ok(r) = replies.recv_async().await {
                if let Ok(Ok(x)) = r.result().map(|x| serde_json::from_slice::<PosteriorSummary>(&x.payload().to_bytes()))
                    && f(&x)
                {
                    return x;
                }
            }
        }
        assert!(Instant::now() < end, "timed out asking huddle/{mission}/plan");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

/// The log posterior of a plan under the whole dialogue (full PDDL prior of the rescue mission).
pub fn log_posterior(dialogue: &Dialogue, plan: &protocol::Plan) -> f64 {
    let mission = Arc::new(Mission::load(root().join("missions/rescue")).unwrap());
    let mut m = Model::new(mission.clone(), Prior::Pddl(mission.task().clone()), Params::default());
    for u in dialogue.utterances() {
        m.add_utterance(u).unwrap();
    }
    let p = m.from_plan(plan).unwrap();
    let valid = PlanChecker::new(&m).is_valid(&p);
    m.log_prior(valid) + m.log_marginal(&p, &mut LikelihoodBuf::default())
}
