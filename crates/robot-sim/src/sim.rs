//! Executing a plan in the simulated building.
//!
//! **Dispatch: ASAP, keeping the plan's partial order.** A step plan orders every action of
//! step k before every action of step k+1, but most of those orderings are incidental: a
//! blue-robot inspection in step 3 need not wait for the red medical crew of step 2. So an
//! action waits only for the earlier-step actions it depends on — the same agent's, those
//! that make true a fact it needs, and those that need a fact it makes false — and for its
//! own conditions. Independent agents keep moving, and the plan's causal order is kept.
//!
//! An action whose condition is false but will be made true by another action still in the
//! plan waits (a crew at the doorway of a room not yet inspected); one whose condition
//! nothing in the plan can make true is reported blocked. When nothing can move and
//! something still waits, the run ends in a deadlock; a simulated time limit ends it too.

use std::collections::VecDeque;
use std::time::Instant;

use protocol::messages::{AgentSummary, NotDone, SimEvent, SimEventKind, SimOutcome, SimReport};
use validator::sim::{FactState, Moment};
use validator::{ActionCall, ActionId, FactId, GroundTask};

use crate::physics::Physics;
use crate::world::{Behaviour, Building, WorldSpec};

/// How to run.
#[derive(Debug, Clone)]
pub struct SimConfig {
    /// Physics step, seconds.
    pub dt: f64,
    /// Give up after this much simulated time.
    pub max_sim_seconds: f64,
    /// Run flat out, or keep pace with the wall clock (for a live demo).
    pub pace: Pace,
    /// Call the frame observer every this many steps.
    pub frame_every: u64,
    /// Check actions against a degraded specification of the mission (a condition such as
    /// `pddl-2`); the building still enforces inspect-before-enter.
    pub condition: Option<String>,
}

/// How simulated time relates to the wall clock.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Pace {
    /// As fast as the machine goes (headless runs, tests, benchmarks).
    FlatOut,
    /// `speedup` simulated seconds per wall-clock second (1 is real time).
    WallClock { speedup: f64 },
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig { dt: 1.0 / 20.0, max_sim_seconds: 3_600.0, pace: Pace::FlatOut, frame_every: 4, condition: None }
    }
}

#[derive(Debug, Clone, PartialEq)]
enum ActionState {
    Pending,
    /// The agent is on its way; `waiting` when it stands at the door or in place.
    Active { waiting: bool },
    Working { until: f64 },
    Done,
    Blocked(String),
}

#[derive(Debug, Clone)]
pub struct PlannedAction {
    pub call: ActionCall,
    id: ActionId,
    pub step: usize,
    pub agent: usize,
    pub room: usize,
    pub behaviour: Behaviour,
    duration: f64,
    deps: Vec<usize>,
    state: ActionState,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Leg {
    /// Follow the path; then `Work`.
    Go,
    /// Standing at the doorway until the room is inspected.
    AtDoor,
}

/// An agent in the building.
#[derive(Debug, Clone)]
pub struct Agent {
    pub name: String,
    pub label: String,
    pub crew: bool,
    /// Its actions, in plan order.
    queue: VecDeque<usize>,
    current: Option<usize>,
    path: VecDeque<[f32; 2]>,
    leg: Leg,
    /// The room it is in, if any.
    in_room: Option<usize>,
    pub trail: Vec<[f32; 2]>,
    distance: f64,
    busy: f64,
    waiting: f64,
    done: usize,
}

/// What a frame observer sees.
pub struct Frame<'a> {
    pub time: f64,
    pub agents: &'a [Agent],
    pub positions: Vec<[f32; 2]>,
    pub actions: &'a [PlannedAction],
    pub inspected: &'a [bool],
    /// Rooms whose every planned task is done.
    pub finished: Vec<bool>,
    pub current: Vec<Option<String>>,
}

pub struct Simulation {
    pub spec: WorldSpec,
    pub building: Building,
    ground: GroundTask,
    facts: FactState,
    physics: Physics,
    pub agents: Vec<Agent>,
    pub actions: Vec<PlannedAction>,
    pub inspected: Vec<bool>,
    time: f64,
    /// Where the clock started: 0, or the time a resumed run left off.
    start_time: f64,
    violations: u64,
    makespan: f64,
    mission: String,
    config: SimConfig,
}

impl Simulation {
    /// Sets up the building with every agent of the problem in the staging area, and the
    /// plan's actions with their dependencies.
    pub fn new(mission: &mission::Mission, bus_name: &str, plan: &[Vec<ActionCall>], config: SimConfig) -> Result<Simulation, String> {
        let spec = WorldSpec::from_mission(mission)?;
        let building = Building::new(&spec);
        let task = match &config.condition {
            Some(c) => mission.condition(c).ok_or_else(|| format!("the mission has no condition `{c}`"))?,
            None => mission.task(),
        };
        let model = task.model();
        let mut ground = task.ground();
        let crew_types: Vec<_> = spec.crew_types.iter().filter_map(|t| model.types.get(t)).collect();
        // Agents: every object that some behaviour's agent argument can be.
        let mut agent_names: Vec<String> = Vec::new();
        for (schema, b) in &spec.behaviours {
            let s = model.schema(model.schema_id(schema).expect("checked in WorldSpec"));
            let Some(param) = s.params.get(b.agent) else { return Err(format!("[world.behaviours.{schema}]: no argument {}", b.agent)) };
            for o in model.objects_of(&param.types) {
                let name = model.objects.name(o).to_string();
                if !agent_names.contains(&name) {
                    agent_names.push(name);
                }
            }
        }
        // Declaration order, for stable lanes and starting spots.
        agent_names.sort_by_key(|n| model.objects.get(n).map(|o| o.index()));
        let is_crew = |n: &str| {
            let t = model.objects.type_of(model.objects.get(n).expect("an object"));
            crew_types.iter().any(|c| model.types.is_subtype(t, *c))
        };
        let starts: Vec<([f32; 2], bool)> =
            agent_names.iter().enumerate().map(|(i, n)| (building.start_spot(i, spec.agent_radius), is_crew(n))).collect();
        let physics = Physics::new(&building, &starts, spec.agent_radius, config.dt as f32);
        let mut agents: Vec<Agent> = agent_names
            .iter()
            .enumerate()
            .map(|(i, n)| Agent {
                name: n.clone(),
                label: mission.alias(n),
                crew: starts[i].1,
                queue: VecDeque::new(),
                current: None,
                path: VecDeque::new(),
                leg: Leg::Go,
                in_room: None,
                trail: vec![starts[i].0],
                distance: 0.0,
                busy: 0.0,
                waiting: 0.0,
                done: 0,
            })
            .collect();
        let mut actions = Vec::new();
        for (k, step) in plan.iter().enumerate() {
            for call in step {
                let binding = spec.behaviours.get(call.name()).ok_or_else(|| format!("{call}: no behaviour for `{}` in [world.behaviours]", call.name()))?;
                let agent_name = call.args().get(binding.agent).ok_or_else(|| format!("{call}: no argument {}", binding.agent))?;
                let room_name = call.args().get(binding.room).ok_or_else(|| format!("{call}: no argument {}", binding.room))?;
                let agent = agents.iter().position(|a| &a.name == agent_name).ok_or_else(|| format!("{call}: no agent `{agent_name}` in the building"))?;
                let room = building.room(room_name).ok_or_else(|| format!("{call}: no room `{room_name}` in the building"))?;
                let id = ground.action(call).map_err(|e| format!("{call}: {e}"))?;
                let duration = ground.ground_action(id).step_duration() * spec.seconds_per_time_unit;
                agents[agent].queue.push_back(actions.len());
                actions.push(PlannedAction { call: call.clone(), id, step: k, agent, room, behaviour: binding.behaviour, duration, deps: Vec::new(), state: ActionState::Pending });
            }
        }
        // The partial order: b waits for an earlier-step a that is the same agent's, makes
        // true something b needs, or needs something b makes false.
        let adds: Vec<Vec<FactId>> = actions.iter().map(|a| ground.adds(a.id)).collect();
        let reqs: Vec<Vec<FactId>> = actions.iter().map(|a| ground.requires(a.id)).collect();
        let dels: Vec<Vec<FactId>> = actions.iter().map(|a| ground.deletes(a.id)).collect();
        for b in 0..actions.len() {
            for a in 0..actions.len() {
                if actions[a].step >= actions[b].step {
                    continue;
                }
                let same_agent = actions[a].agent == actions[b].agent;
                let achiever = adds[a].iter().any(|f| reqs[b].contains(f));
                let threat = reqs[a].iter().any(|f| dels[b].contains(f)) && !same_agent;
                if same_agent || achiever || threat {
                    actions[b].deps.push(a);
                }
            }
        }
        let facts = ground.initial_state();
        let n_rooms = building.rooms.len();
        Ok(Simulation {
            spec,
            building,
            ground,
            facts,
            physics,
            agents,
            actions,
            inspected: vec![false; n_rooms],
            time: 0.0,
            start_time: 0.0,
            violations: 0,
            makespan: 0.0,
            mission: bus_name.to_string(),
            config,
        })
    }

    /// Picks up a run that stopped (the simulator process died) at `time`, with the actions
    /// at `done` (indices in plan order) finished: their effects hold, inspected rooms are
    /// open, and each agent stands in the room of its last finished task (or in the staging
    /// area). Actions that were under way start again from there.
    pub fn resume(&mut self, done: &[usize], time: f64) -> Result<(), String> {
        for &i in done {
            let a = self.actions.get(i).ok_or_else(|| format!("the saved state names action {i}; the plan has {}", self.actions.len()))?;
            if a.state == ActionState::Done {
                return Err(format!("the saved state names action {i} twice"));
            }
            let (id, room, agent, inspect) = (a.id, a.room, a.agent, a.behaviour == Behaviour::Inspect);
            self.ground.apply(id, Moment::Start, &mut self.facts);
            self.ground.apply(id, Moment::End, &mut self.facts);
            if inspect {
                self.inspected[room] = true;
                self.physics.open_door(room);
            }
            self.actions[i].state = ActionState::Done;
            let ag = &mut self.agents[agent];
            ag.queue.retain(|&q| q != i);
            ag.done += 1;
            ag.in_room = Some(room);
        }
        for ag in 0..self.agents.len() {
            if let Some(room) = self.agents[ag].in_room {
                let c = self.building.rooms[room].center;
                self.physics.place(ag, c);
                self.agents[ag].trail.push(c);
            }
        }
        self.time = time;
        self.start_time = time;
        self.makespan = time;
        Ok(())
    }

    fn event(&self, kind: SimEventKind, action: usize, detail: String) -> SimEvent {
        let a = &self.actions[action];
        SimEvent {
            mission: self.mission.clone(),
            kind,
            time_s: self.time,
            agent: self.agents[a.agent].name.clone(),
            action: a.call.to_string(),
            detail,
        }
    }

    /// Whether a fact could still become true: some action not yet done or blocked adds it.
    fn waitable(&self, f: FactId, except: usize) -> bool {
        self.actions.iter().enumerate().any(|(i, a)| {
            i != except && matches!(a.state, ActionState::Pending | ActionState::Active { .. } | ActionState::Working { .. }) && self.ground.adds(a.id).contains(&f)
        })
    }

    /// Why the action cannot start now: `Ok(())` it can, `Err(None)` it must wait,
    /// `Err(Some(reason))` it never will.
    fn start_check(&self, i: usize) -> Result<(), Option<String>> {
        let missing = self.ground.unsatisfied(self.actions[i].id, Moment::Start, &self.facts);
        if missing.is_empty() {
            return Ok(());
        }
        for (f, positive) in &missing {
            if !*positive || !self.waitable(*f, i) {
                let shown = self.ground.show_fact(*f);
                let what = if *positive { format!("{shown} is false and no remaining action makes it true") } else { format!("{shown} holds and must not") };
                return Err(Some(what));
            }
        }
        Err(None)
    }

    fn path_to(&self, agent: usize, room: usize) -> VecDeque<[f32; 2]> {
        let a = &self.agents[agent];
        let r = &self.building.rooms[room];
        let mut path = VecDeque::new();
        if let Some(here) = a.in_room {
            if here == room {
                path.push_back(r.center);
                return path;
            }
            let h = &self.building.rooms[here];
            path.push_back(h.inside);
            path.push_back(h.outside);
            path.push_back([h.outside[0], 0.0]);
        } else {
            let p = self.physics.position(agent);
            path.push_back([p[0].max(self.building.staging.min[0] + 0.5), 0.0]);
        }
        path.push_back([r.outside[0], 0.0]);
        path.push_back(r.outside);
        path
    }

    /// Runs to the end, reporting events and frames.
    pub fn run(&mut self, mut on_event: impl FnMut(&SimEvent), mut on_frame: impl FnMut(&Frame<'_>)) -> SimReport {
        let wall = Instant::now();
        let dt = self.config.dt;
        let mut outcome = SimOutcome::Finished;
        let mut steps: u64 = 0;
        loop {
            // 1. Dispatch: each free agent's next action, when its dependencies are through.
            for ag in 0..self.agents.len() {
                if self.agents[ag].current.is_some() {
                    continue;
                }
                let Some(&next) = self.agents[ag].queue.front() else { continue };
                let deps_through = self.actions[next].deps.iter().all(|d| matches!(self.actions[*d].state, ActionState::Done | ActionState::Blocked(_)));
                if !deps_through {
                    continue;
                }
                match self.start_check(next) {
                    Err(Some(reason)) => {
                        self.agents[ag].queue.pop_front();
                        let e = self.event(SimEventKind::Blocked, next, reason.clone());
                        self.actions[next].state = ActionState::Blocked(reason);
                        on_event(&e);
                    }
                    // Robots (and crews going to a room already inspected) start when their
                    // conditions hold; a crew whose only obstacle is the inspection may go
                    // ahead and wait at the door.
                    Err(None) if !self.agents[ag].crew => {}
                    _ => {
                        self.agents[ag].queue.pop_front();
                        self.agents[ag].current = Some(next);
                        self.agents[ag].path = self.path_to(ag, self.actions[next].room);
                        self.agents[ag].leg = Leg::Go;
                        self.actions[next].state = ActionState::Active { waiting: false };
                        let e = self.event(SimEventKind::Started, next, String::new());
                        on_event(&e);
                    }
                }
            }

            // 2. Move and work.
            let mut progress = false;
            for ag in 0..self.agents.len() {
                let Some(i) = self.agents[ag].current else { continue };
                let room = self.actions[i].room;
                match self.actions[i].state.clone() {
                    ActionState::Working { until } => {
                        progress = true;
                        self.agents[ag].busy += dt;
                        if self.time >= until {
                            self.finish(ag, i, &mut on_event);
                        }
                    }
                    ActionState::Active { .. } => {
                        let at_door = self.agents[ag].leg == Leg::AtDoor;
                        if at_door {
                            let can_enter = !self.agents[ag].crew || self.inspected[room];
                            if can_enter && self.start_check(i).is_ok() {
                                let r = &self.building.rooms[room];
                                self.agents[ag].path = VecDeque::from([r.inside, r.center]);
                                self.agents[ag].leg = Leg::Go;
                                self.actions[i].state = ActionState::Active { waiting: false };
                            } else if let Err(Some(reason)) = self.start_check(i) {
                                self.block_current(ag, i, reason, &mut on_event);
                                continue;
                            } else {
                                self.agents[ag].waiting += dt;
                                continue;
                            }
                        }
                        if let Some(target) = self.agents[ag].path.front().copied() {
                            progress = true;
                            let p = self.physics.position(ag);
                            let d = [target[0] - p[0], target[1] - p[1]];
                            let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
                            if len < 0.05 {
                                self.agents[ag].path.pop_front();
                                let r = &self.building.rooms[room];
                                if target == r.outside && self.agents[ag].path.is_empty() {
                                    // At the door: in if the room is inspected (robots always).
                                    let e = self.event(SimEventKind::Arrived, i, "at the doorway".into());
                                    on_event(&e);
                                    self.agents[ag].leg = Leg::AtDoor;
                                    self.agents[ag].in_room = None;
                                    if self.agents[ag].crew && !self.inspected[room] {
                                        self.actions[i].state = ActionState::Active { waiting: true };
                                        let e = self.event(SimEventKind::Waiting, i, format!("room {} is not inspected yet", r.name));
                                        on_event(&e);
                                    }
                                } else if target == r.center && self.agents[ag].path.is_empty() {
                                    self.agents[ag].in_room = Some(room);
                                    self.begin_work(ag, i, &mut on_event);
                                }
                                continue;
                            }
                            let step = (self.spec.speed as f64 * dt) as f32;
                            let k = step.min(len) / len;
                            let moved = self.physics.steer(ag, [d[0] * k, d[1] * k]);
                            self.agents[ag].distance += ((moved[0] * moved[0] + moved[1] * moved[1]).sqrt()) as f64;
                        }
                    }
                    _ => {}
                }
            }

            // 3. Physics, then the independent monitor.
            self.physics.step();
            self.time += dt;
            steps += 1;
            for (crew, room) in self.physics.crews_in_rooms() {
                if !self.inspected[room] {
                    self.violations += 1;
                    let _ = crew;
                }
            }
            for ag in 0..self.agents.len() {
                let p = self.physics.position(ag);
                let trail = &mut self.agents[ag].trail;
                if trail.last().is_none_or(|q| (q[0] - p[0]).abs() + (q[1] - p[1]).abs() > 0.25) {
                    trail.push(p);
                }
            }
            if steps.is_multiple_of(self.config.frame_every) {
                let frame = self.frame();
                on_frame(&frame);
            }
            if let Pace::WallClock { speedup } = self.config.pace {
                let ahead = (self.time - self.start_time) / speedup - wall.elapsed().as_secs_f64();
                if ahead > 0.0 {
                    std::thread::sleep(std::time::Duration::from_secs_f64(ahead));
                }
            }

            // 4. The end: everything through, nothing can move, or out of time.
            let open = self.actions.iter().any(|a| !matches!(a.state, ActionState::Done | ActionState::Blocked(_)));
            if !open {
                break;
            }
            let startable = (0..self.agents.len()).any(|ag| {
                self.agents[ag].current.is_none()
                    && self.agents[ag].queue.front().is_some_and(|&n| {
                        self.actions[n].deps.iter().all(|d| matches!(self.actions[*d].state, ActionState::Done | ActionState::Blocked(_)))
                            && (self.agents[ag].crew || !matches!(self.start_check(n), Err(None)))
                    })
            });
            if !progress && !startable {
                outcome = SimOutcome::Deadlock;
                break;
            }
            if self.time >= self.config.max_sim_seconds {
                outcome = SimOutcome::Timeout;
                break;
            }
        }
        let frame = self.frame();
        on_frame(&frame);
        self.report(outcome, wall.elapsed().as_secs_f64())
    }

    fn begin_work(&mut self, ag: usize, i: usize, on_event: &mut impl FnMut(&SimEvent)) {
        let e = self.event(SimEventKind::Arrived, i, format!("in room {}", self.building.rooms[self.actions[i].room].name));
        on_event(&e);
        self.ground.apply(self.actions[i].id, Moment::Start, &mut self.facts);
        self.actions[i].state = ActionState::Working { until: self.time + self.actions[i].duration };
        let _ = ag;
    }

    fn finish(&mut self, ag: usize, i: usize, on_event: &mut impl FnMut(&SimEvent)) {
        self.ground.apply(self.actions[i].id, Moment::End, &mut self.facts);
        if self.actions[i].behaviour == Behaviour::Inspect {
            let room = self.actions[i].room;
            self.inspected[room] = true;
            self.physics.open_door(room);
        }
        self.actions[i].state = ActionState::Done;
        self.agents[ag].current = None;
        self.agents[ag].done += 1;
        self.makespan = self.time;
        let e = self.event(SimEventKind::Done, i, String::new());
        on_event(&e);
    }

    fn block_current(&mut self, ag: usize, i: usize, reason: String, on_event: &mut impl FnMut(&SimEvent)) {
        let e = self.event(SimEventKind::Blocked, i, reason.clone());
        self.actions[i].state = ActionState::Blocked(reason);
        self.agents[ag].current = None;
        on_event(&e);
    }

    fn frame(&self) -> Frame<'_> {
        let finished = (0..self.building.rooms.len())
            .map(|r| {
                let mine: Vec<&PlannedAction> = self.actions.iter().filter(|a| a.room == r).collect();
                self.inspected[r] && !mine.is_empty() && mine.iter().all(|a| matches!(a.state, ActionState::Done))
            })
            .collect();
        Frame {
            time: self.time,
            agents: &self.agents,
            positions: (0..self.agents.len()).map(|a| self.physics.position(a)).collect(),
            actions: &self.actions,
            inspected: &self.inspected,
            finished,
            current: self.agents.iter().map(|a| a.current.map(|i| self.actions[i].call.to_string())).collect(),
        }
    }

    fn report(&self, outcome: SimOutcome, wall_seconds: f64) -> SimReport {
        let goals = self.ground.goals(&self.facts);
        let mut not_done: Vec<NotDone> = self
            .actions
            .iter()
            .filter_map(|a| match &a.state {
                ActionState::Blocked(r) => Some(NotDone { action: a.call.to_string(), reason: r.clone() }),
                ActionState::Done => None,
                _ if outcome == SimOutcome::Deadlock => Some(NotDone {
                    action: a.call.to_string(),
                    reason: match a.state {
                        ActionState::Active { waiting: true } => format!("deadlock: waits at the door of room {}, which no remaining action inspects", self.building.rooms[a.room].name),
                        _ => "deadlock: waits for actions that cannot finish".to_string(),
                    },
                }),
                _ => Some(NotDone { action: a.call.to_string(), reason: "not reached before the time limit".into() }),
            })
            .collect();
        not_done.sort_by(|a, b| a.action.cmp(&b.action));
        SimReport {
            mission: self.mission.clone(),
            plan_seq: None,
            outcome,
            makespan_s: self.makespan,
            sim_seconds: self.time,
            violations: self.violations,
            actions: self.actions.len(),
            done: self.actions.iter().filter(|a| a.state == ActionState::Done).count(),
            not_done,
            goals_met: goals.iter().filter(|g| g.1).map(|g| g.0.clone()).collect(),
            goals_unmet: goals.iter().filter(|g| !g.1).map(|g| g.0.clone()).collect(),
            agents: self
                .agents
                .iter()
                .map(|a| AgentSummary { agent: a.name.clone(), actions_done: a.done, distance_m: a.distance, busy_s: a.busy, waiting_s: a.waiting })
                .collect(),
            real_time_factor: if wall_seconds > 0.0 { (self.time - self.start_time) / wall_seconds } else { f64::INFINITY },
            resumed_at_s: (self.start_time > 0.0).then_some(self.start_time),
        }
    }
}
