//! # mission
//!
//! A mission binds a dialogue's vocabulary to a PDDL domain and problem: which abbreviation
//! stands for which action schemas (`ST` = send-to, the argument's type picking the schema),
//! which short names stand for which objects (`rr` = `red_robot`), and which names are
//! wildcards (`m` = some medical crew). It also names the degraded specifications used to
//! evaluate robustness (the paper's PDDL-1 and PDDL-2).
//!
//! A mission lives in a directory holding `mission.toml` and the PDDL files it names; the
//! format is documented in the README. The vocabulary is always resolved against the
//! mission's full domain and problem; a condition only changes what the prior validates with.

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};

use indexmap::IndexMap;
use protocol::{Diagnostic, Position, Predicate};
use serde::Deserialize;
use toml::Spanned;
use validator::{ActionCall, LoadError, Task};

/// The file inside a mission directory.
pub const MISSION_FILE: &str = "mission.toml";

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MissionFile {
    name: Spanned<String>,
    #[serde(default)]
    description: String,
    domain: Spanned<String>,
    problem: Spanned<String>,
    #[serde(default)]
    conditions: IndexMap<String, ConditionFile>,
    #[serde(default)]
    predicates: IndexMap<String, PredicateFile>,
    #[serde(default)]
    objects: IndexMap<String, Spanned<String>>,
    #[serde(default)]
    wildcards: IndexMap<String, Spanned<String>>,
    #[serde(default)]
    vocabulary: VocabularyFile,
    /// Sections other crates read (the simulator's world, say) are kept as raw TOML.
    #[serde(default)]
    world: Option<toml::Value>,
}

/// `[vocabulary]`: the team's words for each object alias, wildcard and predicate.
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct VocabularyFile {
    #[serde(default)]
    objects: IndexMap<String, Spanned<Vec<Spanned<String>>>>,
    #[serde(default)]
    wildcards: IndexMap<String, Spanned<Vec<Spanned<String>>>>,
    #[serde(default)]
    predicates: IndexMap<String, Spanned<Vec<Spanned<String>>>>,
}

/// The words a team uses for the mission's vocabulary, from `mission.toml`'s `[vocabulary]`:
/// for each object alias (`rr`: "red robot", "the red one"), wildcard (`m`: "medics", "a
/// medical crew") and predicate abbreviation (`ST`: "inspect", "send", "fix"), its phrases in
/// file order. The alias itself is always one of its words. What a chat tagger matches a
/// line's words against; no English beyond it is the mission's.
#[derive(Debug, Clone, Default)]
pub struct Vocabulary {
    pub objects: Vec<(String, Vec<String>)>,
    pub wildcards: Vec<(String, Vec<String>)>,
    pub predicates: Vec<(String, Vec<String>)>,
}

impl Vocabulary {
    pub fn is_empty(&self) -> bool {
        self.objects.is_empty() && self.wildcards.is_empty() && self.predicates.is_empty()
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ConditionFile {
    #[serde(default)]
    description: String,
    domain: Option<Spanned<String>>,
    problem: Option<Spanned<String>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct PredicateFile {
    #[serde(default)]
    description: String,
    schemas: Vec<Spanned<String>>,
}

/// Why a mission could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum MissionError {
    // The reason is part of the message, not a `source`: a chain printed whole (`{:#}`) would
    // say it twice.
    #[error("cannot read {path}: {reason}")]
    Io { path: String, reason: std::io::Error },
    /// Every problem found in `mission.toml`, with its position.
    #[error("{}", .diagnostics.iter().map(|d| d.in_file(.path)).collect::<Vec<_>>().join("\n"))]
    Invalid { path: String, diagnostics: Vec<Diagnostic> },
    /// A PDDL file of the mission (for the named condition) does not load.
    #[error("condition {condition}: {reason}")]
    Task { condition: String, reason: LoadError },
}

/// An abbreviation and the schemas it can stand for.
#[derive(Debug, Clone)]
pub struct Abbreviation {
    pub name: String,
    pub description: String,
    pub schemas: Vec<String>,
}

/// A degraded specification: the full mission with its domain or problem replaced.
#[derive(Debug, Clone)]
pub struct Condition {
    pub name: String,
    pub description: String,
    pub task: Task,
    /// Whether the mission's domain was kept or replaced.
    pub domain: Part,
    /// Whether the mission's problem was kept or replaced.
    pub problem: Part,
}

/// What a degraded specification did with one of the mission's two files. A replaced problem
/// may lack objects and facts; a replaced domain may lack the very rules that order a plan
/// (the paper's PDDL-2 has no inspect-before-enter).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Part {
    Kept,
    Replaced,
}

/// Why a dialogue predicate does not fit the mission.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ResolveError {
    #[error("unknown predicate {name}: the mission knows {known}")]
    UnknownPredicate { name: String, known: String },
    #[error("unknown object {name} in {predicate}")]
    UnknownObject { name: String, predicate: String },
    #[error("{predicate} fits no schema of {abbreviation}: {why}")]
    NoSchema { predicate: String, abbreviation: String, why: String },
    #[error("{predicate} is ambiguous: it fits {schemas}")]
    Ambiguous { predicate: String, schemas: String },
}

/// A loaded mission.
#[derive(Debug, Clone)]
pub struct Mission {
    name: String,
    description: String,
    dir: PathBuf,
    task: Task,
    conditions: Vec<Condition>,
    abbreviations: Vec<Abbreviation>,
    /// Lowercased alias → PDDL object.
    aliases: HashMap<String, String>,
    /// PDDL object → the first alias listed for it.
    preferred: HashMap<String, String>,
    /// Lowercased wildcard → PDDL type.
    wildcards: HashMap<String, String>,
    vocabulary: Vocabulary,
    world: Option<toml::Value>,
}

/// Which alias a dialogue uses for each object, so that plans print in its own words.
#[derive(Debug, Clone, Default)]
pub struct AliasUse {
    used: HashMap<String, String>,
}

impl AliasUse {
    pub fn alias_for(&self, object: &str) -> Option<&str> {
        self.used.get(object).map(String::as_str)
    }
}

impl Mission {
    /// Loads `dir/mission.toml` and every PDDL file it names, reporting every problem found.
    pub fn load(dir: impl AsRef<Path>) -> Result<Mission, MissionError> {
        let dir = dir.as_ref().to_path_buf();
        let path = dir.join(MISSION_FILE);
        let shown = path.display().to_string();
        let text = std::fs::read_to_string(&path)
            .map_err(|reason| MissionError::Io { path: shown.clone(), reason })?;
        let file: MissionFile = toml::from_str(&text).map_err(|e| MissionError::Invalid {
            path: shown.clone(),
            diagnostics: vec![Diagnostic::new(
                e.span().map_or(Position::START, |s| Position::of_offset(&text, s.start)),
                e.message().trim().to_string(),
            )],
        })?;
        let mut diags = Vec::new();
        let at = |s: &std::ops::Range<usize>| Position::of_offset(&text, s.start);
        // The name is the mission's key on the bus (`huddle/<name>/…`) unless told otherwise.
        if let Err(e) = protocol::keys::MissionName::new(file.name.get_ref()) {
            diags.push(Diagnostic::new(at(&file.name.span()), format!("name: {e}")));
        }

        let load_task = |domain: &Spanned<String>, problem: &Spanned<String>, condition: &str| {
            Task::load(dir.join(domain.get_ref()), dir.join(problem.get_ref()))
                .map_err(|reason| MissionError::Task { condition: condition.to_string(), reason })
        };
        let task = load_task(&file.domain, &file.problem, "pddl")?;
        let mut conditions = Vec::new();
        for (name, c) in &file.conditions {
            let domain = c.domain.as_ref().unwrap_or(&file.domain);
            let problem = c.problem.as_ref().unwrap_or(&file.problem);
            conditions.push(Condition {
                name: name.clone(),
                description: c.description.clone(),
                task: load_task(domain, problem, name)?,
                domain: if c.domain.is_some() { Part::Replaced } else { Part::Kept },
                problem: if c.problem.is_some() { Part::Replaced } else { Part::Kept },
            });
        }
        let model = task.model();

        let mut abbreviations = Vec::new();
        for (name, p) in &file.predicates {
            let mut schemas = Vec::new();
            for s in &p.schemas {
                let lower = s.get_ref().to_ascii_lowercase();
                if model.schema_id(&lower).is_none() {
                    let known: Vec<&str> = model.schemas.iter().map(|s| s.name.as_str()).collect();
                    diags.push(Diagnostic::new(
                        at(&s.span()),
                        format!("predicates.{name}: the domain has no action `{lower}` (it has {})", known.join(", ")),
                    ));
                }
                schemas.push(lower);
            }
            abbreviations.push(Abbreviation { name: name.clone(), description: p.description.clone(), schemas });
        }

        let mut aliases = HashMap::new();
        let mut preferred = HashMap::new();
        for (alias, object) in &file.objects {
            let lower_obj = object.get_ref().to_ascii_lowercase();
            if model.objects.get(&lower_obj).is_none() {
                diags.push(Diagnostic::new(
                    at(&object.span()),
                    format!("objects.{alias}: the problem has no object `{lower_obj}`"),
                ));
            }
            if let Some(prev) = aliases.insert(alias.to_ascii_lowercase(), lower_obj.clone()) {
                diags.push(Diagnostic::new(
                    at(&object.span()),
                    format!("objects.{alias}: another alias already spells `{alias}` (for `{prev}`); aliases are case-insensitive"),
                ));
            }
            preferred.entry(lower_obj).or_insert_with(|| alias.clone());
        }
        let mut wildcards = HashMap::new();
        for (w, ty) in &file.wildcards {
            let lower_ty = ty.get_ref().to_ascii_lowercase();
            if model.types.get(&lower_ty).is_none() {
                diags.push(Diagnostic::new(
                    at(&ty.span()),
                    format!("wildcards.{w}: the domain has no type `{lower_ty}`"),
                ));
            }
            if aliases.contains_key(&w.to_ascii_lowercase()) {
                diags.push(Diagnostic::new(
                    at(&ty.span()),
                    format!("wildcards.{w}: `{w}` is also an object alias"),
                ));
            }
            wildcards.insert(w.to_ascii_lowercase(), lower_ty);
        }
        let vocabulary = {
            // One phrase, one meaning: "the red one" cannot be both robots, nor a verb.
            let mut claimed: HashMap<String, String> = HashMap::new();
            let mut section = |kind: &str, entries: &IndexMap<String, Spanned<Vec<Spanned<String>>>>, known: &dyn Fn(&str) -> Option<String>| {
                let mut out = Vec::new();
                for (key, phrases) in entries {
                    let Some(canonical) = known(key) else {
                        diags.push(Diagnostic::new(at(&phrases.span()), format!("vocabulary.{kind}.{key}: not one of the mission's {kind}")));
                        continue;
                    };
                    let mut words = Vec::new();
                    for phrase in phrases.get_ref() {
                        let text = phrase.get_ref().split_whitespace().collect::<Vec<_>>().join(" ");
                        if text.is_empty() {
                            diags.push(Diagnostic::new(at(&phrase.span()), format!("vocabulary.{kind}.{key}: an empty phrase")));
                            continue;
                        }
                        let owner = format!("{kind}.{canonical}");
                        match claimed.get(&text.to_lowercase()) {
                            Some(other) if *other != owner => diags.push(Diagnostic::new(
                                at(&phrase.span()),
                                format!("vocabulary.{kind}.{key}: \"{text}\" already means vocabulary.{other}"),
                            )),
                            _ => {
                                claimed.insert(text.to_lowercase(), owner);
                                words.push(text);
                            }
                        }
                    }
                    out.push((canonical, words));
                }
                out
            };
            let object_keys: HashMap<String, String> = file.objects.keys().map(|k| (k.to_ascii_lowercase(), k.clone())).collect();
            let wildcard_keys: HashMap<String, String> = file.wildcards.keys().map(|k| (k.to_ascii_lowercase(), k.clone())).collect();
            let predicate_keys: HashMap<String, String> = file.predicates.keys().map(|k| (k.to_ascii_lowercase(), k.clone())).collect();
            Vocabulary {
                objects: section("objects", &file.vocabulary.objects, &|k| object_keys.get(&k.to_ascii_lowercase()).cloned()),
                wildcards: section("wildcards", &file.vocabulary.wildcards, &|k| wildcard_keys.get(&k.to_ascii_lowercase()).cloned()),
                predicates: section("predicates", &file.vocabulary.predicates, &|k| predicate_keys.get(&k.to_ascii_lowercase()).cloned()),
            }
        };
        if !diags.is_empty() {
            return Err(MissionError::Invalid { path: shown, diagnostics: diags });
        }
        Ok(Mission {
            name: file.name.into_inner(),
            description: file.description,
            dir,
            task,
            conditions,
            abbreviations,
            aliases,
            preferred,
            wildcards,
            vocabulary,
            world: file.world,
        })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn description(&self) -> &str {
        &self.description
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// The full specification.
    pub fn task(&self) -> &Task {
        &self.task
    }

    pub fn conditions(&self) -> &[Condition] {
        &self.conditions
    }

    /// The task a named condition validates with (`pddl` is the full specification).
    pub fn condition(&self, name: &str) -> Option<&Task> {
        if name.eq_ignore_ascii_case("pddl") {
            return Some(&self.task);
        }
        self.degraded(name).map(|c| &c.task)
    }

    /// The degraded specification of that name.
    pub fn degraded(&self, name: &str) -> Option<&Condition> {
        self.conditions.iter().find(|c| c.name.eq_ignore_ascii_case(name))
    }

    pub fn abbreviations(&self) -> &[Abbreviation] {
        &self.abbreviations
    }

    /// The team's words for the vocabulary (`[vocabulary]`; empty if the mission has none).
    pub fn vocabulary(&self) -> &Vocabulary {
        &self.vocabulary
    }

    /// The raw `[world]` section, for the simulator.
    pub fn world(&self) -> Option<&toml::Value> {
        self.world.as_ref()
    }

    /// The name the mission prints for a PDDL object: its first alias, else its own name.
    pub fn alias(&self, object: &str) -> String {
        self.preferred.get(object).cloned().unwrap_or_else(|| object.to_string())
    }

    /// The wildcards and the PDDL type each ranges over.
    pub fn wildcards(&self) -> impl Iterator<Item = (&str, &str)> {
        self.wildcards.iter().map(|(w, t)| (w.as_str(), t.as_str()))
    }

    /// Whether `name` is a wildcard (`r`, `m`).
    pub fn is_wildcard(&self, name: &str) -> bool {
        self.wildcards.contains_key(&name.to_ascii_lowercase())
    }

    /// The PDDL objects an argument name can stand for: one for an alias or object name,
    /// every object of the type for a wildcard.
    fn objects_for(&self, arg: &str) -> Option<Vec<String>> {
        let lower = arg.to_ascii_lowercase();
        let model = self.task.model();
        if let Some(ty) = self.wildcards.get(&lower) {
            let t = model.types.get(ty)?;
            return Some(model.objects_of(&[t]).map(|o| model.objects.name(o).to_string()).collect());
        }
        if let Some(o) = self.aliases.get(&lower) {
            return Some(vec![o.clone()]);
        }
        model.objects.get(&lower).map(|o| vec![model.objects.name(o).to_string()])
    }

    /// The PDDL actions a dialogue predicate can stand for: exactly one for a concrete
    /// mention, one per grounding for a wildcard mention (`ST(m,B)`: each medical crew).
    /// A predicate may also be written with the PDDL names themselves.
    pub fn resolve(&self, p: &Predicate) -> Result<Vec<ActionCall>, ResolveError> {
        let model = self.task.model();
        let lower = p.name().to_ascii_lowercase();
        let schemas: Vec<String> = match self.abbreviations.iter().find(|a| a.name.eq_ignore_ascii_case(&lower)) {
            Some(a) => a.schemas.clone(),
            None if model.schema_id(&lower).is_some() => vec![lower.clone()],
            None => {
                let mut known: Vec<String> = self.abbreviations.iter().map(|a| a.name.clone()).collect();
                known.extend(model.schemas.iter().map(|s| s.name.clone()));
                return Err(ResolveError::UnknownPredicate { name: p.name().to_string(), known: known.join(", ") });
            }
        };
        // Every combination of the arguments' candidate objects.
        let mut combos: Vec<Vec<String>> = vec![Vec::new()];
        for arg in p.args() {
            let objs = self.objects_for(arg).ok_or_else(|| ResolveError::UnknownObject {
                name: arg.clone(),
                predicate: p.to_string(),
            })?;
            combos = combos
                .into_iter()
                .flat_map(|c| objs.iter().map(move |o| [c.clone(), vec![o.clone()]].concat()))
                .collect();
        }
        let mut out = Vec::new();
        let mut why = String::new();
        for args in combos {
            let fitting: Vec<&String> = schemas.iter().filter(|s| self.fits(s, &args)).collect();
            match fitting.as_slice() {
                [one] => out.push(ActionCall::new(one, &args)),
                [] => {
                    if why.is_empty() {
                        why = self.why_not(&schemas, &args);
                    }
                }
                many => {
                    return Err(ResolveError::Ambiguous {
                        predicate: p.to_string(),
                        schemas: many.iter().map(|s| s.as_str()).collect::<Vec<_>>().join(", "),
                    });
                }
            }
        }
        if out.is_empty() {
            return Err(ResolveError::NoSchema { predicate: p.to_string(), abbreviation: p.name().to_string(), why });
        }
        Ok(out)
    }

    fn fits(&self, schema: &str, args: &[String]) -> bool {
        let model = self.task.model();
        let Some(id) = model.schema_id(schema) else { return false };
        let s = model.schema(id);
        s.params.len() == args.len()
            && s.params.iter().zip(args).all(|(p, a)| {
                model.objects.get(a).is_some_and(|o| model.types.fits(model.objects.type_of(o), &p.types))
            })
    }

    fn why_not(&self, schemas: &[String], args: &[String]) -> String {
        let model = self.task.model();
        let types: Vec<String> = args
            .iter()
            .map(|a| model.objects.get(a).map_or("?".into(), |o| model.types.name(model.objects.type_of(o)).to_string()))
            .collect();
        let sigs: Vec<String> = schemas
            .iter()
            .filter_map(|s| model.schema_id(s))
            .map(|id| {
                let s = model.schema(id);
                format!("{}({})", s.name, s.params.iter().map(|p| model.types.describe(&p.types)).collect::<Vec<_>>().join(", "))
            })
            .collect();
        format!("its arguments are ({}), the schemas take {}", types.join(", "), sigs.join(" or "))
    }

    /// Records the aliases a dialogue predicate uses, for [`Mission::notation`].
    pub fn note_aliases(&self, p: &Predicate, used: &mut AliasUse) {
        for arg in p.args() {
            if self.is_wildcard(arg) {
                continue;
            }
            if let Some(objs) = self.objects_for(arg)
                && let [o] = objs.as_slice() {
                    used.used.entry(o.clone()).or_insert_with(|| arg.clone());
                }
        }
    }

    /// A PDDL action in the dialogue's notation: its abbreviation, and for each object the
    /// alias the dialogue used, else the mission's first alias, else the PDDL name.
    pub fn notation(&self, call: &ActionCall, used: &AliasUse) -> Predicate {
        let name = self
            .abbreviations
            .iter()
            .find(|a| a.schemas.iter().any(|s| s == call.name()))
            .map_or_else(|| call.name().to_string(), |a| a.name.clone());
        let args: Vec<String> = call
            .args()
            .iter()
            .map(|o| {
                used.alias_for(o)
                    .map(str::to_string)
                    .or_else(|| self.preferred.get(o).cloned())
                    .unwrap_or_else(|| o.clone())
            })
            .collect();
        Predicate::new(name, args).expect("mission names are notation names")
    }
}

impl fmt::Display for Mission {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} ({})", self.name, self.dir.display())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rescue() -> Mission {
        Mission::load(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../missions/rescue")).unwrap()
    }

    fn check(m: &Mission, input: &str, expected: Result<&[&str], &str>) {
        let p: Predicate = input.parse().unwrap();
        let got = m.resolve(&p).map(|calls| calls.iter().map(ToString::to_string).collect::<Vec<_>>());
        match expected {
            Ok(want) => assert_eq!(got, Ok(want.iter().map(|s| s.to_string()).collect()), "{input}"),
            Err(msg) => assert_eq!(got.map_err(|e| e.to_string()), Err(msg.to_string()), "{input}"),
        }
    }

    #[test]
    fn the_argument_type_picks_the_schema() {
        let m = rescue();
        check(&m, "ST(rr,B)", Ok(&["(sendto-robot red_robot b)"]));
        check(&m, "ST(bm,F)", Ok(&["(sendto-medic blue_medic f)"]));
        check(&m, "ST(mech,A)", Ok(&["(sendto-mechanic mechanic1 a)"]));
        // PDDL names work too, in any case.
        check(&m, "ST(Red_Robot,b)", Ok(&["(sendto-robot red_robot b)"]));
        check(&m, "sendto-robot(rr,b)", Ok(&["(sendto-robot red_robot b)"]));
        check(&m, "st(RR,b)", Ok(&["(sendto-robot red_robot b)"]));
    }

    #[test]
    fn wildcards_stand_for_every_object_of_their_type() {
        let m = rescue();
        check(&m, "ST(m,B)", Ok(&["(sendto-medic red_medic b)", "(sendto-medic blue_medic b)"]));
        check(&m, "ST(r,C)", Ok(&["(sendto-robot red_robot c)", "(sendto-robot blue_robot c)"]));
    }

    #[test]
    fn bad_mentions_say_what_is_wrong() {
        let m = rescue();
        check(&m, "GO(rr,B)", Err("unknown predicate GO: the mission knows ST, sendto-robot, sendto-medic, sendto-mechanic"));
        check(&m, "ST(xx,B)", Err("unknown object xx in ST(xx,B)"));
        check(&m, "ST(rr,bm)", Err("ST(rr,bm) fits no schema of ST: its arguments are (robot, medic), the schemas take sendto-robot(robot, room) or sendto-medic(medic, room) or sendto-mechanic(mechanic, room)"));
        check(&m, "ST(rr)", Err("ST(rr) fits no schema of ST: its arguments are (robot), the schemas take sendto-robot(robot, room) or sendto-medic(medic, room) or sendto-mechanic(mechanic, room)"));
    }

    #[test]
    fn plans_print_in_the_dialogues_own_words() {
        let m = rescue();
        let mut used = AliasUse::default();
        m.note_aliases(&"ST(red_robot,b)".parse().unwrap(), &mut used);
        let call = ActionCall::new("sendto-robot", ["red_robot", "b"]);
        assert_eq!(m.notation(&call, &used).to_string(), "ST(red_robot,b)");
        let call = ActionCall::new("sendto-medic", ["blue_medic", "h"]);
        assert_eq!(m.notation(&call, &used).to_string(), "ST(bm,H)");
    }

    #[test]
    fn conditions_load_their_degraded_specifications() {
        let m = rescue();
        let names: Vec<&str> = m.conditions().iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["pddl-1", "pddl-2"]);
        let degraded = m.condition("PDDL-1").unwrap().model();
        assert!(degraded.objects.get("blue_robot").is_none());
        assert!(m.condition("pddl").unwrap().model().objects.get("blue_robot").is_some());
        assert!(m.condition("pddl-3").is_none());
        let parts = |name| m.degraded(name).map(|c| (c.domain, c.problem));
        assert_eq!(parts("pddl-1"), Some((Part::Kept, Part::Replaced)));
        assert_eq!(parts("pddl-2"), Some((Part::Replaced, Part::Kept)));
    }

    fn load_with(toml_text: &str) -> Result<Mission, String> {
        let dir = tempfile::tempdir().unwrap();
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../missions/rescue");
        for f in ["domain.pddl", "problem.pddl"] {
            std::fs::copy(src.join(f), dir.path().join(f)).unwrap();
        }
        std::fs::write(dir.path().join(MISSION_FILE), toml_text).unwrap();
        Mission::load(dir.path()).map_err(|e| {
            e.to_string().replace(&dir.path().display().to_string(), "DIR")
        })
    }

    #[test]
    fn mission_file_errors_name_the_key_and_position() {
        let base = "name = \"t\"\ndomain = \"domain.pddl\"\nproblem = \"problem.pddl\"\n";
        assert!(load_with(base).is_ok());
        assert_eq!(
            load_with(&format!("{base}[predicates.ST]\nschemas = [\"sendto-robots\"]\n")).unwrap_err(),
            "DIR/mission.toml:5:12: predicates.ST: the domain has no action `sendto-robots` (it has sendto-robot, sendto-medic, sendto-mechanic)"
        );
        assert_eq!(
            load_with(&format!("{base}[objects]\nrr = \"red_robto\"\n")).unwrap_err(),
            "DIR/mission.toml:5:6: objects.rr: the problem has no object `red_robto`"
        );
        assert_eq!(
            load_with(&format!("{base}[wildcards]\nr = \"robots\"\n")).unwrap_err(),
            "DIR/mission.toml:5:5: wildcards.r: the domain has no type `robots`"
        );
        assert_eq!(
            load_with(&format!("{base}colour = \"red\"\n")).unwrap_err(),
            "DIR/mission.toml:4:1: unknown field `colour`, expected one of `name`, `description`, `domain`, `problem`, `conditions`, `predicates`, `objects`, `wildcards`, `vocabulary`, `world`"
        );
        // The vocabulary: keys must be the mission's, and a phrase means one thing.
        let vocab = format!("{base}[objects]\nrr = \"red_robot\"\nbr = \"blue_robot\"\n[vocabulary.objects]\n");
        assert!(load_with(&format!("{vocab}rr = [\"red robot\"]\nbr = [\"blue robot\"]\n")).is_ok());
        assert_eq!(
            load_with(&format!("{vocab}rx = [\"red robot\"]\n")).unwrap_err(),
            "DIR/mission.toml:8:6: vocabulary.objects.rx: not one of the mission's objects"
        );
        assert_eq!(
            load_with(&format!("{vocab}rr = [\"the robot\"]\nbr = [\"The  robot\"]\n")).unwrap_err(),
            "DIR/mission.toml:9:7: vocabulary.objects.br: \"The robot\" already means vocabulary.objects.rr"
        );
        assert_eq!(
            load_with(&format!("{vocab}rr = [\"  \"]\n")).unwrap_err(),
            "DIR/mission.toml:8:7: vocabulary.objects.rr: an empty phrase"
        );
        // Found by the long property run: an empty name loaded, and robot-sim used it as a key.
        assert_eq!(
            load_with("name = \"\"\ndomain = \"domain.pddl\"\nproblem = \"problem.pddl\"\n").unwrap_err(),
            "DIR/mission.toml:1:8: name: `` is not a mission name (letters, digits, `_`, `-`, `.`; at most 64)"
        );
        assert_eq!(
            load_with("name = \"field 1\"\ndomain = \"domain.pddl\"\nproblem = \"problem.pddl\"\n").unwrap_err(),
            "DIR/mission.toml:1:8: name: `field 1` is not a mission name (letters, digits, `_`, `-`, `.`; at most 64)"
        );
        let missing = load_with("name = \"t\"\ndomain = \"nope.pddl\"\nproblem = \"problem.pddl\"\n").unwrap_err();
        assert!(missing.starts_with("condition pddl: cannot read DIR/nope.pddl"), "{missing}");
    }
}
