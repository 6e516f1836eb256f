//! The rapier2d world: walls, room sensors, door barriers, and the agents' kinematic bodies
//! moved by the kinematic character controller.
//!
//! Inspect-before-enter is physical: every room not yet inspected has a barrier across its
//! doorway that crews collide with (robots pass through it); inspecting the room removes it.
//! The monitor ([`Physics::crews_in_uninspected_rooms`]) is independent of that: after every
//! step it asks rapier which room sensors each crew body overlaps.

use rapier2d::control::{CharacterLength, KinematicCharacterController};
use rapier2d::prelude::*;

use crate::world::{Building, Rect};

const WALLS: Group = Group::GROUP_1;
const BARRIERS: Group = Group::GROUP_2;
const ROBOTS: Group = Group::GROUP_3;
const CREWS: Group = Group::GROUP_4;
const ROOMS: Group = Group::GROUP_5;

pub struct Physics {
    world: PhysicsWorld,
    kcc: KinematicCharacterController,
    rooms: Vec<ColliderHandle>,
    barriers: Vec<Option<ColliderHandle>>,
    agents: Vec<(RigidBodyHandle, ColliderHandle, bool)>,
}

fn cuboid(r: &Rect) -> ColliderBuilder {
    let c = r.center();
    let h = r.half();
    ColliderBuilder::cuboid(h[0], h[1]).translation(Vector::new(c[0], c[1]))
}

impl Physics {
    /// The building, and agents at `starts` (`true`: a crew).
    pub fn new(b: &Building, starts: &[([f32; 2], bool)], radius: f32, dt: f32) -> Physics {
        let mut world = PhysicsWorld::new();
        world.gravity = Vector::ZERO;
        world.integration_parameters.dt = dt;
        for w in &b.walls {
            world.insert_collider(
                cuboid(w).collision_groups(InteractionGroups::new(WALLS, Group::ALL, InteractionTestMode::And)),
                None,
            );
        }
        let rooms = b
            .rooms
            .iter()
            .enumerate()
            .map(|(i, r)| {
                world.insert_collider(
                    cuboid(&r.interior)
                        .sensor(true)
                        .user_data(i as u128)
                        .collision_groups(InteractionGroups::new(ROOMS, Group::ALL, InteractionTestMode::And))
                        .active_collision_types(ActiveCollisionTypes::default() | ActiveCollisionTypes::KINEMATIC_FIXED),
                    None,
                )
            })
            .collect();
        let barriers = b
            .rooms
            .iter()
            .map(|r| {
                Some(world.insert_collider(
                    cuboid(&r.door).collision_groups(InteractionGroups::new(BARRIERS, CREWS, InteractionTestMode::And)),
                    None,
                ))
            })
            .collect();
        let agents = starts
            .iter()
            .map(|(p, crew)| {
                let group = if *crew { CREWS } else { ROBOTS };
                let (body, col) = world.insert(
                    RigidBodyBuilder::kinematic_position_based().translation(Vector::new(p[0], p[1])),
                    ColliderBuilder::ball(radius).collision_groups(InteractionGroups::new(group, WALLS | BARRIERS | ROOMS, InteractionTestMode::And)),
                );
                (body, col, *crew)
            })
            .collect();
        // Top-down: no gravity, no ground to snap to, no slopes; every contact slides.
        let kcc = KinematicCharacterController {
            up: Vector::Y,
            offset: CharacterLength::Absolute(0.01),
            slide: true,
            autostep: None,
            max_slope_climb_angle: 4.0,
            min_slope_slide_angle: -4.0,
            snap_to_ground: None,
            normal_nudge_factor: 1.0e-4,
        };
        let mut p = Physics { world, kcc, rooms, barriers, agents };
        // The broad phase learns about the static colliders in a step.
        p.world.step();
        p
    }

    pub fn position(&self, agent: usize) -> [f32; 2] {
        let t = self.world.colliders[self.agents[agent].1].position().translation;
        [t.x, t.y]
    }

    /// Asks the character controller to move `agent` by `desired` this step; returns the
    /// movement it allows (walls, and for crews the barriers, stop it).
    pub fn steer(&mut self, agent: usize, desired: [f32; 2]) -> [f32; 2] {
        let (body, col, crew) = self.agents[agent];
        let dt = self.world.integration_parameters.dt;
        let pos = *self.world.colliders[col].position();
        let obstacles = if crew { WALLS | BARRIERS } else { WALLS };
        let mv = {
            let filter = QueryFilter::default()
                .exclude_rigid_body(body)
                .exclude_sensors()
                .groups(InteractionGroups::new(if crew { CREWS } else { ROBOTS }, obstacles, InteractionTestMode::And));
            let qp = self.world.query_pipeline_with_filter(filter);
            self.kcc.move_shape(dt, &qp, self.world.colliders[col].shape(), &pos, Vector::new(desired[0], desired[1]), |_| {})
        };
        self.world.bodies[body].set_next_kinematic_translation(pos.translation + mv.translation);
        [mv.translation.x, mv.translation.y]
    }

    pub fn step(&mut self) {
        self.world.step();
    }

    /// Puts `agent` at `p` (a resumed run starts agents where their last task left them).
    pub fn place(&mut self, agent: usize, p: [f32; 2]) {
        let (body, _, _) = self.agents[agent];
        self.world.bodies[body].set_translation(Vector::new(p[0], p[1]), true);
        self.world.bodies[body].set_next_kinematic_translation(Vector::new(p[0], p[1]));
        // Colliders follow their bodies in a step.
        self.world.step();
    }

    /// Takes down the barrier across a room's door: it has been inspected.
    pub fn open_door(&mut self, room: usize) {
        if let Some(h) = self.barriers[room].take() {
            self.world.remove_collider(h);
        }
    }

    /// For each crew agent, the rooms its body overlaps, from rapier's own geometry queries.
    pub fn crews_in_rooms(&self) -> Vec<(usize, usize)> {
        let filter = QueryFilter::default().exclude_solids();
        let qp = self.world.query_pipeline_with_filter(filter);
        let mut out = Vec::new();
        for (i, (_, col, crew)) in self.agents.iter().enumerate() {
            if !crew {
                continue;
            }
            let c = &self.world.colliders[*col];
            for (h, _) in qp.intersect_shape(*c.position(), c.shape()) {
                if let Some(room) = self.rooms.iter().position(|r| *r == h) {
                    out.push((i, room));
                }
            }
        }
        out
    }
}
