//! The questions worth asking: their gains against hand-computed entropies on small sample
//! sets, and their wording in the mission's vocabulary.

use std::path::Path;
use std::sync::Arc;

use inference::model::{Model, Params, Prior};
use inference::plan_state::PlanState;
use inference::questions::ask;
use mission::Mission;
use protocol::QuestionAbout;

fn model(mission: &str, dialogue: &[&str]) -> Model {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../missions").join(mission);
    let mission = Arc::new(Mission::load(dir).unwrap());
    let mut m = Model::new(mission.clone(), Prior::Uniform, Params::default());
    for u in dialogue {
        m.add_utterance(&u.parse().unwrap()).unwrap();
    }
    m
}

fn plan(m: &Model, text: &str) -> PlanState {
    m.from_plan(&text.parse().unwrap()).unwrap()
}

#[test]
fn samples_that_agree_leave_nothing_to_ask() {
    let m = model("rescue", &["({ST(rr,B)}, {ST(rm,B)})"]);
    let p = plan(&m, "({ST(rr,B)}, {ST(rm,B)})");
    assert!(ask(&m, &[&p, &p, &p], 3).is_empty());
}

#[test]
fn a_predicate_in_half_the_samples_is_worth_one_bit() {
    let m = model("rescue", &["({ST(rr,B)}, {ST(rm,B)})", "({ST(mech,E)})"]);
    let with = plan(&m, "({ST(rr,B)}, {ST(rm,B), ST(mech,E)})");
    let without = plan(&m, "({ST(rr,B)}, {ST(rm,B)})");
    let q = ask(&m, &[&with, &without, &with, &without], 1);
    assert_eq!(q[0].about, QuestionAbout::Inclusion { predicate: "ST(mech,E)".parse().unwrap() });
    // Inclusion of E: one bit; its order against the two others (in half the samples, where
    // it is the same in both) adds nothing.
    assert!((q[0].gain_bits - 1.0).abs() < 1e-9, "{}", q[0].gain_bits);
    assert!((q[0].yes - 0.5).abs() < 1e-9);
    assert_eq!(q[0].text, "Is the mechanic going to room E at all?");
}

#[test]
fn a_question_that_settles_correlated_features_gains_more_than_its_own_bit() {
    // The red robot's route decides where the red medic can go: B before C, or C before B.
    let m = model("rescue", &["({ST(rr,B)}, {ST(rr,C)})", "({ST(rr,C)}, {ST(rr,B)})", "({ST(rm,B)})"]);
    let b_first = plan(&m, "({ST(rr,B)}, {ST(rr,C), ST(rm,B)})");
    let c_first = plan(&m, "({ST(rr,C)}, {ST(rr,B)}, {ST(rm,B)})");
    let q = ask(&m, &[&b_first, &c_first], 3);
    // Either route question settles both orders (rr,B vs rr,C and rr,C vs rm,B) and the
    // medic's order against B's inspection: more than one bit.
    assert!(q[0].gain_bits > 1.0 + 1e-9, "{q:?}");
    assert!(matches!(q[0].about, QuestionAbout::Order { .. }), "{q:?}");
}

#[test]
fn order_questions_read_in_the_missions_words() {
    let m = model("rescue", &["({ST(bm,C)}, {ST(bm,H)})", "({ST(bm,H)}, {ST(bm,C)})"]);
    let ch = plan(&m, "({ST(bm,C)}, {ST(bm,H)})");
    let hc = plan(&m, "({ST(bm,H)}, {ST(bm,C)})");
    let q = ask(&m, &[&ch, &hc, &ch], 2);
    let texts: Vec<&str> = q.iter().map(|q| q.text.as_str()).collect();
    assert!(texts.contains(&"Does the blue medic go to room C before room H?") || texts.contains(&"Does the blue medic go to room H before room C?"), "{texts:?}");

    let m = model("flood", &["({SC(b1,M)}, {EV(d2,M)})", "({EV(d2,M)}, {SC(b1,M)})"]);
    let a = plan(&m, "({SC(b1,M)}, {EV(d2,M)})");
    let b = plan(&m, "({EV(d2,M)}, {SC(b1,M)})");
    let q = ask(&m, &[&a, &b], 1);
    assert!(
        q[0].text == "Does the first boat scout the mill before the second diver evacuates the mill?"
            || q[0].text == "Does the second diver evacuate the mill before the first boat scouts the mill?",
        "{}",
        q[0].text
    );
}
