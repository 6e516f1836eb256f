//! Executing a plan the way VAL does: a sequence of happenings over a bitset state.
//!
//! A durative action is a start event at `t` and an end event at `t + d`; an instantaneous
//! action is one event. Events are sorted by time and grouped into happenings: a happening
//! holds every event within `tolerance / 10` of its first event (VAL's `after`, strict `>`).
//! In each happening, in order:
//!
//! 1. over-all conditions of starting actions become active; those of ending actions stop;
//! 2. every event's condition is checked in the state *before* the happening (duration
//!    constraints too, for starts) — so an action cannot use the effects of another action
//!    ending at the same moment;
//! 3. with two or more events, interference is checked (VAL's ownership rules, see
//!    [`Ownership`]);
//! 4. effects, conditional ones decided in the state before, apply: all deletes, then all adds;
//! 5. every active over-all condition is checked in the new state.
//!
//! At the end, the goal must hold. The engine allocates nothing per plan once its
//! [`Scratch`] has grown to the task's size.

use crate::ground::{FactId, GCond, GroundAction, Part, Parts};
use crate::model::{DurationBound, DurationOp};

/// Index of a ground action in a [`crate::GroundTask`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[derive(Default)]
pub struct ActionId(pub(crate) u32);


impl ActionId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum EventKind {
    Instant,
    Start,
    End,
}

/// One event of a happening. `source` is the plan entry (timed plans) or step (step plans)
/// it comes from, for reports; `duration` is the duration given for a start.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Event {
    pub action: ActionId,
    pub kind: EventKind,
    pub source: u32,
    pub duration: f64,
}

/// Why execution stopped.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Stop {
    Precondition { event: usize, cond: GCond },
    Duration { event: usize, bound: DurationBound },
    Mutex { event: usize, other: Option<usize>, fact: FactId },
    Invariant { action: ActionId, source: u32, cond: GCond },
}

/// Interference bookkeeping for one fact within one happening.
#[derive(Debug, Clone, Copy, Default)]
struct Own {
    generation: u32,
    /// Event index, or `SHARED` when several events only read the fact.
    who: u32,
    kind: OwnKind,
}

const SHARED: u32 = u32::MAX;

#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
enum OwnKind {
    #[default]
    Pre,
    Add,
    Del,
    /// Read and added by the same event.
    AddPre,
    /// Read and deleted by the same event.
    DelPre,
}

/// Reusable buffers: one per thread that validates.
#[derive(Debug, Default, Clone)]
pub struct Scratch {
    pub(crate) state: Vec<u64>,
    owners: Vec<Own>,
    generation: u32,
    adds: Vec<FactId>,
    dels: Vec<FactId>,
    invariants: Vec<(ActionId, u32)>,
    interference: Vec<u64>,
    pub(crate) events: Vec<Event>,
    pub(crate) keyed: Vec<(f64, u32, Event)>,
}

impl Scratch {
    pub fn new() -> Self {
        Self::default()
    }

    /// Sets the state to `init` over `facts` facts, growing buffers only when too small.
    pub(crate) fn reset(&mut self, init: &[u64], facts: usize) {
        let words = facts.div_ceil(64).max(init.len());
        self.state.clear();
        self.state.extend_from_slice(init);
        self.state.resize(words, 0);
        if self.owners.len() < facts {
            self.owners.resize(facts, Own::default());
        }
        self.invariants.clear();
    }

    /// The current state, one bit per fact, to save at a step boundary.
    pub fn state(&self) -> &[u64] {
        &self.state
    }

    #[inline]
    pub(crate) fn test(state: &[u64], f: FactId) -> bool {
        let i = f.index();
        state.get(i / 64).is_some_and(|w| w & (1 << (i % 64)) != 0)
    }

    pub(crate) fn holds(&self, c: &GCond) -> bool {
        let state = &self.state;
        c.holds(&|f| Self::test(state, f))
    }
}

/// Checks a duration against a constraint with VAL's tolerances.
pub(crate) fn duration_ok(b: &DurationBound, d: f64, tolerance: f64) -> bool {
    match b.op {
        DurationOp::Equal => (d - b.value).abs() < tolerance,
        DurationOp::AtLeast => b.value - d <= tolerance,
        DurationOp::AtMost => d - b.value <= tolerance,
    }
}

pub(crate) fn part(a: &GroundAction, kind: EventKind) -> &Part {
    match (&a.parts, kind) {
        (Parts::Instant(p), _) => p,
        (Parts::Durative { start, .. }, EventKind::Start) => start,
        (Parts::Durative { end, .. }, _) => end,
    }
}

/// Runs one happening. On success the state has moved on.
pub(crate) fn happening(
    actions: &[GroundAction],
    events: &[Event],
    tolerance: f64,
    s: &mut Scratch,
) -> Result<(), Stop> {
    // 1. over-all conditions.
    for e in events {
        if let Parts::Durative { over_all, .. } = &actions[e.action.index()].parts {
            if *over_all == GCond::True {
                continue;
            }
            match e.kind {
                EventKind::Start => s.invariants.push((e.action, e.source)),
                EventKind::End => {
                    if let Some(i) = s.invariants.iter().position(|&(a, src)| a == e.action && src == e.source) {
                        s.invariants.remove(i);
                    }
                }
                EventKind::Instant => {}
            }
        }
    }

    // 2. conditions, all in the state before the happening.
    for (i, e) in events.iter().enumerate() {
        let a = &actions[e.action.index()];
        if let (EventKind::Start, Parts::Durative { duration, .. }) = (e.kind, &a.parts)
            && let Some(b) = duration.iter().find(|b| !duration_ok(b, e.duration, tolerance)) {
                return Err(Stop::Duration { event: i, bound: *b });
            }
        let p = part(a, e.kind);
        let m = &p.masks;
        let holds = if m.conjunctive {
            m.pos.all_in(&s.state) && m.neg.none_in(&s.state)
        } else {
            s.holds(&p.pre)
        };
        if !holds {
            let state = &s.state;
            let failed = p.pre.first_failure(&|f| Scratch::test(state, f)).cloned().unwrap_or(GCond::False);
            return Err(Stop::Precondition { event: i, cond: failed });
        }
    }

    // 3 and 4. interference, and the effects decided in the state before.
    let has_whens = events.iter().any(|e| !part(&actions[e.action.index()], e.kind).eff.whens.is_empty());
    if has_whens {
        effects_in_order(actions, events, s)?;
    } else {
        if events.len() > 1 && masks_interfere(actions, events, s) {
            // The masks say there is a conflict; replay VAL's ordered bookkeeping to name it.
            effects_in_order(actions, events, s)?;
            unreachable!("ordered ownership agrees with the masks");
        }
        for e in events {
            for &(w, b) in part(&actions[e.action.index()], e.kind).masks.dels.0.iter() {
                s.state[w as usize] &= !b;
            }
        }
        for e in events {
            for &(w, b) in part(&actions[e.action.index()], e.kind).masks.adds.0.iter() {
                s.state[w as usize] |= b;
            }
        }
    }

    // 5. over-all conditions in the new state.
    for k in 0..s.invariants.len() {
        let (a, source) = s.invariants[k];
        if let Parts::Durative { over_all, .. } = &actions[a.index()].parts
            && !s.holds(over_all) {
                let state = &s.state;
                let failed = over_all.first_failure(&|f| Scratch::test(state, f)).cloned().unwrap_or(GCond::False);
                return Err(Stop::Invariant { action: a, source, cond: failed });
            }
    }
    Ok(())
}

/// VAL's interference rule, order-free, on masks: a fact conflicts when some event adds or
/// deletes it and two or more events touch (read, add or delete) it — unless every event
/// touching it only adds it, or every one only deletes it. Conditional effects are left to
/// [`effects_in_order`], whose outcome can depend on the order.
fn masks_interfere(actions: &[GroundAction], events: &[Event], s: &mut Scratch) -> bool {
    let words = s.state.len();
    let acc = &mut s.interference;
    acc.clear();
    acc.resize(words * 5, 0);
    let (once, rest) = acc.split_at_mut(words);
    let (twice, rest) = rest.split_at_mut(words);
    let (effect, rest) = rest.split_at_mut(words);
    let (not_pure_add, not_pure_del) = rest.split_at_mut(words);
    for e in events {
        let m = &part(&actions[e.action.index()], e.kind).masks;
        for &(w, b) in m.touch.0.iter() {
            let w = w as usize;
            twice[w] |= once[w] & b;
            once[w] |= b;
        }
        for &(w, b) in m.effect.0.iter() {
            effect[w as usize] |= b;
        }
        for &(w, b) in m.touch_not_pure_add.0.iter() {
            not_pure_add[w as usize] |= b;
        }
        for &(w, b) in m.touch_not_pure_del.0.iter() {
            not_pure_del[w as usize] |= b;
        }
    }
    (0..words).any(|w| effect[w] & twice[w] & not_pure_add[w] & not_pure_del[w] != 0)
}

/// The effects with VAL's ordered ownership bookkeeping, conditional effects decided in the
/// state before: exact, and able to name the conflicting pair.
fn effects_in_order(actions: &[GroundAction], events: &[Event], s: &mut Scratch) -> Result<(), Stop> {
    s.adds.clear();
    s.dels.clear();
    let check = events.len() > 1;
    if check {
        s.generation = s.generation.wrapping_add(1);
        if s.generation == 0 {
            s.owners.iter_mut().for_each(|o| o.generation = 0);
            s.generation = 1;
        }
        for (i, e) in events.iter().enumerate() {
            for &f in &part(&actions[e.action.index()], e.kind).required {
                Ownership(s).require(i as u32, f)?;
            }
        }
    }
    for (i, e) in events.iter().enumerate() {
        let eff = &part(&actions[e.action.index()], e.kind).eff;
        let i = i as u32;
        for &f in &eff.adds {
            if check {
                Ownership(s).add(i, f)?;
            }
            s.adds.push(f);
        }
        for &f in &eff.dels {
            if check {
                Ownership(s).del(i, f)?;
            }
            s.dels.push(f);
        }
        for w in &eff.whens {
            if !s.holds(&w.cond) {
                continue;
            }
            if check {
                let mut cond_facts = Vec::new();
                w.cond.facts(&mut cond_facts);
                for f in cond_facts {
                    Ownership(s).require(i, f)?;
                }
                for &f in &w.adds {
                    Ownership(s).add(i, f)?;
                }
                for &f in &w.dels {
                    Ownership(s).del(i, f)?;
                }
            }
            s.adds.extend_from_slice(&w.adds);
            s.dels.extend_from_slice(&w.dels);
        }
    }
    for k in 0..s.dels.len() {
        let f = s.dels[k].index();
        s.state[f / 64] &= !(1 << (f % 64));
    }
    for k in 0..s.adds.len() {
        let f = s.adds[k].index();
        s.state[f / 64] |= 1 << (f % 64);
    }
    Ok(())
}

/// VAL's ownership rules for simultaneous events (checked against the VAL binary): an
/// event that adds or deletes a fact conflicts with any *other* event that reads, adds or
/// deletes it — except that events which only add it, or only delete it, without reading
/// it, may share it.
struct Ownership<'s>(&'s mut Scratch);

impl Ownership<'_> {
    fn entry(&mut self, f: FactId) -> Option<&mut Own> {
        let generation = self.0.generation;
        let o = &mut self.0.owners[f.index()];
        (o.generation == generation).then_some(o)
    }

    fn set(&mut self, f: FactId, who: u32, kind: OwnKind) {
        let generation = self.0.generation;
        self.0.owners[f.index()] = Own { generation, who, kind };
    }

    fn conflict(who: u32, other: u32, fact: FactId) -> Stop {
        Stop::Mutex { event: who as usize, other: (other != SHARED).then_some(other as usize), fact }
    }

    fn require(&mut self, who: u32, f: FactId) -> Result<(), Stop> {
        match self.entry(f) {
            None => self.set(f, who, OwnKind::Pre),
            Some(o) if o.who == who => {}
            Some(o) if o.kind == OwnKind::Pre => o.who = SHARED,
            Some(o) => return Err(Self::conflict(who, o.who, f)),
        }
        Ok(())
    }

    fn add(&mut self, who: u32, f: FactId) -> Result<(), Stop> {
        match self.entry(f) {
            None => self.set(f, who, OwnKind::Add),
            Some(o) if o.who == who => match o.kind {
                OwnKind::Pre => o.kind = OwnKind::AddPre,
                // VAL fails an event that reads, deletes and then (conditionally) adds a fact.
                OwnKind::DelPre => return Err(Self::conflict(who, who, f)),
                _ => {}
            },
            Some(o) if o.kind == OwnKind::Add => {}
            Some(o) => return Err(Self::conflict(who, o.who, f)),
        }
        Ok(())
    }

    fn del(&mut self, who: u32, f: FactId) -> Result<(), Stop> {
        match self.entry(f) {
            None => self.set(f, who, OwnKind::Del),
            Some(o) if o.who == who => {
                if o.kind == OwnKind::Pre {
                    o.kind = OwnKind::DelPre;
                }
            }
            Some(o) if o.kind == OwnKind::Del => {}
            Some(o) => return Err(Self::conflict(who, o.who, f)),
        }
        Ok(())
    }
}
