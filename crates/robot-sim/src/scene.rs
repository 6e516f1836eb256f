//! The simulation in Rerun, under `missions/<m>/sim/` on the `sim_time` timeline: walls,
//! rooms coloured by state (not inspected, inspected, done), agents with labels and their
//! current action, their trajectories, and the event log.
//!
//! The viewer's 2-D y axis points down; the building is drawn with north up (y negated).

use anyhow::Result;
use protocol::messages::{SimEvent, SimEventKind, SimReport};
use recording::rerun;

use crate::sim::{Frame, Simulation};

pub struct Scene {
    rec: rerun::RecordingStream,
    base: String,
}

const UNINSPECTED: [u8; 3] = [200, 70, 70];
const INSPECTED: [u8; 3] = [230, 190, 60];
const DONE: [u8; 3] = [70, 180, 90];

fn flip(p: [f32; 2]) -> (f32, f32) {
    (p[0], -p[1])
}

impl Scene {
    /// Logs the static building.
    pub fn new(rec: rerun::RecordingStream, mission: &str, sim: &Simulation) -> Result<Scene> {
        let base = format!("missions/{mission}/sim");
        let walls = &sim.building.walls;
        rec.log_static(
            format!("{base}/walls"),
            &rerun::Boxes2D::from_mins_and_sizes(
                walls.iter().map(|w| (w.min[0], -w.max[1])),
                walls.iter().map(|w| (w.max[0] - w.min[0], w.max[1] - w.min[1])),
            )
            .with_colors([[160, 160, 160]]),
        )?;
        let s = &sim.building.staging;
        rec.log_static(
            format!("{base}/staging"),
            &rerun::Boxes2D::from_mins_and_sizes([(s.min[0], -s.max[1])], [(s.max[0] - s.min[0], s.max[1] - s.min[1])])
                .with_labels(["staging"])
                .with_colors([[90, 90, 140]]),
        )?;
        Ok(Scene { rec, base })
    }

    fn time(&self, t: f64) {
        self.rec.set_time("sim_time", std::time::Duration::from_secs_f64(t));
    }

    /// Rooms, agents, trails.
    pub fn draw(&self, sim_rooms: &[crate::world::RoomGeom], f: &Frame<'_>) -> Result<()> {
        self.time(f.time);
        let colors: Vec<[u8; 3]> = (0..sim_rooms.len())
            .map(|r| if f.finished[r] { DONE } else if f.inspected[r] { INSPECTED } else { UNINSPECTED })
            .collect();
        let labels: Vec<String> = sim_rooms
            .iter()
            .enumerate()
            .map(|(r, g)| {
                let state = if f.finished[r] { "done" } else if f.inspected[r] { "inspected" } else { "not inspected" };
                format!("{} — {state}", g.name.to_uppercase())
            })
            .collect();
        self.rec.log(
            format!("{}/rooms", self.base),
            &rerun::Boxes2D::from_mins_and_sizes(
                sim_rooms.iter().map(|g| (g.interior.min[0], -g.interior.max[1])),
                sim_rooms.iter().map(|g| (g.interior.max[0] - g.interior.min[0], g.interior.max[1] - g.interior.min[1])),
            )
            .with_colors(colors)
            .with_labels(labels),
        )?;
        let agent_labels: Vec<String> = f
            .agents
            .iter()
            .zip(&f.current)
            .map(|(a, c)| match c {
                Some(action) => format!("{}: {action}", a.label),
                None => a.label.clone(),
            })
            .collect();
        let agent_colors: Vec<[u8; 3]> = f.agents.iter().map(|a| if a.crew { [240, 240, 240] } else { [66, 133, 244] }).collect();
        self.rec.log(
            format!("{}/agents", self.base),
            &rerun::Points2D::new(f.positions.iter().map(|p| flip(*p)))
                .with_radii([0.3])
                .with_colors(agent_colors)
                .with_labels(agent_labels),
        )?;
        self.rec.log(
            format!("{}/trails", self.base),
            &rerun::LineStrips2D::new(f.agents.iter().map(|a| a.trail.iter().map(|p| flip(*p)).collect::<Vec<_>>()))
                .with_colors(f.agents.iter().map(|a| if a.crew { [200, 200, 200] } else { [66, 133, 244] }).collect::<Vec<_>>()),
        )?;
        Ok(())
    }

    pub fn event(&self, e: &SimEvent) -> Result<()> {
        self.time(e.time_s);
        let level = match e.kind {
            SimEventKind::Blocked => rerun::TextLogLevel::ERROR,
            SimEventKind::Waiting => rerun::TextLogLevel::WARN,
            _ => rerun::TextLogLevel::INFO,
        };
        let detail = if e.detail.is_empty() { String::new() } else { format!(" — {}", e.detail) };
        self.rec.log(
            format!("{}/events", self.base),
            &rerun::TextLog::new(format!("{} {} {}{detail}", e.kind.as_str(), e.agent, e.action)).with_level(level),
        )?;
        Ok(())
    }

    pub fn report(&self, r: &SimReport) -> Result<()> {
        self.time(r.sim_seconds);
        let unmet = if r.goals_unmet.is_empty() { "none".to_string() } else { r.goals_unmet.join(" ") };
        let text = format!(
            "### Execution: {:?}\n\nmakespan {:.0} s · {}/{} actions done · **{} violations**\n\ngoals unmet: {unmet}\n",
            r.outcome, r.makespan_s, r.done, r.actions, r.violations
        );
        self.rec.log(format!("{}/report", self.base), &rerun::TextDocument::from_markdown(text))?;
        Ok(())
    }

    pub fn finish(self) {
        let _ = self.rec.flush_blocking();
    }
}
