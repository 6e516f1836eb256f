//! # robot-sim
//!
//! A rapier2d simulator of the rescue building, its robots and its crews, that executes a
//! committed plan and never lets a human crew into a room a robot has not inspected.
//!
//! - [`world`]: the building and the meaning of actions, from the mission's `[world]`.
//! - [`physics`]: the rapier2d world — walls, room sensors, door barriers, kinematic agents.
//! - [`sim`]: dispatching the plan, agents' behaviours, the safety monitor, the report.
//! - [`scene`]: the scene in Rerun.
//! - [`cli`]: `robot-sim run`, offline from a file or live from the bus.
//!
//! robot-sim never depends on inferd: it knows committed plans only as `protocol` messages.

pub mod cli;
pub mod physics;
pub mod scene;
pub mod serve;
pub mod sim;
pub mod world;
