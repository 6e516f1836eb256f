//! `inferd corpus` and `inferd eval` end to end on a small corpus.

use std::path::Path;

use clap::Parser;
use inferd::cli::{Cli, run};

fn cmd(args: &[&str]) -> String {
    let mut out = Vec::new();
    run(Cli::parse_from(args), &mut out).unwrap();
    String::from_utf8(out).unwrap()
}

fn mission() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../missions/rescue").display().to_string()
}

/// A corpus of two sessions of the rescue mission in a fresh directory, and the mission's path.
fn two_sessions() -> (tempfile::TempDir, String) {
    let (dir, m) = (tempfile::tempdir().unwrap(), mission());
    cmd(&["inferd", "corpus", "--mission", &m, "--sessions", "2", "--seed", "4", "--out", dir.path().to_str().unwrap()]);
    (dir, m)
}

#[test]
fn the_corpus_is_reproducible_from_its_seed_and_reads_back() {
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let m = mission();
    for dir in [&a, &b] {
        let said = cmd(&["inferd", "corpus", "--mission", &m, "--sessions", "5", "--seed", "9", "--out", dir.path().to_str().unwrap()]);
        assert!(said.starts_with("wrote 5 sessions"), "{said}");
    }
    for f in ["corpus.json", "session-01.dialogue", "session-05.plan"] {
        assert_eq!(std::fs::read(a.path().join(f)).unwrap(), std::fs::read(b.path().join(f)).unwrap(), "{f}");
    }
    let (name, sessions) = inference::corpus::read(a.path()).unwrap();
    assert_eq!(name, "rescue");
    assert_eq!(sessions.len(), 5);
    let mission = mission::Mission::load(&m).unwrap();
    for s in &sessions {
        // Every predicate of the true plan is discussed, and every utterance resolves.
        let mut model = inference::model::Model::new(mission.clone().into(), inference::model::Prior::Uniform, Default::default());
        for u in s.dialogue.utterances() {
            model.add_utterance(u).unwrap();
        }
        for p in s.truth.steps().iter().flatten() {
            let call = mission.resolve(p).unwrap().remove(0);
            assert!(model.element_of(&call).is_some(), "{}: {p} never discussed", s.name);
        }
    }
}

#[test]
fn eval_prints_the_four_conditions_with_the_papers_figures() {
    let (dir, m) = two_sessions();
    let d = dir.path().to_str().unwrap();
    for sampler in ["marginal", "paper"] {
        let table = cmd(&["inferd", "eval", "--mission", &m, "--corpus", d, "--sampler", sampler, "--budget", "0.01", "--quiet"]);
        assert!(table.contains(&format!("sampler: {sampler}, 2 sessions")), "{table}");
        for (row, paper) in [("PDDL ", "83.0"), ("PDDL-1", "81.1"), ("PDDL-2", "81.1"), ("No PDDL", "76.8")] {
            let line = table.lines().find(|l| l.starts_with(row)).unwrap_or_else(|| panic!("no {row} row:\n{table}"));
            assert!(line.contains(paper), "{row} row without the paper's average: {line}");
        }
        assert!(table.contains("recall") && table.contains("exact"));
        // The default model is compared with the paper's on the same sessions; the paper sampler
        // samples the paper's model alone.
        assert_eq!(table.contains("returned plan, paper → mixture"), sampler == "marginal", "{table}");
    }
    let json = cmd(&["inferd", "eval", "--mission", &m, "--corpus", d, "--budget", "0.01", "--json", "--conditions", "pddl"]);
    let lines: Vec<serde_json::Value> = json.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 4, "one line per session and model");
    let models: Vec<&str> = lines.iter().map(|l| l["model"].as_str().unwrap()).collect();
    assert_eq!(models, ["paper", "paper", "mixture", "mixture"]);
    assert!(lines[0]["returned"]["recall"].as_f64().is_some());
    let alone = cmd(&["inferd", "eval", "--mission", &m, "--corpus", d, "--budget", "0.01", "--json", "--conditions", "pddl", "--alone"]);
    assert_eq!(alone.lines().count(), 2, "--alone: the default model only");
}

/// A condition's runs are seeded by the condition itself, not by its place in `--conditions`:
/// asking for No PDDL alone gives what it gave beside PDDL (it did not until stop 27).
#[test]
fn a_conditions_figures_do_not_depend_on_the_other_conditions_asked_for() {
    let (dir, m) = two_sessions();
    let d = dir.path().to_str().unwrap();
    let run = |conditions: &str| -> Vec<String> {
        let json = cmd(&["inferd", "eval", "--mission", &m, "--corpus", d, "--budget", "0.01", "--json", "--alone", "--conditions", conditions]);
        json.lines()
            .map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap())
            .filter(|l| l["condition"] == "No PDDL")
            .map(|mut l| {
                // Wall-clock time is the one field a rerun may change.
                l["seconds"] = serde_json::Value::Null;
                l.to_string()
            })
            .collect()
    };
    let alone = run("none");
    assert_eq!(alone.len(), 2, "one line per session");
    assert_eq!(alone, run("pddl,none"));
}

/// A mission that cannot be read is reported with its reason once (it was said twice, once by
/// the message and once more as the error's source, until stop 27).
#[test]
fn a_mission_that_cannot_be_read_is_reported_with_its_reason_once() {
    let mut out = Vec::new();
    let err = run(Cli::parse_from(["inferd", "eval", "--mission", "/nonexistent/mission", "--corpus", "/nonexistent/corpus"]), &mut out).unwrap_err();
    let text = format!("{err:#}");
    assert!(text.starts_with("cannot load the mission in /nonexistent/mission: cannot read /nonexistent/mission/mission.toml"), "{text}");
    assert_eq!(text.matches("No such file or directory").count(), 1, "{text}");
}
