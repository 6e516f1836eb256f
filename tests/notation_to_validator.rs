//! A plan written in the paper's notation, resolved through the rescue mission's vocabulary,
//! validated by the validator: the path every inferred and committed plan takes.

use mission::Mission;
use protocol::Plan;
use validator::{ActionCall, StepPlan};

fn validate(mission: &Mission, condition: &str, notation: &str) -> protocol::ValidationReport {
    let plan: Plan = notation.parse().unwrap();
    let steps: Vec<Vec<ActionCall>> = plan
        .steps()
        .iter()
        .map(|step| {
            step.iter()
                .map(|p| {
                    let calls = mission.resolve(p).unwrap();
                    assert_eq!(calls.len(), 1, "{p} is concrete");
                    calls.into_iter().next().unwrap()
                })
                .collect()
        })
        .collect();
    mission.condition(condition).unwrap().ground().validate_steps(&StepPlan { steps })
}

/// The whole rescue, in the paper's order: red robot B D C A, blue robot G F E H, crews after.
const FULL_PLAN: &str = "({ST(rr,B), ST(br,G)}, {ST(rr,D), ST(br,F), ST(rm,B), ST(mech,G)}, \
    {ST(rr,C), ST(br,E), ST(bm,F), ST(mech,D)}, {ST(rr,A), ST(br,H), ST(rm,C), ST(mech,E)}, \
    {ST(bm,H), ST(mech,A)})";

#[test]
fn a_complete_rescue_plan_is_valid_under_pddl_and_pddl2() {
    let m = Mission::load(huddle_tests::rescue_dir()).unwrap();
    assert!(validate(&m, "pddl", FULL_PLAN).is_valid(), "{}", validate(&m, "pddl", FULL_PLAN));
    assert!(validate(&m, "pddl-2", FULL_PLAN).is_valid());
    // PDDL-1 has no blue robot: the same plan names an object its problem lacks.
    let r = validate(&m, "pddl-1", FULL_PLAN);
    assert!(matches!(r.failure.unwrap().kind, protocol::FailureKind::UnknownObject { object } if object == "blue_robot"));
}

#[test]
fn a_crew_before_the_inspection_is_caught_unless_the_rule_is_missing() {
    let m = Mission::load(huddle_tests::rescue_dir()).unwrap();
    let early = "({ST(rr,B), ST(rm,B)})";
    let r = validate(&m, "pddl", early);
    let f = r.failure.unwrap();
    assert_eq!(f.action.as_deref(), Some("(sendto-medic red_medic b)"));
    assert!(matches!(f.kind, protocol::FailureKind::UnsatisfiedPrecondition { ref condition } if condition == "(inspected b)"));
    // PDDL-2 lacks inspect-before-enter: only the goal is then missing.
    let r = validate(&m, "pddl-2", early);
    assert!(matches!(r.failure.unwrap().kind, protocol::FailureKind::GoalNotMet { .. }));
}
