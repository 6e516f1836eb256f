//! A synthetic corpus of two-person planning sessions for rescue-like missions, modelled on
//! the seed paper's description of its 23 real teams (its Table 1 and §"Utterance tagging"):
//!
//! - a final plan: rooms split between the robots, each robot one room per step; every
//!   patient assessed by a medical crew and every valve fixed by the mechanic, each as soon
//!   as the room is inspected and the crew is free; now and then (≈8%) a final plan that is
//!   not valid (a crew sent in with the inspection, or a task forgotten);
//! - utterances as the paper tags them: bulk allocations that break the ordering (U1), first
//!   steps (U2), orders of inspection (U3) and revisions not placed in context (U4), crews
//!   sent "while a robot inspects" with wildcard agents (U5), partial step-by-step
//!   walkthroughs (U6–U7), crew and mechanic routes;
//! - noise: alternatives discussed and dropped (another robot or crew for a room), typos
//!   tagged as typed — on average about a fifth of the discussed predicates are not in the
//!   final plan (the paper: 19%).
//!
//! Every predicate of the final plan is discussed at least once.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::Path;

use mission::Mission;
use protocol::{Dialogue, DialogueLine, Plan, Predicate, Utterance};
use rand::Rng;
use rand::seq::{IndexedRandom, SliceRandom};
use rand_pcg::Pcg64;
use rand::SeedableRng;

/// One generated session.
#[derive(Debug, Clone)]
pub struct Session {
    pub name: String,
    pub dialogue: Dialogue,
    pub truth: Plan,
    /// Whether the final plan is valid under the mission's full specification.
    pub truth_valid: bool,
    /// Which split the session belongs to: constants are fitted on `Train`, figures reported
    /// on `Test`.
    pub split: Split,
}

/// The part of a corpus a session is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Split {
    Train,
    Test,
}

impl std::str::FromStr for Split {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "train" => Ok(Split::Train),
            "test" => Ok(Split::Test),
            other => Err(format!("no split `{other}` (train or test)")),
        }
    }
}

/// Which generator writes a corpus.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Generator {
    /// This module's: the rescue scenario, modelled on the seed paper's tagged excerpts.
    Paper,
    /// [`crate::teams`]: any mission, other team habits (revisions, rejections, summaries).
    Teams,
}

impl Generator {
    pub fn generate(self, mission: &Mission, n: usize, seed: u64) -> Result<Vec<Session>, String> {
        match self {
            Generator::Paper => generate(mission, n, seed),
            Generator::Teams => crate::teams::generate(mission, n, seed),
        }
    }
}

/// What the generator needs to know about a rescue-like mission, in dialogue names.
struct Scenario {
    robots: Vec<String>,
    medics: Vec<String>,
    mechanics: Vec<String>,
    rooms: Vec<String>,
    patients: Vec<String>,
    valves: Vec<String>,
    robot_wildcard: Option<String>,
    medic_wildcard: Option<String>,
    abbreviation: String,
}

impl Scenario {
    fn of(mission: &Mission) -> Result<Scenario, String> {
        let model = mission.task().model();
        let of_type = |t: &str| -> Result<Vec<String>, String> {
            let id = model.types.get(t).ok_or_else(|| format!("the mission has no type `{t}`"))?;
            Ok(model.objects_of(&[id]).map(|o| mission.alias(model.objects.name(o))).collect())
        };
        let with_fact = |pred: &str| -> Vec<String> {
            let Some(p) = model.pred_by_name.get(pred) else { return Vec::new() };
            model.init.iter().filter(|(q, _)| q == p).map(|(_, args)| mission.alias(model.objects.name(args[0]))).collect()
        };
        let wildcard = |ty: &str| mission.wildcards().find(|(_, t)| *t == ty).map(|(w, _)| w.to_string());
        let abbreviation = mission
            .abbreviations()
            .iter()
            .find(|a| a.schemas.iter().any(|s| s == "sendto-robot"))
            .map_or_else(|| "sendto-robot".to_string(), |a| a.name.clone());
        Ok(Scenario {
            robots: of_type("robot")?,
            medics: of_type("medic")?,
            mechanics: of_type("mechanic")?,
            rooms: of_type("room")?,
            patients: with_fact("has-patient"),
            valves: with_fact("has-valve"),
            robot_wildcard: wildcard("robot"),
            medic_wildcard: wildcard("medic"),
            abbreviation,
        })
    }

    fn pred(&self, agent: &str, room: &str) -> Predicate {
        Predicate::new(self.abbreviation.clone(), [agent, room]).expect("alias names are notation names")
    }
}

/// An action of the final plan: agent, room, step.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord)]
struct Act {
    step: usize,
    agent: String,
    room: String,
}

/// Generates `n` sessions for `mission` from `seed`.
pub fn generate(mission: &Mission, n: usize, seed: u64) -> Result<Vec<Session>, String> {
    let sc = Scenario::of(mission)?;
    if sc.robots.is_empty() || sc.rooms.is_empty() {
        return Err("the corpus generator needs robots and rooms".into());
    }
    let mut rng = Pcg64::seed_from_u64(seed);
    Ok((0..n).map(|i| Session { split: crate::teams::split_of(i), ..session(&sc, &format!("session-{:02}", i + 1), &mut rng) }).collect())
}

fn session(sc: &Scenario, name: &str, rng: &mut Pcg64) -> Session {
    // ---- the final plan ----
    let mut rooms = sc.rooms.clone();
    rooms.shuffle(rng);
    let nr = sc.robots.len();
    let mut robot_rooms: Vec<Vec<String>> = vec![Vec::new(); nr];
    // Mostly an even split; sometimes one robot takes more.
    let mut cut: Vec<usize> = (0..nr).map(|r| rooms.len() * (r + 1) / nr).collect();
    if nr == 2 && rng.random_bool(0.35) {
        let d: isize = *[-2isize, -1, 1, 2].choose(rng).unwrap();
        cut[0] = (cut[0] as isize + d).clamp(1, rooms.len() as isize - 1) as usize;
    }
    let mut start = 0;
    for (r, &end) in cut.iter().enumerate() {
        robot_rooms[r] = rooms[start..end].to_vec();
        start = end;
    }
    let mut acts: Vec<Act> = Vec::new();
    let mut inspected_at = std::collections::HashMap::new();
    for (r, rs) in robot_rooms.iter().enumerate() {
        for (k, room) in rs.iter().enumerate() {
            acts.push(Act { step: k, agent: sc.robots[r].clone(), room: room.clone() });
            inspected_at.insert(room.clone(), k);
        }
    }
    let mut crew_free: std::collections::HashMap<String, usize> = Default::default();
    let mut crew_tasks: Vec<(String, String)> = Vec::new();
    for room in &sc.patients {
        if let Some(m) = sc.medics.choose(rng) {
            crew_tasks.push((m.clone(), room.clone()));
        }
    }
    for room in &sc.valves {
        if let Some(m) = sc.mechanics.choose(rng) {
            crew_tasks.push((m.clone(), room.clone()));
        }
    }
    // Crews go in the order their rooms are cleared.
    crew_tasks.sort_by_key(|(_, room)| (inspected_at.get(room).copied().unwrap_or(0), rng.random::<u32>()));
    for (agent, room) in &crew_tasks {
        let ready = inspected_at.get(room).map_or(0, |k| k + 1);
        let free = crew_free.get(agent).copied().unwrap_or(0);
        let step = ready.max(free);
        crew_free.insert(agent.clone(), step + 1);
        acts.push(Act { step, agent: agent.clone(), room: room.clone() });
    }
    // Now and then the team agrees on a plan that is not valid.
    let mut truth_valid = true;
    if rng.random_bool(0.08) && !crew_tasks.is_empty() {
        truth_valid = false;
        let crew: Vec<usize> = (0..acts.len()).filter(|&i| !sc.robots.contains(&acts[i].agent)).collect();
        let i = *crew.choose(rng).unwrap();
        if rng.random_bool(0.5) {
            // Sent in together with the inspection.
            let room = acts[i].room.clone();
            acts[i].step = inspected_at.get(&room).copied().unwrap_or(0);
        } else {
            acts.remove(i);
        }
    }
    acts.sort();
    let k = acts.iter().map(|a| a.step + 1).max().unwrap_or(0);
    let steps: Vec<Vec<&Act>> = (0..k).map(|s| acts.iter().filter(|a| a.step == s).collect()).filter(|s: &Vec<&Act>| !s.is_empty()).collect();
    // Renumber steps densely (an invalid edit may leave a gap).
    let steps: Vec<Vec<Act>> = steps
        .into_iter()
        .enumerate()
        .map(|(j, s)| s.into_iter().map(|a| Act { step: j, ..a.clone() }).collect())
        .collect();
    let truth = Plan::new(steps.iter().map(|s| s.iter().map(|a| sc.pred(&a.agent, &a.room)).collect()).collect());

    // ---- the conversation ----
    let mut utts: Vec<Vec<Vec<Predicate>>> = Vec::new();
    let p = |a: &Act| sc.pred(&a.agent, &a.room);
    let robot_seq = |r: usize| -> Vec<Act> {
        robot_rooms[r].iter().enumerate().map(|(k, room)| Act { step: k, agent: sc.robots[r].clone(), room: room.clone() }).collect()
    };
    let typo = |pred: Predicate, rng: &mut Pcg64| -> Predicate {
        if rng.random_bool(0.03) {
            let room = sc.rooms.choose(rng).unwrap();
            sc.pred(&pred.args()[0], room)
        } else {
            pred
        }
    };
    let wild = |agent: &str, rng: &mut Pcg64| -> String {
        let w = if sc.robots.iter().any(|r| r == agent) {
            &sc.robot_wildcard
        } else if sc.medics.iter().any(|m| m == agent) {
            &sc.medic_wildcard
        } else {
            &None
        };
        match w {
            Some(w) if rng.random_bool(0.5) => w.clone(),
            _ => agent.to_string(),
        }
    };
    let is_robot = |a: &str| sc.robots.iter().any(|r| r == a);
    let crew_acts: Vec<&Act> = acts.iter().filter(|a| !is_robot(&a.agent)).collect();

    // U1: bulk allocation of rooms to robots, every order lost; sometimes a room given to
    // the wrong robot (dropped later).
    if rng.random_bool(0.8) {
        let mut set: Vec<Predicate> = (0..nr).flat_map(&robot_seq).map(|a| p(&a)).collect();
        if nr > 1 && rng.random_bool(0.4) {
            let i = rng.random_range(0..set.len());
            let wrong = sc.robots.iter().find(|r| **r != set[i].args()[0]).unwrap().clone();
            set[i] = sc.pred(&wrong, &set[i].args()[1]);
        }
        set.shuffle(rng);
        utts.push(vec![set]);
    }
    // The crews' allocation in bulk, now and then.
    if !crew_acts.is_empty() && rng.random_bool(0.4) {
        let mut set: Vec<Predicate> = crew_acts.iter().map(|a| p(a)).collect();
        set.shuffle(rng);
        utts.push(vec![set]);
    }
    // U2: the first step.
    if rng.random_bool(0.7) {
        utts.push(vec![steps[0].iter().filter(|a| is_robot(&a.agent)).map(p).collect()]);
    }
    // U3/U4: orders of inspection, a revision now and then, not placed in context; agreed
    // orders are often repeated back.
    if nr > 1 && rng.random_bool(0.5) {
        let depth = robot_rooms.iter().map(Vec::len).max().unwrap_or(0).min(rng.random_range(2..=4));
        let tuple: Vec<Vec<Predicate>> = (0..depth)
            .map(|k| (0..nr).filter_map(|r| robot_seq(r).get(k).map(|a| typo(p(a), rng))).collect::<Vec<_>>())
            .filter(|s| !s.is_empty())
            .collect();
        utts.push(tuple);
    }
    for r in 0..nr {
        let seq = robot_seq(r);
        if seq.len() < 2 {
            continue;
        }
        if rng.random_bool(0.35) {
            // A first proposal with two rooms the other way round, then "oops, I meant".
            let mut wrong = seq.clone();
            let i = rng.random_range(0..wrong.len() - 1);
            wrong.swap(i, i + 1);
            utts.push(wrong.iter().map(|a| vec![p(a)]).collect());
        }
        if rng.random_bool(0.85) {
            utts.push(seq.iter().map(|a| vec![typo(p(a), rng)]).collect());
        }
        if rng.random_bool(0.3) {
            let from = rng.random_range(0..seq.len() - 1);
            utts.push(seq[from..(from + 2).min(seq.len())].iter().map(|a| vec![p(a)]).collect());
        }
    }
    // Crew and mechanic routes.
    let crews: BTreeSet<String> = crew_acts.iter().map(|a| a.agent.clone()).collect();
    for c in &crews {
        let route: Vec<&&Act> = crew_acts.iter().filter(|a| &a.agent == c).collect();
        if !route.is_empty() && rng.random_bool(0.7) {
            utts.push(route.iter().map(|a| vec![typo(p(a), rng)]).collect());
        }
    }
    // U5: a crew sent while a robot inspects another room, agents often as wildcards.
    for _ in 0..rng.random_range(1..=3) {
        let s = rng.random_range(0..steps.len());
        let crew: Vec<&Act> = steps[s].iter().filter(|a| !is_robot(&a.agent)).collect();
        let robots: Vec<&Act> = steps[s].iter().filter(|a| is_robot(&a.agent)).collect();
        if let (Some(c), Some(r)) = (crew.choose(rng), robots.choose(rng)) {
            utts.push(vec![vec![sc.pred(&wild(&c.agent, rng), &c.room), sc.pred(&wild(&r.agent, rng), &r.room)]]);
        }
    }
    // U6–U7: a step-by-step walkthrough of much of the plan, usually one utterance a step,
    // sometimes "… and then …" across two.
    if rng.random_bool(0.8) {
        let from = if rng.random_bool(0.6) { 0 } else { rng.random_range(0..steps.len()) };
        let to = rng.random_range(from + 1..=steps.len());
        let mut s = from;
        while s < to {
            let pick = |st: &Vec<Act>, rng: &mut Pcg64| -> Vec<Predicate> {
                let mut set: Vec<&Act> = st.iter().collect();
                set.shuffle(rng);
                set.truncate(rng.random_range(1..=3));
                set.iter().map(|a| typo(sc.pred(&wild(&a.agent, rng), &a.room), rng)).collect()
            };
            if s + 1 < to && rng.random_bool(0.3) {
                utts.push(vec![pick(&steps[s], rng), pick(&steps[s + 1], rng)]);
                s += 2;
            } else {
                utts.push(vec![pick(&steps[s], rng)]);
                s += 1;
            }
        }
    }
    // Alternatives discussed and dropped: a room for the other robot, a patient for the
    // other crew, a task for an agent that cannot do it.
    if nr > 1 && rng.random_bool(0.5)
        && let Some(a) = robot_seq(0).choose(rng) {
            utts.push(vec![vec![sc.pred(&sc.robots[1], &a.room)]]);
        }
    if sc.medics.len() > 1 && rng.random_bool(0.5) {
        let medic_acts: Vec<&&Act> = crew_acts.iter().filter(|a| sc.medics.contains(&a.agent)).collect();
        if let Some(a) = medic_acts.choose(rng) {
            let other = sc.medics.iter().find(|m| **m != a.agent).unwrap();
            utts.push(vec![vec![sc.pred(other, &a.room)]]);
        }
    }
    if rng.random_bool(0.3) {
        // "Can the mechanic look at the patient in B?" — not a task a mechanic can do.
        if let (Some(m), Some(room)) = (sc.mechanics.first(), sc.patients.choose(rng)) {
            utts.push(vec![vec![sc.pred(m, room)]]);
        }
    }
    // Every predicate of the final plan is discussed at least once.
    let mentioned = |utts: &Vec<Vec<Vec<Predicate>>>, a: &Act| {
        utts.iter().flatten().flatten().any(|q| q.args()[1] == a.room && (q.args()[0] == a.agent || Some(&q.args()[0]) == sc.robot_wildcard.as_ref() && sc.robots.contains(&a.agent) || Some(&q.args()[0]) == sc.medic_wildcard.as_ref() && sc.medics.contains(&a.agent)))
    };
    let missing: Vec<Act> = acts.iter().filter(|a| !mentioned(&utts, a)).cloned().collect();
    for a in missing {
        utts.push(vec![vec![p(&a)]]);
    }
    Session { name: name.to_string(), dialogue: dialogue_of(utts), truth, truth_valid, split: Split::Test }
}

/// A generated conversation as a dialogue, one line `U1`, `U2`, … per utterance: a predicate
/// said twice in one set is kept once, and empty sets and utterances are dropped.
pub(crate) fn dialogue_of(utterances: Vec<Vec<Vec<Predicate>>>) -> Dialogue {
    let lines: Vec<DialogueLine> = utterances
        .into_iter()
        .filter_map(|tuple| {
            let tuple: Vec<Vec<Predicate>> = tuple
                .into_iter()
                .map(|set| {
                    let mut seen = Vec::new();
                    set.into_iter().filter(|q| if seen.contains(q) { false } else { seen.push(q.clone()); true }).collect::<Vec<_>>()
                })
                .filter(|s: &Vec<Predicate>| !s.is_empty())
                .collect();
            Utterance::new(tuple).ok()
        })
        .enumerate()
        .map(|(i, utterance)| DialogueLine { label: Some(format!("U{}", i + 1)), act: None, utterance, line: i as u32 + 1 })
        .collect();
    Dialogue::new(lines)
}

/// Writes sessions as `NAME.dialogue` and `NAME.plan` files plus `corpus.json`.
pub fn write(dir: &Path, sessions: &[Session], mission: &str, seed: u64) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let mut manifest = Vec::new();
    for s in sessions {
        let mut text = format!("# {} — synthetic planning session (mission {mission}, seed {seed})\n", s.name);
        let _ = write!(text, "{}", s.dialogue);
        std::fs::write(dir.join(format!("{}.dialogue", s.name)), text)?;
        std::fs::write(dir.join(format!("{}.plan", s.name)), format!("{}\n", s.truth))?;
        manifest.push(serde_json::json!({
            "name": s.name,
            "dialogue": format!("{}.dialogue", s.name),
            "truth": format!("{}.plan", s.name),
            "truth_valid": s.truth_valid,
            "split": s.split,
            "utterances": s.dialogue.len(),
        }));
    }
    let doc = serde_json::json!({ "mission": mission, "seed": seed, "sessions": manifest });
    std::fs::write(dir.join("corpus.json"), serde_json::to_string_pretty(&doc).unwrap() + "\n")
}

/// A corpus read back from disk.
pub fn read(dir: &Path) -> Result<(String, Vec<Session>), String> {
    let manifest: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.join("corpus.json")).map_err(|e| format!("{}: {e}", dir.join("corpus.json").display()))?,
    )
    .map_err(|e| format!("corpus.json: {e}"))?;
    let mission = manifest["mission"].as_str().unwrap_or("rescue").to_string();
    let mut sessions = Vec::new();
    for s in manifest["sessions"].as_array().ok_or("corpus.json: no sessions")? {
        let name = s["name"].as_str().ok_or("corpus.json: a session without a name")?.to_string();
        let dpath = dir.join(s["dialogue"].as_str().unwrap_or_default());
        let tpath = dir.join(s["truth"].as_str().unwrap_or_default());
        let dtext = std::fs::read_to_string(&dpath).map_err(|e| format!("{}: {e}", dpath.display()))?;
        let dialogue: Dialogue = dtext.parse().map_err(|e: protocol::NotationError| {
            e.diagnostics().iter().map(|d| d.in_file(&dpath.display().to_string())).collect::<Vec<_>>().join("\n")
        })?;
        let ttext = std::fs::read_to_string(&tpath).map_err(|e| format!("{}: {e}", tpath.display()))?;
        let truth: Plan = ttext.trim().parse().map_err(|e| format!("{}: {e}", tpath.display()))?;
        // Corpora written before splits existed are all test sessions.
        let split = s["split"].as_str().map_or(Ok(Split::Test), str::parse).map_err(|e| format!("corpus.json: {name}: {e}"))?;
        sessions.push(Session { name, dialogue, truth, truth_valid: s["truth_valid"].as_bool().unwrap_or(true), split });
    }
    Ok((mission, sessions))
}
