//! The tyre: its wheel, its state and signals, and Dugoff's force law.

use super::super::{ContactReading, ContactSignals};
use crate::log::{RowSink, SchemaBuilder, SignalId, SignalKind, SlipDirection};
use nalgebra::Vector3;

/// Speed below which the reported slip ratio and angle divide by this speed instead (m/s):
/// they are undefined at standstill. Reporting only; the forces come from the deflections.
pub(super) const REPORTING_SPEED: f64 = 1e-2;

/// Deflections are bounded where their linear force reaches this many μ F_z.
pub(super) const DEFLECTION_LIMIT: f64 = 20.0;

/// One driven wheel of the slip plant.
#[derive(Clone, Debug)]
pub(super) struct TyreWheel {
    /// Coordinate (and body) of the wheel joint.
    pub(super) coordinate: usize,
    /// A frame on the wheel body (for its Jacobian).
    pub(super) frame: usize,
    /// Wheel centre in the wheel body frame.
    pub(super) center_in_body: Vector3<f64>,
    pub(super) radius: f64,
    /// +1 when a positive wheel rate rolls the wheel forward.
    pub(super) forward_sign: f64,
    /// The tyre's law off every friction region that gives its own.
    pub(super) law: TyreLaw,
    /// The law on each friction region of the terrain (`[[terrain.regions]]`) that gives its
    /// own `cx` or `cy`, by the region's index (none: the wheel's own law holds there).
    pub(super) region_laws: Vec<Option<TyreLaw>>,
}

impl TyreWheel {
    /// The law that holds on the friction region `region` (none: off every region).
    pub(super) fn law_on(&self, region: Option<usize>) -> &TyreLaw {
        region
            .and_then(|i| self.region_laws.get(i))
            .and_then(Option::as_ref)
            .unwrap_or(&self.law)
    }

    /// Every law the wheel may meet, each with the region that gives it (none: its own).
    pub(super) fn laws(&self) -> impl Iterator<Item = (Option<usize>, &TyreLaw)> {
        std::iter::once((None, &self.law)).chain(
            self.region_laws
                .iter()
                .enumerate()
                .filter_map(|(i, l)| l.as_ref().map(|l| (Some(i), l))),
        )
    }
}

/// A tyre's linear law on one surface: its slip stiffnesses and the carcass spring and damper
/// that give them over the relaxation length σ (`k = C / σ`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct TyreLaw {
    /// Slip stiffness C, N per unit slip (longitudinal, lateral).
    pub(super) slip_stiffness: [f64; 2],
    /// Carcass stiffness k = C/σ, N/m (longitudinal, lateral).
    pub(super) stiffness: [f64; 2],
    /// Carcass damping c = 2 ζ √(k m/2), N s/m (longitudinal, lateral).
    pub(super) damping: [f64; 2],
}

impl TyreLaw {
    /// The law of slip stiffnesses `slip_stiffness` over the relaxation length `sigma`, its
    /// carcass damped at the ratio `damping_ratio` against the mass `half_mass`.
    pub(super) fn new(
        slip_stiffness: [f64; 2],
        sigma: f64,
        damping_ratio: f64,
        half_mass: f64,
    ) -> Self {
        let stiffness = slip_stiffness.map(|c| c / sigma);
        let damping = stiffness.map(|k| 2.0 * damping_ratio * (k * half_mass).sqrt());
        Self {
            slip_stiffness,
            stiffness,
            damping,
        }
    }
}

/// What the tyre model gives for one wheel at one state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TyreState {
    /// Normal load, N.
    pub load: f64,
    /// Slip velocity of the contact point along the wheel's heading and along its axle, m/s.
    pub slip_velocity: [f64; 2],
    /// Slip ratio κ = (r ω − V_x) / max(|V_x|, r |ω|, 1 cm/s).
    pub slip_ratio: f64,
    /// Slip angle atan(V_y / max(|V_x|, 1 cm/s)), rad.
    pub slip_angle: f64,
    /// Tyre force along the heading and along the axle, N.
    pub force: [f64; 2],
    /// Whether part of the patch slides (Dugoff's λ < 1).
    pub sliding: bool,
    /// Rate of the deflection state (longitudinal, lateral), m/s.
    pub(super) deflection_rate: [f64; 2],
    /// Power of the tyre force on the contact point, F · v_c, W.
    pub(super) power: f64,
}

/// The handles of a tyre's signals: the contact signals of every contact plant, then its slip
/// ratio and angle and its force components.
#[derive(Clone, Copy, Debug)]
pub(super) struct TyreSignals {
    pub(super) contact: ContactSignals,
    pub(super) slip_ratio: SignalId,
    pub(super) slip_angle: SignalId,
    pub(super) force_longitudinal: SignalId,
    pub(super) force_lateral: SignalId,
}

impl TyreSignals {
    pub(super) fn declare(schema: &mut SchemaBuilder, wheel: &str) -> Self {
        let w = || wheel.to_string();
        Self {
            contact: ContactSignals::declare(schema, wheel),
            slip_ratio: schema.declare(
                format!("slip_ratio_{wheel}"),
                "1",
                SignalKind::WheelSlipRatio { wheel: w() },
            ),
            slip_angle: schema.declare(
                format!("slip_angle_{wheel}"),
                "rad",
                SignalKind::WheelSlipAngle { wheel: w() },
            ),
            force_longitudinal: schema.declare(
                format!("force_long_{wheel}"),
                "N",
                SignalKind::TyreForce {
                    wheel: w(),
                    direction: SlipDirection::Longitudinal,
                },
            ),
            force_lateral: schema.declare(
                format!("force_lat_{wheel}"),
                "N",
                SignalKind::TyreForce {
                    wheel: w(),
                    direction: SlipDirection::Lateral,
                },
            ),
        }
    }

    pub(super) fn write(&self, row: &mut RowSink, t: &TyreState) {
        self.contact.write(
            row,
            &ContactReading {
                load: t.load,
                slip_longitudinal: t.slip_velocity[0],
                slip_lateral: t.slip_velocity[1],
                sliding: t.sliding,
            },
        );
        row.write(self.slip_ratio, t.slip_ratio);
        row.write(self.slip_angle, t.slip_angle);
        row.write(self.force_longitudinal, t.force[0]);
        row.write(self.force_lateral, t.force[1]);
    }
}

/// Dugoff's force from the linear force `F_lin = (C_x κ, −C_y tan α)` of the transient slip:
/// `F_0 = F_lin / (1 + κ)`, `λ = μ F_z / (2 |F_0|)`, `F = f(λ) F_0`. Returns the force and λ.
pub fn dugoff(linear: [f64; 2], cx: f64, mu: f64, load: f64) -> ([f64; 2], f64) {
    let kappa = linear[0] / cx;
    // κ ≥ −1 for a real slip ratio; a transient overshoot keeps the direction of F_0, and as
    // 1 + κ → 0 the force tends to μ F_z in that direction whatever the denominator.
    let denominator = (1.0 + kappa).max(1e-3);
    let f0 = [linear[0] / denominator, linear[1] / denominator];
    let magnitude = (f0[0] * f0[0] + f0[1] * f0[1]).sqrt();
    if magnitude == 0.0 {
        return ([0.0, 0.0], f64::INFINITY);
    }
    let lambda = mu * load.max(0.0) / (2.0 * magnitude);
    let scale = if lambda < 1.0 {
        lambda * (2.0 - lambda)
    } else {
        1.0
    };
    ([f0[0] * scale, f0[1] * scale], lambda)
}
