//! What the live and load benches share: an in-process daemon on a free loopback port with a
//! fresh journal, serving every mission from one definition, and percentiles of a sample.

use std::path::Path;
use std::time::Duration;

use anyhow::Result;

use crate::daemon::{self, Config};

/// A daemon running on this process's runtime until [`BenchDaemon::stop`]. The daemon tests
/// use it too.
pub struct BenchDaemon {
    /// Where it listens (`tcp/127.0.0.1:PORT`); a client peer connects here.
    pub endpoint: String,
    stop: tokio::sync::oneshot::Sender<()>,
    task: tokio::task::JoinHandle<Result<()>>,
    // Kept for the daemon's lifetime, removed on drop.
    journal: tempfile::TempDir,
}

impl BenchDaemon {
    /// Starts a daemon with the mission in `mission_dir` and a fresh journal, after `tweak`
    /// has adjusted its config, and gives it half a second to open its session.
    pub async fn start(mission_dir: &Path, tweak: impl FnOnce(&mut Config)) -> Result<BenchDaemon> {
        BenchDaemon::start_on(mission_dir, tempfile::tempdir()?, tweak).await
    }

    /// The same on an existing journal directory (another daemon's, stopped).
    pub async fn start_on(mission_dir: &Path, journal: tempfile::TempDir, tweak: impl FnOnce(&mut Config)) -> Result<BenchDaemon> {
        let endpoint = format!("tcp/127.0.0.1:{}", bus::free_loopback_port());
        let mut config = Config::embedded(journal.path().to_path_buf());
        config.bus = bus::BusConfig::peer_listening(&endpoint);
        config.definition = mission_dir.to_path_buf();
        config.missions_root = None;
        tweak(&mut config);
        let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
        let task = tokio::spawn(daemon::run(config, async move {
            let _ = stopped.await;
        }));
        tokio::time::sleep(Duration::from_millis(500)).await;
        Ok(BenchDaemon { endpoint, stop, task, journal })
    }

    /// The daemon's journal directory.
    pub fn journal(&self) -> &Path {
        self.journal.path()
    }

    /// Stops the daemon and waits for its clean exit.
    pub async fn stop(self) -> Result<()> {
        self.stop_keeping_journal().await.map(drop)
    }

    /// Stops the daemon, handing back its journal directory.
    pub async fn stop_keeping_journal(self) -> Result<tempfile::TempDir> {
        let _ = self.stop.send(());
        self.task.await??;
        Ok(self.journal)
    }
}

/// The `p` quantile (0..=1) of an ascending sample, by nearest rank; NaN when empty.
pub fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((sorted.len() as f64 - 1.0) * p).round() as usize]
}
