//! `inferd infer` on the paper's Table 1 excerpt: a plan in the dialogue's own notation, the
//! same one for the same seed.

use std::path::Path;

use clap::Parser;
use inferd::cli::{Cli, run};

fn infer(args: &[&str]) -> String {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mission = root.join("missions/rescue");
    let dialogue = mission.join("dialogues/table1.dialogue");
    let mut argv = vec!["inferd", "infer", "--mission", mission.to_str().unwrap(), dialogue.to_str().unwrap()];
    argv.extend_from_slice(args);
    let mut out = Vec::new();
    run(Cli::parse_from(argv), &mut out).unwrap();
    String::from_utf8(out).unwrap()
}

#[test]
fn infer_prints_a_plan_in_the_dialogues_notation_deterministically() {
    for sampler in ["marginal", "paper"] {
        let a = infer(&["--sampler", sampler, "--seed", "7", "--budget", "0.05"]);
        let b = infer(&["--sampler", sampler, "--seed", "7", "--budget", "0.05"]);
        assert_eq!(a, b, "{sampler}: the same seed gives the same plan");
        let plan: protocol::Plan = a.trim().parse().unwrap_or_else(|e| panic!("{sampler}: {a:?}: {e}"));
        assert!(!plan.is_empty());
        // The dialogue's aliases, not PDDL names.
        assert!(plan.actions().all(|(_, p)| p.name() == "ST" && !p.args()[0].contains('_')), "{a}");
    }
}

#[test]
fn infer_json_carries_plan_marginals_and_diagnostics() {
    let json = infer(&["--json", "--seed", "3", "--budget", "0.05"]);
    let s: protocol::messages::PosteriorSummary = serde_json::from_str(json.trim()).unwrap();
    assert_eq!(s.mission, "rescue");
    assert_eq!(s.utterances, 7);
    assert_eq!(s.marginals.len(), 13, "13 predicates: 8 robot tasks, ST(rm,B), and the wildcards' groundings");
    assert!(s.marginals.iter().all(|m| (0.0..=1.0).contains(&m.inclusion)));
    assert_eq!(s.diagnostics.chains, 4);
    assert!(s.diagnostics.rhat.is_some());
}

/// The model sampled is the default (the mixture), the paper's for the paper sampler unless
/// told otherwise, and says so in the summary; the paper sampler refuses the mixture.
#[test]
fn the_summary_names_the_model_it_sampled() {
    let model = |args: &[&str]| -> String {
        let mut all = vec!["--json", "--seed", "3", "--budget", "0.02"];
        all.extend_from_slice(args);
        let s: protocol::messages::PosteriorSummary = serde_json::from_str(infer(&all).trim()).unwrap();
        s.diagnostics.model
    };
    assert_eq!(model(&[]), "mixture");
    assert_eq!(model(&["--model", "paper"]), "paper");
    assert_eq!(model(&["--sampler", "paper"]), "paper");
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mission = root.join("missions/rescue");
    let dialogue = mission.join("dialogues/table1.dialogue");
    let argv = ["inferd", "infer", "--mission", mission.to_str().unwrap(), dialogue.to_str().unwrap(), "--sampler", "paper", "--model", "mixture"];
    let err = run(Cli::parse_from(argv), &mut Vec::new()).unwrap_err();
    assert_eq!(err.to_string(), "--sampler paper samples the paper's model only, not --model mixture");
}
