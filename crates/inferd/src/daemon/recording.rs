//! Streaming the live posterior to Rerun: a `.rrd` file, a running viewer, a gRPC server for
//! viewers to join — any combination — laid out for an operator by a blueprint.
//!
//! Per mission `m`, under `missions/m/`:
//! - `dialogue`: the latest [`DIALOGUE_SHOWN`] utterances, as a text document replaced with each
//!   one (a text log view draws every row it holds: 2,000 for a 2,000-utterance mission);
//! - `trace/{log_posterior,acceptance,rhat,ess}`: the sampler's trace, as time series;
//! - `inclusion`: each predicate's inclusion probability, a bar per predicate named by it;
//! - `step_marginal`: predicate × step probabilities, a heat map with its predicates and steps
//!   written beside it;
//! - `plan`: the best plan as a Gantt chart (a lane per agent, a box per action), with
//!   `plan_text` its notation and probability;
//! - `committed`, `committed_text`: the committed plan and its validation report.
//!
//! Timelines: `utterance` (how many utterances the data reflects), `sample` (samples drawn
//! so far), `wall_time`. Rerun's time is per thread, so all logging happens on one thread.

use std::collections::{BTreeSet, HashMap, VecDeque};
use std::sync::mpsc;
use std::thread::JoinHandle;

use anyhow::{Context, Result};
use protocol::messages::{CommittedPlan, PosteriorSummary, PredicateMarginal};
use ::recording::rerun;
use ::recording::rerun::blueprint::{
    Blueprint, BlueprintActivation, BlueprintPanel, Grid, Horizontal, SelectionPanel, Spatial2DView, Tabs, TextDocumentView,
    TimePanel, TimeSeriesView, Vertical, components::PanelState,
};

/// How many of the latest utterances the dialogue view shows.
pub const DIALOGUE_SHOWN: usize = 30;

pub use recording::RerunSinks;

/// An action box of a Gantt chart.
#[derive(Debug, Clone, PartialEq)]
pub struct GanttBox {
    pub step: usize,
    pub lane: usize,
    pub label: String,
    pub kind: String,
}

/// A plan drawn as lanes (agents) × steps.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Gantt {
    pub lanes: Vec<String>,
    pub boxes: Vec<GanttBox>,
}

impl Gantt {
    /// From a plan's notation and PDDL actions (same shape): the agent is the action's first
    /// argument; lanes follow `lane_order` (the problem's objects), then first appearance.
    ///
    /// A box is labelled with what its lane does not already say: `ST(rr,A)` in the `rr` lane
    /// is `A`. The predicate's name stays when the plan mixes predicates, or has no other
    /// argument — a Gantt box is narrow, and the full labels overlapped in the viewer.
    pub fn of(plan: &protocol::Plan, actions: &[Vec<String>], lane_order: &[String]) -> Gantt {
        let names: BTreeSet<&str> = plan.steps().iter().flatten().map(|p| p.name()).collect();
        let mut agents: Vec<(String, String)> = Vec::new(); // (pddl object, dialogue name)
        let mut boxes = Vec::new();
        for (step, (preds, acts)) in plan.steps().iter().zip(actions).enumerate() {
            for (p, a) in preds.iter().zip(acts) {
                let words: Vec<&str> = a.trim_matches(['(', ')']).split_whitespace().collect();
                let object = words.get(1).copied().unwrap_or("?").to_string();
                let shown = p.args().first().cloned().unwrap_or_default();
                if !agents.iter().any(|(o, _)| *o == object) {
                    agents.push((object.clone(), shown));
                }
                let rest = p.args().get(1..).unwrap_or_default().join(",");
                let label = match (names.len(), rest.is_empty()) {
                    (1, false) => rest,
                    (_, false) => format!("{} {rest}", p.name()),
                    (_, true) => p.name().to_string(),
                };
                boxes.push((step, object, label, words.first().copied().unwrap_or("").to_string()));
            }
        }
        agents.sort_by_key(|(o, _)| lane_order.iter().position(|l| l == o).unwrap_or(usize::MAX));
        let lanes: Vec<String> = agents.iter().map(|(o, s)| if o == s { o.clone() } else { format!("{s} ({o})") }).collect();
        let boxes = boxes
            .into_iter()
            .map(|(step, object, label, kind)| GanttBox {
                step,
                lane: agents.iter().position(|(o, _)| *o == object).unwrap_or(0),
                label,
                kind,
            })
            .collect();
        Gantt { lanes, boxes }
    }

    /// How many steps the chart spans.
    pub fn steps(&self) -> usize {
        self.boxes.iter().map(|b| b.step + 1).max().unwrap_or(0)
    }
}

/// What the recorder is told.
pub enum RecEvent {
    Utterance { mission: String, n: usize, label: Option<String>, text: String },
    Summary { mission: String, summary: Box<PosteriorSummary>, sample_count: u64, gantt: Gantt },
    Committed { mission: String, committed: Box<CommittedPlan>, gantt: Gantt },
    Questions { mission: String, questions: protocol::Questions, utterances: usize, sample_count: u64 },
}

/// Logs on its own thread; dropped (via [`Recorder::finish`]) the recording is complete.
pub struct Recorder {
    tx: mpsc::Sender<RecEvent>,
    handle: JoinHandle<()>,
    /// The web viewer, when asked for: served until the recorder finishes.
    web: Option<recording::WebViewer>,
}

fn color_of(kind: &str) -> [u8; 3] {
    if kind.contains("robot") {
        [66, 133, 244]
    } else if kind.contains("medic") {
        [219, 68, 55]
    } else if kind.contains("mechanic") {
        [244, 160, 0]
    } else {
        [120, 120, 120]
    }
}

impl Recorder {
    /// Logs into `existing`, or else opens the sinks (none: no recorder).
    pub fn start(sinks: &RerunSinks, existing: Option<rerun::RecordingStream>) -> Result<Option<Recorder>> {
        let (rec, web) = match existing {
            Some(rec) => (rec, None),
            None if sinks.any() => {
                let opened = recording::open(sinks)?;
                if let (Some(asked), Some(file)) = (&sinks.save, &opened.file)
                    && asked != file
                {
                    eprintln!("inferd: {} exists; recording to {} instead", asked.display(), file.display());
                }
                if let Some(web) = &opened.web {
                    eprintln!("inferd: the dashboard is at {}", web.url());
                }
                (opened.stream, opened.web)
            }
            None => return Ok(None),
        };
        let (tx, rx) = mpsc::channel::<RecEvent>();
        let handle = std::thread::Builder::new()
            .name("rerun".into())
            .spawn(move || {
                let mut missions: BTreeSet<String> = BTreeSet::new();
                let mut dialogues: HashMap<String, Dialogue> = HashMap::new();
                let waiting = "### Waiting for a mission\n\nEach mission gets its tab here with its first utterance \
                               (`huddle/<mission>/utterance`) or chat line (`huddle/<mission>/chat`).\n";
                let _ = rec.log_static("waiting", &rerun::TextDocument::from_markdown(waiting));
                let _ = blueprint(&missions).send(&rec, BlueprintActivation::default());
                for ev in rx {
                    let mission = match &ev {
                        RecEvent::Utterance { mission, .. }
                        | RecEvent::Summary { mission, .. }
                        | RecEvent::Committed { mission, .. }
                        | RecEvent::Questions { mission, .. } => mission.clone(),
                    };
                    if missions.insert(mission) {
                        let _ = blueprint(&missions).send(&rec, BlueprintActivation::default());
                    }
                    if let Err(e) = log(&rec, ev, &mut dialogues) {
                        eprintln!("inferd: rerun: {e}");
                    }
                }
                let _ = rec.flush_blocking();
                // Dropping the last handle writes the .rrd footer.
                drop(rec);
            })
            .context("cannot start the rerun thread")?;
        Ok(Some(Recorder { tx, handle, web }))
    }

    pub fn send(&self, ev: RecEvent) {
        let _ = self.tx.send(ev);
    }

    /// A handle for other threads to send events with.
    pub fn sender(&self) -> mpsc::Sender<RecEvent> {
        self.tx.clone()
    }

    /// Flushes and closes every sink.
    pub fn finish(self) {
        drop(self.tx);
        let _ = self.handle.join();
        drop(self.web);
    }
}

/// One tab per mission, laid out for an operator: the talk and the plan on top, the sampler
/// below.
pub fn blueprint(missions: &BTreeSet<String>) -> Blueprint {
    let tabs: Vec<rerun::blueprint::ContainerLike> = missions
        .iter()
        .map(|m| {
            let p = |s: &str| format!("/missions/{m}/{s}");
            Vertical::new([
                Horizontal::new([
                    TextDocumentView::new("Dialogue").with_origin(p("dialogue")).into(),
                    Tabs::new([
                        Spatial2DView::new("Best plan").with_origin(p("plan")).into(),
                        Spatial2DView::new("Committed plan").with_origin(p("committed")).into(),
                        Spatial2DView::new("Simulation").with_origin(p("sim")).into(),
                    ])
                    .into(),
                    Vertical::new([
                        TextDocumentView::new("Plan").with_origin(p("plan_text")).into(),
                        TextDocumentView::new("Ask the team").with_origin(p("questions")).into(),
                        TextDocumentView::new("Committed").with_origin(p("committed_text")).into(),
                    ])
                    .into(),
                ])
                .with_column_shares([1.0, 2.0, 1.0])
                .into(),
                Horizontal::new([
                    Grid::new([
                        TimeSeriesView::new("Log posterior (MAP)").with_origin(p("trace/log_posterior")).into(),
                        TimeSeriesView::new("Split R-hat").with_origin(p("trace/rhat")).into(),
                        TimeSeriesView::new("Effective sample size").with_origin(p("trace/ess")).into(),
                        TimeSeriesView::new("Acceptance rate").with_origin(p("trace/acceptance")).into(),
                    ])
                    .with_grid_columns(2)
                    .into(),
                    Spatial2DView::new("Inclusion probability").with_origin(p("inclusion")).into(),
                    Spatial2DView::new("Predicate × step").with_origin(p("step_marginal")).into(),
                ])
                .into(),
            ])
            .with_row_shares([3.0, 2.0])
            .with_name(m.clone())
            .into()
        })
        .collect();
    // Before the first mission a viewer that joins (a browser opened on the dashboard's URL)
    // says what it waits for, rather than showing an empty recording.
    let root: rerun::blueprint::ContainerLike = if tabs.is_empty() {
        Tabs::new([TextDocumentView::new("huddle").with_origin("/waiting").into()]).into()
    } else {
        Tabs::new(tabs).into()
    };
    // The operator watches the mission, not the viewer's tree of views or its selection details:
    // both side panels start collapsed (one click opens either).
    Blueprint::new(root)
        // The time panel folded to its bar of controls: the views need the height more.
        .with_time_panel(TimePanel::new().with_timeline("utterance").with_state(PanelState::Collapsed))
        .with_blueprint_panel(BlueprintPanel::from_state(PanelState::Collapsed))
        .with_selection_panel(SelectionPanel::from_state(PanelState::Collapsed))
}

fn times(rec: &rerun::RecordingStream, utterance: usize, sample: Option<u64>) {
    rec.set_time_sequence("utterance", utterance as i64);
    if let Some(s) = sample {
        rec.set_time_sequence("sample", s as i64);
    }
    rec.set_time("wall_time", std::time::SystemTime::now());
}

/// Draws a Gantt chart under `path`: a lane per agent (its name in a header box on the left),
/// a column per step (numbered above), a box per action.
///
/// Labels are drawn by points near the top of each box rather than by the boxes themselves:
/// Rerun puts a box's label under the box, where it lands on the next lane. The lane headers
/// are boxes so that the view's automatic bounds take in the lane names.
pub fn log_gantt(rec: &rerun::RecordingStream, path: &str, g: &Gantt) -> Result<()> {
    const HEADER: f32 = 3.4; // lane header width, in steps: room for "mech (mechanic1)"
    let mins: Vec<(f32, f32)> = g.boxes.iter().map(|b| (b.step as f32, b.lane as f32)).collect();
    let sizes: Vec<(f32, f32)> = g.boxes.iter().map(|_| (0.92, 0.8)).collect();
    let colors: Vec<[u8; 3]> = g.boxes.iter().map(|b| color_of(&b.kind)).collect();
    rec.log(format!("{path}/actions"), &rerun::Boxes2D::from_mins_and_sizes(mins, sizes).with_colors(colors.clone()))?;
    let label_pos = g.boxes.iter().map(|b| (b.step as f32 + 0.46, b.lane as f32 + LABEL_Y)).collect();
    rec.log(format!("{path}/action_labels"), &texts(label_pos, g.boxes.iter().map(|b| b.label.clone()).collect(), colors))?;
    log_row_headers(rec, path, "lane", &g.lanes, HEADER, LABEL_Y)?;
    log_step_numbers(rec, path, g.steps(), 0.46)?;
    Ok(())
}

/// A label point's offset into its row; the text hangs below the point.
const LABEL_Y: f32 = 0.22;
/// The same in the charts with a row per predicate, which the viewer draws small: the text,
/// a row high or more, hangs from just above the row so that it centres on the row's bar.
const SMALL_LABEL_Y: f32 = -0.15;
const GREY: [u8; 3] = [200, 200, 200];

/// Text at points too small to see: the viewer's only way to write in a 2D view.
fn texts(at: Vec<(f32, f32)>, text: Vec<String>, colors: Vec<[u8; 3]>) -> rerun::Points2D {
    rerun::Points2D::new(at).with_labels(text).with_colors(colors).with_radii([0.01]).with_show_labels(true)
}

/// A header box left of each row (so that the view's automatic bounds take in the names) with
/// the row's name in it: `{path}/{what}_headers` and `{path}/{what}s`.
fn log_row_headers(rec: &rerun::RecordingStream, path: &str, what: &str, names: &[String], width: f32, label_y: f32) -> Result<()> {
    let rows = names.len();
    rec.log(
        format!("{path}/{what}_headers"),
        &rerun::Boxes2D::from_mins_and_sizes((0..rows).map(|i| (-width - 0.1, i as f32)), (0..rows).map(|_| (width, 0.8)))
            .with_colors([[70, 70, 70]]),
    )?;
    let at = (0..rows).map(|i| (-width / 2.0 - 0.1, i as f32 + label_y)).collect();
    rec.log(format!("{path}/{what}s"), &texts(at, names.to_vec(), vec![GREY]))?;
    Ok(())
}

/// The steps numbered from 1 above a chart whose columns are steps (`{path}/steps`).
fn log_step_numbers(rec: &rerun::RecordingStream, path: &str, steps: usize, x_in_column: f32) -> Result<()> {
    // Past nine steps two-digit numbers overlap in narrow columns: number every other one.
    let stride = if steps > 9 { 2 } else { 1 };
    let numbered: Vec<usize> = (0..steps).step_by(stride).collect();
    let at = numbered.iter().map(|&j| (j as f32 + x_in_column, -0.55)).collect();
    rec.log(format!("{path}/steps"), &texts(at, numbered.iter().map(|j| (j + 1).to_string()).collect(), vec![GREY]))?;
    Ok(())
}

/// A header wide enough for the longest predicate, in chart units: Rerun draws labels at a
/// fixed screen size, so this is a guess at the view's scale, kept generous.
fn header_width(names: &[String]) -> f32 {
    (names.iter().map(|n| n.chars().count()).max().unwrap_or(4) as f32 * 0.7).max(2.0)
}

/// The inclusion chart under `path`: a row per predicate (named in a header on the left), a
/// bar as long as its inclusion probability (grey below one half, so the plan's own stand
/// out) over a faint full-length track, the percentage beside it, and a scale above.
pub fn log_inclusion(rec: &rerun::RecordingStream, path: &str, marginals: &[PredicateMarginal]) -> Result<()> {
    const LENGTH: f32 = 20.0; // a probability of 1, in chart units (a row is 1)
    let names: Vec<String> = marginals.iter().map(|m| m.predicate.to_string()).collect();
    let y = |i: usize| i as f32 + 0.4;
    let tracks = (0..marginals.len()).map(|i| vec![(0.0, y(i)), (LENGTH, y(i))]);
    // Draw orders explicit: without them the native viewer drew the track over the bars.
    rec.log(
        format!("{path}/track"),
        &rerun::LineStrips2D::new(tracks).with_colors([[55, 55, 60]]).with_radii([0.36]).with_draw_order(15.0),
    )?;
    let bars = marginals.iter().enumerate().map(|(i, m)| vec![(0.0, y(i)), ((m.inclusion as f32 * LENGTH).max(0.05), y(i))]);
    let colors: Vec<[u8; 3]> = marginals
        .iter()
        .map(|m| if m.inclusion >= 0.5 { color_of(m.action.trim_start_matches('(')) } else { [110, 110, 110] })
        .collect();
    rec.log(format!("{path}/bars"), &rerun::LineStrips2D::new(bars).with_colors(colors).with_radii([0.32]).with_draw_order(25.0))?;
    let at = marginals.iter().enumerate().map(|(i, _)| (LENGTH + 3.0, i as f32 + SMALL_LABEL_Y)).collect();
    let percents = marginals.iter().map(|m| format!("{:.0}%", 100.0 * m.inclusion)).collect();
    rec.log(format!("{path}/values"), &texts(at, percents, vec![GREY]))?;
    log_row_headers(rec, path, "predicate", &names, header_width(&names), SMALL_LABEL_Y)?;
    let scale = [0.0, 0.5, 1.0].map(|p| (p * LENGTH, -1.2)).to_vec();
    rec.log(format!("{path}/scale"), &texts(scale, ["0", "50%", "100%"].map(String::from).to_vec(), vec![GREY]))?;
    Ok(())
}

/// The colour of a probability in the heat map: viridis, from dark violet to yellow.
fn heat_color(p: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [[68.0, 1.0, 84.0], [59.0, 82.0, 139.0], [33.0, 145.0, 140.0], [94.0, 201.0, 98.0], [253.0, 231.0, 37.0]];
    let x = p.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let t = x - i as f64;
    std::array::from_fn(|c| (STOPS[i][c] + (STOPS[i + 1][c] - STOPS[i][c]) * t).round() as u8)
}

/// The predicate × step heat map under `path`: an image, a pixel per cell (drawn unsmoothed),
/// the probability that the predicate is in the plan at that step; predicates named on the
/// left, steps numbered above.
pub fn log_step_heat(rec: &rerun::RecordingStream, path: &str, marginals: &[PredicateMarginal]) -> Result<()> {
    let steps = marginals.iter().map(|m| m.steps.len()).max().unwrap_or(0).max(1);
    let rows = marginals.len().max(1);
    let mut rgb = Vec::with_capacity(rows * steps * 3);
    for i in 0..rows {
        for j in 0..steps {
            let p = marginals.get(i).map_or(0.0, |m| m.inclusion * m.steps.get(j).copied().unwrap_or(0.0));
            rgb.extend(heat_color(p));
        }
    }
    rec.log(
        format!("{path}/cells"),
        &rerun::Image::from_rgb24(rgb, [steps as u32, rows as u32])
            .with_magnification_filter(rerun::components::MagnificationFilter::Nearest),
    )?;
    let names: Vec<String> = marginals.iter().map(|m| m.predicate.to_string()).collect();
    log_row_headers(rec, path, "predicate", &names, header_width(&names), SMALL_LABEL_Y)?;
    log_step_numbers(rec, path, steps, 0.5)?;
    Ok(())
}

/// A mission's latest utterances, for the dialogue view.
#[derive(Default)]
struct Dialogue {
    lines: VecDeque<String>,
    total: usize,
}

impl Dialogue {
    fn push(&mut self, line: String) {
        self.total += 1;
        self.lines.push_back(line);
        if self.lines.len() > DIALOGUE_SHOWN {
            self.lines.pop_front();
        }
    }

    /// Markdown: the newest last, as in a chat window, with how many came before.
    fn markdown(&self) -> String {
        let earlier = self.total - self.lines.len();
        let mut text = if earlier > 0 {
            format!("*{earlier} earlier utterances not shown; the latest {}:*\n\n", self.lines.len())
        } else {
            String::new()
        };
        for line in &self.lines {
            // A dialogue line is the team's text: keep Markdown from reading it.
            text.push_str(&format!("- `{}`\n", line.replace('`', "'")));
        }
        text
    }
}

fn log(rec: &rerun::RecordingStream, ev: RecEvent, dialogues: &mut HashMap<String, Dialogue>) -> Result<()> {
    match ev {
        RecEvent::Utterance { mission, n, label, text } => {
            times(rec, n, None);
            let line = match label {
                Some(l) => format!("{l}: {text}"),
                None => text,
            };
            let dialogue = dialogues.entry(mission.clone()).or_default();
            dialogue.push(line);
            rec.log(format!("missions/{mission}/dialogue"), &rerun::TextDocument::from_markdown(dialogue.markdown()))?;
        }
        RecEvent::Summary { mission, summary, sample_count, gantt } => {
            let s = &*summary;
            times(rec, s.utterances, Some(sample_count));
            let base = format!("missions/{mission}");
            rec.log(format!("{base}/trace/log_posterior"), &rerun::Scalars::single(s.map_log_posterior))?;
            rec.log(format!("{base}/trace/acceptance"), &rerun::Scalars::single(s.diagnostics.acceptance))?;
            if let Some(r) = s.diagnostics.rhat {
                rec.log(format!("{base}/trace/rhat"), &rerun::Scalars::single(r))?;
            }
            if let Some(e) = s.diagnostics.ess {
                rec.log(format!("{base}/trace/ess"), &rerun::Scalars::single(e))?;
            }
            log_inclusion(rec, &format!("{base}/inclusion"), &s.marginals)?;
            log_step_heat(rec, &format!("{base}/step_marginal"), &s.marginals)?;
            log_gantt(rec, &format!("{base}/plan"), &gantt)?;
            let d = &s.diagnostics;
            let conv = match (d.converged, d.stopped) {
                (true, _) => "converged".to_string(),
                (false, false) => "sampling".to_string(),
                (false, true) => "**not converged: stopped at the step cap**".to_string(),
            };
            // Why not, in words: what an operator needs before trusting the plan.
            let why: String = if d.converged { String::new() } else { d.not_converged.iter().map(|r| format!("- {r}\n")).collect() };
            let text = format!(
                "### Best plan ({}, {} model)\n\n`{}`\n\nprobability ≈ {:.0}% · {} utterances · {conv} (R-hat {}, ESS {})\n\n{why}",
                s.plan_kind,
                d.model,
                s.plan,
                100.0 * s.map_probability,
                s.utterances,
                d.rhat.map_or("–".into(), |r| format!("{r:.3}")),
                d.ess.map_or("–".into(), |e| format!("{e:.0}")),
            );
            rec.log(format!("{base}/plan_text"), &rerun::TextDocument::from_markdown(text))?;
        }
        RecEvent::Questions { mission, questions, utterances, sample_count } => {
            times(rec, utterances, Some(sample_count));
            let mut text = String::from("### Ask the team\n\n");
            if questions.questions.is_empty() {
                text.push_str("The samples agree on every predicate and order: nothing to ask.\n");
            }
            for q in &questions.questions {
                text.push_str(&format!("- **{}** ({:.2} bits; yes ≈ {:.0}%)\n", q.text, q.gain_bits, 100.0 * q.yes));
            }
            rec.log(format!("missions/{mission}/questions"), &rerun::TextDocument::from_markdown(text))?;
        }
        RecEvent::Committed { mission, committed, gantt } => {
            times(rec, committed.utterances, None);
            let base = format!("missions/{mission}");
            log_gantt(rec, &format!("{base}/committed"), &gantt)?;
            let text = format!(
                "### Committed plan #{} ({}{})\n\n`{}`\n\n{}\n",
                committed.seq,
                committed.source,
                committed.by.as_ref().map(|b| format!(", by {b}")).unwrap_or_default(),
                committed.plan,
                committed.report
            );
            rec.log(format!("{base}/committed_text"), &rerun::TextDocument::from_markdown(text))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `plan` in the paper's notation, `actions` its PDDL actions step by step (`;` between
    /// steps, `,` within one); expected lanes, and (step, lane, label) per box.
    fn check(plan: &str, actions: &str, lanes: &[&str], boxes: &[(usize, usize, &str)]) {
        let plan: protocol::Plan = plan.parse().unwrap();
        let actions: Vec<Vec<String>> =
            actions.split(';').map(|s| s.split(',').map(|a| a.trim().to_string()).collect()).collect();
        let order = ["red_robot", "blue_robot", "red_medic"].map(String::from);
        let g = Gantt::of(&plan, &actions, &order);
        assert_eq!(g.lanes, lanes, "lanes of {plan}");
        let got: Vec<(usize, usize, &str)> = g.boxes.iter().map(|b| (b.step, b.lane, b.label.as_str())).collect();
        assert_eq!(got, boxes, "boxes of {plan}");
        assert_eq!(g.steps(), plan.steps().len(), "steps of {plan}");
    }

    #[test]
    fn the_heat_map_runs_from_dark_violet_to_yellow() {
        let check = |p: f64, expected: [u8; 3]| assert_eq!(heat_color(p), expected, "colour of {p}");
        check(0.0, [68, 1, 84]);
        check(0.5, [33, 145, 140]);
        check(1.0, [253, 231, 37]);
        // Out of range is clamped, not extrapolated.
        check(-0.2, [68, 1, 84]);
        check(1.7, [253, 231, 37]);
        check(0.125, [64, 42, 112]);
    }

    #[test]
    fn the_dialogue_view_keeps_the_latest_utterances_and_counts_the_rest() {
        let mut d = Dialogue::default();
        d.push("U1: ({ST(rr,B)})".into());
        assert_eq!(d.markdown(), "- `U1: ({ST(rr,B)})`\n");
        for i in 2..=DIALOGUE_SHOWN + 5 {
            d.push(format!("U{i}: `x`"));
        }
        let md = d.markdown();
        assert!(md.starts_with("*5 earlier utterances not shown; the latest 30:*"), "{md}");
        assert_eq!(md.lines().filter(|l| l.starts_with("- ")).count(), DIALOGUE_SHOWN);
        assert!(md.ends_with(&format!("- `U{}: 'x'`\n", DIALOGUE_SHOWN + 5)), "backticks in the team's text are neutralised: {md}");
        assert!(!md.contains("U5:"), "the oldest are gone: {md}");
    }

    #[test]
    fn gantt_boxes_say_what_their_lane_does_not() {
        // One predicate: the box names only the room; lanes in the problem's order, named as the
        // team spoke of them and as PDDL does.
        check(
            "({ST(br,G), ST(rr,A)}, {ST(rm,A)})",
            "(sendto-robot blue_robot g), (sendto-robot red_robot a); (sendto-medic red_medic a)",
            &["rr (red_robot)", "br (blue_robot)", "rm (red_medic)"],
            &[(0, 1, "G"), (0, 0, "A"), (1, 2, "A")],
        );
        // Two predicates in one plan: the name stays, so the boxes can be told apart.
        check(
            "({ST(rr,A)}, {FX(mech,A)})",
            "(sendto-robot red_robot a); (fix mechanic1 a)",
            &["rr (red_robot)", "mech (mechanic1)"],
            &[(0, 0, "ST A"), (1, 1, "FX A")],
        );
        // A predicate with only its agent: the name is all there is to show.
        check("({GO(rr)})", "(go red_robot)", &["rr (red_robot)"], &[(0, 0, "GO")]);
        // A lane the team named by its PDDL name is not named twice.
        check("({ST(red_robot,B)})", "(sendto-robot red_robot b)", &["red_robot"], &[(0, 0, "B")]);
    }
}
