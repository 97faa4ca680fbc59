//! A run's manifest (docs/reproducibility.md): what produced it, recorded in every scenario
//! run's `summary.json`, so that `mobman rerun DIR` can run it again and say whether the log is
//! the same, bit for bit.
//!
//! It holds mobman's version and the git commit it was built from (`build.rs`), the build
//! profile and target, the SHA-256 of the scenario file as read from disk and of the robot's
//! URDF text as loaded (a `.xacro` expanded), the overrides and roles given from outside the
//! file, every seed the run draws from and the plant. The same manifest on the same machine
//! gives the same log: the plants are deterministic (`tests/determinism.rs`).

use crate::description::RoleOverrides;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// mobman's version.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
/// The git commit mobman was built from ("unknown" outside a checkout; `MOBMAN_GIT_COMMIT`
/// sets it for a build from an archive).
pub const GIT_COMMIT: &str = env!("MOBMAN_GIT_COMMIT");
/// Cargo's profile of the build ("release", "debug").
pub const BUILD_PROFILE: &str = env!("MOBMAN_BUILD_PROFILE");
/// The target triple of the build.
pub const TARGET: &str = env!("MOBMAN_TARGET");

/// Where a scenario came from: its file as read, and what was set from outside it.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ScenarioOrigin {
    /// The scenario file, absolute where it resolves.
    pub file: PathBuf,
    /// SHA-256 of its bytes as read (before any override).
    pub sha256: String,
    /// The keys set from outside the file (`--set`, Python's overrides), as `key=value` with
    /// TOML values, in the order given.
    pub overrides: Vec<String>,
    /// Roles named from outside the file (the command line's `--end-effector` and others).
    pub roles: RoleOverrides,
}

/// What produced a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// mobman's version.
    pub mobman_version: String,
    /// The git commit it was built from.
    pub git_commit: String,
    /// Cargo's build profile.
    pub build_profile: String,
    /// The target triple it was built for.
    pub platform: String,
    /// The scenario file and what was set from outside it (none: a scenario made in code).
    pub scenario: Option<ScenarioOrigin>,
    /// SHA-256 of the robot's URDF text as loaded (the run folder's `robot.urdf`).
    pub robot_sha256: String,
    /// Every seed the run draws from, by what draws it (`sensors`: the noise of `[sensors]`;
    /// `terrain`: a generated heightfield). Empty: nothing in the run is random.
    pub seeds: BTreeMap<String, u64>,
    /// The plant.
    pub plant: crate::plant::PlantKind,
}

impl Manifest {
    /// This build's facts with the run's scenario, robot text, seeds and plant.
    pub fn new(
        scenario: Option<ScenarioOrigin>,
        robot_urdf: &str,
        seeds: BTreeMap<String, u64>,
        plant: crate::plant::PlantKind,
    ) -> Self {
        Self {
            mobman_version: VERSION.to_string(),
            git_commit: GIT_COMMIT.to_string(),
            build_profile: BUILD_PROFILE.to_string(),
            platform: TARGET.to_string(),
            scenario,
            robot_sha256: sha256_hex(robot_urdf.as_bytes()),
            seeds,
            plant,
        }
    }

    /// Where `other` (a manifest of this build, say) differs from this one in what produced
    /// the run, as lines for the user; empty when only the plant may differ.
    pub fn build_differences(&self, other: &Manifest) -> Vec<String> {
        let mut out = Vec::new();
        for (what, a, b) in [
            (
                "mobman version",
                &self.mobman_version,
                &other.mobman_version,
            ),
            ("git commit", &self.git_commit, &other.git_commit),
            ("build profile", &self.build_profile, &other.build_profile),
            ("platform", &self.platform, &other.platform),
        ] {
            if a != b {
                out.push(format!("{what}: {a} when run, {b} now"));
            }
        }
        out
    }
}

/// SHA-256 of `bytes`, as 64 lowercase hexadecimal digits.
pub fn sha256_hex(bytes: &[u8]) -> String {
    crate::safety::files::hex(&Sha256::digest(bytes))
}
