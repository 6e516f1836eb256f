//! `inferd run`: the live daemon.
//!
//! ```text
//!  zenoh subscriber ──► ingest thread ──► journal (fsync) ──► Live mission ──► work queue
//!   (async task)        decode, limits,                                            │
//!                       group commit                                   sampler pool threads
//!                                                                     (slices of MH steps)
//!  zenoh publisher ◄──────────────── summaries, samples, errors, commits ◄────────┘
//!   (async task)                                         └──► Rerun thread
//! ```
//!
//! Sampling never runs on the async executor: the pool's threads run each mission in slices,
//! round robin, and stop a mission once its chains have converged (or hit the step cap) until
//! a new utterance arrives. Every accepted utterance is journalled, fsync'd, before it is
//! applied — and so before any summary reflects it; on start the journals are replayed.

pub mod journal;
pub mod live;
pub mod recording;

use std::collections::{HashMap, HashSet, VecDeque};
use std::future::Future;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Instant, SystemTime, UNIX_EPOCH};

use anyhow::{Context, Result, anyhow};
use bus::BusConfig;
use ::recording::rerun;
use mission::Mission;
use protocol::keys::{self, MissionName, Topic};
use protocol::messages::{CommitRequest, CommittedPlan, ErrorMessage, PlanSource, UtteranceMessage};
use validator::{ActionCall, StepPlan};
use zenoh::bytes::Encoding;
use zenoh::sample::{Locality, SampleKind};

use self::journal::{Journal, Record};
use self::live::{Live, SamplingSettings};
use self::recording::{Gantt, RecEvent, Recorder, RerunSinks};
use inference::moves::MoveMix;

/// Bounds on what the daemon accepts; each is checked with a clear error.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Limits {
    pub max_payload_bytes: usize,
    pub max_predicates_per_utterance: usize,
    pub max_utterances_per_mission: usize,
    /// Missions held in memory at once. When a new one arrives and the daemon is full, the
    /// mission idle longest — not sampling, nothing queued or waiting — is unloaded (everything
    /// it accepted is in its journal) and reloads on its next input; only when none is idle is
    /// the new one refused.
    pub max_missions: usize,
    pub max_universe: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_payload_bytes: 64 * 1024,
            max_predicates_per_utterance: 64,
            max_utterances_per_mission: 2_000,
            max_missions: 1_000,
            max_universe: 256,
        }
    }
}

/// Everything `inferd run` needs.
#[derive(Debug, Clone)]
pub struct Config {
    pub bus: BusConfig,
    /// Which missions this daemon serves: a key expression over `huddle/<mission>`.
    pub missions: String,
    /// The mission definition for a mission without its own directory under `missions_root`.
    pub definition: PathBuf,
    pub missions_root: Option<PathBuf>,
    pub journal: PathBuf,
    pub rerun: RerunSinks,
    /// An open recording to log into instead of opening `rerun`'s sinks: an embedding
    /// process (`huddle demo`) shares one recording between the daemon and the simulator.
    pub rerun_stream: Option<rerun::RecordingStream>,
    pub sampling: SamplingSettings,
    pub threads: usize,
    pub limits: Limits,
}

impl Config {
    /// The embedded default: a loopback peer on 7447 serving every mission.
    pub fn embedded(journal: PathBuf) -> Config {
        Config {
            bus: BusConfig::peer_listening(bus::DEFAULT_ENDPOINT),
            missions: "huddle/*".into(),
            definition: PathBuf::from("missions/rescue"),
            missions_root: Some(PathBuf::from("missions")),
            journal,
            rerun: RerunSinks::default(),
            rerun_stream: None,
            sampling: SamplingSettings::default(),
            threads: std::thread::available_parallelism().map_or(1, |n| n.get()),
            limits: Limits::default(),
        }
    }
}

/// The default journal directory: `<user data dir>/huddle/journal`.
pub fn default_journal_dir() -> PathBuf {
    directories::ProjectDirs::from("", "", "huddle")
        .map(|d| d.data_dir().join("journal"))
        .unwrap_or_else(|| PathBuf::from(".huddle/journal"))
}

/// Locks a mutex even if a thread panicked while holding it: the daemon keeps serving (a
/// mission whose sampler failed is left idle, see `sampler_loop`).
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Characters of a client's text (payload, attachment, key) an error or a record echoes.
const ECHO_LIMIT: usize = 200;
/// Characters of an error's detail (which may quote the client's text).
const DETAIL_LIMIT: usize = 1_000;

/// The first `limit` characters of `s`, with `…` when cut.
fn excerpt(s: &str, limit: usize) -> String {
    match s.char_indices().nth(limit) {
        Some((at, _)) => format!("{}…", &s[..at]),
        None => s.to_string(),
    }
}

fn now_ms() -> u64 {
    SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_millis() as u64)
}

/// A message for the bus.
struct Out {
    key: String,
    payload: Vec<u8>,
}

/// What the async side hands the ingest thread.
enum Inbound {
    Utterance { key: String, mission: MissionName, payload: Vec<u8>, source: Option<String> },
    Chat { key: String, mission: MissionName, payload: Vec<u8>, source: Option<String> },
    Commit {
        key: String,
        mission: MissionName,
        payload: Vec<u8>,
        source: Option<String>,
        reply: Option<tokio::sync::oneshot::Sender<Result<CommittedPlan, ErrorMessage>>>,
    },
}

/// One mission as the threads share it. The ingest thread never waits on `live` (a sampler
/// may hold it for a whole slice): it leaves accepted utterances in `inbox`, which the
/// sampler applies at the start of its next slice.
struct MissionHandle {
    mission: Arc<Mission>,
    live: Mutex<Live>,
    inbox: Mutex<Vec<Inboxed>>,
    latest: Mutex<Option<protocol::messages::PosteriorSummary>>,
}

/// An utterance on disk, for the sampler to apply.
struct Inboxed {
    utterance: protocol::Utterance,
    id: Option<String>,
    /// It replaces the utterance with the same id.
    correction: bool,
}

/// What the ingest thread knows of a mission to admit inputs without touching its sampler.
struct Admission {
    mission: Arc<Mission>,
    universe: HashSet<ActionCall>,
    utterances: usize,
    seen_ids: HashSet<String>,
    commits: u64,
    /// What each commit id was answered with: a repeat gets the same answer, not a new commit.
    commit_ids: HashMap<String, CommittedPlan>,
    /// When it last took an input: the mission idle longest is the one unloaded.
    last_input: Instant,
    /// Ids of the chat lines it was given, with the dialogue position of the utterance each
    /// gave (`None` for a line that gave none): an utterance put with one of these ids is a
    /// correction of the line's tags, not a replay.
    chat_ids: HashMap<String, Option<u64>>,
}

impl Admission {
    fn new(mission: Arc<Mission>) -> Admission {
        Admission {
            mission,
            universe: HashSet::new(),
            utterances: 0,
            seen_ids: HashSet::new(),
            commits: 0,
            commit_ids: HashMap::new(),
            last_input: Instant::now(),
            chat_ids: HashMap::new(),
        }
    }

    /// The new universe elements an utterance brings, or why it does not fit the mission.
    fn new_elements(&self, u: &protocol::Utterance) -> Result<HashSet<ActionCall>, mission::ResolveError> {
        let mut new = HashSet::new();
        for p in u.steps().iter().flatten() {
            for call in self.mission.resolve(p)? {
                if !self.universe.contains(&call) {
                    new.insert(call);
                }
            }
        }
        Ok(new)
    }

    /// A correction: the universe may grow, the dialogue keeps its length.
    fn correct(&mut self, u: &protocol::Utterance) {
        if let Ok(new) = self.new_elements(u) {
            self.universe.extend(new);
        }
        self.last_input = Instant::now();
    }

    fn admit(&mut self, u: &protocol::Utterance, id: Option<&str>) {
        if let Ok(new) = self.new_elements(u) {
            self.universe.extend(new);
        }
        self.utterances += 1;
        self.last_input = Instant::now();
        if let Some(id) = id {
            self.seen_ids.insert(id.to_string());
        }
    }
}

/// State shared by the ingest thread, the sampler pool and the async side.
struct Shared {
    missions: Mutex<HashMap<MissionName, Arc<MissionHandle>>>,
    /// The latest summary of each mission, as JSON, for `plan` queries without waiting on a
    /// slice in progress.
    latest: Mutex<HashMap<MissionName, Arc<Vec<u8>>>>,
    queue: Mutex<WorkQueue>,
    wake: Condvar,
    stop: AtomicBool,
    out: tokio::sync::mpsc::UnboundedSender<Out>,
    rec: Mutex<Option<std::sync::mpsc::Sender<RecEvent>>>,
    definitions: Mutex<HashMap<PathBuf, Arc<Mission>>>,
    /// A tagger per mission definition (by its directory), built on first chat.
    taggers: Mutex<HashMap<PathBuf, Arc<tagger::Tagger>>>,
    /// Numbers the chat lines that came without an id.
    chat_lines: std::sync::atomic::AtomicU64,
    config: Config,
}

trait LockRobust<T> {
    fn lock_robust(&self) -> std::sync::MutexGuard<'_, T>;
}

impl<T> LockRobust<T> for Mutex<T> {
    fn lock_robust(&self) -> std::sync::MutexGuard<'_, T> {
        lock(self)
    }
}

/// Why a mission wants a sampler.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Need {
    /// New utterances: its next (short) slice publishes the first summary reflecting them,
    /// the latency an operator sees.
    Fresh,
    /// Still converging.
    More,
}

/// Missions waiting for a sampler: fresh ones first, so that under load the summary
/// latency stays short and convergence is what waits. A mission is on at most one sampler
/// at a time (`running`), so its summaries go out in the order they were made; what it is
/// asked for meanwhile waits in `running` until its slice ends.
#[derive(Debug, Default)]
struct WorkQueue {
    fresh: VecDeque<MissionName>,
    more: VecDeque<MissionName>,
    queued: HashMap<MissionName, Need>,
    running: HashMap<MissionName, Option<Need>>,
}

impl WorkQueue {
    /// Queues `m` (or promotes it to fresh); true if a sampler should be woken.
    fn push(&mut self, m: &MissionName, need: Need) -> bool {
        if let Some(pending) = self.running.get_mut(m) {
            if *pending != Some(Need::Fresh) {
                *pending = Some(need);
            }
            return false;
        }
        match self.queued.get(m).copied() {
            Some(Need::Fresh) => false,
            Some(Need::More) if need == Need::More => false,
            Some(Need::More) => {
                self.more.retain(|x| x != m);
                self.fresh.push_back(m.clone());
                self.queued.insert(m.clone(), Need::Fresh);
                false
            }
            None => {
                match need {
                    Need::Fresh => self.fresh.push_back(m.clone()),
                    Need::More => self.more.push_back(m.clone()),
                }
                self.queued.insert(m.clone(), need);
                true
            }
        }
    }

    /// The next mission to sample; it counts as running until [`WorkQueue::finish`].
    fn pop(&mut self) -> Option<MissionName> {
        let m = self.fresh.pop_front().or_else(|| self.more.pop_front())?;
        self.queued.remove(&m);
        self.running.insert(m.clone(), None);
        Some(m)
    }

    /// Threads of a pool of `pool` that the slice just handed out may use: its own, plus
    /// those no mission needs (nothing waits and they run nothing), so that one busy mission
    /// gets every core and many missions get one each.
    fn threads_for_slice(&self, pool: usize) -> usize {
        if self.fresh.is_empty() && self.more.is_empty() { pool.saturating_sub(self.running.len()) + 1 } else { 1 }
    }

    /// A slice of `m` ended; it wants more unless `idle`. True if a sampler should be woken.
    fn finish(&mut self, m: &MissionName, idle: bool) -> bool {
        let pending = self.running.remove(m).flatten();
        match pending.or((!idle).then_some(Need::More)) {
            Some(need) => self.push(m, need),
            None => false,
        }
    }
}

impl Shared {
    fn enqueue(&self, m: &MissionName, need: Need) {
        if self.queue.lock_robust().push(m, need) {
            self.wake.notify_one();
        }
    }

    fn finished_slice(&self, m: &MissionName, idle: bool) {
        if self.queue.lock_robust().finish(m, idle) {
            self.wake.notify_one();
        }
    }

    fn put(&self, key: String, value: &impl serde::Serialize) {
        let payload = serde_json::to_vec(value).expect("messages serialize");
        let _ = self.out.send(Out { key, payload });
    }

    fn error(&self, key: &str, mission: Option<&MissionName>, reason: &str, detail: String, payload: &[u8], source: Option<String>) -> ErrorMessage {
        // Everything a client sent that an error echoes is cut to an excerpt: an error must
        // not cost more than the input that caused it.
        let e = ErrorMessage {
            key: excerpt(key, ECHO_LIMIT),
            reason: reason.to_string(),
            detail: excerpt(&detail, DETAIL_LIMIT),
            source: source.map(|s| excerpt(&s, ECHO_LIMIT)),
            payload: excerpt(&String::from_utf8_lossy(&payload[..payload.len().min(4 * ECHO_LIMIT)]), ECHO_LIMIT),
            at_unix_ms: now_ms(),
        };
        let to = match mission {
            Some(m) => m.key(Topic::Errors),
            None => keys::DAEMON_ERRORS.to_string(),
        };
        self.put(to, &e);
        e
    }

    fn record(&self, ev: RecEvent) {
        if let Some(tx) = self.rec.lock_robust().as_ref() {
            let _ = tx.send(ev);
        }
    }

    /// The definition a mission uses: its own directory under the missions root, else the
    /// default.
    fn definition(&self, name: &MissionName) -> Result<Arc<Mission>, (String, String)> {
        let dir = self
            .config
            .missions_root
            .as_ref()
            .map(|r| r.join(name.as_str()))
            .filter(|d| d.join(mission::MISSION_FILE).exists())
            .unwrap_or_else(|| self.config.definition.clone());
        let mut defs = self.definitions.lock_robust();
        if let Some(m) = defs.get(&dir) {
            return Ok(m.clone());
        }
        let m = Arc::new(Mission::load(&dir).map_err(|e| ("mission".to_string(), format!("cannot load the mission definition: {e}")))?);
        defs.insert(dir, m.clone());
        Ok(m)
    }

    /// The chat tagger of a mission definition.
    fn tagger(&self, def: &Mission) -> Result<Arc<tagger::Tagger>, (String, String)> {
        let mut taggers = self.taggers.lock_robust();
        if let Some(t) = taggers.get(def.dir()) {
            return Ok(t.clone());
        }
        let t = Arc::new(tagger::Tagger::new(def).map_err(|e| ("no_vocabulary".to_string(), e.to_string()))?);
        taggers.insert(def.dir().to_path_buf(), t.clone());
        Ok(t)
    }

    /// A new, empty handle for the mission, now among those in memory. Only the ingest thread
    /// (and start-up, before it runs) makes handles, through [`Ingest::load`].
    fn create(&self, name: &MissionName, def: Arc<Mission>) -> Arc<MissionHandle> {
        let h = Arc::new(MissionHandle {
            mission: def.clone(),
            live: Mutex::new(Live::new(name.clone(), def, self.config.sampling.clone())),
            inbox: Mutex::new(Vec::new()),
            latest: Mutex::new(None),
        });
        self.missions.lock_robust().insert(name.clone(), h.clone());
        h
    }
}

/// Whether a replayed mission's utterances go to the recording: yes at start-up (a new
/// recording), no when an unloaded mission reloads (the recording has them already).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Rerecord {
    Yes,
    No,
}

/// Feeds a mission's journal into its fresh handle and admission, and queues it to sample.
fn resume(shared: &Shared, name: &MissionName, handle: &MissionHandle, adm: &mut Admission, rep: journal::Replayed, rerecord: Rerecord) {
    if rep.dropped_bytes > 0 {
        eprintln!("inferd: {name}: dropped a torn last journal record ({} bytes)", rep.dropped_bytes);
    }
    let any = !rep.records.is_empty();
    let last_at = rep.records.iter().map(Record::at_unix_ms).max();
    for r in rep.records {
        match r {
            Record::Utterance { id, label, utterance, chat, correction, seq, .. } => {
                if let Err(e) = adm.new_elements(&utterance) {
                    eprintln!("inferd: {name}: a journalled utterance no longer fits the mission: {e}");
                    continue;
                }
                if correction {
                    adm.correct(&utterance);
                } else {
                    adm.admit(&utterance, id.as_deref());
                }
                if let (Some(id), Some(_)) = (&id, &chat) {
                    adm.chat_ids.insert(id.clone(), Some(seq));
                }
                if rerecord == Rerecord::Yes {
                    shared.record(RecEvent::Utterance { mission: name.to_string(), n: adm.utterances, label, text: utterance.to_string() });
                }
                handle.inbox.lock_robust().push(Inboxed { utterance, id, correction });
            }
            Record::Untagged { id, .. } => {
                adm.chat_ids.entry(id).or_insert(None);
            }
            Record::Commit { seq, id, committed, .. } => {
                adm.commits = adm.commits.max(seq);
                if let (Some(id), Some(c)) = (id, committed) {
                    adm.commit_ids.insert(id, *c);
                }
            }
        }
    }
    // Idle since its last journalled input, not since it was read back: the idle-longest order
    // holds across restarts and reloads.
    if let Some(at) = last_at {
        let ago = std::time::Duration::from_millis(now_ms().saturating_sub(at));
        adm.last_input = Instant::now().checked_sub(ago).unwrap_or(adm.last_input);
    }
    if any {
        shared.enqueue(name, Need::Fresh);
    }
}

/// What the ingest thread alone owns: the journal, and what it knows of each mission.
struct Ingest {
    journal: Journal,
    /// The missions in memory, as admission sees them.
    admissions: HashMap<MissionName, Admission>,
    /// Journalled missions not in memory — left on disk at start-up (their utterances are not
    /// in this run's recording yet) or unloaded since (they are). Only these are read back: a
    /// journal file is the daemon's own, read at start-up or after it unloaded the mission,
    /// never because a file appeared.
    on_disk: HashMap<MissionName, Rerecord>,
}

impl Ingest {
    /// Whether the mission is in memory or can be brought back from its journal.
    fn knows(&self, shared: &Shared, name: &MissionName) -> bool {
        self.on_disk.contains_key(name) || shared.missions.lock_robust().contains_key(name)
    }

    /// The mission's handle and admission, loaded — from its journal, if it was unloaded or
    /// left on disk — when it is not in memory. A daemon already holding `max_missions` first
    /// unloads the mission idle longest: one with no input waiting, no slice queued or running,
    /// and none of `staged_in_batch` (inputs accepted but not yet journalled). Its definition
    /// and journal are read first, so that a mission that cannot be loaded costs no other its
    /// place. Everything an unloaded mission accepted is in its journal, so its next input
    /// brings it back as it was (its summaries' `seq` starts again).
    fn load(
        &mut self,
        shared: &Shared,
        name: &MissionName,
        staged_in_batch: &HashSet<MissionName>,
    ) -> Result<(Arc<MissionHandle>, &mut Admission), (String, String)> {
        let existing = shared.missions.lock_robust().get(name).cloned();
        if let Some(h) = existing {
            let adm = self.admissions.entry(name.clone()).or_insert_with(|| Admission::new(h.mission.clone()));
            return Ok((h, adm));
        }
        let def = shared.definition(name)?;
        let mut adm = Admission::new(def.clone());
        let replayed = match self.on_disk.get(name) {
            Some(&rerecord) => match self.journal.replay_mission(name) {
                Ok(r) => r.map(|r| (r, rerecord)),
                Err(e) => return Err(("journal".into(), format!("cannot read mission {name}'s journal to reload it: {e}"))),
            },
            None => None,
        };
        let held = shared.missions.lock_robust().len();
        if held >= shared.config.limits.max_missions {
            let victim = {
                let q = shared.queue.lock_robust();
                let missions = shared.missions.lock_robust();
                self.admissions
                    .iter()
                    .filter(|(m, _)| !staged_in_batch.contains(*m) && !q.queued.contains_key(*m) && !q.running.contains_key(*m))
                    .filter(|(m, _)| missions.get(*m).is_some_and(|h| h.inbox.lock_robust().is_empty()))
                    .min_by_key(|(_, a)| a.last_input)
                    .map(|(m, _)| m.clone())
            };
            let Some(victim) = victim else {
                return Err(("limit".into(), format!("this daemon holds {held} missions, its limit, and every one is busy: none can be unloaded")));
            };
            self.unload(shared, &victim);
        }
        let h = shared.create(name, def);
        self.on_disk.remove(name);
        if let Some((rep, rerecord)) = replayed {
            resume(shared, name, &h, &mut adm, rep, rerecord);
        }
        Ok((h, self.admissions.entry(name.clone()).or_insert(adm)))
    }

    /// Drops a mission from memory; its journal, if it has one, keeps everything it accepted.
    fn unload(&mut self, shared: &Shared, m: &MissionName) {
        shared.missions.lock_robust().remove(m);
        shared.latest.lock_robust().remove(m);
        self.admissions.remove(m);
        self.journal.close(m);
        if journal::file_of(self.journal.dir(), m).exists() {
            self.on_disk.insert(m.clone(), Rerecord::No);
        }
    }
}

/// The lanes of a mission's Gantt charts: its problem's objects, in order.
fn lane_order(m: &Mission) -> Vec<String> {
    let model = m.task().model();
    model.objects.ids().map(|o| model.objects.name(o).to_string()).collect()
}

/// Runs the daemon until `shutdown` completes.
pub async fn run(config: Config, shutdown: impl Future<Output = ()>) -> Result<()> {
    let served = zenoh::key_expr::KeyExpr::try_from(config.missions.clone())
        .map_err(|e| anyhow!("--missions {}: {e} (a key expression: `huddle/*`, or `huddle/alpha-$*` for names starting with alpha-)", config.missions))?;
    // The bus first: if it cannot be joined, nothing else has been started.
    let session = bus::open(&config.bus).await?;
    let (out_tx, mut out_rx) = tokio::sync::mpsc::unbounded_channel::<Out>();
    let recorder = Recorder::start(&config.rerun, config.rerun_stream.clone())?;
    let journal = Journal::open(&config.journal).with_context(|| format!("cannot open the journal in {}", config.journal.display()))?;
    let journalled = journal.missions().context("cannot list the journal")?;

    let shared = Arc::new(Shared {
        missions: Mutex::new(HashMap::new()),
        latest: Mutex::new(HashMap::new()),
        queue: Mutex::new(WorkQueue::default()),
        wake: Condvar::new(),
        stop: AtomicBool::new(false),
        out: out_tx,
        rec: Mutex::new(None),
        definitions: Mutex::new(HashMap::new()),
        taggers: Mutex::new(HashMap::new()),
        chat_lines: std::sync::atomic::AtomicU64::new(0),
        config: config.clone(),
    });
    if let Some(r) = &recorder {
        *shared.rec.lock_robust() = Some(r.sender());
    }

    // Resume the journalled missions this daemon serves — the `max_missions` most recently
    // appended to, oldest first; the rest stay on disk, unread, until their next input.
    let mut resumable = Vec::new();
    for (name, modified) in journalled {
        let key = zenoh::key_expr::KeyExpr::try_from(format!("{}/{name}", keys::ROOT)).map_err(|e| anyhow!("{e}"))?;
        if served.intersects(&key) {
            resumable.push((modified, name));
        }
    }
    // Newest first. Every journalled mission counts as on disk; the kept ones (oldest of them
    // first) are loaded now as any mission is later, their utterances going into this run's
    // recording.
    resumable.sort_by(|a, b| b.cmp(a));
    let on_disk = resumable.iter().map(|(_, name)| (name.clone(), Rerecord::Yes)).collect();
    let mut ingest = Ingest { journal, admissions: HashMap::new(), on_disk };
    for (_, name) in resumable.iter().take(config.limits.max_missions).rev() {
        ingest.load(&shared, name, &HashSet::new()).map_err(|(_, e)| anyhow!("{name}: {e}"))?;
    }

    // The sampler pool.
    let mut workers = Vec::new();
    for i in 0..config.threads.max(1) {
        let shared = shared.clone();
        workers.push(std::thread::Builder::new().name(format!("sampler-{i}")).spawn(move || sampler_loop(&shared))?);
    }
    // The ingest thread.
    let (in_tx, in_rx) = std::sync::mpsc::channel::<Inbound>();
    let ingest = {
        let shared = shared.clone();
        std::thread::Builder::new().name("ingest".into()).spawn(move || ingest_loop(&shared, ingest, in_rx))?
    };

    let zerr = |e: zenoh::Error| anyhow!("zenoh: {e}");
    let subscriber = session
        .declare_subscriber(format!("{}/**", config.missions))
        .allowed_origin(Locality::Remote)
        .await
        .map_err(zerr)?;
    let plan_queries = session.declare_queryable(format!("{}/{}", config.missions, Topic::Plan)).await.map_err(zerr)?;
    let commit_queries = session.declare_queryable(format!("{}/{}", config.missions, Topic::Commit)).await.map_err(zerr)?;
    let token = session
        .liveliness()
        .declare_token(keys::daemon_token(&session.zid().to_string()))
        .await
        .map_err(zerr)?;

    let mut state_publishers = StatePublishers::new(2 * config.limits.max_missions.max(1));
    tokio::pin!(shutdown);
    loop {
        tokio::select! {
            _ = &mut shutdown => break,
            Some(out) = out_rx.recv() => publish(&session, &mut state_publishers, out).await,
            Ok(sample) = subscriber.recv_async() => {
                let key = sample.key_expr().as_str().to_string();
                let payload = sample.payload().to_bytes().into_owned();
                let source = sample.attachment().and_then(|a| a.try_to_string().ok().map(|s| excerpt(&s, ECHO_LIMIT)));
                route(&shared, &in_tx, key, sample.kind(), payload, source, None);
            }
            Ok(query) = plan_queries.recv_async() => {
                let key = query.key_expr().as_str().to_string();
                // Errors are `ErrorMessage`s as for commits, but only the asker gets them: a
                // question is not an input, so nothing goes on `errors`.
                let refuse = |reason: &str, detail: String| ErrorMessage {
                    key: key.clone(),
                    reason: reason.to_string(),
                    detail,
                    source: None,
                    payload: String::new(),
                    at_unix_ms: now_ms(),
                };
                // A wildcard query (`huddle/*/plan`) gets one reply per mission it covers that
                // has a summary in memory (not those unloaded), and no error: other daemons may
                // serve the rest.
                if zenoh::key_expr::nonwild_keyexpr::new(key.as_str()).is_err() {
                    let asked = query.key_expr().clone();
                    let latest: Vec<(MissionName, Arc<Vec<u8>>)> = shared.latest.lock_robust().iter().map(|(m, j)| (m.clone(), j.clone())).collect();
                    for (m, json) in latest {
                        let Ok(theirs) = zenoh::key_expr::KeyExpr::try_from(m.key(Topic::Plan)) else { continue };
                        if asked.intersects(&theirs)
                            && let Err(e) = query.reply(theirs, json.as_slice()).encoding(Encoding::APPLICATION_JSON).await
                        {
                            eprintln!("inferd: cannot reply to {key} for {m}: {e}");
                        }
                    }
                    continue;
                }
                let reply = match keys::parse(&key) {
                    Ok((m, _)) => {
                        let found = shared.latest.lock_robust().get(&m).cloned();
                        found.ok_or_else(|| {
                            let (reason, detail) = why_no_summary(&shared, &m);
                            refuse(reason, detail)
                        })
                    }
                    Err(e) => Err(refuse("bad_key", e.to_string())),
                };
                let sent = match reply {
                    Ok(json) => query.reply(query.key_expr().clone(), json.as_slice()).encoding(Encoding::APPLICATION_JSON).await,
                    Err(e) => query.reply_err(serde_json::to_vec(&e)?).encoding(Encoding::APPLICATION_JSON).await,
                };
                if let Err(e) = sent {
                    eprintln!("inferd: cannot reply to {key}: {e}");
                }
            }
            Ok(query) = commit_queries.recv_async() => answer_commit(&shared, &in_tx, query).await?,
        }
    }

    // Drain: what was received before the signal — waiting in the subscriber's and the commit
    // queryable's queues — is handled as if no signal had come, so every commit a sender could
    // think delivered is journalled and answered (or refused with a reason). What arrives after
    // this finds the keys undeclared: the sender gets no reply, never a silent loss.
    while let Ok(Some(sample)) = subscriber.try_recv() {
        let key = sample.key_expr().as_str().to_string();
        let payload = sample.payload().to_bytes().into_owned();
        let source = sample.attachment().and_then(|a| a.try_to_string().ok().map(|s| excerpt(&s, ECHO_LIMIT)));
        route(&shared, &in_tx, key, sample.kind(), payload, source, None);
    }
    while let Ok(Some(query)) = commit_queries.try_recv() {
        answer_commit(&shared, &in_tx, query).await?;
    }

    // Shut down: no more input, stop sampling, let the ingest thread finish what it holds
    // (journalled records are already on disk), flush what is queued for the bus, close the
    // recording and the session.
    drop(subscriber);
    drop(plan_queries);
    drop(commit_queries);
    drop(in_tx);
    let _ = ingest.join();
    shared.stop.store(true, Ordering::SeqCst);
    shared.wake.notify_all();
    for w in workers {
        let _ = w.join();
    }
    while let Ok(out) = out_rx.try_recv() {
        publish(&session, &mut state_publishers, out).await;
    }
    drop(state_publishers);
    *shared.rec.lock_robust() = None;
    if let Some(r) = recorder {
        r.finish();
    }
    drop(token);
    session.close().await.map_err(zerr)?;
    Ok(())
}

/// The advanced publishers of the state keys (a mission's posterior and committed plan), each
/// declared on its key's first sample and kept so that a late joiner gets a resting mission's
/// last summary too — up to `cap` of them, the one used longest ago undeclared to make room, so
/// that a daemon serving many missions over weeks keeps bounded memory. (A mission whose
/// publishers went has no history for late joiners until its next summary.)
struct StatePublishers {
    held: HashMap<String, (bus::zenoh_ext::AdvancedPublisher<'static>, u64)>,
    cap: usize,
    clock: u64,
}

impl StatePublishers {
    fn new(cap: usize) -> StatePublishers {
        StatePublishers { held: HashMap::new(), cap, clock: 0 }
    }

    /// The publisher of `key`, declared now if need be (`None` if Zenoh refuses).
    async fn get(&mut self, session: &zenoh::Session, key: &str) -> Option<&bus::zenoh_ext::AdvancedPublisher<'static>> {
        self.clock += 1;
        if !self.held.contains_key(key) {
            if self.held.len() >= self.cap
                && let Some(oldest) = self.held.iter().min_by_key(|(_, (_, used))| *used).map(|(k, _)| k.clone())
            {
                self.held.remove(&oldest);
            }
            match bus::state::publisher(session, key.to_string()).await {
                Ok(p) => {
                    self.held.insert(key.to_string(), (p, 0));
                }
                Err(e) => {
                    eprintln!("inferd: cannot declare the state publisher on {key}: {e}");
                    return None;
                }
            }
        }
        let (p, used) = self.held.get_mut(key)?;
        *used = self.clock;
        Some(p)
    }
}

/// Puts `out` on the bus: a state topic's sample through its key's advanced publisher, anything
/// else (and a state sample whose publisher could not be declared) as a plain put.
async fn publish(session: &zenoh::Session, state: &mut StatePublishers, out: Out) {
    let holds_state = keys::parse(&out.key).is_ok_and(|(_, topic)| topic.delivery() == keys::Delivery::State);
    let publisher = if holds_state { state.get(session, &out.key).await } else { None };
    let sent = match publisher {
        Some(p) => p.put(out.payload).encoding(Encoding::APPLICATION_JSON).await,
        None => session.put(out.key.clone(), out.payload).encoding(Encoding::APPLICATION_JSON).await,
    };
    if let Err(e) = sent {
        eprintln!("inferd: cannot publish on {}: {e}", out.key);
    }
}

/// Hands a commit query to the ingest thread and replies with its answer.
async fn answer_commit(shared: &Shared, in_tx: &std::sync::mpsc::Sender<Inbound>, query: zenoh::query::Query) -> Result<()> {
    let key = query.key_expr().as_str().to_string();
    let payload = query.payload().map(|p| p.to_bytes().into_owned()).unwrap_or_default();
    let source = query.attachment().and_then(|a| a.try_to_string().ok().map(|s| excerpt(&s, ECHO_LIMIT)));
    let (tx, rx) = tokio::sync::oneshot::channel();
    route(shared, in_tx, key.clone(), SampleKind::Put, payload, source, Some(tx));
    let sent = match rx.await {
        Ok(Ok(c)) => query.reply(query.key_expr().clone(), serde_json::to_vec(&c)?).encoding(Encoding::APPLICATION_JSON).await,
        Ok(Err(e)) => query.reply_err(serde_json::to_vec(&e)?).encoding(Encoding::APPLICATION_JSON).await,
        // Routed with no answer: a key that names no commit (answered on `errors`), or an
        // ingest thread that is gone.
        Err(_) => query.reply_err("the daemon is shutting down: the commit was not taken").await,
    };
    if let Err(e) = sent {
        eprintln!("inferd: cannot reply to {key}: {e}");
    }
    Ok(())
}

/// Why a plan query for a mission finds no summary in memory: its reason and detail.
fn why_no_summary(shared: &Shared, m: &MissionName) -> (&'static str, String) {
    let unloaded = !shared.missions.lock_robust().contains_key(m) && journal::file_of(&shared.config.journal, m).exists();
    if unloaded {
        ("unloaded", format!("mission {m} is unloaded: the daemon holds --max-missions missions and this one was idle longest; its next utterance or commit reloads it from its journal"))
    } else {
        ("no_summary", format!("no summary of mission {m} yet"))
    }
}

/// Sorts an input by its key: utterances and commits go to the ingest thread; the daemon's
/// own output topics (from other daemons) are not inputs; anything else is an error.
#[allow(clippy::too_many_arguments)]
fn route(
    shared: &Shared,
    in_tx: &std::sync::mpsc::Sender<Inbound>,
    key: String,
    kind: SampleKind,
    payload: Vec<u8>,
    source: Option<String>,
    reply: Option<tokio::sync::oneshot::Sender<Result<CommittedPlan, ErrorMessage>>>,
) {
    let bad = |detail: String, mission: Option<&MissionName>| shared.error(&key, mission, "bad_key", detail, &payload, source.clone());
    if zenoh::key_expr::nonwild_keyexpr::new(key.as_str()).is_err() {
        let e = bad(format!("`{key}` is a wildcard key expression; put on one mission's key"), None);
        if let Some(r) = reply {
            let _ = r.send(Err(e));
        }
        return;
    }
    // Only a put is an input: a delete's empty payload must not read as "commit the best plan".
    if kind != SampleKind::Put
        && let Ok((mission, topic @ (Topic::Utterance | Topic::Commit | Topic::Chat))) = keys::parse(&key)
    {
        let what = match topic {
            Topic::Utterance => "an utterance",
            Topic::Chat => "a chat line",
            _ => "a commit request",
        };
        let detail = format!("a delete on `{key}` is not an input: put {what} instead");
        shared.error(&key, Some(&mission), "bad_kind", detail, &payload, source);
        return;
    }
    match keys::parse(&key) {
        Ok((mission, Topic::Utterance)) => {
            let _ = in_tx.send(Inbound::Utterance { key, mission, payload, source });
        }
        Ok((mission, Topic::Chat)) => {
            let _ = in_tx.send(Inbound::Chat { key, mission, payload, source });
        }
        Ok((mission, Topic::Commit)) => {
            let _ = in_tx.send(Inbound::Commit { key, mission, payload, source, reply });
        }
        Ok((_, _)) => {} // outputs: posterior, samples, committed, errors, tagged, questions, sim events
        Err(e) => {
            let mission = key.split('/').nth(1).and_then(|m| MissionName::new(m).ok());
            let e = bad(e.to_string(), mission.as_ref());
            if let Some(r) = reply {
                let _ = r.send(Err(e));
            }
        }
    }
}

/// An utterance accepted and about to be journalled.
struct Staged {
    mission: MissionName,
    handle: Arc<MissionHandle>,
    msg: UtteranceMessage,
    key: String,
    payload: Vec<u8>,
    source: Option<String>,
    /// The chat line it was tagged from.
    chat: Option<String>,
    /// It replaces the utterance of the chat line with the same id.
    correction: bool,
}

fn ingest_loop(
    shared: &Shared,
    mut ingest: Ingest,
    rx: std::sync::mpsc::Receiver<Inbound>,
) {
    while let Ok(first) = rx.recv() {
        // Group commit: take what is already waiting, journal it with one fsync per mission.
        let mut batch = vec![first];
        while batch.len() < 256 {
            match rx.try_recv() {
                Ok(m) => batch.push(m),
                Err(_) => break,
            }
        }
        let mut staged: Vec<Staged> = Vec::new();
        for m in batch {
            match m {
                Inbound::Utterance { key, mission, payload, source } => {
                    if let Some(s) = stage(shared, &mut ingest, key, mission, payload, source, &staged) {
                        staged.push(s);
                    }
                }
                Inbound::Chat { key, mission, payload, source } => chat(shared, &mut ingest, key, mission, payload, source, &mut staged),
                Inbound::Commit { key, mission, payload, source, reply } => {
                    // What arrived before the commit is journalled (and applied) before it: the
                    // journal's order is the order of arrival, and a commit is made against
                    // every utterance that came first.
                    journal_utterances(shared, &mut ingest, std::mem::take(&mut staged));
                    let result = commit(shared, &mut ingest, &key, &mission, &payload, source);
                    if let Some(r) = reply {
                        let _ = r.send(result);
                    }
                }
            }
        }
        journal_utterances(shared, &mut ingest, staged);
    }
}

/// Journals staged utterances, one fsync per mission, and hands what is on disk to the
/// missions' inboxes in order; those that cannot be journalled are refused.
fn journal_utterances(shared: &Shared, ingest: &mut Ingest, staged: Vec<Staged>) {
    if staged.is_empty() {
        return;
    }
    let mut by_mission: Vec<(MissionName, Vec<Record>)> = Vec::new();
    let mut next_seq: HashMap<MissionName, u64> = HashMap::new();
    let mut seqs: Vec<u64> = Vec::with_capacity(staged.len());
    // Positions given in this batch to chat lines, for corrections in the same batch.
    let mut chat_seqs: HashMap<(MissionName, String), u64> = HashMap::new();
    for s in &staged {
        let adm = &ingest.admissions[&s.mission];
        // A correction keeps the position of the line it corrects.
        let original = s.msg.id.as_ref().and_then(|id| {
            adm.chat_ids.get(id).copied().flatten().or_else(|| chat_seqs.get(&(s.mission.clone(), id.clone())).copied())
        });
        let seq = match (s.correction, original) {
            (true, Some(original)) => original,
            _ => {
                let seq = next_seq.entry(s.mission.clone()).or_insert_with(|| adm.utterances as u64);
                *seq += 1;
                *seq
            }
        };
        if let (Some(id), Some(_)) = (&s.msg.id, &s.chat) {
            chat_seqs.insert((s.mission.clone(), id.clone()), seq);
        }
        seqs.push(seq);
        let rec = Record::Utterance {
            seq,
            id: s.msg.id.clone(),
            label: s.msg.label.clone(),
            speaker: s.msg.speaker.clone(),
            utterance: s.msg.utterance.clone(),
            at_unix_ms: now_ms(),
            act: s.msg.act,
            chat: s.chat.clone(),
            correction: s.correction,
        };
        match by_mission.iter_mut().find(|(m, _)| *m == s.mission) {
            Some((_, v)) => v.push(rec),
            None => by_mission.push((s.mission.clone(), vec![rec])),
        }
    }
    let mut failed: HashSet<MissionName> = HashSet::new();
    for (m, records) in &by_mission {
        if let Err(e) = ingest.journal.append(m, records) {
            failed.insert(m.clone());
            for s in staged.iter().filter(|s| s.mission == *m) {
                shared.error(&s.key, Some(m), "journal", format!("cannot journal the utterance, so it was not accepted: {e}"), &s.payload, s.source.clone());
            }
        }
    }
    // What is on disk goes to its mission's inbox, in order.
    for (s, seq) in staged.into_iter().zip(seqs).filter(|(s, _)| !failed.contains(&s.mission)) {
        let adm = ingest.admissions.get_mut(&s.mission).expect("staged missions are admitted");
        if s.correction {
            adm.correct(&s.msg.utterance);
        } else {
            adm.admit(&s.msg.utterance, s.msg.id.as_deref());
        }
        if let (Some(id), Some(_)) = (&s.msg.id, &s.chat) {
            adm.chat_ids.insert(id.clone(), Some(seq));
        }
        let n = adm.utterances;
        s.handle.inbox.lock_robust().push(Inboxed { utterance: s.msg.utterance.clone(), id: s.msg.id.clone(), correction: s.correction });
        shared.enqueue(&s.mission, Need::Fresh);
        let who = s.msg.speaker.as_ref().map(|w| format!("{w}: ")).unwrap_or_default();
        let text = match (&s.chat, s.correction) {
            (_, true) => format!("correction of {}: {}", s.msg.id.as_deref().unwrap_or("?"), s.msg.utterance),
            (Some(line), false) => format!("{who}{line}  →  {}", s.msg.utterance),
            (None, false) => s.msg.utterance.to_string(),
        };
        shared.record(RecEvent::Utterance { mission: s.mission.to_string(), n, label: s.msg.label.clone(), text });
    }
}

/// Decodes and checks an utterance against its mission and the limits; errors are published.
fn stage(
    shared: &Shared,
    ingest: &mut Ingest,
    key: String,
    mission: MissionName,
    payload: Vec<u8>,
    source: Option<String>,
    staged: &[Staged],
) -> Option<Staged> {
    let limits = shared.config.limits;
    let fail = |reason: &str, detail: String| {
        shared.error(&key, Some(&mission), reason, detail, &payload, source.clone());
        None
    };
    if payload.len() > limits.max_payload_bytes {
        return fail("oversize", format!("the payload has {} bytes; the limit is {}", payload.len(), limits.max_payload_bytes));
    }
    let msg = match UtteranceMessage::decode(&payload) {
        Ok(m) => m,
        Err(e) => return fail(e.kind(), e.to_string()),
    };
    stage_message(shared, ingest, key, mission, msg, payload, source, staged, None)
}

/// Checks a decoded utterance (put, or tagged from a chat line) against its mission and the
/// limits; errors are published.
#[allow(clippy::too_many_arguments)]
fn stage_message(
    shared: &Shared,
    ingest: &mut Ingest,
    key: String,
    mission: MissionName,
    msg: UtteranceMessage,
    payload: Vec<u8>,
    source: Option<String>,
    staged: &[Staged],
    chat: Option<String>,
) -> Option<Staged> {
    let limits = shared.config.limits;
    let fail = |reason: &str, detail: String| {
        shared.error(&key, Some(&mission), reason, detail, &payload, source.clone());
        None
    };
    if msg.utterance.len() > limits.max_predicates_per_utterance {
        return fail("limit", format!("the utterance has {} predicates; the limit is {}", msg.utterance.len(), limits.max_predicates_per_utterance));
    }
    if !ingest.knows(shared, &mission) {
        // A new mission: the utterance must fit its definition before the mission takes a
        // place in memory (and perhaps costs another its place).
        let def = match shared.definition(&mission) {
            Ok(d) => d,
            Err((reason, detail)) => return fail(&reason, detail),
        };
        if let Some(e) = msg.utterance.steps().iter().flatten().find_map(|p| def.resolve(p).err()) {
            return fail("unknown_predicate", e.to_string());
        }
    }
    let staged_in_batch: HashSet<MissionName> = staged.iter().map(|s| s.mission.clone()).collect();
    let (handle, adm) = match ingest.load(shared, &mission, &staged_in_batch) {
        Ok(loaded) => loaded,
        Err((reason, detail)) => return fail(&reason, detail),
    };
    let in_batch: Vec<&Staged> = staged.iter().filter(|s| s.mission == mission).collect();
    // An utterance with a chat line's id corrects that line's tags (unless it comes from chat
    // itself: a chat line sent again is a replay).
    // (The line may still be in this batch, not yet journalled: its correction is one too.)
    let correction = chat.is_none()
        && msg.id.as_ref().is_some_and(|id| {
            (adm.chat_ids.contains_key(id) && adm.seen_ids.contains(id)) || in_batch.iter().any(|s| s.chat.is_some() && s.msg.id.as_ref() == Some(id))
        });
    if let Some(id) = &msg.id
        && !correction
        && (adm.seen_ids.contains(id) || in_batch.iter().any(|s| s.msg.id.as_ref() == Some(id))) {
            return None; // a replay of an utterance already accepted: idempotent
        }
    if !correction && adm.utterances + in_batch.len() >= limits.max_utterances_per_mission {
        return fail("limit", format!("mission {mission} has {} utterances, its limit", adm.utterances + in_batch.len()));
    }
    let mut new = match adm.new_elements(&msg.utterance) {
        Ok(n) => n,
        Err(e) => return fail("unknown_predicate", e.to_string()),
    };
    for s in &in_batch {
        if let Ok(theirs) = adm.new_elements(&s.msg.utterance) {
            new.extend(theirs);
        }
    }
    if adm.universe.len() + new.len() > limits.max_universe {
        return fail("limit", format!("the universe would grow to {} predicates; the limit is {}", adm.universe.len() + new.len(), limits.max_universe));
    }
    Some(Staged { mission, handle, msg, key, payload, source, chat, correction })
}

/// A chat line: decoded, tagged with the mission's vocabulary, what the tagger made of it
/// published on `tagged`, and — when it gave an utterance — staged like any utterance (its id
/// the message's, or `chat-<n>`). A line that gave none is journalled (after what came before
/// it) and reported on `errors`.
fn chat(shared: &Shared, ingest: &mut Ingest, key: String, mission: MissionName, payload: Vec<u8>, source: Option<String>, staged: &mut Vec<Staged>) {
    let fail = |reason: &str, detail: String| {
        shared.error(&key, Some(&mission), reason, detail, &payload, source.clone());
    };
    let msg = match protocol::ChatMessage::decode(&payload) {
        Ok(m) => m,
        Err(e) => return fail(e.kind(), e.to_string()),
    };
    let def = match shared.definition(&mission) {
        Ok(d) => d,
        Err((reason, detail)) => return fail(&reason, detail),
    };
    let tagger = match shared.tagger(&def) {
        Ok(t) => t,
        Err((reason, detail)) => return fail(&reason, detail),
    };
    // A line sent again (same id) is a replay.
    if let Some(id) = &msg.id
        && let Some(adm) = ingest.admissions.get(&mission)
        && (adm.chat_ids.contains_key(id) || adm.seen_ids.contains(id))
    {
        return;
    }
    let id = msg.id.clone().unwrap_or_else(|| format!("chat-{}-{}", now_ms(), shared.chat_lines.fetch_add(1, Ordering::Relaxed)));
    let speaker = msg.speaker.clone().or(source.clone());
    let line = protocol::ChatLine { line: 0, speaker: speaker.clone(), text: msg.text.clone() };
    let tagged = tagger.tag(&msg.text);
    shared.put(mission.key(Topic::Tagged), &tagged_line(mission.as_str(), &id, &line, &tagged));
    match tagged {
        Ok(t) => {
            let um = UtteranceMessage { id: Some(id), label: None, speaker, act: Some(t.act), utterance: t.utterance };
            if let Some(s) = stage_message(shared, ingest, key, mission, um, payload, source, staged, Some(msg.text)) {
                staged.push(s);
            }
        }
        Err(e) => {
            fail("untagged", format!("chat line {id}: {e}"));
            // In arrival order: what was staged before it goes to disk first.
            journal_utterances(shared, ingest, std::mem::take(staged));
            let staged_none = HashSet::new();
            let Ok((_, adm)) = ingest.load(shared, &mission, &staged_none) else { return };
            adm.chat_ids.insert(id.clone(), None);
            let rec = Record::Untagged { id, speaker, chat: msg.text, reason: e.to_string(), at_unix_ms: now_ms() };
            if let Err(err) = ingest.journal.append(&mission, &[rec]) {
                eprintln!("inferd: {mission}: cannot journal an untagged chat line: {err}");
            }
        }
    }
}

/// Commits the best plan or an operator's plan, after validating it.
fn commit(
    shared: &Shared,
    ingest: &mut Ingest,
    key: &str,
    mission: &MissionName,
    payload: &[u8],
    source: Option<String>,
) -> Result<CommittedPlan, ErrorMessage> {
    let err = |reason: &str, detail: String| Err(shared.error(key, Some(mission), reason, detail, payload, source.clone()));
    if payload.len() > shared.config.limits.max_payload_bytes {
        return err("oversize", format!("the payload has {} bytes; the limit is {}", payload.len(), shared.config.limits.max_payload_bytes));
    }
    let req = match CommitRequest::decode(payload) {
        Ok(r) => r,
        Err(e) => return err(e.kind(), e.to_string()),
    };
    if req.plan.is_none() && !ingest.knows(shared, mission) {
        return err("no_plan", format!("mission {mission} has no posterior yet: send utterances first, or a plan"));
    }
    let (handle, adm) = match ingest.load(shared, mission, &HashSet::new()) {
        Ok(loaded) => loaded,
        Err((reason, detail)) => return err(&reason, detail),
    };
    adm.last_input = Instant::now();
    // A commit id already answered (a client retrying after a reconnect, or after this daemon
    // restarted) gets the same answer: the robots are not sent the plan again.
    if let Some(done) = req.id.as_ref().and_then(|id| adm.commit_ids.get(id)) {
        return Ok(done.clone());
    }
    let latest = handle.latest.lock_robust().as_ref().map(|s| (s.plan.clone(), s.utterances));
    let (plan, plan_source, utterances) = match (&req.plan, latest) {
        (Some(p), _) => (p.clone(), PlanSource::Operator, adm.utterances),
        (None, Some((p, u))) => (p, PlanSource::Posterior, u),
        (None, None) if adm.utterances > 0 => {
            return err("no_plan", format!("mission {mission} has no posterior yet (it is sampling its first, or reloading from its journal): retry shortly, or send a plan"));
        }
        (None, None) => return err("no_plan", format!("mission {mission} has no posterior yet: send utterances first, or a plan")),
    };
    let mut steps: Vec<Vec<ActionCall>> = Vec::new();
    for step in plan.steps() {
        let mut calls = Vec::new();
        for p in step {
            match handle.mission.resolve(p) {
                Ok(c) if c.len() == 1 => calls.push(c.into_iter().next().unwrap()),
                Ok(_) => return err("invalid_plan", format!("{p} stands for several actions; a committed plan names one")),
                Err(e) => return err("unknown_predicate", e.to_string()),
            }
        }
        if !calls.is_empty() {
            steps.push(calls);
        }
    }
    let report = handle.mission.task().ground().validate_steps(&StepPlan { steps: steps.clone() });
    if !report.is_valid() && !req.force {
        return err("invalid_plan", format!("not committed: {report}"));
    }
    let seq = adm.commits + 1;
    let at = now_ms();
    let committed = CommittedPlan {
        mission: mission.to_string(),
        seq,
        id: req.id.clone(),
        by: req.by.as_ref().map(|b| excerpt(b, ECHO_LIMIT)),
        source: plan_source,
        plan: plan.clone(),
        actions: steps.iter().map(|s| s.iter().map(ToString::to_string).collect()).collect(),
        report,
        utterances,
        committed_at_unix_ms: at,
    };
    let record = Record::Commit {
        seq,
        plan,
        at_unix_ms: at,
        id: req.id.clone(),
        principal: committed.by.clone(),
        attachment: source.clone(),
        force: req.force,
        committed: Some(Box::new(committed.clone())),
    };
    if let Err(e) = ingest.journal.append(mission, &[record]) {
        return err("journal", format!("cannot journal the commit, so it was not made: {e}"));
    }
    if let Some(adm) = ingest.admissions.get_mut(mission) {
        adm.commits = seq;
        if let Some(id) = &req.id {
            adm.commit_ids.insert(id.clone(), committed.clone());
        }
    }
    let gantt = Gantt::of(&committed.plan, &committed.actions, &lane_order(&handle.mission));
    shared.put(mission.key(Topic::Committed), &committed);
    shared.record(RecEvent::Committed { mission: mission.to_string(), committed: Box::new(committed.clone()), gantt });
    Ok(committed)
}

fn sampler_loop(shared: &Shared) {
    let mix = MoveMix::marginal();
    loop {
        let (name, threads) = {
            let mut q = shared.queue.lock_robust();
            loop {
                if shared.stop.load(Ordering::SeqCst) {
                    return;
                }
                if let Some(n) = q.pop() {
                    break (n, q.threads_for_slice(shared.config.threads.max(1)));
                }
                q = shared.wake.wait(q).unwrap_or_else(|p| p.into_inner());
            }
        };
        let Some(handle) = shared.missions.lock_robust().get(&name).cloned() else {
            shared.finished_slice(&name, true);
            continue;
        };
        let slice = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let arrived = std::mem::take(&mut *handle.inbox.lock_robust());
            let mut l = handle.live.lock_robust();
            for a in arrived {
                // Admitted against the same mission already: it cannot fail here.
                let applied = if a.correction { l.correct(&a.utterance, a.id.as_deref()) } else { l.apply(&a.utterance, a.id.as_deref()) };
                if let Err(e) = applied {
                    eprintln!("inferd: {name}: {e}");
                }
            }
            let out = l.slice(&mix, threads);
            (out, lane_order(&l.mission), l.sample_count)
        }));
        let Ok((out, lanes, samples_so_far)) = slice else {
            // A bug, not an input: report it, leave the mission idle, keep serving the rest.
            shared.error(&name.key(Topic::Posterior), Some(&name), "internal", "sampling this mission failed; it is paused until its next utterance".into(), b"", None);
            shared.finished_slice(&name, true);
            continue;
        };
        if let Some(summary) = out.summary {
            *handle.latest.lock_robust() = Some(summary.clone());
            let json = Arc::new(serde_json::to_vec(&summary).expect("summaries serialize"));
            shared.latest.lock_robust().insert(name.clone(), json.clone());
            let _ = shared.out.send(Out { key: name.key(Topic::Posterior), payload: json.as_ref().clone() });
            let gantt = Gantt::of(&summary.plan, &summary.actions, &lanes);
            shared.record(RecEvent::Summary { mission: name.to_string(), summary: Box::new(summary), sample_count: samples_so_far, gantt });
            for s in &out.samples {
                shared.put(name.key(Topic::Samples), s);
            }
        }
        if let Some(q) = out.questions {
            shared.put(name.key(Topic::Questions), &q);
            let utterances = handle.latest.lock_robust().as_ref().map_or(0, |s| s.utterances);
            shared.record(RecEvent::Questions { mission: name.to_string(), questions: q, utterances, sample_count: samples_so_far });
        }
        shared.finished_slice(&name, out.idle);
    }
}

#[cfg(test)]
mod queue_tests {
    use super::*;

    fn m(s: &str) -> MissionName {
        MissionName::new(s).unwrap()
    }

    #[test]
    fn fresh_missions_go_first_and_a_running_mission_is_never_handed_out_twice() {
        let mut q = WorkQueue::default();
        assert!(q.push(&m("a"), Need::More));
        assert!(q.push(&m("b"), Need::More));
        assert!(q.push(&m("c"), Need::Fresh));
        assert!(!q.push(&m("b"), Need::Fresh), "promoted, not queued twice");
        assert_eq!(q.pop(), Some(m("c")));
        assert_eq!(q.pop(), Some(m("b")));
        // b is running: a new utterance for it waits until its slice ends.
        assert!(!q.push(&m("b"), Need::Fresh));
        assert_eq!(q.pop(), Some(m("a")));
        assert_eq!(q.pop(), None);
        assert!(q.finish(&m("b"), true), "idle, but an utterance came in meanwhile");
        assert_eq!(q.pop(), Some(m("b")));
        assert!(!q.finish(&m("b"), true));
        assert!(q.finish(&m("a"), false), "not idle: more");
        assert_eq!(q.threads_for_slice(2), 1, "a waits: each slice gets its own thread");
        assert!(!q.finish(&m("c"), true));
        assert_eq!(q.pop(), Some(m("a")));
        assert_eq!(q.threads_for_slice(2), 2, "only a runs: it may use the idle thread too");
        assert_eq!(q.pop(), None);
    }
}

/// What the tagger made of a chat line, as `huddle/<mission>/tagged` carries it.
pub fn tagged_line(mission: &str, id: &str, line: &protocol::ChatLine, tagged: &Result<tagger::Tagged, tagger::Untagged>) -> protocol::TaggedLine {
    let (utterance, act, spans, confidence, untagged, unknown) = match tagged {
        Ok(t) => (Some(t.utterance.clone()), Some(t.act), t.spans.clone(), t.confidence, None, t.unknown.clone()),
        Err(e) => {
            let (act, unknown) = match e {
                tagger::Untagged::NoPredicate { act, unknown, .. } => (*act, unknown.clone()),
                tagger::Untagged::NotUnderstood { unknown } => (None, unknown.clone()),
                _ => (None, Vec::new()),
            };
            (None, act, Vec::new(), 0.0, Some(e.to_string()), unknown)
        }
    };
    protocol::TaggedLine { mission: mission.to_string(), id: id.to_string(), speaker: line.speaker.clone(), line: line.text.clone(), utterance, act, spans, confidence, untagged, unknown }
}
