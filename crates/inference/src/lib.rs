//! # inference
//!
//! Plan inference from a team's planning conversation: the seed paper's generative model, its
//! sampler reproduced faithfully and a better one, posterior summaries, and the evaluation the
//! paper reports. Pure computation — no bus, no recording, no async runtime — so the daemon
//! (`inferd`) and the offline commands share one implementation, and its tests build without
//! the Zenoh and Rerun stack.
//!
//! - [`model`]: the generative model — universe, observations, prior, likelihoods — and
//!   [`model::PlanChecker`], the validator in the sampling loop.
//! - [`plan_state`]: the sampler's plan representation.
//! - [`moves`], [`kernel`]: proposals (each knowing its reverse probability) and the
//!   Metropolis-Hastings kernel that accepts or rejects them.
//! - [`latent`]: the paper sampler's exact Gibbs draw of the latent steps.
//! - [`sampler`]: the paper sampler and the marginal sampler.
//! - [`search`]: climbing to the posterior's mode, and starting plans built from the dialogue.
//! - [`diagnostics`]: split R-hat, effective sample size, the convergence rule.
//! - [`summary`]: marginals, pairwise orders, the consensus plan, the `PosteriorSummary`.
//! - [`fit`]: a model's constants fitted on training sessions.
//! - [`corpus`], [`teams`], [`eval`]: the synthetic corpora (modelled on the paper's excerpts,
//!   and a second generator for any mission) and the paper's metrics and conditions.
//! - [`chat`]: corpus sessions written as chat lines in the mission's words, with gold tags,
//!   for scoring a tagger.
//! - [`questions`]: the question whose answer would most reduce the posterior's uncertainty.

pub mod chat;
pub mod corpus;
pub mod diagnostics;
pub mod eval;
pub mod fit;
pub mod kernel;
pub mod latent;
pub mod model;
pub mod moves;
pub mod plan_state;
pub mod questions;
pub mod sampler;
pub mod search;
pub mod summary;
pub mod teams;
