//! What enables what in the rescue domain: an action enables another when it adds a fact the
//! other requires (`GroundTask::enables`, read by the inference model's schedule prior).

use std::path::Path;

use validator::{ActionCall, Task};

fn check(earlier: &str, later: &str, expected: bool) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../missions/rescue");
    let task = Task::load(dir.join("domain.pddl"), dir.join("problem.pddl")).unwrap();
    let mut ground = task.ground();
    let e = ground.action(&ActionCall::parse(earlier).unwrap()).unwrap();
    let l = ground.action(&ActionCall::parse(later).unwrap()).unwrap();
    assert_eq!(ground.enables(e, l), expected, "{earlier} enables {later}");
}

#[test]
fn an_inspection_enables_a_crew_entering_that_room() {
    check("(sendto-robot red_robot b)", "(sendto-medic red_medic b)", true);
    check("(sendto-robot blue_robot e)", "(sendto-mechanic mechanic1 e)", true);
}

#[test]
fn an_inspection_of_another_room_enables_no_crew() {
    check("(sendto-robot red_robot c)", "(sendto-medic red_medic b)", false);
}

#[test]
fn an_agents_task_enables_its_next_one() {
    // `(free ?a)` comes back at the end of each task.
    check("(sendto-robot red_robot b)", "(sendto-robot red_robot c)", true);
    check("(sendto-medic red_medic b)", "(sendto-medic red_medic c)", true);
}

#[test]
fn nothing_a_crew_does_enables_a_robot_or_another_agent() {
    check("(sendto-medic red_medic b)", "(sendto-robot red_robot b)", false);
    check("(sendto-robot red_robot b)", "(sendto-robot blue_robot c)", false);
    check("(sendto-medic red_medic b)", "(sendto-medic blue_medic b)", false);
}
