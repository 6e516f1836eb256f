//! Property tests of everything that decodes untrusted input: the notation, dialogue files,
//! bus keys and the daemon's message payloads. Run longer by hand with `PROPTEST_CASES=N`.

use proptest::prelude::*;
use protocol::keys;
use protocol::messages::{CommitRequest, UtteranceMessage};
use protocol::{Dialogue, Plan, Predicate, Utterance};

/// Names start with a letter, digit or `_` (Unicode letters too) and go on with `-` and `.`.
fn name() -> impl Strategy<Value = String> {
    prop_oneof!["[A-Za-z0-9_][A-Za-z0-9_.-]{0,5}", "[éΩ漢][a-zé.-]{0,3}"]
}

fn config(default_cases: u32) -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES").ok().and_then(|c| c.parse().ok()).unwrap_or(default_cases);
    // Integration tests have no lib.rs for proptest to persist failures next to: a failure
    // prints its minimal input, which becomes a regression test by hand.
    // Rejected inputs (`prop_assume!`) are a steady share of the cases, so their cap grows with
    // the run: a long run by hand must not abort on a count tuned for the short one.
    ProptestConfig { cases, max_global_rejects: cases.max(1024), failure_persistence: None, ..ProptestConfig::default() }
}

fn predicate() -> impl Strategy<Value = Predicate> {
    (name(), prop::collection::vec(name(), 0..4)).prop_map(|(n, a)| Predicate::new(n, a).expect("valid names"))
}

fn utterance() -> impl Strategy<Value = Utterance> {
    prop::collection::vec(prop::collection::vec(predicate(), 1..4), 1..5).prop_map(|s| Utterance::new(s).expect("non-empty sets"))
}

fn plan() -> impl Strategy<Value = Plan> {
    prop::collection::vec(prop::collection::vec(predicate(), 0..4), 0..5).prop_map(Plan::new)
}

/// Text that is mostly notation, mutated: the interesting inputs are near-misses.
fn near_notation() -> impl Strategy<Value = String> {
    let tokens = prop::sample::select(vec!["(", ")", "{", "}", ",", " ", "\n", "ST", "rr", "B", "U1:", "#", "é", "\"", "\t", "(ST(rr,B))"]);
    prop::collection::vec(tokens, 0..40).prop_map(|t| t.concat())
}

/// Every diagnostic points inside the text (or just past its end).
fn positions_inside(text: &str, diags: &[protocol::Diagnostic]) {
    let lines: Vec<&str> = text.split('\n').collect();
    for d in diags {
        let p = d.position();
        assert!(p.line >= 1 && (p.line as usize) <= lines.len() + 1, "line {} of {} in {text:?}: {}", p.line, lines.len(), d.message());
        let len = lines.get(p.line as usize - 1).map_or(0, |l| l.len());
        assert!(p.column >= 1 && (p.column as usize) <= len + 2, "column {} of {len} in {text:?}: {}", p.column, d.message());
        assert!(!d.message().is_empty());
    }
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn printing_then_parsing_an_utterance_gives_it_back(u in utterance()) {
        let text = u.to_string();
        let back: Utterance = text.parse().unwrap();
        prop_assert_eq!(&back, &u);
        prop_assert_eq!(back.to_string(), text);
    }

    #[test]
    fn printing_then_parsing_a_plan_gives_it_back(p in plan()) {
        let back: Plan = p.to_string().parse().unwrap();
        prop_assert_eq!(back, p);
    }

    #[test]
    fn the_json_form_of_an_utterance_message_round_trips(u in utterance(), id in proptest::option::of(name())) {
        let m = UtteranceMessage { id, label: None, speaker: None, act: None, utterance: u };
        let back = UtteranceMessage::decode(&serde_json::to_vec(&m).unwrap()).unwrap();
        prop_assert_eq!(back, m);
    }

    #[test]
    fn whitespace_between_tokens_does_not_change_an_utterance(u in utterance(), ws in "[ \t]{0,3}") {
        let spaced: String = u.to_string().chars().flat_map(|c| if "(){},".contains(c) { format!("{ws}{c}{ws}") } else { c.to_string() }.chars().collect::<Vec<_>>()).collect();
        let back: Utterance = spaced.parse().unwrap();
        prop_assert_eq!(back, u);
    }

    #[test]
    fn any_text_parses_or_is_refused_with_positions_inside_it(text in prop_oneof![near_notation(), any::<String>()]) {
        if let Err(e) = text.parse::<Utterance>() {
            positions_inside(&text, e.diagnostics());
        }
        if let Err(e) = text.parse::<Plan>() {
            positions_inside(&text, e.diagnostics());
        }
        let (dialogue, diags) = Dialogue::parse_lenient(&text);
        positions_inside(&text, &diags);
        // Lenient parsing keeps every good line: each kept utterance re-parses alone.
        for line in dialogue.lines() {
            prop_assert!(line.utterance.to_string().parse::<Utterance>().is_ok());
        }
    }

    #[test]
    fn a_dialogue_keeps_its_good_lines_around_a_bad_one(good in prop::collection::vec(utterance(), 1..5), bad in near_notation(), at in 0usize..5) {
        let bad = bad.replace('\n', " ");
        prop_assume!(bad.parse::<Utterance>().is_err() && !bad.trim_start().starts_with('#') && !bad.trim().is_empty());
        let mut lines: Vec<String> = good.iter().map(ToString::to_string).collect();
        let at = at.min(lines.len());
        lines.insert(at, bad);
        let (dialogue, diags) = Dialogue::parse_lenient(&lines.join("\n"));
        prop_assert!(!diags.is_empty());
        prop_assert_eq!(dialogue.utterances().cloned().collect::<Vec<_>>(), good);
    }

    #[test]
    fn payload_decoding_never_panics(bytes in prop_oneof![any::<Vec<u8>>(), near_notation().prop_map(String::into_bytes), "\\{\"(id|utterance|plan|force)\": ?[\\[\\]\"a-zA-Z(),{} ]{0,20}\\}".prop_map(String::into_bytes)]) {
        let _ = UtteranceMessage::decode(&bytes);
        let _ = CommitRequest::decode(&bytes);
    }

    #[test]
    fn key_parsing_never_panics_and_accepts_only_the_key_space(key in prop_oneof!["huddle/[a-z0-9*@_/-]{0,12}/[a-z/*]{0,14}", any::<String>()]) {
        if let Ok((mission, topic)) = keys::parse(&key) {
            prop_assert!(key.starts_with("huddle/"));
            prop_assert!(!mission.as_str().contains(['*', '$', '#', '?', '/']));
            let _ = topic;
        }
    }
}
