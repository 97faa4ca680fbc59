//! # mobman
//!
//! Co-simulation of wheeled mobile manipulators: a robot arm on a differential-drive platform,
//! loaded from URDF, modelled with the Lagrange–d'Alembert formulation (rolling without slipping
//! as a nonholonomic constraint), and driven by the controllers of the 1997 report "Modeling and
//! Control of Mobile Manipulators".
//!
//! Layers, each importing only those above it in this list:
//! - [`spatial`]: spatial (6D) algebra; [`log`]: logs and their signal schema;
//!   [`diagnostics`]: the wording of user errors (TOML positions, did-you-mean).
//! - [`description`]: URDF → checked description with the roles of a mobile manipulator.
//! - [`model`]: the general rigid-body model and its algorithms (FK, Jacobians, CRBA, RNEA).
//! - [`drivetrain`]: what drives each joint (a scenario's `[actuators]`: gearboxes and the
//!   rotor inertia they reflect onto the joint).
//! - [`nonholonomic`]: the rolling constraint, its basis and the reduced dynamics.
//! - [`report`]: the report's closed-form models, corrected (docs/ERRATA.md).
//! - [`trajectory`]: desired end-effector trajectories with exact derivatives.
//! - [`stability`]: the support polygon, ground reactions and the force-angle tip-over measure.
//! - [`check`]: plausibility checks of a robot description (`mobman check`).
//! - [`sensing`]: what a plant's sensors report to a controller.
//! - [`plant`]: plants that integrate the dynamics, and their registry.
//! - [`controller`]: the report's controllers behind one trait, and their registry.
//! - [`simulation`]: scenario files, the simulation loop, summaries and output files.
//! - [`plot`]: the report's figures from a log.
//! - [`compare`]: cross-validation of runs and multi-run studies.
//! - [`sweep`]: grids of scenario variations run in parallel.
//! - [`reports`]: what `inspect`, `pose` and `dynamics` report of a robot (the command line
//!   prints them, Python returns them).
//! - [`cli`]: the command line.
//!
//! # Example
//!
//! ```
//! use mobman::plant::PlantKind;
//! use mobman::simulation::Scenario;
//!
//! let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/ch4_sim1.toml");
//! let mut scenario = Scenario::load(path)?;
//! scenario.config.simulation.duration = 0.5;
//! let outcome = scenario.run(PlantKind::Rapier, false)?;
//! assert_eq!(outcome.summary.failure, None);
//! assert!(outcome.summary.max_error < 0.05);
//! # Ok::<(), mobman::simulation::ScenarioError>(())
//! ```
#![warn(missing_docs)]
// Errors carry the file, element and fix as strings; they are built once, on a cold path.
#![allow(clippy::result_large_err)]

pub mod check;
pub mod cli;
pub mod compare;
pub mod controller;
pub mod description;
pub mod diagnostics;
pub mod drivetrain;
pub mod log;
pub mod model;
pub mod nonholonomic;
pub mod plant;
pub mod plot;
pub mod report;
pub mod reports;
pub mod safety;
pub mod sensing;
pub mod simulation;
pub mod spatial;
pub mod stability;
pub mod sweep;
pub mod terrain;
pub mod trajectory;
