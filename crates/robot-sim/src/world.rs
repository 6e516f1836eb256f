//! The building and what actions mean on site, from the mission's `[world]` section.
//!
//! Layout (metres): a corridor along x, rooms on its north side (`north`, west to east) and
//! south side (`south`), each room with a doorway onto the corridor, and a staging area at
//! the corridor's west end where the agents start.
//!
//! ```text
//!            ┌────┬────┬────┬────┐
//!            │ A  │ B  │ C  │ D  │
//!   ┌────────┴─┬┬─┴─┬┬─┴─┬┬─┴─┬┬─┤
//!   │ staging      corridor        │
//!   └────────┬─┴┴─┬─┴┴─┬─┴┴─┬─┴┴─┤
//!            │ E  │ F  │ G  │ H  │
//!            └────┴────┴────┴────┘
//! ```

use std::collections::HashMap;

use serde::Deserialize;

/// What an action does on site.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Behaviour {
    /// A robot goes into the room and inspects it; crews may enter once it is done.
    Inspect,
    /// A medical crew assesses the patient in the room.
    Assess,
    /// The mechanic fixes the valve in the room.
    Fix,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Binding {
    pub behaviour: Behaviour,
    /// Which argument is the agent, which the room.
    pub agent: usize,
    pub room: usize,
}

/// The `[world]` section of a mission.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldSpec {
    pub north: Vec<String>,
    pub south: Vec<String>,
    pub room_width: f32,
    pub room_depth: f32,
    pub corridor_width: f32,
    pub door_width: f32,
    pub staging_length: f32,
    pub agent_radius: f32,
    /// Walking speed, m/s.
    pub speed: f32,
    pub seconds_per_time_unit: f64,
    pub crew_types: Vec<String>,
    pub behaviours: HashMap<String, Binding>,
}

impl WorldSpec {
    pub fn from_mission(m: &mission::Mission) -> Result<WorldSpec, String> {
        let raw = m.world().ok_or_else(|| format!("mission {} has no [world] section for the simulator", m.name()))?;
        let spec: WorldSpec = raw
            .clone()
            .try_into()
            .map_err(|e: toml::de::Error| format!("{}: [world]: {}", m.dir().join(mission::MISSION_FILE).display(), e.message()))?;
        let model = m.task().model();
        for room in spec.north.iter().chain(&spec.south) {
            if model.objects.get(room).is_none() {
                return Err(format!("[world]: the problem has no room `{room}`"));
            }
        }
        for schema in spec.behaviours.keys() {
            if model.schema_id(schema).is_none() {
                return Err(format!("[world.behaviours]: the domain has no action `{schema}`"));
            }
        }
        for t in &spec.crew_types {
            if model.types.get(t).is_none() {
                return Err(format!("[world]: crew_types: the domain has no type `{t}`"));
            }
        }
        Ok(spec)
    }
}

/// An axis-aligned rectangle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rect {
    pub min: [f32; 2],
    pub max: [f32; 2],
}

impl Rect {
    pub fn center(&self) -> [f32; 2] {
        [(self.min[0] + self.max[0]) / 2.0, (self.min[1] + self.max[1]) / 2.0]
    }

    pub fn half(&self) -> [f32; 2] {
        [(self.max[0] - self.min[0]) / 2.0, (self.max[1] - self.min[1]) / 2.0]
    }
}

/// A room of the building.
#[derive(Debug, Clone)]
pub struct RoomGeom {
    pub name: String,
    pub interior: Rect,
    /// The doorway's gap in the corridor wall.
    pub door: Rect,
    /// Where a crew waits, in the corridor just outside the door.
    pub outside: [f32; 2],
    /// Just inside the door, and the room's centre: the path in.
    pub inside: [f32; 2],
    pub center: [f32; 2],
}

/// The building's geometry.
#[derive(Debug, Clone)]
pub struct Building {
    pub walls: Vec<Rect>,
    pub rooms: Vec<RoomGeom>,
    pub corridor: Rect,
    pub staging: Rect,
}

const WALL: f32 = 0.2;

impl Building {
    pub fn new(s: &WorldSpec) -> Building {
        let n = s.north.len().max(s.south.len()) as f32;
        let cw = s.corridor_width / 2.0;
        let length = n * s.room_width;
        let corridor = Rect { min: [0.0, -cw], max: [length, cw] };
        let staging = Rect { min: [-s.staging_length, -cw], max: [0.0, cw] };
        let mut walls = Vec::new();
        let mut rooms = Vec::new();
        // The two long walls of the corridor (with door gaps), and the rooms behind them.
        for (side, names) in [(1.0f32, &s.north), (-1.0f32, &s.south)] {
            let y_wall = side * cw;
            let y_far = side * (cw + s.room_depth);
            let mut doors = Vec::new();
            for (i, name) in names.iter().enumerate() {
                let x0 = i as f32 * s.room_width;
                let x1 = x0 + s.room_width;
                let xd = (x0 + x1) / 2.0;
                let (ylo, yhi) = if side > 0.0 { (y_wall, y_far) } else { (y_far, y_wall) };
                let interior = Rect { min: [x0 + WALL / 2.0, ylo + WALL / 2.0], max: [x1 - WALL / 2.0, yhi - WALL / 2.0] };
                let door = Rect {
                    min: [xd - s.door_width / 2.0, y_wall - WALL / 2.0],
                    max: [xd + s.door_width / 2.0, y_wall + WALL / 2.0],
                };
                doors.push(door);
                rooms.push(RoomGeom {
                    name: name.clone(),
                    interior,
                    door,
                    outside: [xd, y_wall - side * (s.agent_radius + 0.35)],
                    inside: [xd, y_wall + side * (s.agent_radius + 0.35)],
                    center: [xd, (y_wall + y_far) / 2.0],
                });
                // Side walls between rooms, and the far wall.
                walls.push(rect_between([x0, ylo], [x0, yhi]));
                walls.push(rect_between([x1, ylo], [x1, yhi]));
                walls.push(rect_between([x0, y_far], [x1, y_far]));
            }
            // The corridor wall on this side, cut by the doors.
            let mut x = -s.staging_length;
            for d in &doors {
                walls.push(rect_between([x, y_wall], [d.min[0], y_wall]));
                x = d.max[0];
            }
            walls.push(rect_between([x, y_wall], [length, y_wall]));
        }
        // The ends of the corridor.
        walls.push(rect_between([-s.staging_length, -cw], [-s.staging_length, cw]));
        walls.push(rect_between([length, -cw], [length, cw]));
        Building { walls, rooms, corridor, staging }
    }

    pub fn room(&self, name: &str) -> Option<usize> {
        self.rooms.iter().position(|r| r.name == name)
    }

    /// Starting spots in the staging area, in rows.
    pub fn start_spot(&self, i: usize, radius: f32) -> [f32; 2] {
        let per_row = ((self.staging.max[1] - self.staging.min[1]) / (3.0 * radius)).floor().max(1.0) as usize;
        let (row, col) = (i / per_row, i % per_row);
        [self.staging.min[0] + 0.8 + row as f32 * 3.0 * radius, self.staging.min[1] + 1.5 * radius + col as f32 * 3.0 * radius]
    }
}

/// A wall segment from `a` to `b` (horizontal or vertical), `WALL` thick.
fn rect_between(a: [f32; 2], b: [f32; 2]) -> Rect {
    Rect {
        min: [a[0].min(b[0]) - WALL / 2.0, a[1].min(b[1]) - WALL / 2.0],
        max: [a[0].max(b[0]) + WALL / 2.0, a[1].max(b[1]) + WALL / 2.0],
    }
}
