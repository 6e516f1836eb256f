//! # recording
//!
//! The one place huddle opens Rerun recordings: to a `.rrd` file, a running viewer, a gRPC
//! server on 127.0.0.1 for viewers to join, or any combination. The file's footer is written
//! when the last handle to the stream is dropped, so callers flush and drop when done.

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

/// Where a recording goes.
#[derive(Debug, Clone, Default)]
pub struct RerunSinks {
    pub save: Option<PathBuf>,
    /// A running viewer, `rerun+http://127.0.0.1:9876/proxy`.
    pub connect: Option<String>,
    /// Serve gRPC on 127.0.0.1 at this port for viewers to join.
    pub serve: Option<u16>,
    /// Shared with another process's recording to merge them in the viewer.
    pub recording_id: Option<String>,
}

impl RerunSinks {
    pub fn any(&self) -> bool {
        self.save.is_some() || self.connect.is_some() || self.serve.is_some()
    }
}

/// Splits `--connect` values: Rerun viewer URLs (`rerun+http://…`) from Zenoh endpoints.
pub fn split_connect(values: &[String]) -> (Vec<String>, Vec<String>) {
    let (rerun, zenoh): (Vec<&String>, Vec<&String>) =
        values.iter().partition(|c| c.starts_with("rerun+") || c.starts_with("rerun://"));
    (rerun.into_iter().cloned().collect(), zenoh.into_iter().cloned().collect())
}

/// A recording stream with the requested sinks (application id `huddle`).
pub fn open(sinks: &RerunSinks) -> Result<rerun::RecordingStream> {
    use rerun::sink::LogSink;
    let mut builder = rerun::RecordingStreamBuilder::new("huddle");
    if let Some(id) = &sinks.recording_id {
        builder = builder.recording_id(id.clone());
    }
    let mut parts: Vec<Box<dyn LogSink>> = Vec::new();
    if let Some(path) = &sinks.save {
        parts.push(Box::new(rerun::sink::FileSink::new(path.clone()).with_context(|| format!("cannot write {}", path.display()))?));
    }
    if let Some(url) = &sinks.connect {
        let uri: rerun::external::re_uri::ProxyUri =
            url.parse().with_context(|| format!("`{url}` is not a Rerun viewer URL (rerun+http://HOST:PORT/proxy)"))?;
        parts.push(Box::new(rerun::sink::GrpcSink::new(uri)));
    }
    if let Some(port) = sinks.serve {
        parts.push(Box::new(
            rerun::grpc_server::GrpcServerSink::new("127.0.0.1", port, rerun::ServerOptions::default())
                .context("cannot serve rerun gRPC")?,
        ));
    }
    builder.set_sinks(parts).context("cannot open the rerun recording")
}
