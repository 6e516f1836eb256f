//! Helpers shared by the end-to-end tests.

use std::path::PathBuf;

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The shipped rescue mission.
pub fn rescue_dir() -> PathBuf {
    root().join("missions/rescue")
}

/// A child process, killed if the test ends without waiting for it.
pub struct Proc(pub std::process::Child);

impl Drop for Proc {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

impl Proc {
    /// Sends a signal by name (`TERM`, `INT`, `KILL`).
    pub fn signal(&self, sig: &str) {
        let ok = std::process::Command::new("kill").args([&format!("-{sig}"), &self.0.id().to_string()]).status().is_ok_and(|s| s.success());
        assert!(ok, "cannot send SIG{sig} to {}", self.0.id());
    }
}

/// The `rerun` CLI from rerun-sdk==0.36.3, which `scripts/test.sh` installs into `.venv`.
pub fn rerun_cli() -> PathBuf {
    let p = std::env::var_os("HUDDLE_RERUN").map(PathBuf::from).unwrap_or_else(|| root().join(".venv/bin/rerun"));
    assert!(p.exists(), "{} not found: run the tests with scripts/test.sh, which installs rerun-sdk==0.36.3 into .venv", p.display());
    p
}

/// `rerun rrd verify FILE`: the real Rerun CLI loads and checks the recording.
pub fn verify_rrd(path: &std::path::Path) {
    let out = std::process::Command::new(rerun_cli()).env("RERUN_ANALYTICS", "0").args(["rrd", "verify"]).arg(path).output().expect("run rerun");
    assert!(
        out.status.success(),
        "rerun rrd verify {}: {}{}",
        path.display(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The entity paths a recording holds data for, as `rerun rrd print` lists them.
pub fn rrd_entities(path: &std::path::Path) -> std::collections::BTreeSet<String> {
    let out = std::process::Command::new(rerun_cli()).env("RERUN_ANALYTICS", "0").args(["rrd", "print"]).arg(path).output().expect("run rerun");
    assert!(out.status.success(), "rerun rrd print {}: {}", path.display(), String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8_lossy(&out.stdout);
    text.split(|c: char| c.is_whitespace() || c == ',' || c == '\'' || c == '"')
        .filter(|w| w.starts_with("/missions/"))
        .map(|w| w.trim_end_matches(|c: char| !c.is_alphanumeric() && c != '_').to_string())
        .collect()
}

/// The `zenohd` 1.10 router that `scripts/test.sh` installs from crates.io (and caches).
pub fn zenohd() -> PathBuf {
    let p = std::env::var_os("HUDDLE_ZENOHD").map(PathBuf::from).unwrap_or_else(|| {
        let home = std::env::var_os("HOME").map(PathBuf::from).unwrap_or_default();
        home.join(".cache/huddle/zenohd-1.10.2/bin/zenohd")
    });
    assert!(p.exists(), "{} not found: run the tests with scripts/test.sh, which installs zenohd 1.10.2", p.display());
    p
}
