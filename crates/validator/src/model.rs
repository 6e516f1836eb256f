//! The lifted planning task — a domain bound to a problem — in the validator's own terms.
//!
//! The `pddl` crate's AST mirrors the PDDL 3.1 grammar; this model keeps only what
//! validation needs, with every name resolved to an id, every variable numbered, and
//! everything the validator does not support already rejected (see [`crate::LoadError`]).

use std::collections::HashMap;
use std::fmt;

macro_rules! id_type {
    ($(#[$m:meta])* $name:ident($t:ty)) => {
        $(#[$m])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
        pub struct $name(pub(crate) $t);
        impl $name {
            pub fn index(self) -> usize {
                self.0 as usize
            }
        }
    };
}

id_type!(
    /// A declared type; `object` is always type 0.
    TypeId(u16)
);
id_type!(
    /// A domain constant or problem object.
    ObjectId(u32)
);
id_type!(
    /// A declared predicate.
    PredId(u32)
);
id_type!(
    /// An action schema of the domain.
    SchemaId(u32)
);
id_type!(
    /// A variable of a schema: parameters first, then quantified variables.
    VarId(u16)
);

/// The type hierarchy, with the reflexive-transitive closure precomputed.
#[derive(Debug, Clone)]
pub struct Types {
    pub(crate) names: Vec<String>,
    pub(crate) by_name: HashMap<String, TypeId>,
    /// `ancestors[t]` holds every type `t` is a subtype of, including `t` and `object`.
    pub(crate) ancestors: Vec<Vec<TypeId>>,
}

impl Types {
    pub fn name(&self, t: TypeId) -> &str {
        &self.names[t.index()]
    }

    pub fn get(&self, name: &str) -> Option<TypeId> {
        self.by_name.get(name).copied()
    }

    /// Whether `t` is `of` or one of its subtypes.
    pub fn is_subtype(&self, t: TypeId, of: TypeId) -> bool {
        self.ancestors[t.index()].contains(&of)
    }

    /// Whether `t` fits a parameter declared as `either` of `allowed`.
    pub fn fits(&self, t: TypeId, allowed: &[TypeId]) -> bool {
        allowed.iter().any(|&a| self.is_subtype(t, a))
    }

    pub fn describe(&self, allowed: &[TypeId]) -> String {
        match allowed {
            [one] => self.name(*one).to_string(),
            many => format!(
                "(either {})",
                many.iter().map(|t| self.name(*t)).collect::<Vec<_>>().join(" ")
            ),
        }
    }
}

#[derive(Debug, Clone)]
pub struct Objects {
    pub(crate) names: Vec<String>,
    pub(crate) types: Vec<TypeId>,
    pub(crate) by_name: HashMap<String, ObjectId>,
}

impl Objects {
    /// Adds an object (its name must be new).
    pub(crate) fn push(&mut self, name: &str, t: TypeId) -> ObjectId {
        let id = ObjectId(self.names.len() as u32);
        self.names.push(name.to_string());
        self.types.push(t);
        self.by_name.insert(name.to_string(), id);
        id
    }

    pub fn name(&self, o: ObjectId) -> &str {
        &self.names[o.index()]
    }

    pub fn type_of(&self, o: ObjectId) -> TypeId {
        self.types[o.index()]
    }

    pub fn get(&self, name: &str) -> Option<ObjectId> {
        self.by_name.get(name).copied()
    }

    pub fn len(&self) -> usize {
        self.names.len()
    }

    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    pub fn ids(&self) -> impl Iterator<Item = ObjectId> + '_ {
        (0..self.names.len() as u32).map(ObjectId)
    }
}

#[derive(Debug, Clone)]
pub struct PredicateDecl {
    pub name: String,
    pub params: Vec<Vec<TypeId>>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Term {
    Var(VarId),
    Obj(ObjectId),
}

#[derive(Debug, Clone, PartialEq)]
pub struct Atom {
    pub pred: PredId,
    pub args: Vec<Term>,
}

/// A typed variable introduced by a quantifier.
#[derive(Debug, Clone, PartialEq)]
pub struct Bound {
    pub var: VarId,
    pub types: Vec<TypeId>,
}

/// A goal description (precondition, condition or goal).
#[derive(Debug, Clone, PartialEq)]
pub enum Cond {
    True,
    Atom(Atom),
    Eq(Term, Term),
    Not(Box<Cond>),
    And(Vec<Cond>),
    Or(Vec<Cond>),
    Imply(Box<Cond>, Box<Cond>),
    Exists(Vec<Bound>, Box<Cond>),
    Forall(Vec<Bound>, Box<Cond>),
}

/// An effect, possibly quantified and conditional.
#[derive(Debug, Clone, PartialEq)]
pub enum Eff {
    Add(Atom),
    Del(Atom),
    And(Vec<Eff>),
    Forall(Vec<Bound>, Box<Eff>),
    When(Cond, Box<Eff>),
}

impl Eff {
    pub const NONE: Eff = Eff::And(Vec::new());
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DurationOp {
    Equal,
    AtMost,
    AtLeast,
}

/// One conjunct of a duration constraint: `(= ?duration 1)`, `(<= ?duration 5)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DurationBound {
    pub op: DurationOp,
    pub value: f64,
}

impl fmt::Display for DurationBound {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let op = match self.op {
            DurationOp::Equal => "=",
            DurationOp::AtMost => "<=",
            DurationOp::AtLeast => ">=",
        };
        write!(f, "({op} ?duration {})", self.value)
    }
}

#[derive(Debug, Clone)]
pub struct Durative {
    pub duration: Vec<DurationBound>,
    pub at_start: Cond,
    pub at_end: Cond,
    pub over_all: Cond,
    pub start_eff: Eff,
    pub end_eff: Eff,
}

impl Durative {
    /// The duration when the constraint fixes one (`(= ?duration d)`).
    pub fn fixed_duration(&self) -> Option<f64> {
        self.duration.iter().find(|b| b.op == DurationOp::Equal).map(|b| b.value)
    }
}

#[derive(Debug, Clone)]
pub enum Body {
    Instant { pre: Cond, eff: Eff },
    Durative(Durative),
}

#[derive(Debug, Clone)]
pub struct Param {
    pub name: String,
    pub types: Vec<TypeId>,
}

#[derive(Debug, Clone)]
pub struct Schema {
    pub name: String,
    pub params: Vec<Param>,
    /// Parameters plus every quantified variable.
    pub num_vars: usize,
    pub body: Body,
}

impl Schema {
    pub fn is_durative(&self) -> bool {
        matches!(self.body, Body::Durative(_))
    }
}

/// A domain bound to a problem, names resolved.
#[derive(Debug, Clone)]
pub struct Model {
    pub domain_name: String,
    pub problem_name: String,
    pub types: Types,
    pub objects: Objects,
    pub predicates: Vec<PredicateDecl>,
    pub pred_by_name: HashMap<String, PredId>,
    pub schemas: Vec<Schema>,
    pub schema_by_name: HashMap<String, SchemaId>,
    pub init: Vec<(PredId, Vec<ObjectId>)>,
    pub goal: Cond,
}

impl Model {
    /// The predicates some action's effect adds or deletes (the rest are static).
    pub fn changing_predicates(&self) -> Vec<PredId> {
        let mut out = Vec::new();
        fn walk(e: &Eff, out: &mut Vec<PredId>) {
            match e {
                Eff::Add(a) | Eff::Del(a) => {
                    if !out.contains(&a.pred) {
                        out.push(a.pred)
                    }
                }
                Eff::And(es) => es.iter().for_each(|e| walk(e, out)),
                Eff::Forall(_, e) | Eff::When(_, e) => walk(e, out),
            }
        }
        for s in &self.schemas {
            match &s.body {
                Body::Instant { eff, .. } => walk(eff, &mut out),
                Body::Durative(d) => {
                    walk(&d.start_eff, &mut out);
                    walk(&d.end_eff, &mut out);
                }
            }
        }
        out
    }

    pub fn schema(&self, id: SchemaId) -> &Schema {
        &self.schemas[id.index()]
    }

    pub fn schema_id(&self, name: &str) -> Option<SchemaId> {
        self.schema_by_name.get(name).copied()
    }

    /// Objects of the problem that fit `types`.
    pub fn objects_of<'a>(&'a self, types: &'a [TypeId]) -> impl Iterator<Item = ObjectId> + 'a {
        self.objects.ids().filter(move |&o| self.types.fits(self.objects.type_of(o), types))
    }
}
