//! The mission loader on mutated `mission.toml` files: loaded, or refused with diagnostics
//! that name the file and a position inside it; never a panic. Run longer by hand with
//! `PROPTEST_CASES=N`.

use std::path::{Path, PathBuf};

use mission::{Mission, MissionError};
use proptest::prelude::*;

fn rescue() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../missions/rescue")
}

#[derive(Debug, Clone)]
enum Edit {
    Delete { at: usize, len: usize },
    Insert { at: usize, token: &'static str },
    DropLine { at: usize },
}

fn edit() -> impl Strategy<Value = Edit> {
    let tokens = prop::sample::select(vec!["=", "[", "]", "\"", "\n", "[objects]", "rr = \"nobody\"", "x.y = 1", "schemas = []", "[wildcards]\nq = \"room\"", "#", "é", "'", "[[a]]", "domain = \"missing.pddl\""]);
    prop_oneof![
        (any::<usize>(), 1usize..12).prop_map(|(at, len)| Edit::Delete { at, len }),
        (any::<usize>(), tokens).prop_map(|(at, token)| Edit::Insert { at, token }),
        any::<usize>().prop_map(|at| Edit::DropLine { at }),
    ]
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for e in edits {
        match *e {
            Edit::Delete { at, len } => {
                let at = at % (s.len() + 1);
                s.drain(at..(at + len).min(s.len()));
            }
            Edit::Insert { at, token } => {
                let at = at % (s.len() + 1);
                s.splice(at..at, token.chars());
            }
            Edit::DropLine { at } => {
                let text: String = s.iter().collect();
                let mut lines: Vec<&str> = text.lines().collect();
                if !lines.is_empty() {
                    let at = at % lines.len();
                    lines.remove(at);
                }
                s = lines.join("\n").chars().collect();
            }
        }
    }
    s.into_iter().collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(64), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn a_mutated_mission_file_loads_or_is_refused_with_positions(edits in prop::collection::vec(edit(), 1..4)) {
        let original = std::fs::read_to_string(rescue().join("mission.toml")).unwrap();
        let text = apply(&original, &edits);
        let dir = tempfile::tempdir().unwrap();
        for f in std::fs::read_dir(rescue()).unwrap() {
            let f = f.unwrap();
            if f.path().extension().is_some_and(|e| e == "pddl") {
                std::fs::copy(f.path(), dir.path().join(f.file_name())).unwrap();
            }
        }
        std::fs::write(dir.path().join("mission.toml"), &text).unwrap();
        match Mission::load(dir.path()) {
            Ok(m) => prop_assert!(!m.name().is_empty()),
            Err(MissionError::Invalid { path, diagnostics }) => {
                prop_assert!(path.ends_with("mission.toml"));
                prop_assert!(!diagnostics.is_empty());
                let lines = text.split('\n').count() as u32;
                for d in &diagnostics {
                    prop_assert!(d.position().line >= 1 && d.position().line <= lines + 1, "{}: line {} of {lines}", d.message(), d.position().line);
                }
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(256), failure_persistence: None, ..ProptestConfig::default() })]

    /// What the daemon does with every mention it admits: resolve it against the mission.
    #[test]
    fn any_predicate_resolves_or_is_refused_by_name(
        name in prop_oneof![Just("ST".to_string()), Just("st".to_string()), Just("sendto-robot".to_string()), "[A-Za-z][a-z-]{0,8}"],
        args in prop::collection::vec(prop_oneof![Just("rr".to_string()), Just("B".to_string()), Just("m".to_string()), Just("r".to_string()), Just("mech".to_string()), Just("red_robot".to_string()), "[A-Za-z0-9_]{1,5}"], 0..4),
    ) {
        let m = mission();
        let p = protocol::Predicate::new(name, args).unwrap();
        match m.resolve(&p) {
            Ok(calls) => prop_assert!(!calls.is_empty(), "{p} resolves to at least one action"),
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}

fn mission() -> &'static Mission {
    static M: std::sync::OnceLock<Mission> = std::sync::OnceLock::new();
    M.get_or_init(|| Mission::load(rescue()).unwrap())
}
