//! The terrain in the Rapier world: the obstacles and the heightfield as fixed colliders beside
//! the ground's half-space, and the friction map as a contact-modification hook that sets each
//! ground contact's friction to the μ at its point.
//!
//! Rapier 0.36 keeps one friction coefficient per contact manifold (not per contact point); a
//! wheel's ball on the ground makes a manifold of one point, so the hook's μ is the μ under
//! that wheel. A collider combined by `Min` (the casters) keeps the smaller of the map's μ and
//! its own; every other collider meets the map's μ itself.

use super::convert::{to_pose, vec3};
use crate::spatial::Placement;
use crate::terrain::{ObstacleShape, Terrain};
use nalgebra::{Unit, Vector2, Vector3};
use rapier3d_f64::parry::shape::{HeightField, HeightFieldCellStatus, HeightFieldFlags};
use rapier3d_f64::prelude::*;
use std::sync::Arc;

/// Inserts the terrain's obstacles and heightfield into `world` as fixed colliders of friction
/// `mu`; returns their handles and the heightfield's (the last of them).
pub(super) fn insert_terrain(
    world: &mut PhysicsWorld,
    terrain: &Terrain,
    mu: f64,
    hooks: ActiveHooks,
) -> (Vec<ColliderHandle>, Option<ColliderHandle>) {
    let mut handles = Vec::new();
    for obstacle in &terrain.config.obstacles {
        let Some((shape, block)) = obstacle.shape() else {
            continue;
        };
        let builder = match shape {
            ObstacleShape::Box => {
                let [length, width, height] = block.size;
                let pose = Placement::new(
                    Placement::from_axis_angle(&Vector3::z_axis(), block.yaw).rotation,
                    Vector3::new(block.center[0], block.center[1], 0.5 * height),
                );
                ColliderBuilder::cuboid(0.5 * length, 0.5 * width, 0.5 * height)
                    .position(to_pose(&pose))
            }
            ObstacleShape::Wedge => {
                let points: Vec<Vector> = obstacle.vertices().iter().map(vec3).collect();
                match ColliderBuilder::convex_hull(&points) {
                    Some(b) => b,
                    None => continue,
                }
            }
        };
        handles.push(world.insert_collider(builder.friction(mu).active_hooks(hooks), None));
    }
    if let Some(grid) = &terrain.grid {
        // parry's heightfield: rows along its z, columns along its x, heights along its y,
        // centred on its origin; turned +90° about x, its y is the ground's normal and its z
        // the ground's −y, so that row 0 is the grid's top (largest y) edge.
        let mut heights = Array2::zeros(grid.rows, grid.cols);
        for i in 0..grid.rows {
            for j in 0..grid.cols {
                heights[(i, j)] = grid.at(i, j);
            }
        }
        let (width, depth) = grid.extent();
        let pose = Placement::new(
            Placement::from_axis_angle(
                &Unit::new_normalize(Vector3::x()),
                std::f64::consts::FRAC_PI_2,
            )
            .rotation,
            Vector3::new(grid.center.x, grid.center.y, 0.0),
        );
        let mut field = HeightField::with_flags(
            heights,
            Vector::new(width, 1.0, depth),
            HeightFieldFlags::FIX_INTERNAL_EDGES,
        );
        // A cell flat on the plane is the plane's: removed, so that no contact meets two
        // coinciding surfaces (the half-space's and the heightfield's) at once.
        for i in 0..grid.rows - 1 {
            for j in 0..grid.cols - 1 {
                let corners = [(i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1)];
                if corners.iter().all(|&(a, b)| grid.at(a, b) <= 0.0) {
                    field.set_cell_status(i, j, HeightFieldCellStatus::CELL_REMOVED);
                }
            }
        }
        let builder = ColliderBuilder::new(SharedShape::new(field))
            .position(to_pose(&pose))
            .friction(mu)
            .active_hooks(hooks);
        let field = world.insert_collider(builder, None);
        handles.push(field);
        return (handles, Some(field));
    }
    (handles, None)
}

/// How far from touching a contact on uneven ground may be and still be solved, m: a ball
/// over a heightfield is within Rapier's prediction distance of tens of triangles, each a
/// speculative contact the multibody solve pays for (an LU solve each); those further than
/// this from the ball are dropped. A ball closes 1 mm in a 1 ms step at 1 m/s.
pub const SPECULATIVE_MARGIN: f64 = 1e-3;

/// The terrain as a Rapier hook (module documentation): the friction map's μ at each ground
/// contact, and on uneven ground the far speculative contacts dropped.
pub(super) struct TerrainHook {
    pub(super) terrain: Arc<Terrain>,
    /// The μ off every region.
    pub(super) own: f64,
    /// Whether μ comes from the friction map (it has regions).
    pub(super) map: bool,
    /// Whether the ground is uneven (obstacles, a heightfield): far speculative contacts go.
    pub(super) uneven: bool,
}

impl TerrainHook {
    /// The hook the terrain needs; none for a terrain that is one plane of one μ (no hook: the
    /// step is as without a terrain). It watches the ground's colliders, those fixed to no
    /// body ([`is_ground`]).
    pub(super) fn of(terrain: &Arc<Terrain>, own: f64) -> Option<Self> {
        let (map, uneven) = (terrain.has_regions(), terrain.config.has_geometry());
        (map || uneven).then(|| Self {
            terrain: terrain.clone(),
            own,
            map,
            uneven,
        })
    }
}

impl PhysicsHooks for TerrainHook {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let first_is_ground = is_ground(context.colliders, context.collider1);
        let other = if first_is_ground {
            context.collider2
        } else if is_ground(context.colliders, context.collider2) {
            context.collider1
        } else {
            return;
        };
        let keeps_own = context.colliders.get(other).and_then(|c| {
            (c.friction_combine_rule() == CoefficientCombineRule::Min).then(|| c.friction())
        });
        let Some(rigid) = context.rigid_mut() else {
            return;
        };
        if self.uneven {
            rigid
                .solver_contacts
                .retain(|c| c.dist <= SPECULATIVE_MARGIN);
        }
        if !self.map {
            return;
        }
        let Some(point) = rigid.solver_contacts.first() else {
            return;
        };
        // Inside the hook both anchors are world points.
        let p = if first_is_ground {
            point.anchor1
        } else {
            point.anchor2
        };
        let mu = self.terrain.mu_or(Vector2::new(p.x, p.y), self.own);
        *rigid.friction = keeps_own.map_or(mu, |own| mu.min(own));
    }
}

/// Whether `collider` is the ground's (the half-space, an obstacle, the heightfield, a contact
/// plane): the only colliders fixed to no body, every robot collider being fixed to its link.
pub(super) fn is_ground(colliders: &ColliderSet, collider: ColliderHandle) -> bool {
    colliders
        .get(collider)
        .is_some_and(|c| c.parent().is_none())
}

/// One contact plane per ball support over a heightfield (docs/terrain.md, "Uneven ground").
///
/// Against a heightfield a wheel's ball is within Rapier's prediction distance of tens of
/// triangles, each a manifold, a convex–ball contact and a clustering pass. Each ball support
/// instead meets one half-space of its own, placed before every step tangent to the ground at
/// the ground's closest point to the ball's centre: the heightfield's closest point (parry's
/// projection, within the ball's radius and a margin) or the plane's, whichever is nearer, which
/// is the ground's surface `max(plane, heightfield)`. Collision groups keep each ball to its own
/// plane: the balls do not meet the ground's half-space or the heightfield, which every other
/// collider still meets; obstacles stay real geometry for all. One contact per support, as on
/// the plane.
pub(super) struct ContactPlanes {
    heightfield: ColliderHandle,
    /// Each ball support's collider, its plane's and the ball's radius.
    planes: Vec<(ColliderHandle, ColliderHandle, f64)>,
}

/// The bits of the contact planes' collision groups.
mod groups {
    /// The ground's half-space and the heightfield.
    pub const GROUND: u32 = 1;
    /// Every robot collider but the ball supports.
    pub const ROBOT: u32 = 1 << 1;
    /// The obstacles.
    pub const OBSTACLES: u32 = 1 << 2;
    /// The first ball support's bit; its plane's is `BALL << count`.
    pub const BALL: u32 = 1 << 3;
    /// The most ball supports that have planes (two bits each above `BALL`).
    pub const MOST: usize = 14;
}

impl ContactPlanes {
    /// Inserts a plane for each ball collider of `supports` (the wheels' and the casters')
    /// and sets every collider's groups; none without a heightfield or ball supports.
    pub(super) fn insert(
        world: &mut PhysicsWorld,
        heightfield: Option<ColliderHandle>,
        ground: ColliderHandle,
        obstacles: &[ColliderHandle],
        supports: &[ColliderHandle],
        mu: f64,
        hooks: ActiveHooks,
    ) -> Option<Self> {
        let heightfield = heightfield?;
        let balls: Vec<(ColliderHandle, f64)> = supports
            .iter()
            .filter_map(|&h| Some((h, world.colliders.get(h)?.shape().as_ball()?.radius)))
            .take(groups::MOST)
            .collect();
        if balls.is_empty() {
            return None;
        }
        let n = balls.len() as u32;
        let all = u32::MAX;
        let ball_bits = ((1u32 << n) - 1) * groups::BALL;
        let plane_bits = ball_bits << n;
        let set = |world: &mut PhysicsWorld, h: ColliderHandle, memberships: u32, filter: u32| {
            if let Some(c) = world.colliders.get_mut(h) {
                c.set_collision_groups(InteractionGroups::new(
                    Group::from_bits_truncate(memberships),
                    Group::from_bits_truncate(filter),
                    InteractionTestMode::And,
                ));
            }
        };
        let robot: Vec<ColliderHandle> = world
            .colliders
            .iter()
            .filter(|(h, c)| c.parent().is_some() && !balls.iter().any(|(b, _)| b == h))
            .map(|(h, _)| h)
            .collect();
        for h in robot {
            set(world, h, groups::ROBOT, all & !plane_bits);
        }
        for h in [ground, heightfield] {
            set(world, h, groups::GROUND, groups::ROBOT | groups::OBSTACLES);
        }
        for &h in obstacles.iter().filter(|&&h| h != heightfield) {
            set(world, h, groups::OBSTACLES, all);
        }
        let mut planes = Vec::with_capacity(balls.len());
        for (k, &(ball, radius)) in balls.iter().enumerate() {
            let (ball_bit, plane_bit) = (groups::BALL << k, groups::BALL << (n as usize + k));
            set(
                world,
                ball,
                ball_bit,
                (all & !groups::GROUND & !plane_bits) | plane_bit,
            );
            let plane = world.insert_collider(
                ColliderBuilder::halfspace(Unit::new_unchecked(Vector::Z))
                    .friction(mu)
                    .active_hooks(hooks)
                    .collision_groups(InteractionGroups::new(
                        Group::from_bits_truncate(plane_bit),
                        Group::from_bits_truncate(ball_bit),
                        InteractionTestMode::And,
                    )),
                None,
            );
            planes.push((ball, plane, radius));
        }
        let planes = Self {
            heightfield,
            planes,
        };
        planes.place(world);
        Some(planes)
    }

    /// Puts each plane tangent to the ground at its ball's closest ground point.
    pub(super) fn place(&self, world: &mut PhysicsWorld) {
        let Some(field) = world.colliders.get(self.heightfield) else {
            return;
        };
        let (shape, field_pose) = (field.shared_shape().clone(), *field.position());
        for &(ball, plane, radius) in &self.planes {
            let Some(c) = world.colliders.get(ball).map(|b| b.position().translation) else {
                continue;
            };
            // The plane's point below the centre, and the heightfield's nearest within reach.
            let mut point = Vector::new(c.x, c.y, 0.0);
            let mut distance = c.z;
            let reach = radius + 2.0 * SPECULATIVE_MARGIN;
            if let Some(p) = shape.project_point_with_max_dist(&field_pose, c, false, reach) {
                let d = (c - p.point).length();
                if p.point.z >= 0.0 && d < distance {
                    (point, distance) = (p.point, d);
                }
            }
            let mut normal = if distance > 1e-12 {
                (c - point) / distance
            } else {
                Vector::Z
            };
            if normal.z < 0.0 {
                normal = -normal;
            }
            let n = Vector3::new(normal.x, normal.y, normal.z);
            let turn = nalgebra::UnitQuaternion::rotation_between(&Vector3::z(), &n)
                .unwrap_or_else(nalgebra::UnitQuaternion::identity);
            let pose = nalgebra::Isometry3::from_parts(
                nalgebra::Translation3::new(point.x, point.y, point.z),
                turn,
            );
            if let Some(p) = world.colliders.get_mut(plane) {
                p.set_position(pose.into());
            }
        }
    }
}
