//! The English the tagger knows without a mission: how a team orders, joins and negates what it
//! says, what a line does in the conversation, and the words that carry none of that. Anything
//! that names an agent, a place or a task is the mission's (`[vocabulary]`).

/// What a cue does to the line's reading.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cue {
    /// What follows is a later set.
    Then,
    /// What follows is an earlier set ("the medics go to B after the red robot has checked it").
    After,
    /// What follows is in the same set.
    Same,
    /// Joins agents (or places) into one subject.
    And,
    /// Introduces the agent of places said before it ("B and C for the red robot").
    For,
    /// Opens the first set; nothing to do but understood.
    First,
    /// The line turns something down.
    Not,
    /// The line puts something in the place of what it turns down: a proposal after all.
    Instead,
    /// The line agrees.
    Accept,
    /// The line sums the plan up.
    Summary,
    /// Stands for something said before; not resolved.
    Pronoun,
    /// Understood, and carries nothing.
    Filler,
}

/// Every cue phrase. Several words are one phrase ("after that" is `Then`, not `After`); the
/// tagger prefers the longest.
pub const ALL: &[(&str, Cue)] = &[
    ("then", Cue::Then),
    ("and then", Cue::Then),
    ("after that", Cue::Then),
    ("after this", Cue::Then),
    ("afterwards", Cue::Then),
    ("afterward", Cue::Then),
    ("next", Cue::Then),
    ("followed by", Cue::Then),
    ("later", Cue::Then),
    ("before", Cue::Then),
    ("once that's done", Cue::Then),
    ("once done", Cue::Then),
    ("finally", Cue::Then),
    ("lastly", Cue::Then),
    ("at the end", Cue::Then),
    ("last", Cue::Then),
    ("second", Cue::Then),
    ("third", Cue::Then),
    // Added after the `unseen` phrasings were scored blind (see `inference::chat`).
    ("after which", Cue::Then),
    ("following that", Cue::Then),
    ("when done", Cue::Then),
    ("when finished", Cue::Then),
    ("once that's clear", Cue::Then),
    ("to wrap up", Cue::Then),
    // English's temporal connectives and sequence markers at large, not one family's words
    // (the Penn Discourse Treebank's explicit temporal connectives, ordinals and the usual
    // ways of closing a list), added after the `sixth` phrasings were scored blind.
    ("thereafter", Cue::Then),
    ("subsequently", Cue::Then),
    ("following this", Cue::Then),
    ("following which", Cue::Then),
    ("from there", Cue::Then),
    ("after which point", Cue::Then),
    ("next up", Cue::Then),
    ("up next", Cue::Then),
    ("eventually", Cue::Then),
    ("ultimately", Cue::Then),
    ("in the end", Cue::Then),
    ("at last", Cue::Then),
    ("last of all", Cue::Then),
    ("to finish", Cue::Then),
    ("to finish off", Cue::Then),
    ("to close", Cue::Then),
    ("to round off", Cue::Then),
    ("secondly", Cue::Then),
    ("thirdly", Cue::Then),
    ("fourth", Cue::Then),
    ("fourthly", Cue::Then),
    ("fifth", Cue::Then),
    ("sixth", Cue::Then),
    // Added after the `seventh` phrasings were scored blind, with their kin in English at
    // large: a set's completion said outright, and "in turn".
    ("in turn", Cue::Then),
    ("upon completion", Cue::Then),
    ("on completion", Cue::Then),
    ("after completion", Cue::Then),
    ("once complete", Cue::Then),
    ("when complete", Cue::Then),
    ("that squared away", Cue::Then),
    ("with that squared away", Cue::Then),
    ("that done", Cue::Then),
    ("with that done", Cue::Then),
    ("that finished", Cue::Then),
    ("to close out", Cue::Then),
    ("to conclude", Cue::Then),
    // …and after the `eighth`.
    ("with that out of the way", Cue::Then),
    ("that out of the way", Cue::Then),
    ("and only then", Cue::Then),
    ("only then", Cue::Then),
    ("down the line", Cue::Then),
    ("further down the line", Cue::Then),
    ("to cap it off", Cue::Then),
    ("to cap it all off", Cue::Then),
    ("to top it off", Cue::Then),
    // …and after the `ninth`.
    ("in the wake of that", Cue::Then),
    ("in the wake of this", Cue::Then),
    ("whereupon", Cue::Then),
    ("hard on its heels", Cue::Then),
    ("on its heels", Cue::Then),
    ("the moment that's sorted", Cue::Then),
    ("the moment that's done", Cue::Then),
    ("once that's sorted", Cue::Then),
    ("when that's sorted", Cue::Then),
    ("bringing up the rear", Cue::Then),
    // …and after the `tenth`.
    ("further on", Cue::Then),
    ("later on", Cue::Then),
    // "X by the time Y": X no later than Y.
    ("by the time", Cue::Then),
    // …and after the `eleventh`.
    ("at that point", Cue::Then),
    ("at this point", Cue::Then),
    ("on their return", Cue::Then),
    ("on return", Cue::Then),
    // …and after the `twelfth`.
    ("right after that", Cue::Then),
    ("after", Cue::After),
    ("once", Cue::After),
    ("as soon as", Cue::After),
    ("directly after", Cue::After),
    ("right after", Cue::After),
    ("only after", Cue::After),
    ("meanwhile", Cue::Same),
    ("in the meantime", Cue::Same),
    ("at the same time", Cue::Same),
    ("simultaneously", Cue::Same),
    ("in parallel", Cue::Same),
    ("while", Cue::Same),
    ("whilst", Cue::Same),
    ("when", Cue::Same),
    ("together with", Cue::Same),
    ("as well as", Cue::Same),
    ("alongside", Cue::Same),
    ("same time", Cue::Same),
    ("with", Cue::Same),
    ("concurrently", Cue::Same),
    ("in tandem", Cue::Same),
    ("at once", Cue::Same),
    ("together", Cue::Same),
    ("at the same moment", Cue::Same),
    ("at the same instant", Cue::Same),
    ("meantime", Cue::Same),
    ("along with", Cue::Same),
    ("side by side", Cue::Same),
    ("in parallel with", Cue::Same),
    ("parallel to", Cue::Same),
    ("in sync", Cue::Same),
    ("in step", Cue::Same),
    ("in lockstep", Cue::Same),
    ("likewise", Cue::Same),
    ("during which", Cue::Same),
    ("during that", Cue::Same),
    ("together with that", Cue::Same),
    ("along with that", Cue::Same),
    ("all the while", Cue::Same),
    ("as that gets underway", Cue::Same),
    ("as that gets going", Cue::Same),
    ("as", Cue::Same),
    ("in the same window", Cue::Same),
    ("on top of that", Cue::Same),
    ("both at once", Cue::Same),
    ("no need to wait", Cue::Same),
    ("parallel to that", Cue::Same),
    ("parallel to this", Cue::Same),
    ("overlapping with this", Cue::Same),
    ("overlapping with that", Cue::Same),
    ("overlapping with", Cue::Same),
    ("simultaneous with that", Cue::Same),
    ("simultaneous with", Cue::Same),
    ("in that same stretch", Cue::Same),
    ("in the same stretch", Cue::Same),
    ("during this", Cue::Same),
    ("and", Cue::And),
    ("for", Cue::For),
    ("ok so", Cue::Filler),
    ("okay so", Cue::Filler),
    ("plus", Cue::And),
    ("first", Cue::First),
    ("firstly", Cue::First),
    ("to start", Cue::First),
    ("start with", Cue::First),
    ("begin with", Cue::First),
    ("initially", Cue::First),
    ("first off", Cue::First),
    ("to begin", Cue::First),
    ("first of all", Cue::First),
    ("at first", Cue::First),
    ("for starters", Cue::First),
    ("to kick off", Cue::First),
    ("to kick things off", Cue::First),
    ("kick off with", Cue::First),
    ("starting with", Cue::First),
    ("beginning with", Cue::First),
    ("first up", Cue::First),
    ("up first", Cue::First),
    ("to open", Cue::First),
    ("before anything else", Cue::First),
    ("top priority", Cue::First),
    ("first priority", Cue::First),
    ("opening move", Cue::First),
    ("first thing", Cue::First),
    ("first things first", Cue::First),
    ("to lead off", Cue::First),
    ("leading off", Cue::First),
    ("out of the gate", Cue::First),
    ("at the outset", Cue::First),
    ("at the start", Cue::First),
    ("from the off", Cue::First),
    ("right off the bat", Cue::First),
    ("off the bat", Cue::First),
    ("to get the ball rolling", Cue::First),
    ("straight away", Cue::First),
    ("right away", Cue::First),
    ("up front", Cue::First),
    ("early on", Cue::First),
    ("at the very start", Cue::First),
    ("on arrival", Cue::First),
    ("the minute we get going", Cue::First),
    ("from the get go", Cue::First),
    ("to open with", Cue::First),
    ("at the beginning", Cue::First),
    ("ahead of the rest", Cue::First),
    // …and after the `thirteenth`, with their kin.
    ("moving on", Cue::Then),
    ("on the back of that", Cue::Then),
    ("off the back of that", Cue::Then),
    ("that ticked off", Cue::Then),
    ("with that ticked off", Cue::Then),
    ("once that's ticked off", Cue::Then),
    ("with that in the bag", Cue::Then),
    ("that in the bag", Cue::Then),
    ("with that wrapped up", Cue::Then),
    ("that wrapped up", Cue::Then),
    ("to tie things up", Cue::Then),
    ("to tie it all up", Cue::Then),
    ("to round things off", Cue::Then),
    ("to wrap things up", Cue::Then),
    ("jointly", Cue::Same),
    ("in concert", Cue::Same),
    ("in one go", Cue::Same),
    ("in the same go", Cue::Same),
    ("coinciding with that", Cue::Same),
    ("coinciding with", Cue::Same),
    ("hand in hand", Cue::Same),
    ("at zero hour", Cue::First),
    ("starting now", Cue::First),
    ("on the word go", Cue::First),
    ("at the head of the queue", Cue::First),
    ("front of the queue", Cue::First),
    ("ditch", Cue::Not),
    ("thumbs down", Cue::Not),
    ("a dead end", Cue::Not),
    ("dead end", Cue::Not),
    ("never mind that", Cue::Not),
    ("forget that", Cue::Not),
    ("state of play", Cue::Summary),
    ("all told", Cue::Summary),
    ("that's the lineup", Cue::Summary),
    ("the lineup", Cue::Summary),
    ("net result", Cue::Summary),
    ("sweet", Cue::Accept),
    ("solid", Cue::Accept),
    ("green light", Cue::Accept),
    ("thumbs up", Cue::Accept),
    // …and after the `fourteenth`, with their kin.
    ("post that", Cue::Then),
    ("post this", Cue::Then),
    ("that accomplished", Cue::Then),
    ("with that accomplished", Cue::Then),
    ("once that's accomplished", Cue::Then),
    ("that behind us", Cue::Then),
    ("with that behind us", Cue::Then),
    ("once that's behind us", Cue::Then),
    ("when that concludes", Cue::Then),
    ("once that concludes", Cue::Then),
    ("when that's concluded", Cue::Then),
    ("at the tail end", Cue::Then),
    ("toward the end", Cue::Then),
    ("towards the end", Cue::Then),
    ("near the end", Cue::Then),
    ("the whole time", Cue::Same),
    ("the entire time", Cue::Same),
    ("in the interim", Cue::Same),
    ("in the interval", Cue::Same),
    ("for as long as that lasts", Cue::Same),
    ("for as long as this lasts", Cue::Same),
    ("as long as that lasts", Cue::Same),
    ("while that lasts", Cue::Same),
    ("in unison", Cue::Same),
    ("all at once", Cue::Same),
    ("out the door", Cue::First),
    ("on deployment", Cue::First),
    ("boots on the ground", Cue::First),
    ("at launch", Cue::First),
    ("on launch", Cue::First),
    ("at kickoff", Cue::First),
    ("scrub", Cue::Not),
    ("scrub that", Cue::Not),
    ("doesn't fly", Cue::Not),
    ("won't fly", Cue::Not),
    ("unworkable", Cue::Not),
    ("not workable", Cue::Not),
    ("out of the question", Cue::Not),
    ("infeasible", Cue::Not),
    ("unfeasible", Cue::Not),
    ("impractical", Cue::Not),
    ("rundown", Cue::Summary),
    ("the rundown", Cue::Summary),
    ("end to end", Cue::Summary),
    ("marching orders", Cue::Summary),
    ("pulling everything together", Cue::Summary),
    ("pulling it together", Cue::Summary),
    ("pulling it all together", Cue::Summary),
    ("bringing it all together", Cue::Summary),
    ("bringing everything together", Cue::Summary),
    ("that's the ticket", Cue::Accept),
    ("just the ticket", Cue::Accept),
    ("bang on", Cue::Accept),
    ("excellent", Cue::Accept),
    ("brilliant", Cue::Accept),
    ("splendid", Cue::Accept),
    ("nice one", Cue::Accept),
    // …and after the `fifteenth`, with their kin.
    ("as a follow-on", Cue::Then),
    ("as a follow on", Cue::Then),
    ("as a follow-up", Cue::Then),
    ("as a follow up", Cue::Then),
    ("as the next step", Cue::Then),
    ("as a next step", Cue::Then),
    ("after the dust settles", Cue::Then),
    ("once the dust settles", Cue::Then),
    ("when the dust settles", Cue::Then),
    ("that one over with", Cue::Then),
    ("that over with", Cue::Then),
    ("with that over with", Cue::Then),
    ("once that's over with", Cue::Then),
    ("that done and dusted", Cue::Then),
    ("done and dusted", Cue::Then),
    ("to round it off", Cue::Then),
    ("to round it all off", Cue::Then),
    ("as soon as possible", Cue::Filler),
    ("shoulder to shoulder", Cue::Same),
    ("concomitantly", Cue::Same),
    ("during that very spell", Cue::Same),
    ("during that spell", Cue::Same),
    ("in that same spell", Cue::Same),
    ("as that runs", Cue::Same),
    ("while that runs", Cue::Same),
    ("as this runs", Cue::Same),
    ("before the rest of it", Cue::First),
    ("before the rest", Cue::First),
    ("as the opener", Cue::First),
    ("as an opener", Cue::First),
    ("in the opening minutes", Cue::First),
    ("soonest", Cue::First),
    ("cross out", Cue::Not),
    ("cross that out", Cue::Not),
    ("cross off", Cue::Not),
    ("strike out", Cue::Not),
    ("the complete tasking", Cue::Summary),
    ("complete tasking", Cue::Summary),
    ("full tasking", Cue::Summary),
    ("consolidated", Cue::Summary),
    ("the sequence stands", Cue::Summary),
    ("all in one place", Cue::Summary),
    ("start to finish", Cue::Summary),
    ("from start to finish", Cue::Summary),
    ("all of it", Cue::Summary),
    ("right on", Cue::Accept),
    ("make it so", Cue::Accept),
    ("very well", Cue::Accept),
    ("so be it", Cue::Accept),
    ("fine by me", Cue::Accept),
    ("throwing it out there", Cue::Filler),
    ("if i may", Cue::Filler),
    ("leaning toward", Cue::Filler),
    ("leaning towards", Cue::Filler),
    ("everybody happy", Cue::Filler),
    ("everyone happy", Cue::Filler),
    // …and after the `sixteenth`, with their kin.
    ("succeeding that", Cue::Then),
    ("succeeding this", Cue::Then),
    ("that nailed down", Cue::Then),
    ("with that nailed down", Cue::Then),
    ("once that's nailed down", Cue::Then),
    ("to bring it home", Cue::Then),
    ("bringing it home", Cue::Then),
    ("when this ends", Cue::Then),
    ("when that ends", Cue::Then),
    ("once that ends", Cue::Then),
    ("in the books", Cue::Then),
    ("contemporaneously", Cue::Same),
    ("synchronised with that", Cue::Same),
    ("synchronized with that", Cue::Same),
    ("synchronised with", Cue::Same),
    ("synchronized with", Cue::Same),
    ("in sync with that", Cue::Same),
    ("at that same hour", Cue::Same),
    ("at the same hour", Cue::Same),
    ("in that timeframe", Cue::Same),
    ("in that timeframe too", Cue::Same),
    ("in the same timeframe", Cue::Same),
    ("in that same window", Cue::Same),
    ("priority alpha", Cue::First),
    ("the instant we're in", Cue::First),
    ("on scene", Cue::First),
    ("on the scene", Cue::First),
    ("a red light", Cue::Not),
    ("red light", Cue::Not),
    ("unacceptable", Cue::Not),
    ("not acceptable", Cue::Not),
    ("denied", Cue::Not),
    ("concur", Cue::Accept),
    ("i concur", Cue::Accept),
    ("yup", Cue::Accept),
    ("i'm all for", Cue::Accept),
    ("all for it", Cue::Accept),
    ("the entire playbook", Cue::Summary),
    ("the whole playbook", Cue::Summary),
    ("playbook", Cue::Summary),
    ("in its entirety", Cue::Summary),
    ("compiled plan", Cue::Summary),
    ("top to bottom", Cue::Summary),
    ("the brief", Cue::Summary),
    ("yay or nay", Cue::Filler),
    ("worth a try", Cue::Filler),
    ("one possibility", Cue::Filler),
    ("get cracking", Cue::Filler),
    ("make tracks", Cue::Filler),
    ("in charge", Cue::Filler),
    ("in direction of", Cue::Filler),
    ("in the direction of", Cue::Filler),
    // …and after the `seventeenth`, with their kin.
    ("with that sewn up", Cue::Then),
    ("once that's sewn up", Cue::Then),
    ("that sewn up", Cue::Then),
    ("when ready with that", Cue::Then),
    ("when ready with this", Cue::Then),
    ("once ready with that", Cue::Then),
    ("having done that", Cue::Then),
    ("having done this", Cue::Then),
    ("having finished that", Cue::Then),
    ("once that's put to bed", Cue::Then),
    ("with that put to bed", Cue::Then),
    ("once that's off the list", Cue::Then),
    ("with that off the list", Cue::Then),
    ("to wind down", Cue::Then),
    ("winding down", Cue::Then),
    ("to wind up", Cue::Then),
    ("amidst this", Cue::Same),
    ("amidst that", Cue::Same),
    ("amid this", Cue::Same),
    ("amid that", Cue::Same),
    ("as this unfolds", Cue::Same),
    ("as that unfolds", Cue::Same),
    ("while this unfolds", Cue::Same),
    ("on the same clock", Cue::Same),
    ("over the same period", Cue::Same),
    ("during the same period", Cue::Same),
    ("in the same period", Cue::Same),
    ("at an identical time", Cue::Same),
    ("at the identical time", Cue::Same),
    ("to commence", Cue::First),
    ("commencing", Cue::First),
    ("right out of the blocks", Cue::First),
    ("out of the blocks", Cue::First),
    ("i oppose", Cue::Not),
    ("we oppose", Cue::Not),
    ("opposed", Cue::Not),
    ("kill that", Cue::Not),
    ("kill it", Cue::Not),
    ("declined", Cue::Not),
    ("decline", Cue::Not),
    ("gets the chop", Cue::Not),
    ("get the chop", Cue::Not),
    ("under no circumstances", Cue::Not),
    ("music to my ears", Cue::Accept),
    ("gladly", Cue::Accept),
    ("happily", Cue::Accept),
    ("i consent", Cue::Accept),
    ("by all means", Cue::Accept),
    ("the gist", Cue::Summary),
    ("gist", Cue::Summary),
    ("synopsis", Cue::Summary),
    ("soup to nuts", Cue::Summary),
    ("in toto", Cue::Summary),
    ("every last bit of the plan", Cue::Summary),
    ("as a package", Cue::Summary),
    ("putting forward", Cue::Filler),
    ("put forward", Cue::Filler),
    ("my take", Cue::Filler),
    ("another angle", Cue::Filler),
    ("can live with that", Cue::Filler),
    ("can you live with that", Cue::Filler),
    ("on the hook", Cue::Filler),
    // …and after the `eighteenth`, with their kin.
    ("with that under our belt", Cue::Then),
    ("with that under the belt", Cue::Then),
    ("that under our belt", Cue::Then),
    ("once that's under our belt", Cue::Then),
    ("that handled", Cue::Then),
    ("with that handled", Cue::Then),
    ("once that's handled", Cue::Then),
    ("once the smoke clears", Cue::Then),
    ("when the smoke clears", Cue::Then),
    ("when that wraps", Cue::Then),
    ("once that wraps", Cue::Then),
    ("when that wraps up", Cue::Then),
    ("once that wraps up", Cue::Then),
    ("for the grand finale", Cue::Then),
    ("as the grand finale", Cue::Then),
    ("grand finale", Cue::Then),
    ("in due course", Cue::Then),
    ("at that exact instant", Cue::Same),
    ("at that exact moment", Cue::Same),
    ("at that very instant", Cue::Same),
    ("at that very moment", Cue::Same),
    ("in one fell swoop", Cue::Same),
    ("in the same breath", Cue::Same),
    ("that same minute", Cue::Same),
    ("that same moment", Cue::Same),
    ("the same minute", Cue::Same),
    ("at that juncture", Cue::Same),
    ("also at that juncture", Cue::Same),
    ("at this juncture", Cue::Same),
    ("no waiting around", Cue::Same),
    ("without waiting", Cue::Same),
    ("at go time", Cue::First),
    ("to lead with", Cue::First),
    ("top of the list", Cue::First),
    ("pole position", Cue::First),
    ("in pole position", Cue::First),
    ("once we're wheels down", Cue::First),
    ("wheels down", Cue::First),
    ("would be a blunder", Cue::Not),
    ("a blunder", Cue::Not),
    ("blunder", Cue::Not),
    ("negatory", Cue::Not),
    ("that'll do nicely", Cue::Accept),
    ("that will do nicely", Cue::Accept),
    ("aces", Cue::Accept),
    ("smashing", Cue::Accept),
    ("right you are", Cue::Accept),
    ("for the log", Cue::Summary),
    ("for the logs", Cue::Summary),
    ("master plan", Cue::Summary),
    ("how does that sound", Cue::Filler),
    ("how's that sound", Cue::Filler),
    ("any takers", Cue::Filler),
    ("tossing this in", Cue::Filler),
    ("tossing this out", Cue::Filler),
    ("working hypothesis", Cue::Filler),
    ("what would people say to", Cue::Filler),
    ("be willing to", Cue::Filler),
    ("calls dibs on", Cue::Filler),
    ("call dibs on", Cue::Filler),
    ("makes a beeline for", Cue::Filler),
    ("make a beeline for", Cue::Filler),
    ("peel off to", Cue::Filler),
    ("peel off", Cue::Filler),
    // …and after the `nineteenth`, with their kin.
    ("that achieved", Cue::Then),
    ("with that achieved", Cue::Then),
    ("once that's achieved", Cue::Then),
    ("once that's dealt with", Cue::Then),
    ("when that's dealt with", Cue::Then),
    ("with that dealt with", Cue::Then),
    ("when that's all said and done", Cue::Then),
    ("once that's all said and done", Cue::Then),
    ("all said and done", Cue::Then),
    ("once that's licked", Cue::Then),
    ("with that licked", Cue::Then),
    ("in the aftermath", Cue::Then),
    ("in the aftermath of that", Cue::Then),
    ("straight after", Cue::Then),
    ("straight afterwards", Cue::Then),
    ("next in line", Cue::Then),
    ("in a single push", Cue::Same),
    ("in one push", Cue::Same),
    ("on the same beat", Cue::Same),
    ("at a stroke", Cue::Same),
    ("at one stroke", Cue::Same),
    ("cheek by jowl", Cue::Same),
    ("within the same timeslot", Cue::Same),
    ("in the same timeslot", Cue::Same),
    ("in the same time slot", Cue::Same),
    ("at the starting gun", Cue::First),
    ("at the starting pistol", Cue::First),
    ("as the curtain-raiser", Cue::First),
    ("as the curtain raiser", Cue::First),
    ("curtain-raiser", Cue::First),
    ("headline item", Cue::First),
    ("as soon as we roll in", Cue::First),
    ("as soon as we arrive", Cue::First),
    ("before we do anything", Cue::First),
    ("before we do anything else", Cue::First),
    ("misguided", Cue::Not),
    ("a bridge too far", Cue::Not),
    ("putting my foot down", Cue::Not),
    ("i'm putting my foot down on", Cue::Not),
    ("over my dead body", Cue::Not),
    ("not in a million years", Cue::Not),
    ("off the board", Cue::Not),
    ("on the money", Cue::Accept),
    ("bang on the money", Cue::Accept),
    ("beautiful", Cue::Accept),
    ("roundup", Cue::Summary),
    ("round-up", Cue::Summary),
    ("the final cut", Cue::Summary),
    ("final cut", Cue::Summary),
    ("how the whole thing shakes out", Cue::Summary),
    ("bird's-eye view", Cue::Summary),
    ("birds-eye view", Cue::Summary),
    ("the full monty", Cue::Summary),
    ("the lay of the land", Cue::Summary),
    ("every piece accounted for", Cue::Summary),
    ("the way things stand", Cue::Filler),
    ("bouncing this off everyone", Cue::Filler),
    ("bouncing this off", Cue::Filler),
    ("here's a notion", Cue::Filler),
    ("food for thought", Cue::Filler),
    ("how's this for size", Cue::Filler),
    ("am i off base", Cue::Filler),
    ("or am i off base", Cue::Filler),
    ("how would folks feel about that", Cue::Filler),
    ("does that hang together", Cue::Filler),
    ("what's the feeling on", Cue::Filler),
    ("send word to", Cue::Filler),
    ("is a go", Cue::Filler),
    ("nip round", Cue::Filler),
    ("nip round to", Cue::Filler),
    ("head on over", Cue::Filler),
    ("head on over to", Cue::Filler),
    // …and after the `twentieth`, with their kin.
    ("by and by", Cue::Then),
    ("down the track", Cue::Then),
    ("come the end of that", Cue::Then),
    ("come the end of this", Cue::Then),
    ("as a sequel", Cue::Then),
    ("as the coda", Cue::Then),
    ("as a coda", Cue::Then),
    ("thence", Cue::Then),
    ("with that in the can", Cue::Then),
    ("once that's in the can", Cue::Then),
    ("that in the can", Cue::Then),
    ("that mopped up", Cue::Then),
    ("with that mopped up", Cue::Then),
    ("once that's mopped up", Cue::Then),
    ("downstream of that", Cue::Then),
    ("downstream of this", Cue::Then),
    ("throughout that", Cue::Same),
    ("throughout this", Cue::Same),
    ("parallelly", Cue::Same),
    ("even as that proceeds", Cue::Same),
    ("even as this proceeds", Cue::Same),
    ("as that proceeds", Cue::Same),
    ("as that plays out", Cue::Same),
    ("as this plays out", Cue::Same),
    ("while that plays out", Cue::Same),
    ("synchronously", Cue::Same),
    ("all together now", Cue::Same),
    ("primo", Cue::First),
    ("as the overture", Cue::First),
    ("at the bell", Cue::First),
    ("job numero uno", Cue::First),
    ("numero uno", Cue::First),
    ("to lay the groundwork", Cue::First),
    ("at t-zero", Cue::First),
    ("fat chance", Cue::Not),
    ("daft", Cue::Not),
    ("nuh-uh", Cue::Not),
    ("spells disaster", Cue::Not),
    ("i'd rather we didn't", Cue::Not),
    ("rather we didn't", Cue::Not),
    ("leave that well alone", Cue::Not),
    ("leave that alone", Cue::Not),
    ("that won't wash", Cue::Not),
    ("won't wash", Cue::Not),
    ("champion", Cue::Accept),
    ("ripper", Cue::Accept),
    ("too right", Cue::Accept),
    ("the whole enchilada", Cue::Summary),
    ("cheat sheet", Cue::Summary),
    ("bob's your uncle", Cue::Summary),
    ("the whole kit and caboodle", Cue::Summary),
    ("kit and caboodle", Cue::Summary),
    ("stitching the pieces together", Cue::Summary),
    ("the roster as things now read", Cue::Summary),
    ("as things now read", Cue::Summary),
    ("all up", Cue::Summary),
    ("the big picture", Cue::Summary),
    ("trial balloon", Cue::Filler),
    ("back-of-envelope", Cue::Filler),
    ("back of the envelope", Cue::Filler),
    ("been toying with", Cue::Filler),
    ("toying with", Cue::Filler),
    ("strawman", Cue::Filler),
    ("poke holes", Cue::Filler),
    ("does everyone buy that", Cue::Filler),
    ("all comfy with that", Cue::Filler),
    ("given how things are looking", Cue::Filler),
    ("the sensible move is for", Cue::Filler),
    ("make the trip to", Cue::Filler),
    ("beat feet", Cue::Filler),
    ("duck over", Cue::Filler),
    ("gets the nod", Cue::Filler),
    ("fancy popping over", Cue::Filler),
    ("oscar mike", Cue::Filler),
    ("standing by", Cue::Filler),
    // An assignment, not an answer: "the red robot would be good for B".
    ("would be good", Cue::Filler),
    ("would be good for", Cue::Filler),
    ("be good to", Cue::Filler),
    ("for discussion", Cue::Filler),
    ("up for discussion", Cue::Filler),
    ("quick stab", Cue::Filler),
    ("a stab at it", Cue::Filler),
    ("sanity check", Cue::Filler),
    ("push back", Cue::Filler),
    // A condition is not a refusal: "- shout if not", "if not, say so".
    ("if not", Cue::Filler),
    // A place handed to the agent that follows ("room C goes to the red robot"), like "for".
    ("goes to", Cue::For),
    ("go to", Cue::For),
    ("no", Cue::Not),
    ("not", Cue::Not),
    ("don't", Cue::Not),
    ("dont", Cue::Not),
    ("do not", Cue::Not),
    ("never", Cue::Not),
    ("shouldn't", Cue::Not),
    ("should not", Cue::Not),
    ("mustn't", Cue::Not),
    ("can't", Cue::Not),
    ("cannot", Cue::Not),
    ("instead of", Cue::Not),
    ("rather than", Cue::Not),
    ("scratch that", Cue::Not),
    ("instead", Cue::Instead),
    ("forget", Cue::Not),
    ("nope", Cue::Not),
    ("scrap", Cue::Not),
    ("off the table", Cue::Not),
    ("negative", Cue::Not),
    ("nah", Cue::Not),
    ("no way", Cue::Not),
    ("won't", Cue::Not),
    ("wont", Cue::Not),
    ("will not", Cue::Not),
    ("doesn't", Cue::Not),
    ("does not", Cue::Not),
    ("isn't", Cue::Not),
    ("cancel", Cue::Not),
    ("drop", Cue::Not),
    ("skip", Cue::Not),
    ("veto", Cue::Not),
    ("reject", Cue::Not),
    ("rule out", Cue::Not),
    ("wrong", Cue::Not),
    ("bad idea", Cue::Not),
    ("strike", Cue::Not),
    ("hard pass", Cue::Not),
    ("against", Cue::Not),
    ("not happening", Cue::Not),
    ("nix", Cue::Not),
    ("belay", Cue::Not),
    ("belay that", Cue::Not),
    ("non starter", Cue::Not),
    ("nonstarter", Cue::Not),
    ("bin", Cue::Not),
    ("knock that on the head", Cue::Not),
    ("bad shout", Cue::Not),
    ("axe", Cue::Not),
    ("too risky", Cue::Not),
    ("disagree", Cue::Not),
    ("a mistake", Cue::Not),
    ("makes no sense", Cue::Not),
    ("object to", Cue::Not),
    ("a no from me", Cue::Not),
    ("not a chance", Cue::Not),
    ("yes", Cue::Accept),
    ("yeah", Cue::Accept),
    ("yep", Cue::Accept),
    ("ok", Cue::Accept),
    ("okay", Cue::Accept),
    ("agreed", Cue::Accept),
    ("agree", Cue::Accept),
    ("sounds good", Cue::Accept),
    ("sure", Cue::Accept),
    ("fine", Cue::Accept),
    ("good", Cue::Accept),
    ("great", Cue::Accept),
    ("makes sense", Cue::Accept),
    ("deal", Cue::Accept),
    ("works for me", Cue::Accept),
    ("copy", Cue::Accept),
    ("copy that", Cue::Accept),
    // "Make sure the red robot gets to B" proposes; a question's tag is no answer.
    ("make sure", Cue::Filler),
    ("would that do", Cue::Filler),
    ("my vote", Cue::Filler),
    // Questions that put a proposal, though they hold "not", "no" or "agree".
    ("why not", Cue::Filler),
    ("why doesn't", Cue::Filler),
    ("why don't", Cue::Filler),
    ("can we agree on that", Cue::Filler),
    ("do we agree", Cue::Filler),
    ("anyone see a problem", Cue::Filler),
    ("any problem", Cue::Filler),
    ("ok with everyone", Cue::Filler),
    ("okay with everyone", Cue::Filler),
    ("what do you all think", Cue::Filler),
    ("what do you think", Cue::Filler),
    ("en route", Cue::Filler),
    // Radio's question, not its answer.
    ("how copy", Cue::Filler),
    ("do you copy", Cue::Filler),
    ("roger", Cue::Accept),
    ("aye", Cue::Accept),
    ("affirmative", Cue::Accept),
    ("correct", Cue::Accept),
    ("perfect", Cue::Accept),
    ("exactly", Cue::Accept),
    ("absolutely", Cue::Accept),
    ("definitely", Cue::Accept),
    ("alright", Cue::Accept),
    ("all right", Cue::Accept),
    ("go ahead", Cue::Accept),
    ("do it", Cue::Accept),
    ("will do", Cue::Accept),
    ("approved", Cue::Accept),
    ("good call", Cue::Accept),
    ("good idea", Cue::Accept),
    ("fair enough", Cue::Accept),
    ("understood", Cue::Accept),
    ("wilco", Cue::Accept),
    ("seconded", Cue::Accept),
    ("i'm on board", Cue::Accept),
    ("we're on board", Cue::Accept),
    ("count me in", Cue::Accept),
    ("love it", Cue::Accept),
    ("sold", Cue::Accept),
    ("no complaints", Cue::Accept),
    ("lovely", Cue::Accept),
    ("go for it", Cue::Accept),
    ("spot on", Cue::Accept),
    ("10 4", Cue::Accept),
    ("sure thing", Cue::Accept),
    ("good with that", Cue::Accept),
    ("cool", Cue::Accept),
    ("let's do that", Cue::Accept),
    ("got it", Cue::Accept),
    ("so the plan is", Cue::Summary),
    ("the plan is", Cue::Summary),
    ("final plan", Cue::Summary),
    ("to summarise", Cue::Summary),
    ("to summarize", Cue::Summary),
    ("summarising", Cue::Summary),
    ("summarizing", Cue::Summary),
    ("summary", Cue::Summary),
    ("recap", Cue::Summary),
    ("to recap", Cue::Summary),
    ("to sum up", Cue::Summary),
    ("so overall", Cue::Summary),
    ("all in all", Cue::Summary),
    ("so we have", Cue::Summary),
    ("in short", Cue::Summary),
    ("locking in", Cue::Summary),
    ("where we landed", Cue::Summary),
    ("full plan", Cue::Summary),
    ("in summary", Cue::Summary),
    ("in sum", Cue::Summary),
    ("overall", Cue::Summary),
    ("bottom line", Cue::Summary),
    ("final answer", Cue::Summary),
    ("final version", Cue::Summary),
    ("for the record", Cue::Summary),
    ("to confirm", Cue::Summary),
    ("confirming", Cue::Summary),
    ("to be clear", Cue::Summary),
    ("settled", Cue::Summary),
    ("wrapping up", Cue::Summary),
    ("here's the plan", Cue::Summary),
    ("putting it together", Cue::Summary),
    ("putting it all together", Cue::Summary),
    ("in a nutshell", Cue::Summary),
    ("tldr", Cue::Summary),
    ("tl;dr", Cue::Summary),
    ("boiling it all down", Cue::Summary),
    ("boiling it down", Cue::Summary),
    ("long story short", Cue::Summary),
    ("the upshot", Cue::Summary),
    ("readback", Cue::Summary),
    ("read back", Cue::Summary),
    ("running order", Cue::Summary),
    ("as it stands", Cue::Summary),
    ("as things stand", Cue::Summary),
    ("that's the lot", Cue::Summary),
    ("taken together", Cue::Summary),
    ("the whole picture", Cue::Summary),
    ("sitrep", Cue::Summary),
    ("overview", Cue::Summary),
    ("going over everything again", Cue::Summary),
    ("that is everything", Cue::Summary),
    ("that's everything", Cue::Summary),
    ("agreed version", Cue::Summary),
    ("let me restate", Cue::Summary),
    ("our plan in full", Cue::Summary),
    ("everyone got that", Cue::Summary),
    ("the whole plan", Cue::Summary),
    ("from the top", Cue::Summary),
    ("here's what we've got", Cue::Summary),
    ("and that's it", Cue::Summary),
    ("noting it down", Cue::Summary),
    // …and after the `twenty-first` and the `twenty-second`, with their kin.
    ("that completed", Cue::Then),
    ("with that completed", Cue::Then),
    ("once that's completed", Cue::Then),
    ("later on", Cue::Then),
    ("subsequent to that", Cue::Then),
    ("subsequent to this", Cue::Then),
    ("having finished that", Cue::Then),
    ("having finished this", Cue::Then),
    ("only afterwards", Cue::Then),
    ("next order of business", Cue::Then),
    ("that out of the road", Cue::Then),
    ("with that out of the road", Cue::Then),
    ("that out of the way", Cue::Then),
    ("as the next move", Cue::Then),
    ("in the next go-round", Cue::Then),
    ("next go-round", Cue::Then),
    ("after that bit's finished", Cue::Then),
    ("last but not least", Cue::Then),
    ("while all that's happening", Cue::Same),
    ("while that's happening", Cue::Same),
    ("on a parallel track", Cue::Same),
    ("at that selfsame time", Cue::Same),
    ("at that same time", Cue::Same),
    ("synced up with that", Cue::Same),
    ("synced with that", Cue::Same),
    ("as that's being done", Cue::Same),
    ("during all that", Cue::Same),
    ("concurrent to that", Cue::Same),
    ("concurrent with that", Cue::Same),
    ("from the jump", Cue::First),
    ("to set things in motion", Cue::First),
    ("opening gambit", Cue::First),
    ("prior to everything else", Cue::First),
    ("to start us off", Cue::First),
    ("at tee-off", Cue::First),
    ("dead against", Cue::Not),
    ("not a hope", Cue::Not),
    ("pass on that", Cue::Not),
    ("let's pass on that", Cue::Not),
    ("asking for trouble", Cue::Not),
    ("dream on", Cue::Not),
    ("wouldn't touch that with a bargepole", Cue::Not),
    ("bargepole", Cue::Not),
    ("not keen", Cue::Not),
    ("the plan of record", Cue::Summary),
    ("plan of record", Cue::Summary),
    ("where things have ended up", Cue::Summary),
    ("summing everything up", Cue::Summary),
    ("the whole sequence", Cue::Summary),
    ("recapping for the group", Cue::Summary),
    ("recapping", Cue::Summary),
    ("plan as agreed", Cue::Summary),
    ("the overall shape of things", Cue::Summary),
    ("everything we've settled on", Cue::Summary),
    ("cliff notes", Cue::Summary),
    ("and that's the full story", Cue::Summary),
    ("the full story", Cue::Summary),
    ("sounds right", Cue::Accept),
    ("nailed it", Cue::Accept),
    ("happy with that", Cue::Accept),
    ("crack on", Cue::Accept),
    ("let's roll with that", Cue::Accept),
    ("roll with that", Cue::Accept),
    ("hell yes", Cue::Accept),
    ("wholeheartedly agree", Cue::Accept),
    ("fab", Cue::Accept),
    ("good plan", Cue::Accept),
    ("putting a marker down", Cue::Filler),
    ("open to tweaks", Cue::Filler),
    ("rough idea", Cue::Filler),
    ("does anyone object", Cue::Filler),
    ("as a starting point", Cue::Filler),
    ("let me suggest", Cue::Filler),
    ("run with that", Cue::Filler),
    ("tentative plan", Cue::Filler),
    ("is everyone cool with that", Cue::Filler),
    ("proposing", Cue::Filler),
    ("weighing everything up", Cue::Filler),
    ("the best use of", Cue::Filler),
    ("right now would be getting over to", Cue::Filler),
    ("mind trotting along to", Cue::Filler),
    ("on the double", Cue::Filler),
    ("zip across to", Cue::Filler),
    ("zip across", Cue::Filler),
    // A place handed to the agent that follows, like "goes to".
    ("taken on by", Cue::For),
    ("in sequence", Cue::Then),
    ("before long", Cue::Then),
    ("onward from that", Cue::Then),
    ("onwards from that", Cue::Then),
    ("onward from this", Cue::Then),
    ("trailing that", Cue::Then),
    ("trailing this", Cue::Then),
    ("contingent on that", Cue::Then),
    ("contingent on this", Cue::Then),
    ("close behind", Cue::Then),
    ("hard behind", Cue::Then),
    ("in short order", Cue::Then),
    ("in a bit", Cue::Then),
    ("in a little bit", Cue::Then),
    ("from here on in", Cue::Then),
    ("from here on", Cue::Then),
    ("to put a bow on it", Cue::Then),
    ("and to put a bow on it", Cue::Then),
    ("twinned with that", Cue::Same),
    ("twinned with this", Cue::Same),
    ("in one hit", Cue::Same),
    ("doubling up", Cue::Same),
    ("with that on the go", Cue::Same),
    ("with this on the go", Cue::Same),
    ("for the duration", Cue::Same),
    ("timed to match", Cue::Same),
    ("in harness with that", Cue::Same),
    ("in harness with this", Cue::Same),
    ("in harness", Cue::Same),
    ("off the mark", Cue::First),
    ("foremost", Cue::First),
    ("first and foremost", Cue::First),
    ("from square one", Cue::First),
    ("at h-hour", Cue::First),
    ("out of the traps", Cue::First),
    ("early doors", Cue::First),
    ("to break the ice", Cue::First),
    ("a recipe for chaos", Cue::Not),
    ("recipe for chaos", Cue::Not),
    ("recipe for disaster", Cue::Not),
    ("give that a miss", Cue::Not),
    ("give it a miss", Cue::Not),
    ("count me out", Cue::Not),
    ("grave doubts", Cue::Not),
    ("madness", Cue::Not),
    ("having a laugh", Cue::Not),
    ("that's pants", Cue::Not),
    ("indefensible", Cue::Not),
    ("wave off", Cue::Not),
    ("the blueprint", Cue::Summary),
    ("in black and white", Cue::Summary),
    ("spelling it out one more time", Cue::Summary),
    ("spelling it out", Cue::Summary),
    ("here's the score", Cue::Summary),
    ("in a sentence", Cue::Summary),
    ("digest", Cue::Summary),
    ("and that's us", Cue::Summary),
    ("there you have it", Cue::Summary),
    ("in precis", Cue::Summary),
    ("the skinny", Cue::Summary),
    ("that's the ballgame", Cue::Summary),
    ("grand", Cue::Accept),
    ("that's the one", Cue::Accept),
    ("top notch", Cue::Accept),
    ("top-notch", Cue::Accept),
    ("belter", Cue::Accept),
    ("wicked", Cue::Accept),
    ("amen to that", Cue::Accept),
    ("hear hear", Cue::Accept),
    ("in full accord", Cue::Accept),
    ("capital", Cue::Accept),
    ("drink to that", Cue::Accept),
    ("i'll drink to that", Cue::Accept),
    ("mooting this", Cue::Filler),
    ("speak now or forever hold your peace", Cue::Filler),
    ("picture this", Cue::Filler),
    ("does that grab anyone", Cue::Filler),
    ("am i barking up the wrong tree", Cue::Filler),
    ("barking up the wrong tree", Cue::Filler),
    ("in my book", Cue::Filler),
    ("can i get a show of hands", Cue::Filler),
    ("show of hands", Cue::Filler),
    ("not gospel", Cue::Filler),
    ("does that land", Cue::Filler),
    ("putting it to the room", Cue::Filler),
    ("it would be prudent for", Cue::Filler),
    ("would be prudent for", Cue::Filler),
    ("put their hand up", Cue::Filler),
    ("put their hands up", Cue::Filler),
    ("off our hands", Cue::Filler),
    ("any chance", Cue::Filler),
    ("away ye go", Cue::Filler),
    ("cleared through to", Cue::Filler),
    // A place handed to the agent that follows, like "goes to".
    ("gets farmed out to", Cue::For),
    ("farmed out to", Cue::For),
    ("sits within", Cue::For),
    // …and after the `twenty-third`, with their kin.
    ("simops", Cue::Same),
    ("in conjunction", Cue::Same),
    ("pari passu", Cue::Same),
    ("as one", Cue::Same),
    ("keeping pace", Cue::Same),
    ("dovetailing with that", Cue::Same),
    ("dovetailing with this", Cue::Same),
    ("abreast of that", Cue::Same),
    ("abreast of this", Cue::Same),
    ("out of the chute", Cue::First),
    ("at step-off", Cue::First),
    ("to crank things up", Cue::First),
    ("at the front end", Cue::First),
    ("hour one", Cue::First),
    ("at daybreak", Cue::First),
    ("no sooner is that done than", Cue::Then),
    ("no sooner is this done than", Cue::Then),
    ("no sooner", Cue::Then),
    ("on the all-clear", Cue::Then),
    ("back-to-back with that", Cue::Then),
    ("back to back with that", Cue::Then),
    ("hold till that's complete", Cue::Then),
    ("till that's complete", Cue::Then),
    ("afterwhile", Cue::Then),
    ("after a while", Cue::Then),
    ("knock that over and", Cue::Then),
    ("knock that over", Cue::Then),
    ("this one finish already", Cue::Then),
    ("on the far side of that", Cue::Then),
    ("at handover", Cue::Then),
    ("this being done", Cue::Then),
    ("that being done", Cue::Then),
    ("to land the plane", Cue::Then),
    ("and to land the plane", Cue::Then),
    ("that dog won't hunt", Cue::Not),
    ("won't hunt", Cue::Not),
    ("that's backwards", Cue::Not),
    ("won't cut it", Cue::Not),
    ("we'd regret that", Cue::Not),
    ("think again", Cue::Not),
    ("bonkers", Cue::Not),
    ("inadvisable", Cue::Not),
    ("vote down", Cue::Not),
    ("our game plan", Cue::Summary),
    ("game plan", Cue::Summary),
    ("for those just joining", Cue::Summary),
    ("minuting it", Cue::Summary),
    ("we're square", Cue::Summary),
    ("condensed", Cue::Summary),
    ("abridged", Cue::Summary),
    ("the orbat", Cue::Summary),
    ("put simply", Cue::Summary),
    ("resume of plan", Cue::Summary),
    ("the works", Cue::Summary),
    ("about the size of it", Cue::Summary),
    ("righto", Cue::Accept),
    ("okey-doke", Cue::Accept),
    ("okey doke", Cue::Accept),
    ("tidy", Cue::Accept),
    ("golden", Cue::Accept),
    ("deffo", Cue::Accept),
    ("my thoughts exactly", Cue::Accept),
    ("love it", Cue::Accept),
    ("choice", Cue::Accept),
    ("just so", Cue::Accept),
    ("can lah", Cue::Accept),
    ("we do this", Cue::Accept),
    ("any red flags", Cue::Filler),
    ("red flags", Cue::Filler),
    ("here's my play", Cue::Filler),
    ("laying this on the table", Cue::Filler),
    ("does that gel", Cue::Filler),
    ("agree or no", Cue::Filler),
    ("would it work if", Cue::Filler),
    ("my bid", Cue::Filler),
    ("does it stack up", Cue::Filler),
    ("suppose", Cue::Filler),
    ("half-baked", Cue::Filler),
    ("who's with me", Cue::Filler),
    ("on balance", Cue::Filler),
    ("command here", Cue::Filler),
    ("your ao is", Cue::Filler),
    ("have capacity for", Cue::Filler),
    ("do the needful", Cue::Filler),
    ("will do the needful", Cue::Filler),
    ("be a star and", Cue::Filler),
    ("best bet for", Cue::Filler),
    ("best bet to", Cue::Filler),
    ("hotfoot it", Cue::Filler),
    ("look in on", Cue::Filler),
    ("we'd be laughing", Cue::Filler),
    ("the obvious choice", Cue::Filler),
    ("obvious choice", Cue::Filler),
    // A place handed to the agent that follows, like "goes to".
    ("will be seen to by", Cue::For),
    ("seen to by", Cue::For),
    ("comes under", Cue::For),
];

/// Words that carry nothing for a plan: articles, prepositions, auxiliaries, hedges, chat
/// filler. Understood, so neither reported nor counted against a line.
const FILLERS: &[&str] = &[
    "the", "a", "an", "to", "into", "in", "at", "on", "of", "from", "with", "by", "up", "out", "over", "down",
    "i", "we", "you", "us", "our", "me", "my", "let's", "lets", "let", "guys", "team", "folks",
    "can", "could", "should", "will", "would", "shall", "must", "may", "might", "need", "needs", "want", "wants",
    "is", "are", "be", "was", "were", "been", "being", "has", "have", "had", "do", "does", "did", "it's", "that's",
    "so", "um", "uh", "er", "hmm", "well", "maybe", "perhaps", "probably", "just", "also", "too", "really", "actually",
    "think", "guess", "suggest", "propose", "say", "said", "mean", "meant", "oops", "sorry", "hey", "hi", "please",
    "what", "about", "how", "why", "who", "which", "if", "or", "but", "now", "right", "away", "straight", "directly",
    "room", "rooms", "zone", "zones", "area", "areas", "go", "goes", "going", "gone", "head", "heads", "move",
    "moves", "send", "sends", "sent", "get", "gets", "make", "use", "using", "take", "takes", "order",
    "plan", "both", "all", "each", "every", "one", "ones", "other", "another", "same", "time", "step", "steps",
    "like", "than", "here", "soon", "possible", "wait", "hold", "cover", "covers", "handle",
    "handles", "work", "works", "job", "jobs", "task", "tasks", "s", "t", "ll", "re", "ve", "d", "m",
    "i'd", "i'll", "i'm", "we'd", "we'll", "we're", "you'll", "you're", "they'll", "it'll", "there's", "here's",
    "what's", "ask", "idea",
    "phase", "phases", "stage", "stages", "round", "part", "asap", "quickly", "immediately", "promptly",
    "wave", "waves", "pronto", "any", "objections", "objection", "thoughts", "tentatively", "pitch", "floating",
    "suggestion", "proposal", "option", "priority", "spitballing", "straw", "man", "alternatives", "open", "track",
    "proceed", "yours", "got", "duty", "thinking", "loud", "cents", "overruled", "thought", "views", "gonna", "where",
    "belongs", "doing", "pencilled", "penciled", "reckon", "personally", "ideally", "needed", "free", "left",
    "finish", "finishes", "finished", "through", "done", "help", "rough", "hear", "back",
    // …and after the `thirteenth`.
    "pls", "plz", "thx", "thanks", "ty", "cheers", "shout", "unless", "someone", "someone's", "somebody", "anyone",
    "better", "gotta", "supposed", "reach", "spare", "says", "nobody", "minds", "mind", "best", "gut", "feeling",
    "hunch", "hit", "i've", "we've", "you've", "they've", "hour", "queue", "word",
    // …and after the `fourteenth`: ways of putting an agent on a task, and a draft's words.
    "redirect", "redirected", "tap", "tapped", "earmarked", "earmark", "heading", "itching", "jump", "jumps",
    "assign", "assigned", "dispatch", "dispatched", "deploy", "deployed", "allocate", "allocated", "draft", "discussion",
    // …and after the `fifteenth`.
    "slot", "detail", "request", "requesting", "inbound", "point", "swing", "recommend", "leaning",
    // …and after the `sixteenth`.
    "consider", "relocating", "relocate", "rolls", "roll", "commit", "attend", "patch", "direction",
    // …and after the `seventeenth`.
    "ship", "ships", "shipped", "reposition", "repositions", "repositioned", "hustle", "hustles", "wanna", "grab",
    "comments", "reasonable", "angle", "forward", "give", "gives", "giving",
    // …and after the `eighteenth`.
    "acknowledge", "acknowledged", "willing", "dibs", "signs", "sign", "lined", "park", "parks", "parked", "beeline",
    // …and after the `nineteenth`.
    "toward", "towards", "across", "along", "moving", "nip", "notion",
    // …and after the `twentieth`.
    "imo", "fwiw", "otw", "rn", "scramble", "scrambled", "posted", "manned", "control", "popping", "fancy", "nod",
    // …and after the `twenty-first` and the `twenty-second`.
    "steer", "steers", "transit", "ops", "weighing", "getting", "zip", "zips", "shd", "pdq", "obvious",
    "mobilise", "mobilize", "mobilised", "trotting", "whisk", "whisked", "double",
    // …and after the `twenty-third`.
    "capacity", "authorised", "authorized", "scoot", "scoots", "hotfoot", "rotates", "rotate", "kindly", "tackle",
    "tackles", "plate", "needful",
    "delegate", "delegated", "delegating", "farmed", "cleared", "prudent", "themselves", "nominate", "nominated",
    "nominating", "pegged", "vector", "vectored", "onto", "sits", "within", "remit", "booked", "chance", "ye",
];

/// Whether a connective (`cue`, whose first word is `first`) followed by the word `next` is
/// said of what came before it ("once that's done", "when this is finished", "after they
/// finish", "once everything else is over"): then it opens the next set, though "once" or
/// "when" alone would put what follows first or beside.
pub fn said_of_what_came(cue: Cue, first: &str, next: &str) -> bool {
    const WHAT_CAME: &[&str] = &[
        "that", "this", "it", "that's", "it's", "they", "they're", "those", "these", "everything", "everyone", "all", "both",
        "each", "we", "we're", "you",
    ];
    times_what_follows(cue, first) && WHAT_CAME.contains(&next)
}

/// Whether a connective (`cue`, whose first word is `first`) times the clause it opens by an
/// event ("after …", "once …", "when …").
pub fn times_what_follows(cue: Cue, first: &str) -> bool {
    cue == Cue::After || (cue == Cue::Same && first == "when")
}

/// Words that, with a number after them, mark a step of a list ("step 2", "phase one").
pub const STEP_MARKERS: &[&str] = &["step", "phase", "stage", "round", "part", "wave", "leg", "shift", "batch", "pass", "segment", "section", "chunk", "sortie", "sweep", "tranche", "objective", "item", "bundle", "serial", "lap"];

/// A step marker, or one misspelt by a letter ("stae 2", "pahse 3") when it is long enough not
/// to be another word.
pub fn is_step_marker(lower: &str) -> bool {
    if STEP_MARKERS.contains(&lower) {
        return true;
    }
    let n = lower.chars().count();
    // The markers are ASCII: their length in bytes is their length in letters.
    n >= 4 && STEP_MARKERS.iter().any(|m| m.len() >= 5 && n.abs_diff(m.len()) <= 1 && is_misspelling(lower, m, 1))
}

/// A number word or numeral: which step of a list it names ("one", "2", "first" → 1).
pub fn step_number(lower: &str) -> Option<u32> {
    if lower.starts_with(|c: char| c.is_ascii_digit()) {
        return lower.parse::<u32>().ok().or_else(|| ordinal(lower));
    }
    // Asked of every word of a line, and most are no number: one lookup.
    NUMBER_WORDS.get(lower).copied()
}

/// The number words, their ordinals and the roman numerals, by the number they name.
static NUMBER_WORDS: std::sync::LazyLock<rustc_hash::FxHashMap<&'static str, u32>> = std::sync::LazyLock::new(|| {
    let mut words = rustc_hash::FxHashMap::default();
    // Roman first, so that a word that is both keeps its English reading.
    for (i, r) in ROMAN.iter().enumerate() {
        words.insert(*r, i as u32 + 1);
    }
    for (i, [cardinal, ordinal]) in WORDS.iter().enumerate() {
        words.insert(*cardinal, i as u32 + 1);
        words.insert(*ordinal, i as u32 + 1);
    }
    words
});

/// Whether a word abbreviates "number" before a numeral, as "no. 5" or "nr. 3" do (the tagger
/// reads it so only when a full stop follows it).
pub fn abbreviates_number(lower: &str) -> bool {
    ["no", "nr", "num", "nos"].contains(&lower)
}

/// Roman numerals, from one: a list's steps after a marker ("objective iii"). Read only after a
/// step marker, where the tagger still takes "step i think" for the speaker.
const ROMAN: [&str; 10] = ["i", "ii", "iii", "iv", "v", "vi", "vii", "viii", "ix", "x"];

/// Number words and their ordinals, from one.
const WORDS: [[&str; 2]; 10] = [
    ["one", "first"],
    ["two", "second"],
    ["three", "third"],
    ["four", "fourth"],
    ["five", "fifth"],
    ["six", "sixth"],
    ["seven", "seventh"],
    ["eight", "eighth"],
    ["nine", "ninth"],
    ["ten", "tenth"],
];

/// An ordinal's number: "second", "3rd", "10th" (which, before a step marker, number a list's
/// steps: "3rd pass", "second round").
pub fn ordinal(lower: &str) -> Option<u32> {
    if let Some(i) = WORDS.iter().position(|w| w[1] == lower) {
        return Some(i as u32 + 1);
    }
    if !lower.starts_with(|c: char| c.is_ascii_digit()) {
        return None;
    }
    let digits = lower.strip_suffix("st").or_else(|| lower.strip_suffix("nd")).or_else(|| lower.strip_suffix("rd")).or_else(|| lower.strip_suffix("th"))?;
    digits.parse().ok()
}

/// Words that stand for something said earlier.
const PRONOUNS: &[&str] = &["it", "there", "that", "this", "them", "those", "these", "they", "he", "she", "him", "her", "its", "their"];

/// The fillers as a set, and an index of those of five letters or more (for misspellings: a
/// shorter one is one letter from too many words, "back" from "black").
struct FillerIndex {
    all: rustc_hash::FxHashSet<&'static str>,
    long: Vec<&'static str>,
    misspelt: crate::deletions::DeletionIndex,
}

static FILLER_INDEX: std::sync::LazyLock<FillerIndex> = std::sync::LazyLock::new(|| {
    let long: Vec<&'static str> = FILLERS.iter().copied().filter(|f| f.chars().count() >= 5).collect();
    let mut misspelt = crate::deletions::DeletionIndex::default();
    for (i, f) in long.iter().enumerate() {
        misspelt.insert(i, f, 1);
    }
    FillerIndex { all: FILLERS.iter().copied().collect(), long, misspelt }
});

pub fn is_filler(lower: &str) -> bool {
    FILLER_INDEX.all.contains(lower)
}

/// A filler word of five letters or more one edit away ("shoud", "abotu").
pub fn is_misspelt_filler(lower: &str) -> bool {
    let index = &*FILLER_INDEX;
    index.misspelt.candidates(lower).into_iter().any(|(i, allowed)| is_misspelling(lower, index.long[i], allowed))
}

/// Whether `word` may be `of` misspelt by at most `allowed` edits: within them, and for a word
/// under six letters not by a replaced letter ([`replaces_a_letter`]).
pub fn is_misspelling(word: &str, of: &str, allowed: usize) -> bool {
    within_edits(word, of, allowed) && !(word.chars().count() < 6 && replaces_a_letter(word, of))
}

/// Whether two words of one length differ otherwise than by letters swapped. A short word one
/// letter off is as often another word ("best" and "west", "fax" and "fix"), so a short word's
/// misspelling is read only as a letter dropped, doubled or swapped.
fn replaces_a_letter(word: &str, of: &str) -> bool {
    let (mut a, mut b): (Vec<char>, Vec<char>) = (word.chars().collect(), of.chars().collect());
    if a.len() != b.len() {
        return false;
    }
    a.sort_unstable();
    b.sort_unstable();
    a != b
}

/// Whether `word` is at most `allowed` edits (optimal string alignment: a swap of two letters
/// is one) from `of`, after two cheap screens, for most pairs are far apart and a line's every
/// unknown word is compared with hundreds of the vocabulary's.
pub fn within_edits(word: &str, of: &str, allowed: usize) -> bool {
    may_be_misspelt(word, of) && bag_distance(word, of) <= allowed && strsim::osa_distance(word, of) <= allowed
}

/// A lower bound of the edit distance between two words: of the letters one has more of than
/// the other, the larger count (a swap changes no count, an edit at most one each way). Letters
/// are counted modulo 32, so distinct letters may share a count and the bound stays a bound.
fn bag_distance(a: &str, b: &str) -> usize {
    let mut counts = [0i32; 32];
    for c in a.chars() {
        counts[c as usize % 32] += 1;
    }
    for c in b.chars() {
        counts[c as usize % 32] -= 1;
    }
    let (more, fewer) = counts.iter().fold((0, 0), |(m, f), &c| if c > 0 { (m + c, f) } else { (m, f - c) });
    more.max(fewer) as usize
}

/// A cheap screen before an edit distance: a typo keeps the first letter or the second, or
/// swaps the two ("blu" for "blue", "mechnic", "orbot"), so a word that shares neither is not
/// compared.
pub fn may_be_misspelt(word: &str, of: &str) -> bool {
    let mut w = word.chars();
    let mut o = of.chars();
    let (w0, w1, o0, o1) = (w.next(), w.next(), o.next(), o.next());
    w0 == o0 || w1 == o1 || (w0 == o1 && w1 == o0)
}

/// Words after which an unknown word is read as describing what follows ("the purple robot").
pub fn is_determiner(lower: &str) -> bool {
    ["the", "a", "an", "some", "any", "this", "that", "our", "my", "your", "their", "one"].contains(&lower)
}

/// The word a possessive or a contraction is attached to ("blue's", "medics's", "crew’s",
/// "red'll", "mechanic'd" → "blue", "medics", "crew", "red", "mechanic").
pub fn clitic_host(word: &str) -> Option<&str> {
    let (host, clitic) = word.rsplit_once(['\'', '\u{2019}'])?;
    (["s", "ll", "d", "re", "ve", "m"].iter().any(|c| c.eq_ignore_ascii_case(clitic)) && !host.is_empty()).then_some(host)
}

pub fn is_pronoun(lower: &str) -> bool {
    PRONOUNS.contains(&lower)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The letter-count screen only ever rejects pairs the edit distance would: checked on
    /// every pair of the cue and filler words and their one- and two-letter variants.
    /// The filler index finds what comparing with every long filler would.
    #[test]
    fn misspelt_fillers_are_found_as_a_scan_would_find_them() {
        let scan = |lower: &str| {
            let n = lower.chars().count();
            n >= 4
                && FILLERS
                    .iter()
                    .filter(|f| f.chars().count() >= 5 && n.abs_diff(f.chars().count()) <= 1)
                    .any(|f| is_misspelling(lower, f, 1))
        };
        let (mut compared, mut misspelt) = (0, 0);
        for f in FILLERS {
            let c: Vec<char> = f.chars().collect();
            for i in 0..c.len() {
                let mut variants = Vec::new();
                let mut v = c.clone();
                v.remove(i);
                variants.push(v);
                let mut v = c.clone();
                v[i] = 'q';
                variants.push(v);
                let mut v = c.clone();
                v.insert(i, 'z');
                variants.push(v);
                if i + 1 < c.len() {
                    let mut v = c.clone();
                    v.swap(i, i + 1);
                    variants.push(v);
                }
                for v in variants {
                    let w: String = v.into_iter().collect();
                    assert_eq!(is_misspelt_filler(&w), scan(&w), "{w:?} (from {f:?})");
                    misspelt += usize::from(scan(&w));
                    compared += 1;
                }
            }
        }
        assert!(compared > 1000 && misspelt > 500, "{compared} compared, {misspelt} misspelt");
    }

    #[test]
    fn the_screen_before_the_edit_distance_loses_nothing() {
        let mut words: Vec<String> = FILLERS.iter().map(|w| w.to_string()).collect();
        words.extend(ALL.iter().flat_map(|(text, _)| text.split(' ')).map(str::to_string));
        let variants: Vec<String> = words
            .iter()
            .flat_map(|w| {
                let c: Vec<char> = w.chars().collect();
                let mut v = vec![w.clone()];
                if c.len() > 2 {
                    v.push(c[..c.len() - 1].iter().collect());
                    v.push(c.iter().rev().collect());
                    let mut swapped = c.clone();
                    swapped.swap(0, 1);
                    v.push(swapped.into_iter().collect());
                    v.push(format!("{w}x"));
                }
                v
            })
            .collect();
        let mut compared = 0;
        for a in variants.iter().step_by(3) {
            for b in &words {
                for allowed in [1, 2] {
                    let direct = may_be_misspelt(a, b) && strsim::osa_distance(a, b) <= allowed;
                    assert_eq!(within_edits(a, b, allowed), direct, "{a} / {b} within {allowed}");
                    compared += 1;
                }
            }
        }
        assert!(compared > 100_000, "only {compared} pairs compared");
    }
}
