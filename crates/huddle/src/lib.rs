//! # huddle
//!
//! The whole system on one machine: `huddle demo` runs the daemon ([`inferd`]) and the
//! simulator ([`robot_sim`]) in one process, each with its own session on a private loopback
//! Zenoh bus, replays a conversation as an operator would, commits the plan and follows the
//! robots. It is the only crate that depends on both services, so neither depends on the
//! other.

pub mod cli;
pub mod demo;
