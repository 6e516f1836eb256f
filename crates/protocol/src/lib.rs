//! # protocol
//!
//! Everything huddle sends across a process boundary is defined here and nowhere else: the
//! paper's plan notation, dialogue files, the JSON messages on the Zenoh bus, and the key
//! space those messages travel on. Other crates construct and consume these types; they never
//! invent their own wire formats.

pub mod chat;
pub mod diagnostic;
pub mod keys;
pub mod messages;
pub mod dialogue;
pub mod notation;
pub mod report;

pub use chat::{ChatLine, ChatMessage, Question, QuestionAbout, Questions, TaggedLine};
pub use diagnostic::{Diagnostic, Position};
pub use dialogue::{Act, Dialogue, DialogueLine};
pub use notation::{NotationError, Plan, Predicate, Step, Utterance};
pub use report::{Failure, FailureKind, ValidationReport, Verdict};
