//! The `inferd` command line: what each subcommand reads and prints. `main.rs` only parses.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand};
use mission::Mission;
use protocol::Dialogue;

use inference::chat::Phrasings;
use inference::corpus;
use inference::eval::{self, Condition};
use inference::model::{Model, ModelKind, Params, Wildcard};
use inference::sampler::{self, SamplerKind, Schedule, Starts};
use inference::summary::summarize;

#[derive(Parser, Debug)]
#[command(name = "inferd", version, about = "Infer a team's final plan from its planning conversation")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Infer the final plan of one dialogue file.
    Infer(InferArgs),
    /// Generate a synthetic corpus of planning sessions with their true final plans.
    Corpus(CorpusArgs),
    /// Evaluate a sampler on a corpus under the paper's four conditions.
    Eval(EvalArgs),
    /// Fit a model's constants on the training sessions of corpora (JSON lines).
    Fit(FitArgs),
    /// Measure sampler speed (JSON lines).
    Bench(BenchArgs),
    /// Run the live daemon: utterances in over Zenoh, posteriors out over Zenoh and to Rerun.
    Run(RunArgs),
    /// Read a daemon's journal: what a mission accepted and what was sent to its robots.
    Journal(JournalArgs),
    /// Tag a chat transcript: for each line, the structured utterance in the paper's notation
    /// with its act (`[propose]: ({ST(rr,B)})`), or `untagged: <reason>` — one output line per
    /// input line (blank for blank lines, comments echoed), so a script can score the tagger.
    Tag(TagArgs),
    /// Score the tagger on a corpus written as chat: tag-level precision and recall, order
    /// within an utterance, act accuracy, and the final plan from tagged against gold input.
    TagEval(TagEvalArgs),
}

#[derive(Args, Debug)]
pub struct TagArgs {
    #[arg(long, default_value = "missions/rescue")]
    pub mission: PathBuf,
    /// The transcript: one message per line, an optional `speaker:` prefix, `#` comments.
    pub transcript: PathBuf,
    /// One JSON object per line instead (what `huddle/<mission>/tagged` carries).
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct TagEvalArgs {
    /// A corpus directory made by `inferd corpus`.
    #[arg(long)]
    pub corpus: PathBuf,
    #[arg(long, default_value = "missions/rescue")]
    pub mission: PathBuf,
    /// Which phrasings the chat is written with: `twenty-ninth` (the default: written without
    /// reading the tagger after it was corrected on `twenty-eighth`, the only family still held
    /// out); `twenty-eighth`, `twenty-seventh`, `twenty-sixth`, `twenty-fifth`, `twenty-fourth`, `twenty-third`, `twenty-second`, `twenty-first`, `twentieth`, `nineteenth`, `eighteenth`, `seventeenth`, `sixteenth`, `fifteenth`, `fourteenth`, `thirteenth`, `twelfth`, `eleventh`, `tenth`, `ninth`, `eighth`,
    /// `seventh`, `sixth`, `unseen`, `blind`, `fresh` and `heldout` (each scored blind once,
    /// then the tagger was corrected on its failures); or `dev` (what the tagger was written
    /// against).
    #[arg(long, default_value = "twenty-ninth", value_parser = clap::builder::PossibleValuesParser::new(Phrasings::ALL.map(|(name, _)| name)))]
    pub phrasings: String,
    /// Only the sessions of this split (default: test).
    #[arg(long, default_value = "test")]
    pub split: corpus::Split,
    /// Conditions the final plan is compared under (default: pddl).
    #[arg(long, value_delimiter = ',', default_value = "pddl")]
    pub conditions: Vec<String>,
    /// Write each session's chat transcript and its gold tags here (`<session>.chat`,
    /// `<session>.gold.dialogue`).
    #[arg(long)]
    pub write: Option<PathBuf>,
    #[command(flatten)]
    pub sampling: SamplingArgs,
}

#[derive(Args, Debug)]
pub struct JournalArgs {
    #[command(subcommand)]
    pub command: JournalCommand,
}

#[derive(Subcommand, Debug)]
pub enum JournalCommand {
    /// A mission's audit trail, record by record in the order they arrived: utterances, and
    /// each commit with its id, who sent it, whether it was forced, the validator's verdict and
    /// the utterances it was made against. Reads the journal without changing it.
    Show {
        /// The mission.
        mission: String,
        /// The daemon's journal directory (default: the user's data directory, as `inferd run`).
        #[arg(long)]
        journal: Option<PathBuf>,
        /// One JSON record per line instead (the journal's own records).
        #[arg(long)]
        json: bool,
    },
}

/// `inferd run`. With no options: a peer on tcp/127.0.0.1:7447 serving every mission.
#[derive(Args, Debug, Clone)]
pub struct RunArgs {
    /// The mission definition for missions without their own directory under --missions-root.
    #[arg(long, default_value = "missions/rescue")]
    pub mission: PathBuf,
    /// A mission named M uses the definition in DIR/M when that has a mission.toml.
    #[arg(long, default_value = "missions")]
    pub missions_root: PathBuf,
    /// Which missions to serve: a key expression over huddle/<mission> (e.g. "huddle/alpha-$*" for every mission whose name starts with alpha-).
    #[arg(long, default_value = "huddle/*")]
    pub missions: String,
    /// Zenoh endpoints to connect to (tcp/HOST:PORT), or a Rerun viewer to stream to
    /// (rerun+http://HOST:PORT/proxy).
    #[arg(long, help_heading = "Bus (Zenoh)")]
    pub connect: Vec<String>,
    /// Where to journal accepted utterances (default: the user's data directory).
    #[arg(long)]
    pub journal: Option<PathBuf>,
    /// Record to this .rrd file.
    #[arg(long)]
    pub save: Option<PathBuf>,
    /// Serve the recording over gRPC on 127.0.0.1 for viewers to join (default port 9876).
    #[arg(long, num_args = 0..=1, default_missing_value = "9876")]
    pub serve: Option<u16>,
    /// Serve the dashboard in the browser: the Rerun web viewer on http://127.0.0.1:PORT
    /// (default 9090), connected to the recording's gRPC server (--serve's port, or 9876).
    #[arg(long, num_args = 0..=1, default_missing_value = "9090")]
    pub web: Option<u16>,
    /// The address the gRPC and web servers listen on. Only 127.0.0.1 by default; an
    /// operations centre's screens on other machines need 0.0.0.0 (or this host's address),
    /// and a firewall that admits only them.
    #[arg(long, default_value = "127.0.0.1")]
    pub bind: std::net::IpAddr,
    /// A Rerun recording id, to merge with another process's recording (the simulator's).
    #[arg(long)]
    pub recording_id: Option<String>,
    /// Chains per mission.
    #[arg(long, default_value_t = 4)]
    pub chains: usize,
    /// Sampler threads (default: every core).
    #[arg(long)]
    pub threads: Option<usize>,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    // As a peer with no --listen and no --zenoh-config, the daemon listens on tcp/127.0.0.1:7447.
    #[command(flatten)]
    pub bus: bus::BusArgs,
    #[command(flatten)]
    pub limits: LimitArgs,
}

/// The daemon's bounds; an input over one is refused with a `limit` or `oversize` error.
#[derive(Args, Debug, Clone)]
#[command(next_help_heading = "Limits")]
pub struct LimitArgs {
    /// Largest utterance or commit payload, in bytes.
    #[arg(long, default_value_t = crate::daemon::Limits::default().max_payload_bytes)]
    pub max_payload_bytes: usize,
    /// Most predicates in one utterance.
    #[arg(long, default_value_t = crate::daemon::Limits::default().max_predicates_per_utterance)]
    pub max_predicates: usize,
    /// Most utterances accepted into one mission.
    #[arg(long, default_value_t = crate::daemon::Limits::default().max_utterances_per_mission)]
    pub max_utterances: usize,
    /// Most missions held in memory; when full, the one idle longest is unloaded to its journal.
    #[arg(long, default_value_t = crate::daemon::Limits::default().max_missions)]
    pub max_missions: usize,
    /// Most distinct predicates (the plan universe) in one mission.
    #[arg(long, default_value_t = crate::daemon::Limits::default().max_universe)]
    pub max_universe: usize,
}

impl From<&LimitArgs> for crate::daemon::Limits {
    fn from(a: &LimitArgs) -> Self {
        crate::daemon::Limits {
            max_payload_bytes: a.max_payload_bytes,
            max_predicates_per_utterance: a.max_predicates,
            max_utterances_per_mission: a.max_utterances,
            max_missions: a.max_missions,
            max_universe: a.max_universe,
        }
    }
}

impl RunArgs {
    pub fn config(&self) -> Result<crate::daemon::Config> {
        let (rerun_urls, endpoints) = recording::split_connect(&self.connect);
        if rerun_urls.len() > 1 {
            bail!("one Rerun viewer to --connect to, not {}", rerun_urls.len());
        }
        let mut c = crate::daemon::Config::embedded(self.journal.clone().unwrap_or_else(crate::daemon::default_journal_dir));
        c.bus = self.bus.config(endpoints, bus::DefaultEndpoint::Listen);
        c.missions = self.missions.clone();
        c.definition = self.mission.clone();
        c.missions_root = Some(self.missions_root.clone());
        c.rerun = crate::daemon::recording::RerunSinks {
            save: self.save.clone(),
            connect: rerun_urls.first().cloned(),
            serve: self.serve,
            web: self.web,
            bind: Some(self.bind),
            recording_id: self.recording_id.clone(),
        };
        c.sampling.chains = self.chains.max(1);
        c.sampling.seed = self.seed;
        if let Some(t) = self.threads {
            c.threads = t.max(1);
        }
        c.limits = (&self.limits).into();
        Ok(c)
    }
}

/// `--sampler`'s values, listed in `--help` (the `inference` crate knows nothing of clap).
fn sampler_kind() -> impl clap::builder::TypedValueParser<Value = SamplerKind> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(SamplerKind::ALL.map(SamplerKind::name))
        .map(|s| s.parse::<SamplerKind>().expect("one of the listed names"))
}

/// The model and sampler settings shared by `infer` and `eval`.
#[derive(Args, Debug, Clone)]
pub struct SamplingArgs {
    /// Which sampler: the paper's, or the marginal sampler (default).
    #[arg(long, default_value_t = SamplerKind::Marginal, value_parser = sampler_kind())]
    pub sampler: SamplerKind,
    /// Seed of every random choice; the same seed gives the same result.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Multiplies the number of MH steps (the paper's schedule is 1.2 M, `--budget 1`); the
    /// marginal sampler's chains stop short of it once they have converged (`--no-early-stop`).
    #[arg(long, default_value_t = 1.0)]
    pub budget: f64,
    /// The model of the conversation: `mixture` (an utterance may speak of an alternative the
    /// team later drops, not of the final plan; the default) or `paper` (the seed paper's,
    /// exactly; the default with `--sampler paper`). The constants below default to the model's
    /// own, fitted on training sessions.
    #[arg(long, value_parser = model_kind())]
    pub model: Option<ModelKind>,
    /// w_p: probability that a mention comes from its own step.
    #[arg(long)]
    pub w_p: Option<f64>,
    /// α: log prior weight of a valid plan.
    #[arg(long)]
    pub alpha: Option<f64>,
    /// β: log weight of an utterance's order agreeing with the plan.
    #[arg(long)]
    pub beta: Option<f64>,
    /// Mixture model: log-odds that the first and the last utterance speak of the final plan.
    #[arg(long)]
    pub relevance_first: Option<f64>,
    #[arg(long)]
    pub relevance_last: Option<f64>,
    /// Mixture model: log prior weight of each step of a plan.
    #[arg(long)]
    pub step_weight: Option<f64>,
    /// Log prior weight of each action that starts later than its preconditions allow (the
    /// schedule prior; needs a specification).
    #[arg(long)]
    pub late_weight: Option<f64>,
    /// Log prior weight of each task beyond an agent's first in one step.
    #[arg(long)]
    pub overlap_weight: Option<f64>,
    /// The schedule prior's weight where no domain with the mission's rules is known (PDDL-2,
    /// No PDDL): each action that shares an object with none in the step just before its own.
    #[arg(long)]
    pub shared_late_weight: Option<f64>,
    /// Log weight of an utterance order that states the plan's coarsely: each of its sets (two
    /// or more) one step of the plan or two in a row, in order (4 in the mixture model, the
    /// training splits' best; 0 in the paper's: no more than any other order).
    #[arg(long)]
    pub coarse_beta: Option<f64>,
    /// Log prior weight of each action that brings about nothing an action before it does not
    /// (a second robot sent to a room the first inspects): read from the specification's
    /// domain, or without one from the actions' tasks and objects (−2 in the mixture model).
    #[arg(long)]
    pub redundant_weight: Option<f64>,
    /// Log prior weight of each action whose agent sits idle at an earlier step at which the
    /// action could already have run (everything it needs brought about before that step);
    /// read from the specification's domain (PDDL, PDDL-1); −0.25 in the mixture model. Write a
    /// negative value as `--delay-weight=-2`.
    #[arg(long)]
    pub delay_weight: Option<f64>,
    /// Mixture model: log-odds added to the relevance of an utterance that a later one revises
    /// (orders two of its one-grounding mentions the other way round). Write a negative value as
    /// `--revised-weight=-1`.
    #[arg(long)]
    pub revised_weight: Option<f64>,
    /// The share of utterances whose order speaks only for the mentions heard from their own
    /// steps: a noise mention (a typo, a dropped alternative) has no step and costs the same in
    /// every plan; the rest are read as the paper reads them, a noise mention's latent step
    /// ordered with the others. 1 (the mixture model's default): that reading alone; 0: the
    /// paper's.
    #[arg(long, value_parser = share)]
    pub unordered_share: Option<f64>,
    /// How a wildcard mention counts a step holding several of its groundings: summed, as the
    /// paper (default), or once.
    #[arg(long, default_value = "sum", value_parser = wildcard())]
    pub wildcard: Wildcard,
    /// Marginal sampler: where chains start — every chain from a random plan, or every other
    /// one from a plan built from the dialogue (default).
    #[arg(long, default_value = "mixed", value_parser = starts())]
    pub starts: Starts,
    /// Marginal sampler: return the best plan the chains visited, without climbing from it to
    /// the best plan no single move improves.
    #[arg(long)]
    pub no_polish: bool,
    /// Marginal sampler: parallel tempering with this many rungs per chain (1: none), the
    /// hottest at inverse temperature --hottest.
    #[arg(long)]
    pub rungs: Option<usize>,
    #[arg(long, value_parser = inverse_temperature)]
    pub hottest: Option<f64>,
    /// Marginal sampler: the first move mix (relocate, swap, merge/split), without exchanges
    /// and substitutions.
    #[arg(long)]
    pub classic_moves: bool,
    /// Marginal sampler: run every chain its whole share of the budget, instead of stopping the
    /// chains once they have converged with 200 effective samples.
    #[arg(long)]
    pub no_early_stop: bool,
}

fn model_kind() -> impl clap::builder::TypedValueParser<Value = ModelKind> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(ModelKind::ALL.map(ModelKind::name)).map(|s| s.parse::<ModelKind>().expect("one of the listed names"))
}

fn wildcard() -> impl clap::builder::TypedValueParser<Value = Wildcard> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(["sum", "once"]).map(|s| if s == "once" { Wildcard::Once } else { Wildcard::Sum })
}

/// A probability: a number in [0, 1].
fn share(s: &str) -> Result<f64, String> {
    let x: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if (0.0..=1.0).contains(&x) { Ok(x) } else { Err(format!("{x} is not a share: it must be in [0, 1]")) }
}

fn starts() -> impl clap::builder::TypedValueParser<Value = Starts> {
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(["random", "mixed"])
        .map(|s| if s == "random" { Starts::Random } else { Starts::Mixed })
}

impl SamplingArgs {
    pub fn params(&self) -> Params {
        let model = self.model();
        let d = Params::of(model);
        Params {
            w_p: self.w_p.unwrap_or(d.w_p),
            alpha: self.alpha.unwrap_or(d.alpha),
            beta: self.beta.unwrap_or(d.beta),
            wildcard: self.wildcard,
            model,
            relevance_first: self.relevance_first.unwrap_or(d.relevance_first),
            relevance_last: self.relevance_last.unwrap_or(d.relevance_last),
            step_weight: self.step_weight.unwrap_or(d.step_weight),
            late_weight: self.late_weight.unwrap_or(d.late_weight),
            overlap_weight: self.overlap_weight.unwrap_or(d.overlap_weight),
            shared_late_weight: self.shared_late_weight.unwrap_or(d.shared_late_weight),
            coarse_beta: self.coarse_beta.unwrap_or(d.coarse_beta),
            redundant_weight: self.redundant_weight.unwrap_or(d.redundant_weight),
            delay_weight: self.delay_weight.unwrap_or(d.delay_weight),
            revised_weight: self.revised_weight.unwrap_or(d.revised_weight),
            unordered_share: self.unordered_share.unwrap_or(d.unordered_share),
        }
    }

    /// The model asked for; without one, the default, or the paper's for the paper sampler.
    pub fn model(&self) -> ModelKind {
        match (self.model, self.sampler) {
            (Some(m), _) => m,
            (None, SamplerKind::Paper) => ModelKind::Paper,
            (None, _) => ModelKind::default(),
        }
    }

    /// The paper sampler samples the paper's model only (its latent steps have no place for the
    /// mixture's alternatives, nor for a noise mention without a step).
    pub fn check(&self) -> Result<()> {
        if self.sampler == SamplerKind::Paper && self.model() != ModelKind::Paper {
            bail!("--sampler paper samples the paper's model only, not --model {}", self.model());
        }
        if self.sampler == SamplerKind::Paper && self.unordered_share.is_some_and(|u| u != 0.0) {
            bail!("--sampler paper samples the paper's model only, with every noise mention's step ordered: not --unordered-share");
        }
        Ok(())
    }

    pub fn schedule(&self) -> Schedule {
        let mut s = Schedule::for_kind(self.sampler).scaled(self.budget);
        if self.sampler == SamplerKind::Marginal {
            s.starts = self.starts;
            s.polish = !self.no_polish;
            s.rungs = self.rungs.unwrap_or(s.rungs).max(1);
            s.hottest = self.hottest.unwrap_or(s.hottest);
            s.classic_moves = self.classic_moves;
            if self.no_early_stop {
                s.stop_ess = None;
            }
        }
        s
    }
}

#[derive(Args, Debug)]
pub struct InferArgs {
    /// The mission directory.
    #[arg(long, default_value = "missions/rescue")]
    pub mission: PathBuf,
    /// The dialogue file: one utterance per line in the paper's notation.
    #[arg(required_unless_present = "chat", conflicts_with = "chat")]
    pub dialogue: Option<PathBuf>,
    /// A chat transcript instead, tagged with the mission's vocabulary (one message per line,
    /// an optional `speaker:` prefix, `#` comments); untagged lines are listed on stderr.
    #[arg(long)]
    pub chat: Option<PathBuf>,
    /// The prior: pddl, a condition named in the mission (pddl-1, pddl-2), or none.
    #[arg(long, default_value = "pddl")]
    pub condition: String,
    /// Print the plan, marginals and diagnostics as JSON.
    #[arg(long)]
    pub json: bool,
    #[command(flatten)]
    pub sampling: SamplingArgs,
}

#[derive(Args, Debug)]
pub struct CorpusArgs {
    #[arg(long, default_value = "missions/rescue")]
    pub mission: PathBuf,
    /// Which generator: `paper` (the rescue scenario, modelled on the seed paper's excerpts;
    /// the default) or `teams` (any mission; revisions, rejections, summaries).
    #[arg(long, default_value = "paper", value_parser = clap::builder::PossibleValuesParser::new(["paper", "teams"]))]
    pub generator: String,
    /// How many sessions.
    #[arg(long, default_value_t = 23)]
    pub sessions: usize,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Where to write them.
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct EvalArgs {
    /// A corpus directory made by `inferd corpus`.
    #[arg(long)]
    pub corpus: PathBuf,
    #[arg(long, default_value = "missions/rescue")]
    pub mission: PathBuf,
    /// Conditions to run (default: the paper's four).
    #[arg(long, value_delimiter = ',')]
    pub conditions: Vec<String>,
    /// Only the sessions of this split (`train` or `test`; default: all).
    #[arg(long)]
    pub split: Option<corpus::Split>,
    /// One JSON line per session and condition instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Only the model asked for, without the paper's beside it.
    #[arg(long)]
    pub alone: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    #[command(flatten)]
    pub sampling: SamplingArgs,
}

#[derive(Args, Debug)]
pub struct FitArgs {
    /// Corpus directories made by `inferd corpus`; each one's mission is looked up by name
    /// under --missions-root. Only their training sessions are used.
    #[arg(long, required = true)]
    pub corpus: Vec<PathBuf>,
    #[arg(long, default_value = "missions")]
    pub missions_root: PathBuf,
    /// Conditions scored (default: pddl and none).
    #[arg(long, value_delimiter = ',', default_value = "pddl,none")]
    pub conditions: Vec<String>,
    /// Passes of coordinate ascent over the grid.
    #[arg(long, default_value_t = 2)]
    pub passes: usize,
    /// Only these constants (default: every one of the grid, in this order: late_weight,
    /// overlap_weight, shared_late_weight, coarse_beta, redundant_weight, delay_weight,
    /// revised_weight, unordered_share, step_weight, relevance_last, relevance_first, w_p, beta,
    /// alpha).
    #[arg(long, value_delimiter = ',')]
    pub axes: Vec<String>,
    #[command(flatten)]
    pub sampling: SamplingArgs,
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    #[arg(long, default_value = "missions/rescue")]
    pub mission: PathBuf,
    /// The dialogue to sample (default: the paper's Table 1 excerpt).
    #[arg(long)]
    pub dialogue: Option<PathBuf>,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Only this sampler (default: both).
    #[arg(long, value_parser = sampler_kind())]
    pub sampler: Option<SamplerKind>,
    /// Only this model (default: the paper's and the default one).
    #[arg(long, value_parser = model_kind())]
    pub model: Option<ModelKind>,
    /// Measure the live daemon instead: latency from an utterance's put to the first summary
    /// reflecting it, and time to convergence after the last utterance, on corpus sessions.
    #[arg(long)]
    pub live: bool,
    /// Live: corpus sessions to replay.
    #[arg(long, default_value_t = 10)]
    pub sessions: usize,
    /// Live: milliseconds between utterances (load: between one mission's utterances).
    #[arg(long, default_value_t = 200)]
    pub pace_ms: u64,
    /// Drive many missions at once instead: one JSON line per mission count.
    #[arg(long)]
    pub load: bool,
    /// Live: put each utterance as a chat line for the daemon to tag (`huddle/<m>/chat`).
    #[arg(long, requires = "live")]
    pub chat: bool,
    /// Time the chat tagger instead: every line of `--sessions` corpus sessions written as
    /// chat (in `--phrasings`), tagged `--rounds` times; one JSON line.
    #[arg(long)]
    pub tagger: bool,
    /// Tagger: which phrasings the chat is written with (default: `fresh`, the family every
    /// stop's figures were measured on).
    #[arg(long, default_value = "fresh", value_parser = clap::builder::PossibleValuesParser::new(Phrasings::ALL.map(|(name, _)| name)))]
    pub phrasings: String,
    /// Load: how many concurrent missions, one run each.
    #[arg(long, value_delimiter = ',', default_value = "10,100,1000")]
    pub missions: Vec<usize>,
    /// Load: sampler threads of the daemon (default: one per core).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Load: send each mission's conversation this many times, fresh ids each time (a soak).
    #[arg(long, default_value_t = 1)]
    pub rounds: usize,
    /// Load: the daemon's per-mission utterance limit (a soak fills it, then is refused).
    #[arg(long, default_value_t = crate::daemon::Limits::default().max_utterances_per_mission)]
    pub max_utterances: usize,
    /// Load: missions the daemon holds in memory; below --missions it unloads and reloads.
    #[arg(long, default_value_t = crate::daemon::Limits::default().max_missions)]
    pub max_missions: usize,
}

/// Runs a command, writing its output to `out`.
pub fn run(cli: Cli, out: &mut impl Write) -> Result<()> {
    match cli.command {
        Command::Infer(a) => infer(a, out),
        Command::Corpus(a) => corpus_cmd(a, out),
        Command::Eval(a) => eval_cmd(a, out),
        Command::Fit(a) => fit_cmd(a, out),
        Command::Bench(a) => bench(a, out),
        Command::Run(a) => {
            let config = a.config()?;
            let rt = runtime()?;
            rt.block_on(crate::daemon::run(config, shutdown_signal()))
        }
        Command::Journal(JournalArgs { command: JournalCommand::Show { mission, journal, json } }) => journal_show(&mission, journal, json, out),
        Command::Tag(a) => tag_cmd(a, out),
        Command::TagEval(a) => tag_eval(a, out),
    }
}

/// The runtime of the async commands. Two workers: they only move messages (sampling has its
/// own threads), and the machines this runs on have few cores.
pub fn runtime() -> Result<tokio::runtime::Runtime> {
    Ok(tokio::runtime::Builder::new_multi_thread().worker_threads(2).enable_all().build()?)
}

pub fn load_mission(dir: &Path) -> Result<Arc<Mission>> {
    Ok(Arc::new(Mission::load(dir).with_context(|| format!("cannot load the mission in {}", dir.display()))?))
}

pub fn load_dialogue(path: &Path) -> Result<Dialogue> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    text.parse::<Dialogue>().map_err(|e| {
        anyhow::anyhow!(e.diagnostics().iter().map(|d| d.in_file(&path.display().to_string())).collect::<Vec<_>>().join("\n"))
    })
}

/// The model of a dialogue under a condition.
pub fn build_model(mission: &Arc<Mission>, dialogue: &Dialogue, condition: &Condition, params: Params, source: &Path) -> Result<Model> {
    let prior = condition.prior(mission).map_err(anyhow::Error::msg)?;
    // Every predicate the mission cannot resolve, each where it is, before any is modelled.
    let mut errors = Vec::new();
    for (i, line) in dialogue.lines().iter().enumerate() {
        for (set, step) in line.utterance.steps().iter().enumerate() {
            for (k, p) in step.iter().enumerate() {
                if let Err(e) = mission.resolve(p) {
                    let at = dialogue.position(i, set, k).map_or_else(|| line.line.to_string(), |p| p.to_string());
                    errors.push(format!("{}:{at}: {e}", source.display()));
                }
            }
        }
    }
    if !errors.is_empty() {
        bail!("{}", errors.join("\n"));
    }
    let mut model = Model::new(mission.clone(), prior, params);
    for line in dialogue.lines() {
        model
            .add_utterance(&line.utterance)
            .map_err(|e| anyhow::anyhow!("{}:{}: {e}", source.display(), line.line))?;
    }
    Ok(model)
}

/// A chat transcript tagged with the mission's vocabulary, as a dialogue; each untagged line
/// is reported on stderr with its reason.
pub fn load_chat(mission: &Mission, path: &Path) -> Result<Dialogue> {
    let tagger = tagger::Tagger::new(mission)?;
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let lines = protocol::chat::transcript(&text);
    let tagged = tagger::tag_transcript(&tagger, &lines);
    for (l, t) in tagged.iter().flatten() {
        if let Err(e) = t {
            eprintln!("{}:{}: untagged: {e}", path.display(), l.line);
        }
    }
    Ok(tagger::dialogue_of(&tagged))
}

fn infer(a: InferArgs, out: &mut impl Write) -> Result<()> {
    a.sampling.check()?;
    let mission = load_mission(&a.mission)?;
    let (dialogue, source) = match (&a.chat, &a.dialogue) {
        (Some(chat), _) => (load_chat(&mission, chat)?, chat.clone()),
        (None, Some(d)) => (load_dialogue(d)?, d.clone()),
        (None, None) => bail!("give a dialogue file or --chat FILE"),
    };
    if dialogue.is_empty() {
        bail!("{}: the dialogue has no utterances", source.display());
    }
    let condition: Condition = a.condition.parse().map_err(anyhow::Error::msg)?;
    let model = build_model(&mission, &dialogue, &condition, a.sampling.params(), &source)?;
    let run = sampler::run(a.sampling.sampler, &model, &a.sampling.schedule(), a.sampling.seed);
    let s = summarize(&model, &run, a.sampling.sampler, mission.name(), 1);
    if a.json {
        writeln!(out, "{}", serde_json::to_string(&s.summary)?)?;
    } else {
        writeln!(out, "{}", s.summary.plan)?;
    }
    Ok(())
}

fn corpus_cmd(a: CorpusArgs, out: &mut impl Write) -> Result<()> {
    let mission = load_mission(&a.mission)?;
    let generator = if a.generator == "teams" { corpus::Generator::Teams } else { corpus::Generator::Paper };
    let sessions = generator.generate(&mission, a.sessions, a.seed).map_err(anyhow::Error::msg)?;
    corpus::write(&a.out, &sessions, mission.name(), a.seed).with_context(|| format!("cannot write {}", a.out.display()))?;
    // Report the corpus's shape, for comparison with the paper's 19% of discussed
    // predicates absent from the final plan.
    let mut absent = Vec::new();
    for s in &sessions {
        let model = build_model(&mission, &s.dialogue, &Condition::NoPddl, Params::paper(), &a.out)?;
        let truth: std::collections::BTreeSet<_> = s
            .truth
            .steps()
            .iter()
            .flatten()
            .flat_map(|p| mission.resolve(p).unwrap_or_default())
            .collect();
        let noise = model.universe().iter().filter(|c| !truth.contains(*c)).count();
        absent.push(noise as f64 / model.universe_len() as f64);
    }
    let invalid = sessions.iter().filter(|s| !s.truth_valid).count();
    writeln!(
        out,
        "wrote {} sessions to {} ({:.0}% of discussed predicates absent from the final plan on average; {} final plans invalid)",
        sessions.len(),
        a.out.display(),
        100.0 * absent.iter().sum::<f64>() / absent.len().max(1) as f64,
        invalid
    )?;
    Ok(())
}

fn eval_cmd(a: EvalArgs, out: &mut impl Write) -> Result<()> {
    a.sampling.check()?;
    let mission = load_mission(&a.mission)?;
    let (_, all) = corpus::read(&a.corpus).map_err(anyhow::Error::msg)?;
    // Each session keeps its index in the whole corpus, which seeds its runs: a session gets
    // the same result whichever split is asked for.
    let sessions: Vec<(usize, corpus::Session)> = all.into_iter().enumerate().filter(|(_, s)| a.split.is_none_or(|x| s.split == x)).collect();
    let conditions: Vec<Condition> = if a.conditions.is_empty() {
        Condition::paper()
    } else {
        a.conditions.iter().map(|c| c.parse()).collect::<Result<_, _>>().map_err(anyhow::Error::msg)?
    };
    let schedule = a.sampling.schedule();
    let bar = if a.quiet || a.json {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new((sessions.len() * conditions.len()) as u64).with_style(
            indicatif::ProgressStyle::with_template("{msg:>12} [{bar:30}] {pos}/{len} sessions × conditions, {elapsed} (eta {eta})")
                .expect("a valid template")
                .progress_chars("=> "),
        )
    };
    // The model asked for, and the paper's beside it on the same sessions and seeds.
    let params = a.sampling.params();
    let mut models = vec![params];
    if !a.alone && params.model != ModelKind::Paper {
        models.insert(0, Params::paper());
    }
    bar.set_length((models.len() * sessions.len() * conditions.len()) as u64);
    let mut tables = Vec::new();
    for params in models {
        let mut rows = Vec::new();
        for condition in &conditions {
            bar.set_message(format!("{} {condition}", params.model));
            let mut outcomes = Vec::new();
            for (si, session) in sessions.iter().map(|(i, s)| (*i, s)) {
                let seed = condition.seed(a.sampling.seed, si);
                let o = eval::evaluate(&mission, session, condition, a.sampling.sampler, &schedule, params, seed).map_err(anyhow::Error::msg)?;
                if a.json {
                    writeln!(out, "{}", serde_json::to_string(&o)?)?;
                }
                outcomes.push(o);
                bar.inc(1);
            }
            rows.push((condition.clone(), outcomes));
        }
        tables.push(rows);
    }
    bar.finish_and_clear();
    if !a.json {
        let rows = tables.last().expect("one model at least");
        write!(out, "model: {}, ", params.model)?;
        write!(out, "{}", eval::table(a.sampling.sampler, sessions.len(), rows))?;
        if let [before, after] = tables.as_slice() {
            write!(out, "{}", eval::side_by_side(before, after))?;
        }
    }
    Ok(())
}

fn fit_cmd(a: FitArgs, out: &mut impl Write) -> Result<()> {
    a.sampling.check()?;
    let mut corpora = Vec::new();
    for dir in &a.corpus {
        let (name, sessions) = corpus::read(dir).map_err(anyhow::Error::msg)?;
        corpora.push((load_mission(&a.missions_root.join(&name))?, sessions));
    }
    let conditions: Vec<Condition> = a.conditions.iter().map(|c| c.parse()).collect::<Result<_, _>>().map_err(anyhow::Error::msg)?;
    let training = inference::fit::Training { corpora: &corpora, conditions: &conditions, schedule: a.sampling.schedule(), seed: a.sampling.seed };
    let mut grid = inference::fit::mixture_grid();
    if let Some(unknown) = a.axes.iter().find(|n| !grid.iter().any(|x| x.name == n.as_str())) {
        bail!("--axes: no constant `{unknown}` in the grid ({})", grid.iter().map(|x| x.name).collect::<Vec<_>>().join(", "));
    }
    if !a.axes.is_empty() {
        grid.retain(|x| a.axes.iter().any(|n| n == x.name));
    }
    let (best, score) = training
        .fit(a.sampling.params(), &grid, a.passes, |p, score| {
            let _ = writeln!(out, "{}", serde_json::json!({ "params": p, "train_score": score }));
            let _ = out.flush();
        })
        .map_err(anyhow::Error::msg)?;
    writeln!(out, "{}", serde_json::json!({ "best": best, "train_score": score }))?;
    Ok(())
}

fn journal_show(mission: &str, journal: Option<PathBuf>, json: bool, out: &mut impl Write) -> Result<()> {
    use crate::daemon::journal::{self, Record};
    let name = protocol::keys::MissionName::new(mission).map_err(|e| anyhow::anyhow!("{e}"))?;
    let dir = journal.unwrap_or_else(crate::daemon::default_journal_dir);
    let Some(read) = journal::read(&dir, &name).with_context(|| format!("cannot read {}", journal::file_of(&dir, &name).display()))? else {
        bail!("no journal for mission {name} in {}", dir.display());
    };
    let at = |ms: u64| humantime::format_rfc3339_millis(std::time::UNIX_EPOCH + std::time::Duration::from_millis(ms)).to_string();
    for r in &read.records {
        if json {
            writeln!(out, "{}", serde_json::to_string(r)?)?;
            continue;
        }
        match r {
            Record::Utterance { seq, id, label, speaker, utterance, at_unix_ms, act, chat, correction } => {
                let mut who = String::new();
                for (k, v) in [("id", id), ("label", label), ("speaker", speaker)] {
                    if let Some(v) = v {
                        who.push_str(&format!(" {k}={v}"));
                    }
                }
                let act = act.map(|a| format!(" [{a}]")).unwrap_or_default();
                let what = if *correction { "CORRECTION of" } else { "utterance" };
                writeln!(out, "{}  {what} {seq}{who}{act}  {utterance}", at(*at_unix_ms))?;
                if let Some(line) = chat {
                    writeln!(out, "    chat: {line}")?;
                }
            }
            Record::Untagged { id, speaker, chat, reason, at_unix_ms } => {
                let who = speaker.as_ref().map(|s| format!(" speaker={s}")).unwrap_or_default();
                writeln!(out, "{}  untagged id={id}{who}  {reason}\n    chat: {chat}", at(*at_unix_ms))?;
            }
            Record::Commit { seq, plan, at_unix_ms, id, principal, attachment, force, committed } => {
                let mut who = String::new();
                for (k, v) in [("id", id), ("by", principal), ("attachment", attachment)] {
                    if let Some(v) = v {
                        who.push_str(&format!(" {k}={v}"));
                    }
                }
                let detail = match committed {
                    Some(c) => format!(
                        "{}, {}, against {} utterances{}",
                        c.source,
                        if c.report.is_valid() {
                            "valid".to_string()
                        } else {
                            format!("INVALID ({})", c.report.to_string().lines().next().unwrap_or_default())
                        },
                        c.utterances,
                        if *force { ", forced" } else { "" }
                    ),
                    None => "(recorded before commits carried their verdict)".to_string(),
                };
                writeln!(out, "{}  COMMIT {seq}{who}  {detail}\n    {plan}", at(*at_unix_ms))?;
            }
        }
    }
    if read.dropped_bytes > 0 {
        writeln!(out, "(a torn last record of {} bytes follows; the daemon drops it when it next reads the journal)", read.dropped_bytes)?;
    }
    Ok(())
}

fn bench(a: BenchArgs, out: &mut impl Write) -> Result<()> {
    if a.tagger {
        let mission = load_mission(&a.mission)?;
        let tagger = tagger::Tagger::new(&mission)?;
        let phrasings = Phrasings::named(&a.phrasings).expect("clap checked the name");
        let sessions = corpus::Generator::Teams.generate(&mission, a.sessions, a.seed).map_err(anyhow::Error::msg)?;
        let lines: Vec<String> = sessions
            .iter()
            .enumerate()
            .flat_map(|(i, s)| inference::chat::render(&mission, s, phrasings, a.seed + i as u64))
            .map(|l| l.text)
            .collect();
        let mut times = Vec::with_capacity(lines.len() * a.rounds.max(1));
        let mut tagged = 0usize;
        for _ in 0..a.rounds.max(1) {
            for l in &lines {
                let started = std::time::Instant::now();
                let t = std::hint::black_box(tagger.tag(std::hint::black_box(l)));
                times.push(started.elapsed().as_secs_f64() * 1e6);
                tagged += usize::from(t.is_ok());
            }
        }
        times.sort_by(f64::total_cmp);
        let bytes: usize = lines.iter().map(String::len).sum();
        let line = serde_json::json!({
            "bench": "tagger",
            "mission": mission.name(),
            "lines": lines.len(),
            "phrasings": a.phrasings,
            "rounds": a.rounds.max(1),
            "mean_line_bytes": bytes as f64 / lines.len().max(1) as f64,
            "tagged_share": tagged as f64 / times.len().max(1) as f64,
            "us_per_line_p50": crate::benchdaemon::percentile(&times, 0.5),
            "us_per_line_p99": crate::benchdaemon::percentile(&times, 0.99),
            "us_per_line_max": times.last().copied().unwrap_or(f64::NAN),
            "target_us": 50.0,
        });
        writeln!(out, "{line}")?;
        return Ok(());
    }
    if a.load {
        let rt = runtime()?;
        for &m in &a.missions {
            let spec = crate::loadbench::LoadSpec {
                missions: m,
                pace_ms: a.pace_ms,
                seed: a.seed,
                threads: a.threads,
                rounds: a.rounds,
                max_utterances: a.max_utterances,
                max_missions: a.max_missions,
            };
            let line = rt.block_on(crate::loadbench::run(&a.mission, spec))?;
            writeln!(out, "{line}")?;
            out.flush()?;
        }
        return Ok(());
    }
    if a.live {
        let rt = runtime()?;
        let line = rt.block_on(crate::livebench::run(&a.mission, a.sessions, a.pace_ms, a.seed, a.chat))?;
        writeln!(out, "{line}")?;
        return Ok(());
    }
    if let (Some(SamplerKind::Paper), Some(m @ ModelKind::Mixture)) = (a.sampler, a.model) {
        bail!("--sampler paper samples the paper's model only, not --model {m}");
    }
    let mission = load_mission(&a.mission)?;
    let path = a.dialogue.unwrap_or_else(|| a.mission.join("dialogues/table1.dialogue"));
    let dialogue = load_dialogue(&path)?;
    // The paper's sampler on the paper's model; the marginal sampler on both models, so that the
    // default model's cost shows as a ratio within one run.
    let runs: Vec<(SamplerKind, Params)> = [
        (SamplerKind::Paper, Params::paper()),
        (SamplerKind::Marginal, Params::paper()),
        (SamplerKind::Marginal, Params::default()),
    ]
    .into_iter()
    .filter(|(k, p)| a.sampler.is_none_or(|s| s == *k) && a.model.is_none_or(|m| m == p.model))
    .collect();
    for (kind, params) in runs {
        let model = build_model(&mission, &dialogue, &Condition::Pddl, params, &path)?;
        // The paper's full schedule, on one core.
        let schedule = Schedule { threads: 1, ..Schedule::for_kind(kind) };
        let run = sampler::run(kind, &model, &schedule, a.seed);
        let secs = run.elapsed.as_secs_f64();
        writeln!(
            out,
            "{}",
            serde_json::json!({
                "bench": "sampler",
                "sampler": kind.to_string(),
                "model": params.model.to_string(),
                "dialogue": path.display().to_string(),
                "universe": model.universe_len(),
                "utterances": model.observations().len(),
                "mh_steps": run.stats.mh_steps,
                "seconds": secs,
                "mh_steps_per_second": run.stats.mh_steps as f64 / secs,
                "threads": 1,
                "acceptance": run.stats.acceptance(),
                "validations": run.stats.validations,
                "climb_evaluations": run.stats.climb_evaluations,
                "validity_cache_hits": run.stats.cache_hits,
                "screened": run.stats.screened,
                "target_seconds": if kind == SamplerKind::Marginal { Some(1.0) } else { None },
            })
        )?;
    }
    Ok(())
}

/// How a huddle program ends: success, or its error printed once on stderr as `NAME: …`
/// (with its causes joined by `: `, never anyhow's `Caused by:` list or a backtrace, which
/// say nothing to someone who mistyped a file) and a failure exit code. A reader that
/// closed the pipe early (`inferd eval | head`) had all it wanted: not an error.
pub fn exit_code(program: &str, result: Result<()>) -> std::process::ExitCode {
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) if is_broken_pipe(&e) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{program}: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| c.downcast_ref::<std::io::Error>().is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe))
}

/// Completes on SIGINT or SIGTERM.
pub async fn shutdown_signal() {
    #[cfg(unix)]
    {
        let mut term = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()).expect("a SIGTERM handler");
        tokio::select! {
            _ = tokio::signal::ctrl_c() => {}
            _ = term.recv() => {}
        }
    }
    #[cfg(not(unix))]
    {
        let _ = tokio::signal::ctrl_c().await;
    }
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;
    use crate::daemon::Limits;

    fn run_config(args: &[&str]) -> crate::daemon::Config {
        let cli = Cli::try_parse_from(["inferd", "run"].iter().chain(args)).expect("the arguments parse");
        let Command::Run(a) = cli.command else { panic!("not a run") };
        a.config().expect("a config")
    }

    #[test]
    fn limit_flags_reach_the_daemon() {
        assert_eq!(run_config(&[]).limits, Limits::default());
        let c = run_config(&["--max-payload-bytes", "1000", "--max-predicates", "5", "--max-utterances", "7", "--max-missions", "3", "--max-universe", "9"]);
        assert_eq!(
            c.limits,
            Limits { max_payload_bytes: 1000, max_predicates_per_utterance: 5, max_utterances_per_mission: 7, max_missions: 3, max_universe: 9 }
        );
    }

    /// `inferd fit --help` names the grid's axes in the grid's order (it listed six of fourteen
    /// for three stops).
    #[test]
    fn the_fit_help_names_every_axis_of_the_grid_in_order() {
        use clap::CommandFactory;
        let command = Cli::command();
        let fit = command.find_subcommand("fit").expect("a fit command");
        let help = fit.get_arguments().find(|a| a.get_id() == "axes").and_then(|a| a.get_help()).expect("--axes has help").to_string();
        let listed = help.split("in this order: ").nth(1).expect("the help lists the axes");
        let names: Vec<&str> = listed.trim_end_matches('.').trim_end_matches(')').split(',').map(|n| n.trim()).collect();
        let grid: Vec<&str> = inference::fit::mixture_grid().iter().map(|a| a.name).collect();
        assert_eq!(names, grid);
    }

    #[test]
    fn hottest_must_be_an_inverse_temperature() {
        check_values("--hottest", &[("0.25", true), ("1", true), ("0", false), ("-0.5", false), ("1.5", false), ("NaN", false), ("hot", false)]);
    }

    /// `inferd infer` with `flag=value` parses exactly where `ok` says, and a refusal names
    /// the flag.
    fn check_values(flag: &str, cases: &[(&str, bool)]) {
        for &(value, ok) in cases {
            let arg = format!("{flag}={value}");
            let parsed = Cli::try_parse_from(["inferd", "infer", "d.dialogue", arg.as_str()]);
            assert_eq!(parsed.is_ok(), ok, "{flag} {value}");
            if let Err(e) = parsed {
                assert!(e.to_string().contains(flag), "{e}");
            }
        }
    }

    #[test]
    fn the_unordered_share_must_be_a_share_and_not_for_the_paper_sampler() {
        check_values("--unordered-share", &[("0", true), ("0.3", true), ("1", true), ("-0.1", false), ("1.5", false), ("NaN", false), ("half", false)]);
        let Command::Infer(a) = Cli::try_parse_from(["inferd", "infer", "d.dialogue", "--sampler", "paper", "--unordered-share", "0.5"]).expect("the arguments parse").command else {
            panic!("an infer command")
        };
        assert!(a.sampling.check().expect_err("the paper sampler has no unordered reading").to_string().contains("--unordered-share"));
    }

    #[test]
    fn bench_refuses_the_paper_sampler_on_the_mixture() {
        let cli = Cli::try_parse_from(["inferd", "bench", "--sampler", "paper", "--model", "mixture", "--mission", "no-such-mission"]).expect("the arguments parse");
        let err = run(cli, &mut Vec::new()).expect_err("nothing to run");
        assert_eq!(err.to_string(), "--sampler paper samples the paper's model only, not --model mixture");
    }

    #[test]
    fn credentials_reach_the_bus_and_bad_ones_are_refused() {
        assert_eq!(run_config(&["--user", "inferd:pw:1"]).bus.user, Some(("inferd".to_string(), "pw:1".to_string())));
        let err = Cli::try_parse_from(["inferd", "run", "--user", "inferd"]).expect_err("no password");
        assert!(err.to_string().contains("expected USER:PASSWORD"), "{err}");
    }
}

/// `--hottest`: a tempered rung samples `π^β`, and the screened kernel's stage one divides by
/// `β`, so only `0 < β ≤ 1` is a temperature.
fn inverse_temperature(s: &str) -> Result<f64, String> {
    let beta: f64 = s.parse().map_err(|e| format!("{s:?} is not a number: {e}"))?;
    if beta > 0.0 && beta <= 1.0 { Ok(beta) } else { Err(format!("{s} is not an inverse temperature in (0, 1]")) }
}

fn tag_cmd(a: TagArgs, out: &mut impl Write) -> Result<()> {
    let mission = load_mission(&a.mission)?;
    let tagger = tagger::Tagger::new(&mission)?;
    let text = std::fs::read_to_string(&a.transcript).with_context(|| format!("cannot read {}", a.transcript.display()))?;
    let lines = protocol::chat::transcript(&text);
    for (raw, entry) in text.lines().zip(tagger::tag_transcript(&tagger, &lines)) {
        match entry {
            None if raw.trim_start().starts_with('#') => writeln!(out, "{}", raw.trim())?,
            None => writeln!(out)?,
            Some((l, t)) if a.json => writeln!(out, "{}", serde_json::to_string(&crate::daemon::tagged_line(mission.name(), &format!("L{}", l.line), l, &t))?)?,
            Some((_, Ok(t))) => writeln!(out, "{}", t.notation())?,
            Some((_, Err(e))) => writeln!(out, "untagged: {e}")?,
        }
    }
    Ok(())
}

fn tag_eval(a: TagEvalArgs, out: &mut impl Write) -> Result<()> {
    use inference::chat;
    a.sampling.check()?;
    let mission = load_mission(&a.mission)?;
    let tagger = tagger::Tagger::new(&mission)?;
    let phrasings = Phrasings::named(&a.phrasings).expect("clap checked the name");
    let (_, all) = corpus::read(&a.corpus).map_err(anyhow::Error::msg)?;
    let conditions: Vec<Condition> = a.conditions.iter().map(|c| c.parse()).collect::<Result<_, _>>().map_err(anyhow::Error::msg)?;
    let schedule = a.sampling.schedule();
    let params = a.sampling.params();
    let (mut tp, mut tagged_n, mut gold_n, mut agree, mut compared) = (0, 0, 0, 0, 0);
    let (mut acts_right, mut lines_n, mut untagged) = (0, 0, 0);
    let mut plans: Vec<(Condition, Vec<eval::Outcome>, Vec<eval::Outcome>)> = conditions.iter().map(|c| (c.clone(), Vec::new(), Vec::new())).collect();
    let mut timing = Vec::new();
    if let Some(dir) = &a.write {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    for (si, session) in all.iter().enumerate().filter(|(_, s)| s.split == a.split) {
        let lines = chat::render(&mission, session, phrasings, a.sampling.seed.wrapping_add(si as u64));
        let mut utterances = Vec::new();
        for l in &lines {
            let started = std::time::Instant::now();
            let t = tagger.tag(&l.text);
            timing.push(started.elapsed().as_secs_f64());
            lines_n += 1;
            let ((hits, tags, golds), (agreeing, pairs)) = chat::score(&l.utterance, t.as_ref().ok().map(|t| &t.utterance));
            tp += hits;
            tagged_n += tags;
            gold_n += golds;
            agree += agreeing;
            compared += pairs;
            let act = match &t {
                Ok(t) => Some(t.act),
                Err(tagger::Untagged::NoPredicate { act, .. }) => *act,
                Err(_) => None,
            };
            acts_right += usize::from(act == Some(l.act));
            match t {
                Ok(t) => utterances.push(t.utterance),
                Err(_) => untagged += 1,
            }
        }
        if let Some(dir) = &a.write {
            let chat_text: String = lines.iter().map(|l| format!("{}: {}\n", l.speaker, l.text)).collect();
            std::fs::write(dir.join(format!("{}.chat", session.name)), chat_text)?;
            let gold: String = lines.iter().enumerate().map(|(i, l)| format!("U{} [{}]: {}\n", i + 1, l.act, l.utterance)).collect();
            std::fs::write(dir.join(format!("{}.gold.dialogue", session.name)), gold)?;
        }
        let fed = chat::with_dialogue(session, utterances);
        for (condition, gold, tagged) in plans.iter_mut() {
            let seed = condition.seed(a.sampling.seed, si);
            gold.push(eval::evaluate(&mission, session, condition, a.sampling.sampler, &schedule, params, seed).map_err(anyhow::Error::msg)?);
            if fed.dialogue.is_empty() {
                continue;
            }
            tagged.push(eval::evaluate(&mission, &fed, condition, a.sampling.sampler, &schedule, params, seed).map_err(anyhow::Error::msg)?);
        }
    }
    let pct = |a: usize, b: usize| if b == 0 { f64::NAN } else { 100.0 * a as f64 / b as f64 };
    timing.sort_by(f64::total_cmp);
    let median_us = timing.get(timing.len() / 2).copied().unwrap_or(0.0) * 1e6;
    writeln!(out, "tagger on {} chat lines ({} phrasings, {:?} split of {})", lines_n, a.phrasings, a.split, a.corpus.display())?;
    writeln!(out, "predicate precision {:.1}%  recall {:.1}%  order within an utterance {:.1}% ({} pairs)  act {:.1}%  untagged lines {}  median tag time {:.1} µs", pct(tp, tagged_n), pct(tp, gold_n), pct(agree, compared), compared, pct(acts_right, lines_n), untagged, median_us)?;
    writeln!(out, "final plan (returned), gold tags → tagger's tags")?;
    writeln!(out, "condition  | Avg           | % Inferred    | % Noise Rej   | % Seq         | exact")?;
    writeln!(out, "-----------|---------------|---------------|---------------|---------------|----------")?;
    for (condition, gold, tagged) in &plans {
        let g = eval::Mean::of(&gold.iter().map(|o| o.returned).collect::<Vec<_>>());
        let t = eval::Mean::of(&tagged.iter().map(|o| o.returned).collect::<Vec<_>>());
        writeln!(
            out,
            "{:<10} | {:5.1} → {:5.1} | {:5.1} → {:5.1} | {:5.1} → {:5.1} | {:5.1} → {:5.1} | {:>2} → {:>2}",
            condition.to_string(),
            100.0 * g.average, 100.0 * t.average,
            100.0 * g.inferred, 100.0 * t.inferred,
            100.0 * g.noise_rejection, 100.0 * t.noise_rejection,
            100.0 * g.sequence, 100.0 * t.sequence,
            gold.iter().filter(|o| o.returned.exact).count(),
            tagged.iter().filter(|o| o.returned.exact).count(),
        )?;
    }
    Ok(())
}
