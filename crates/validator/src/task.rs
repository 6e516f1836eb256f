//! Loading a task from files, grounding it, and validating plans against it.

use std::collections::HashMap;

use rustc_hash::FxHashMap;
use std::path::Path;
use std::sync::Arc;

use protocol::report::trim_float;
use protocol::{Failure, FailureKind, ValidationReport, Verdict};

use crate::engine::{self, ActionId, Event, EventKind, Scratch, Stop};
use crate::error::LoadError;
use crate::ground::{FactId, Facts, GCond, GroundAction, Grounder, Part, Parts, ground_action};
use crate::model::{Body, DurationOp, Eff, Model, ObjectId, SchemaId};
use crate::plan::{ActionCall, StepPlan, TimedPlan};
use crate::syntax::{self, FileKind, Parsed};

/// VAL's default tolerance.
pub const DEFAULT_TOLERANCE: f64 = 0.01;

/// A domain and a problem, parsed and checked. Cheap to clone.
#[derive(Debug, Clone)]
pub struct Task {
    model: Arc<Model>,
}

impl Task {
    /// Reads and checks a domain file and a problem file.
    pub fn load(domain: impl AsRef<Path>, problem: impl AsRef<Path>) -> Result<Task, LoadError> {
        let read = |p: &Path| {
            std::fs::read_to_string(p)
                .map_err(|reason| LoadError::Io { path: p.display().to_string(), reason })
        };
        let (d, p) = (domain.as_ref(), problem.as_ref());
        Task::from_text(&d.display().to_string(), &read(d)?, &p.display().to_string(), &read(p)?)
    }

    /// Parses domain and problem text; the names are used in error positions.
    pub fn from_text(
        domain_name: &str,
        domain_text: &str,
        problem_name: &str,
        problem_text: &str,
    ) -> Result<Task, LoadError> {
        let dom = syntax::parse_file(domain_name, domain_text, FileKind::Domain);
        let prob = syntax::parse_file(problem_name, problem_text, FileKind::Problem);
        let ((dsrc, dparsed), (psrc, pparsed)) = match (dom, prob) {
            (Ok(d), Ok(p)) => (d, p),
            (d, p) => {
                let mut all = Vec::new();
                if let Err(e) = d {
                    all.extend(LoadError::in_file(domain_name, e).diagnostics().iter().cloned());
                }
                if let Err(e) = p {
                    all.extend(LoadError::in_file(problem_name, e).diagnostics().iter().cloned());
                }
                return Err(LoadError::Invalid { diagnostics: all });
            }
        };
        let (Parsed::Domain(domain), Parsed::Problem(problem)) = (dparsed, pparsed) else {
            unreachable!("parse_file returns the kind it was asked for")
        };
        let model = crate::lower::lower(&dsrc, &domain, &psrc, &problem)?;
        Ok(Task { model: Arc::new(model) })
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    /// A ground task with no actions yet; actions are grounded as plans name them.
    pub fn ground(&self) -> GroundTask {
        GroundTask::new(self.model.clone())
    }

    /// This task extended with the objects of `fuller` (the same domain's fuller problem, or
    /// what a mission's vocabulary knows) that it lacks, each with its type and an optimistic
    /// initial state: every one-argument fact that some action asks, positively, of an argument
    /// of that type (`(free ?a)` for an agent). A degraded problem that lacks an agent can then
    /// still check everything else about a plan that uses it: its actions run, their effects on
    /// known objects count (a room it inspects is inspected), and what the problem does not
    /// say about it is assumed to allow it. The objects and facts added are listed.
    pub fn with_objects_of(&self, fuller: &Task) -> (Task, Vec<String>) {
        let mut m = (*self.model).clone();
        let full = fuller.model();
        let mut added = Vec::new();
        for o in full.objects.ids() {
            let name = full.objects.name(o);
            if m.objects.get(name).is_some() {
                continue;
            }
            let Some(t) = m.types.get(full.types.name(full.objects.type_of(o))) else { continue };
            let id = m.objects.push(name, t);
            added.push((id, t));
        }
        let mut notes: Vec<String> = added.iter().map(|(o, t)| format!("{} - {}", m.objects.name(*o), m.types.name(*t))).collect();
        // One-argument facts the schemas' conditions ask positively of a parameter.
        let mut asked: Vec<(crate::model::PredId, Vec<crate::model::TypeId>)> = Vec::new();
        for schema in &m.schemas {
            let mut atoms = Vec::new();
            match &schema.body {
                Body::Instant { pre, .. } => positive_atoms(pre, &mut atoms),
                Body::Durative(d) => {
                    positive_atoms(&d.at_start, &mut atoms);
                    positive_atoms(&d.at_end, &mut atoms);
                    positive_atoms(&d.over_all, &mut atoms);
                }
            }
            for a in atoms {
                if let [crate::model::Term::Var(v)] = a.args.as_slice()
                    && let Some(p) = schema.params.get(v.index())
                {
                    asked.push((a.pred, p.types.clone()));
                }
            }
        }
        for &(o, t) in &added {
            for (pred, types) in &asked {
                let fact = (*pred, vec![o]);
                if m.types.fits(t, types) && !m.init.contains(&fact) {
                    notes.push(format!("({} {})", m.predicates[pred.index()].name, m.objects.name(o)));
                    m.init.push(fact);
                }
            }
        }
        (Task { model: Arc::new(m) }, notes)
    }
}

fn positive_atoms<'a>(c: &'a crate::model::Cond, out: &mut Vec<&'a crate::model::Atom>) {
    use crate::model::Cond;
    match c {
        Cond::Atom(a) => out.push(a),
        Cond::And(cs) => cs.iter().for_each(|c| positive_atoms(c, out)),
        _ => {}
    }
}

/// A task with its facts numbered and the actions of interest grounded: the form that
/// validates plans, and the one the inference hot loop holds (see [`GroundTask::check_steps`]).
#[derive(Debug, Clone)]
pub struct GroundTask {
    model: Arc<Model>,
    facts: Facts,
    actions: Vec<GroundAction>,
    index: HashMap<(SchemaId, Vec<ObjectId>), ActionId>,
    /// Plans name the same few actions over and over: remember each call's action.
    calls: FxHashMap<ActionCall, ActionId>,
    /// The same, keyed by the lowercased `name arg ...` text, for [`GroundTask::validate_text`].
    call_keys: FxHashMap<Box<str>, ActionId>,
    key_buf: String,
    init: Vec<u64>,
    goal: GCond,
    tolerance: f64,
    /// Buffers reused by [`GroundTask::validate_timed`], so batch validation allocates little.
    scratch: Scratch,
    keyed: Vec<(f64, u32, Event)>,
}

enum RunError {
    Stop { stop: Stop, step: Option<usize>, time: f64, events: Vec<Event> },
    Goal,
}

/// Where a step plan's step starts, and how long it lasts.
fn step_span(actions: &[GroundAction], step: &[ActionId]) -> f64 {
    let longest = step
        .iter()
        .filter_map(|a| match &actions[a.index()].parts {
            Parts::Durative { .. } => Some(actions[a.index()].step_duration()),
            Parts::Instant(_) => None,
        })
        .fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.max(d))));
    // Idle steps and steps of instantaneous actions take one time unit.
    longest.unwrap_or(1.0)
}


impl GroundTask {
    fn new(model: Arc<Model>) -> GroundTask {
        let mut facts = Facts::default();
        let mut init_facts = Vec::new();
        for (pred, args) in &model.init {
            init_facts.push(facts.intern(*pred, args));
        }
        let goal = Grounder::new(&model, &mut facts, 64, &[]).cond(&model.goal, true);
        let mut init = vec![0u64; facts.len().div_ceil(64)];
        for f in init_facts {
            init[f.index() / 64] |= 1 << (f.index() % 64);
        }
        GroundTask {
            model,
            facts,
            actions: Vec::new(),
            index: HashMap::new(),
            calls: FxHashMap::default(),
            call_keys: FxHashMap::default(),
            key_buf: String::new(),
            init,
            goal,
            tolerance: DEFAULT_TOLERANCE,
            scratch: Scratch::new(),
            keyed: Vec::new(),
        }
    }

    /// Sets the tolerance (VAL's `-t`); happenings within a tenth of it are simultaneous.
    pub fn with_tolerance(mut self, tolerance: f64) -> Self {
        self.tolerance = tolerance;
        self
    }

    pub fn model(&self) -> &Model {
        &self.model
    }

    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    /// Grounds the action a plan names, or says why it cannot be applied in this problem.
    pub fn action(&mut self, call: &ActionCall) -> Result<ActionId, FailureKind> {
        if let Some(&id) = self.calls.get(call) {
            return Ok(id);
        }
        let (schema, args) = self.resolve(call)?;
        if let Some(&id) = self.index.get(&(schema, args.clone())) {
            self.calls.insert(call.clone(), id);
            return Ok(id);
        }
        let ground = ground_action(&self.model, &mut self.facts, schema, &args);
        let id = ActionId(self.actions.len() as u32);
        self.actions.push(ground);
        self.index.insert((schema, args), id);
        self.calls.insert(call.clone(), id);
        Ok(id)
    }

    fn resolve(&self, call: &ActionCall) -> Result<(SchemaId, Vec<ObjectId>), FailureKind> {
        let m = &self.model;
        let schema_id = m
            .schema_id(call.name())
            .ok_or_else(|| FailureKind::UnknownAction { name: call.name().to_string() })?;
        let schema = m.schema(schema_id);
        // Arguments are checked in order before the count, as VAL type-checks them: a
        // missing argument after a wrong one is reported as the wrong one.
        let mut args = Vec::with_capacity(call.args().len());
        for (name, param) in call.args().iter().zip(&schema.params) {
            let o = m.objects.get(name).ok_or_else(|| FailureKind::UnknownObject { object: name.clone() })?;
            if !m.types.fits(m.objects.type_of(o), &param.types) {
                return Err(FailureKind::WrongType {
                    parameter: format!("?{}", param.name),
                    object: name.clone(),
                    expected_type: m.types.describe(&param.types),
                });
            }
            args.push(o);
        }
        if schema.params.len() != call.args().len() {
            return Err(FailureKind::WrongArity { expected: schema.params.len(), given: call.args().len() });
        }
        Ok((schema_id, args))
    }

    /// Whether the action's condition asks something of a *static* fact — one no action of the
    /// domain adds or deletes (`(has-patient h)`) — that the initial state denies: then it can
    /// never run in this problem, whatever the plan. A problem that lacks facts may deny wrongly,
    /// which is why a partial specification assumes what it can
    /// ([`GroundTask::assume_static_facts`]) and leaves the rest of such actions out of its check.
    pub fn statically_blocked(&self, a: ActionId) -> bool {
        !self.denied_static_facts(a).is_empty()
    }

    /// Makes true in the initial state every static fact the action requires that the problem
    /// denies, and returns them: a problem that lacks facts (a patient it does not know of) is
    /// taken to allow what the action needs of them, so that the action is still checked for
    /// everything else (its agent free, its room inspected). A static fact the action requires
    /// to be *false* is left as it is, and the action stays statically blocked.
    pub fn assume_static_facts(&mut self, a: ActionId) -> Vec<String> {
        let mut assumed = Vec::new();
        for (f, positive) in self.denied_static_facts(a) {
            if positive {
                let i = f.index();
                if self.init.len() <= i / 64 {
                    self.init.resize(i / 64 + 1, 0);
                }
                self.init[i / 64] |= 1 << (i % 64);
                assumed.push(self.facts.show(&self.model, f));
            }
        }
        assumed
    }

    /// The static literals of the action's condition that the initial state denies.
    fn denied_static_facts(&self, a: ActionId) -> Vec<(FactId, bool)> {
        let changing = self.model.changing_predicates();
        let act = &self.actions[a.index()];
        let conds: Vec<&GCond> = match &act.parts {
            Parts::Instant(p) => vec![&p.pre],
            Parts::Durative { start, end, over_all, .. } => vec![&start.pre, &end.pre, over_all],
        };
        conds
            .into_iter()
            .flat_map(GCond::literals)
            .filter(|&(f, positive)| {
                let (pred, _) = self.facts.key(f);
                !changing.contains(&pred) && Scratch::test(&self.init, f) != positive
            })
            .collect()
    }

    /// Whether `earlier` enables `later`: one of its effects adds a fact that a condition of
    /// `later` requires (its conjunctions, at any instant). With agents that hold `(free ?a)`
    /// false while busy, an agent's every action enables its next one; with inspect-before-enter,
    /// the inspection enables the entry. The schedule prior of the inference model reads a plan
    /// against this relation: an action none of whose enablers is in the step just before it
    /// could have started earlier.
    pub fn enables(&self, earlier: ActionId, later: ActionId) -> bool {
        let required = self.required(later);
        let effects: Vec<&Part> = match &self.actions[earlier.index()].parts {
            Parts::Instant(p) => vec![p],
            Parts::Durative { start, end, .. } => vec![start, end],
        };
        effects
            .into_iter()
            .flat_map(|p| p.eff.adds.iter().chain(p.eff.whens.iter().flat_map(|w| &w.adds)))
            .any(|f| required.contains(f))
    }

    /// The facts the action brings about: those true when it has ended because of it (added at
    /// its end, or at its start and not deleted at its end) that its condition did not already
    /// require. An inspection achieves `(inspected ?x)`; an agent's `(free ?a)`, taken at the
    /// start and given back at the end, is not among them. Conditional effects are left out:
    /// whether they happen depends on the state. The inference model's plan prior reads a plan
    /// against this: an action all of whose achievements an earlier one already brings about
    /// does nothing (a second robot sent to a room the first inspects).
    pub fn achieves(&self, a: ActionId) -> Vec<FactId> {
        let lasting: Vec<FactId> = match &self.actions[a.index()].parts {
            Parts::Instant(p) => p.eff.adds.clone(),
            Parts::Durative { start, end, .. } => {
                start.eff.adds.iter().filter(|f| !end.eff.dels.contains(f)).chain(&end.eff.adds).copied().collect()
            }
        };
        let required = self.required(a);
        let mut achieved: Vec<FactId> = lasting.into_iter().filter(|f| !required.contains(f)).collect();
        achieved.sort_unstable_by_key(|f| f.index());
        achieved.dedup();
        achieved
    }

    /// Whether the fact holds in the initial state.
    pub fn initially(&self, f: FactId) -> bool {
        Scratch::test(&self.init, f)
    }

    /// The facts the action's conditions require true, at any instant (a fact may appear
    /// more than once).
    pub fn required(&self, a: ActionId) -> Vec<FactId> {
        let literals = match &self.actions[a.index()].parts {
            Parts::Instant(p) => p.pre.literals(),
            Parts::Durative { start, end, over_all, .. } => {
                [&start.pre, &end.pre, over_all].into_iter().flat_map(GCond::literals).collect()
            }
        };
        literals.into_iter().filter_map(|(f, positive)| positive.then_some(f)).collect()
    }

    /// `(sendto-robot red_robot a)`
    pub fn show(&self, a: ActionId) -> String {
        self.actions[a.index()].show(&self.model)
    }

    pub fn ground_action(&self, a: ActionId) -> &GroundAction {
        &self.actions[a.index()]
    }

    pub fn num_actions(&self) -> usize {
        self.actions.len()
    }

    pub fn num_facts(&self) -> usize {
        self.facts.len()
    }

    pub fn show_fact(&self, f: FactId) -> String {
        self.facts.show(&self.model, f)
    }

    /// The goal, grounded.
    pub fn goal_condition(&self) -> &GCond {
        &self.goal
    }

    // ---- the hot loop ----

    /// Whether a step plan of already-grounded actions is valid: the inference loop's check.
    /// Allocates nothing once `scratch` has grown to this task's size.
    pub fn check_steps<'a>(
        &self,
        steps: impl IntoIterator<Item = &'a [ActionId]>,
        scratch: &mut Scratch,
    ) -> bool {
        self.run_steps(steps, scratch).is_ok()
    }

    fn run_steps<'a>(
        &self,
        steps: impl IntoIterator<Item = &'a [ActionId]>,
        s: &mut Scratch,
    ) -> Result<(), RunError> {
        s.reset(&self.init, self.facts.len());
        let mut t = 0.0;
        for (k, step) in steps.into_iter().enumerate() {
            if let Err((stop, offset, events)) = self.run_step(k, step, s) {
                return Err(RunError::Stop { stop, step: Some(k), time: t + offset, events });
            }
            t += step_span(&self.actions, step) + self.tolerance;
        }
        if !s.holds(&self.goal) {
            return Err(RunError::Goal);
        }
        Ok(())
    }

    /// Runs step `k` of a step plan from the scratch's state.
    fn run_step(&self, k: usize, step: &[ActionId], s: &mut Scratch) -> Result<(), (Stop, f64, Vec<Event>)> {
        let threshold = self.tolerance / 10.0;
        let mut keyed = std::mem::take(&mut s.keyed);
        // Starts and instants at offset 0, then ends at their durations; sequence numbers
        // follow VAL's tie order (listed order, each start before its end).
        keyed.clear();
        for (i, &a) in step.iter().enumerate() {
            let kind = match self.actions[a.index()].parts {
                Parts::Instant(_) => EventKind::Instant,
                Parts::Durative { .. } => EventKind::Start,
            };
            let d = self.actions[a.index()].step_duration();
            keyed.push((0.0, 2 * i as u32, Event { action: a, kind, source: k as u32, duration: d }));
        }
        let starts = keyed.len();
        let mut in_order = true;
        for (i, &a) in step.iter().enumerate() {
            if let Parts::Durative { .. } = self.actions[a.index()].parts {
                let d = self.actions[a.index()].step_duration();
                in_order &= d > threshold && keyed.last().is_none_or(|l| l.0 <= d);
                keyed.push((d, 2 * i as u32 + 1, Event { action: a, kind: EventKind::End, source: k as u32, duration: d }));
            }
        }
        if !in_order && keyed.len() > starts {
            keyed.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        }
        let result = self.run_happenings(&keyed, s);
        s.keyed = keyed;
        result
    }

    // ---- step by step, for incremental checks ----

    /// Puts the initial state in `s`: the start of a step-by-step check ([`GroundTask::advance`]).
    pub fn begin(&self, s: &mut Scratch) {
        s.reset(&self.init, self.facts.len());
    }

    /// Restores a state saved from [`Scratch::state`] (a step boundary of this task).
    pub fn resume(&self, state: &[u64], s: &mut Scratch) {
        s.reset(state, self.facts.len());
    }

    /// Runs one step of a step plan from the state in `s`; false if it fails (the state is
    /// then unspecified). A step plan's steps never overlap, so the state at a step boundary
    /// is all that carries over to the next step.
    pub fn advance(&self, step: &[ActionId], s: &mut Scratch) -> bool {
        self.run_step(0, step, s).is_ok()
    }

    /// Whether the goal holds in the state in `s`.
    pub fn goal_holds(&self, s: &Scratch) -> bool {
        s.holds(&self.goal)
    }

    /// Groups time-sorted events into happenings and runs them.
    fn run_happenings(
        &self,
        keyed: &[(f64, u32, Event)],
        s: &mut Scratch,
    ) -> Result<(), (Stop, f64, Vec<Event>)> {
        let threshold = self.tolerance / 10.0;
        let mut events = std::mem::take(&mut s.events);
        let mut i = 0;
        while i < keyed.len() {
            let t0 = keyed[i].0;
            events.clear();
            let mut j = i;
            while j < keyed.len() && keyed[j].0 <= t0 + threshold {
                events.push(keyed[j].2);
                j += 1;
            }
            if let Err(stop) = engine::happening(&self.actions, &events, self.tolerance, s) {
                return Err((stop, t0, events));
            }
            i = j;
        }
        s.events = events;
        Ok(())
    }

    /// Validates a step plan of grounded actions and explains the verdict.
    pub fn report_steps(&self, steps: &[Vec<ActionId>]) -> ValidationReport {
        let mut s = Scratch::new();
        let actions = steps.iter().map(Vec::len).sum();
        let makespan = steps.iter().map(|st| step_span(&self.actions, st) + self.tolerance).sum::<f64>()
            - if steps.is_empty() { 0.0 } else { self.tolerance };
        match self.run_steps(steps.iter().map(Vec::as_slice), &mut s) {
            Ok(()) => ValidationReport { verdict: Verdict::Valid, failure: None, actions, makespan },
            Err(RunError::Goal) => self.goal_report(&s, actions, makespan, None),
            Err(RunError::Stop { stop, step, time, events }) => {
                let failure = self.explain(stop, &events, Some(time), step, &self.step_events(steps));
                ValidationReport { verdict: Verdict::Invalid, failure: Some(failure), actions, makespan }
            }
        }
    }

    /// Every event of a step plan with its absolute time and step, for reports.
    fn step_events(&self, steps: &[Vec<ActionId>]) -> Vec<(f64, u32, Event)> {
        let mut out = Vec::new();
        let mut t = 0.0;
        for (k, step) in steps.iter().enumerate() {
            for &a in step {
                let d = self.actions[a.index()].step_duration();
                let kind = match self.actions[a.index()].parts {
                    Parts::Instant(_) => EventKind::Instant,
                    Parts::Durative { .. } => EventKind::Start,
                };
                out.push((t, k as u32, Event { action: a, kind, source: k as u32, duration: d }));
                if kind == EventKind::Start {
                    out.push((t + d, k as u32, Event { action: a, kind: EventKind::End, source: k as u32, duration: d }));
                }
            }
            t += step_span(&self.actions, step) + self.tolerance;
        }
        out
    }

    /// Validates a step plan given as action calls.
    pub fn validate_steps(&mut self, plan: &StepPlan) -> ValidationReport {
        let mut ids = Vec::with_capacity(plan.steps.len());
        for (k, step) in plan.steps.iter().enumerate() {
            let mut row = Vec::with_capacity(step.len());
            for call in step {
                match self.action(call) {
                    Ok(id) => row.push(id),
                    Err(kind) => return self.call_report(kind, call, None, Some(k), plan.len()),
                }
            }
            ids.push(row);
        }
        self.report_steps(&ids)
    }

    /// Validates a timed plan in VAL's format.
    pub fn validate_timed(&mut self, plan: &TimedPlan) -> ValidationReport {
        // Resolve every action first: VAL type-checks the whole plan before running it.
        let mut keyed = std::mem::take(&mut self.keyed);
        keyed.clear();
        for (i, entry) in plan.actions.iter().enumerate() {
            let id = match self.action(&entry.call) {
                Ok(id) => id,
                Err(kind) => {
                    self.keyed = keyed;
                    return self.call_report(kind, &entry.call, Some(entry.time), None, plan.actions.len());
                }
            };
            self.push_events(&mut keyed, i, entry.time, id, entry.duration);
        }
        self.run_timed(keyed, plan.actions.len())
    }

    /// Reads and validates a plan file's text in one pass. Equivalent to
    /// [`TimedPlan::parse`] then [`GroundTask::validate_timed`], but allocates nothing for
    /// actions it has seen before: the batch path of `validate`.
    pub fn validate_text(&mut self, text: &str) -> Result<ValidationReport, Vec<protocol::Diagnostic>> {
        let mut keyed = std::mem::take(&mut self.keyed);
        keyed.clear();
        let mut key = std::mem::take(&mut self.key_buf);
        let mut count = 0;
        let mut failed = false;
        let scanned = crate::plan::scan(text, |time, name, args, duration| {
            key.clear();
            key.push_str(name);
            for a in args {
                key.push(' ');
                key.push_str(a);
            }
            key.make_ascii_lowercase();
            let id = match self.call_keys.get(key.as_str()) {
                Some(&id) => id,
                None => {
                    let call = ActionCall::new(name, args);
                    match self.action(&call) {
                        Ok(id) => {
                            self.call_keys.insert(key.as_str().into(), id);
                            id
                        }
                        Err(_) => {
                            failed = true;
                            return false;
                        }
                    }
                }
            };
            self.push_events(&mut keyed, count, time, id, duration);
            count += 1;
            true
        });
        self.key_buf = key;
        if scanned.is_err() || failed {
            // Let the full parser find the syntax errors, or the full path explain the action.
            self.keyed = keyed;
            let plan = TimedPlan::parse(text)?;
            return Ok(self.validate_timed(&plan));
        }
        Ok(self.run_timed(keyed, count))
    }

    fn push_events(&self, keyed: &mut Vec<(f64, u32, Event)>, i: usize, time: f64, id: ActionId, duration: Option<f64>) {
        let seq = 2 * i as u32;
        let source = i as u32;
        match &self.actions[id.index()].parts {
            Parts::Instant(_) => {
                keyed.push((time, seq, Event { action: id, kind: EventKind::Instant, source, duration: 0.0 }))
            }
            Parts::Durative { .. } => {
                // A missing [D] is a duration of 0, as in VAL.
                let d = duration.unwrap_or(0.0);
                keyed.push((time, seq, Event { action: id, kind: EventKind::Start, source, duration: d }));
                keyed.push((time + d, seq + 1, Event { action: id, kind: EventKind::End, source, duration: d }));
            }
        }
    }

    fn run_timed(&mut self, mut keyed: Vec<(f64, u32, Event)>, actions: usize) -> ValidationReport {
        // (time, sequence) keys are unique, so an unstable sort is deterministic.
        keyed.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let makespan = match (keyed.first(), keyed.last()) {
            (Some(a), Some(b)) => b.0 - a.0,
            _ => 0.0,
        };
        let mut s = std::mem::take(&mut self.scratch);
        s.reset(&self.init, self.facts.len());
        let report = match self.run_happenings(&keyed, &mut s) {
            Err((stop, t0, events)) => {
                let mut failure = self.explain(stop, &events, Some(t0), None, &keyed);
                failure.hint = self.timed_hint(failure.hint, &failure.kind);
                ValidationReport { verdict: Verdict::Invalid, failure: Some(failure), actions, makespan }
            }
            Ok(()) if !s.holds(&self.goal) => self.goal_report(&s, actions, makespan, None),
            Ok(()) => ValidationReport { verdict: Verdict::Valid, failure: None, actions, makespan },
        };
        self.keyed = keyed;
        self.scratch = s;
        report
    }

    fn timed_hint(&self, hint: String, kind: &FailureKind) -> String {
        match kind {
            FailureKind::Mutex { .. } => hint.replace(
                "in different steps",
                &format!("at times more than {} apart", self.tolerance / 10.0),
            ),
            _ => hint,
        }
    }

    // ---- reports ----

    fn goal_report(&self, s: &Scratch, actions: usize, makespan: f64, step: Option<usize>) -> ValidationReport {
        let state = &s.state;
        let test = |f: FactId| Scratch::test(state, f);
        let unmet: Vec<&GCond> = match &self.goal {
            GCond::And(cs) => cs.iter().filter(|c| !c.holds(&test)).collect(),
            g => vec![g],
        };
        let shown: Vec<String> = unmet.iter().map(|c| c.show(&self.facts, &self.model)).collect();
        let achievers: Vec<String> = unmet
            .iter()
            .filter_map(|c| match c {
                GCond::Lit { fact, positive: true } => self.achiever_hint(*fact),
                _ => None,
            })
            .take(3)
            .collect();
        let mut hint = format!("add actions that make {} true by the end", shown.join(" "));
        if !achievers.is_empty() {
            hint.push_str(&format!(", e.g. {}", achievers.join(", ")));
        }
        ValidationReport {
            verdict: Verdict::Invalid,
            failure: Some(Failure {
                kind: FailureKind::GoalNotMet { unmet: shown },
                action: None,
                time: None,
                step,
                hint,
            }),
            actions,
            makespan,
        }
    }

    /// A schema that adds the fact's predicate, shown with the fact's arguments where they
    /// line up: `(sendto-medic ?a b)`.
    fn achiever_hint(&self, fact: FactId) -> Option<String> {
        let shown = self.facts.show(&self.model, fact);
        let inner = shown.trim_start_matches('(').trim_end_matches(')');
        let mut words = inner.split(' ');
        let pred = words.next()?;
        let fact_args: Vec<&str> = words.collect();
        for schema in &self.model.schemas {
            let effs: Vec<&Eff> = match &schema.body {
                Body::Instant { eff, .. } => vec![eff],
                Body::Durative(d) => vec![&d.start_eff, &d.end_eff],
            };
            if let Some(args) = effs.iter().find_map(|e| adds_pred(e, &self.model, pred)) {
                let params: Vec<String> = schema
                    .params
                    .iter()
                    .enumerate()
                    .map(|(i, p)| {
                        args.iter()
                            .position(|v| *v == Some(i))
                            .and_then(|pos| fact_args.get(pos))
                            .map(|s| s.to_string())
                            .unwrap_or_else(|| format!("?{}", p.name))
                    })
                    .collect();
                return Some(format!("({} {})", schema.name, params.join(" ")));
            }
        }
        None
    }

    fn call_report(
        &self,
        kind: FailureKind,
        call: &ActionCall,
        time: Option<f64>,
        step: Option<usize>,
        actions: usize,
    ) -> ValidationReport {
        let m = &self.model;
        let hint = match &kind {
            FailureKind::UnknownAction { name } => {
                let names: Vec<&str> = m.schemas.iter().map(|s| s.name.as_str()).collect();
                suggest("the domain's actions are", name, &names)
            }
            FailureKind::UnknownObject { object } => {
                let names: Vec<&str> = m.objects.names.iter().map(String::as_str).collect();
                suggest("the problem's objects are", object, &names)
            }
            FailureKind::WrongType { expected_type, .. } => {
                let schema = m.schema_id(call.name()).map(|s| m.schema(s));
                let fitting: Vec<&str> = schema
                    .and_then(|s| s.params.iter().find(|p| m.types.describe(&p.types) == *expected_type))
                    .map(|p| m.objects_of(&p.types).map(|o| m.objects.name(o)).collect())
                    .unwrap_or_default();
                format!("use an object of type {expected_type}: {}", fitting.join(", "))
            }
            FailureKind::WrongArity { .. } => match m.schema_id(call.name()).map(|s| m.schema(s)) {
                Some(s) => format!(
                    "write it as ({} {})",
                    s.name,
                    s.params.iter().map(|p| format!("?{} - {}", p.name, m.types.describe(&p.types))).collect::<Vec<_>>().join(" ")
                ),
                None => String::new(),
            },
            _ => String::new(),
        };
        ValidationReport {
            verdict: Verdict::Invalid,
            failure: Some(Failure { kind, action: Some(call.to_string()), time, step, hint }),
            actions,
            makespan: 0.0,
        }
    }

    fn explain(
        &self,
        stop: Stop,
        events: &[Event],
        time: Option<f64>,
        step: Option<usize>,
        plan: &[(f64, u32, Event)],
    ) -> Failure {
        let show_event = |i: usize| {
            let e = events[i];
            let mut name = self.show(e.action);
            if e.kind == EventKind::End {
                name.push_str(" (its end)");
            }
            name
        };
        let (kind, action, hint) = match stop {
            Stop::Precondition { event, cond } => {
                let shown = cond.show(&self.facts, &self.model);
                let e = events[event];
                let hint = self.precondition_hint(&cond, events, time.unwrap_or(0.0), step.is_some(), plan);
                let condition = if e.kind == EventKind::End { format!("{shown} (at end)") } else { shown };
                (FailureKind::UnsatisfiedPrecondition { condition }, Some(self.show(e.action)), hint)
            }
            Stop::Duration { event, bound } => {
                let e = events[event];
                let given = (e.duration != 0.0).then_some(e.duration);
                let wanted = match bound.op {
                    DurationOp::Equal => format!("write the duration as [{}]", trim_float(bound.value)),
                    DurationOp::AtLeast => format!("give a duration of at least {}", trim_float(bound.value)),
                    DurationOp::AtMost => format!("give a duration of at most {}", trim_float(bound.value)),
                };
                (
                    FailureKind::BadDuration { given, constraint: bound.to_string() },
                    Some(self.show(e.action)),
                    format!("{wanted} (within the tolerance {})", self.tolerance),
                )
            }
            Stop::Mutex { event, other, fact } => {
                let other = other
                    .filter(|&o| o != event)
                    .or_else(|| {
                        (0..events.len()).find(|&j| {
                            j != event
                                && engine::part(&self.actions[events[j].action.index()], events[j].kind).required.contains(&fact)
                        })
                    })
                    .unwrap_or(event);
                let fact_shown = self.facts.show(&self.model, fact);
                let (a, b) = (show_event(event), show_event(other));
                let hint = if a == b {
                    format!("{a} appears twice at the same moment; remove one, or put them in different steps")
                } else {
                    format!("{a} and {b} interfere on {fact_shown}; put them in different steps")
                };
                (FailureKind::Mutex { other_action: b, fact: fact_shown }, Some(self.show(events[event].action)), hint)
            }
            Stop::Invariant { action, cond, .. } => {
                let shown = cond.show(&self.facts, &self.model);
                (
                    FailureKind::InvariantViolated { condition: shown.clone() },
                    Some(self.show(action)),
                    format!("keep {shown} true until the action ends, or move the action that breaks it"),
                )
            }
        };
        Failure { kind, action, time, step, hint }
    }

    fn precondition_hint(
        &self,
        cond: &GCond,
        events: &[Event],
        time: f64,
        steps: bool,
        plan: &[(f64, u32, Event)],
    ) -> String {
        let GCond::Lit { fact, positive } = cond else {
            return "none of the alternatives holds here: change the plan so one does".to_string();
        };
        let shown = self.facts.show(&self.model, *fact);
        if !*positive {
            return format!("{shown} must be false here; move this action before what makes it true");
        }
        let adds = |e: &Event| engine::part(&self.actions[e.action.index()], e.kind).eff.adds.contains(fact);
        // An action of this plan makes it true, but not in time: the order is the problem.
        if let Some(j) = events.iter().find(|x| adds(x)) {
            return format!(
                "{} makes {shown} true only at this same moment; start this action strictly after it",
                self.show(j.action)
            );
        }
        if let Some((t, source, e)) = plan.iter().find(|(t, _, e)| *t >= time && adds(e)) {
            let when = if steps {
                format!("in step {}", source + 1)
            } else {
                format!("at {}", trim_float(*t))
            };
            return format!(
                "{} makes {shown} true only {when}; move this action after it",
                self.show(e.action)
            );
        }
        match self.achiever_hint(*fact) {
            None => format!("nothing in the domain makes {shown} true, so this action cannot run with these arguments"),
            Some(a) => format!("make {shown} true first, e.g. with {a} earlier in the plan, or drop this action"),
        }
    }
}

/// Which parameter indexes an add effect of `pred` uses, argument by argument.
fn adds_pred(e: &Eff, model: &Model, pred: &str) -> Option<Vec<Option<usize>>> {
    match e {
        Eff::Add(atom) if model.predicates[atom.pred.index()].name == pred => Some(
            atom.args
                .iter()
                .map(|t| match t {
                    crate::model::Term::Var(v) => Some(v.index()),
                    crate::model::Term::Obj(_) => None,
                })
                .collect(),
        ),
        Eff::And(es) => es.iter().find_map(|e| adds_pred(e, model, pred)),
        Eff::Forall(_, b) | Eff::When(_, b) => adds_pred(b, model, pred),
        _ => None,
    }
}

fn suggest(intro: &str, wrong: &str, names: &[&str]) -> String {
    let best = names
        .iter()
        .map(|n| (strsim::levenshtein(wrong, n), *n))
        .min()
        .filter(|(d, n)| *d <= n.len().max(3) / 2);
    match best {
        Some((_, n)) => format!("did you mean {n}? ({intro} {})", names.join(", ")),
        None => format!("{intro} {}", names.join(", ")),
    }
}
