//! Plants: what a controller drives. [`Analytic`] integrates the Lagrange–d'Alembert reduced
//! dynamics (ideal rolling without slipping).

mod analytic;

pub use analytic::{Analytic, PlantError};
