//! # bus
//!
//! The one place huddle opens Zenoh sessions. Every session it opens has multicast scouting
//! off (it sends to a non-loopback address), and unless told otherwise listens and connects
//! only on `127.0.0.1`. Deployments behind `zenohd` routers pass `--mode client --connect
//! tcp/ROUTER:7447`, or a Zenoh config file.

use std::path::PathBuf;

pub use zenoh;
pub use zenoh_ext;

pub mod state;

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

/// The Zenoh options both programs take, flattened into their commands (`#[command(flatten)]`)
/// so that they are spelled and documented once. `--connect` is not here: each program's
/// `--connect` also names Rerun viewers, which this crate knows nothing about.
#[derive(Debug, Clone, clap::Args)]
#[command(next_help_heading = "Bus (Zenoh)")]
pub struct BusArgs {
    /// Zenoh mode: a peer (the embedded default), or a client of a router.
    #[arg(long, value_enum, default_value_t = Mode::Peer)]
    pub mode: Mode,
    /// Zenoh endpoints to listen on (tcp/HOST:PORT).
    #[arg(long)]
    pub listen: Vec<String>,
    /// A Zenoh config file (JSON5) to start from; these options override it (multicast
    /// scouting stays off whatever it says).
    #[arg(long)]
    pub zenoh_config: Option<PathBuf>,
    /// Credentials for a router that authenticates: USER:PASSWORD.
    #[arg(long, value_parser = parse_credentials)]
    pub user: Option<(String, String)>,
}

/// What a program does on the embedded default, given no endpoints and no config file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DefaultEndpoint {
    /// Listen on [`DEFAULT_ENDPOINT`] when a peer (the daemon: others find it there).
    Listen,
    /// Connect to [`DEFAULT_ENDPOINT`] (the simulator, and other clients of the daemon).
    Connect,
}

impl BusArgs {
    /// The bus config for these options and the Zenoh endpoints of `--connect`.
    pub fn config(&self, connect: Vec<String>, default: DefaultEndpoint) -> BusConfig {
        let mut b = BusConfig { mode: self.mode, listen: self.listen.clone(), connect, file: self.zenoh_config.clone(), user: self.user.clone() };
        if b.file.is_none() {
            match default {
                DefaultEndpoint::Listen if b.listen.is_empty() && b.mode == Mode::Peer => b.listen.push(DEFAULT_ENDPOINT.to_string()),
                DefaultEndpoint::Connect if b.connect.is_empty() => b.connect.push(DEFAULT_ENDPOINT.to_string()),
                _ => {}
            }
        }
        b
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

    /// `args` as a program's command line gives them, `connect` its Zenoh `--connect`
    /// endpoints: the listen and connect endpoints the session gets.
    fn check(args: &[&str], connect: &[&str], default: DefaultEndpoint, listen: &[&str], connects: &[&str]) {
        #[derive(clap::Parser)]
        struct Cli {
            #[command(flatten)]
            bus: BusArgs,
        }
        let cli = <Cli as clap::Parser>::try_parse_from(std::iter::once("prog").chain(args.iter().copied())).unwrap();
        let b = cli.bus.config(connect.iter().map(|s| s.to_string()).collect(), default);
        assert_eq!(b.listen, listen, "listen, for {args:?} {connect:?} {default:?}");
        assert_eq!(b.connect, connects, "connect, for {args:?} {connect:?} {default:?}");
    }

    #[test]
    fn the_embedded_default_is_the_daemon_listening_and_the_rest_connecting() {
        use DefaultEndpoint::{Connect, Listen};
        const D: &str = DEFAULT_ENDPOINT;
        check(&[], &[], Listen, &[D], &[]);
        check(&[], &[], Connect, &[], &[D]);
        // Named endpoints replace the default.
        check(&["--listen", "tcp/127.0.0.1:9000"], &[], Listen, &["tcp/127.0.0.1:9000"], &[]);
        check(&[], &["tcp/127.0.0.1:9000"], Connect, &[], &["tcp/127.0.0.1:9000"]);
        // A daemon that connects to others still listens where they expect it.
        check(&[], &["tcp/127.0.0.1:9000"], Listen, &[D], &["tcp/127.0.0.1:9000"]);
        // A client does not listen; a config file says where to go instead of the default.
        check(&["--mode", "client"], &["tcp/127.0.0.1:9000"], Listen, &[], &["tcp/127.0.0.1:9000"]);
        check(&["--zenoh-config", "z.json5"], &[], Listen, &[], &[]);
        check(&["--zenoh-config", "z.json5"], &[], Connect, &[], &[]);
    }

    #[test]
    fn bus_options_parse_once_for_both_programs() {
        #[derive(clap::Parser)]
        struct Cli {
            #[command(flatten)]
            bus: BusArgs,
        }
        let cli = <Cli as clap::Parser>::try_parse_from(["prog", "--user", "op:pw", "--mode", "router"]).unwrap();
        assert_eq!(cli.bus.user, Some(("op".to_string(), "pw".to_string())));
        assert_eq!(cli.bus.mode, Mode::Router);
        let err = <Cli as clap::Parser>::try_parse_from(["prog", "--user", "nobody"]).err().unwrap().to_string();
        assert!(err.contains("expected USER:PASSWORD"), "{err}");
    }
}
