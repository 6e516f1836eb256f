//! # validator
//!
//! A PDDL 2.1 parser and plan validator that agrees with VAL, the standard validator, and is
//! fast enough to sit inside a Metropolis-Hastings loop.
//!
//! - [`Task::load`] reads a domain and a problem (parsing by the `pddl` crate, errors with
//!   file, line and column).
//! - [`Task::ground`] gives a [`GroundTask`]: facts numbered, actions grounded as plans name
//!   them, states as bitsets.
//! - [`GroundTask::validate_timed`] and [`GroundTask::validate_steps`] return a
//!   [`protocol::ValidationReport`]; [`GroundTask::check_steps`] is the allocation-free
//!   yes/no check the inference loop calls.
//!
//! Supported: typing, STRIPS, negative, disjunctive and quantified preconditions, equality,
//! conditional and universal effects, durative actions with fixed (or bounded) durations and
//! `at start` / `at end` / `over all` conditions, simultaneity within `tolerance / 10`, VAL's
//! interference (mutex) rules, the goal at the end. Numeric fluents, continuous effects,
//! derived predicates, timed initial literals, preferences and constraints are rejected with
//! [`LoadError::Unsupported`] rather than given a guessed verdict.
//!
//! The validator knows nothing of dialogues, missions or the bus: it speaks PDDL.

pub mod cli;
mod engine;
mod error;
pub mod ground;
mod lower;
pub mod model;
mod plan;
pub mod sim;
mod syntax;
mod task;

pub use engine::{ActionId, Scratch};
pub use error::{FileDiagnostic, LoadError};
pub use ground::{FactId, GroundAction};
pub use plan::{ActionCall, StepPlan, TimedAction, TimedPlan};
pub use task::{DEFAULT_TOLERANCE, GroundTask, Task};
