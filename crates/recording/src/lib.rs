//! # recording
//!
//! The one place huddle opens Rerun recordings: to a `.rrd` file, a running viewer, a gRPC
//! server on 127.0.0.1 for viewers to join, the Rerun web viewer served over HTTP beside it,
//! or any combination. The file's footer is written when the last handle to the stream is
//! dropped, so callers flush and drop when done.

use std::net::{IpAddr, Ipv4Addr};
use std::path::PathBuf;

use anyhow::{Context, Result};

/// The Rerun SDK as huddle uses it: `re_sdk` (the recording stream, sinks, blueprints, the
/// gRPC server) and `re_sdk_types`' archetypes, under the names the `rerun` crate gives them.
/// Every huddle crate logs through this module, so this crate alone depends on the SDK.
pub mod rerun {
    pub use re_sdk::*;
    pub use re_sdk_types::archetypes::*;
    pub use re_sdk_types::components::TextLogLevel;
    pub use re_sdk_types::datatypes::{TensorBuffer, TensorData};
    pub use re_sdk_types::{archetypes, components, datatypes};
}

/// The gRPC port viewers join when none is named (Rerun's own default).
pub const DEFAULT_GRPC_PORT: u16 = 9876;

/// Where a recording goes.
#[derive(Debug, Clone, Default)]
pub struct RerunSinks {
    pub save: Option<PathBuf>,
    /// A running viewer, `rerun+http://127.0.0.1:9876/proxy`.
    pub connect: Option<String>,
    /// Serve gRPC at this port for viewers to join.
    pub serve: Option<u16>,
    /// Serve the web viewer over HTTP at this port (0: any free port), connected to the gRPC
    /// server — on `serve`'s port, or [`DEFAULT_GRPC_PORT`] when `serve` is not given.
    pub web: Option<u16>,
    /// The address the gRPC and web servers listen on: 127.0.0.1 when not given. Anything
    /// else (`0.0.0.0` for every interface) is for an operations centre's own network.
    pub bind: Option<IpAddr>,
    /// Shared with another process's recording to merge them in the viewer.
    pub recording_id: Option<String>,
}

impl RerunSinks {
    pub fn any(&self) -> bool {
        self.save.is_some() || self.connect.is_some() || self.serve.is_some() || self.web.is_some()
    }

    fn bind_ip(&self) -> IpAddr {
        self.bind.unwrap_or(IpAddr::V4(Ipv4Addr::LOCALHOST))
    }

    /// The gRPC port to serve on, if any: the web viewer needs one.
    fn grpc_port(&self) -> Option<u16> {
        self.serve.or(self.web.map(|_| DEFAULT_GRPC_PORT))
    }
}

/// The Rerun web viewer, served over HTTP until dropped.
pub struct WebViewer {
    url: String,
    _server: re_web_viewer_server::WebViewerServer,
}

impl WebViewer {
    /// The page to open: the viewer, told where the recording's gRPC server is.
    pub fn url(&self) -> &str {
        &self.url
    }
}

impl std::fmt::Debug for WebViewer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WebViewer").field("url", &self.url).finish()
    }
}

/// Serves the web viewer on `bind:port`, pointed at the gRPC server on `bind:grpc_port`.
fn serve_web(bind: IpAddr, port: u16, grpc_port: u16) -> Result<WebViewer> {
    let server = re_web_viewer_server::WebViewerServer::new(&bind.to_string(), re_web_viewer_server::WebViewerServerPort(port))
        .with_context(|| format!("cannot serve the web viewer on {bind}:{port}"))?;
    // A browser on this machine reaches a server bound to every interface on loopback (and
    // `server_url` says so); one elsewhere replaces the host in both addresses.
    let host = match bind {
        _ if bind.is_unspecified() => Ipv4Addr::LOCALHOST.to_string(),
        IpAddr::V6(v6) => format!("[{v6}]"),
        IpAddr::V4(v4) => v4.to_string(),
    };
    let url = format!("{}/?url=rerun%2Bhttp%3A%2F%2F{host}%3A{grpc_port}%2Fproxy", server.server_url());
    Ok(WebViewer { url, _server: server })
}

/// Splits `--connect` values: Rerun viewer URLs (`rerun+http://…`) from Zenoh endpoints.
pub fn split_connect(values: &[String]) -> (Vec<String>, Vec<String>) {
    let (rerun, zenoh): (Vec<&String>, Vec<&String>) =
        values.iter().partition(|c| c.starts_with("rerun+") || c.starts_with("rerun://"));
    (rerun.into_iter().cloned().collect(), zenoh.into_iter().cloned().collect())
}

/// An open recording, the file it is written to (see [`fresh_path`]), and the web viewer
/// serving it (kept as long as it should be served).
pub struct Recording {
    pub stream: rerun::RecordingStream,
    pub file: Option<PathBuf>,
    pub web: Option<WebViewer>,
}

/// Where a recording asked for at `path` is written: `path` itself when nothing is there, else
/// the first free `STEM-1.EXT`, `STEM-2.EXT`, … beside it — so that a restart with the same
/// `--save` never truncates the recording of the run before it.
pub fn fresh_path(path: &std::path::Path) -> PathBuf {
    if !path.exists() {
        return path.to_path_buf();
    }
    let stem = path.file_stem().map_or_else(|| "recording".into(), |s| s.to_string_lossy().into_owned());
    let ext = path.extension().map(|e| format!(".{}", e.to_string_lossy())).unwrap_or_default();
    (1..)
        .map(|n| path.with_file_name(format!("{stem}-{n}{ext}")))
        .find(|p| !p.exists())
        .expect("some numbered name is free")
}

/// A recording stream with the requested sinks (application id `huddle`). A `.rrd` file that
/// already exists is kept: the recording goes to the next free numbered name beside it.
pub fn open(sinks: &RerunSinks) -> Result<Recording> {
    use rerun::sink::LogSink;
    let mut builder = rerun::RecordingStreamBuilder::new("huddle");
    if let Some(id) = &sinks.recording_id {
        builder = builder.recording_id(id.clone());
    }
    let mut parts: Vec<Box<dyn LogSink>> = Vec::new();
    let file = sinks.save.as_deref().map(fresh_path);
    if let Some(path) = &file {
        parts.push(Box::new(rerun::sink::FileSink::new(path.clone()).with_context(|| format!("cannot write {}", path.display()))?));
    }
    if let Some(url) = &sinks.connect {
        let uri: rerun::external::re_uri::ProxyUri =
            url.parse().with_context(|| format!("`{url}` is not a Rerun viewer URL (rerun+http://HOST:PORT/proxy)"))?;
        parts.push(Box::new(rerun::sink::GrpcSink::new(uri)));
    }
    let bind = sinks.bind_ip();
    if let Some(port) = sinks.grpc_port() {
        parts.push(Box::new(
            rerun::grpc_server::GrpcServerSink::new(&bind.to_string(), port, rerun::ServerOptions::default())
                .with_context(|| format!("cannot serve rerun gRPC on {bind}:{port}"))?,
        ));
    }
    let web = match (sinks.web, sinks.grpc_port()) {
        (Some(port), Some(grpc)) => Some(serve_web(bind, port, grpc)?),
        _ => None,
    };
    let stream = builder.set_sinks(parts).context("cannot open the rerun recording")?;
    Ok(Recording { stream, file, web })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_existing_recording_is_never_overwritten() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("huddle.rrd");
        assert_eq!(fresh_path(&path), path);
        std::fs::write(&path, b"the run before").unwrap();
        assert_eq!(fresh_path(&path), dir.path().join("huddle-1.rrd"));
        std::fs::write(dir.path().join("huddle-1.rrd"), b"and the one before that").unwrap();
        assert_eq!(fresh_path(&path), dir.path().join("huddle-2.rrd"));
        let bare = dir.path().join("noext");
        std::fs::write(&bare, b"x").unwrap();
        assert_eq!(fresh_path(&bare), dir.path().join("noext-1"));
    }
}
