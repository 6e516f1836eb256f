//! Streaming the live posterior to Rerun: a `.rrd` file, a running viewer, a gRPC server for
//! viewers to join — any combination — laid out for an operator by a blueprint.
//!
//! Per mission `m`, under `missions/m/`:
//! - `dialogue`: the utterances, as a text log;
//! - `trace/{log_posterior,acceptance,rhat,ess}`: the sampler's trace, as time series;
//! - `inclusion`: each predicate's inclusion probability, a bar chart (`predicates` is the legend);
//! - `step_marginal`: predicate × step probabilities, a heat-map tensor;
//! - `plan`: the best plan as a Gantt chart (a lane per agent, a box per action), with
//!   `plan_text` its notation and probability;
//! - `committed`, `committed_text`: the committed plan and its validation report.
//!
//! Timelines: `utterance` (how many utterances the data reflects), `sample` (samples drawn
//! so far), `wall_time`. Rerun's time is per thread, so all logging happens on one thread.

use std::collections::BTreeSet;
use std::sync::mpsc;
use std::thread::JoinHandle;

use anyhow::{Context, Result};
use protocol::messages::{CommittedPlan, PosteriorSummary};
use rerun::blueprint::{
    BarChartView, Blueprint, BlueprintActivation, Grid, Horizontal, Spatial2DView, Tabs, TensorView, TextDocumentView,
    TextLogView, TimePanel, TimeSeriesView, Vertical,
};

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
    pub fn of(plan: &protocol::Plan, actions: &[Vec<String>], lane_order: &[String]) -> Gantt {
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
                boxes.push((step, object, p.to_string(), words.first().copied().unwrap_or("").to_string()));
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
}

/// What the recorder is told.
pub enum RecEvent {
    Utterance { mission: String, n: usize, label: Option<String>, text: String },
    Summary { mission: String, summary: Box<PosteriorSummary>, sample_count: u64, gantt: Gantt },
    Committed { mission: String, committed: Box<CommittedPlan>, gantt: Gantt },
}

/// Logs on its own thread; dropped (via [`Recorder::finish`]) the recording is complete.
pub struct Recorder {
    tx: mpsc::Sender<RecEvent>,
    handle: JoinHandle<()>,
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
        let rec = match existing {
            Some(rec) => rec,
            None if sinks.any() => recording::open(sinks)?,
            None => return Ok(None),
        };
        let (tx, rx) = mpsc::channel::<RecEvent>();
        let handle = std::thread::Builder::new()
            .name("rerun".into())
            .spawn(move || {
                let mut missions: BTreeSet<String> = BTreeSet::new();
                for ev in rx {
                    let mission = match &ev {
                        RecEvent::Utterance { mission, .. }
                        | RecEvent::Summary { mission, .. }
                        | RecEvent::Committed { mission, .. } => mission.clone(),
                    };
                    if missions.insert(mission) {
                        let _ = blueprint(&missions).send(&rec, BlueprintActivation::default());
                    }
                    if let Err(e) = log(&rec, ev) {
                        eprintln!("inferd: rerun: {e}");
                    }
                }
                let _ = rec.flush_blocking();
                // Dropping the last handle writes the .rrd footer.
                drop(rec);
            })
            .context("cannot start the rerun thread")?;
        Ok(Some(Recorder { tx, handle }))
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
                    TextLogView::new("Dialogue").with_origin(p("dialogue")).into(),
                    Tabs::new([
                        Spatial2DView::new("Best plan").with_origin(p("plan")).into(),
                        Spatial2DView::new("Committed plan").with_origin(p("committed")).into(),
                        Spatial2DView::new("Simulation").with_origin(p("sim")).into(),
                    ])
                    .into(),
                    Vertical::new([
                        TextDocumentView::new("Plan").with_origin(p("plan_text")).into(),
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
                    Vertical::new([
                        BarChartView::new("Inclusion probability").with_origin(p("inclusion")).into(),
                        TextDocumentView::new("Predicates").with_origin(p("predicates")).into(),
                    ])
                    .with_row_shares([3.0, 1.0])
                    .into(),
                    TensorView::new("Predicate × step").with_origin(p("step_marginal")).into(),
                ])
                .into(),
            ])
            .with_row_shares([3.0, 2.0])
            .with_name(m.clone())
            .into()
        })
        .collect();
    Blueprint::new(Tabs::new(tabs)).with_time_panel(TimePanel::new().with_timeline("utterance"))
}

fn times(rec: &rerun::RecordingStream, utterance: usize, sample: Option<u64>) {
    rec.set_time_sequence("utterance", utterance as i64);
    if let Some(s) = sample {
        rec.set_time_sequence("sample", s as i64);
    }
    rec.set_time("wall_time", std::time::SystemTime::now());
}

/// Draws a Gantt chart under `path`: boxes, and the lane names.
pub fn log_gantt(rec: &rerun::RecordingStream, path: &str, g: &Gantt) -> Result<()> {
    let mins: Vec<(f32, f32)> = g.boxes.iter().map(|b| (b.step as f32, b.lane as f32)).collect();
    let sizes: Vec<(f32, f32)> = g.boxes.iter().map(|_| (0.92, 0.8)).collect();
    let labels: Vec<String> = g.boxes.iter().map(|b| b.label.clone()).collect();
    let colors: Vec<[u8; 3]> = g.boxes.iter().map(|b| color_of(&b.kind)).collect();
    rec.log(
        format!("{path}/actions"),
        &rerun::Boxes2D::from_mins_and_sizes(mins, sizes).with_labels(labels).with_colors(colors),
    )?;
    let lane_pos: Vec<(f32, f32)> = (0..g.lanes.len()).map(|i| (-0.6, i as f32 + 0.4)).collect();
    rec.log(
        format!("{path}/lanes"),
        &rerun::Points2D::new(lane_pos).with_labels(g.lanes.clone()).with_radii([0.05]),
    )?;
    let steps = g.boxes.iter().map(|b| b.step + 1).max().unwrap_or(0);
    let step_pos: Vec<(f32, f32)> = (0..steps).map(|j| (j as f32 + 0.46, -0.4)).collect();
    let step_labels: Vec<String> = (0..steps).map(|j| format!("step {}", j + 1)).collect();
    rec.log(format!("{path}/steps"), &rerun::Points2D::new(step_pos).with_labels(step_labels).with_radii([0.02]))?;
    Ok(())
}

fn log(rec: &rerun::RecordingStream, ev: RecEvent) -> Result<()> {
    match ev {
        RecEvent::Utterance { mission, n, label, text } => {
            times(rec, n, None);
            let line = match label {
                Some(l) => format!("{l}: {text}"),
                None => text,
            };
            rec.log(format!("missions/{mission}/dialogue"), &rerun::TextLog::new(line).with_level(rerun::TextLogLevel::INFO))?;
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
            let inclusion: Vec<f64> = s.marginals.iter().map(|m| m.inclusion).collect();
            rec.log(format!("{base}/inclusion"), &rerun::BarChart::new(inclusion))?;
            let legend: String = s
                .marginals
                .iter()
                .enumerate()
                .map(|(i, m)| format!("{i}. `{}` — {:.0}%\n", m.predicate, 100.0 * m.inclusion))
                .collect();
            rec.log(format!("{base}/predicates"), &rerun::TextDocument::from_markdown(legend))?;
            let steps = s.marginals.iter().map(|m| m.steps.len()).max().unwrap_or(0).max(1);
            let mut heat = vec![0f32; s.marginals.len() * steps];
            for (i, m) in s.marginals.iter().enumerate() {
                for (j, p) in m.steps.iter().enumerate() {
                    heat[i * steps + j] = (m.inclusion * p) as f32;
                }
            }
            let data = rerun::TensorData::new(vec![s.marginals.len() as u64, steps as u64], rerun::TensorBuffer::F32(heat.into()))
                .with_dim_names(["predicate", "step"]);
            rec.log(format!("{base}/step_marginal"), &rerun::Tensor::new(data).with_value_range([0.0, 1.0]))?;
            log_gantt(rec, &format!("{base}/plan"), &gantt)?;
            let conv = match (s.diagnostics.converged, s.diagnostics.stopped) {
                (true, _) => "converged",
                (false, false) => "sampling",
                (false, true) => "**not converged: stopped at the step cap**",
            };
            let text = format!(
                "### Best plan ({})\n\n`{}`\n\nprobability ≈ {:.0}% · {} utterances · {conv} (R-hat {}, ESS {})\n",
                s.plan_kind,
                s.plan,
                100.0 * s.map_probability,
                s.utterances,
                s.diagnostics.rhat.map_or("–".into(), |r| format!("{r:.3}")),
                s.diagnostics.ess.map_or("–".into(), |e| format!("{e:.0}")),
            );
            rec.log(format!("{base}/plan_text"), &rerun::TextDocument::from_markdown(text))?;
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
