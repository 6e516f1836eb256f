//! Chat transcripts for evaluating a tagger: each structured utterance of a corpus session
//! written as a line of English, in the mission's own words (`[vocabulary]`), with the
//! utterance and its dialogue act kept as the gold tags.
//!
//! The English varies as teams' does: several phrasings per construction, the objects' every
//! synonym (and their aliases), fillers and hedges, misspellings (≈4% of longer words), and
//! pronouns ("there", "that room") where a place was just said — a pronoun's predicate stays in
//! the gold, so a tagger that cannot resolve it loses recall there. Rejections ("not d2 to the
//! mill") are written for the utterances that mention a single thing the final plan does not
//! hold, summaries for walkthroughs late in the session, acceptances for some single
//! mentions of what it does hold.
//!
//! The phrasings come in twenty-nine families ([`Phrasings`]): `Dev`, the constructions a tagger
//! may be written against, and twenty-eight written apart from it (other clause shapes, other
//! ordering and act words, places before agents, unknown verbs). `Heldout`, `Fresh`, `Blind`,
//! `Unseen` (arrows and roster shorthand, verb-first calls to an agent, places handed to an agent),
//! `Sixth` (places that fall to an agent, dispatches, "is to" and "ought to" orders, numbered
//! phases, "subsequently" and "in tandem"), `Seventh` (agents stationed at, rushed toward or
//! owning a place, "@" shorthand, "must", "has to" and "tell ... to" orders, volunteers,
//! numbered waves, "in turn" and "side by side") and `Eighth` (places handled by an agent in
//! the passive, radio-style calls by name to proceed, places handed over as "yours", "'s got"
//! with the task in brackets, dashed roster lines, "over at" and "on ... duty" shorthand, "we'll
//! want", numbered rounds, "during which", "likewise" and "//" between simultaneous clauses,
//! "and only then" and full stops between sets) and `Ninth` (places named first with the agent
//! in a relative clause, "... is what X is doing" and "... is where X belongs", radio calls that
//! end "how copy", agents "pencilled in", a non-native "we use X for", "=" shorthand, "|", "in
//! step" and "all the while" between simultaneous clauses, "whereupon", "hard on its heels" and
//! numbered stages between sets) and `Tenth` (questions whether an agent is free, "make sure"
//! orders, places "left to" an agent, agents "needed" at a place or who "ideally would" go, "can
//! you" calls to an agent, "as" and "on top of that" between simultaneous clauses, "by the time
//! they are through", "after they finish", "further on" and numbered shifts between sets, and
//! its own act words) and `Eleventh` (agents "en route", bracketed roster tags, places that
//! "need" an agent, "why not" questions, "'ll" contractions, "would help", "while that's going
//! on", "no need to wait" and "parallel to" between simultaneous clauses, "once we hear back",
//! "at that point", "on their return", "=>" and numbered legs in brackets between sets, and its
//! own act words) and `Twelfth` ("who's up for" questions answered with the agent, "go" orders,
//! place-first roster lines with a colon, agents who "offered to", "'s doing the ... at",
//! "could" questions, "during this", "simultaneous with that", "in that same stretch" and "along
//! with" between simultaneous clauses, "right after", "when they're done", "once we're past
//! that", "up next" and numbered batches in square brackets between sets, and its own act words)
//! and `Thirteenth` (agents reported as saying they can "reach" a place, hurried "pls ... thx"
//! requests, "can we spare" questions, agents "down for" a place, "supposed to" orders,
//! "someone's gotta ..." answered with "that's you", "in one go", "in concert", "coinciding with
//! that" and "jointly" between simultaneous clauses, "ticked off", "on the back of that", "in the
//! bag", "moving on" and passes numbered with ordinals between sets, and its own act words) and
//! `Fourteenth` (agents "redirected" to a place, "earmarked", "tapped" or "heading out", agents
//! who "would be good" for a place, "jump on" it or are "itching to" act, "the whole time", "in
//! the interim", "for as long as that lasts" and "in unison" between simultaneous clauses, "post
//! that", "that accomplished", "that behind us", "when that concludes" and segments numbered "n
//! of k" between sets, and its own act words) and `Fifteenth` (its own assignment verbs,
//! joiners, order words, step numbering and act words), `Sixteenth`, `Seventeenth`,
//! `Eighteenth`, `Nineteenth`, `Twentieth`, `TwentyFirst`, `TwentySecond`, `TwentyThird`,
//! `TwentyFourth`, `TwentyFifth`, `TwentySixth`, `TwentySeventh` and `TwentyEighth` (likewise
//! their own assignment verbs, joiners, order words, step numbering and act words) were each
//! scored blind before the tagger was corrected on what they showed, so the tagger has now been
//! corrected on all twenty-seven. Only the latest, `TwentyNinth` (written without reading the
//! tagger after it was corrected on `TwentyEighth`, likewise with its own assignment verbs,
//! joiners, order words, step numbering and act words), is still held out.

use mission::Mission;
use protocol::{Act, Predicate, Utterance};
use rand::seq::IndexedRandom;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use crate::corpus::Session;

/// Which family of phrasings to write with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phrasings {
    Dev,
    Heldout,
    /// A third family, written after the tagger had been corrected on `Heldout`'s failures and
    /// scored once.
    Fresh,
    /// A fourth, written before the tagger was corrected on what `Fresh` showed (a verb before
    /// the agent read as a modifier), to score that correction blind.
    Blind,
    /// A fifth family, written without reading the tagger, after the tagger had been corrected
    /// on `Blind`; the tagger has since been corrected on it too.
    Unseen,
    /// A sixth family, written without reading the tagger while it was being corrected on
    /// `Unseen`; scored blind once, the tagger has since been corrected on it too.
    Sixth,
    /// A seventh family, written without reading the tagger after it was corrected on `Sixth`;
    /// scored blind once, the tagger has since been corrected on it too.
    Seventh,
    /// An eighth family, written without reading the tagger after it was corrected on
    /// `Seventh`; scored blind once, the tagger has since been corrected on it too.
    Eighth,
    /// A ninth family, written without reading the tagger after it was corrected on `Eighth`;
    /// scored blind once, the tagger has since been corrected on it too.
    Ninth,
    /// A tenth family, written without reading the tagger after it was corrected on `Ninth`;
    /// scored blind once, the tagger has since been corrected on it too.
    Tenth,
    /// An eleventh family, written without reading the tagger after it was corrected on `Tenth`;
    /// scored blind once, the tagger has since been corrected on it too.
    Eleventh,
    /// A twelfth family, written without reading the tagger after it was corrected on
    /// `Eleventh`; scored blind once, the tagger has since been corrected on it too.
    Twelfth,
    /// A thirteenth family, written without reading the tagger after it was corrected on
    /// `Twelfth`; scored blind once, the tagger has since been corrected on it too.
    Thirteenth,
    /// A fourteenth family, written without reading the tagger after it was corrected on
    /// `Thirteenth`; scored blind once, the tagger has since been corrected on it too.
    Fourteenth,
    /// A fifteenth family, written without reading the tagger after it was corrected on
    /// `Fourteenth`; scored blind once, the tagger has since been corrected on it too.
    Fifteenth,
    /// A sixteenth family, written without reading the tagger after it was corrected on
    /// `Fifteenth`; scored blind once, the tagger has since been corrected on it too.
    Sixteenth,
    /// A seventeenth family, written without reading the tagger after it was corrected on
    /// `Sixteenth`; scored blind once, the tagger has since been corrected on it too.
    Seventeenth,
    /// An eighteenth family, written without reading the tagger after it was corrected on
    /// `Seventeenth`; scored blind once, the tagger has since been corrected on it too.
    Eighteenth,
    /// A nineteenth family, written without reading the tagger after it was corrected on
    /// `Eighteenth`; scored blind once, the tagger has since been corrected on it too.
    Nineteenth,
    /// A twentieth family, written without reading the tagger after it was corrected on
    /// `Nineteenth`; scored blind once, the tagger has since been corrected on it too.
    Twentieth,
    /// A twenty-first family, written without reading the tagger after it was corrected on
    /// `Twentieth`; scored blind once, the tagger has since been corrected on it too.
    TwentyFirst,
    /// A twenty-second family, written without reading the tagger after it was corrected on
    /// `TwentyFirst`; scored blind once, the tagger has since been corrected on it too.
    TwentySecond,
    /// A twenty-third family, written without reading the tagger after it was corrected on
    /// `TwentySecond`; scored blind once, the tagger has since been corrected on it too.
    TwentyThird,
    /// A twenty-fourth family, written without reading the tagger after it was corrected on
    /// `TwentyThird`; scored blind once, the tagger has since been corrected on it too.
    TwentyFourth,
    /// A twenty-fifth family, written without reading the tagger after it was corrected on
    /// `TwentyFourth`; scored blind once, the tagger has since been corrected on it too.
    TwentyFifth,
    /// A twenty-sixth family, written without reading the tagger after it was corrected on
    /// `TwentyFifth`; scored blind once, the tagger has since been corrected on it too.
    TwentySixth,
    /// A twenty-seventh family, written without reading the tagger after it was corrected on
    /// `TwentySixth`; scored blind once, the tagger has since been corrected on it too.
    TwentySeventh,
    /// A twenty-eighth family, written without reading the tagger after it was corrected on
    /// `TwentySeventh`; scored blind once, the tagger has since been corrected on it too.
    TwentyEighth,
    /// A twenty-ninth family, written without reading the tagger after it was corrected on
    /// `TwentyEighth`: the only one held out now.
    TwentyNinth,
}

impl Phrasings {
    /// Every family by its name on the command line, the one still held out first.
    pub const ALL: [(&'static str, Phrasings); 29] = [
        ("twenty-ninth", Phrasings::TwentyNinth),
        ("twenty-eighth", Phrasings::TwentyEighth),
        ("twenty-seventh", Phrasings::TwentySeventh),
        ("twenty-sixth", Phrasings::TwentySixth),
        ("twenty-fifth", Phrasings::TwentyFifth),
        ("twenty-fourth", Phrasings::TwentyFourth),
        ("twenty-third", Phrasings::TwentyThird),
        ("twenty-second", Phrasings::TwentySecond),
        ("twenty-first", Phrasings::TwentyFirst),
        ("twentieth", Phrasings::Twentieth),
        ("nineteenth", Phrasings::Nineteenth),
        ("eighteenth", Phrasings::Eighteenth),
        ("seventeenth", Phrasings::Seventeenth),
        ("sixteenth", Phrasings::Sixteenth),
        ("fifteenth", Phrasings::Fifteenth),
        ("fourteenth", Phrasings::Fourteenth),
        ("thirteenth", Phrasings::Thirteenth),
        ("twelfth", Phrasings::Twelfth),
        ("eleventh", Phrasings::Eleventh),
        ("tenth", Phrasings::Tenth),
        ("ninth", Phrasings::Ninth),
        ("eighth", Phrasings::Eighth),
        ("seventh", Phrasings::Seventh),
        ("sixth", Phrasings::Sixth),
        ("unseen", Phrasings::Unseen),
        ("blind", Phrasings::Blind),
        ("fresh", Phrasings::Fresh),
        ("heldout", Phrasings::Heldout),
        ("dev", Phrasings::Dev),
    ];

    /// The family of that name.
    pub fn named(name: &str) -> Option<Phrasings> {
        Phrasings::ALL.iter().find(|(n, _)| *n == name).map(|&(_, p)| p)
    }
}

/// One chat line and its gold tags.
#[derive(Debug, Clone, PartialEq)]
pub struct ChatLine {
    pub speaker: String,
    pub text: String,
    pub utterance: Utterance,
    pub act: Act,
}

const SPEAKERS: &[&str] = &["alice", "bo", "chen", "dana", "eli"];

struct Words<'a> {
    mission: &'a Mission,
}

impl Words<'_> {
    /// A phrase for an object alias or wildcard: one of its vocabulary phrases, or the alias.
    fn name(&self, alias: &str, rng: &mut Pcg64) -> String {
        let v = self.mission.vocabulary();
        let phrases = v.objects.iter().chain(&v.wildcards).find(|(a, _)| a.eq_ignore_ascii_case(alias)).map(|(_, p)| p.as_slice()).unwrap_or(&[]);
        if phrases.is_empty() || rng.random_bool(0.1) {
            return alias.to_string();
        }
        phrases.choose(rng).expect("not empty").clone()
    }

    /// A task word for a predicate abbreviation, if the vocabulary has one.
    fn verb(&self, abbreviation: &str, rng: &mut Pcg64) -> Option<String> {
        let v = self.mission.vocabulary();
        let phrases = v.predicates.iter().find(|(a, _)| a.eq_ignore_ascii_case(abbreviation))?.1.as_slice();
        phrases.choose(rng).cloned()
    }
}

/// Writes every utterance of `session` as one chat line.
pub fn render(mission: &Mission, session: &Session, phrasings: Phrasings, seed: u64) -> Vec<ChatLine> {
    let mut rng = Pcg64::seed_from_u64(seed ^ 0x63686174);
    let words = Words { mission };
    let lines = session.dialogue.lines();
    let n = lines.len();
    lines
        .iter()
        .enumerate()
        .map(|(i, l)| {
            let u = &l.utterance;
            let single = u.steps().len() == 1 && u.steps()[0].len() == 1;
            let in_truth = |p: &Predicate| session.truth.steps().iter().flatten().any(|q| q == p);
            let act = if single && !in_truth(&u.steps()[0][0]) && rng.random_bool(0.6) {
                Act::Reject
            } else if u.steps().len() >= 2 && i + 3 >= n && rng.random_bool(0.7) {
                Act::Summary
            } else if single && in_truth(&u.steps()[0][0]) && rng.random_bool(0.2) {
                Act::Accept
            } else {
                Act::Propose
            };
            let text = line(&words, u, act, phrasings, &mut rng);
            ChatLine { speaker: SPEAKERS.choose(&mut rng).expect("speakers").to_string(), text, utterance: u.clone(), act }
        })
        .collect()
}

/// One clause: `agent` doing `abbreviation` at each of `places` (one set). Where the mission
/// has one task only (the rescue's `ST`) the task word may be left out.
fn clause(w: &Words, agent: &str, abbreviation: &str, places: &[String], ph: Phrasings, rng: &mut Pcg64, pronoun_ok: bool) -> String {
    let who = w.name(agent, rng);
    let list = join_list(&places.iter().map(|p| w.name(p, rng)).collect::<Vec<_>>(), rng);
    let list = if pronoun_ok && places.len() == 1 && rng.random_bool(0.35) { ["there", "that room", "it"].choose(rng).expect("pronouns").to_string() } else { list };
    let one_task = w.mission.abbreviations().len() == 1;
    let verb = w.verb(abbreviation, rng).unwrap_or_else(|| "to".into());
    match ph {
        Phrasings::Dev => match rng.random_range(0..4) {
            0 if one_task => format!("{who} to {list}"),
            1 if one_task => format!("send {who} to {list}"),
            1 => format!("send {who} to {verb} {list}"),
            3 if one_task => format!("{who} goes to {list}"),
            3 => format!("{who} will {verb} {list}"),
            _ => format!("{who} {verb} {list}"),
        },
        Phrasings::Heldout => match rng.random_range(0..5) {
            0 => format!("let's have {who} {verb} {list}"),
            1 if one_task => format!("{list} for {who}"),
            1 => format!("{list} for {who} to {verb}"),
            2 => format!("how about {who} {verb} {list}?"),
            3 => format!("{who} should {verb} {list}"),
            _ => format!("I'd get {who} to {verb} {list}"),
        },
        Phrasings::Blind => match rng.random_range(0..6) {
            0 if one_task => format!("assign {who} to {list}"),
            0 => format!("assign {who} to {verb} {list}"),
            1 if one_task => format!("{who} takes care of {list}"),
            1 => format!("{who} should really {verb} {list}"),
            2 if one_task => format!("have {who} go to {list}"),
            2 => format!("have {who} {verb} {list}"),
            3 => format!("okay {who} you {verb} {list}"),
            4 if one_task => format!("task for {who} is {list}"),
            4 => format!("next job for {who} is to {verb} {list}"),
            _ => format!("I want {who} at {list}"),
        },
        Phrasings::Fresh => match rng.random_range(0..6) {
            0 if one_task => format!("{who} can take {list}"),
            0 => format!("{who} can {verb} {list}"),
            1 if one_task => format!("put {who} on {list}"),
            1 => format!("we need {who} to {verb} {list}"),
            2 => format!("{who}, please {verb} {list}"),
            3 if one_task => format!("{who} heads over to {list}"),
            3 => format!("{who} is going to {verb} {list}"),
            4 => format!("what if {who} did {list}"),
            _ => format!("{who} is on {list}"),
        },
        Phrasings::Unseen => match rng.random_range(0..6) {
            0 if one_task => format!("{who} -> {list}"),
            0 => format!("{who} -> {verb} {list}"),
            1 if one_task => format!("get {who} over to {list}"),
            1 => format!("ask {who} to {verb} {list}"),
            2 if one_task => format!("{who} covers {list}"),
            2 => format!("{who} needs to {verb} {list}"),
            3 => format!("{verb} {list}, {who}"),
            4 if one_task => format!("{list} goes to {who}"),
            4 => format!("{who} to {verb} {list}"),
            _ if one_task => format!("{who} into {list}"),
            _ => format!("let {who} {verb} {list}"),
        },
        Phrasings::Sixth => match rng.random_range(0..6) {
            0 if one_task => format!("{who} gets {list}"),
            0 => format!("{who} gets to {verb} {list}"),
            1 if one_task => format!("dispatch {who} to {list}"),
            1 => format!("{who} ought to {verb} {list}"),
            2 if one_task => format!("{who} makes for {list} asap"),
            2 => format!("{who}: {verb} {list} asap"),
            3 if one_task => format!("{list} falls to {who}"),
            3 => format!("{who} will be the one to {verb} {list}"),
            4 if one_task => format!("move {who} to {list}"),
            4 => format!("{who}'s task: {verb} {list}"),
            _ => format!("{who} is to {verb} {list}"),
        },
        Phrasings::Seventh => match rng.random_range(0..6) {
            0 if one_task => format!("{who} owns {list}"),
            0 => format!("{who} must {verb} {list}"),
            1 if one_task => format!("station {who} at {list}"),
            1 => format!("tell {who} to {verb} {list}"),
            2 if one_task => format!("{who} @ {list}, pronto"),
            2 => format!("{who} has to {verb} {list}, pronto"),
            3 if one_task => format!("{list} is {who}'s responsibility"),
            3 => format!("{who} is best placed to {verb} {list}"),
            4 if one_task => format!("rush {who} toward {list}"),
            4 => format!("{who} volunteers to {verb} {list}"),
            _ => format!("{who} is our pick to {verb} {list}"),
        },
        Phrasings::Eighth => match rng.random_range(0..6) {
            0 if one_task => format!("{list} handled by {who}"),
            0 => format!("{list} to be {verb} by {who}"),
            1 if one_task => format!("{who}, proceed to {list}"),
            1 => format!("{who}, proceed and {verb} {list}"),
            2 if one_task => format!("{list} is yours, {who}"),
            2 => format!("{list} is yours to {verb}, {who}"),
            3 if one_task => format!("{who}'s got {list}"),
            3 => format!("{who}'s got {list} ({verb})"),
            4 if one_task => format!("{who} over at {list}"),
            4 => format!("{who} - {list} - {verb}"),
            _ if one_task => format!("we'll want {who} in {list}"),
            _ => format!("{who} on {verb} duty at {list}"),
        },
        Phrasings::Ninth => match rng.random_range(0..6) {
            0 if one_task => format!("{list}, which {who} is gonna be working"),
            0 => format!("{list}, which {who} is gonna {verb}"),
            1 if one_task => format!("{list} is where {who} belongs"),
            1 => format!("{verb} {list} is what {who} is doing"),
            2 if one_task => format!("{who}, push to {list}, how copy"),
            2 => format!("{who}, {verb} {list}, how copy"),
            3 if one_task => format!("{who} pencilled in for {list}"),
            3 => format!("{who} is pencilled in to {verb} {list}"),
            4 if one_task => format!("we use {who} in {list}"),
            4 => format!("we use {who} for {verb} {list}"),
            _ if one_task => format!("{list} = {who}"),
            _ => format!("{who} = {verb} {list}"),
        },
        Phrasings::Tenth => match rng.random_range(0..6) {
            0 if one_task => format!("is {who} free for {list}?"),
            0 => format!("is {who} free to {verb} {list}?"),
            1 if one_task => format!("make sure {who} gets to {list}"),
            1 => format!("make sure {who} {verb} {list}"),
            2 if one_task => format!("{list} is left to {who}"),
            2 => format!("{list} is left for {who} to {verb}"),
            3 if one_task => format!("ideally {who} would be in {list}"),
            3 => format!("ideally {who} would {verb} {list}"),
            4 if one_task => format!("{who} is needed at {list}"),
            4 => format!("{who} is needed to {verb} {list}"),
            _ if one_task => format!("{who}, can you make your way to {list}?"),
            _ => format!("{who}, can you {verb} {list}?"),
        },
        Phrasings::Eleventh => match rng.random_range(0..6) {
            0 if one_task => format!("{who} en route to {list}"),
            0 => format!("{who} en route to {verb} {list}"),
            1 if one_task => format!("[{who}] {list}"),
            1 => format!("[{who}] {verb} {list}"),
            2 if one_task => format!("{list} needs {who}"),
            2 => format!("{list} needs {who} to {verb}"),
            3 if one_task => format!("why not {who} in {list}?"),
            3 => format!("why doesn't {who} {verb} {list}?"),
            4 if one_task => format!("{who}'ll do {list}"),
            4 => format!("{who}'ll {verb} {list}"),
            _ if one_task => format!("{who} going into {list} would help"),
            _ => format!("{who} {verb} {list} would help"),
        },
        Phrasings::Twelfth => match rng.random_range(0..6) {
            0 if one_task => format!("who's up for {list}? {who}"),
            0 => format!("who's up for {verb} {list}? {who}"),
            1 if one_task => format!("{who}, go take {list}"),
            1 => format!("{who}, go {verb} {list}"),
            2 if one_task => format!("{list}: {who}"),
            2 => format!("{list}: {who} to {verb}"),
            3 if one_task => format!("{who} offered to do {list}"),
            3 => format!("{who} offered to {verb} {list}"),
            4 if one_task => format!("{who}'s doing {list}"),
            4 => format!("{who}'s doing the {verb} at {list}"),
            _ if one_task => format!("could {who} manage {list}?"),
            _ => format!("could {who} {verb} {list}?"),
        },
        Phrasings::Thirteenth => match rng.random_range(0..6) {
            0 if one_task => format!("{who} says they can reach {list}"),
            0 => format!("{who} says they can {verb} {list}"),
            1 if one_task => format!("{who} pls hit {list} thx"),
            1 => format!("{who} pls {verb} {list} thx"),
            2 if one_task => format!("can we spare {who} for {list}?"),
            2 => format!("can we spare {who} to {verb} {list}?"),
            3 if one_task => format!("I've got {who} down for {list}"),
            3 => format!("I've got {who} down to {verb} {list}"),
            4 if one_task => format!("{who} is supposed to be at {list}"),
            4 => format!("{who} is supposed to {verb} {list}"),
            _ if one_task => format!("someone's gotta get down to {list}, {who} that's you"),
            _ => format!("someone's gotta {verb} {list}, {who} that's you"),
        },
        Phrasings::Fourteenth => match rng.random_range(0..6) {
            0 if one_task => format!("redirect {who} to {list}"),
            0 => format!("redirect {who} to {verb} {list}"),
            1 if one_task => format!("{who} would be good for {list}"),
            1 => format!("{who} would be good to {verb} {list}"),
            2 if one_task => format!("{who} is earmarked for {list}"),
            2 => format!("{who} is earmarked to {verb} {list}"),
            3 if one_task => format!("tap {who} for {list}"),
            3 => format!("tap {who} to {verb} {list}"),
            4 if one_task => format!("{who} is heading out to {list}"),
            4 => format!("{who} is heading out to {verb} {list}"),
            _ if one_task => format!("{who} jumps on {list}"),
            _ => format!("{who} is itching to {verb} {list}"),
        },
        Phrasings::Fifteenth => match rng.random_range(0..7) {
            0 if one_task => format!("detail {who} to {list}"),
            0 => format!("detail {who} to {verb} {list}"),
            1 if one_task => format!("{who} takes point on {list}"),
            1 => format!("{who} takes point: {verb} {list}"),
            2 if one_task => format!("for {list} we take {who}, yes?"),
            2 => format!("for {verb} {list} we take {who}, yes?"),
            3 if one_task => format!("requesting {who} at {list}"),
            3 => format!("requesting {who} to {verb} {list}"),
            4 if one_task => format!("{who} can swing by {list}"),
            4 => format!("{who} can swing by and {verb} {list}"),
            5 if one_task => format!("slot {who} into {list}"),
            5 => format!("slot {who} in to {verb} {list}"),
            _ if one_task => format!("{who} inbound {list}"),
            _ => format!("{who} inbound to {verb} {list}"),
        },
        Phrasings::Sixteenth => match rng.random_range(0..7) {
            0 if one_task => format!("commit {who} to {list}"),
            0 => format!("commit {who} to {verb} {list}"),
            1 if one_task => format!("{who} relocating to {list}"),
            1 => format!("{who} relocating to {verb} {list}"),
            2 if one_task => format!("{who} is going in direction of {list}"),
            2 => format!("{who} is in charge to {verb} {list}"),
            3 if one_task => format!("{who}'s patch: {list}"),
            3 => format!("{who}'s patch: {verb} {list}"),
            4 if one_task => format!("{who} rolls to {list}"),
            4 => format!("{who} rolls out to {verb} {list}"),
            5 if one_task => format!("{who}, make tracks for {list}"),
            5 => format!("{who}, get cracking and {verb} {list}"),
            _ if one_task => format!("{who} shall attend {list}"),
            _ => format!("{who} shall {verb} {list}"),
        },
        Phrasings::Seventeenth => match rng.random_range(0..7) {
            0 if one_task => format!("{who} hustles over to {list}"),
            0 => format!("{who} hustles over to {verb} {list}"),
            1 if one_task => format!("ship {who} off to {list}"),
            1 => format!("ship {who} off to {verb} {list}"),
            2 if one_task => format!("{who} is allocated to {list}"),
            2 => format!("{who} is allocated to {verb} {list}"),
            3 if one_task => format!("we give {list} to {who}"),
            3 => format!("we give {list} to {who} for {verb}"),
            4 if one_task => format!("reposition {who} to {list}"),
            4 => format!("reposition {who} to {verb} {list}"),
            5 if one_task => format!("{who} wanna grab {list}?"),
            5 => format!("{who} wanna {verb} {list}?"),
            _ if one_task => format!("{who}'s on the hook for {list}"),
            _ => format!("{who}'s on the hook to {verb} {list}"),
        },
        Phrasings::Eighteenth => match rng.random_range(0..8) {
            0 if one_task => format!("{who} makes a beeline for {list}"),
            0 => format!("{who} makes a beeline to {verb} {list}"),
            1 if one_task => format!("{who}, peel off to {list}"),
            1 => format!("{who}, peel off and {verb} {list}"),
            2 if one_task => format!("{who} is lined up for {list}"),
            2 => format!("{who} is lined up to {verb} {list}"),
            3 if one_task => format!("park {who} at {list}"),
            3 => format!("lend {who} out to {verb} {list}"),
            4 if one_task => format!("{who} calls dibs on {list}"),
            4 => format!("{who} calls dibs: {verb} {list}"),
            5 if one_task => format!("{who}, {list}, acknowledge"),
            5 => format!("{who}, {verb} {list}, acknowledge"),
            6 if one_task => format!("would {who} be willing to take {list}?"),
            6 => format!("would {who} be willing to {verb} {list}?"),
            _ if one_task => format!("{who} signs up for {list}"),
            _ => format!("{who} signs up to {verb} {list}"),
        },
        Phrasings::Nineteenth => match rng.random_range(0..9) {
            0 if one_task => format!("{who} is being sent across to {list}"),
            0 => format!("{who} is being sent across to {verb} {list}"),
            1 if one_task => format!("{list} is down to {who}"),
            1 => format!("{list} is down to {who} to {verb}"),
            2 if one_task => format!("{who}, head on over to {list}"),
            2 => format!("{who}, head on over and {verb} {list}"),
            3 if one_task => format!("the way things stand, I'd like {who} to get across to {list}"),
            3 => format!("the way things stand, I'd like {who} to {verb} {list}"),
            4 if one_task => format!("{who}, {list} is a go, over"),
            4 => format!("{who}, {verb} {list} is a go, over"),
            5 if one_task => format!("{who} can nip round to {list}"),
            5 => format!("{who} can nip round and {verb} {list}"),
            6 if one_task => format!("over to {list} goes {who}"),
            6 => format!("off to {verb} {list} goes {who}"),
            7 if one_task => format!("let's get {who} moving toward {list}"),
            7 => format!("let's get {who} moving to {verb} {list}"),
            _ if one_task => format!("send word to {who}: get along to {list}"),
            _ => format!("send word to {who}: {verb} {list}"),
        },
        Phrasings::Twentieth => match rng.random_range(0..10) {
            0 if one_task => format!("{who} is being posted to {list}"),
            0 => format!("{who} is being posted to {verb} {list}"),
            1 if one_task => format!("{list} will be manned by {who}"),
            1 => format!("{list} will be {verb} by {who}"),
            2 if one_task => format!("control to {who}: Oscar Mike to {list}, standing by"),
            2 => format!("control to {who}: {verb} {list}, standing by"),
            3 if one_task => format!("given how things are looking, the sensible move is for {who} to make the trip to {list}"),
            3 => format!("given how things are looking, the sensible move is for {who} to {verb} {list}"),
            4 if one_task => format!("{who} can duck over to {list}"),
            4 => format!("{who} can duck over and {verb} {list}"),
            5 if one_task => format!("{who} otw to {list} rn"),
            5 => format!("{who} otw to {verb} {list} rn"),
            6 if one_task => format!("for {list}, {who} gets the nod"),
            6 => format!("to {verb} {list}, {who} gets the nod"),
            7 if one_task => format!("{who}, beat feet to {list}"),
            7 => format!("{who}, beat feet and {verb} {list}"),
            8 if one_task => format!("scramble {who} to {list}"),
            8 => format!("scramble {who} to {verb} {list}"),
            _ if one_task => format!("{who}, fancy popping over to {list}?"),
            _ => format!("{who}, fancy popping over to {verb} {list}?"),
        },
        Phrasings::TwentyFirst => match rng.random_range(0..11) {
            0 if one_task => format!("steer {who} through to {list}"),
            0 => format!("steer {who} through to {verb} {list}"),
            1 if one_task => format!("{list} should be taken on by {who}"),
            1 => format!("{list} should get {verb} by {who}"),
            2 if one_task => format!("ops to {who}: transit to {list}, out"),
            2 => format!("ops to {who}: {verb} {list}, out"),
            3 if one_task => format!("weighing everything up, the best use of {who} right now would be getting over to {list}"),
            3 => format!("weighing everything up, the best use of {who} right now would be to {verb} {list}"),
            4 if one_task => format!("{who} can zip across to {list}"),
            4 => format!("{who} can zip across and {verb} {list}"),
            5 if one_task => format!("{who} shd get to {list} pdq, ty"),
            5 => format!("{who} shd {verb} {list} pdq, ty"),
            6 if one_task => format!("{who} is the obvious choice for {list}"),
            6 => format!("{who} is the obvious choice to {verb} {list}"),
            7 if one_task => format!("{who}, double-time to {list}"),
            7 => format!("{who}, double-time and {verb} {list}"),
            8 if one_task => format!("mobilise {who} to {list}"),
            8 => format!("mobilise {who} to {verb} {list}"),
            9 if one_task => format!("{who}, mind trotting along to {list}?"),
            9 => format!("{who}, mind trotting along to {verb} {list}?"),
            _ if one_task => format!("whisk {who} over to {list} on the double"),
            _ => format!("whisk {who} over to {verb} {list} on the double"),
        },
        Phrasings::TwentySecond => match rng.random_range(0..13) {
            0 if one_task => format!("delegate {list} to {who}"),
            0 => format!("delegate {verb} {list} to {who}"),
            1 if one_task => format!("{list} gets farmed out to {who}"),
            1 => format!("{list} gets farmed out to {who} to {verb}"),
            2 if one_task => format!("{who}, you are cleared through to {list}"),
            2 => format!("{who}, you are cleared to {verb} {list}"),
            3 if one_task => format!("it would be prudent for {who} to get themselves to {list}"),
            3 => format!("it would be prudent for {who} to {verb} {list}"),
            4 if one_task => format!("{who} has put their hand up for {list}"),
            4 => format!("{who} has put their hand up to {verb} {list}"),
            5 if one_task => format!("any chance {who} could get to {list}?"),
            5 => format!("any chance {who} could {verb} {list}?"),
            6 if one_task => format!("{who}, away ye go to {list}"),
            6 => format!("{who}, away ye go, {verb} {list}"),
            7 if one_task => format!("nominate {who} for {list}"),
            7 => format!("nominate {who} to {verb} {list}"),
            8 if one_task => format!("{who} is pegged for {list}"),
            8 => format!("{who} is pegged to {verb} {list}"),
            9 if one_task => format!("vector {who} onto {list}"),
            9 => format!("vector {who} in to {verb} {list}"),
            10 if one_task => format!("{list} sits within {who}'s remit"),
            10 => format!("{verb} {list} sits within {who}'s remit"),
            11 if one_task => format!("{who} takes {list} off our hands"),
            11 => format!("{who} takes {verb} {list} off our hands"),
            _ if one_task => format!("{who} is booked in for {list}"),
            _ => format!("{who} is booked in to {verb} {list}"),
        },
        Phrasings::TwentyThird => match rng.random_range(0..15) {
            0 if one_task => format!("{who}, command here - your AO is {list}"),
            0 => format!("{who}, command here - {verb} {list}"),
            1 if one_task => format!("{list} will be seen to by {who}"),
            1 => format!("on {list}, {who} will {verb}"),
            2 if one_task => format!("does {who} have capacity for {list}?"),
            2 => format!("does {who} have capacity to {verb} {list}?"),
            3 if one_task => format!("{who} will do the needful at {list}"),
            3 => format!("{who} will do the needful and {verb} {list}"),
            4 if one_task => format!("{who} is authorised to enter {list}"),
            4 => format!("{who} is authorised to {verb} {list}"),
            5 if one_task => format!("{who}, be a star and scoot to {list}"),
            5 => format!("{who}, be a star and {verb} {list}"),
            6 if one_task => format!("best bet for {list} is {who}"),
            6 => format!("best bet to {verb} {list} is {who}"),
            7 if one_task => format!("{who} can hotfoot it to {list}"),
            7 => format!("{who} can hotfoot it and {verb} {list}"),
            8 if one_task => format!("{list} <- {who}"),
            8 => format!("{verb} {list} <- {who}"),
            9 if one_task => format!("{list} comes under {who}"),
            9 => format!("{verb} {list} comes under {who}"),
            10 if one_task => format!("{who} might look in on {list}"),
            10 => format!("{who} might {verb} {list}"),
            11 if one_task => format!("{who} rotates into {list}"),
            11 => format!("{who} rotates in to {verb} {list}"),
            12 if one_task => format!("kindly {who} take up {list}"),
            12 => format!("kindly {who} {verb} {list}"),
            13 if one_task => format!("if {who} were to tackle {list} we'd be laughing"),
            13 => format!("if {who} were to {verb} {list} we'd be laughing"),
            _ if one_task => format!("{list} is on {who}'s plate"),
            _ => format!("{verb} {list} is on {who}'s plate"),
        },
        Phrasings::TwentyFourth => match rng.random_range(0..16) {
            0 if one_task => format!("{who} this is base, displace to {list}, break"),
            0 => format!("{who} this is base, {verb} {list}, break"),
            1 if one_task => format!("{list} is being picked up by {who}"),
            1 => format!("{verb} {list} is being picked up by {who}"),
            2 if one_task => format!("who better for {list} than {who}?"),
            2 => format!("who better to {verb} {list} than {who}?"),
            3 if one_task => format!("is possible for {who} being in {list}?"),
            3 => format!("is possible for {who} to {verb} {list}?"),
            4 if one_task => format!("yo {who}, ur turn 4 {list}"),
            4 => format!("yo {who}, ur turn 2 {verb} {list}"),
            5 if one_task => format!("{who}, would you ever run up to {list}?"),
            5 => format!("{who}, would you ever {verb} {list}?"),
            6 if one_task => format!("{who} is hereby charged with {list}"),
            6 => format!("{who} is hereby charged to {verb} {list}"),
            7 if one_task => format!("as for {list}, {who} has it in hand"),
            7 => format!("as for {verb} {list}, {who} has it in hand"),
            8 if one_task => format!("borrow {who} for {list}"),
            8 => format!("borrow {who} to {verb} {list}"),
            9 if one_task => format!("throw {who} at {list}"),
            9 => format!("throw {who} at the job: {verb} {list}"),
            10 if one_task => format!("{who} drew {list}"),
            10 => format!("{who} drew the straw to {verb} {list}"),
            11 if one_task => format!("shall we say {who} for {list}?"),
            11 => format!("shall we say {who} to {verb} {list}?"),
            12 if one_task => format!("all call signs, {who} inherits {list}"),
            12 => format!("all call signs, {who} inherits the order to {verb} {list}"),
            13 if one_task => format!("it'll be {who} turning up at {list}"),
            13 => format!("it'll be {who} turning up to {verb} {list}"),
            14 if one_task => format!("in {list} I am seeing {who}"),
            14 => format!("to {verb} {list} I am seeing {who}"),
            _ if one_task => format!("{list} is entrusted to {who}"),
            _ => format!("{verb} {list} is entrusted to {who}"),
        },
        Phrasings::TwentyFifth => match rng.random_range(0..17) {
            0 if one_task => format!("{list} ({who})"),
            0 => format!("{verb} {list} ({who})"),
            1 if one_task => format!("the smart money's on {who} for {list}"),
            1 => format!("the smart money's on {who} to {verb} {list}"),
            2 if one_task => format!("{list} has {who}'s name on it"),
            2 => format!("{verb} {list} has {who}'s name on it"),
            3 if one_task => format!("{who} it is, for {list}"),
            3 => format!("{who} it is, to {verb} {list}"),
            4 if one_task => format!("{list}, courtesy of {who}"),
            4 => format!("{verb} {list}, courtesy of {who}"),
            5 if one_task => format!("({who} crosses to {list})"),
            5 => format!("({who} crosses upstage to {verb} {list})"),
            6 if one_task => format!("{who} is welcome to mosey on to {list}"),
            6 => format!("{who} is welcome to {verb} {list}"),
            7 if one_task => format!("{who}, gonnae get yersel doon tae {list}"),
            7 => format!("{who}, gonnae {verb} {list}"),
            8 if one_task => format!("sharp-sharp, {who} pitches up at {list}"),
            8 => format!("sharp-sharp, {who} pitches up to {verb} {list}"),
            9 if one_task => format!("{who} quarterbacks {list}"),
            9 => format!("{who} quarterbacks the effort to {verb} {list}"),
            10 if one_task => format!("{who} is consigned to {list}"),
            10 => format!("{who} is consigned to {verb} {list}"),
            11 if one_task => format!("pair {who} with {list}"),
            11 => format!("pair {who} with {verb} {list}"),
            12 if one_task => format!("load {list} onto {who}"),
            12 => format!("load {verb} {list} onto {who}"),
            13 if one_task => format!("parachuting {who} into {list} is a slam dunk"),
            13 => format!("parachuting {who} in to {verb} {list} is a slam dunk"),
            14 if one_task => format!("unleash {who} on {list}"),
            14 => format!("unleash {who} to {verb} {list}"),
            15 if one_task => format!("bung {who} on {list}"),
            15 => format!("bung {who} in to {verb} {list}"),
            _ if one_task => format!("{list}? {who}'s cup of tea, that"),
            _ => format!("{verb} {list}? {who}'s cup of tea, that"),
        },
        Phrasings::TwentySixth => match rng.random_range(0..16) {
            0 if one_task => format!("{list} has been claimed by {who}"),
            0 => format!("{verb} {list} has been claimed by {who}"),
            1 if one_task => format!("{who} finna slide to {list}"),
            1 => format!("{who} finna {verb} {list}"),
            2 if one_task => format!("{who} :: {list}"),
            2 => format!("{who} :: {verb} {list}"),
            3 if one_task => format!("{who}'s ETA to {list}?"),
            3 => format!("{who}'s ETA to {verb} {list}?"),
            4 if one_task => format!("field {who} at {list}"),
            4 => format!("field {who} to {verb} {list}"),
            5 if one_task => format!("{list} - cue {who}"),
            5 => format!("{verb} {list} - cue {who}"),
            6 if one_task => format!("chalk up {who} for {list}"),
            6 => format!("chalk up {who} to {verb} {list}"),
            7 if one_task => format!("{who} receives {list}"),
            7 => format!("{who} receives instruction to {verb} {list}"),
            8 if one_task => format!("re {list}: DRI is {who}"),
            8 => format!("re {verb} {list}: DRI is {who}"),
            9 if one_task => format!("{list} is crying out for {who}"),
            9 => format!("{verb} {list} is crying out for {who}"),
            10 if one_task => format!("{who} snagged {list}"),
            10 => format!("{who} snagged the gig to {verb} {list}"),
            11 if one_task => format!("{list}, {who} - vamos"),
            11 => format!("{verb} {list}, {who} - vamos"),
            12 if one_task => format!("embed {who} at {list}"),
            12 => format!("embed {who} to {verb} {list}"),
            13 if one_task => format!("tagging in {who} for {list}"),
            13 => format!("tagging in {who} to {verb} {list}"),
            14 if one_task => format!("**{who}** {list}"),
            14 => format!("**{who}** {verb} {list}"),
            _ if one_task => format!("{list} - you able, {who}?"),
            _ => format!("{verb} {list} - you able, {who}?"),
        },
        Phrasings::TwentySeventh => match rng.random_range(0..19) {
            0 if one_task => format!("{list} awaits {who}"),
            0 => format!("{verb} {list} awaits {who}"),
            1 if one_task => format!("insert {who} at {list}"),
            1 => format!("insert {who} to {verb} {list}"),
            2 if one_task => format!("how soon can {who} get to {list}?"),
            2 => format!("how soon can {who} {verb} {list}?"),
            3 if one_task => format!("{who} tasked w/ {list}"),
            3 => format!("{who} tasked to {verb} {list}"),
            4 if one_task => format!("with {who} in {list}, we're covered"),
            4 => format!("with {who} set to {verb} {list}, we're covered"),
            5 if one_task => format!("{who} is who we want in {list}"),
            5 => format!("{who} is who we want to {verb} {list}"),
            6 if one_task => format!("{who} sweeps {list}"),
            6 => format!("{who} sweeps in to {verb} {list}"),
            7 if one_task => format!("{list}: over to you, {who}"),
            7 => format!("{verb} {list}: over to you, {who}"),
            8 if one_task => format!("any reason {who} can't take {list}?"),
            8 => format!("any reason {who} can't {verb} {list}?"),
            9 if one_task => format!("{who}, you're up - {list}"),
            9 => format!("{who}, you're up - {verb} {list}"),
            10 if one_task => format!("{who} gets routed to {list}"),
            10 => format!("{who} gets routed to {verb} {list}"),
            11 if one_task => format!("allot {list} to {who}"),
            11 => format!("allot {verb} {list} to {who}"),
            12 if one_task => format!("{who} may as well take {list}"),
            12 => format!("{who} may as well {verb} {list}"),
            13 if one_task => format!("{who}, I need you in {list}"),
            13 => format!("{who}, I need you to {verb} {list}"),
            14 if one_task => format!("{who}'s been given {list}"),
            14 => format!("{who}'s been asked to {verb} {list}"),
            15 if one_task => format!("{who} can u do {list} plz"),
            15 => format!("{who} can u {verb} {list} plz"),
            16 if one_task => format!("{list}, that's a job for {who}"),
            16 => format!("{verb} {list}, that's a job for {who}"),
            17 if one_task => format!("nobody but {who} on {list}"),
            17 => format!("nobody but {who} should {verb} {list}"),
            _ if one_task => format!("best if {who} heads into {list}"),
            _ => format!("best if {who} can {verb} {list}"),
        },
        Phrasings::TwentyEighth => match rng.random_range(0..18) {
            0 if one_task => format!("{who} deploys to {list}"),
            0 => format!("{who} deploys to {verb} {list}"),
            1 if one_task => format!("{list} is assigned to {who}"),
            1 => format!("{verb} {list} is assigned to {who}"),
            2 if one_task => format!("{who}, you good to get to {list}?"),
            2 => format!("{who}, you good to {verb} {list}?"),
            3 if one_task => format!("{who}, {list}, move out now"),
            3 => format!("{who}, {verb} {list}, move out now"),
            4 if one_task => format!("{list} - {who} has the lead"),
            4 => format!("{verb} {list} - {who} has the lead"),
            5 if one_task => format!("looking at the map, {who} is nearest {list} - they should go"),
            5 => format!("looking at the map, {who} is nearest, so they should {verb} {list}"),
            6 if one_task => format!("{who} shifting over to {list} now"),
            6 => format!("{who} shifting over to {verb} {list} now"),
            7 if one_task => format!("{list} still needs someone - {who}?"),
            7 => format!("{verb} {list} still needs someone - {who}?"),
            8 if one_task => format!("count on {who} for {list}"),
            8 => format!("count on {who} to {verb} {list}"),
            9 if one_task => format!("{list}? hand it to {who}"),
            9 => format!("{verb} {list}? hand it to {who}"),
            10 if one_task => format!("stick {who} on {list}"),
            10 => format!("stick {who} on {verb} {list}"),
            11 if one_task => format!("{who} digs in at {list}"),
            11 => format!("{who} digs in to {verb} {list}"),
            12 if one_task => format!("where's {who}? need them at {list}"),
            12 => format!("where's {who}? need them to {verb} {list}"),
            13 if one_task => format!("{who} has been moved onto {list}"),
            13 => format!("{who} has been put forward to {verb} {list}"),
            14 if one_task => format!("{who} takes on {list}"),
            14 => format!("{who} takes on the job to {verb} {list}"),
            15 if one_task => format!("{who} gets eyes on {list}"),
            15 => format!("{who} gets eyes on {list} to {verb}"),
            16 if one_task => format!("{list} is now {who}'s"),
            16 => format!("{verb} {list} is now {who}'s job"),
            _ if one_task => format!("{who} will get stuck into {list}"),
            _ => format!("{who} will get stuck in and {verb} {list}"),
        },
        Phrasings::TwentyNinth => match rng.random_range(0..21) {
            0 if one_task => format!("{who} presses on to {list}"),
            0 => format!("{who} presses on to {verb} {list}"),
            1 if one_task => format!("{list} is reserved for {who}"),
            1 => format!("{verb} {list} is reserved for {who}"),
            2 if one_task => format!("is {who} around for {list}?"),
            2 => format!("is {who} around to {verb} {list}?"),
            3 if one_task => format!("{who}, {list}, go go go"),
            3 => format!("{who}, {verb} {list}, go go go"),
            4 if one_task => format!("{list} calls for {who}"),
            4 => format!("{verb} {list} calls for {who}"),
            5 if one_task => format!("{who} reports to {list}"),
            5 => format!("{who} reports in to {verb} {list}"),
            6 if one_task => format!("{who}, new orders: {list}"),
            6 => format!("{who}, new orders: {verb} {list}"),
            7 if one_task => format!("{who} detours to {list}"),
            7 => format!("{who} detours to {verb} {list}"),
            8 if one_task => format!("{who} is rostered on {list}"),
            8 => format!("{who} is rostered to {verb} {list}"),
            9 if one_task => format!("{list} - {who}'s turf"),
            9 => format!("{verb} {list} - {who}'s turf"),
            10 if one_task => format!("{who}, hurry to {list}"),
            10 => format!("{who}, hurry and {verb} {list}"),
            11 if one_task => format!("{who} travels to {list}"),
            11 => format!("{who} travels on to {verb} {list}"),
            12 if one_task => format!("{who} is spoken for: {list}"),
            12 => format!("{who} is spoken for: {verb} {list}"),
            13 if one_task => format!("{who}'s destination: {list}"),
            13 => format!("{who}'s mission: {verb} {list}"),
            14 if one_task => format!("{who} aims for {list}"),
            14 => format!("{who} aims to {verb} {list}"),
            15 if one_task => format!("{who} speeds to {list}"),
            15 => format!("{who} speeds out to {verb} {list}"),
            16 if one_task => format!("{who} is due at {list}"),
            16 => format!("{who} is due to {verb} {list}"),
            17 if one_task => format!("{who} transfers to {list}"),
            17 => format!("{who} transfers to {verb} {list}"),
            18 if one_task => format!("{list} goes on {who}'s tab"),
            18 => format!("{verb} {list} goes on {who}'s tab"),
            19 if one_task => format!("{who} is the right fit for {list}"),
            19 => format!("{who} is the right fit to {verb} {list}"),
            _ if one_task => format!("{list} gets {who}'s attention"),
            _ => format!("{verb} {list} gets {who}'s attention"),
        },
    }
}

fn join_list(items: &[String], rng: &mut Pcg64) -> String {
    match items {
        [] => String::new(),
        [one] => one.clone(),
        [init @ .., last] => {
            let sep = if rng.random_bool(0.5) { ", " } else { " and " };
            format!("{} and {last}", init.join(sep))
        }
    }
}

/// The sets of an utterance as clauses, each set grouped by (agent, task).
fn sentence(w: &Words, u: &Utterance, ph: Phrasings, rng: &mut Pcg64) -> String {
    let mut parts = Vec::new();
    let mut previous_places: Vec<String> = Vec::new();
    let k = u.steps().len();
    for (j, set) in u.steps().iter().enumerate() {
        let mut groups: Vec<(String, String, Vec<String>)> = Vec::new();
        for p in set {
            let (agent, place) = (p.args()[0].clone(), p.args()[1].clone());
            match groups.iter_mut().find(|g| g.0 == agent && g.1 == p.name()) {
                Some(g) => g.2.push(place),
                None => groups.push((agent, p.name().to_string(), vec![place])),
            }
        }
        let clauses: Vec<String> = groups
            .iter()
            .map(|(a, t, places)| {
                let pronoun_ok = places.len() == 1 && previous_places.contains(&places[0]) && j > 0;
                clause(w, a, t, places, ph, rng, pronoun_ok)
            })
            .collect();
        let joiner = match ph {
            Phrasings::Dev => [" and ", ", ", " and at the same time ", "; meanwhile "].choose(rng).expect("joiners"),
            Phrasings::Heldout => [" and ", " while ", " in parallel with ", ", alongside "].choose(rng).expect("joiners"),
            Phrasings::Fresh => [", and ", " plus ", "; at the same time ", " whilst "].choose(rng).expect("joiners"),
            Phrasings::Blind => [" & ", ", also ", " and meanwhile ", ", simultaneously "].choose(rng).expect("joiners"),
            Phrasings::Unseen => [" / ", " and also ", "; same time, ", ", with "].choose(rng).expect("joiners"),
            Phrasings::Sixth => ["; in tandem, ", ", concurrently ", " + ", " and, at the same moment, "].choose(rng).expect("joiners"),
            Phrasings::Seventh => [", as well as ", "; side by side, ", "; in sync, ", "; in the meantime, "].choose(rng).expect("joiners"),
            Phrasings::Eighth => [", during which ", ". Likewise, ", " // ", "; together with that, "].choose(rng).expect("joiners"),
            Phrasings::Ninth => [" | ", "; all the while, ", "; in step, ", " and, as that gets underway, "].choose(rng).expect("joiners"),
            Phrasings::Tenth => [" as ", "; in the same window, ", "; on top of that, ", " and, both at once, "].choose(rng).expect("joiners"),
            Phrasings::Eleventh => [", while that's going on, ", "; no need to wait, ", "; parallel to that, ", ", overlapping with this, "].choose(rng).expect("joiners"),
            Phrasings::Twelfth => ["; during this, ", " and, simultaneous with that, ", "; in that same stretch, ", ", along with "].choose(rng).expect("joiners"),
            Phrasings::Thirteenth => [" and, in one go, ", "; in concert, ", ", coinciding with that, ", "; jointly, "].choose(rng).expect("joiners"),
            Phrasings::Fourteenth => ["; the whole time, ", "; in the interim, ", "; for as long as that lasts, ", "; in unison, "].choose(rng).expect("joiners"),
            Phrasings::Fifteenth => ["; in lockstep, ", "; concomitantly, ", "; shoulder to shoulder, ", "; as that runs, ", " and, during that very spell, "].choose(rng).expect("joiners"),
            Phrasings::Sixteenth => ["; hand in hand, ", "; contemporaneously, ", ", at that same hour, ", " and, synchronised with that, ", "; in that timeframe too, "].choose(rng).expect("joiners"),
            Phrasings::Seventeenth => ["; amidst this, ", "; over the same period, ", ", on the same clock, ", "; as this unfolds, ", "; at an identical time, "].choose(rng).expect("joiners"),
            Phrasings::Eighteenth => ["; in the same breath, ", "; at that exact instant, ", "; that same minute, ", "; also at that juncture, ", " and, no waiting around, ", "; in one fell swoop, "].choose(rng).expect("joiners"),
            Phrasings::Nineteenth => ["; at a stroke, ", "; on the same beat, ", "; within the same timeslot, ", "; cheek by jowl, ", "; in a single push, ", "; all at once, "].choose(rng).expect("joiners"),
            Phrasings::Twentieth => ["; all together now, ", "; parallelly, ", "; as that plays out, ", "; even as that proceeds, ", "; throughout that, ", "; synchronously, "].choose(rng).expect("joiners"),
            Phrasings::TwentyFirst => ["; while all that's happening, ", "; on a parallel track, ", "; at that selfsame time, ", "; synced up with that, ", "; as that's being done, ", "; during all that, ", "; concurrent to that, "].choose(rng).expect("joiners"),
            Phrasings::TwentySecond => ["; twinned with that, ", "; in one hit, ", "; doubling up, ", "; with that on the go, ", "; for the duration, ", "; timed to match, ", "; in harness with that, "].choose(rng).expect("joiners"),
            Phrasings::TwentyThird => [" (simops) ", "; in conjunction, ", "; pari passu, ", " and, as one, ", ", keeping pace, ", "; dovetailing with that, ", ", abreast of that, "].choose(rng).expect("joiners"),
            Phrasings::TwentyFourth => [" ~ ", "; in chorus, ", "; split-screen, ", "; time-aligned, ", "; no stagger, ", "; off a shared start, ", "; smack in the middle of that, "].choose(rng).expect("joiners"),
            Phrasings::TwentyFifth => ["; neck and neck, ", "; in formation, ", "; duetting, ", "; pincer-fashion, ", "; that still humming, ", "; coterminously, "].choose(rng).expect("joiners"),
            Phrasings::TwentySixth => [" -- and in tempo with that -- ", "; full-duplex, ", ", tick-for-tick with that, ", "; dual-running: ", "; overlaid on that, "].choose(rng).expect("joiners"),
            Phrasings::TwentySeventh => ["; while they're at it, ", "; meantime, ", " (same time) ", "; while that's in hand, ", "; across that same span, "].choose(rng).expect("joiners"),
            Phrasings::TwentyEighth => ["; on another front, ", "; in the same sweep, ", "; along the same timeline, ", "; on the same go signal, "].choose(rng).expect("joiners"),
            Phrasings::TwentyNinth => ["; on this same hop, ", "; in one shot, ", "; with that in progress, ", "; as we're doing that, "].choose(rng).expect("joiners"),
        };
        let set_text = clauses.join(joiner);
        previous_places = set.iter().map(|p| p.args()[1].clone()).collect();
        let connective = if j == 0 {
            if k > 1 && rng.random_bool(0.5) {
                match ph {
                    Phrasings::Unseen => ["to start, ", "first off, ", "to begin, "].choose(rng).expect("openers").to_string(),
                    Phrasings::Sixth => ["phase 1: ", "step one, ", "initially ", "to kick things off, "].choose(rng).expect("openers").to_string(),
                    Phrasings::Seventh => ["before anything else, ", "top priority: ", "opening move: ", "wave 1: "].choose(rng).expect("openers").to_string(),
                    Phrasings::Eighth => ["for starters, ", "out of the gate, ", "leading off, ", "at the outset, "].choose(rng).expect("openers").to_string(),
                    Phrasings::Ninth => ["from the off, ", "right off the bat, ", "to get the ball rolling, ", "straight away, "].choose(rng).expect("openers").to_string(),
                    Phrasings::Tenth => ["up front, ", "early on, ", "right away, ", "at the very start, "].choose(rng).expect("openers").to_string(),
                    Phrasings::Eleventh => ["immediately, ", "on arrival, ", "(leg 1) ", "the minute we get going, "].choose(rng).expect("openers").to_string(),
                    Phrasings::Twelfth => ["from the get-go, ", "to open with, ", "at the beginning, ", "ahead of the rest, "].choose(rng).expect("openers").to_string(),
                    Phrasings::Thirteenth => ["on the word go, ", "at zero hour, ", "starting now, ", "at the head of the queue, "].choose(rng).expect("openers").to_string(),
                    Phrasings::Fourteenth => ["out the door, ", "on deployment, ", "boots on the ground, ", "at launch, "].choose(rng).expect("openers").to_string(),
                    Phrasings::Fifteenth => ["in the opening minutes, ", "soonest, ", "before the rest of it, ", "as the opener, "].choose(rng).expect("openers").to_string(),
                    Phrasings::Sixteenth => ["on scene, ", "the instant we're in, ", "priority alpha: ", "1) "].choose(rng).expect("openers").to_string(),
                    Phrasings::Seventeenth => ["right out of the blocks, ", "to commence, ", "objective i: ", "on the whistle, "].choose(rng).expect("openers").to_string(),
                    Phrasings::Eighteenth => ["top of the list: ", "to lead with, ", "at go time, ", "once we're wheels down, ", "pole position: "].choose(rng).expect("openers").to_string(),
                    Phrasings::Nineteenth => ["at kickoff, ", "as soon as we roll in, ", "at the starting gun, ", "before we do anything, ", "as the curtain-raiser, ", "headline item: "].choose(rng).expect("openers").to_string(),
                    Phrasings::Twentieth => ["at the bell, ", "as the overture, ", "primo, ", "job numero uno: ", "at T-zero, ", "to lay the groundwork, "].choose(rng).expect("openers").to_string(),
                    Phrasings::TwentyFirst => ["from the jump, ", "to set things in motion, ", "opening gambit: ", "prior to everything else, ", "to start us off, ", "at tee-off, "].choose(rng).expect("openers").to_string(),
                    Phrasings::TwentySecond => ["off the mark, ", "foremost, ", "from square one, ", "at H-hour, ", "out of the traps, ", "early doors, ", "to break the ice, "].choose(rng).expect("openers").to_string(),
                    Phrasings::TwentyThird => ["a. ", "out of the chute, ", "at step-off, ", "to crank things up, ", "at the front end, ", "hour one: ", "at daybreak, "].choose(rng).expect("openers").to_string(),
                    Phrasings::TwentyFourth => ["pt.1 - ", "fresh off the truck, ", "under starter's orders, ", "when the balloon goes up, ", "stat, ", "as the inaugural task, ", "for the appetiser, "].choose(rng).expect("openers").to_string(),
                    Phrasings::TwentyFifth => ["in sprint 1, ", "at the downbeat, ", "at the face-off, ", "on takeoff, ", "in the vanguard, ", "warm-up act: "].choose(rng).expect("openers").to_string(),
                    Phrasings::TwentySixth => ["chunk 1: ", "at the tip-off, ", "on activation, ", "tout de suite, ", "prologue: ", "at inception, ", "spearheading: "].choose(rng).expect("openers").to_string(),
                    Phrasings::TwentySeventh => ["window 1: ", "opening salvo: ", "at the jump-off, ", "from minute zero, ", "for openers, ", "as the lead item, "].choose(rng).expect("openers").to_string(),
                    Phrasings::TwentyEighth => ["block 1: ", "#1 ", "before anything moves, ", "on entry, ", "to get us going, "].choose(rng).expect("openers").to_string(),
                    Phrasings::TwentyNinth => ["hop 1: ", "off we go: ", "on site, ", "preliminary: ", "earliest task: "].choose(rng).expect("openers").to_string(),
                    _ => "first ".to_string(),
                }
            } else {
                String::new()
            }
        } else if j + 1 == k && k > 2 && rng.random_bool(0.5) {
            match ph {
                Phrasings::Dev => ", finally ".into(),
                Phrasings::Heldout => ", and lastly ".into(),
                Phrasings::Fresh => ". Last, ".into(),
                Phrasings::Blind => ", and at the end ".into(),
                Phrasings::Unseen => ", and to wrap up, ".into(),
                Phrasings::Sixth => "; as the last step, ".into(),
                Phrasings::Seventh => "; to close out, ".into(),
                Phrasings::Eighth => "; to cap it off, ".into(),
                Phrasings::Ninth => "; bringing up the rear, ".into(),
                Phrasings::Tenth => "; once everything else is over, ".into(),
                Phrasings::Eleventh => ". Ultimately, ".into(),
                Phrasings::Twelfth => "; to finish, ".into(),
                Phrasings::Thirteenth => "; to tie things up, ".into(),
                Phrasings::Fourteenth => "; at the tail end, ".into(),
                Phrasings::Fifteenth => "; to round it all off, ".into(),
                Phrasings::Sixteenth => "; and to bring it home, ".into(),
                Phrasings::Seventeenth => "; to wind down, ".into(),
                Phrasings::Eighteenth => "; for the grand finale, ".into(),
                Phrasings::Nineteenth => "; last of all, ".into(),
                Phrasings::Twentieth => "; as the coda, ".into(),
                Phrasings::TwentyFirst => "; last but not least, ".into(),
                Phrasings::TwentySecond => "; and to put a bow on it, ".into(),
                Phrasings::TwentyThird => "; and to land the plane, ".into(),
                Phrasings::TwentyFourth => "; and to polish it off, ".into(),
                Phrasings::TwentyFifth => "; and for dessert, ".into(),
                Phrasings::TwentySixth => ". Epilogue: ".into(),
                Phrasings::TwentySeventh => "; and the closer: ".into(),
                Phrasings::TwentyEighth => "; final block: ".into(),
                Phrasings::TwentyNinth => "; endgame: ".into(),
            }
        } else {
            match ph {
                Phrasings::Dev => [", then ", " then ", ", after that ", ", and then "].choose(rng).expect("connectives").to_string(),
                Phrasings::Heldout => ["; next ", ", afterwards ", ", once that's done ", ", followed by "].choose(rng).expect("connectives").to_string(),
                Phrasings::Fresh => [". Then ", ". After that, ", " and after that ", ", later ", " - then "].choose(rng).expect("connectives").to_string(),
                Phrasings::Blind => ["; then ", ", and next ", ". Next: ", ", afterward "].choose(rng).expect("connectives").to_string(),
                Phrasings::Unseen => [", once that's clear, ", ", after which ", " and when done ", "; when finished, ", "; following that, "].choose(rng).expect("connectives").to_string(),
                Phrasings::Sixth => match rng.random_range(0..5) {
                    0 => ", subsequently ".to_string(),
                    1 => "; in the next phase, ".to_string(),
                    2 => ", as soon as that's finished, ".to_string(),
                    3 => format!(". Phase {}: ", j + 1),
                    _ => ", thereafter ".to_string(),
                },
                Phrasings::Seventh => match rng.random_range(0..5) {
                    0 => "; upon completion, ".to_string(),
                    1 => "; in turn, ".to_string(),
                    2 => ", that squared away, ".to_string(),
                    3 => format!(". Wave {}: ", j + 1),
                    _ => "; eventually, ".to_string(),
                },
                Phrasings::Eighth => match rng.random_range(0..5) {
                    0 => ". From there, ".to_string(),
                    1 => "; with that out of the way, ".to_string(),
                    2 => ", and only then ".to_string(),
                    3 => format!("; round {} - ", j + 1),
                    _ => ". Down the line, ".to_string(),
                },
                Phrasings::Ninth => match rng.random_range(0..5) {
                    0 => "; in the wake of that, ".to_string(),
                    1 => ", whereupon ".to_string(),
                    2 => "; hard on its heels, ".to_string(),
                    3 => format!(" >> stage {}: ", j + 1),
                    _ => "; the moment that's sorted, ".to_string(),
                },
                Phrasings::Tenth => match rng.random_range(0..5) {
                    0 => "; by the time they are through, ".to_string(),
                    1 => "; after they finish, ".to_string(),
                    2 => ". When that part is over, ".to_string(),
                    3 => format!(", shift #{}: ", j + 1),
                    _ => "; further on, ".to_string(),
                },
                Phrasings::Eleventh => match rng.random_range(0..5) {
                    0 => "; once we hear back, ".to_string(),
                    1 => "; at that point, ".to_string(),
                    2 => " => ".to_string(),
                    3 => format!("; (leg {}) ", j + 1),
                    _ => "; on their return, ".to_string(),
                },
                Phrasings::Twelfth => match rng.random_range(0..5) {
                    0 => "; right after, ".to_string(),
                    1 => "; when they're done, ".to_string(),
                    2 => "; once we're past that, ".to_string(),
                    3 => format!(" [batch {}] ", j + 1),
                    _ => "; up next: ".to_string(),
                },
                Phrasings::Thirteenth => match rng.random_range(0..5) {
                    0 => "; that ticked off, ".to_string(),
                    1 => "; on the back of that, ".to_string(),
                    2 => ". With that in the bag, ".to_string(),
                    3 => {
                        let n = j + 1;
                        let suffix = match n % 10 {
                            1 if n % 100 != 11 => "st",
                            2 if n % 100 != 12 => "nd",
                            3 if n % 100 != 13 => "rd",
                            _ => "th",
                        };
                        format!(". {n}{suffix} pass: ")
                    }
                    _ => "; moving on, ".to_string(),
                },
                Phrasings::Fourteenth => match rng.random_range(0..5) {
                    0 => "; post that, ".to_string(),
                    1 => "; that accomplished, ".to_string(),
                    2 => "; that behind us, ".to_string(),
                    3 => format!("; segment {} of {k}: ", j + 1),
                    _ => "; when that concludes, ".to_string(),
                },
                Phrasings::Fifteenth => match rng.random_range(0..6) {
                    0 => "; after the dust settles, ".to_string(),
                    1 => "; that done and dusted, ".to_string(),
                    2 => "; once that has been carried out, ".to_string(),
                    3 => format!("; sortie {}: ", j + 1),
                    4 => "; that one over with, ".to_string(),
                    _ => "; as a follow-on, ".to_string(),
                },
                Phrasings::Sixteenth => match rng.random_range(0..6) {
                    0 => "; once that's in the books, ".to_string(),
                    1 => "; that nailed down, ".to_string(),
                    2 => "; succeeding that, ".to_string(),
                    3 => format!("; {}) ", j + 1),
                    4 => "; when this ends, ".to_string(),
                    _ => "; once that's buttoned up, ".to_string(),
                },
                Phrasings::Seventeenth => match rng.random_range(0..6) {
                    0 => "; having done that, ".to_string(),
                    1 => "; with that sewn up, ".to_string(),
                    2 => "; once that's put to bed, ".to_string(),
                    3 => {
                        let numerals = ["i", "ii", "iii", "iv", "v", "vi", "vii", "viii", "ix", "x", "xi", "xii"];
                        match numerals.get(j) {
                            Some(r) => format!("; objective {r}: "),
                            None => format!("; objective {}: ", j + 1),
                        }
                    }
                    4 => "; when ready with that, ".to_string(),
                    _ => "; once that's off the list, ".to_string(),
                },
                Phrasings::Eighteenth => match rng.random_range(0..7) {
                    0 => "; with that under our belt, ".to_string(),
                    1 => "; once the smoke clears, ".to_string(),
                    2 => "; thereupon, ".to_string(),
                    3 => format!("; tranche {}/{k}: ", j + 1),
                    4 => "; in due course, ".to_string(),
                    5 => "; when that wraps, ".to_string(),
                    _ => "; that handled, ".to_string(),
                },
                Phrasings::Nineteenth => match rng.random_range(0..8) {
                    0 => "; once that's licked, ".to_string(),
                    1 => "; once that's dealt with, ".to_string(),
                    2 => "; when that's all said and done, ".to_string(),
                    3 => format!("; bundle {}: ", j + 1),
                    4 => "; straight after, ".to_string(),
                    5 => "; in the aftermath, ".to_string(),
                    6 => "; next in line, ".to_string(),
                    _ => "; that achieved, ".to_string(),
                },
                Phrasings::Twentieth => match rng.random_range(0..9) {
                    0 => "; thence, ".to_string(),
                    1 => "; as a sequel, ".to_string(),
                    2 => "; down the track, ".to_string(),
                    3 => format!("; serial {}: ", j + 1),
                    4 => "; with that in the can, ".to_string(),
                    5 => "; that mopped up, ".to_string(),
                    6 => "; come the end of that, ".to_string(),
                    7 => "; downstream of that, ".to_string(),
                    _ => "; by and by, ".to_string(),
                },
                Phrasings::TwentyFirst => match rng.random_range(0..11) {
                    0 => "; that completed, ".to_string(),
                    1 => "; later on, ".to_string(),
                    2 => "; subsequent to that, ".to_string(),
                    3 => format!("; lap {}: ", j + 1),
                    4 => "; having finished that, ".to_string(),
                    5 => "; only afterwards, ".to_string(),
                    6 => "; next order of business, ".to_string(),
                    7 => "; that out of the road, ".to_string(),
                    8 => "; as the next move, ".to_string(),
                    9 => "; in the next go-round, ".to_string(),
                    _ => "; after that bit's finished, ".to_string(),
                },
                Phrasings::TwentySecond => match rng.random_range(0..10) {
                    0 => "; in sequence, ".to_string(),
                    1 => "; before long, ".to_string(),
                    2 => "; onward from that, ".to_string(),
                    3 => {
                        let ordinals = ["firstly", "secondly", "thirdly", "fourthly", "fifthly", "sixthly", "seventhly", "eighthly", "ninthly", "tenthly"];
                        match ordinals.get(j) {
                            Some(o) => format!("; {o}, "),
                            None => format!("; no. {}: ", j + 1),
                        }
                    }
                    4 => "; trailing that, ".to_string(),
                    5 => "; contingent on that, ".to_string(),
                    6 => "; close behind, ".to_string(),
                    7 => "; in short order, ".to_string(),
                    8 => "; in a bit, ".to_string(),
                    _ => "; from here on in, ".to_string(),
                },
                Phrasings::TwentyThird => match rng.random_range(0..11) {
                    0 => "; no sooner is that done than ".to_string(),
                    1 => "; on the all-clear, ".to_string(),
                    2 => "; back-to-back with that, ".to_string(),
                    3 => match "abcdefghijklmnopqrstuvwxyz".chars().nth(j) {
                        Some(c) => format!("; {c}. "),
                        None => format!("; {}. ", j + 1),
                    },
                    4 => "; hold till that's complete, ".to_string(),
                    5 => "; afterwhile, ".to_string(),
                    6 => "; knock that over and ".to_string(),
                    7 => "; this one finish already, ".to_string(),
                    8 => "; on the far side of that, ".to_string(),
                    9 => "; at handover, ".to_string(),
                    _ => "; this being done, ".to_string(),
                },
                Phrasings::TwentyFourth => match rng.random_range(0..12) {
                    0 => "; in continuation, ".to_string(),
                    1 => "; in what ensues, ".to_string(),
                    2 => "; that feeds into ".to_string(),
                    3 => format!("; pt.{} - ", j + 1),
                    4 => "; syne, ".to_string(),
                    5 => "; relay-style, ".to_string(),
                    6 => "; on release from that, ".to_string(),
                    7 => "; for the encore, ".to_string(),
                    8 => "; at its termination, ".to_string(),
                    9 => "; hot off that, ".to_string(),
                    10 => "; home and dry on that, ".to_string(),
                    _ => "; as a chaser, ".to_string(),
                },
                Phrasings::TwentyFifth => match rng.random_range(0..12) {
                    0 => "; segue: ".to_string(),
                    1 => "; dissolve to: ".to_string(),
                    2 => "; that unblocks: ".to_string(),
                    3 => format!("; in sprint {}, ", j + 1),
                    4 => "; that paves the way for: ".to_string(),
                    5 => "; après ça, ".to_string(),
                    6 => "; in its slipstream, ".to_string(),
                    7 => "; that's the precursor to: ".to_string(),
                    8 => "; changeover: ".to_string(),
                    9 => "; baton change: ".to_string(),
                    10 => "; that precedes: ".to_string(),
                    _ => "; anon, ".to_string(),
                },
                Phrasings::TwentySixth => match rng.random_range(0..12) {
                    0 => ", yielding to ".to_string(),
                    1 => "; gated on that, ".to_string(),
                    2 => "; prereq met, ".to_string(),
                    3 => format!("; chunk {}: ", j + 1),
                    4 => ", which sets up ".to_string(),
                    5 => "; freed up by that, ".to_string(),
                    6 => "; beyond that? ".to_string(),
                    7 => ", in advance of ".to_string(),
                    8 => "; daisy-chained to that, ".to_string(),
                    9 => "; passed this, ".to_string(),
                    10 => "; in series, ".to_string(),
                    _ => "; pivot, ".to_string(),
                },
                Phrasings::TwentySeventh => match rng.random_range(0..12) {
                    0 => "; once that's finito, ".to_string(),
                    1 => "; queued behind that, ".to_string(),
                    2 => "; past that milestone, ".to_string(),
                    3 => format!("; window {}: ", j + 1),
                    4 => "; in the next breath, ".to_string(),
                    5 => "; that tidied up, ".to_string(),
                    6 => "; once that's in the rear-view, ".to_string(),
                    7 => "; in the follow-up, ".to_string(),
                    8 => "; once that lands, ".to_string(),
                    9 => "; when that's squared off, ".to_string(),
                    10 => "; once that's tied off, ".to_string(),
                    _ => "; next cab off the rank: ".to_string(),
                },
                Phrasings::TwentyEighth => match rng.random_range(0..12) {
                    0 => "; once they're free, ".to_string(),
                    1 => "; with that secured, ".to_string(),
                    2 => "; once that's locked down, ".to_string(),
                    3 => format!("; block {}: ", j + 1),
                    4 => "; once that's a done job, ".to_string(),
                    5 => "; after completing that, ".to_string(),
                    6 => "; once that's made safe, ".to_string(),
                    7 => format!(" #{} ", j + 1),
                    8 => "; once that's confirmed, ".to_string(),
                    9 => "; when we've got that, ".to_string(),
                    10 => "; soon after, ".to_string(),
                    _ => "; once that's in place, ".to_string(),
                },
                Phrasings::TwentyNinth => match rng.random_range(0..12) {
                    0 => "; when they get back, ".to_string(),
                    1 => "; with the results in, ".to_string(),
                    2 => "; when that's resolved, ".to_string(),
                    3 => format!("; hop {}: ", j + 1),
                    4 => "; when they're available again, ".to_string(),
                    5 => "; that finalised, ".to_string(),
                    6 => "; that's the prelude to: ".to_string(),
                    7 => "; dependent on that, ".to_string(),
                    8 => "; when that's history, ".to_string(),
                    9 => "; having got through that, ".to_string(),
                    10 => "; with that banked, ".to_string(),
                    _ => "; with that cracked, ".to_string(),
                },
            }
        };
        parts.push(format!("{connective}{set_text}"));
    }
    parts.concat()
}

fn line(w: &Words, u: &Utterance, act: Act, ph: Phrasings, rng: &mut Pcg64) -> String {
    let body = sentence(w, u, ph, rng);
    let text = match (act, ph) {
        (Act::Reject, Phrasings::Dev) => [format!("not {body}"), format!("no, don't do {body}"), format!("scratch that, {body} is wrong")].choose(rng).expect("x").clone(),
        (Act::Reject, Phrasings::Heldout) => [format!("I don't think {body}"), format!("{body}? no way"), format!("forget {body}")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::Dev) => [format!("so the plan is: {body}"), format!("to recap: {body}"), format!("summary: {body}")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::Heldout) => [format!("all in all, {body}"), format!("final plan: {body}"), format!("to sum up, {body}")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::Dev) => [format!("yes, {body}"), format!("ok, {body}"), format!("agreed, {body}")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::Heldout) => [format!("sounds good, {body}"), format!("yep {body}"), format!("makes sense: {body}")].choose(rng).expect("x").clone(),
        (Act::Reject, Phrasings::Fresh) => [format!("no, not {body}"), format!("{body}, no"), format!("let's not do {body}"), format!("nope, {body}")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::Fresh) => [format!("recap: {body}"), format!("so overall: {body}"), format!("in short, {body}")].choose(rng).expect("x").clone(),
        (Act::Reject, Phrasings::Blind) => [format!("no no, not {body}"), format!("cancel {body}"), format!("we should not do {body}")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::Blind) => [format!("final plan then: {body}"), format!("to summarize: {body}"), format!("so we have {body}")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::Blind) => [format!("yes: {body}"), format!("great, {body}"), format!("agreed - {body}")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::Blind) => {
            let hedge = ["", "", "", "ok, ", "well ", "suggestion: ", "how about this: "].choose(rng).expect("x");
            format!("{hedge}{body}")
        }
        (Act::Accept, Phrasings::Fresh) => [format!("ok sure, {body}"), format!("yeah, {body}"), format!("fine, {body}")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::Fresh) => {
            let hedge = ["", "", "", "right, ", "hmm ", "so ", "what if "].choose(rng).expect("x");
            format!("{hedge}{body}")
        }
        (Act::Reject, Phrasings::Unseen) => [format!("scrap {body}"), format!("{body} is off the table"), format!("not {body} after all"), format!("negative on {body}")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::Unseen) => [format!("locking in: {body}"), format!("where we landed: {body}"), format!("ok, full plan - {body}")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::Unseen) => [format!("works for me, {body}"), format!("copy, {body}"), format!("roger, {body}"), format!("{body} - fine by me")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::Unseen) => {
            let hedge = ["", "", "", "how about ", "suggest: ", "idea - ", "we could go with "].choose(rng).expect("x");
            format!("{hedge}{body}")
        }
        (Act::Reject, Phrasings::Sixth) => [format!("drop {body}"), format!("{body} won't work"), format!("veto on {body}"), format!("{body}? nah, bad idea")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::Sixth) => [format!("final answer: {body}"), format!("confirming: {body}"), format!("for the record: {body}"), format!("so that's settled - {body}")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::Sixth) => [format!("aye, {body}"), format!("good call, {body}"), format!("{body} - yes, do it"), format!("affirmative, {body}")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::Sixth) => match rng.random_range(0..7) {
            0 => format!("what about: {body}?"),
            1 => format!("proposal: {body}"),
            2 => format!("could we try this - {body}?"),
            3 => format!("{body}, thoughts?"),
            _ => body,
        },
        (Act::Reject, Phrasings::Seventh) => [format!("strike {body}"), format!("{body}? hard pass"), format!("rule out {body}"), format!("I'm against {body}")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::Seventh) => [format!("bottom line: {body}"), format!("in a nutshell, {body}"), format!("tldr: {body}"), format!("boiling it all down: {body}")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::Seventh) => [format!("seconded: {body}"), format!("absolutely, {body}"), format!("{body} - I'm on board"), format!("perfect, {body}")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::Seventh) => match rng.random_range(0..7) {
            0 => format!("floating this: {body}"),
            1 => format!("pitch: {body}"),
            2 => format!("tentatively, {body}"),
            3 => format!("{body}, any objections?"),
            _ => body,
        },
        (Act::Reject, Phrasings::Eighth) => [format!("belay {body}"), format!("hold off on {body}"), format!("{body} is a non-starter"), format!("{body}? nix that")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::Eighth) => [format!("readback: {body}"), format!("running order: {body}"), format!("as it stands, {body}"), format!("{body} - that's the lot")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::Eighth) => [format!("wilco, {body}"), format!("+1, {body}"), format!("{body} - no complaints here"), format!("sold: {body}")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::Eighth) => match rng.random_range(0..8) {
            0 => format!("spitballing: {body}"),
            1 => format!("{body} (open to alternatives)"),
            2 => format!("straw man - {body}"),
            3 => format!("{body} - does that track?"),
            4 => format!("off the top of my head, {body}"),
            _ => body,
        },
        (Act::Reject, Phrasings::Ninth) => [format!("bin {body}"), format!("{body} - knock that on the head"), format!("{body} is a bad shout"), format!("axe {body}")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::Ninth) => [format!("the upshot: {body}"), format!("taken together, {body}"), format!("{body} - that's the whole picture"), format!("sitrep: {body}")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::Ninth) => [format!("lovely, {body}"), format!("10-4, {body}"), format!("{body} - go for it"), format!("spot on: {body}")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::Ninth) => match rng.random_range(0..8) {
            0 => format!("thinking out loud: {body}"),
            1 => format!("my two cents - {body}"),
            2 => format!("{body} - happy to be overruled"),
            3 => format!("just a thought, but {body}"),
            4 => format!("{body} - views?"),
            _ => body,
        },
        (Act::Reject, Phrasings::Tenth) => [format!("skip {body}"), format!("{body} - too risky"), format!("I disagree with {body}"), format!("{body} is a mistake")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::Tenth) => [format!("overview: {body}"), format!("going over everything again: {body}"), format!("{body} - that is everything"), format!("the agreed version: {body}")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::Tenth) => [format!("fair enough, {body}"), format!("I like {body}"), format!("{body}, definitely"), format!("deal, {body}")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::Tenth) => match rng.random_range(0..8) {
            0 => format!("option: {body}"),
            1 => format!("I reckon {body}"),
            2 => format!("{body} - would that do?"),
            3 => format!("my vote: {body}"),
            4 => format!("personally, {body}"),
            _ => body,
        },
        (Act::Reject, Phrasings::Eleventh) => [format!("{body} makes no sense"), format!("can't do {body}"), format!("I object to {body}"), format!("{body} - that's a no from me")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::Eleventh) => [format!("let me restate: {body}"), format!("our plan, in full: {body}"), format!("{body} - everyone got that?"), format!("the whole plan as I have it: {body}")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::Eleventh) => [format!("sure thing, {body}"), format!("exactly, {body}"), format!("{body} - I'm good with that"), format!("nice, {body}")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::Eleventh) => match rng.random_range(0..8) {
            0 => format!("I'd say {body}"),
            1 => format!("rough plan: {body}"),
            2 => format!("{body} - can we agree on that?"),
            3 => format!("perhaps {body}"),
            4 => format!("{body} - anyone see a problem?"),
            _ => body,
        },
        (Act::Reject, Phrasings::Twelfth) => [format!("no to {body}"), format!("{body} - not happening"), format!("{body}? not a chance"), format!("we don't want {body}")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::Twelfth) => [format!("from the top: {body}"), format!("here's what we've got: {body}"), format!("{body} - and that's it"), format!("noting it down: {body}")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::Twelfth) => [format!("cool, {body}"), format!("alright, {body}"), format!("{body} - let's do that"), format!("got it, {body}")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::Twelfth) => match rng.random_range(0..8) {
            0 => format!("I was thinking {body}"),
            1 => format!("{body} - ok with everyone?"),
            2 => format!("probably {body}"),
            3 => format!("what do you all think - {body}?"),
            4 => format!("I guess {body}"),
            _ => body,
        },
        (Act::Reject, Phrasings::Thirteenth) => [format!("ditch {body}"), format!("{body} - never mind that"), format!("{body} is a dead end"), format!("thumbs down on {body}")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::Thirteenth) => [format!("so, all told: {body}"), format!("state of play: {body}"), format!("{body} - that's the lineup"), format!("net result: {body}")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::Thirteenth) => [format!("sweet, {body}"), format!("solid, {body}"), format!("{body} - 100%"), format!("green light: {body}")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::Thirteenth) => match rng.random_range(0..8) {
            0 => format!("gut feeling: {body}"),
            1 => format!("{body} - shout if not"),
            2 => format!("unless someone has better, {body}"),
            3 => format!("best guess: {body}"),
            4 => format!("{body}, if nobody minds"),
            _ => body,
        },
        (Act::Reject, Phrasings::Fourteenth) => [format!("scrub: {body}"), format!("{body} - doesn't fly"), format!("{body} - unworkable"), format!("{body}? out of the question")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::Fourteenth) => [format!("rundown: {body}"), format!("end to end: {body}"), format!("{body} - those are our marching orders"), format!("pulling everything together: {body}")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::Fourteenth) => [format!("approved: {body}"), format!("excellent, {body}"), format!("{body} - that's the ticket"), format!("bang on, {body}")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::Fourteenth) => match rng.random_range(0..8) {
            0 => format!("draft: {body}"),
            1 => format!("{body} - push back if needed"),
            2 => format!("quick stab: {body}"),
            3 => format!("{body} - sanity check?"),
            4 => format!("for discussion: {body}"),
            _ => body,
        },
        (Act::Reject, Phrasings::Fifteenth) => [format!("cross out {body}"), format!("{body} - no-go"), format!("I'd advise against {body}"), format!("{body}? wrong move"), format!("{body} - I won't sign off on that")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::Fifteenth) => [format!("consolidated: {body}"), format!("the complete tasking: {body}"), format!("{body} - that's all of it, start to finish"), format!("putting it all in one place: {body}"), format!("so the sequence stands as: {body}")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::Fifteenth) => [format!("endorsed, {body}"), format!("right on, {body}"), format!("{body} - make it so"), format!("{body} - I back that"), format!("very well, {body}")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::Fifteenth) => match rng.random_range(0..9) {
            0 => format!("recommend: {body}"),
            1 => format!("{body} - everybody happy?"),
            2 => format!("throwing it out there: {body}"),
            3 => format!("if I may, {body}"),
            4 => format!("{body}, is fine for all?"),
            5 => format!("I'm leaning toward {body}"),
            _ => body,
        },
        (Act::Reject, Phrasings::Sixteenth) => [format!("I reject {body}"), format!("{body} - denied"), format!("{body} - we're not doing that"), format!("{body} gets a red light from me"), format!("{body} is unacceptable")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::Sixteenth) => [format!("final tally: {body}"), format!("in its entirety: {body}"), format!("the brief, top to bottom: {body}"), format!("{body} - that's the entire playbook"), format!("compiled plan: {body}")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::Sixteenth) => [format!("concur, {body}"), format!("{body} - execute"), format!("I'm all for {body}"), format!("splendid, {body}"), format!("yup, {body}")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::Sixteenth) => match rng.random_range(0..9) {
            0 => format!("consider: {body}"),
            1 => format!("{body} - yay or nay?"),
            2 => format!("{body} - what say you?"),
            3 => format!("one possibility: {body}"),
            4 => format!("{body} - worth a try?"),
            5 => format!("hear me out: {body}"),
            _ => body,
        },
        (Act::Reject, Phrasings::Seventeenth) => [format!("I oppose {body}"), format!("{body} - kill that"), format!("{body} - declined"), format!("{body} gets the chop"), format!("under no circumstances {body}"), format!("{body} - is not good idea")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::Seventeenth) => [format!("synopsis: {body}"), format!("in toto: {body}"), format!("soup to nuts: {body}"), format!("the gist: {body}"), format!("as a package: {body}"), format!("{body} - that's every last bit of the plan")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::Seventeenth) => [format!("by all means, {body}"), format!("gladly, {body}"), format!("{body} - music to my ears"), format!("brilliant, {body}"), format!("understood, {body}"), format!("I consent to {body}")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::Seventeenth) => match rng.random_range(0..9) {
            0 => format!("putting forward: {body}"),
            1 => format!("{body} - comments?"),
            2 => format!("another angle: {body}"),
            3 => format!("my take: {body}"),
            4 => format!("{body}, can live with that?"),
            5 => format!("{body} - reasonable?"),
            _ => body,
        },
        (Act::Reject, Phrasings::Eighteenth) => [format!("no dice on {body}"), format!("{body} - not on my watch"), format!("I can't get behind {body}"), format!("{body} - shelve it"), format!("{body} would be a blunder"), format!("negatory on {body}"), format!("{body}, that's a hard no")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::Eighteenth) => [format!("the whole shebang: {body}"), format!("the long and short of it: {body}"), format!("all of it, in order: {body}"), format!("master plan: {body}"), format!("for the log: {body}"), format!("in sum: {body}"), format!("{body} - nothing more to it")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::Eighteenth) => [format!("right you are, {body}"), format!("can do, {body}"), format!("{body} - couldn't agree more"), format!("that'll do nicely, {body}"), format!("aces, {body}"), format!("{body} - count me in"), format!("smashing, {body}")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::Eighteenth) => match rng.random_range(0..10) {
            0 => format!("running this up the flagpole: {body}"),
            1 => format!("{body} - how does that sound?"),
            2 => format!("what would people say to {body}?"),
            3 => format!("{body} - any takers?"),
            4 => format!("tossing this in: {body}"),
            5 => format!("working hypothesis: {body}"),
            6 => format!("{body} - feel free to shoot it down"),
            _ => body,
        },
        (Act::Reject, Phrasings::Nineteenth) => [format!("{body}? not in a million years"), format!("{body} - over my dead body"), format!("take {body} off the board"), format!("{body} - I'm not having that"), format!("{body} is a bridge too far"), format!("{body} is misguided"), format!("I'm putting my foot down on {body}"), format!("{body} - not a runner")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::Nineteenth) => [format!("bird's-eye view: {body}"), format!("here's the lay of the land: {body}"), format!("roundup: {body}"), format!("the final cut: {body}"), format!("here's how the whole thing shakes out: {body}"), format!("taking stock: {body}"), format!("the full monty: {body}"), format!("{body} - every piece accounted for")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::Nineteenth) => [format!("you bet, {body}"), format!("beautiful, {body}"), format!("{body} - on the money"), format!("done deal: {body}"), format!("ten out of ten, {body}"), format!("yes indeed, {body}"), format!("{body} - no argument here"), format!("{body} gets my thumbs up")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::Nineteenth) => match rng.random_range(0..11) {
            0 => format!("here's a notion: {body}"),
            1 => format!("{body} - how would folks feel about that?"),
            2 => format!("how's this for size: {body}"),
            3 => format!("food for thought: {body}"),
            4 => format!("{body} - does that hang together?"),
            5 => format!("what's the feeling on {body}?"),
            6 => format!("{body}, or am I off base?"),
            7 => format!("bouncing this off everyone: {body}"),
            _ => body,
        },
        (Act::Reject, Phrasings::Twentieth) => [format!("{body}? fat chance"), format!("{body} - yeah nah"), format!("{body} is daft"), format!("{body} - leave that well alone"), format!("{body} - that won't wash"), format!("{body} - I'd rather we didn't"), format!("{body} spells disaster"), format!("{body} - nuh-uh"), format!("{body} - no sirree")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::Twentieth) => [format!("the big picture: {body}"), format!("the finished article: {body}"), format!("the whole enchilada: {body}"), format!("the whole kit and caboodle: {body}"), format!("stitching the pieces together: {body}"), format!("{body} - and Bob's your uncle"), format!("the roster as things now read: {body}"), format!("cheat sheet: {body}"), format!("all up: {body}")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::Twentieth) => [format!("too right, {body}"), format!("stoked, {body}"), format!("{body} - champion"), format!("lovely jubbly, {body}"), format!("{body} - works a charm"), format!("{body} - dead right"), format!("that's a yes from me: {body}"), format!("bingo, {body}"), format!("{body} - ripper")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::Twentieth) => match rng.random_range(0..12) {
            0 => format!("strawman: {body}"),
            1 => format!("IMO {body}"),
            2 => format!("fwiw, {body}"),
            3 => format!("been toying with {body}"),
            4 => format!("{body} - poke holes please"),
            5 => format!("back-of-envelope: {body}"),
            6 => format!("{body} - does everyone buy that?"),
            7 => format!("trial balloon: {body}"),
            8 => format!("{body} - all comfy with that?"),
            _ => body,
        },
        (Act::Reject, Phrasings::TwentyFirst) => [format!("{body}? absolutely not"), format!("{body} - I'm dead against that"), format!("{body}? not a hope"), format!("{body} - let's pass on that"), format!("{body} is asking for trouble"), format!("{body}? dream on"), format!("{body} - wouldn't touch that with a bargepole"), format!("{body} - thanks but no thanks"), format!("{body} - I'll have to say no"), format!("{body} - I'm not keen")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::TwentyFirst) => [format!("the plan of record: {body}"), format!("where things have ended up: {body}"), format!("summing everything up: {body}"), format!("for everyone's benefit, the whole sequence: {body}"), format!("recapping for the group: {body}"), format!("plan as agreed: {body}"), format!("the overall shape of things: {body}"), format!("everything we've settled on: {body}"), format!("cliff notes: {body}"), format!("{body} - and that's the full story")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::TwentyFirst) => [format!("yes please, {body}"), format!("sounds right, {body}"), format!("{body} - nailed it"), format!("happy with that: {body}"), format!("crack on, {body}"), format!("{body} - let's roll with that"), format!("hell yes, {body}"), format!("{body} - wholeheartedly agree"), format!("fab, {body}"), format!("{body} - yes, good plan")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::TwentyFirst) => match rng.random_range(0..13) {
            0 => format!("putting a marker down: {body}"),
            1 => format!("{body} - open to tweaks"),
            2 => format!("rough idea: {body}"),
            3 => format!("{body} - does anyone object?"),
            4 => format!("as a starting point, {body}"),
            5 => format!("let me suggest {body}"),
            6 => format!("{body} - run with that?"),
            7 => format!("tentative plan: {body}"),
            8 => format!("{body} - is everyone cool with that?"),
            9 => format!("proposing: {body}"),
            _ => body,
        },
        (Act::Reject, Phrasings::TwentySecond) => [format!("{body} - that's a recipe for chaos"), format!("{body}? I'd give that a miss"), format!("{body} - count me out"), format!("{body} - I just don't see that working"), format!("{body}? I have grave doubts"), format!("{body} - that's madness"), format!("{body}? by no means"), format!("{body}? you're having a laugh"), format!("{body} - that's pants"), format!("{body} is indefensible"), format!("wave off {body}")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::TwentySecond) => [format!("the blueprint: {body}"), format!("in black and white: {body}"), format!("spelling it out one more time: {body}"), format!("here's the score: {body}"), format!("in a sentence: {body}"), format!("digest: {body}"), format!("{body} - and that's us"), format!("{body} - there you have it"), format!("in precis: {body}"), format!("the skinny: {body}"), format!("{body} - that's the ballgame")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::TwentySecond) => [format!("grand, {body}"), format!("{body} - that's the one"), format!("cheers, {body}"), format!("{body} - top notch"), format!("{body} - belter"), format!("wicked, {body}"), format!("amen to that: {body}"), format!("{body} - hear hear"), format!("in full accord, {body}"), format!("capital, {body}"), format!("I'll drink to that: {body}")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::TwentySecond) => match rng.random_range(0..14) {
            0 => format!("mooting this: {body}"),
            1 => format!("{body} - speak now or forever hold your peace"),
            2 => format!("picture this: {body}"),
            3 => format!("{body} - does that grab anyone?"),
            4 => format!("humbly, {body}"),
            5 => format!("{body} - am I barking up the wrong tree?"),
            6 => format!("in my book, {body}"),
            7 => format!("{body} - can I get a show of hands?"),
            8 => format!("not gospel, but {body}"),
            9 => format!("{body} - does that land?"),
            10 => format!("putting it to the room: {body}"),
            _ => body,
        },
        (Act::Reject, Phrasings::TwentyThird) => [format!("{body}? that dog won't hunt"), format!("{body}? no, that's backwards"), format!("{body} won't cut it"), format!("{body} - we'd regret that"), format!("{body} - respectfully, no"), format!("{body}? think again"), format!("{body} - for me this is not possible"), format!("{body}? that's bonkers"), format!("{body} - don't even go there"), format!("{body}: inadvisable"), format!("I'd vote down {body}")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::TwentyThird) => [format!("our game plan: {body}"), format!("for those just joining: {body}"), format!("minuting it: {body}"), format!("{body} - and we're square"), format!("condensed: {body}"), format!("abridged: {body}"), format!("the ORBAT: {body}"), format!("put simply: {body}"), format!("resume of plan: {body}"), format!("the works: {body}"), format!("{body} - that's about the size of it")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::TwentyThird) => [format!("righto, {body}"), format!("okey-doke, {body}"), format!("{body} - tidy"), format!("{body} - golden"), format!("deffo, {body}"), format!("{body} - my thoughts exactly"), format!("{body} - love it"), format!("choice, {body}"), format!("just so, {body}"), format!("can lah, {body}"), format!("{body} - is good, we do this")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::TwentyThird) => match rng.random_range(0..16) {
            0 => format!("{body} - any red flags?"),
            1 => format!("here's my play: {body}"),
            2 => format!("laying this on the table: {body}"),
            3 => format!("{body} - does that gel?"),
            4 => format!("{body} - agree or no?"),
            5 => format!("would it work if {body}?"),
            6 => format!("my bid: {body}"),
            7 => format!("{body} - does it stack up?"),
            8 => format!("suppose {body}"),
            9 => format!("half-baked, but {body}"),
            10 => format!("{body} - who's with me?"),
            11 => format!("on balance, {body}"),
            12 => format!("{body}, no?"),
            _ => body,
        },
        (Act::Reject, Phrasings::TwentyFourth) => [format!("{body} - that'll end in tears"), format!("{body} - no bueno"), format!("{body}? not feasible"), format!("{body}? that's a stretch"), format!("{body} - that's nuts"), format!("{body} - not supported"), format!("{body}? this we cannot"), format!("{body} - that's a no-no"), format!("{body} - looks dodgy to me"), format!("pull the plug on {body}"), format!("{body} - that's a howler")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::TwentyFourth) => [format!("distilled: {body}"), format!("the battle rhythm: {body}"), format!("IAP: {body}"), format!("so where that leaves us: {body}"), format!("{body} - full stop"), format!("action replay: {body}"), format!("the schedule: {body}"), format!("whiteboard version: {body}"), format!("so, we make like this: {body}"), format!("fyi all, {body}"), format!("{body} - all present and correct")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::TwentyFourth) => [format!("{body} - legit"), format!("kk, {body}"), format!("{body} - bonzer"), format!("yass, {body}"), format!("{body} - class"), format!("{body} - magic"), format!("{body} - that suits"), format!("so ordered: {body}"), format!("{body} - very correct"), format!("{body} - lekker"), format!("can't fault it: {body}")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::TwentyFourth) => match rng.random_range(0..17) {
            0 => format!("kite-flying here: {body}"),
            1 => format!("{body} - amirite?"),
            2 => format!("{body} - game?"),
            3 => format!("my inclination: {body}"),
            4 => format!("{body} - how you find this?"),
            5 => format!("{body}, ja?"),
            6 => format!("provisionally, {body}"),
            7 => format!("one for the group: {body}"),
            8 => format!("{body} - your call, folks"),
            9 => format!("a sketch: {body}"),
            10 => format!("to my mind, {body}"),
            11 => format!("{body} - we good?"),
            12 => format!("{body} - does that compute?"),
            13 => format!("{body}, eh?"),
            _ => body,
        },
        (Act::Reject, Phrasings::TwentyFifth) => [format!("86 {body}"), format!("deep-six {body}"), format!("{body} - that's offside"), format!("abort {body}"), format!("{body} - that's a dud"), format!("{body} - DOA"), format!("{body}? on yer bike"), format!("{body} - total write-off"), format!("kibosh {body}"), format!("spike {body}"), format!("{body}? that'd be carnage")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::TwentyFifth) => [format!("the setlist: {body}"), format!("the docket: {body}"), format!("itinerary: {body}"), format!("dramatis personae: {body}"), format!("storyboard: {body}"), format!("highlights reel: {body}"), format!("loadsheet: {body}"), format!("warts and all: {body}"), format!("{body} - chapter and verse"), format!("the muster: {body}"), format!("{body} - that's the menu")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::TwentyFifth) => [format!("{body} - chef's kiss"), format!("heard, chef: {body}"), format!("{body} - merge it"), format!("LGTM, {body}"), format!("{body} - mint"), format!("{body} - wizard"), format!("yebo, {body}"), format!("{body} - ka pai"), format!("bravo, {body}"), format!("{body} - five by five"), format!("{body} - tickety-boo"), format!("{body} - shipshape")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::TwentyFifth) => match rng.random_range(0..19) {
            0 => format!("curveball: {body}"),
            1 => format!("{body} - sniff test?"),
            2 => format!("into the mix: {body}"),
            3 => format!("{body} - answers on a postcard"),
            4 => format!("{body} - vibes?"),
            5 => format!("wild card: {body}"),
            6 => format!("speculative punt: {body}"),
            7 => format!("brainstorming: {body}"),
            8 => format!("{body} - gauging interest"),
            9 => format!("riff: {body}"),
            10 => format!("out on a limb: {body}"),
            11 => format!("{body} - roast me"),
            12 => format!("from the cheap seats: {body}"),
            13 => format!("{body} - verdict?"),
            14 => format!("test drive: {body}"),
            15 => format!("{body} - chime in, y'all"),
            _ => body,
        },
        (Act::Reject, Phrasings::TwentySixth) => [format!("nuke {body}"), format!("torpedo {body}"), format!("{body}? get real"), format!("{body} - utter nonsense"), format!("{body} - unviable"), format!("{body} would backfire"), format!("trash {body}"), format!("{body} - nein"), format!("{body} - contraindicated"), format!("unsound: {body}"), format!("bury {body}")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::TwentySixth) => [format!("the CONOPS: {body}"), format!("in review: {body}"), format!("the outline: {body}"), format!("the roadmap: {body}"), format!("synthesis: {body}"), format!("snapshot: {body}"), format!("status report: {body}"), format!("the manifest: {body}"), format!("in essence: {body}"), format!("collating: {body}"), format!("{body} - that encapsulates it")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::TwentySixth) => [format!("{body} - based"), format!("{body} - rubber-stamped"), format!("parfait, {body}"), format!("claro, {body}"), format!("{body} - ratified"), format!("{body} - sterling"), format!("{body} - peachy"), format!("jawohl, {body}"), format!("{body} - oorah"), format!("{body} - valid"), format!("{body} - rad"), format!("superb, {body}")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::TwentySixth) => match rng.random_range(0..19) {
            0 => format!("conjecture: {body}"),
            1 => format!("{body} - RFC"),
            2 => format!("tbh {body}"),
            3 => format!("lowkey {body}"),
            4 => format!("musing: {body}"),
            5 => format!("scenario: {body}"),
            6 => format!("conceivably, {body}"),
            7 => format!("polling: {body}"),
            8 => format!("ballpark: {body}"),
            9 => format!("{body} - opinions?"),
            10 => format!("hunch: {body}"),
            11 => format!("perchance {body}"),
            12 => format!("{body} - pros and cons?"),
            13 => format!("{body}, innit?"),
            14 => format!("{body} - critiques invited"),
            15 => format!("{body} - input?"),
            _ => body,
        },
        (Act::Reject, Phrasings::TwentySeventh) => [format!("{body} - not a goer"), format!("{body}? pfft, no"), format!("{body} - too dicey"), format!("{body} - no can do"), format!("{body} - dead in the water"), format!("{body}? hell no"), format!("unpick {body}"), format!("can't endorse {body}"), format!("{body} - no sale"), format!("{body} - I'm a no"), format!("rescind {body}")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::TwentySeventh) => [format!("to reiterate: {body}"), format!("wrap-up: {body}"), format!("as briefed: {body}"), format!("for the handoff: {body}"), format!("the rollup: {body}"), format!("playback: {body}"), format!("briefing notes: {body}"), format!("the agreed order: {body}"), format!("mapping it all out: {body}"), format!("{body} - and that's a wrap"), format!("{body} - that's the plan, end of")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::TwentySeventh) => [format!("sgtm, {body}"), format!("{body} - gtg"), format!("ack, {body}"), format!("{body} 👍"), format!("{body} - no objection"), format!("{body} - bet"), format!("{body} - that flies"), format!("{body} - easy yes"), format!("{body} - a-ok"), format!("{body} - aight"), format!("{body} - dope"), format!("word, {body}")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::TwentySeventh) => match rng.random_range(0..19) {
            0 => format!("shower thought: {body}"),
            1 => format!("long shot: {body}"),
            2 => format!("{body} - too crazy?"),
            3 => format!("wondering about {body}"),
            4 => format!("in theory, {body}"),
            5 => format!("{body} - flag if wrong"),
            6 => format!("candidate plan: {body}"),
            7 => format!("{body} - reactions?"),
            8 => format!("would anyone hate {body}?"),
            9 => format!("{body} - workable?"),
            10 => format!("thinking we do {body}"),
            11 => format!("idle thought: {body}"),
            12 => format!("{body} - happy to iterate"),
            13 => format!("in principle, {body}"),
            14 => format!("{body} - y/n?"),
            15 => format!("how would {body} go down?"),
            _ => body,
        },
        (Act::Reject, Phrasings::TwentyEighth) => [format!("{body} - I don't like it"), format!("{body} - leaves us exposed"), format!("{body} - not worth the risk"), format!("withdraw {body}"), format!("{body}? that's not right"), format!("{body} - not the way to go"), format!("{body} - I'm not convinced"), format!("{body}, wouldn't do that"), format!("{body} - wrong call"), format!("{body} - we'd lose time")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::TwentyEighth) => [format!("the run sheet: {body}"), format!("how it all goes: {body}"), format!("as it'll run: {body}"), format!("once more for everyone: {body}"), format!("the final layout: {body}"), format!("write this down: {body}"), format!("order of ops: {body}"), format!("lining it all up: {body}"), format!("for posterity: {body}"), format!("{body} - that covers all of it")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::TwentyEighth) => [format!("{body} - that's sound"), format!("{body} - on it"), format!("{body} - that'll work"), format!("{body} - confirmed"), format!("{body} - good shout"), format!("{body} - go with it"), format!("all good, {body}"), format!("{body} - top call"), format!("{body} - right answer"), format!("{body} - no issues here"), format!("{body} - totally")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::TwentyEighth) => match rng.random_range(0..17) {
            0 => format!("we could do {body}"),
            1 => format!("{body} - is that ok?"),
            2 => format!("if it helps, {body}"),
            3 => format!("here's one way: {body}"),
            4 => format!("offering up: {body}"),
            5 => format!("{body} - edits welcome"),
            6 => format!("a possible setup: {body}"),
            7 => format!("rough sequence: {body}"),
            8 => format!("{body} - can we lock that?"),
            9 => format!("my read: {body}"),
            10 => format!("{body} - any issues?"),
            11 => format!("is {body} doable?"),
            12 => format!("one way we could play it: {body}"),
            _ => body,
        },
        (Act::Reject, Phrasings::TwentyNinth) => [format!("{body} - unsafe, no"), format!("{body} - not a fan"), format!("{body} - that's a mess"), format!("{body} - doesn't add up"), format!("{body}? we can't afford that"), format!("undo {body}"), format!("{body} - flat no"), format!("{body} - counterproductive"), format!("dump {body}"), format!("{body} - pointless"), format!("{body} - that wastes a unit")].choose(rng).expect("x").clone(),
        (Act::Summary, Phrasings::TwentyNinth) => [format!("all steps: {body}"), format!("agenda: {body}"), format!("for clarity: {body}"), format!("pinning it down: {body}"), format!("board says: {body}"), format!("ledger: {body}"), format!("assembled plan: {body}"), format!("repeating for all: {body}"), format!("plan of attack: {body}"), format!("{body} - nothing left out"), format!("roll call: {body}")].choose(rng).expect("x").clone(),
        (Act::Accept, Phrasings::TwentyNinth) => [format!("{body} - wise"), format!("{body} - logical"), format!("{body} - keep that"), format!("{body} 👌"), format!("{body} - efficient"), format!("{body} - that's clever"), format!("{body} - much better"), format!("{body} - clean"), format!("{body} - I'll take that"), format!("*nods* {body}"), format!("{body} - strong")].choose(rng).expect("x").clone(),
        (Act::Propose, Phrasings::TwentyNinth) => match rng.random_range(0..19) {
            0 => format!("could be {body}"),
            1 => format!("{body} - anyone against?"),
            2 => format!("{body} - better ideas?"),
            3 => format!("pondering {body}"),
            4 => format!("{body} - counterproposals?"),
            5 => format!("alternatively, {body}"),
            6 => format!("{body} - correct me"),
            7 => format!("{body} - good or not?"),
            8 => format!("here goes: {body}"),
            9 => format!("mock-up: {body}"),
            10 => format!("{body} - agreeable?"),
            11 => format!("{body} - challenge it"),
            12 => format!("tempted by {body}"),
            13 => format!("proto-plan: {body}"),
            _ => body,
        },
        (Act::Propose, _) => {
            let hedge = ["", "", "", "ok so ", "um, ", "I think ", "maybe ", "guys, "].choose(rng).expect("x");
            format!("{hedge}{body}")
        }
    };
    misspell(&text, rng)
}

/// Now and then a longer word loses a letter, doubles one or swaps two.
fn misspell(text: &str, rng: &mut Pcg64) -> String {
    text.split(' ')
        .map(|word| {
            let chars: Vec<char> = word.chars().collect();
            if chars.len() < 5 || !chars.iter().all(|c| c.is_ascii_lowercase()) || !rng.random_bool(0.04) {
                return word.to_string();
            }
            let mut c = chars.clone();
            let i = rng.random_range(1..c.len() - 1);
            match rng.random_range(0..3) {
                0 => {
                    c.remove(i);
                }
                1 => c.insert(i, c[i]),
                _ => c.swap(i, i + 1),
            }
            c.into_iter().collect()
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// A session with its dialogue replaced by what a tagger made of its chat, for comparing the
/// final plan from tagged input with the one from gold tags.
pub fn with_dialogue(session: &Session, utterances: Vec<Utterance>) -> Session {
    let lines = utterances
        .into_iter()
        .enumerate()
        .map(|(i, utterance)| protocol::DialogueLine { label: Some(format!("U{}", i + 1)), act: None, utterance, line: i as u32 + 1 })
        .collect();
    Session { dialogue: protocol::Dialogue::new(lines), ..session.clone() }
}

/// Tag-level scores of one line: `(true positives, tagged, gold)` predicates, `(agreeing,
/// compared)` pairs' relative order.
pub fn score(gold: &Utterance, tagged: Option<&Utterance>) -> ((usize, usize, usize), (usize, usize)) {
    let g: Vec<(usize, &Predicate)> = gold.mentions().collect();
    let Some(t) = tagged else { return ((0, 0, g.len()), (0, 0)) };
    let t: Vec<(usize, &Predicate)> = t.mentions().collect();
    let tp = t.iter().filter(|(_, p)| g.iter().any(|(_, q)| q == p)).count();
    let mut agree = 0;
    let mut compared = 0;
    for (a, (sa, pa)) in g.iter().enumerate() {
        for (sb, pb) in &g[a + 1..] {
            let (Some(ta), Some(tb)) = (t.iter().find(|(_, p)| p == pa).map(|x| x.0), t.iter().find(|(_, p)| p == pb).map(|x| x.0)) else { continue };
            compared += 1;
            if sa.cmp(sb) == ta.cmp(&tb) {
                agree += 1;
            }
        }
    }
    ((tp, t.len(), g.len()), (agree, compared))
}
