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
/// `mu`; returns their handles.
pub(super) fn insert_terrain(
    world: &mut PhysicsWorld,
    terrain: &Terrain,
    mu: f64,
    hooks: ActiveHooks,
) -> Vec<ColliderHandle> {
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
        handles.push(world.insert_collider(builder, None));
    }
    handles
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
    /// The ground's colliders: the half-space, then the terrain's.
    pub(super) ground: Vec<ColliderHandle>,
    /// The μ off every region.
    pub(super) own: f64,
    /// Whether μ comes from the friction map (it has regions).
    pub(super) map: bool,
    /// Whether the ground is uneven (obstacles, a heightfield): far speculative contacts go.
    pub(super) uneven: bool,
}

impl TerrainHook {
    /// The hook the terrain needs, with the colliders it watches; none for a terrain that is
    /// one plane of one μ (no hook: the step is as without a terrain).
    pub(super) fn of(
        terrain: &Arc<Terrain>,
        ground: Vec<ColliderHandle>,
        own: f64,
    ) -> Option<Self> {
        let (map, uneven) = (terrain.has_regions(), terrain.config.has_geometry());
        (map || uneven).then(|| Self {
            terrain: terrain.clone(),
            ground,
            own,
            map,
            uneven,
        })
    }
}

impl PhysicsHooks for TerrainHook {
    fn modify_solver_contacts(&self, context: &mut ContactModificationContext) {
        let first_is_ground = self.ground.contains(&context.collider1);
        let other = if first_is_ground {
            context.collider2
        } else if self.ground.contains(&context.collider2) {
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
