//! The report's closed-form models, corrected as in `docs/ERRATA.md`, used to cross-check the general
//! model on the report's robots.

pub mod chapter3;
pub mod chapter4;
