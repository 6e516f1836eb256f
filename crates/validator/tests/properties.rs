//! The validator on untrusted input: mutated PDDL is parsed or refused with diagnostics,
//! never a panic; any plan text gets a verdict or diagnostics. Run longer by hand with
//! `PROPTEST_CASES=N cargo test --release -p validator --test properties`.

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use validator::{ActionCall, StepPlan, Task};

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/val-vectors")
}

struct Pair {
    domain: String,
    problem: String,
    actions: Vec<String>,
    objects: Vec<String>,
}

fn read(p: &str) -> String {
    std::fs::read_to_string(data().join(p)).unwrap()
}

/// The shipped domains and problems, with the names a plan can use.
fn pairs() -> Vec<Pair> {
    [("domains/rescue-domain.pddl", "problems/rescue-problem.pddl"), ("domains/Depots.pddl", "problems/depots-pfile1.pddl")]
        .into_iter()
        .map(|(d, p)| {
            let (domain, problem) = (read(d), read(p));
            let words = |text: &str, after: &str| -> Vec<String> {
                text.to_lowercase()
                    .split(after)
                    .skip(1)
                    .filter_map(|s| s.split_whitespace().next().map(|w| w.trim_matches(|c| c == '(' || c == ')').to_string()))
                    .collect()
            };
            let mut actions = words(&domain, "(:action");
            actions.extend(words(&domain, "(:durative-action"));
            let lower = problem.to_lowercase();
            let objects_section = lower.split("(:objects").nth(1).and_then(|s| s.split(")").next()).unwrap_or("").to_string();
            let objects = objects_section.split_whitespace().filter(|w| *w != "-" ).map(str::to_string).collect();
            Pair { domain, problem, actions, objects }
        })
        .collect()
}

/// An edit that keeps most of the text: delete a span, insert a token, or duplicate a span.
#[derive(Debug, Clone)]
enum Edit {
    Delete { at: usize, len: usize },
    Insert { at: usize, token: &'static str },
    Duplicate { at: usize, len: usize },
}

fn edit() -> impl Strategy<Value = Edit> {
    let tokens = prop::sample::select(vec!["(", ")", ":", "?x", "-", " ", "and", "not", "(at start", ":durative-action", ";", "0.5", "\u{0}", "é", "(= ?x ?y)", "forall", "(either"]);
    prop_oneof![
        (any::<usize>(), 1usize..20).prop_map(|(at, len)| Edit::Delete { at, len }),
        (any::<usize>(), tokens).prop_map(|(at, token)| Edit::Insert { at, token }),
        (any::<usize>(), 1usize..30).prop_map(|(at, len)| Edit::Duplicate { at, len }),
    ]
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut s: Vec<char> = text.chars().collect();
    for e in edits {
        match *e {
            Edit::Delete { at, len } => {
                let at = at % (s.len() + 1);
                let end = (at + len).min(s.len());
                s.drain(at..end);
            }
            Edit::Insert { at, token } => {
                let at = at % (s.len() + 1);
                s.splice(at..at, token.chars());
            }
            Edit::Duplicate { at, len } => {
                let at = at % (s.len() + 1);
                let end = (at + len).min(s.len());
                let span: Vec<char> = s[at..end].to_vec();
                s.splice(end..end, span);
            }
        }
    }
    s.into_iter().collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(96), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_pddl_is_loaded_or_refused_with_positions(which in 0usize..2, edits in prop::collection::vec(edit(), 1..4), in_domain in any::<bool>()) {
        let pair = &pairs()[which];
        let (d, p) = if in_domain { (apply(&pair.domain, &edits), pair.problem.clone()) } else { (pair.domain.clone(), apply(&pair.problem, &edits)) };
        match Task::from_text("domain.pddl", &d, "problem.pddl", &p) {
            Ok(task) => {
                // Whatever loaded can be grounded and can judge the empty plan.
                let mut g = task.ground();
                let _ = g.validate_text("");
            }
            Err(e) => {
                let text = e.to_string();
                prop_assert!(!text.is_empty());
                prop_assert!(text.contains("domain.pddl") || text.contains("problem.pddl"), "the error names its file: {text}");
            }
        }
    }

    #[test]
    fn any_timed_plan_gets_a_verdict_or_diagnostics(
        which in 0usize..2,
        lines in prop::collection::vec((0.0f64..8.0, any::<prop::sample::Index>(), prop::collection::vec(any::<prop::sample::Index>(), 0..5), proptest::option::of(0.0f64..3.0)), 0..12),
        garbage in proptest::option::of("[ -~]{0,30}"),
    ) {
        let pair = &pairs()[which];
        let task = Task::from_text("d", &pair.domain, "p", &pair.problem).unwrap();
        let mut g = task.ground();
        let mut text = String::new();
        for (t, a, args, dur) in &lines {
            let args: Vec<&str> = args.iter().map(|i| i.get(&pair.objects).as_str()).collect();
            let d = dur.map(|d| format!(" [{d:.3}]")).unwrap_or_default();
            text.push_str(&format!("{t:.3}: ({} {}){d}\n", a.get(&pair.actions), args.join(" ")));
        }
        if let Some(g) = &garbage {
            text.push_str(g);
        }
        match g.validate_text(&text) {
            Ok(report) => { let _ = report.to_string(); }
            Err(diags) => prop_assert!(!diags.is_empty()),
        }
    }

    #[test]
    fn any_step_plan_gets_a_verdict(
        which in 0usize..2,
        steps in prop::collection::vec(prop::collection::vec((any::<prop::sample::Index>(), prop::collection::vec(any::<prop::sample::Index>(), 0..5)), 0..4), 0..6),
    ) {
        let pair = &pairs()[which];
        let task = Task::from_text("d", &pair.domain, "p", &pair.problem).unwrap();
        let mut g = task.ground();
        let steps: Vec<Vec<ActionCall>> = steps
            .iter()
            .map(|s| s.iter().map(|(a, args)| ActionCall::new(a.get(&pair.actions).as_str(), args.iter().map(|i| i.get(&pair.objects)))).collect())
            .collect();
        let report = g.validate_steps(&StepPlan { steps });
        let _ = report.is_valid();
    }
}

#[test]
fn the_generators_see_the_shipped_vocabulary() {
    for p in pairs() {
        assert!(p.actions.len() >= 3, "{:?}", p.actions);
        assert!(p.objects.len() >= 5, "{:?}", p.objects);
    }
}
