//! From the `pddl` crate's AST to the validator's [`Model`]: names resolved, variables
//! numbered, types closed, and every problem collected with its file position — nothing is
//! reported one error at a time.

use std::collections::HashMap;

use pddl::{
    AtomicFormula, ConditionalEffect, DurationConstraint, DurationOperator, DurationValue,
    DurativeActionEffect, DurativeActionGoalDefinition, EffectCondition, GoalDefinition,
    InitElement, Interval, Literal, PreconditionGoalDefinition, PreconditionGoalDefinitions,
    PreferenceGoalDefinition, PreferenceTimedGoalDefinition, PrimitiveEffect,
    SimpleDurationConstraint, StructureDef, TimeSpecifier, TimedEffect, TimedGoalDefinition,
    Type, TypedList,
};
use protocol::Diagnostic;

use crate::error::{FileDiagnostic, LoadError};
use crate::model::*;
use crate::syntax::Source;

/// Collects what is wrong while lowering, so that one pass reports every problem.
struct Lowerer<'a> {
    domain_src: &'a Source,
    problem_src: &'a Source,
    errors: Vec<FileDiagnostic>,
    unsupported: Vec<FileDiagnostic>,
    /// Objects declared with an unknown type: already reported, so not type-checked again.
    badly_typed: Vec<String>,
}

/// Where we are, for positions: which file, and which section of it.
#[derive(Clone, Copy)]
struct At<'s> {
    in_problem: bool,
    section: Option<(&'s str, &'s str)>,
}

impl<'s> At<'s> {
    const DOMAIN: At<'static> = At { in_problem: false, section: None };
    const PROBLEM: At<'static> = At { in_problem: true, section: None };
}

/// The variables in scope: name → id, innermost last.
#[derive(Default)]
struct Scope {
    vars: Vec<(String, VarId)>,
    next: u16,
}

impl Scope {
    fn bind(&mut self, name: &str) -> VarId {
        let id = VarId(self.next);
        self.next += 1;
        self.vars.push((name.to_string(), id));
        id
    }

    fn lookup(&self, name: &str) -> Option<VarId> {
        self.vars.iter().rev().find(|(n, _)| n == name).map(|(_, v)| *v)
    }
}

pub(crate) fn lower(
    domain_src: &Source,
    domain: &pddl::Domain,
    problem_src: &Source,
    problem: &pddl::Problem,
) -> Result<Model, LoadError> {
    let mut l = Lowerer { domain_src, problem_src, errors: Vec::new(), unsupported: Vec::new(), badly_typed: Vec::new() };

    let domain_name = domain.name().to_string();
    if *problem.domain() != domain_name {
        let pos = problem_src.locate(None, problem.domain());
        l.errors.push(l.diag_at(true, pos, format!(
            "the problem is for domain `{}` but the domain file defines `{domain_name}`",
            problem.domain()
        )));
    }

    let types = l.types(domain);
    let mut objects = Objects { names: Vec::new(), types: Vec::new(), by_name: HashMap::new() };
    l.objects(&types, domain.constants(), At::DOMAIN, &mut objects);
    l.objects(&types, problem.objects(), At::PROBLEM, &mut objects);

    let mut predicates = Vec::new();
    let mut pred_by_name = HashMap::new();
    for skel in domain.predicates().iter() {
        let name = skel.name().to_string();
        if pred_by_name.contains_key(&name) {
            l.error(At::DOMAIN, &name, format!("predicate `{name}` is declared twice"));
            continue;
        }
        let params = skel
            .variables()
            .iter()
            .map(|v| l.type_sel(&types, v.type_(), At::DOMAIN))
            .collect();
        pred_by_name.insert(name.clone(), PredId(predicates.len() as u32));
        predicates.push(PredicateDecl { name, params });
    }
    if !domain.functions().is_empty() {
        l.unsupported(At::DOMAIN, ":functions", "numeric fluents (:functions)".into());
    }
    if !domain.constraints().is_empty() {
        l.unsupported(At::DOMAIN, ":constraints", "trajectory constraints (:constraints)".into());
    }

    let mut model = Model {
        domain_name,
        problem_name: problem.name().to_string(),
        types,
        objects,
        predicates,
        pred_by_name,
        schemas: Vec::new(),
        schema_by_name: HashMap::new(),
        init: Vec::new(),
        goal: Cond::True,
    };

    for def in domain.structure().iter() {
        let schema = match def {
            StructureDef::Action(a) => {
                let name = a.symbol().to_string();
                let at = At { in_problem: false, section: Some((":action", leak(&name))) };
                let mut scope = Scope::default();
                let params = l.params(&model, a.parameters(), &mut scope, at);
                let pre = l.pre_gds(&model, a.precondition(), &mut scope, at);
                let eff = match a.effect() {
                    Some(effs) => l.effects(&model, effs, &mut scope, at),
                    None => Eff::NONE,
                };
                Schema { name, params, num_vars: scope.next as usize, body: Body::Instant { pre, eff } }
            }
            StructureDef::DurativeAction(da) => {
                let name = da.symbol().to_string();
                let at = At { in_problem: false, section: Some((":durative-action", leak(&name))) };
                let mut scope = Scope::default();
                let params = l.params(&model, da.parameters(), &mut scope, at);
                let duration = l.duration(da.duration().as_ref(), at);
                let mut conds = [Vec::new(), Vec::new(), Vec::new()];
                if let Some(c) = da.condition() {
                    l.da_gd(&model, c, &mut scope, at, &mut conds);
                }
                let mut effs = [Vec::new(), Vec::new()];
                if let Some(e) = da.effect() {
                    l.da_effect(&model, e, &mut scope, at, &mut effs);
                }
                let [s, e, o] = conds.map(and);
                let [se, ee] = effs.map(Eff::And);
                Schema {
                    name,
                    params,
                    num_vars: scope.next as usize,
                    body: Body::Durative(Durative {
                        duration,
                        at_start: s,
                        at_end: e,
                        over_all: o,
                        start_eff: se,
                        end_eff: ee,
                    }),
                }
            }
            StructureDef::Derived(d) => {
                let _ = d;
                l.unsupported(At::DOMAIN, ":derived", "derived predicates (:derived)".into());
                continue;
            }
        };
        if model.schema_by_name.contains_key(&schema.name) {
            let name = schema.name.clone();
            l.error(At::DOMAIN, &name, format!("action `{name}` is defined twice"));
            continue;
        }
        model.schema_by_name.insert(schema.name.clone(), SchemaId(model.schemas.len() as u32));
        model.schemas.push(schema);
    }

    let init_at = At { in_problem: true, section: Some((":init", "")) };
    for el in problem.init().iter() {
        match el {
            InitElement::Literal(Literal::AtomicFormula(AtomicFormula::Predicate(p))) => {
                let name = p.predicate().to_string();
                let Some(&pred) = model.pred_by_name.get(&name) else {
                    l.error(init_at, &name, format!("undeclared predicate `{name}` in :init"));
                    continue;
                };
                let mut args = Vec::new();
                for v in p.values() {
                    match model.objects.get(v) {
                        Some(o) => args.push(o),
                        None => l.error(init_at, v, format!("unknown object `{}` in :init", &**v)),
                    }
                }
                if args.len() == p.values().len() {
                    l.check_atom_types(&model, pred, &args, init_at, &name);
                    model.init.push((pred, args));
                }
            }
            // Closed world: negative literals and equalities in :init say nothing new.
            InitElement::Literal(_) => {}
            InitElement::At(..) => {
                let pos = problem_src.locate_timed_literal();
                let d = l.diag_at(true, pos, "unsupported: timed initial literals; the validator will not guess a verdict for it".into());
                l.unsupported.push(d);
            }
            InitElement::IsValue(..) | InitElement::IsObject(..) => {
                l.unsupported(init_at, "=", "numeric or object fluents in :init".into());
            }
        }
    }
    let goal_at = At { in_problem: true, section: Some((":goal", "")) };
    let mut scope = Scope::default();
    model.goal = l.pre_gds(&model, problem.goals(), &mut scope, goal_at);
    if problem.metric_spec().is_some() {
        // A metric does not affect validity; VAL prints its value. Nothing to check.
    }
    if !problem.constraints().is_empty() {
        l.unsupported(At::PROBLEM, ":constraints", "trajectory constraints (:constraints)".into());
    }

    if !l.errors.is_empty() {
        let mut all = l.errors;
        all.extend(l.unsupported);
        return Err(LoadError::Invalid { diagnostics: all });
    }
    if !l.unsupported.is_empty() {
        return Err(LoadError::Unsupported { diagnostics: l.unsupported });
    }
    Ok(model)
}

/// Schema names are needed as `'static` section keys only for the lifetime of lowering;
/// the few bytes per action are not worth threading a lifetime through every method.
fn leak(s: &str) -> &'static str {
    Box::leak(s.to_string().into_boxed_str())
}

/// `a place`, `an object`.
fn article(noun: &str) -> String {
    let an = noun.starts_with(['a', 'e', 'i', 'o', 'u']);
    format!("{} {noun}", if an { "an" } else { "a" })
}

/// A variable's name without the `?`.
fn var_name(v: &pddl::Variable) -> &str {
    let name: &pddl::Name = v;
    name
}

fn and(mut parts: Vec<Cond>) -> Cond {
    match parts.len() {
        0 => Cond::True,
        1 => parts.pop().unwrap(),
        _ => Cond::And(parts),
    }
}

impl Lowerer<'_> {
    fn src(&self, in_problem: bool) -> &Source {
        if in_problem { self.problem_src } else { self.domain_src }
    }

    fn diag_at(&self, in_problem: bool, pos: protocol::Position, message: String) -> FileDiagnostic {
        FileDiagnostic { file: self.src(in_problem).path.clone(), diagnostic: Diagnostic::new(pos, message) }
    }

    fn error(&mut self, at: At<'_>, needle: &str, message: String) {
        let pos = self.src(at.in_problem).locate(at.section, needle);
        let d = self.diag_at(at.in_problem, pos, message);
        // One mistake can be met several times (a type shared by two parameters).
        if !self.errors.contains(&d) {
            self.errors.push(d);
        }
    }

    fn unsupported(&mut self, at: At<'_>, needle: &str, feature: String) {
        let pos = self.src(at.in_problem).locate(at.section, needle);
        let d = self.diag_at(
            at.in_problem,
            pos,
            format!("unsupported: {feature}; the validator will not guess a verdict for it"),
        );
        self.unsupported.push(d);
    }

    fn types(&mut self, domain: &pddl::Domain) -> Types {
        let mut names = vec!["object".to_string()];
        let mut by_name = HashMap::from([("object".to_string(), TypeId(0))]);
        let mut parents: Vec<Vec<TypeId>> = vec![Vec::new()];
        let mut intern = |name: &str, names: &mut Vec<String>, parents: &mut Vec<Vec<TypeId>>| {
            *by_name.entry(name.to_string()).or_insert_with(|| {
                names.push(name.to_string());
                parents.push(Vec::new());
                TypeId(names.len() as u16 - 1)
            })
        };
        for typed in domain.types().iter() {
            let t = intern(typed.value(), &mut names, &mut parents);
            let declared: Vec<String> = match typed.type_() {
                Type::Exactly(p) => vec![p.to_string()],
                Type::EitherOf(ps) => ps.iter().map(|p| p.to_string()).collect(),
            };
            for p in declared {
                // A parent named only as a parent is declared implicitly, as PDDL allows.
                let pid = intern(&p, &mut names, &mut parents);
                if pid != t && !parents[t.index()].contains(&pid) {
                    parents[t.index()].push(pid);
                }
            }
        }
        let n = names.len();
        let mut ancestors = vec![Vec::new(); n];
        for (t, anc) in ancestors.iter_mut().enumerate() {
            let mut stack = vec![TypeId(t as u16)];
            while let Some(x) = stack.pop() {
                if anc.contains(&x) {
                    continue;
                }
                anc.push(x);
                stack.extend(parents[x.index()].iter().copied());
            }
            if !anc.contains(&TypeId(0)) {
                anc.push(TypeId(0));
            }
            if anc.len() > 1 && parents[t].iter().any(|p| p.index() == t) {
                unreachable!("self-parents are skipped above");
            }
        }
        for (t, p) in parents.iter().enumerate() {
            if p.iter().any(|&q| ancestors[q.index()].contains(&TypeId(t as u16))) && t != 0 {
                let name = names[t].clone();
                self.error(At::DOMAIN, &name, format!("type `{name}` is its own ancestor"));
            }
        }
        Types { names, by_name, ancestors }
    }

    fn type_sel(&mut self, types: &Types, t: &Type, at: At<'_>) -> Vec<TypeId> {
        let names: Vec<String> = match t {
            Type::Exactly(p) => vec![p.to_string()],
            Type::EitherOf(ps) => ps.iter().map(|p| p.to_string()).collect(),
        };
        let mut ids = Vec::new();
        for n in names {
            match types.get(&n) {
                Some(id) => ids.push(id),
                None => self.error(at, &n, format!("unknown type `{n}`")),
            }
        }
        if ids.is_empty() { vec![TypeId(0)] } else { ids }
    }

    fn objects(
        &mut self,
        types: &Types,
        list: &TypedList<pddl::Name>,
        at: At<'_>,
        objects: &mut Objects,
    ) {
        for typed in list.iter() {
            let name = typed.value().to_string();
            let known = match typed.type_() {
                Type::Exactly(p) => types.get(p).is_some(),
                Type::EitherOf(ps) => ps.iter().all(|p| types.get(p).is_some()),
            };
            if !known {
                self.badly_typed.push(name.clone());
            }
            let sel = self.type_sel(types, typed.type_(), at);
            if sel.len() > 1 {
                self.unsupported(at, &name, format!("object `{name}` declared with (either ...)"));
            }
            let t = sel[0];
            match objects.by_name.get(&name) {
                Some(&o) if objects.types[o.index()] == t => {}
                Some(&o) => {
                    let before = types.name(objects.types[o.index()]).to_string();
                    self.error(at, &name, format!(
                        "object `{name}` is declared as {} but already as {before}",
                        types.name(t)
                    ));
                }
                None => {
                    objects.by_name.insert(name.clone(), ObjectId(objects.names.len() as u32));
                    objects.names.push(name);
                    objects.types.push(t);
                }
            }
        }
    }

    fn params(
        &mut self,
        model: &Model,
        vars: &pddl::TypedVariables,
        scope: &mut Scope,
        at: At<'_>,
    ) -> Vec<Param> {
        vars.iter()
            .map(|v| {
                let name = var_name(v.value()).to_string();
                let types = self.type_sel(&model.types, v.type_(), at);
                scope.bind(&name);
                Param { name, types }
            })
            .collect()
    }

    fn bind_all(
        &mut self,
        model: &Model,
        vars: &pddl::TypedVariables,
        scope: &mut Scope,
        at: At<'_>,
    ) -> Vec<Bound> {
        vars.iter()
            .map(|v| {
                let types = self.type_sel(&model.types, v.type_(), at);
                Bound { var: scope.bind(var_name(v.value())), types }
            })
            .collect()
    }

    fn unbind(scope: &mut Scope, n: usize) {
        let keep = scope.vars.len() - n;
        scope.vars.truncate(keep);
    }

    fn pre_gds(
        &mut self,
        model: &Model,
        gds: &PreconditionGoalDefinitions,
        scope: &mut Scope,
        at: At<'_>,
    ) -> Cond {
        let parts = gds.iter().map(|g| self.pre_gd(model, g, scope, at)).collect();
        and(parts)
    }

    fn pre_gd(
        &mut self,
        model: &Model,
        gd: &PreconditionGoalDefinition,
        scope: &mut Scope,
        at: At<'_>,
    ) -> Cond {
        match gd {
            PreconditionGoalDefinition::Preference(PreferenceGoalDefinition::Goal(g)) => {
                self.gd(model, g, scope, at)
            }
            PreconditionGoalDefinition::Preference(PreferenceGoalDefinition::Preference(_)) => {
                self.unsupported(at, "preference", "preferences".into());
                Cond::True
            }
            PreconditionGoalDefinition::Forall(vars, inner) => {
                let bound = self.bind_all(model, vars, scope, at);
                let body = self.pre_gds(model, inner, scope, at);
                Self::unbind(scope, bound.len());
                Cond::Forall(bound, Box::new(body))
            }
        }
    }

    fn gd(&mut self, model: &Model, gd: &GoalDefinition, scope: &mut Scope, at: At<'_>) -> Cond {
        match gd {
            GoalDefinition::AtomicFormula(af) => self.atomic(model, af, scope, at),
            GoalDefinition::Literal(Literal::AtomicFormula(af)) => self.atomic(model, af, scope, at),
            GoalDefinition::Literal(Literal::NotAtomicFormula(af)) => {
                Cond::Not(Box::new(self.atomic(model, af, scope, at)))
            }
            GoalDefinition::And(gs) => and(gs.iter().map(|g| self.gd(model, g, scope, at)).collect()),
            GoalDefinition::Or(gs) => Cond::Or(gs.iter().map(|g| self.gd(model, g, scope, at)).collect()),
            GoalDefinition::Not(g) => Cond::Not(Box::new(self.gd(model, g, scope, at))),
            GoalDefinition::Imply(a, b) => Cond::Imply(
                Box::new(self.gd(model, a, scope, at)),
                Box::new(self.gd(model, b, scope, at)),
            ),
            GoalDefinition::Exists(vars, g) | GoalDefinition::ForAll(vars, g) => {
                let bound = self.bind_all(model, vars, scope, at);
                let body = Box::new(self.gd(model, g, scope, at));
                Self::unbind(scope, bound.len());
                if matches!(gd, GoalDefinition::Exists(..)) {
                    Cond::Exists(bound, body)
                } else {
                    Cond::Forall(bound, body)
                }
            }
            GoalDefinition::FluentComparison(_) => {
                self.unsupported(at, "<", "numeric comparisons in conditions".into());
                Cond::True
            }
        }
    }

    fn term(&mut self, model: &Model, t: &pddl::Term, scope: &Scope, at: At<'_>) -> Option<Term> {
        match t {
            pddl::Term::Variable(v) => match scope.lookup(var_name(v)) {
                Some(id) => Some(Term::Var(id)),
                None => {
                    let name = format!("?{}", var_name(v));
                    self.error(at, &name, format!("variable `{name}` is not declared"));
                    None
                }
            },
            pddl::Term::Name(n) => match model.objects.get(n) {
                Some(o) => Some(Term::Obj(o)),
                None => {
                    self.error(at, n, format!("unknown constant `{}`", &**n));
                    None
                }
            },
            pddl::Term::Function(_) => {
                self.unsupported(at, "(", "object fluents (function terms)".into());
                None
            }
        }
    }

    fn atomic(
        &mut self,
        model: &Model,
        af: &AtomicFormula<pddl::Term>,
        scope: &Scope,
        at: At<'_>,
    ) -> Cond {
        match af {
            AtomicFormula::Equality(eq) => {
                match (self.term(model, eq.first(), scope, at), self.term(model, eq.second(), scope, at)) {
                    (Some(a), Some(b)) => Cond::Eq(a, b),
                    _ => Cond::True,
                }
            }
            AtomicFormula::Predicate(p) => match self.atom(model, p.predicate(), p.values(), scope, at) {
                Some(a) => Cond::Atom(a),
                None => Cond::True,
            },
        }
    }

    fn atom(
        &mut self,
        model: &Model,
        pred: &pddl::Predicate,
        values: &[pddl::Term],
        scope: &Scope,
        at: At<'_>,
    ) -> Option<Atom> {
        let name = pred.to_string();
        let Some(&id) = model.pred_by_name.get(&name) else {
            self.error(at, &name, format!("undeclared predicate `{name}`"));
            return None;
        };
        let decl = &model.predicates[id.index()];
        if decl.params.len() != values.len() {
            self.error(at, &name, format!(
                "predicate `{name}` takes {} arguments, {} given",
                decl.params.len(),
                values.len()
            ));
            return None;
        }
        let args: Option<Vec<Term>> = values.iter().map(|v| self.term(model, v, scope, at)).collect();
        Some(Atom { pred: id, args: args? })
    }

    fn check_atom_types(&mut self, model: &Model, pred: PredId, args: &[ObjectId], at: At<'_>, name: &str) {
        let decl = &model.predicates[pred.index()];
        if decl.params.len() != args.len() {
            self.error(at, name, format!(
                "predicate `{name}` takes {} arguments, {} given",
                decl.params.len(),
                args.len()
            ));
            return;
        }
        for (o, allowed) in args.iter().zip(&decl.params) {
            let t = model.objects.type_of(*o);
            let oname = model.objects.name(*o).to_string();
            if !model.types.fits(t, allowed) && !self.badly_typed.contains(&oname) {
                self.error(at, &oname, format!(
                    "`{oname}` is {}, but `{name}` wants {} there",
                    article(model.types.name(t)),
                    article(&model.types.describe(allowed))
                ));
            }
        }
    }

    fn effects(&mut self, model: &Model, effs: &pddl::Effects, scope: &mut Scope, at: At<'_>) -> Eff {
        Eff::And(effs.iter().map(|e| self.c_effect(model, e, scope, at)).collect())
    }

    fn c_effect(&mut self, model: &Model, e: &ConditionalEffect, scope: &mut Scope, at: At<'_>) -> Eff {
        match e {
            ConditionalEffect::Effect(p) => self.p_effect(model, p, scope, at),
            ConditionalEffect::Forall(fa) => {
                let bound = self.bind_all(model, &fa.variables, scope, at);
                let body = self.effects(model, &fa.effects, scope, at);
                Self::unbind(scope, bound.len());
                Eff::Forall(bound, Box::new(body))
            }
            ConditionalEffect::When(w) => {
                let cond = self.gd(model, &w.condition, scope, at);
                let body = self.effect_condition(model, &w.effect, scope, at);
                Eff::When(cond, Box::new(body))
            }
        }
    }

    fn effect_condition(&mut self, model: &Model, e: &EffectCondition, scope: &mut Scope, at: At<'_>) -> Eff {
        match e {
            EffectCondition::Single(p) => self.p_effect(model, p, scope, at),
            EffectCondition::All(ps) => Eff::And(ps.iter().map(|p| self.p_effect(model, p, scope, at)).collect()),
        }
    }

    fn p_effect(&mut self, model: &Model, p: &PrimitiveEffect, scope: &mut Scope, at: At<'_>) -> Eff {
        match p {
            PrimitiveEffect::AtomicFormula(AtomicFormula::Predicate(a)) => {
                match self.atom(model, a.predicate(), a.values(), scope, at) {
                    Some(atom) => Eff::Add(atom),
                    None => Eff::NONE,
                }
            }
            PrimitiveEffect::NotAtomicFormula(AtomicFormula::Predicate(a)) => {
                match self.atom(model, a.predicate(), a.values(), scope, at) {
                    Some(atom) => Eff::Del(atom),
                    None => Eff::NONE,
                }
            }
            PrimitiveEffect::AtomicFormula(AtomicFormula::Equality(_))
            | PrimitiveEffect::NotAtomicFormula(AtomicFormula::Equality(_)) => {
                self.error(at, "=", "an equality cannot be an effect".into());
                Eff::NONE
            }
            PrimitiveEffect::AssignNumericFluent(..) | PrimitiveEffect::AssignObjectFluent(..) => {
                self.unsupported(at, "increase", "numeric or object fluent effects".into());
                Eff::NONE
            }
        }
    }

    fn duration(&mut self, d: Option<&DurationConstraint>, at: At<'_>) -> Vec<DurationBound> {
        let simple: Vec<&SimpleDurationConstraint> = match d {
            None => {
                self.error(at, ":duration", "a durative action needs a :duration".into());
                return Vec::new();
            }
            Some(DurationConstraint::Single(s)) => vec![s],
            Some(DurationConstraint::All(all)) => all.iter().collect(),
        };
        let mut bounds = Vec::new();
        for s in simple {
            match s {
                SimpleDurationConstraint::Op(op, DurationValue::Number(n)) => bounds.push(DurationBound {
                    op: match op {
                        DurationOperator::Equal => DurationOp::Equal,
                        DurationOperator::LessThanOrEqual => DurationOp::AtMost,
                        DurationOperator::GreaterOrEqual => DurationOp::AtLeast,
                    },
                    value: **n as f64,
                }),
                SimpleDurationConstraint::Op(_, DurationValue::FluentExpression(_)) => {
                    self.unsupported(at, ":duration", "durations computed from fluents".into())
                }
                SimpleDurationConstraint::At(..) => {
                    self.unsupported(at, ":duration", "timed duration constraints".into())
                }
            }
        }
        bounds
    }

    /// Sorts a durative action's condition into its at-start, at-end and over-all parts.
    fn da_gd(
        &mut self,
        model: &Model,
        c: &DurativeActionGoalDefinition,
        scope: &mut Scope,
        at: At<'_>,
        out: &mut [Vec<Cond>; 3],
    ) {
        match c {
            DurativeActionGoalDefinition::Timed(PreferenceTimedGoalDefinition::Required(t)) => {
                let (slot, g) = match t {
                    TimedGoalDefinition::At(TimeSpecifier::Start, g) => (0, g),
                    TimedGoalDefinition::At(TimeSpecifier::End, g) => (1, g),
                    TimedGoalDefinition::Over(Interval::All, g) => (2, g),
                };
                let cond = self.gd(model, g, scope, at);
                out[slot].push(cond);
            }
            DurativeActionGoalDefinition::Timed(PreferenceTimedGoalDefinition::Preference(..)) => {
                self.unsupported(at, "preference", "preferences".into());
            }
            DurativeActionGoalDefinition::And(cs) => {
                for c in cs {
                    self.da_gd(model, c, scope, at, out);
                }
            }
            DurativeActionGoalDefinition::Forall(vars, inner) => {
                let bound = self.bind_all(model, vars, scope, at);
                let mut parts = [Vec::new(), Vec::new(), Vec::new()];
                self.da_gd(model, inner, scope, at, &mut parts);
                Self::unbind(scope, bound.len());
                for (slot, p) in parts.into_iter().enumerate() {
                    if !p.is_empty() {
                        out[slot].push(Cond::Forall(bound.clone(), Box::new(and(p))));
                    }
                }
            }
        }
    }

    /// Sorts a durative action's effect into its at-start and at-end parts.
    fn da_effect(
        &mut self,
        model: &Model,
        e: &DurativeActionEffect,
        scope: &mut Scope,
        at: At<'_>,
        out: &mut [Vec<Eff>; 2],
    ) {
        match e {
            DurativeActionEffect::Timed(t) => {
                if let Some((slot, eff)) = self.timed_effect(model, t, scope, at) {
                    out[slot].push(eff);
                }
            }
            DurativeActionEffect::All(es) => {
                for e in es {
                    self.da_effect(model, e, scope, at, out);
                }
            }
            DurativeActionEffect::Forall(vars, inner) => {
                let bound = self.bind_all(model, vars, scope, at);
                let mut parts = [Vec::new(), Vec::new()];
                self.da_effect(model, inner, scope, at, &mut parts);
                Self::unbind(scope, bound.len());
                for (slot, p) in parts.into_iter().enumerate() {
                    if !p.is_empty() {
                        out[slot].push(Eff::Forall(bound.clone(), Box::new(Eff::And(p))));
                    }
                }
            }
            DurativeActionEffect::When(cond, t) => {
                let mut cs = [Vec::new(), Vec::new(), Vec::new()];
                self.da_gd(model, cond, scope, at, &mut cs);
                let Some((slot, eff)) = self.timed_effect(model, t, scope, at) else { return };
                let same_time = cs.iter().enumerate().all(|(i, c)| c.is_empty() || i == slot);
                if !same_time {
                    self.unsupported(at, "when", "a conditional effect whose condition and effect are at different times".into());
                    return;
                }
                let [s, e, _] = cs;
                let cond = and(if slot == 0 { s } else { e });
                out[slot].push(Eff::When(cond, Box::new(eff)));
            }
        }
    }

    fn timed_effect(&mut self, model: &Model, t: &TimedEffect, scope: &mut Scope, at: At<'_>) -> Option<(usize, Eff)> {
        match t {
            TimedEffect::Conditional(ts, ec) => {
                let slot = match ts {
                    TimeSpecifier::Start => 0,
                    TimeSpecifier::End => 1,
                };
                Some((slot, self.effect_condition(model, ec, scope, at)))
            }
            TimedEffect::NumericFluent(..) => {
                self.unsupported(at, "increase", "numeric fluent effects".into());
                None
            }
            TimedEffect::ContinuousEffect(..) => {
                self.unsupported(at, "#t", "continuous effects".into());
                None
            }
        }
    }
}
