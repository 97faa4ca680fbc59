//! # mobman
//!
//! Co-simulation of wheeled mobile manipulators: a robot arm on a differential-drive platform,
//! loaded from URDF, modelled with the Lagrange–d'Alembert formulation (rolling without slipping
//! as a nonholonomic constraint), and driven by the controllers of the 1997 report "Modeling and
//! Control of Mobile Manipulators".
//!
//! - [`description`]: URDF → checked description with the roles of a mobile manipulator.
//! - [`model`]: the general rigid-body model and its algorithms (FK, Jacobians, CRBA, RNEA).
//! - [`nonholonomic`]: the rolling constraint, its basis and the reduced dynamics.
//! - [`plant`]: plants that integrate the dynamics.
//! - [`report`]: the report's closed-form models, corrected (ERRATA.md).
//! - [`trajectory`]: desired end-effector trajectories with exact derivatives.
//! - [`controller`]: the report's controllers behind one trait.
//! - [`simulation`]: scenario files, the simulation loop, logs and summaries.
//! - [`plot`]: the report's figures from a log.
//! - [`compare`]: cross-validation of two runs.
#![warn(missing_docs)]
// Errors carry the file, element and fix as strings; they are built once, on a cold path.
#![allow(clippy::result_large_err)]

pub mod cli;
pub mod compare;
pub mod controller;
pub mod description;
pub mod model;
pub mod nonholonomic;
pub mod plant;
pub mod plot;
pub mod report;
pub mod simulation;
pub mod trajectory;
