//! Grounding: an action schema applied to objects becomes a [`GroundAction`] whose
//! conditions and effects mention only numbered facts.
//!
//! Quantifiers are expanded over the objects of their type, equality is decided on object
//! identity, implication is rewritten, and negation is pushed down to the facts, so that a
//! ground condition is an and/or tree of fact literals that evaluates against a bitset.

use std::collections::HashMap;
use std::fmt::Write as _;

use crate::model::*;

/// A ground fact: a predicate applied to objects.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct FactId(pub(crate) u32);

impl FactId {
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// Interns ground facts. Ids are dense, so a state is a bitset over them.
#[derive(Debug, Clone, Default)]
pub struct Facts {
    keys: Vec<(PredId, Box<[ObjectId]>)>,
    index: HashMap<(PredId, Box<[ObjectId]>), FactId>,
}

impl Facts {
    pub fn intern(&mut self, pred: PredId, args: &[ObjectId]) -> FactId {
        if let Some(&id) = self.index.get(&(pred, args.into())) {
            return id;
        }
        let id = FactId(self.keys.len() as u32);
        self.keys.push((pred, args.into()));
        self.index.insert((pred, args.into()), id);
        id
    }

    pub fn get(&self, pred: PredId, args: &[ObjectId]) -> Option<FactId> {
        self.index.get(&(pred, args.into())).copied()
    }

    /// The predicate and objects of a fact.
    pub fn key(&self, f: FactId) -> (PredId, &[ObjectId]) {
        let (p, args) = &self.keys[f.index()];
        (*p, args)
    }

    pub fn len(&self) -> usize {
        self.keys.len()
    }

    pub fn is_empty(&self) -> bool {
        self.keys.is_empty()
    }

    /// `(inspected b)`
    pub fn show(&self, model: &Model, f: FactId) -> String {
        let (pred, args) = &self.keys[f.index()];
        let mut s = format!("({}", model.predicates[pred.index()].name);
        for a in args.iter() {
            let _ = write!(s, " {}", model.objects.name(*a));
        }
        s.push(')');
        s
    }
}

/// A ground condition in negation normal form.
#[derive(Debug, Clone, PartialEq)]
pub enum GCond {
    True,
    False,
    Lit { fact: FactId, positive: bool },
    And(Vec<GCond>),
    Or(Vec<GCond>),
}

impl GCond {
    /// The literals of the condition's conjunction (a lone literal is one); nothing of a
    /// disjunction, which no one literal of it is required by.
    pub fn literals(&self) -> Vec<(FactId, bool)> {
        fn walk(c: &GCond, out: &mut Vec<(FactId, bool)>) {
            match c {
                GCond::Lit { fact, positive } => out.push((*fact, *positive)),
                GCond::And(cs) => cs.iter().for_each(|c| walk(c, out)),
                _ => {}
            }
        }
        let mut out = Vec::new();
        walk(self, &mut out);
        out
    }

    /// Evaluates against a state given as a bit test.
    #[inline]
    pub fn holds(&self, state: &impl Fn(FactId) -> bool) -> bool {
        match self {
            GCond::True => true,
            GCond::False => false,
            GCond::Lit { fact, positive } => state(*fact) == *positive,
            GCond::And(cs) => cs.iter().all(|c| c.holds(state)),
            GCond::Or(cs) => cs.iter().any(|c| c.holds(state)),
        }
    }

    /// Every fact the condition mentions, whatever the polarity (VAL counts them all as
    /// "required" when it looks for interference between simultaneous actions).
    pub fn facts(&self, out: &mut Vec<FactId>) {
        match self {
            GCond::True | GCond::False => {}
            GCond::Lit { fact, .. } => {
                if !out.contains(fact) {
                    out.push(*fact)
                }
            }
            GCond::And(cs) | GCond::Or(cs) => cs.iter().for_each(|c| c.facts(out)),
        }
    }

    /// The part of the condition that is false in `state`, for a report: the first false
    /// conjunct of a conjunction, or the whole condition otherwise.
    pub fn first_failure(&self, state: &impl Fn(FactId) -> bool) -> Option<&GCond> {
        match self {
            GCond::And(cs) => cs.iter().find_map(|c| c.first_failure(state)),
            c if !c.holds(state) => Some(c),
            _ => None,
        }
    }

    pub fn show(&self, facts: &Facts, model: &Model) -> String {
        match self {
            GCond::True => "(and)".into(),
            // What grounding decided: an equality test, or a quantifier over no objects.
            GCond::False => "false (an equality test or a quantifier over no objects)".into(),
            GCond::Lit { fact, positive: true } => facts.show(model, *fact),
            GCond::Lit { fact, positive: false } => format!("(not {})", facts.show(model, *fact)),
            GCond::And(cs) | GCond::Or(cs) => {
                let op = if matches!(self, GCond::And(_)) { "and" } else { "or" };
                let inner: Vec<String> = cs.iter().map(|c| c.show(facts, model)).collect();
                format!("({op} {})", inner.join(" "))
            }
        }
    }

    fn and(parts: Vec<GCond>) -> GCond {
        let mut flat = Vec::new();
        for p in parts {
            match p {
                GCond::True => {}
                GCond::False => return GCond::False,
                GCond::And(inner) => flat.extend(inner),
                other => flat.push(other),
            }
        }
        match flat.len() {
            0 => GCond::True,
            1 => flat.pop().unwrap(),
            _ => GCond::And(flat),
        }
    }

    fn or(parts: Vec<GCond>) -> GCond {
        let mut flat = Vec::new();
        for p in parts {
            match p {
                GCond::False => {}
                GCond::True => return GCond::True,
                GCond::Or(inner) => flat.extend(inner),
                other => flat.push(other),
            }
        }
        match flat.len() {
            0 => GCond::False,
            1 => flat.pop().unwrap(),
            _ => GCond::Or(flat),
        }
    }
}

/// One conditional effect: when `cond` holds in the state before the happening, the adds
/// and deletes apply.
#[derive(Debug, Clone, PartialEq)]
pub struct GWhen {
    pub cond: GCond,
    pub adds: Vec<FactId>,
    pub dels: Vec<FactId>,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct GEff {
    pub adds: Vec<FactId>,
    pub dels: Vec<FactId>,
    pub whens: Vec<GWhen>,
}

/// What happens at one instant of an action: its condition there, and its effect.
#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    pub pre: GCond,
    pub eff: GEff,
    /// Facts the condition mentions, for interference checks.
    pub required: Vec<FactId>,
    /// The same, as bit masks for the hot loop.
    pub masks: PartMasks,
}

/// A set of facts as `(word, bits)` pairs, sorted by word: states are bitsets of 64-bit
/// words, and a part of an action touches only a few of them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Mask(pub(crate) Box<[(u32, u64)]>);

impl Mask {
    pub fn from_facts(facts: impl IntoIterator<Item = FactId>) -> Mask {
        let mut words: Vec<(u32, u64)> = Vec::new();
        for f in facts {
            let (w, bit) = ((f.index() / 64) as u32, 1u64 << (f.index() % 64));
            match words.iter_mut().find(|(x, _)| *x == w) {
                Some((_, bits)) => *bits |= bit,
                None => words.push((w, bit)),
            }
        }
        words.sort_unstable_by_key(|&(w, _)| w);
        Mask(words.into_boxed_slice())
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Every fact of the mask is set in `state`.
    #[inline]
    pub fn all_in(&self, state: &[u64]) -> bool {
        self.0.iter().all(|&(w, b)| state[w as usize] & b == b)
    }

    /// No fact of the mask is set in `state`.
    #[inline]
    pub fn none_in(&self, state: &[u64]) -> bool {
        self.0.iter().all(|&(w, b)| state[w as usize] & b == 0)
    }
}

/// A part's condition and effect as masks. `conjunctive` says `pos`/`neg` are the whole
/// condition; otherwise the tree in [`Part::pre`] must be evaluated.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PartMasks {
    pub conjunctive: bool,
    pub pos: Mask,
    pub neg: Mask,
    pub adds: Mask,
    pub dels: Mask,
    /// Facts read, added or deleted.
    pub touch: Mask,
    /// Facts added or deleted.
    pub effect: Mask,
    /// Touched facts this part does not *only* add (read, deleted, or both added and deleted).
    pub touch_not_pure_add: Mask,
    /// Touched facts this part does not *only* delete.
    pub touch_not_pure_del: Mask,
}

impl PartMasks {
    fn new(pre: &GCond, required: &[FactId], eff: &GEff) -> PartMasks {
        let lits: Option<Vec<(FactId, bool)>> = match pre {
            GCond::True => Some(Vec::new()),
            GCond::Lit { fact, positive } => Some(vec![(*fact, *positive)]),
            GCond::And(cs) => cs
                .iter()
                .map(|c| match c {
                    GCond::Lit { fact, positive } => Some((*fact, *positive)),
                    _ => None,
                })
                .collect(),
            _ => None,
        };
        let mut touch: Vec<FactId> = required.to_vec();
        touch.extend(eff.adds.iter().chain(&eff.dels));
        touch.sort_unstable();
        touch.dedup();
        let reads = |f: &FactId| required.contains(f);
        let pure_add = |f: &FactId| eff.adds.contains(f) && !reads(f) && !eff.dels.contains(f);
        let pure_del = |f: &FactId| eff.dels.contains(f) && !reads(f) && !eff.adds.contains(f);
        PartMasks {
            conjunctive: lits.is_some(),
            pos: Mask::from_facts(lits.iter().flatten().filter(|l| l.1).map(|l| l.0)),
            neg: Mask::from_facts(lits.iter().flatten().filter(|l| !l.1).map(|l| l.0)),
            adds: Mask::from_facts(eff.adds.iter().copied()),
            dels: Mask::from_facts(eff.dels.iter().copied()),
            touch: Mask::from_facts(touch.iter().copied()),
            effect: Mask::from_facts(eff.adds.iter().chain(&eff.dels).copied()),
            touch_not_pure_add: Mask::from_facts(touch.iter().copied().filter(|f| !pure_add(f))),
            touch_not_pure_del: Mask::from_facts(touch.iter().copied().filter(|f| !pure_del(f))),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum Parts {
    Instant(Part),
    Durative { duration: Vec<DurationBound>, start: Part, end: Part, over_all: GCond },
}

#[derive(Debug, Clone, PartialEq)]
pub struct GroundAction {
    pub schema: SchemaId,
    pub args: Vec<ObjectId>,
    pub parts: Parts,
    /// See [`GroundAction::step_duration`]; computed once.
    step_duration: f64,
}

impl GroundAction {
    /// `(sendto-robot red_robot a)`
    pub fn show(&self, model: &Model) -> String {
        let mut s = format!("({}", model.schema(self.schema).name);
        for a in &self.args {
            let _ = write!(s, " {}", model.objects.name(*a));
        }
        s.push(')');
        s
    }

    /// The duration a step plan gives this action: the fixed one, else the least allowed,
    /// else the most allowed; 0 for instantaneous actions.
    #[inline]
    pub fn step_duration(&self) -> f64 {
        self.step_duration
    }

    fn compute_step_duration(parts: &Parts) -> f64 {
        match parts {
            Parts::Durative { duration, .. } => {
                let find = |op| duration.iter().find(|b| b.op == op).map(|b| b.value);
                find(DurationOp::Equal)
                    .or(find(DurationOp::AtLeast))
                    .or(find(DurationOp::AtMost))
                    .unwrap_or(0.0)
            }
            Parts::Instant(_) => 0.0,
        }
    }

    /// The duration fixed by `(= ?duration d)`, if the action is durative and has one.
    pub fn fixed_duration(&self) -> Option<f64> {
        match &self.parts {
            Parts::Durative { duration, .. } => {
                duration.iter().find(|b| b.op == DurationOp::Equal).map(|b| b.value)
            }
            Parts::Instant(_) => None,
        }
    }
}

/// Grounds conditions and effects of one schema under one binding of its variables.
pub(crate) struct Grounder<'m> {
    pub model: &'m Model,
    pub facts: &'m mut Facts,
    env: Vec<Option<ObjectId>>,
}

impl<'m> Grounder<'m> {
    pub fn new(model: &'m Model, facts: &'m mut Facts, num_vars: usize, args: &[ObjectId]) -> Self {
        let mut env = vec![None; num_vars.max(args.len())];
        for (slot, a) in env.iter_mut().zip(args) {
            *slot = Some(*a);
        }
        Grounder { model, facts, env }
    }

    fn obj(&self, t: Term) -> ObjectId {
        match t {
            Term::Obj(o) => o,
            Term::Var(v) => self.env[v.index()].expect("variables are bound before use"),
        }
    }

    fn fact(&mut self, a: &Atom) -> FactId {
        let args: Vec<ObjectId> = a.args.iter().map(|t| self.obj(*t)).collect();
        self.facts.intern(a.pred, &args)
    }

    pub fn cond(&mut self, c: &Cond, positive: bool) -> GCond {
        match c {
            Cond::True => if positive { GCond::True } else { GCond::False },
            Cond::Atom(a) => GCond::Lit { fact: self.fact(a), positive },
            Cond::Eq(a, b) => {
                if (self.obj(*a) == self.obj(*b)) == positive { GCond::True } else { GCond::False }
            }
            Cond::Not(inner) => self.cond(inner, !positive),
            Cond::And(cs) => {
                let parts = cs.iter().map(|c| self.cond(c, positive)).collect();
                if positive { GCond::and(parts) } else { GCond::or(parts) }
            }
            Cond::Or(cs) => {
                let parts = cs.iter().map(|c| self.cond(c, positive)).collect();
                if positive { GCond::or(parts) } else { GCond::and(parts) }
            }
            Cond::Imply(a, b) => {
                // a → b  ≡  ¬a ∨ b
                let parts = vec![self.cond(a, !positive), self.cond(b, positive)];
                if positive { GCond::or(parts) } else { GCond::and(parts) }
            }
            Cond::Exists(bound, body) | Cond::Forall(bound, body) => {
                let mut parts = Vec::new();
                self.each_binding(bound, &mut |g| parts.push(g.cond(body, positive)));
                let conj = matches!(c, Cond::Forall(..)) == positive;
                if conj { GCond::and(parts) } else { GCond::or(parts) }
            }
        }
    }

    /// Calls `f` once per assignment of objects to the quantified variables.
    fn each_binding(&mut self, bound: &[Bound], f: &mut dyn FnMut(&mut Self)) {
        let Some((first, rest)) = bound.split_first() else {
            f(self);
            return;
        };
        let candidates: Vec<ObjectId> = self.model.objects_of(&first.types).collect();
        for o in candidates {
            self.env[first.var.index()] = Some(o);
            self.each_binding(rest, f);
        }
        self.env[first.var.index()] = None;
    }

    pub fn eff(&mut self, e: &Eff, out: &mut GEff) {
        match e {
            Eff::Add(a) => {
                let f = self.fact(a);
                out.adds.push(f);
            }
            Eff::Del(a) => {
                let f = self.fact(a);
                out.dels.push(f);
            }
            Eff::And(es) => es.iter().for_each(|e| self.eff(e, out)),
            Eff::Forall(bound, body) => self.each_binding(bound, &mut |g| g.eff(body, out)),
            Eff::When(cond, body) => {
                let cond = self.cond(cond, true);
                let mut inner = GEff::default();
                self.eff(body, &mut inner);
                match cond {
                    GCond::False => {}
                    GCond::True => {
                        out.adds.extend(inner.adds);
                        out.dels.extend(inner.dels);
                    }
                    cond => out.whens.push(GWhen { cond, adds: inner.adds, dels: inner.dels }),
                }
                out.whens.extend(inner.whens);
            }
        }
    }

    pub fn part(&mut self, pre: &Cond, eff: &Eff) -> Part {
        let pre = self.cond(pre, true);
        let mut geff = GEff::default();
        self.eff(eff, &mut geff);
        let mut required = Vec::new();
        pre.facts(&mut required);
        let masks = PartMasks::new(&pre, &required, &geff);
        Part { pre, eff: geff, required, masks }
    }
}

/// Grounds `schema` on `args` (already checked for arity and types).
pub(crate) fn ground_action(
    model: &Model,
    facts: &mut Facts,
    schema_id: SchemaId,
    args: &[ObjectId],
) -> GroundAction {
    let schema = model.schema(schema_id);
    let mut g = Grounder::new(model, facts, schema.num_vars, args);
    let parts = match &schema.body {
        Body::Instant { pre, eff } => Parts::Instant(g.part(pre, eff)),
        Body::Durative(d) => Parts::Durative {
            duration: d.duration.clone(),
            start: g.part(&d.at_start, &d.start_eff),
            end: g.part(&d.at_end, &d.end_eff),
            over_all: g.cond(&d.over_all, true),
        },
    };
    let step_duration = GroundAction::compute_step_duration(&parts);
    GroundAction { schema: schema_id, args: args.to_vec(), parts, step_duration }
}
