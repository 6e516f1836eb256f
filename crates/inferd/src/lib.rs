//! # inferd
//!
//! The live daemon that keeps a posterior over each mission's plan, fed by utterances over
//! Zenoh and streamed to Rerun, and the `inferd` command line around it (`run`, `infer`,
//! `corpus`, `eval`, `bench`). The model and the samplers are the [`inference`] crate's; this
//! crate moves messages, journals and schedules.
//!
//! - [`daemon`]: `inferd run` — routing, admission, the journal, the sampler pool, the
//!   publisher, the Rerun thread.
//! - [`cli`]: the subcommands.
//! - [`benchdaemon`], [`livebench`], [`loadbench`]: the daemon measured end to end.

pub mod benchdaemon;
pub mod cli;
pub mod daemon;
pub mod livebench;
pub mod loadbench;
