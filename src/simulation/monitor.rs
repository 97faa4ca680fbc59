//! The model monitor: every control step, whether the plant's own model still holds.
//!
//! The loop asks the plant for its ground reaction ([`Plant::ground_reaction_into`]) and turns
//! it into the stability signals ([`crate::stability`]: the force-angle margin and angle, the
//! critical edge, the centre of pressure and its margin, the platform's roll and pitch, each
//! support's load), then checks four assumptions every plant makes:
//!
//! - **Tip-over** ([`RunFailure::TippedOver`]) and **lift-off** ([`RunFailure::SupportLiftOff`]).
//!   The analytic and slip plants hold the platform on the ground plane: where no pushing
//!   supports can give the ground's wrench (the centre of pressure leaves the support polygon;
//!   the force-angle measure crosses zero) the supports off the critical edge lift off, and the
//!   platform's turn about the edge is integrated from the moment the ground cannot give
//!   (`Monitor::pivot_step`, the robot a point mass at its centre of mass: it errs towards
//!   tipping); it tips over when the turn brings the centre of mass over the edge (at once when
//!   it is already past it), and a turn that comes back to zero was a lift-off. Rapier's
//!   contacts are unilateral: the supports off the critical edge lift off when they have lost
//!   contact and the platform has turned about that edge by more than [`TIP_ANGLE`] since it
//!   last stood on every support, for [`TIP_TIME`]; it tips over when, so lifted, its centre of
//!   mass has passed the edge. A lift-off is recorded (`model_violations`), never the end of a
//!   run. On the test robot that tips
//!   quasi-statically (`tests/model_violations.rs`) the caster unloads within a millisecond of
//!   the analytic plant's crossing, and the slow turn passes the angle about 0.08 s later.
//! - **Wheel lift-off** ([`RunFailure::WheelLiftOff`]): a driven wheel's load is zero. In the
//!   analytic plant the rolling constraint cannot hold there; in the slip plant the tyre force
//!   vanishes with it; in Rapier the wheel lost contact for at least [`LIFT_OFF_TIME`], once
//!   the robot has settled on its supports: every support loaded at once, then the contacts'
//!   settle time (the plant's, as the summary's margins; without such a moment, from
//!   [`UNSETTLED_AFTER`] settle times on). A robot published with a caster above the wheels'
//!   plane drops onto it and can hop on its wheels for a few milliseconds as it lands.
//! - **Joint limits** ([`RunFailure::JointLimit`]): a joint past its URDF position limit by
//!   more than [`JOINT_LIMIT_TOLERANCE`]. The analytic and slip plants do not enforce limits
//!   and stop at the crossing; Rapier holds the joint at its limit and goes on (with
//!   `[rapier] joint_limits = false` it passes the limit and stops at the same crossing).
//! - **Ground contact** ([`RunFailure::GroundContact`]): a collision shape of a link the arm
//!   moves is deeper than [`GROUND_CONTACT_DEPTH`] below the ground plane (its surface sampled as
//!   `mobman check` does), in the analytic and slip plants, which have no contact there. In
//!   Rapier the links collide with the ground: the floor stops the arm.
//!
//! `[simulation] on_model_violation = "stop"` (the default) ends the run at the first violation
//! with it as the run's failure; `"warn"` records the first violation of each kind and subject
//! in the summary's `model_violations` and goes on (the numbers after it are outside the
//! plant's model).

use super::failure::{FailureKind, LiftEvidence, RunFailure, TipEvidence};
use crate::description::Description;
use crate::log::{Axis, RowSink, SchemaBuilder, SignalId, SignalKind};
use crate::model::{forward_kinematics, Data, Model, FIRST_JOINT, PLATFORM_BODY};
use crate::plant::{GroundReaction, Plant, Sensed};
use crate::stability::{tilt_about, Assessor, Stability};
use nalgebra::{DVector, Vector3};
use serde::{Deserialize, Serialize};

/// Rotation of Rapier's platform about the critical edge, from its tilt when it last stood on
/// every support (the contacts' compliance tilts a resting platform by about 1e-4 rad), past
/// which, with the supports off the edge unloaded, the robot counts as tipping, rad (0.017°).
pub const TIP_ANGLE: f64 = 3e-4;
/// How long Rapier's robot must keep tipping (off-edge supports unloaded, turned past
/// [`TIP_ANGLE`]) to count as tipped over, s: a robot settling onto its contacts, or landing on
/// a caster, unloads its other supports for a few milliseconds.
pub const TIP_TIME: f64 = 0.01;
/// How long a contact plant's wheel must carry no load to count as lifted, s.
pub const LIFT_OFF_TIME: f64 = 0.01;
/// After how many settle times a contact plant's wheel lift-off is judged even if the robot
/// never stood on all its supports at once.
pub const UNSETTLED_AFTER: f64 = 10.0;
/// How far a joint may pass its URDF limit before it counts, rad or m.
pub const JOINT_LIMIT_TOLERANCE: f64 = 1e-3;
/// How deep below the ground a link's collision geometry may go before it counts, m.
pub const GROUND_CONTACT_DEPTH: f64 = 1e-3;

/// What a model violation does to the run (`[simulation] on_model_violation`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OnModelViolation {
    /// End the run with the violation as its failure.
    #[default]
    Stop,
    /// Record the first violation of each kind and subject, and go on.
    Warn,
}

/// The collision geometry of the links the arm moves, for the ground-contact check: per link,
/// its model frame and its collision surface points in that frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LinkGeometry {
    links: Vec<(String, usize, Vec<Vector3<f64>>)>,
}

impl LinkGeometry {
    /// The links of `description` on bodies that move against the platform (not the platform,
    /// its rigidly attached links and casters, nor the wheels), with their collision surfaces.
    pub fn of(description: &Description, model: &Model) -> Self {
        let wheel_bodies: Vec<usize> = model.wheels.iter().map(|w| w.coordinate).collect();
        let mut links = Vec::new();
        for link in &description.links {
            let Some(frame) = model.frame_index(&link.name) else {
                continue;
            };
            let body = model.frames[frame].body;
            if body <= PLATFORM_BODY || wheel_bodies.contains(&body) {
                continue;
            }
            let placement = model.frames[frame].placement;
            let points: Vec<Vector3<f64>> = link
                .collisions
                .iter()
                .flat_map(|c| {
                    let pose = placement.compose(&c.origin);
                    c.shape
                        .surface_points()
                        .into_iter()
                        .map(move |p| pose.transform_point(&p))
                })
                .collect();
            if !points.is_empty() {
                links.push((link.name.clone(), body, points));
            }
        }
        Self { links }
    }
}

/// What the monitor watches and how it reacts.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MonitorConfig {
    /// Stop or warn.
    pub on_violation: OnModelViolation,
    /// The ground (a scenario's `[terrain]`; none: no terrain checks). The no-slip plant's
    /// traction is checked against its friction map (where the friction the rolling constraint
    /// needs passes the local `μ N`, the plant's model stops holding), and the planar plants'
    /// supports against its obstacles and heightfield (where one meets raised ground, their
    /// plane stops being the ground).
    pub terrain: Option<std::sync::Arc<crate::terrain::Terrain>>,
    /// The links checked against the ground (none: no ground-contact check).
    pub links: LinkGeometry,
}

/// The monitor's log signals.
struct MonitorSignals {
    margin: SignalId,
    angle: SignalId,
    edge: [SignalId; 2],
    pressure: [SignalId; 2],
    pressure_margin: SignalId,
    roll: SignalId,
    pitch: SignalId,
    loads: Vec<SignalId>,
}

/// The model monitor of one run (see the module's notes).
pub struct Monitor {
    config: MonitorConfig,
    /// The plant's name, for the failures it reports.
    plant: String,
    supports: Vec<String>,
    wheels: usize,
    reaction: GroundReaction,
    assessor: Assessor,
    signals: Option<MonitorSignals>,
    /// The last assessment (none before the plant reported a reaction, or without a polygon).
    stability: Option<Stability>,
    /// The monitored joints: coordinate, name, lower and upper limit.
    joints: Vec<(usize, String, f64, f64)>,
    data: Data,
    model: Model,
    /// Since when each wheel has been unloaded (contact plants).
    unloaded_since: Vec<Option<f64>>,
    /// When a contact plant's robot first stood on all its supports at once, and how long its
    /// contacts then take to settle, s.
    supported_since: Option<f64>,
    settle_time: f64,
    /// The platform's z axis when it last stood on every support (the tilt of its contacts'
    /// compliance), and since when it has been tipping (contact plants).
    rest_up: Option<Vector3<f64>>,
    tipping_since: Option<f64>,
    /// The planar plants' pivot about an edge, while one lasts, and the last checked time.
    pivot: Option<Pivot>,
    last_t: Option<f64>,
    /// Whether the plant's links meet the ground (Rapier): no ground-contact check then.
    links_meet_the_ground: bool,
    /// Whether the plant holds its wheels by a rolling constraint (the analytic plant): its
    /// traction is then checked against the terrain's friction map.
    rolls: bool,
    /// Whether the plant has the terrain as geometry (Rapier): else its supports are checked
    /// against the terrain's raised ground.
    models_terrain: bool,
    /// Each support's radius along the ground (the wheels', zero for the casters).
    support_radii: Vec<f64>,
    /// Violations recorded in warn mode.
    pub violations: Vec<RunFailure>,
}

impl Monitor {
    /// What a violation does to the run.
    pub fn on_violation(&self) -> OnModelViolation {
        self.config.on_violation
    }

    /// The supports' names (the wheels, then the casters and declared supports), in the order
    /// the tip edge's signals index.
    pub fn supports(&self) -> &[String] {
        &self.supports
    }

    /// The monitor of `plant` with `config`, its contacts settling in `settle_time` s (0 for
    /// the planar plants).
    pub fn new(plant: &dyn Plant, config: MonitorConfig, settle_time: f64) -> Self {
        let model = plant.model().clone();
        let supports = plant.supports().map_or_else(Vec::new, |s| s.names.clone());
        let wheel_coordinates: Vec<usize> = model.wheels.iter().map(|w| w.coordinate).collect();
        let joints = (FIRST_JOINT..model.nv())
            .filter(|i| !wheel_coordinates.contains(i))
            .filter_map(|i| {
                let (lower, upper) = model.position_limits[i];
                (lower.is_finite() || upper.is_finite())
                    .then(|| (i, model.coordinate_names[i].clone(), lower, upper))
            })
            .collect();
        let support_radii = (0..supports.len())
            .map(|k| model.wheels.get(k).map_or(0.0, |w| w.radius))
            .collect();
        Self {
            config,
            plant: plant.name().to_string(),
            wheels: supports.len().min(2),
            unloaded_since: vec![None; supports.len().min(2)],
            supported_since: None,
            settle_time,
            rest_up: None,
            tipping_since: None,
            pivot: None,
            last_t: None,
            supports,
            reaction: GroundReaction::default(),
            assessor: Assessor::default(),
            signals: None,
            stability: None,
            joints,
            data: Data::new(&model),
            model,
            links_meet_the_ground: plant.links_meet_the_ground(),
            rolls: plant.rolls_without_slipping(),
            models_terrain: plant.models_terrain(),
            support_radii,
            violations: Vec::new(),
        }
    }

    /// Declares the stability signals (when the plant reports supports that span a polygon).
    pub fn declare(&mut self, schema: &mut SchemaBuilder, plant: &dyn Plant) {
        let Some(supports) = plant.supports() else {
            return;
        };
        if crate::stability::convex_hull(&supports.points).len() < 3 {
            return;
        }
        let names = self.supports.clone();
        let edge = |end: usize, schema: &mut SchemaBuilder| {
            schema.declare(
                format!("tip_edge_{}", ["from", "to"][end]),
                "1",
                SignalKind::TipEdge {
                    end,
                    supports: names.clone(),
                },
            )
        };
        self.signals = Some(MonitorSignals {
            margin: schema.declare("stability_margin", "N m", SignalKind::StabilityMargin),
            angle: schema.declare("stability_angle", "rad", SignalKind::StabilityAngle),
            edge: [edge(0, schema), edge(1, schema)],
            pressure: [Axis::X, Axis::Y].map(|axis| {
                schema.declare(
                    format!("cop_{}", axis.name()),
                    "m",
                    SignalKind::CenterOfPressure { axis },
                )
            }),
            pressure_margin: schema.declare("cop_margin", "m", SignalKind::PressureMargin),
            roll: schema.declare("base_roll", "rad", SignalKind::BaseTilt { roll: true }),
            pitch: schema.declare("base_pitch", "rad", SignalKind::BaseTilt { roll: false }),
            loads: self
                .supports
                .iter()
                .map(|s| {
                    schema.declare(
                        format!("support_load_{s}"),
                        "N",
                        SignalKind::SupportLoad { support: s.clone() },
                    )
                })
                .collect(),
        });
    }

    /// Reads the plant's ground reaction (after its torques for the next step are set) and
    /// assesses it.
    pub fn observe(&mut self, plant: &mut dyn Plant) {
        self.stability = if self.signals.is_some() && plant.ground_reaction_into(&mut self.reaction)
        {
            let r = &self.reaction;
            if self.rest_up.is_none() || (r.contact && r.loads.iter().all(|f| *f > 0.0)) {
                self.rest_up = Some(r.up);
            }
            self.assessor.assess(&self.reaction)
        } else {
            None
        };
    }

    /// Writes the stability signals of the last observation into `row` (NaN where the plant
    /// reported no reaction: Rapier before its first step).
    pub fn write(&self, row: &mut RowSink) {
        let Some(signals) = &self.signals else {
            return;
        };
        let unknown = f64::NAN;
        let s = self.stability.unwrap_or(Stability {
            margin: unknown,
            angle: unknown,
            edge: [usize::MAX; 2],
            center_of_pressure: [unknown; 2],
            pressure_margin: unknown,
        });
        row.write(signals.margin, s.margin);
        row.write(signals.angle, s.angle);
        for (id, index) in signals.edge.iter().zip(s.edge) {
            row.write(
                *id,
                if index == usize::MAX {
                    unknown
                } else {
                    index as f64
                },
            );
        }
        for (id, value) in signals.pressure.iter().zip(s.center_of_pressure) {
            row.write(*id, value);
        }
        row.write(signals.pressure_margin, s.pressure_margin);
        let known = self.stability.is_some();
        row.write(
            signals.roll,
            if known { self.reaction.roll } else { unknown },
        );
        row.write(
            signals.pitch,
            if known { self.reaction.pitch } else { unknown },
        );
        for (k, id) in signals.loads.iter().enumerate() {
            let load = if known {
                self.reaction.loads.get(k).copied().unwrap_or(unknown)
            } else {
                unknown
            };
            row.write(*id, load);
        }
    }

    /// The model violations at the sensed state `sensed` (after [`Monitor::observe`]): the first
    /// one found in stop mode; in warn mode each new one is recorded and `None` returned.
    pub fn check(&mut self, sensed: &Sensed) -> Option<RunFailure> {
        let t = sensed.time;
        let mut found = Vec::new();
        if let Some(v) = self.tipped_over(t, &sensed.q) {
            found.push(v);
        }
        found.extend(self.lifted_wheels(t));
        found.extend(self.joint_limits(t, &sensed.q));
        found.extend(self.ground_contact(t, &sensed.q));
        found.extend(self.traction(t));
        found.extend(self.uneven_ground(t, &sensed.q));
        match self.config.on_violation {
            OnModelViolation::Stop => found.into_iter().next(),
            // Each check builds only what warn mode has not recorded yet
            // (`Monitor::already_warned`).
            OnModelViolation::Warn => {
                self.violations.extend(found);
                None
            }
        }
    }

    fn tipped_over(&mut self, t: f64, q: &DVector<f64>) -> Option<RunFailure> {
        let s = self.stability?;
        let r = &self.reaction;
        let (inside, critical) = over_the_edge(r, s.edge);
        let evidence = if r.contact {
            let axis = (r.points[s.edge[1]] - r.points[s.edge[0]]).normalize();
            let rest = self.rest_up.unwrap_or_else(Vector3::z);
            let tilt = tilt_about(&axis, &r.up) - tilt_about(&axis, &rest);
            let off_edge_unloaded = r
                .loads
                .iter()
                .enumerate()
                .filter(|(k, _)| !s.edge.contains(k))
                .all(|(_, f)| *f <= 0.0);
            if !(off_edge_unloaded && tilt > TIP_ANGLE) {
                self.tipping_since = None;
                return None;
            }
            let since = *self.tipping_since.get_or_insert(t);
            if t - since < TIP_TIME - 1e-12 {
                return None;
            }
            // Lifted and turning, but over the edge only once the centre of mass has passed it
            // (measured: the contact plant's platform is where it is).
            if inside > 0.0 {
                self.record_lift_off(t, s.edge, inside);
                return None;
            }
            TipEvidence::LostContact { tilt, since }
        } else {
            let dt = (t - self.last_t.unwrap_or(t)).max(0.0);
            self.last_t = Some(t);
            self.pivot_step(t, dt, (&s, q), inside, critical)?
        };
        if self.already_warned(FailureKind::TippedOver, |f| {
            matches!(f, RunFailure::TippedOver { edge, .. }
                if edge[0] == self.supports[s.edge[0]] && edge[1] == self.supports[s.edge[1]])
        }) {
            return None;
        }
        Some(RunFailure::TippedOver {
            t,
            edge: [
                self.supports[s.edge[0]].clone(),
                self.supports[s.edge[1]].clone(),
            ],
            margin: s.margin,
            angle: s.angle,
            evidence,
        })
    }

    /// The planar plants' pivot about the critical edge: it starts where a support would have
    /// to pull, its turn `φ` integrated over `dt` from the moment about the edge the ground
    /// cannot give, `I_e φ'' = −m_e` (`m_e` the required ground moment about the edge,
    /// negative when the supports off it would pull; `I_e` the robot's moment of inertia about
    /// the edge, its joints locked: `m (d² + h²)` of its centre of mass, `d` inside the edge
    /// and `h` above it, plus its own rotational inertia along the edge), while `φ > 0`. It
    /// tips over when `φ` reaches `atan2(d, h)`, where the centre of mass is over the edge (at
    /// once when it is already past it), and lands when `φ` comes back to 0: a lift-off.
    fn pivot_step(
        &mut self,
        t: f64,
        dt: f64,
        (s, q): (&Stability, &DVector<f64>),
        inside: f64,
        critical: f64,
    ) -> Option<TipEvidence> {
        if self.pivot.is_none() {
            if !self.reaction.infeasible {
                return None;
            }
            if critical <= 0.0 {
                return Some(TipEvidence::SupportWouldPull);
            }
            self.pivot = Some(Pivot {
                edge: s.edge,
                angle: 0.0,
                rate: 0.0,
                since: t,
                critical,
            });
            self.record_lift_off(t, s.edge, inside);
        }
        let r = &self.reaction;
        let p = self.pivot.as_mut()?;
        let (a, b) = (r.points[p.edge[0]], r.points[p.edge[1]]);
        let axis = (b - a).normalize();
        let arm = r.center_of_mass - a;
        let moment = axis.dot(&(r.moment + arm.cross(&r.force)));
        crate::model::forward_kinematics(&self.model, &mut self.data, q);
        let inertia = crate::model::inertia_about_line(&self.model, &self.data.world, &a, &axis);
        // A support would pull: the ground's moment about the edge is short by −m_e; with the
        // supports off the edge pushing again the moment pulls the platform back down.
        let acceleration = if inertia > 0.0 {
            -moment / inertia
        } else {
            0.0
        };
        p.rate += acceleration * dt;
        p.angle += p.rate * dt;
        if p.angle >= p.critical {
            let evidence = TipEvidence::Pivoted {
                angle: p.angle,
                critical: p.critical,
                since: p.since,
            };
            return Some(evidence);
        }
        if p.angle <= 0.0 && t > p.since {
            self.pivot = None;
        }
        None
    }

    /// Records that the supports off `edge` lifted at `t` (once per edge): a model violation
    /// that never stops the run.
    fn record_lift_off(&mut self, t: f64, edge: [usize; 2], inside: f64) {
        let names = [
            self.supports[edge[0]].clone(),
            self.supports[edge[1]].clone(),
        ];
        let known = self
            .violations
            .iter()
            .any(|v| matches!(v, RunFailure::SupportLiftOff { edge: e, .. } if *e == names));
        if known {
            return;
        }
        let supports = (0..self.supports.len())
            .filter(|k| !edge.contains(k))
            .map(|k| self.supports[k].clone())
            .collect();
        self.violations.push(RunFailure::SupportLiftOff {
            t,
            supports,
            edge: names,
            inside,
        });
    }

    /// Whether warn mode already recorded a violation of this kind that `same` matches (so it
    /// is not built again: a step allocates nothing while a violation lasts).
    fn already_warned(&self, kind: FailureKind, same: impl Fn(&RunFailure) -> bool) -> bool {
        self.config.on_violation == OnModelViolation::Warn
            && self.violations.iter().any(|v| v.kind() == kind && same(v))
    }

    /// The no-slip plant's traction: each wheel's rolling force within the local `μ N` of its
    /// load (μ from the terrain's friction map at its contact), and the ground's tangential
    /// force on the robot within the lowest such `μ` of its normal force (a necessary
    /// condition: the split of the lateral force between the wheels is not known to a rigid
    /// constraint; the casters carry none).
    fn traction(&self, t: f64) -> Option<RunFailure> {
        let terrain = self.config.terrain.as_ref().filter(|_| self.rolls)?;
        self.stability?;
        let r = &self.reaction;
        let mut lowest = f64::INFINITY;
        let mut wheel = None;
        for (k, (f, n)) in r.wheel_traction.iter().zip(&r.loads).enumerate() {
            let (mu, _) = terrain.mu_at(r.points[k].xy());
            lowest = lowest.min(mu);
            let available = mu * n.max(0.0);
            if wheel.is_none() && f.abs() > available * (1.0 + 1e-9) + 1e-12 {
                wheel = Some((f.abs(), available, mu));
            }
        }
        if !lowest.is_finite() {
            lowest = terrain.default_mu;
        }
        let total = (r.force.xy().norm(), lowest * r.force.z.max(0.0), lowest);
        let (needed, available, mu) = match wheel {
            Some(w) => w,
            None if total.0 > total.1 * (1.0 + 1e-9) => total,
            None => return None,
        };
        if self.already_warned(FailureKind::TractionLost, |_| true) {
            return None;
        }
        Some(RunFailure::TractionLost {
            t,
            needed,
            available,
            mu,
            plant: self.plant.clone(),
        })
    }

    /// The planar plants' supports on the terrain: the first support whose wheel rim (or caster
    /// point) meets ground raised above the plane by more than the terrain's tolerance.
    fn uneven_ground(&self, t: f64, q: &DVector<f64>) -> Option<RunFailure> {
        let terrain = self
            .config
            .terrain
            .as_ref()
            .filter(|_| !self.models_terrain)?;
        if !terrain.config.has_geometry() || self.reaction.points.len() != self.supports.len() {
            return None;
        }
        let (sin, cos) = q[PLATFORM_BODY].sin_cos();
        let forward = nalgebra::Vector2::new(cos, sin);
        let (k, raised) = self.reaction.points.iter().enumerate().find_map(|(k, p)| {
            terrain
                .support_meets(p.xy(), forward, self.support_radii[k])
                .map(|raised| (k, raised))
        })?;
        if self.already_warned(FailureKind::UnevenGround, |_| true) {
            return None;
        }
        Some(RunFailure::UnevenGround {
            t,
            support: self.supports[k].clone(),
            height: raised.height,
            overlap: raised.overlap,
            at: [raised.at.x, raised.at.y],
            plant: self.plant.clone(),
        })
    }

    fn lifted_wheels(&mut self, t: f64) -> Vec<RunFailure> {
        let mut out = Vec::new();
        if self.stability.is_none() {
            return out;
        }
        if self.reaction.contact {
            let loads = &self.reaction.loads;
            if self.supported_since.is_none() && !loads.is_empty() && loads.iter().all(|f| *f > 0.0)
            {
                self.supported_since = Some(t);
            }
            let settle = self.settle_time;
            let settled = match self.supported_since {
                Some(since) => t >= since + settle,
                None => t >= UNSETTLED_AFTER * settle,
            };
            if !settled {
                self.unloaded_since.fill(None);
                return out;
            }
        }
        for k in 0..self.wheels {
            let unloaded = self.reaction.loads.get(k).is_some_and(|f| *f <= 0.0);
            if !unloaded {
                self.unloaded_since[k] = None;
                continue;
            }
            let since = *self.unloaded_since[k].get_or_insert(t);
            let lasting = !self.reaction.contact || t - since >= LIFT_OFF_TIME - 1e-12;
            let wheel = &self.supports[k];
            let known = self.already_warned(
                FailureKind::WheelLiftOff,
                |f| matches!(f, RunFailure::WheelLiftOff { wheel: w, .. } if w == wheel),
            );
            if lasting && !known {
                let evidence = if self.reaction.contact {
                    LiftEvidence::NoContact { since }
                } else {
                    LiftEvidence::NoLoad
                };
                out.push(RunFailure::WheelLiftOff {
                    t,
                    wheel: self.supports[k].clone(),
                    evidence,
                });
            }
        }
        out
    }

    fn joint_limits(&self, t: f64, q: &DVector<f64>) -> Vec<RunFailure> {
        self.joints
            .iter()
            .filter_map(|(i, name, lower, upper)| {
                let value = q[*i];
                let limit = if value < lower - JOINT_LIMIT_TOLERANCE {
                    *lower
                } else if value > upper + JOINT_LIMIT_TOLERANCE {
                    *upper
                } else {
                    return None;
                };
                let known = self.already_warned(
                    FailureKind::JointLimit,
                    |f| matches!(f, RunFailure::JointLimit { joint, .. } if joint == name),
                );
                if known {
                    return None;
                }
                Some(RunFailure::JointLimit {
                    t,
                    joint: name.clone(),
                    value,
                    limit,
                    tolerance: JOINT_LIMIT_TOLERANCE,
                    unit: super::failure::PositionUnit::of(self.model.units(*i).position),
                    plant: self.plant.clone(),
                })
            })
            .collect()
    }

    fn ground_contact(&mut self, t: f64, q: &DVector<f64>) -> Vec<RunFailure> {
        if self.config.links.links.is_empty() || self.links_meet_the_ground {
            return Vec::new();
        }
        forward_kinematics(&self.model, &mut self.data, q);
        let mut out = Vec::new();
        for (name, body, points) in &self.config.links.links {
            // The model's world frame has the ground at z = 0.
            let pose = self.data.world[*body];
            let lowest = points
                .iter()
                .map(|p| pose.transform_point(p).z)
                .fold(f64::INFINITY, f64::min);
            let depth = -lowest;
            let known = self.already_warned(
                FailureKind::GroundContact,
                |f| matches!(f, RunFailure::GroundContact { link, .. } if link == name),
            );
            if depth > GROUND_CONTACT_DEPTH && !known {
                out.push(RunFailure::GroundContact {
                    t,
                    link: name.clone(),
                    depth,
                });
            }
        }
        out
    }
}

/// A planar plant's platform turning about an edge of its support polygon (see
/// `Monitor::pivot_step`).
#[derive(Clone, Copy, Debug)]
struct Pivot {
    edge: [usize; 2],
    /// The turn `φ`, rad, and its rate, rad/s.
    angle: f64,
    rate: f64,
    since: f64,
    /// The turn at which the centre of mass is over the edge, rad.
    critical: f64,
}

/// How far the centre of mass is inside the edge `edge` of the reaction's supports,
/// horizontally (m; negative: past it), and the turn about the edge that brings it over the
/// edge, `atan2(d, h)` (rad; 0 or less: already over it).
fn over_the_edge(r: &GroundReaction, edge: [usize; 2]) -> (f64, f64) {
    let (a, b) = (r.points[edge[0]], r.points[edge[1]]);
    let axis = (b - a).try_normalize(1e-12).unwrap_or_else(Vector3::x);
    let arm = r.center_of_mass - a;
    let inward = Vector3::z().cross(&axis);
    let inside = inward.dot(&arm);
    (inside, inside.atan2(arm.z.max(1e-9)))
}
