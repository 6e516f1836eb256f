//! # bus
//!
//! The one place huddle opens Zenoh sessions. Every session it opens has multicast scouting
//! off (it sends to a non-loopback address), and unless told otherwise listens and connects
//! only on `127.0.0.1`. Deployments behind `zenohd` routers pass `--mode client --connect
//! tcp/ROUTER:7447`, or a Zenoh config file.

use std::path::PathBuf;

pub use zenoh;

/// The embedded default: inferd's peer listens here.
pub const DEFAULT_ENDPOINT: &str = "tcp/127.0.0.1:7447";

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Mode {
    Peer,
    Client,
    /// A router other sessions connect to as clients (tests and small deployments; in the
    /// field this is `zenohd`).
    Router,
}

/// Where and how to join the bus.
#[derive(Debug, Clone)]
pub struct BusConfig {
    pub mode: Mode,
    /// Endpoints to listen on (peers only); empty means an ephemeral loopback port.
    pub listen: Vec<String>,
    pub connect: Vec<String>,
    /// A Zenoh config file (JSON5/YAML) to start from; the options above override it.
    pub file: Option<PathBuf>,
    /// `transport/auth/usrpwd` credentials, for routers that authenticate.
    pub user: Option<(String, String)>,
}

impl BusConfig {
    /// A peer listening on `listen` (the daemon's embedded default).
    pub fn peer_listening(listen: &str) -> Self {
        BusConfig { mode: Mode::Peer, listen: vec![listen.to_string()], connect: Vec::new(), file: None, user: None }
    }

    /// A peer that connects to `endpoint` and listens on an ephemeral loopback port.
    pub fn peer_connecting(endpoint: &str) -> Self {
        BusConfig { mode: Mode::Peer, listen: Vec::new(), connect: vec![endpoint.to_string()], file: None, user: None }
    }

    /// A router listening on `listen`.
    pub fn router_listening(listen: &str) -> Self {
        BusConfig { mode: Mode::Router, listen: vec![listen.to_string()], connect: Vec::new(), file: None, user: None }
    }

    pub fn client_of(endpoint: &str) -> Self {
        BusConfig { mode: Mode::Client, listen: Vec::new(), connect: vec![endpoint.to_string()], file: None, user: None }
    }
}

/// `--user USER:PASSWORD` as both programs take it (a clap value parser): the password may
/// hold colons, the user name may not be empty.
pub fn parse_credentials(s: &str) -> Result<(String, String), String> {
    match s.split_once(':') {
        Some((user, password)) if !user.is_empty() => Ok((user.to_string(), password.to_string())),
        _ => Err("expected USER:PASSWORD".to_string()),
    }
}

#[derive(Debug, thiserror::Error)]
pub enum BusError {
    #[error("zenoh config {what}: {message}")]
    Config { what: String, message: String },
    #[error("cannot open the zenoh session: {0}")]
    Open(String),
}

fn set(c: &mut zenoh::Config, key: &str, value: &str) -> Result<(), BusError> {
    c.insert_json5(key, value).map_err(|e| BusError::Config { what: key.to_string(), message: e.to_string() })
}

/// The Zenoh config for `b`. Multicast scouting is always off, whatever a file says.
pub fn zenoh_config(b: &BusConfig) -> Result<zenoh::Config, BusError> {
    let mut c = match &b.file {
        Some(f) => zenoh::Config::from_file(f)
            .map_err(|e| BusError::Config { what: f.display().to_string(), message: e.to_string() })?,
        None => zenoh::Config::default(),
    };
    let mode = match b.mode {
        Mode::Peer => "\"peer\"",
        Mode::Client => "\"client\"",
        Mode::Router => "\"router\"",
    };
    set(&mut c, "mode", mode)?;
    set(&mut c, "scouting/multicast/enabled", "false")?;
    let json = |v: &[String]| serde_json::to_string(v).expect("strings serialize");
    match b.mode {
        Mode::Peer | Mode::Router => {
            // Zenoh's peer default listens on every interface; stay on loopback unless told
            // (by `listen`, or by the endpoints of a config file).
            if !b.listen.is_empty() {
                set(&mut c, "listen/endpoints", &json(&b.listen))?;
            } else if b.file.is_none() {
                set(&mut c, "listen/endpoints", r#"["tcp/127.0.0.1:0"]"#)?;
            }
        }
        Mode::Client => set(&mut c, "listen/endpoints", "[]")?,
    }
    if !b.connect.is_empty() || b.file.is_none() {
        set(&mut c, "connect/endpoints", &json(&b.connect))?;
    }
    if let Some((user, password)) = &b.user {
        set(&mut c, "transport/auth/usrpwd", &serde_json::json!({ "user": user, "password": password }).to_string())?;
    }
    Ok(c)
}

/// Opens a session for `b`.
pub async fn open(b: &BusConfig) -> Result<zenoh::Session, BusError> {
    let config = zenoh_config(b)?;
    zenoh::open(config).await.map_err(|e| BusError::Open(e.to_string()))
}

/// A free TCP port on loopback, for tests that run several buses at once.
pub fn free_loopback_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0").and_then(|l| l.local_addr()).map(|a| a.port()).expect("a free port")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn credentials_split_at_the_first_colon() {
        let check = |input: &str, expected: Option<(&str, &str)>| {
            assert_eq!(parse_credentials(input).ok(), expected.map(|(u, p)| (u.to_string(), p.to_string())), "{input:?}");
        };
        check("operator:secret", Some(("operator", "secret")));
        check("operator:se:cret", Some(("operator", "se:cret")));
        check("operator:", Some(("operator", "")));
        check("operator", None);
        check(":secret", None);
        check("", None);
    }

    #[test]
    fn configs_stay_on_loopback_with_multicast_off() {
        let c = zenoh_config(&BusConfig::peer_connecting("tcp/127.0.0.1:7447")).unwrap();
        assert_eq!(c.get_json("scouting/multicast/enabled").unwrap(), "false");
        assert_eq!(c.get_json("listen/endpoints").unwrap(), r#"["tcp/127.0.0.1:0"]"#);
        assert_eq!(c.get_json("connect/endpoints").unwrap(), r#"["tcp/127.0.0.1:7447"]"#);
        assert_eq!(c.get_json("mode").unwrap(), r#""peer""#);
        let c = zenoh_config(&BusConfig::client_of("tcp/127.0.0.1:7447")).unwrap();
        assert_eq!(c.get_json("mode").unwrap(), r#""client""#);
    }
}
