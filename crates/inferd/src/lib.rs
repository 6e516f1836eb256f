//! # inferd
//!
//! Plan inference from a team's planning conversation (the seed paper's model and sampler,
//! and a better sampler), and the daemon that keeps a live posterior per mission.
//!
//! - [`model`]: the generative model — universe, observations, prior, likelihoods.
//! - [`plan_state`]: the sampler's plan representation.
//! - [`moves`], [`kernel`]: proposals (each knowing its reverse probability) and the
//!   Metropolis-Hastings kernel that accepts or rejects them.
//! - [`latent`]: the paper sampler's exact Gibbs draw of the latent steps.
//! - [`sampler`]: the paper sampler and the marginal sampler.
//! - [`diagnostics`]: split R-hat and effective sample size.

pub mod cli;
pub mod corpus;
pub mod daemon;
pub mod demo;
pub mod diagnostics;
pub mod benchdaemon;
pub mod eval;
pub mod kernel;
pub mod livebench;
pub mod loadbench;
pub mod latent;
pub mod model;
pub mod moves;
pub mod plan_state;
pub mod sampler;
pub mod summary;
