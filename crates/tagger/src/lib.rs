//! # tagger
//!
//! Turns one line of a team's chat into a structured utterance, in the paper's notation, using
//! the mission's own words (`mission.toml`'s `[vocabulary]`): "first send the red robot to B and
//! the blue one to G, then the medics to B" becomes `({ST(rr,B), ST(br,G)}, {ST(m,B)})`.
//!
//! The only English here is how a team orders and negates what it says and what a line does in
//! the conversation: "first", "then", "after that", "meanwhile", "at the same time", "finally";
//! "no", "not", "scratch that"; "yes", "so the plan is" ([`cues`]). Everything that names an
//! agent, a place or a task comes from the mission, so another mission brings its own words.
//!
//! How a line is read:
//!
//! 1. its words (UAX #29 word boundaries, with byte offsets) are matched against the
//!    vocabulary's phrases and the cues, longest phrase first, never across punctuation; a
//!    word that matches nothing exactly may match a vocabulary word one edit away (two for long
//!    words; a word under six letters only by a letter dropped, doubled or swapped, never
//!    replaced), or a phrase written as one word ("roomB", "redrobot"); words written in capitals in the vocabulary
//!    ("A", "RR") match only in capitals, so the article "a" is never room A;
//! 2. the matches are read left to right: an agent (or a list of them joined by "and") is the
//!    subject of the places that follow it, places said before any agent wait for one ("B and C
//!    for the red robot", "room C is the blue one's responsibility": a possessive or a
//!    contraction is its host), and go to the next agent that takes no place of its own, even
//!    across punctuation ("who's up for room H? the blue medic"), as do places after a comma
//!    once the agent before has one ("mech crew to G, keeping pace, F <- rm": else they are
//!    still that agent's, "red robot to B, C and D"); "then" and its kin open the
//!    next set, "after" puts what follows before what came (unless it is said of what came:
//!    "after they finish"), "meanwhile" and "and" stay in the same set, and one agent twice in
//!    a set with nothing said to make it the same time is two steps; the task is the one its
//!    clause's task word names (before or after the place), or the only predicate of the
//!    mission that fits the agent and place, or the last task said;
//! 3. the line's act is a summary, a rejection or an acceptance when a cue says so, else a
//!    proposal; a rejection is tagged as what it mentions ("not the red robot to B" is
//!    `[reject]: ({ST(rr,B)})`), as the seed paper's analysts tagged them.
//!
//! A line with no predicate in it is [`Untagged`], with the words that were not understood;
//! nothing unknown is ever guessed into a predicate: an unknown word is reported, and read
//! only as what it can be by its place — a verb after an agent ("rush BR toward D"), a
//! modifier naming another agent between a determiner and a kind of agent ("the purple robot",
//! but "the trusty red robot" is the red robot). Pronouns ("it", "there", "that room")
//! are not resolved: what they stand for is left out, and said so.

use rustc_hash::{FxHashMap as HashMap, FxHashSet};

use mission::Mission;
use protocol::{Act, Predicate, Utterance};
use unicode_segmentation::UnicodeSegmentation;

pub mod cues;
mod deletions;

use cues::Cue;
use deletions::DeletionIndex;

/// Vocabulary words this long may match a misspelling ("blu" for "blue").
const VOCABULARY_FUZZY_LEN: usize = 4;
/// Cue words only from five letters ("meanwhle", "scrathc"): "them" must not read as "then".
const CUE_FUZZY_LEN: usize = 5;

/// The longest line the tagger reads: a chat line, not a document.
pub const MAX_LINE_BYTES: usize = 4096;

/// A tagged line.
#[derive(Debug, Clone, PartialEq)]
pub struct Tagged {
    pub utterance: Utterance,
    /// The byte range of the line each predicate was read from (set by set, as the utterance).
    pub spans: Vec<Vec<(usize, usize)>>,
    /// How much of the line was understood, in `(0, 1]`: the share of its content words that
    /// matched, lowered for each misspelling corrected and each clause left out.
    pub confidence: f64,
    pub act: Act,
    /// Words of the line that were not understood (they did not make it into any predicate).
    pub unknown: Vec<String>,
    /// What was left out, in words: an ambiguous task, a pronoun not resolved.
    pub notes: Vec<String>,
}

/// Why a line gave no utterance.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Untagged {
    #[error("an empty line")]
    Empty,
    #[error("the line is {0} bytes long; a chat line is at most {MAX_LINE_BYTES}")]
    TooLong(usize),
    #[error("the line holds a control character at byte {0}: not chat text")]
    NotText(usize),
    /// Nothing in it names an agent at a place; `act` is what it does when it says (an "okay"
    /// accepts what came before, and still gives no utterance).
    #[error("{}", describe(.unknown, .notes))]
    NoPredicate { act: Option<Act>, unknown: Vec<String>, notes: Vec<String> },
    /// Most of the line's words are not the mission's or the cues' (another language, say).
    #[error("did not understand most of the line: {}", .unknown.join(", "))]
    NotUnderstood { unknown: Vec<String> },
}

fn describe(unknown: &[String], notes: &[String]) -> String {
    let mut parts = Vec::new();
    if !notes.is_empty() {
        parts.push(notes.join("; "));
    }
    if !unknown.is_empty() {
        parts.push(format!("did not understand: {}", unknown.join(", ")));
    }
    if parts.is_empty() {
        "no agent and place in it".to_string()
    } else {
        format!("no agent and place in it ({})", parts.join("; "))
    }
}

/// Why a tagger cannot be built for a mission.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TaggerError {
    #[error("mission {0} has no [vocabulary] section: the tagger needs the team's words for its objects and predicates")]
    NoVocabulary(String),
    #[error("mission {mission}: predicate {predicate} takes {arity} arguments; the tagger reads only an agent and a place")]
    Arity { mission: String, predicate: String, arity: usize },
}

/// An object, wildcard or predicate name of the mission, shared between the vocabulary and
/// every line read (cloned per match, so not a `String`).
type Name = std::sync::Arc<str>;

/// What a vocabulary phrase means.
#[derive(Debug, Clone, PartialEq)]
enum Meaning {
    /// An object alias or a wildcard that can be a predicate's first argument (an agent)…
    Agent(Name),
    /// …or only its second (a place).
    Place(Name),
    /// A predicate abbreviation (a task word).
    Task(Name),
    Cue(Cue),
    /// A word not understood.
    Unknown,
}

#[derive(Debug, Clone)]
struct Phrase {
    /// Word ids, in order.
    words: Vec<usize>,
    meaning: Meaning,
}

#[derive(Debug, Clone)]
struct Word {
    lower: String,
    /// Written in capitals in the vocabulary: matches only so written.
    caps: Option<String>,
    /// May match a misspelling (not a cue, not a short word).
    fuzzy: bool,
}

/// A chat tagger for one mission.
#[derive(Debug, Clone)]
pub struct Tagger {
    words: Vec<Word>,
    /// Words by their lowercase form, and those written in capitals in the vocabulary ("A",
    /// "RR") by that form.
    by_lower: HashMap<String, usize>,
    by_caps: HashMap<String, usize>,
    /// Phrases, longest (in words) first.
    phrases: Vec<Phrase>,
    /// One-word phrases by their word, and longer ones by their first two words (a common
    /// word starts dozens of phrases, and the word after it rules out nearly all), each list in
    /// the order of `phrases`.
    single: HashMap<usize, Vec<usize>>,
    starting: HashMap<(usize, usize), Vec<usize>>,
    /// Multi-word phrases written as one word ("roomb"), lowercased.
    joined: HashMap<String, usize>,
    /// The words that may match a misspelling.
    fuzzy: DeletionIndex,
    /// The predicate abbreviations an `(agent, place)` pair resolves under, for the pairs that
    /// resolve under any.
    fits: HashMap<Name, HashMap<Name, Vec<Name>>>,
    /// The predicate abbreviations, in the mission's order.
    predicates: Vec<String>,
    /// The wildcards: agents named by their kind.
    wildcards: FxHashSet<Name>,
}

/// Edits a vocabulary word of `chars` characters may be misspelt by: two for a long word.
fn edits_allowed(chars: usize) -> usize {
    if chars >= 8 { 2 } else { 1 }
}

/// One matched stretch of the line.
#[derive(Debug, Clone)]
struct Item {
    meaning: Meaning,
    span: (usize, usize),
    /// The line's words it covers (first, one past the last).
    words: (usize, usize),
}

impl Tagger {
    /// A tagger for `mission`'s vocabulary.
    pub fn new(mission: &Mission) -> Result<Tagger, TaggerError> {
        let vocabulary = mission.vocabulary();
        if vocabulary.is_empty() {
            return Err(TaggerError::NoVocabulary(mission.name().to_string()));
        }
        let predicates: Vec<String> = mission.abbreviations().iter().map(|a| a.name.clone()).collect();
        // Which names can be an agent (first argument) and which a place (second), by what the
        // mission resolves.
        let names: Vec<&str> = vocabulary.objects.iter().chain(&vocabulary.wildcards).map(|(n, _)| n.as_str()).collect();
        let mut fits: HashMap<Name, HashMap<Name, Vec<Name>>> = HashMap::default();
        for p in &predicates {
            for &a in &names {
                for &x in &names {
                    let Ok(pred) = Predicate::new(p.clone(), [a, x]) else { continue };
                    if mission.resolve(&pred).is_ok() {
                        fits.entry(a.into()).or_default().entry(x.into()).or_default().push(p.as_str().into());
                    }
                }
            }
        }
        let agents: FxHashSet<&str> = fits.keys().map(|a| &**a).collect();
        let mut t = Tagger {
            words: Vec::new(),
            by_lower: HashMap::default(),
            by_caps: HashMap::default(),
            phrases: Vec::new(),
            single: HashMap::default(),
            starting: HashMap::default(),
            joined: HashMap::default(),
            fuzzy: DeletionIndex::default(),
            fits: HashMap::default(),
            predicates,
            wildcards: vocabulary.wildcards.iter().map(|(n, _)| n.as_str().into()).collect(),
        };
        for (name, phrases) in vocabulary.objects.iter().chain(&vocabulary.wildcards) {
            let meaning = if agents.contains(name.as_str()) { Meaning::Agent(name.as_str().into()) } else { Meaning::Place(name.as_str().into()) };
            t.add(name, meaning.clone(), VOCABULARY_FUZZY_LEN);
            for ph in phrases {
                t.add(ph, meaning.clone(), VOCABULARY_FUZZY_LEN);
            }
        }
        for (name, phrases) in &vocabulary.predicates {
            for ph in phrases {
                t.add(ph, Meaning::Task(name.as_str().into()), VOCABULARY_FUZZY_LEN);
            }
        }
        // A vocabulary phrase wins over a cue spelled the same ("right" as a place), and the
        // first of two cues spelled the same over the second.
        let mut said: FxHashSet<String> = t.phrases.iter().map(|p| t.text_of(p)).collect();
        for (text, cue) in cues::ALL {
            let words: Vec<String> = text.unicode_words().map(str::to_lowercase).collect();
            if said.insert(words.join(" ")) {
                t.add(text, Meaning::Cue(*cue), CUE_FUZZY_LEN);
            }
        }
        t.phrases.sort_by_key(|p| std::cmp::Reverse(p.words.len()));
        for (i, p) in t.phrases.iter().enumerate() {
            match p.words[..] {
                [w] => t.single.entry(w).or_default().push(i),
                [w, next, ..] => t.starting.entry((w, next)).or_default().push(i),
                [] => unreachable!("a phrase has a word"),
            }
            if p.words.len() > 1 && !matches!(p.meaning, Meaning::Cue(_)) {
                let joined: String = p.words.iter().map(|&w| t.words[w].lower.as_str()).collect();
                t.joined.entry(joined).or_insert(i);
            }
        }
        for (id, w) in t.words.iter().enumerate().filter(|(_, w)| w.fuzzy) {
            t.fuzzy.insert(id, &w.lower, edits_allowed(w.lower.chars().count()));
        }
        t.fits = fits;
        Ok(t)
    }

    /// The predicate abbreviations `agent` at `place` resolves under (none: no task of the
    /// mission takes it there).
    fn options(&self, agent: &str, place: &str) -> &[Name] {
        self.fits.get(agent).and_then(|m| m.get(place)).map(Vec::as_slice).unwrap_or(&[])
    }

    fn text_of(&self, p: &Phrase) -> String {
        p.words.iter().map(|&w| self.words[w].lower.as_str()).collect::<Vec<_>>().join(" ")
    }

    /// Adds a phrase; its words of at least `fuzzy_len` letters may match misspellings.
    fn add(&mut self, text: &str, meaning: Meaning, fuzzy_len: usize) {
        let words: Vec<usize> = text
            .unicode_words()
            .map(|w| {
                let caps = (w.chars().any(char::is_alphabetic) && w.chars().all(|c| !c.is_lowercase()) && w.chars().count() <= 3)
                    .then(|| w.to_string());
                let lower = w.to_lowercase();
                let long_enough = lower.chars().count() >= fuzzy_len;
                let known = match &caps {
                    Some(c) => self.by_caps.get(c),
                    None => self.by_lower.get(&lower),
                };
                if let Some(&id) = known {
                    self.words[id].fuzzy &= long_enough;
                    return id;
                }
                let id = self.words.len();
                match &caps {
                    Some(c) => self.by_caps.insert(c.clone(), id),
                    None => self.by_lower.insert(lower.clone(), id),
                };
                self.words.push(Word { lower, caps, fuzzy: long_enough });
                id
            })
            .collect();
        if words.is_empty() {
            return;
        }
        self.phrases.push(Phrase { words, meaning });
    }

    /// The vocabulary words a line's word (`lower`: lowercased) can be, each with whether it
    /// matched exactly (else it is one or two edits away), added to `out`.
    fn word_matches(&self, word: &str, lower: &str, out: &mut Vec<(usize, bool)>) {
        let before = out.len();
        // Only a short word can be written in capitals in the vocabulary.
        if word.len() <= 12
            && let Some(&id) = self.by_caps.get(word)
        {
            out.push((id, true));
        }
        if let Some(&id) = self.by_lower.get(lower)
            && self.words[id].caps.is_none()
        {
            out.push((id, true));
        }
        if out.len() > before || cues::is_filler(lower) || lower.chars().count() < 3 {
            return;
        }
        for (id, allowed) in self.fuzzy.candidates(lower) {
            if cues::is_misspelling(lower, &self.words[id].lower, allowed) {
                out.push((id, false));
            }
        }
    }

    /// Tags one chat line.
    pub fn tag(&self, line: &str) -> Result<Tagged, Untagged> {
        if line.len() > MAX_LINE_BYTES {
            return Err(Untagged::TooLong(line.len()));
        }
        if let Some((i, _)) = line.char_indices().find(|&(_, c)| c.is_control() && c != '\t') {
            return Err(Untagged::NotText(i));
        }
        let tokens: Vec<(usize, &str)> = line.unicode_word_indices().collect();
        if tokens.is_empty() {
            return Err(Untagged::Empty);
        }
        // What stands between a word and the one before it, and whether it is only blanks, or
        // blanks and hyphens (a phrase's words stand so together): asked of every word for every
        // phrase it may start, so found once.
        let gaps: Vec<&str> = (0..tokens.len()).map(|i| if i > 0 { &line[tokens[i - 1].0 + tokens[i - 1].1.len()..tokens[i].0] } else { "" }).collect();
        let gap_before = |i: usize| gaps[i];
        let blank: Vec<bool> = gaps.iter().map(|g| g.chars().all(char::is_whitespace)).collect();
        let joined: Vec<bool> = gaps.iter().zip(&blank).map(|(g, &b)| b || g.chars().all(|c| c.is_whitespace() || c == '-')).collect();
        // 1. Words to phrases.
        // Lowercased into one buffer, not a string a word.
        let mut lower_text = String::with_capacity(line.len());
        let mut spans = Vec::with_capacity(tokens.len());
        for (_, w) in &tokens {
            let from = lower_text.len();
            if w.is_ascii() {
                lower_text.extend(w.chars().map(|c| c.to_ascii_lowercase()));
            } else {
                // `str::to_lowercase` knows context ("Σ" at a word's end is "ς").
                lower_text.push_str(&w.to_lowercase());
            }
            spans.push(from..lower_text.len());
        }
        let lowers: Vec<&str> = spans.into_iter().map(|span| &lower_text[span]).collect();
        // A possessive is its owner ("the blue one's", "medics's"), a contraction its host
        // ("red'll"): English, not the mission's. A word with one is matched as both, the host
        // first ("robots" is one edit from "robot's"; "that's" is a word of its own), and the
        // longest phrase decides. One buffer holds every word's candidates.
        let mut all_candidates: Vec<(usize, bool)> = Vec::with_capacity(tokens.len() * 2);
        let mut ranges: Vec<std::ops::Range<usize>> = Vec::with_capacity(tokens.len());
        // Which step of a list each word would number, after a step marker ("step 2").
        let mut numbers: Vec<Option<u32>> = Vec::with_capacity(tokens.len());
        // A word the vocabulary does not hold costs dozens of lookups for its misspellings,
        // and a line says the same words again and again ("as that runs", "room", "to"): each
        // word is looked up once a line.
        let mut first_said: HashMap<&str, usize> = HashMap::default();
        for (k, ((_, w), lower)) in tokens.iter().zip(&lowers).enumerate() {
            let start = all_candidates.len();
            if let Some(&j) = first_said.get(w) {
                all_candidates.extend_from_within(ranges[j].clone());
                numbers.push(numbers[j]);
            } else {
                first_said.insert(w, k);
                numbers.push(cues::step_number(lower));
                if let Some(owner) = cues::clitic_host(w) {
                    self.word_matches(owner, &owner.to_lowercase(), &mut all_candidates);
                }
                self.word_matches(w, lower, &mut all_candidates);
            }
            ranges.push(start..all_candidates.len());
        }
        let mut misspelt_filler: HashMap<&str, bool> = HashMap::default();
        let candidates = |i: usize| &all_candidates[ranges[i].clone()];
        // Whether word `j` begins one of the mission's names of two words or more: then a
        // number word there is the name's ("in the next go-round, first diver, …"), not a step's.
        let starts_a_name = |j: usize| {
            j + 1 < tokens.len()
                && joined[j + 1]
                && candidates(j).iter().any(|&(first, _)| {
                    candidates(j + 1).iter().any(|&(second, _)| {
                        self.starting.get(&(first, second)).is_some_and(|l| l.iter().any(|&pi| !matches!(self.phrases[pi].meaning, Meaning::Cue(_))))
                    })
                })
        };
        let mut items: Vec<Item> = Vec::new();
        let mut unknown: Vec<String> = Vec::new();
        let mut notes: Vec<String> = Vec::new();
        let (mut content, mut understood, mut corrections) = (0usize, 0usize, 0usize);
        let mut i = 0;
        while i < tokens.len() {
            let (start, word) = tokens[i];
            // Sentence punctuation between two words ends a clause, as "while" does (and a
            // slash or a bar: "the red robot to B / the blue one to G").
            let gap = gap_before(i);
            // A double arrow between clauses leads to what comes next ("B => C").
            if gap.contains("=>") && !items.is_empty() {
                items.push(Item { meaning: Meaning::Cue(Cue::Then), span: (start, start), words: (i, i) });
            } else if gap.contains(['?', ';', '.', '!', ':', '/', '|']) && !items.is_empty() {
                items.push(Item { meaning: Meaning::Cue(Cue::Same), span: (start, start), words: (i, i) });
            }
            // A list's step marker: "step 2", "phase one", "3rd pass", or a numeral with ")"
            // after it ("2) the medics to B"), or "." or ":" opening a clause.
            let numbered = |j: usize| numbers[j];
            let opens_a_clause = i == 0 || gap.contains(CLAUSE_END);
            // "step i think…" is the speaker; "objective i: …" a numeral, closed by punctuation.
            let speaker_after_marker = || lowers[i + 1] == "i" && i + 2 < tokens.len() && blank[i + 2];
            let marker = if i + 1 < tokens.len()
                && let Some(n) = numbered(i + 1)
                && (cues::is_step_marker(&lowers[i]) || (cues::abbreviates_number(&lowers[i]) && gap_before(i + 1).trim_start().starts_with('.')))
                && !speaker_after_marker()
                && !starts_a_name(i + 1)
            {
                // "segment 2 of 6", "tranche 2/5": the count is the marker's too.
                let of_count = i + 3 < tokens.len() && lowers[i + 2] == "of" && numbered(i + 3).is_some();
                let slash_count = i + 2 < tokens.len() && gap_before(i + 2) == "/" && numbered(i + 2).is_some();
                Some((n, if of_count { 4 } else if slash_count { 3 } else { 2 }))
            } else if i + 1 < tokens.len()
                && let Some(n) = cues::ordinal(&lowers[i]).or_else(|| cues::ends_a_list(&lowers[i]).then_some(LAST_OF_A_LIST))
                && cues::is_step_marker(&lowers[i + 1])
                && blank[i + 1]
            {
                // An ordinal before the marker: "3rd pass", "second round", "final block".
                Some((n, 2))
            } else if word.chars().all(|c| c.is_ascii_digit()) && i + 1 < tokens.len() {
                let after = &line[start + word.len()..tokens[i + 1].0];
                // "2)" and "#2" are a list's wherever they stand; "2." and "2:" only opening a
                // clause.
                let opens = opens_a_clause && after.contains(['.', ':']);
                (after.contains(')') || gap.ends_with('#') || opens).then(|| numbered(i)).flatten().map(|n| (n, 1))
            } else if let [letter @ b'a'..=b'z'] = word.as_bytes()
                && i + 1 < tokens.len()
            {
                // So is a small letter ("b. …", "c) …"), where the list is lettered; a capital
                // may be a place ("B. then C").
                let after = &line[start + 1..tokens[i + 1].0];
                (opens_a_clause && after.starts_with(['.', ')'])).then(|| (u32::from(letter - b'a') + 1, 1))
            } else {
                None
            };
            if let Some((n, k)) = marker {
                let cue = if n <= 1 { Cue::First } else { Cue::Then };
                let (last_start, last) = tokens[i + k - 1];
                items.push(Item { meaning: Meaning::Cue(cue), span: (start, last_start + last.len()), words: (i, i + k) });
                i += k;
                continue;
            }
            let mut found: Option<(usize, usize, bool)> = None; // (phrase, words, exact)
            // "in step 2" is a step marker, not "in step" and a stray number.
            let swallows_a_marker = |p: &Phrase, k: usize| {
                matches!(p.meaning, Meaning::Cue(_)) && i + k < tokens.len() && numbered(i + k).is_some() && cues::is_step_marker(&self.words[p.words[k - 1]].lower) && !starts_a_name(i + k)
            };
            // The longest phrase that fits; of two as long, the one whose first word came first
            // among the word's candidates, then the one first in `phrases`.
            for &(first, exact_first) in candidates(i) {
                let mut best: Option<(usize, usize, bool)> = None;
                let mut consider = |pi: usize, exact: bool| {
                    let k = self.phrases[pi].words.len();
                    if best.is_none_or(|(bi, bk, _)| k > bk || (k == bk && pi < bi)) {
                        best = Some((pi, k, exact));
                    }
                };
                let next = if i + 1 < tokens.len() && joined[i + 1] { candidates(i + 1) } else { &[] };
                for (c, &(second, exact_second)) in next.iter().enumerate() {
                    // A word's first candidate of an id is the one a phrase takes.
                    if next[..c].iter().any(|&(w, _)| w == second) {
                        continue;
                    }
                    for &pi in self.starting.get(&(first, second)).map(Vec::as_slice).unwrap_or(&[]) {
                        let p = &self.phrases[pi];
                        let k = p.words.len();
                        if i + k > tokens.len() {
                            continue;
                        }
                        let mut exact = exact_first && exact_second;
                        // A phrase's words stand together: "A = robot red" holds no "a robot".
                        let fits = (2..k).all(|j| joined[i + j] && candidates(i + j).iter().find(|&&(w, _)| w == p.words[j]).map(|&(_, e)| exact &= e).is_some());
                        if fits && !swallows_a_marker(p, k) {
                            // Longest first: the first that fits is this list's best.
                            consider(pi, exact);
                            break;
                        }
                    }
                }
                if let Some(&pi) = self.single.get(&first).and_then(|l| l.iter().find(|&&pi| !swallows_a_marker(&self.phrases[pi], 1))) {
                    consider(pi, exact_first);
                }
                if let Some(b) = best
                    && found.is_none_or(|(_, fk, _)| b.1 > fk)
                {
                    found = Some(b);
                }
            }
            if found.is_none()
                && let Some(&pi) = self.joined.get(lowers[i])
            {
                found = Some((pi, 1, true));
            }
            match found {
                // A place written as a capital letter glued by a hyphen to a word that names
                // nothing is part of a compound ("at H-hour", "the A-team"), not the place.
                Some((pi, 1, _))
                    if matches!(self.phrases[pi].meaning, Meaning::Place(_))
                        && word.len() == 1
                        && i + 1 < tokens.len()
                        && gap_before(i + 1) == "-"
                        && candidates(i + 1).is_empty() =>
                {
                    i += 1;
                }
                Some((pi, k, exact)) => {
                    let (last_start, last) = tokens[i + k - 1];
                    let meaning = self.phrases[pi].meaning.clone();
                    // Counted in words, so a line's share understood does not depend on how
                    // its phrases group ("room B" is two words, as "toward" is one).
                    if !matches!(meaning, Meaning::Cue(Cue::Filler)) {
                        content += k;
                        understood += k;
                    }
                    if !exact {
                        corrections += 1;
                    }
                    items.push(Item { meaning, span: (start, last_start + last.len()), words: (i, i + k) });
                    i += k;
                }
                None => {
                    let lower = &lowers[i];
                    if cues::is_pronoun(lower) {
                        content += 1;
                        items.push(Item { meaning: Meaning::Cue(Cue::Pronoun), span: (start, start + word.len()), words: (i, i + 1) });
                    } else if !cues::is_filler(lower)
                        && !*misspelt_filler.entry(*lower).or_insert_with(|| cues::is_misspelt_filler(lower))
                        && !word.chars().all(|c| c.is_ascii_digit())
                    {
                        content += 1;
                        unknown.push(word.to_string());
                        items.push(Item { meaning: Meaning::Unknown, span: (start, start + word.len()), words: (i, i + 1) });
                    }
                    i += 1;
                }
            }
        }
        // "Once that's done", "when this is finished": a connective that would put what
        // follows before what came, said of what came itself — the next set.
        // So is "after" with nothing after it but punctuation ("right after, the blue one …"):
        // afterwards.
        for idx in 0..items.len() {
            let Meaning::Cue(cue) = items[idx].meaning else { continue };
            let next = items[idx].words.1;
            let bare = cue == Cue::After && items[idx].span.0 < items[idx].span.1 && (next == tokens.len() || gap_before(next).contains([',', ';', ':', '.']));
            // Said of what came only if its own clause names no agent or place: "after they
            // finish, …", not "after both robots have checked B".
            // The first word after the punctuation that ends the connective's clause.
            let clause_end = || (next + 1..tokens.len()).find(|&j| gap_before(j).contains(CLAUSE_END));
            let names_its_own = || {
                let end = clause_end().unwrap_or(tokens.len());
                items[idx + 1..].iter().take_while(|o| o.words.0 < end).any(|o| matches!(o.meaning, Meaning::Agent(_) | Meaning::Place(_)))
            };
            // So is one whose clause is an event that names nothing of the plan, closed by
            // punctuation before the clause it times ("after the dust settles, …", "once
            // everyone's back, …"): what it waits for is what came before.
            let first = &lowers[items[idx].words.0];
            let times_a_clause = || cues::times_what_follows(cue, first) && clause_end().is_some_and(|j| gap_before(j).contains([',', ';', ':']));
            let said_of = lowers.get(next).is_some_and(|w| cues::said_of_what_came(cue, first, w));
            if bare || ((said_of || (next < tokens.len() && times_a_clause())) && !names_its_own()) {
                items[idx].meaning = Meaning::Cue(Cue::Then);
                if let Some(pronoun) = items.get_mut(idx + 1).filter(|o| o.words.0 == next && o.meaning == Meaning::Cue(Cue::Pronoun)) {
                    pronoun.meaning = Meaning::Cue(Cue::Filler);
                }
            }
        }
        // 2. Matches to predicates.
        // No punctuation between word `w` and the one before it: they stand in one phrase.
        let unbroken = |w: usize| !gap_before(w).contains(|c: char| c.is_ascii_punctuation());
        let mut reader = Reader::default();
        for (idx, item) in items.iter().enumerate() {
            let previous = idx.checked_sub(1).map(|j| &items[j].meaning);
            let before_previous = idx.checked_sub(2).map(|j| &items[j].meaning);
            // An agent right next to a word not understood may be another one altogether: not
            // guessed, and the places said of it wait for no one else. Before it, the word is
            // a modifier only after a determiner ("the purple robot"); at a clause's start it
            // is a verb the cues do not know ("put the red robot on B", "put mech crew on H").
            // After it, the word is a verb ("the blue crew owns B", "rush BR toward D",
            // "robots owns H"): English puts a noun's modifiers before it.
            let unknown_at = |j: Option<usize>, touching: &dyn Fn(&Item) -> bool| {
                j.and_then(|j| items.get(j)).filter(|o| o.meaning == Meaning::Unknown && touching(o)).map(|o| o.span)
            };
            // Only a kind of agent ("robot", "medic") can be made another agent by a word before
            // it: one the mission names ("red robot", "boat one") stays itself whatever precedes
            // it ("any chance red robot could …", "the trusty blue one").
            if let Meaning::Agent(a) = &item.meaning
                && self.wildcards.contains(a)
            {
                // All three in one phrase: "floating this: rush BR" is no "this rush", and "out
                // of the gate, blue bot" no "gate blue bot".
                let modifies = |o: &Item| {
                    let w = o.words.0;
                    o.words.1 == item.words.0 && w > 0 && cues::is_determiner(&lowers[w - 1]) && unbroken(w) && unbroken(item.words.0)
                };
                if let Some((from, _)) = unknown_at(idx.checked_sub(1), &modifies) {
                    let to = item.span.1;
                    notes.push(format!("\"{}\" is not one of the mission's agents", &line[from..to]));
                    reader.agents.clear();
                    reader.doubtful = true;
                    continue;
                }
            }
            if !matches!(item.meaning, Meaning::Task(_) | Meaning::Cue(Cue::Filler)) {
                reader.emit_claimed(self, &mut notes);
            }
            match &item.meaning {
                // A same-time word opening a connective the tagger does not know ("as a
                // sequel,", "with that in the can,") does not say the same time: the clause is
                // only set apart, and the same agent again is its next step.
                Meaning::Unknown if reader.said_same && opens_an_unknown_connective(&items[..idx], item.words.0, &gap_before) => {
                    reader.said_same = false;
                }
                Meaning::Unknown => {}
                Meaning::Agent(a) => {
                    // "the medics and the mechanic to E": one subject. Not after a clause that
                    // ended with its agent ("B and C for the red robot and the blue one …").
                    let joins = !reader.closed
                        && (matches!(previous, Some(Meaning::Agent(_)))
                            || matches!((previous, before_previous), (Some(Meaning::Cue(Cue::And)), Some(Meaning::Agent(_)))));
                    reader.doubtful = false;
                    reader.closed = false;
                    // The set the agent was moved on from, as its next step.
                    let mut moved_from = None;
                    if !joins {
                        // A new subject: the last one's clause is over.
                        reader.finish_pending(self, &mut notes);
                        reader.clause_start = item.span.0;
                        reader.agents.clear();
                        reader.placed_until = None;
                        // An agent does one thing at a time: the same agent again in the set,
                        // with no word saying it is the same time ("and", "meanwhile"), is the
                        // next step ("red robot to B; red robot to C"), whatever unknown words
                        // joined the two.
                        let was = reader.cursor;
                        if !reader.said_same && reader.sets.get(reader.cursor).is_some_and(|s| s.iter().any(|(p, _)| p.agent == *a)) {
                            reader.next_set();
                        }
                        if reader.then_after_clause && reader.sets.get(reader.cursor).is_some_and(|s| !s.is_empty()) {
                            reader.then_after_clause = false;
                            reader.next_set();
                        }
                        moved_from = (reader.cursor != was).then_some(was);
                    }
                    reader.agents.push((a.clone(), item.span));
                    // Places said before it are its own when nothing came before them ("room D
                    // and room H for the blue one") or when it is introduced by "for"; places
                    // after another subject's clause ("…, then C") stay that subject's, unless
                    // it takes no place of its own before its clause ends ("…; room C is the
                    // blue one's responsibility").
                    // So are those of a clause that opened with its task word, when the agent
                    // comes right after them ("search E and F, the blue medic").
                    let claims_all = matches!(previous, Some(Meaning::Cue(Cue::For)))
                        || (reader.verb_first && matches!(previous, Some(Meaning::Place(_))));
                    reader.verb_first = false;
                    let (mine, theirs): (Vec<_>, Vec<_>) = std::mem::take(&mut reader.waiting).into_iter().partition(|w| claims_all || w.3.is_empty());
                    reader.waiting = theirs;
                    reader.closed = !mine.is_empty();
                    reader.said_same = false;
                    if let Some(first) = mine.iter().map(|w| w.1.0).min() {
                        reader.clause_start = reader.clause_start.min(first);
                    }
                    // Emitted when its clause ends, so that a task word after the agent counts
                    // ("the mill for the first boat to scout").
                    // The places it takes from before it go with it to its next step ("red is
                    // charged with E; room A is entrusted to RR").
                    let cursor = reader.cursor;
                    reader.claimed = mine.into_iter().map(|(place, span, set, _)| (place, span, if Some(set) == moved_from { cursor } else { set })).collect();
                }
                Meaning::Place(x) => {
                    if reader.doubtful {
                        notes.push(format!("{x} is said of an agent not understood"));
                    } else if reader.closed {
                        // A place after "… for the red robot": its own clause, whose agent follows.
                        reader.agents.clear();
                        reader.stale.clear();
                        reader.closed = false;
                        reader.ensure_a_set();
                        reader.waiting.push((x.clone(), item.span, reader.cursor, Vec::new()));
                    } else if reader.agents.is_empty() {
                        reader.ensure_a_set();
                        reader.waiting.push((x.clone(), item.span, reader.cursor, reader.stale.clone()));
                    } else if reader.placed_until.is_some_and(|end| line[end..item.span.0].contains(',')) {
                        // A place after a comma, once the agent has one, waits with it for its
                        // subject: an agent after it that takes no place of its own ("mech crew
                        // into room G, keeping pace, room F <- rm"), else the agent before ("red
                        // robot to B, C and D"), when the clause ends.
                        reader.waiting.push((x.clone(), item.span, reader.cursor, reader.agents.clone()));
                    } else {
                        reader.placed_until = Some(item.span.1);
                        reader.emit_for(self, x, item.span, &mut notes, false);
                    }
                }
                Meaning::Task(p) => {
                    reader.verb_first = reader.agents.is_empty();
                    reader.task = Some(p.clone());
                    reader.task_at = Some(item.span.0);
                    reader.resolve_pending(self, p);
                    reader.emit_claimed(self, &mut notes);
                }
                Meaning::Cue(cue) => match cue {
                    Cue::Then => {
                        reader.separate(self, &mut notes, item.span.0, Boundary::Said);
                        reader.next_set();
                    }
                    Cue::After => {
                        reader.separate(self, &mut notes, item.span.0, Boundary::Said);
                        reader.earlier_set();
                    }
                    // "…, am I wrong?", "… - or not?": a question about what was said, naming
                    // nothing of the plan itself, asks; it does not turn it down.
                    // "any reason BR can't take H?": a question that asks for an objection
                    // proposes.
                    Cue::Not => reader.reject |= !asks_of_what_came(&items, idx, line) && !asks_why_not(&items, idx, line),
                    Cue::Instead => reader.instead = true,
                    // "…, yes?", "is that fine for all?", "you good to get to A, B and C?": a
                    // question's tag is no answer; nor is what a clause waits for ("once
                    // that's confirmed, …").
                    Cue::Accept => reader.accept |= !asks_after(&items, idx, line) && !in_a_timing_clause(line, item.span.0),
                    Cue::Summary => reader.summary = true,
                    Cue::Pronoun => {
                        let word = &line[item.span.0..item.span.1];
                        if let Some((agent, _)) = reader.agents.last() {
                            notes.push(format!("\"{word}\" for {agent}'s place is not resolved"));
                        } else {
                            notes.push(format!("\"{word}\" is not resolved"));
                        }
                    }
                    Cue::Same => {
                        // A word said it, or punctuation alone (an empty span).
                        let said = item.span.0 < item.span.1;
                        // A colon after an agent with no place yet introduces its places, or
                        // its task ("RR: B and C", "engineer's patch: room D", "B1 takes
                        // point: scouts the west"): its clause goes on.
                        // So does a "with" right before the agent's first place ("BR is
                        // charged with room B"): "with" joins a clause only to another agent
                        // ("red robot to B with the blue one to C").
                        let first_place = !reader.agents.is_empty() && reader.placed_until.is_none();
                        let with_its_place = said
                            && lowers[item.words.0] == "with"
                            && item.words.1 - item.words.0 == 1
                            && items.get(idx + 1).is_some_and(|o| matches!(o.meaning, Meaning::Place(_)));
                        let introduces = first_place && ((!said && line[..item.span.0].trim_end().ends_with(':')) || with_its_place);
                        if !introduces {
                            reader.separate(self, &mut notes, item.span.0, if said { Boundary::Said } else { Boundary::Punctuation });
                            reader.said_same |= said;
                        }
                    }
                    // An "and" inside a phrase the tagger does not know, between two of its
                    // words ("home and dry on that", "rough and ready"), joins nothing of the
                    // plan; one between two places lists them ("room B and room C for rr").
                    // Neither says two clauses are at the same time.
                    Cue::And => {
                        let before = idx.checked_sub(1).map(|j| &items[j]).filter(|o| o.words.1 == item.words.0 && unbroken(item.words.0));
                        let after = items.get(idx + 1).filter(|o| o.words.0 == item.words.1 && unbroken(item.words.1));
                        let joins = |want: fn(&Meaning) -> bool| before.is_some_and(|o| want(&o.meaning)) && after.is_some_and(|o| want(&o.meaning));
                        let lists = joins(|m| *m == Meaning::Unknown) || joins(|m| matches!(m, Meaning::Place(_)));
                        reader.said_same |= !lists;
                    }
                    Cue::For | Cue::First | Cue::Filler => {}
                },
            }
        }
        reader.emit_claimed(self, &mut notes);
        reader.separate(self, &mut notes, line.len(), Boundary::Said);
        for (place, _, _, _) in &reader.waiting {
            notes.push(format!("no agent for {place}"));
        }
        let act = if reader.summary {
            Act::Summary
        } else if reader.reject && !reader.instead {
            Act::Reject
        } else if reader.accept || line.contains(AGREEING_EMOJI) {
            Act::Accept
        } else {
            Act::Propose
        };
        let mut sets = reader.sets;
        sets.retain(|s| !s.is_empty());
        if sets.is_empty() {
            if content > 0 && unknown.len() * 2 > content {
                return Err(Untagged::NotUnderstood { unknown });
            }
            let act = (reader.accept || reader.reject || reader.summary).then_some(act);
            return Err(Untagged::NoPredicate { act, unknown, notes });
        }
        // A line that names the mission's agents at its places is read unless its other words
        // are mostly foreign: twice as many words not understood as understood, each counted
        // once ("envoyez le robot rouge dans la salle B"). A team's idioms are a few words said
        // again and again ("… sits within red's remit; … sits within bm's remit"), not a
        // language.
        let mut distinct: Vec<String> = unknown.iter().map(|w| w.to_lowercase()).collect();
        distinct.sort_unstable();
        distinct.dedup();
        if distinct.len() > 2 * understood {
            return Err(Untagged::NotUnderstood { unknown });
        }
        let spans: Vec<Vec<(usize, usize)>> = sets.iter().map(|s| s.iter().map(|(_, sp)| *sp).collect()).collect();
        let steps: Vec<Vec<Predicate>> = sets
            .into_iter()
            .map(|s| s.into_iter().map(|(p, _)| Predicate::new(&*p.task, [&*p.agent, &*p.place]).expect("vocabulary names are notation names")).collect())
            .collect();
        let utterance = Utterance::new(steps).expect("every set holds a predicate");
        let share = if content == 0 { 1.0 } else { understood as f64 / content as f64 };
        let confidence = share * 0.9f64.powi(corrections as i32) * 0.8f64.powi(notes.len() as i32);
        Ok(Tagged { utterance, spans, confidence, act, unknown, notes })
    }
}

/// Whether the cue `items[idx]` is in a closing question of its own — after a clause end or a
/// spaced dash, ended by "?", with no agent or place in it — when an agent or place came before.
fn asks_of_what_came(items: &[Item], idx: usize, line: &str) -> bool {
    let (from, to) = items[idx].span;
    let Some(end) = line[to..].find(CLAUSE_END).map(|k| to + k) else { return false };
    if !line[end..].starts_with('?') {
        return false;
    }
    let start = clause_start(line, from);
    let names = |o: &&Item| matches!(o.meaning, Meaning::Agent(_) | Meaning::Place(_));
    start > 0 && !items.iter().filter(|o| o.span.0 >= start && o.span.0 < end).any(|o| names(&o)) && items.iter().any(|o| o.span.0 < start && names(&o))
}

/// Whether the negation at `idx` is asked in a question that puts a proposal ("any reason BR
/// can't take H?", "why can't the medics go first?"): the question, opened by "why" or "any
/// reason" in the negation's own clause, asks for an objection; it turns nothing down.
fn asks_why_not(items: &[Item], idx: usize, line: &str) -> bool {
    let (from, to) = items[idx].span;
    // The question may list places with commas before its mark ("… can't take E, B and C?").
    let Some(end) = line[to..].find(['?', ';', '.', '!']).map(|k| to + k) else { return false };
    if !line[end..].starts_with('?') {
        return false;
    }
    let start = line[..from].rfind(CLAUSE_END).map_or(0, |k| k + 1);
    let before: Vec<String> = line[start..from].unicode_words().map(str::to_lowercase).collect();
    // "any reasno …": a misspelling as anywhere else.
    before.iter().any(|w| w == "why") || before.windows(2).any(|w| w[0] == "any" && strsim::osa_distance(&w[1], "reason") <= 1)
}

/// Whether the cue `items[idx]` is asked: the first punctuation after it that ends its clause
/// is "?", past the commas of a list of places ("you good to get to room A, room B and room
/// H?").
fn asks_after(items: &[Item], idx: usize, line: &str) -> bool {
    let mut from = items[idx].span.1;
    while let Some(k) = line[from..].find(CLAUSE_END) {
        let at = from + k;
        let lists_a_place = line[at..].starts_with(',') && items.iter().find(|o| o.span.0 > at).is_some_and(|o| matches!(o.meaning, Meaning::Place(_)));
        if !lists_a_place {
            return line[at..].starts_with('?');
        }
        from = at + 1;
    }
    false
}

/// Whether the word at `at` is in a clause that an event opens ("once that's confirmed, …",
/// "after it's approved, …"): what the clause waits for, not what the speaker says of it.
fn in_a_timing_clause(line: &str, at: usize) -> bool {
    line[clause_start(line, at)..at].unicode_words().next().is_some_and(|w| cues::TIMING_WORDS.contains(&w.to_lowercase().as_str()))
}

/// Where the clause holding byte `at` starts: at the last clause end or spaced dash before it
/// (the mark itself, which holds no word), or at the line's start.
fn clause_start(line: &str, at: usize) -> usize {
    line[..at].rfind(CLAUSE_END).into_iter().chain(line[..at].rfind(" - ")).max().unwrap_or(0)
}

/// The number a step takes from "final" or "last" before a marker ("final block:"): later than
/// any other, so a set after the one before.
const LAST_OF_A_LIST: u32 = u32::MAX;

/// Emoji that agree in chat ("B for the mechanic 👍"); they are no words, so no cue.
const AGREEING_EMOJI: [char; 4] = ['👍', '👌', '✅', '🆗'];

/// Punctuation that ends a clause.
const CLAUSE_END: [char; 6] = [',', ';', ':', '.', '?', '!'];

/// Whether an unknown word at `word` carries on the same-time word said last, with nothing but
/// fillers and pronouns between them and no punctuation ("as a sequel", not "in sync, tell"):
/// a same-time cue, or an "and" that opens a clause ("; and for dessert, …"; a "for" between
/// them is the connective's too).
fn opens_an_unknown_connective<'a>(before: &[Item], word: usize, gap_before: &dyn Fn(usize) -> &'a str) -> bool {
    let Some(cue) = before.iter().rev().find(|o| !matches!(o.meaning, Meaning::Cue(Cue::Filler | Cue::Pronoun | Cue::For))) else {
        return false;
    };
    let same_time = match cue.meaning {
        Meaning::Cue(Cue::Same) => true,
        Meaning::Cue(Cue::And) => cue.words.0 > 0 && gap_before(cue.words.0).contains(CLAUSE_END),
        _ => false,
    };
    same_time && cue.span.0 < cue.span.1 && (cue.words.1..=word).all(|w| !gap_before(w).contains(|c: char| c.is_ascii_punctuation()))
}

/// How a clause ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Boundary {
    /// A word said so ("then", "meanwhile"), or the line ended.
    Said,
    /// Punctuation alone (";", "?", ":").
    Punctuation,
}

/// A predicate the line says, kept as the mission's names until the line is read (a
/// `Predicate` owns its strings, and a long line says dozens).
#[derive(PartialEq)]
struct Said {
    task: Name,
    agent: Name,
    place: Name,
}

/// An agent at a place whose task is not known yet.
struct Pending {
    agent: (Name, (usize, usize)),
    place: (Name, (usize, usize)),
    set: usize,
    place_first: bool,
}

/// The state of reading one line's matches.
#[derive(Default)]
struct Reader {
    sets: Vec<Vec<(Said, (usize, usize))>>,
    cursor: usize,
    agents: Vec<(Name, (usize, usize))>,
    /// Places said before their agent, with the set each belongs to and the subject of the
    /// clause before them, whose they are unless an agent of their own that takes no place
    /// after it follows ("…, then C" against "…; room C is the blue one's").
    waiting: Vec<(Name, (usize, usize), usize, Vec<(Name, (usize, usize))>)>,
    /// The subject of the last clause, after a separator ended it.
    stale: Vec<(Name, (usize, usize))>,
    /// Places the current agent took from before it, not yet emitted.
    claimed: Vec<(Name, (usize, usize), usize)>,
    /// The last task word, and where it was said.
    task: Option<Name>,
    task_at: Option<usize>,
    /// Where the current clause began (a byte of the line): a task word said since is the
    /// clause's own.
    clause_start: usize,
    /// Predicates whose task the mission leaves open and their clause has not said yet: a task
    /// word may come after the place ("b1's got the mill (scout)", "boat 2 - north - pump").
    pending: Vec<Pending>,
    /// "after …" opened the line: the clause it introduces comes first, the next one after it.
    then_after_clause: bool,
    /// The last agent was not understood: its places are nobody else's.
    doubtful: bool,
    /// The last agent took places said before it: its clause is over.
    closed: bool,
    /// The clause opened with a task word, before any agent.
    verb_first: bool,
    /// Where the last place said after the current agent ends (a byte of the line): `None`
    /// until it has one.
    placed_until: Option<usize>,
    /// A word since the last subject said that what follows is at the same time ("and",
    /// "meanwhile"), not punctuation alone.
    said_same: bool,
    reject: bool,
    instead: bool,
    accept: bool,
    summary: bool,
}

impl Reader {
    /// The places the current agent took, for it, with the task known now.
    fn emit_claimed(&mut self, tagger: &Tagger, notes: &mut Vec<String>) {
        let cursor = self.cursor;
        for (place, span, set) in std::mem::take(&mut self.claimed) {
            self.cursor = set;
            self.emit_for(tagger, &place, span, notes, true);
        }
        self.cursor = cursor;
    }

    /// A clause ends ("then", "while", "after"): the places waiting with a subject before them
    /// go to the clause's own agent when it took no place after it ("…; room C is the blue
    /// one's responsibility"), else to that subject ("…, then C"); the current subject becomes
    /// the one places that follow fall back to.
    ///
    /// Places with no agent in their clause, ended by punctuation alone, wait on for the next
    /// agent, which takes them if it takes no place of its own ("who's up for room H? the blue
    /// medic", "room C: RR").
    fn separate(&mut self, tagger: &Tagger, notes: &mut Vec<String>, next_clause: usize, boundary: Boundary) {
        self.doubtful = false;
        self.closed = false;
        self.verb_first = false;
        let defer = boundary == Boundary::Punctuation && self.agents.is_empty();
        let (fall_back, keep): (Vec<_>, Vec<_>) = std::mem::take(&mut self.waiting).into_iter().partition(|w| !w.3.is_empty() && !defer);
        self.waiting = keep;
        let (agents, cursor) = (std::mem::take(&mut self.agents), self.cursor);
        let owns_them = !agents.is_empty() && self.placed_until.is_none();
        for (place, span, set, subject) in fall_back {
            // Owned, they are in their owner's set (which the agent may have moved on: "red
            // robot to B; room C is red robot's").
            self.agents = if owns_them { agents.clone() } else { subject };
            self.cursor = if owns_them { cursor } else { set };
            self.emit_for(tagger, &place, span, notes, false);
        }
        self.agents = agents;
        self.cursor = cursor;
        self.finish_pending(tagger, notes);
        self.clause_start = next_clause;
        if !self.agents.is_empty() {
            self.stale = std::mem::take(&mut self.agents);
        }
    }

    /// A task word: the predicates of its clause waiting for one that it fits take it.
    fn resolve_pending(&mut self, tagger: &Tagger, task: &Name) {
        let (fit, rest): (Vec<_>, Vec<_>) = std::mem::take(&mut self.pending).into_iter().partition(|p| tagger.options(&p.agent.0, &p.place.0).iter().any(|t| *t == *task));
        self.pending = rest;
        for p in fit {
            self.put(task.clone(), p);
        }
    }

    /// The clause is over: what still waits for a task takes the last one said, if it fits.
    fn finish_pending(&mut self, tagger: &Tagger, notes: &mut Vec<String>) {
        for p in std::mem::take(&mut self.pending) {
            let options = tagger.options(&p.agent.0, &p.place.0);
            match &self.task {
                Some(t) if options.contains(t) => {
                    let t = t.clone();
                    self.put(t, p);
                }
                _ => {
                    let mut names: Vec<&str> = tagger.predicates.iter().filter(|q| options.iter().any(|o| **o == ***q)).map(String::as_str).collect();
                    names.dedup();
                    notes.push(format!("{} at {} could be {} and no task word says which", p.agent.0, p.place.0, names.join(" or ")));
                }
            }
        }
    }

    fn put(&mut self, task: Name, p: Pending) {
        let ((agent, agent_span), (place, span)) = (p.agent, p.place);
        let predicate = Said { task, agent, place };
        let whole = if p.place_first { (span.0, agent_span.1) } else { (agent_span.0.min(span.0), span.1.max(agent_span.1)) };
        let set = &mut self.sets[p.set];
        if !set.iter().any(|(q, _)| *q == predicate) {
            set.push((predicate, whole));
        }
    }

    /// Opens the line's first set when something first goes into one (every `Pending` and
    /// `waiting` set index points into an open set).
    fn ensure_a_set(&mut self) {
        if self.sets.is_empty() {
            self.sets.push(Vec::new());
        }
    }

    /// "then": what follows goes into the set after the current one.
    fn next_set(&mut self) {
        let waits_here = self.waiting.iter().any(|w| w.2 == self.cursor);
        if waits_here || self.sets.get(self.cursor).is_some_and(|s| !s.is_empty()) {
            self.cursor += 1;
            self.sets.insert(self.cursor, Vec::new());
        }
    }

    /// "after": what follows goes into a set before the current one — or, when nothing came
    /// yet ("after the robot checks B, the medics go in"), the clause that follows comes first
    /// and the next one after it.
    fn earlier_set(&mut self) {
        if self.sets.get(self.cursor).is_some_and(|s| !s.is_empty()) {
            self.sets.insert(self.cursor, Vec::new());
        } else {
            self.then_after_clause = true;
        }
    }

    /// Each current agent at `place`, with the task its clause has said, or the only one that
    /// fits; else it waits for the clause's task word.
    fn emit_for(&mut self, tagger: &Tagger, place: &Name, span: (usize, usize), notes: &mut Vec<String>, place_first: bool) {
        // By index: nothing below changes the agents, and a clone of the list a place is an
        // allocation a predicate.
        for k in 0..self.agents.len() {
            let (agent, agent_span) = self.agents[k].clone();
            let options = tagger.options(&agent, place);
            if options.is_empty() {
                notes.push(format!("no task of the mission takes {agent} to {place}"));
                continue;
            }
            let said_here = self.task_at.is_some_and(|at| at >= self.clause_start);
            self.ensure_a_set();
            let p = Pending { agent: (agent, agent_span), place: (place.clone(), span), set: self.cursor, place_first };
            match &self.task {
                _ if options.len() == 1 => {
                    let only = options[0].clone();
                    self.put(only, p);
                }
                Some(t) if said_here && options.contains(t) => {
                    let t = t.clone();
                    self.put(t, p);
                }
                _ => self.pending.push(p),
            }
        }
    }
}

/// A chat transcript tagged line by line: for each line of the text, `None` for a blank or
/// comment line, else the message and what the tagger made of it.
pub fn tag_transcript<'a>(tagger: &Tagger, lines: &'a [Option<protocol::ChatLine>]) -> Vec<Option<(&'a protocol::ChatLine, Result<Tagged, Untagged>)>> {
    lines.iter().map(|l| l.as_ref().map(|l| (l, tagger.tag(&l.text)))).collect()
}

/// The dialogue of a tagged transcript: one utterance per tagged line (labelled `L<line>`),
/// with its act; untagged lines give none.
pub fn dialogue_of(tagged: &[Option<(&protocol::ChatLine, Result<Tagged, Untagged>)>]) -> protocol::Dialogue {
    protocol::Dialogue::new(
        tagged
            .iter()
            .flatten()
            .filter_map(|(l, t)| {
                let t = t.as_ref().ok()?;
                Some(protocol::DialogueLine { label: Some(format!("L{}", l.line)), act: Some(t.act), utterance: t.utterance.clone(), line: l.line })
            })
            .collect(),
    )
}

impl Tagged {
    /// The line in the dialogue notation with its act: `[propose]: ({ST(rr,B)})`.
    pub fn notation(&self) -> String {
        format!("[{}]: {}", self.act, self.utterance)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    /// What the tagger did before the deletion index: every fuzzy word of a length near the
    /// line's word, by length and then id.
    fn scan(t: &Tagger, lower: &str) -> Vec<usize> {
        let n = lower.chars().count();
        let mut out = Vec::new();
        for m in n.saturating_sub(2)..=n + 2 {
            let allowed = edits_allowed(m);
            if n.abs_diff(m) > allowed {
                continue;
            }
            for (id, w) in t.words.iter().enumerate() {
                if w.fuzzy && w.lower.chars().count() == m && cues::is_misspelling(lower, &w.lower, allowed) {
                    out.push(id);
                }
            }
        }
        out
    }

    /// A word and its misspellings of one and two edits: letters dropped, swapped, replaced
    /// and added.
    fn variants(word: &str) -> Vec<String> {
        let c: Vec<char> = word.chars().collect();
        let mut one = vec![word.to_string()];
        for i in 0..c.len() {
            let mut v = c.clone();
            v.remove(i);
            one.push(v.into_iter().collect());
            let mut v = c.clone();
            v[i] = if v[i] == 'e' { 'a' } else { 'e' };
            one.push(v.into_iter().collect());
            let mut v = c.clone();
            v.insert(i, 'o');
            one.push(v.into_iter().collect());
            if i + 1 < c.len() {
                let mut v = c.clone();
                v.swap(i, i + 1);
                one.push(v.into_iter().collect());
            }
        }
        let mut two = Vec::new();
        for v in &one {
            let d: Vec<char> = v.chars().collect();
            for i in (0..d.len()).step_by(2) {
                let mut w = d.clone();
                w.remove(i);
                two.push(w.into_iter().collect());
                if i + 1 < d.len() {
                    let mut w = d.clone();
                    w.swap(i, i + 1);
                    two.push(w.into_iter().collect());
                }
            }
        }
        one.extend(two);
        one
    }

    #[test]
    fn the_deletion_index_finds_what_a_scan_of_the_vocabulary_would() {
        let mut compared = 0;
        for mission in ["rescue", "flood"] {
            let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../missions").join(mission);
            let t = Tagger::new(&Mission::load(dir).unwrap()).unwrap();
            let mut found = 0;
            for w in t.words.iter().filter(|w| w.fuzzy) {
                for v in variants(&w.lower) {
                    let indexed: Vec<usize> = t
                        .fuzzy
                        .candidates(&v)
                        .into_iter()
                        .filter(|&(id, allowed)| cues::is_misspelling(&v, &t.words[id].lower, allowed))
                        .map(|(id, _)| id)
                        .collect();
                    let scanned = scan(&t, &v);
                    assert_eq!(indexed, scanned, "{mission}: {v:?} (a variant of {:?})", w.lower);
                    found += scanned.len();
                    compared += 1;
                }
            }
            assert!(found > 1000, "{mission}: the variants matched only {found} words");
        }
        assert!(compared > 10_000, "only {compared} words compared");
    }
}
