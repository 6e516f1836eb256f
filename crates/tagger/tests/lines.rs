//! Chat lines of the rescue and flood missions and what they are tagged as.

use std::path::Path;

use mission::Mission;
use tagger::{Tagger, Untagged};

fn tagger(mission: &str) -> Tagger {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../missions").join(mission);
    Tagger::new(&Mission::load(dir).unwrap()).unwrap()
}

/// `expected`: `[act] utterance`, or `untagged: reason`.
fn check(t: &Tagger, line: &str, expected: &str) {
    let got = match t.tag(line) {
        Ok(tagged) => format!("[{}] {}", tagged.act, tagged.utterance),
        Err(e) => format!("untagged: {e}"),
    };
    assert_eq!(got, expected, "line: {line:?}");
}

#[test]
fn rescue_lines() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    c("send the red robot to B", "[propose] ({ST(rr,B)})");
    c("first send the red robot to B and the blue one to G, then the medics to B", "[propose] ({ST(rr,B), ST(br,G)}, {ST(m,B)})");
    c("Our order of inspection would be B, then C, then D for red robot", "[propose] ({ST(rr,B)}, {ST(rr,C)}, {ST(rr,D)})");
    c("So we can have medical crew go to B when robot is inspecting C", "[propose] ({ST(m,B), ST(r,C)})");
    c("Yes, and then Red robot inspects D, Red medical crew to treat B", "[accept] ({ST(rr,D), ST(rm,B)})");
    c("the medics and the mechanic go to room E", "[propose] ({ST(m,E), ST(mech,E)})");
    c("B and C for the red robot", "[propose] ({ST(rr,B), ST(rr,C)})");
}

#[test]
fn ordering_cues() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    c("red robot to A, after that blue robot to E", "[propose] ({ST(rr,A)}, {ST(br,E)})");
    c("the red crew goes to B after the red robot checks B", "[propose] ({ST(rr,B)}, {ST(rm,B)})");
    c("after the red robot checks B, the red crew goes to B", "[propose] ({ST(rr,B)}, {ST(rm,B)})");
    c("red robot to A; meanwhile blue robot to E", "[propose] ({ST(rr,A), ST(br,E)})");
    c("red robot to A and at the same time blue robot to E, finally mechanic to A", "[propose] ({ST(rr,A), ST(br,E)}, {ST(mech,A)})");
}

#[test]
fn acts() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    c("no, the red robot should not go to B", "[reject] ({ST(rr,B)})");
    c("scratch that: blue robot to C", "[reject] ({ST(br,C)})");
    c("no, send the red robot to C instead", "[propose] ({ST(rr,C)})");
    c("so the plan is: red robot to B, then blue medic to B", "[summary] ({ST(rr,B)}, {ST(bm,B)})");
    c("okay", "untagged: no agent and place in it");
    assert!(matches!(t.tag("sounds good"), Err(Untagged::NoPredicate { act: Some(protocol::Act::Accept), .. })));
}

#[test]
fn misspellings_and_joined_words() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    c("send the blu robot to roomB", "[propose] ({ST(br,B)})");
    c("mechnic to room G", "[propose] ({ST(mech,G)})");
    c("redrobot inspects H", "[propose] ({ST(rr,H)})");
    let tagged = t.tag("send the blu robot to B").unwrap();
    assert!(tagged.confidence < t.tag("send the blue robot to B").unwrap().confidence, "a correction costs confidence");
}

#[test]
fn the_article_a_is_not_room_a() {
    let t = tagger("rescue");
    check(&t, "send a robot to A", "[propose] ({ST(r,A)})");
    check(&t, "a medic to a room", "untagged: no agent and place in it");
}

#[test]
fn what_is_not_understood_is_reported_never_guessed() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    c("send the medics there", "untagged: no agent and place in it (\"there\" for m's place is not resolved)");
    c("envoyez le robot rouge dans la salle B", "untagged: did not understand most of the line: envoyez, le, rouge, dans, la, salle");
    c("the purple robot goes to B", "untagged: no agent and place in it (\"purple robot\" is not one of the mission's agents; B is said of an agent not understood; did not understand: purple)");
    c("", "untagged: an empty line");
    c("   ", "untagged: an empty line");
    c("red robot to B\u{0}", "untagged: the line holds a control character at byte 14: not chat text");
    let long = "red robot to B ".repeat(400);
    assert_eq!(t.tag(&long), Err(Untagged::TooLong(long.len())));
}

#[test]
fn spans_point_into_the_line() {
    let t = tagger("rescue");
    let line = "first the red robot to B, then the medics to B";
    let tagged = t.tag(line).unwrap();
    let texts: Vec<Vec<&str>> = tagged.spans.iter().map(|s| s.iter().map(|&(a, b)| &line[a..b]).collect()).collect();
    assert_eq!(texts, [vec!["red robot to B"], vec!["medics to B"]]);
}

#[test]
fn flood_lines_pick_the_task_by_its_word() {
    let t = tagger("flood");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    c("boat one scouts the mill, then diver two evacuates the mill", "[propose] ({SC(b1,M)}, {EV(d2,M)})");
    c("first boat pumps out the school while the second boat surveys the north", "[propose] ({PU(b1,K), SC(b2,N)})");
    c("the medics look after the east", "[propose] ({TR(med,E)})");
    c("diver 1 to the school", "[propose] ({EV(d1,K)})");
    c("boat one to the mill", "untagged: no agent and place in it (b1 at M could be SC or PU and no task word says which)");
    c("not d2 to the mill", "[reject] ({EV(d2,M)})");
    // Places before their agent take the task said after it.
    c("boat one pumps the mill, then the north zone for boat two to scout", "[propose] ({PU(b1,M)}, {SC(b2,N)})");
    // A question mark ends a clause: what follows it is another subject's.
    c("how about boat one surveys the south? and W and north for the second boat to scout", "[propose] ({SC(b1,S), SC(b2,W), SC(b2,N)})");
}

/// Constructions first met in the held-out phrasings, which the tagger misread.
#[test]
fn regressions_from_the_heldout_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // "alongside" starts another clause; it does not join two agents into one subject.
    c("room D and room H for the blue one, alongside red medical team should inspect room B", "[propose] ({ST(br,D), ST(br,H), ST(rm,B)})");
    // A contraction is a function word, not an unknown word beside the agent.
    c("I'd get the mechanic to fix room D", "[propose] ({ST(mech,D)})");
    // A clause that ended with its agent is over: the next agent is a new subject.
    c("room H and room D for blue robot and red robot should inspect room B", "[propose] ({ST(br,H), ST(br,D), ST(rr,B)})");
    // A misspelt filler is still a filler.
    c("robot blue sould fix D, afterwards red medic checks room B", "[propose] ({ST(br,D)}, {ST(rm,B)})");
    // A clause after "while" has its own subject, said after its places.
    c("robot red visit room F while room D for robot blue", "[propose] ({ST(rr,F), ST(br,D)})");
    c("room H and room B for red medic, alongside A and room E for mechanic crew", "[propose] ({ST(rm,H), ST(rm,B), ST(mech,A), ST(mech,E)})");
    // "ok so" is a way of starting, not an acceptance; misspelt cues still count.
    c("ok so let's have the mechanic clear room D", "[propose] ({ST(mech,D)})");
    c("scrathc that, send rm to room B", "[reject] ({ST(rm,B)})");
    c("red robot to A, affter that blue robot to E", "[propose] ({ST(rr,A)}, {ST(br,E)})");
    // An unknown word at a clause's start is a verb, not a modifier (from the fresh phrasings).
    c("put mech crew on room H", "[propose] ({ST(mech,H)})");
    c("put the red robot on B, then the blue one on C", "[propose] ({ST(rr,B)}, {ST(br,C)})");
    // The places of an agent not understood wait for no one.
    c("the purple robot to D, then red medic to B", "[propose] ({ST(rm,B)})");
}

#[test]
fn regressions_from_the_unseen_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // "after which" opens the next set; "after" alone puts what follows first.
    c("red robot to A, after which blue robot to E", "[propose] ({ST(rr,A)}, {ST(br,E)})");
    c("first off, red robot to C and when done red robot to G", "[propose] ({ST(rr,C)}, {ST(rr,G)})");
    c("red robot to C; following that, blue robot to D, and to wrap up, mechanic to A", "[propose] ({ST(rr,C)}, {ST(br,D)}, {ST(mech,A)})");
    // A place handed to the agent that follows it, after another clause's agent.
    c("red crew to B; same time, room H and room F goes to blue robot", "[propose] ({ST(rm,B), ST(br,H), ST(br,F)})");
    // A clause that opens with its task word: its places are the agent's that follows them…
    c("red robot to B; inspect room E, the blue robot", "[propose] ({ST(rr,B), ST(br,E)})");
    // …but a "then" clause without an agent of its own stays the last subject's.
    c("red robot to B, then room E", "[propose] ({ST(rr,B)}, {ST(rr,E)})");
    // A slash parts clauses; "with" starts one in the same set.
    c("blue robot to H / red robot to B", "[propose] ({ST(br,H), ST(rr,B)})");
    c("blue robot to D, with red medic to B", "[propose] ({ST(br,D), ST(rm,B)})");
    c("scrap the red robot to B", "[reject] ({ST(rr,B)})");
    c("locking in: red robot to C", "[summary] ({ST(rr,C)})");
    c("copy, mechanic to D", "[accept] ({ST(mech,D)})");
}

/// What the `sixth` phrasings showed, scored blind: English's temporal connectives at large
/// (not only one family's), a list's numbered steps, and a connective said of what came before.
#[test]
fn regressions_from_the_sixth_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    c("red robot to A, thereafter blue robot to E", "[propose] ({ST(rr,A)}, {ST(br,E)})");
    c("red robot to A, concurrently blue robot to E", "[propose] ({ST(rr,A), ST(br,E)})");
    // Numbered steps, by word or numeral; step one opens the first set.
    c("step one, red robot to A; step two, blue robot to E", "[propose] ({ST(rr,A)}, {ST(br,E)})");
    c("phase 1: red robot to A. phase 2: blue robot to E and red medic to A", "[propose] ({ST(rr,A)}, {ST(br,E), ST(rm,A)})");
    c("1) red robot to A 2) blue robot to E", "[propose] ({ST(rr,A)}, {ST(br,E)})");
    // A numeral that is not a list's is nothing of the sort.
    c("red robot to A and 2 medics", "[propose] ({ST(rr,A)})");
    // "once that's done": the next set, though "once" alone puts what follows first.
    c("red robot to A, once that's done, red medic to A", "[propose] ({ST(rr,A)}, {ST(rm,A)})");
    c("red robot to A, as soon as that's finished, red medic to A", "[propose] ({ST(rr,A)}, {ST(rm,A)})");
    c("red medic to A as soon as red robot has checked A", "[propose] ({ST(rr,A)}, {ST(rm,A)})");
    c("veto on blue robot to E", "[reject] ({ST(br,E)})");
    c("affirmative, mechanic to D", "[accept] ({ST(mech,D)})");
    c("for the record: red robot to C", "[summary] ({ST(rr,C)})");
}

#[test]
fn regressions_from_the_seventh_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // A possessive is its owner, and a place before an agent that takes none after it is
    // that agent's, though another clause came before.
    c("room C is blue medics's responsibility", "[propose] ({ST(bm,C)})");
    c("G is a robot's responsibility", "[propose] ({ST(r,G)})");
    c("blue medical team owns room B; in the meantime, room C and room H is red crew's responsibility", "[propose] ({ST(bm,B), ST(rm,C), ST(rm,H)})");
    // …but a place after the last clause stays its subject's when the next agent has its own.
    c("red robot to A, then C and the blue one to D", "[propose] ({ST(rr,A)}, {ST(br,D), ST(rr,C)})");
    // A word not understood after an agent is a verb, not another agent.
    c("rush BR toward D; in turn, red crew owns room B", "[propose] ({ST(br,D)}, {ST(rm,B)})");
    c("robots owns room H", "[propose] ({ST(r,H)})");
    // A determiner across punctuation does not make the next word a modifier.
    c("floating this: rush blue robot toward room G. Wave 2: station robot blue at F", "[propose] ({ST(br,G)}, {ST(br,F)})");
    c("I'm against station blue bot at room A", "[reject] ({ST(br,A)})");
    c("tldr: before anything else, rush red toward room C; upon completion, red robot is our pick to inspecting G", "[summary] ({ST(rr,C)}, {ST(rr,G)})");
    c("seconded: red bot @ room C, pronto", "[accept] ({ST(rr,C)})");
    // A line mostly of words not understood is still read for what it does say.
    c("BR is our pick to check room D. Wave 2: room H is robot blue's responsibility; upon completion, rush blue bot tooward A, any objections?", "[propose] ({ST(br,D)}, {ST(br,H)}, {ST(br,A)})");
    let flood = tagger("flood");
    // A short word one letter from a place is not that place: "best" is not "west".
    check(&flood, "b1 is best placed to look over the school", "[propose] ({SC(b1,K)})");
}

#[test]
fn regressions_from_the_eighth_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    c("room F is yours, red bot; with that out of the way, room E is yours, mechanic crew", "[propose] ({ST(rr,F)}, {ST(mech,E)})");
    // An unknown word before an agent across a comma is no modifier of it.
    c("out of the gate, blue bot, proceed to room D and room H", "[propose] ({ST(br,D), ST(br,H)})");
    c("we'll want robot blue in room H, during which room B and room C is yours, the red one", "[propose] ({ST(br,H), ST(rr,B), ST(rr,C)})");
    c("belay engineer's got room H", "[reject] ({ST(mech,H)})");
    c("RR over at room C. From there, room G handled by red robot - that's the lot", "[summary] ({ST(rr,C)}, {ST(rr,G)})");
    let flood = tagger("flood");
    let c = |line: &str, expected: &str| check(&flood, line, expected);
    // A task word after the place is its clause's, and only its clause's.
    c("boat 1's got mill (scout); round 2 - boat 2's got old mill (pumping)", "[propose] ({SC(b1,M)}, {PU(b2,M)})");
    c("B1 - the school and south side - scouted", "[propose] ({SC(b1,K), SC(b1,S)})");
    c("west zone is yours to pump, boat 1", "[propose] ({PU(b1,W)})");
    // A clause without a task word of its own takes the last one said.
    c("b1 scouts the mill, b2 the school", "[propose] ({SC(b1,M), SC(b2,K)})");
}

#[test]
fn regressions_from_the_ninth_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    c("red bot, push to room F, how copy", "[propose] ({ST(rr,F)})");
    c("room C = blue bot, whereupon room E is where mechanic crew belongs", "[propose] ({ST(br,C)}, {ST(mech,E)})");
    // A phrase does not reach across punctuation: "A = robot red" is room A and the red robot.
    c("A = robot red | room B is where blue belongs", "[propose] ({ST(rr,A), ST(br,B)})");
    c("we use mechanic in room G >> sage 2: room E = mechanic", "[propose] ({ST(mech,G)}, {ST(mech,E)})");
    // One agent twice in a set, with nothing said to make it the same time, is two steps.
    c("red robot to B; red robot to C", "[propose] ({ST(rr,B)}, {ST(rr,C)})");
    c("red robot to B, meanwhile red robot to C", "[propose] ({ST(rr,B), ST(rr,C)})");
    c("red robot to B and C", "[propose] ({ST(rr,B), ST(rr,C)})");
    c("bin the red robot to B", "[reject] ({ST(rr,B)})");
    c("sitrep: red robot to C, blue robot to D", "[summary] ({ST(rr,C), ST(br,D)})");
}

#[test]
fn regressions_from_the_tenth_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // "after" or "once" said of what came before opens the next set.
    c("robot red is needed at room F; after they finish, is red bot free for room E?", "[propose] ({ST(rr,F)}, {ST(rr,E)})");
    c("ideally rr would be in room D; once everything else is over, is red free for room B?", "[propose] ({ST(rr,D)}, {ST(rr,B)})");
    c("room F is left to red robot; by the time they are through, G is left to BR", "[propose] ({ST(rr,F)}, {ST(br,G)})");
    // "Make sure" proposes; it accepts nothing.
    c("make sure blue robot gets to G; on top of that, ideally robot red would be in C", "[propose] ({ST(br,G), ST(rr,C)})");
    c("make sure blue robot gets to room G as room B is left to red robot", "[propose] ({ST(br,G), ST(rr,B)})");
    c("make sure red gets to room C, shift #2: ideally robot red would be in room D", "[propose] ({ST(rr,C)}, {ST(rr,D)})");
    c("I disagree with red robot to room C", "[reject] ({ST(rr,C)})");
    c("overview: red robot to C, blue robot to D", "[summary] ({ST(rr,C), ST(br,D)})");
}

#[test]
fn regressions_from_the_eleventh_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // A contraction is its host: "red'll" is the red robot.
    c("engineer'll do room E; no need to wait, robots'll do room H", "[propose] ({ST(mech,E), ST(r,H)})");
    // Questions that put a proposal are no rejection, nor acceptance.
    c("why not red robot in room E?", "[propose] ({ST(rr,E)})");
    c("the blue one en route to room B - can we agree on that?", "[propose] ({ST(br,B)})");
    c("room D needs the blue one - anyone see a problem?", "[propose] ({ST(br,D)})");
    // A double arrow leads to the next set.
    c("red bot'll do room A => room C needs the red one", "[propose] ({ST(rr,A)}, {ST(rr,C)})");
    c("rr en route to room A; on their return, room F needs red; at that point, RR en route to room C", "[propose] ({ST(rr,A)}, {ST(rr,F)}, {ST(rr,C)})");
    c("let me restate: BM'll do room C; once we hear back, blue medic en route to room F", "[summary] ({ST(bm,C)}, {ST(bm,F)})");
    c("I object to red robot to room C", "[reject] ({ST(rr,C)})");
}

#[test]
fn regressions_from_the_twelfth_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // Places whose clause punctuation ended before any agent wait one clause for theirs.
    c("red bot, go take room A; who's up for room H? blue medic", "[propose] ({ST(rr,A), ST(bm,H)})");
    c("red bot, go take room A, along with room F: the blue one", "[propose] ({ST(rr,A), ST(br,F)})");
    // …but not when that clause's agent has places of its own.
    c("red robot to A, then C. Blue robot to D", "[propose] ({ST(rr,A)}, {ST(br,D), ST(rr,C)})");
    // "after" with nothing after it is afterwards.
    c("BR's doing room D; right after, blue's doing room F", "[propose] ({ST(br,D)}, {ST(br,F)})");
    c("room C: rr [batch 2] room G: the red one", "[propose] ({ST(rr,C)}, {ST(rr,G)})");
    c("no to red robot to room C", "[reject] ({ST(rr,C)})");
    c("red robot to room C - ok with everyone?", "[propose] ({ST(rr,C)})");
}

/// Lines of the `thirteenth` family's constructions (scored blind at stop 22), and what they
/// must not break.
#[test]
fn regressions_from_the_thirteenth_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // An ordinal before a step marker numbers the list: "2nd pass", "second round".
    c("red robot to A. 2nd pass: blue robot to D", "[propose] ({ST(rr,A)}, {ST(br,D)})");
    c("first round: red robot to A; second round: the blue one to D", "[propose] ({ST(rr,A)}, {ST(br,D)})");
    // A condition is not a refusal.
    c("BR pls hit room D thx - shout if not", "[propose] ({ST(br,D)})");
    c("not BR to room D", "[reject] ({ST(br,D)})");
    // Connectives between sets and within one.
    c("rr to room A; jointly, br to room D; on the back of that, bm to room D", "[propose] ({ST(rr,A), ST(br,D)}, {ST(bm,D)})");
    c("rr to room A; that ticked off, rm to room A; to tie things up, br to room B", "[propose] ({ST(rr,A)}, {ST(rm,A)}, {ST(br,B)})");
    c("state of play: rr to room A", "[summary] ({ST(rr,A)})");
    c("ditch rr is supposed to be at room A", "[reject] ({ST(rr,A)})");
    c("I've got rr down for room A is a dead end", "[reject] ({ST(rr,A)})");
}

/// What the `fourteenth` phrasings showed once scored blind, in lines of my own.
#[test]
fn regressions_from_the_fourteenth_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // "Would be good for" assigns; it does not agree.
    c("the blue robot would be good for room A", "[propose] ({ST(br,A)})");
    c("the blue robot would be good for room A - unworkable", "[reject] ({ST(br,A)})");
    // The same agent after a word that says "at the same time" stays in the set.
    c("rr to room A; in unison, rr to room B", "[propose] ({ST(rr,A), ST(rr,B)})");
    c("rr to room A; for as long as that lasts, br to room D; that behind us, bm to room D", "[propose] ({ST(rr,A), ST(br,D)}, {ST(bm,D)})");
    c("rr to room A; the whole time, br to room D; post that, rm to room A", "[propose] ({ST(rr,A), ST(br,D)}, {ST(rm,A)})");
    // "n of k" numbers a list's step, the count included.
    c("segment 1 of 2: rr to room A; segment 2 of 2: rr to room B", "[propose] ({ST(rr,A)}, {ST(rr,B)})");
    c("rundown: tap rr for room A", "[summary] ({ST(rr,A)})");
    c("redirect the mechanic to room B? out of the question", "[reject] ({ST(mech,B)})");
    c("bang on, the red robot is earmarked for room B", "[accept] ({ST(rr,B)})");
}

/// What the `fifteenth` phrasings showed once scored blind, in lines of my own.
#[test]
fn regressions_from_the_fifteenth_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // "After" an event that names nothing of the plan, closed by a comma, waits for what came.
    c("rr to room A; after the storm passes, br to room D", "[propose] ({ST(rr,A)}, {ST(br,D)})");
    c("rr to room A; once the water drops, br to room D", "[propose] ({ST(rr,A)}, {ST(br,D)})");
    c("rr to room A; when the smoke clears, br to room D", "[propose] ({ST(rr,A)}, {ST(br,D)})");
    // An event that names the plan's own is still "after" it.
    c("once the red robot has checked room B, the medics go to room B", "[propose] ({ST(rr,B)}, {ST(m,B)})");
    // A question's tag is no answer; the same word as an answer is.
    c("for room H we take rr, yes?", "[propose] ({ST(rr,H)})");
    c("detail the mechanic to room D, is that fine for all?", "[propose] ({ST(mech,D)})");
    c("yes, the mechanic to room D", "[accept] ({ST(mech,D)})");
    // Connectives.
    c("rr to room A; as a follow-on, br to room D; shoulder to shoulder, rm to room D", "[propose] ({ST(rr,A)}, {ST(br,D), ST(rm,D)})");
    c("rr to room A; that one over with, rr to room B; concomitantly, br to room C", "[propose] ({ST(rr,A)}, {ST(rr,B), ST(br,C)})");
    c("sortie 1: rr to room A; sortie 2: rr to room B", "[propose] ({ST(rr,A)}, {ST(rr,B)})");
    c("cross out the mechanic to room F", "[reject] ({ST(mech,F)})");
}

/// What the `sixteenth` phrasings showed once scored blind, in lines of my own.
#[test]
fn regressions_from_the_sixteenth_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // A colon after an agent with no place yet introduces its places: they are not the next
    // agent's.
    c("engineer's patch: room D, at that same hour, robot red's patch: room B", "[propose] ({ST(mech,D), ST(rr,B)})");
    c("the mechanic's job: room D; the red robot's job: room B", "[propose] ({ST(mech,D), ST(rr,B)})");
    c("RR: room A and room B; BR: room C", "[propose] ({ST(rr,A), ST(rr,B), ST(br,C)})");
    // A place before its agent's colon is still that agent's.
    c("room C: RR", "[propose] ({ST(rr,C)})");
    // Connectives and act words.
    c("rr to room A; succeeding that, br to room D; contemporaneously, rm to room D", "[propose] ({ST(rr,A)}, {ST(br,D), ST(rm,D)})");
    c("rr to room A gets a red light from me", "[reject] ({ST(rr,A)})");
    c("in its entirety: rr to room A; that nailed down, rr to room B", "[summary] ({ST(rr,A)}, {ST(rr,B)})");
}

/// The `seventeenth` family, scored blind, then corrected on its training sessions.
#[test]
fn regressions_from_the_seventeenth_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // A roman numeral after a step marker numbers the list; "step i think" is the speaker.
    c("objective i: rr to room A; objective ii: br to room B", "[propose] ({ST(rr,A)}, {ST(br,B)})");
    c("next step i think rr goes to room A", "[propose] ({ST(rr,A)})");
    // A place handed to the agent after it, past a same-time connective: not the last agent's.
    c("rr to room A, on the same clock, we give room B to robot blue", "[propose] ({ST(rr,A), ST(br,B)})");
    // A question clause is a proposal, and what follows the same-time cue is beside it.
    c("mechanic crew wanna grab room A and room B?; at an identical time, br to room C", "[propose] ({ST(mech,A), ST(mech,B), ST(br,C)})");
    // Connectives and act words.
    c("to commence, rr to room A; having done that, br to room B; amidst this, rm to room B", "[propose] ({ST(rr,A)}, {ST(br,B), ST(rm,B)})");
    c("rr to room A - kill that", "[reject] ({ST(rr,A)})");
    c("under no circumstances rr to room A", "[reject] ({ST(rr,A)})");
    c("gladly, rr to room A", "[accept] ({ST(rr,A)})");
    c("the gist: rr to room A; to wind down, br to room B", "[summary] ({ST(rr,A)}, {ST(br,B)})");
}

/// The `eighteenth` family, scored blind, then corrected on its training sessions.
#[test]
fn regressions_from_the_eighteenth_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // A step marker's count after a slash is the marker's, not a stray number.
    c("tranche 1/3: rr to room A; tranche 2/3: br to room B", "[propose] ({ST(rr,A)}, {ST(br,B)})");
    // "no waiting around" joins, it does not refuse.
    c("blue signs up for room C and, no waiting around, park rr at room H", "[propose] ({ST(br,C), ST(rr,H)})");
    // Connectives and act words.
    c("at go time, rr to room A; with that under our belt, br to room B; in the same breath, rm to room B", "[propose] ({ST(rr,A)}, {ST(br,B), ST(rm,B)})");
    c("top of the list: rr to room B; that handled, rr to room C; for the grand finale, rr to room H", "[propose] ({ST(rr,B)}, {ST(rr,C)}, {ST(rr,H)})");
    c("would BR be willing to take room H?", "[propose] ({ST(br,H)})");
    c("negatory on rr to room A", "[reject] ({ST(rr,A)})");
    c("that'll do nicely, rr to room A", "[accept] ({ST(rr,A)})");
    c("for the log: rr to room A; when that wraps, br to room B", "[summary] ({ST(rr,A)}, {ST(br,B)})");
}

/// The `nineteenth` family, scored blind, then corrected on its training sessions.
#[test]
fn regressions_from_the_nineteenth_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // "at a stroke" is the same time, not a misspelt "strike".
    c("rr to room A; at a stroke, room B is down to robot blue", "[propose] ({ST(rr,A), ST(br,B)})");
    // "the way things stand" opens a proposal; "as things stand" sums up.
    c("the way things stand, I'd like BR to get across to room C", "[propose] ({ST(br,C)})");
    c("as things stand: br to room C", "[summary] ({ST(br,C)})");
    // A place first, its agent after the verb.
    c("over to room E goes blue robot; bundle 2: send word to RM: get along to room C", "[propose] ({ST(br,E)}, {ST(rm,C)})");
    // Connectives and act words.
    c("at the starting gun, rr to room A; that achieved, br to room B; cheek by jowl, rm to room B", "[propose] ({ST(rr,A)}, {ST(br,B), ST(rm,B)})");
    c("rr to room A is a bridge too far", "[reject] ({ST(rr,A)})");
    c("rr to room A - over my dead body", "[reject] ({ST(rr,A)})");
    c("rr to room A - on the money", "[accept] ({ST(rr,A)})");
    c("the final cut: rr to room A; in the aftermath, br to room B", "[summary] ({ST(rr,A)}, {ST(br,B)})");
}

/// The `twentieth` family, scored blind, then corrected on its training sessions.
#[test]
fn regressions_from_the_twentieth_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // A same-time word opening a connective the tagger does not know says nothing of the time:
    // the same agent again is its next step. One that a comma closes still joins ("in sync,
    // tell …"), and so does one it knows.
    c("br to room C; as a prequel, br to room D", "[propose] ({ST(br,C)}, {ST(br,D)})");
    c("br to room C; with everything humming, br to room D", "[propose] ({ST(br,C)}, {ST(br,D)})");
    c("rr to room A; meanwhile, br to room B", "[propose] ({ST(rr,A), ST(br,B)})");
    // Connectives and act words.
    c("primo, rr to room A; by and by, br to room B; throughout that, rm to room B", "[propose] ({ST(rr,A)}, {ST(br,B), ST(rm,B)})");
    c("scramble br to C; as a sequel, blue is being posted to room D; with that in the can, scramble br to room E", "[propose] ({ST(br,C)}, {ST(br,D)}, {ST(br,E)})");
    c("rr to room A? fat chance", "[reject] ({ST(rr,A)})");
    c("rr to room A - nuh-uh", "[reject] ({ST(rr,A)})");
    c("too right, rr to room A", "[accept] ({ST(rr,A)})");
    c("cheat sheet: rr to room A; thence, br to room B", "[summary] ({ST(rr,A)}, {ST(br,B)})");
}

/// Constructions of the `twenty-first` and `twenty-second` phrasings, the second scored blind
/// before the tagger was corrected on either.
#[test]
fn regressions_from_the_twenty_first_and_twenty_second_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // A word before an agent the mission names does not make it another agent; before a kind
    // of agent it still does.
    c("the trusty red robot to B", "[propose] ({ST(rr,B)})");
    c("the purple robot to B", "untagged: no agent and place in it (\"purple robot\" is not one of the mission's agents; B is said of an agent not understood; did not understand: purple)");
    // A line that names its agents and places is read though it has more words not understood
    // than understood; a line most of whose words are foreign is not.
    c("RR to B, quoth the raven nevermore", "[propose] ({ST(rr,B)})");
    c("envoyez le robot rouge dans la salle B", "untagged: did not understand most of the line: envoyez, le, rouge, dans, la, salle");
    // A capital letter in a hyphenated compound is no place.
    c("at H-hour, the red robot to C", "[propose] ({ST(rr,C)})");
    c("the mechanic to D at H-hour", "[propose] ({ST(mech,D)})");
    // A closing question about what was said asks; it does not turn it down. A question that
    // names the plan, or a refusal after it, still does.
    c("red robot to B - am I wrong?", "[propose] ({ST(rr,B)})");
    c("not the red robot to B?", "[reject] ({ST(rr,B)})");
    c("red robot to B? no, that is wrong", "[reject] ({ST(rr,B)})");
    // "no." before a numeral numbers a step.
    c("red robot to B; no. 2: blue robot to C", "[propose] ({ST(rr,B)}, {ST(br,C)})");
    // Connectives that hold a cue word of another kind: the longest phrase wins.
    c("red robot to B; in short order, blue robot to C", "[propose] ({ST(rr,B)}, {ST(br,C)})");
    c("red robot to B; last but not least, blue robot to C", "[propose] ({ST(rr,B)}, {ST(br,C)})");
    c("lap 1: red robot to B; lap 2: red robot to C", "[propose] ({ST(rr,B)}, {ST(rr,C)})");
    c("room B gets farmed out to the red medic, then the mechanic to E", "[propose] ({ST(rm,B)}, {ST(mech,E)})");
}

/// Constructions of the `twenty-third` phrasings, scored blind before the tagger was corrected
/// on them.
#[test]
fn regressions_from_the_twenty_third_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // A place after a comma, once the agent has one, is the next agent's when that agent takes
    // no place of its own ("room F <- rm"); else it is still the agent's before.
    c("mech crew into room G, keeping pace, room F <- rm", "[propose] ({ST(mech,G), ST(rm,F)})");
    c("red robot to B, C and D", "[propose] ({ST(rr,B), ST(rr,C), ST(rr,D)})");
    c("the blue robot inspects B, C and the red one D", "[propose] ({ST(br,B), ST(rr,D), ST(br,C)})");
    // The same agent again, so, is its next step.
    c("rr to A, room B is rr's", "[propose] ({ST(rr,A)}, {ST(rr,B)})");
    // A small letter with a full stop, opening a clause, numbers a step.
    c("a. red robot to B; b. blue robot to C; c. the medics to B", "[propose] ({ST(rr,B)}, {ST(br,C)}, {ST(m,B)})");
    // The longest phrase from the left wins: "will do the needful" holds no "will do".
    c("mechanic will do the needful at room D", "[propose] ({ST(mech,D)})");
}

/// What the `twenty-fourth` phrasings showed, once scored blind. Each rule is checked with words
/// the tagger does not know, so that it is the rule and not the family's vocabulary that reads
/// the line.
#[test]
fn regressions_from_the_twenty_fourth_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // "with" right before an agent's first place introduces it: the places are the agent's, not
    // the next clause's agent's.
    c("BR is zorbly wumped with room B and room G; in room A and room H I am glimbing RR", "[propose] ({ST(br,B), ST(br,G), ST(rr,A), ST(rr,H)})");
    c("BR wumped with room B", "[propose] ({ST(br,B)})");
    // "with" before another agent still joins the two at the same time.
    c("red robot to B with the blue one to C", "[propose] ({ST(rr,B), ST(br,C)})");
    // The same agent again is its next step, and takes the places said before it there.
    c("red robot wumps room E; zorb, room A is glimbed to RR", "[propose] ({ST(rr,E)}, {ST(rr,A)})");
    c("rr to A; zorb, room B and room C for rr", "[propose] ({ST(rr,A)}, {ST(rr,B), ST(rr,C)})");
    // An "and" between two words the tagger does not know is part of their phrase, not a
    // same-time joiner.
    c("red robot to E; zorb and glimb, red robot to A", "[propose] ({ST(rr,E)}, {ST(rr,A)})");
    c("red robot to E and red robot to A", "[propose] ({ST(rr,E), ST(rr,A)})");
    // "pt." and a number mark a step.
    c("pt.1 - red robot to B; pt.2 - blue robot to C", "[propose] ({ST(rr,B)}, {ST(br,C)})");
}

/// What the `twenty-fifth` phrasings showed, once scored blind, checked with words the tagger
/// does not know.
#[test]
fn regressions_from_the_twenty_fifth_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // An "and" opening a clause, followed by words the tagger does not know (a "for" among
    // them), opens a connective: it does not say the same time, so the same agent again is its
    // next step.
    c("red robot to B; and for zorbing, red robot to C", "[propose] ({ST(rr,B)}, {ST(rr,C)})");
    c("red robot to B; and zorbly, red robot to C", "[propose] ({ST(rr,B)}, {ST(rr,C)})");
    // Between clauses with no unknown words, "and" still says the same time.
    c("red robot to B, and blue robot to C", "[propose] ({ST(rr,B), ST(br,C)})");
    // "sprint" numbers a step.
    c("in sprint 1, red robot to B; in sprint 2, blue robot to C", "[propose] ({ST(rr,B)}, {ST(br,C)})");
}

/// Regressions from the `twenty-sixth` phrasings, once corrected on: words alone, no new rule.
#[test]
fn regressions_from_the_twenty_sixth_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // A connective of several words, two of them ordinary prepositions, orders the sets: "in"
    // and "of" are not read apart.
    c("red robot to B, in advance of blue robot to C", "[propose] ({ST(rr,B)}, {ST(br,C)})");
    c("red robot to B, yielding to blue robot to C", "[propose] ({ST(rr,B)}, {ST(br,C)})");
    // A connective after a question mark still orders.
    c("red robot to B; beyond that? blue robot to C", "[propose] ({ST(rr,B)}, {ST(br,C)})");
    // A foreign opener is understood and opens the first set.
    c("tout de suite, red robot to B; dual-running: blue robot to C", "[propose] ({ST(rr,B), ST(br,C)})");
    // Act words at either end of the line.
    c("red robot to B - contraindicated", "[reject] ({ST(rr,B)})");
    c("torpedo red robot to B", "[reject] ({ST(rr,B)})");
    c("the outline: red robot to B. Epilogue: blue robot to C", "[summary] ({ST(rr,B)}, {ST(br,C)})");
}

#[test]
fn regressions_from_the_twenty_seventh_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // Its connectives between sets, each of which left the later set in the one before.
    c("red robot to B; queued behind that, blue robot to C", "[propose] ({ST(rr,B)}, {ST(br,C)})");
    c("red robot to B; in the follow-up, blue robot to C", "[propose] ({ST(rr,B)}, {ST(br,C)})");
    c("red robot to B; that tidied up, blue robot to C", "[propose] ({ST(rr,B)}, {ST(br,C)})");
    c("red robot to B; window 2: blue robot to C", "[propose] ({ST(rr,B)}, {ST(br,C)})");
    c("red robot to B; past that milestone, blue robot to C; and the closer: the medics go to B", "[propose] ({ST(rr,B)}, {ST(br,C)}, {ST(m,B)})");
    // Its same-time words and openers.
    c("for openers, red robot to B; while they're at it, blue robot to C", "[propose] ({ST(rr,B), ST(br,C)})");
    c("red robot to B; across that same span, blue robot to C", "[propose] ({ST(rr,B), ST(br,C)})");
    // A question that asks for an objection proposes, even with its places listed before its
    // question mark or "reason" misspelt; a negation said outright still rejects.
    c("any reason the red robot can't take B?", "[propose] ({ST(rr,B)})");
    c("any reasno red robot can't take B, C and D?", "[propose] ({ST(rr,B), ST(rr,C), ST(rr,D)})");
    c("why can't the blue robot take C?", "[propose] ({ST(br,C)})");
    c("the red robot can't take B", "[reject] ({ST(rr,B)})");
    c("the red robot can't take B. any reason?", "[reject] ({ST(rr,B)})");
    // Its act words, a thumbs-up among them.
    c("red robot to B - not a goer", "[reject] ({ST(rr,B)})");
    c("rescind red robot to B", "[reject] ({ST(rr,B)})");
    c("sgtm, red robot to B", "[accept] ({ST(rr,B)})");
    c("red robot to B 👍", "[accept] ({ST(rr,B)})");
    c("red robot to B - no objection", "[accept] ({ST(rr,B)})");
    c("word, the mechanic goes to D", "[accept] ({ST(mech,D)})");
    c("playback: red robot to B; in the next breath, blue robot to C", "[summary] ({ST(rr,B)}, {ST(br,C)})");
}

/// What the `twenty-eighth` phrasings showed once corrected on: its words, lists numbered "#3"
/// or "block 2:" and closed by "final block:", and agreement said where it is no answer.
#[test]
fn regressions_from_the_twenty_eighth_phrasings() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // Its list markers, mid-line and misspelt.
    c("red robot to B #2 red robot to C #3 blue robot to D", "[propose] ({ST(rr,B)}, {ST(rr,C)}, {ST(br,D)})");
    c("block 1: red robot to B; block 2: red robot to C; final block: red robot to D", "[propose] ({ST(rr,B)}, {ST(rr,C)}, {ST(rr,D)})");
    c("red robot to B; blokc 2: blue robot to C; finla block: the mechanic to D", "[propose] ({ST(rr,B)}, {ST(br,C)}, {ST(mech,D)})");
    // Its same-time words keep the same agent in the set; its connectives open the next.
    c("red robot to B; on another front, red robot to C", "[propose] ({ST(rr,B), ST(rr,C)})");
    c("red robot to B; in the same sweep, blue robot to C; along the same timeline, blue robot to D", "[propose] ({ST(rr,B), ST(br,C), ST(br,D)})");
    c("on entry, red robot to B; with that secured, red robot to C", "[propose] ({ST(rr,B)}, {ST(rr,C)})");
    // A word of agreement that asks, past a list of places, or that a clause waits for, is no
    // answer; said after the proposal, it agrees.
    c("RR, you good to get to room A, room B and room H?", "[propose] ({ST(rr,A), ST(rr,B), ST(rr,H)})");
    c("red robot to B; once that's confirmed, blue robot to C", "[propose] ({ST(rr,B)}, {ST(br,C)})");
    c("the mechanic will get stuck into room G - confirmed", "[accept] ({ST(mech,G)})");
    c("room B is now red medics's - top call", "[accept] ({ST(rm,B)})");
    // Its act words.
    c("red robot to F, wouldn't do that", "[reject] ({ST(rr,F)})");
    c("withdraw red robot to H", "[reject] ({ST(rr,H)})");
    c("robot blue takes on room C - leaves us exposed", "[reject] ({ST(br,C)})");
    c("for posterity: red robot to B; soon after, blue robot to C", "[summary] ({ST(rr,B)}, {ST(br,C)})");
}

/// A number word that begins one of the mission's names is the name's, not a step marker's
/// number (found in the `twenty-first` phrasings, once corrected on).
#[test]
fn a_number_word_that_begins_a_name_is_no_step_number() {
    let t = tagger("flood");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    c("boat one scouts the mill, next round first diver evacuates the school", "[propose] ({SC(b1,M)}, {EV(d1,K)})");
    c("boat one scouts the mill; round 2: diver one evacuates the school", "[propose] ({SC(b1,M)}, {EV(d1,K)})");
}

/// Lines a review of this stop's rules found misread, each named by what it guards.
#[test]
fn regressions_from_the_review_of_the_structure_rules() {
    let t = tagger("rescue");
    let c = |line: &str, expected: &str| check(&t, line, expected);
    // "after" with a clause of its own is still "after", whatever word opens that clause.
    c("the medics go to B after both robots have checked B", "[propose] ({ST(r,B)}, {ST(m,B)})");
    // A place owned by an agent that moved to the next set goes with it.
    c("red robot to B; room C is red robot's responsibility", "[propose] ({ST(rr,B)}, {ST(rr,C)})");
    // A short filler one letter from an unknown word does not hide it: "black" is not "back".
    c("the black robot goes to B", "untagged: no agent and place in it (\"black robot\" is not one of the mission's agents; B is said of an agent not understood; did not understand: black)");
    // "in step 2" is a step marker.
    c("red robot to B. In step 2, the medics go to B", "[propose] ({ST(rr,B)}, {ST(m,B)})");
    // Ordinary planning words that are no act.
    c("no need to send the red robot to B", "[reject] ({ST(rr,B)})");
    c("the medics hold off on room B until the red robot has checked it", "[propose] ({ST(m,B)})");
    c("it would be nice to get the red robot to B", "[propose] ({ST(rr,B)})");
    // "X by the time Y": X first.
    c("the medics should be at C by the time the red robot reaches B", "[propose] ({ST(m,C)}, {ST(rr,B)})");
    // A word one letter replaced is no misspelt step marker.
    c("red robot to B, state 2 medics to B", "[propose] ({ST(rr,B), ST(m,B)})");
}
