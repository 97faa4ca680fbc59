//! Steps the Rapier plant of the Chapter 4 robot (Sim. III) `N` times under constant torques
//! (the `rapier` bench's bare step), for instruction counts that do not depend on the machine's
//! load: `valgrind --tool=callgrind target/release/examples/rapier_steps 2000` minus the same
//! with 1000 gives the instructions of 1000 steps (`vendor/README.md` reports them).
//!
//! `cargo run --release --example rapier_steps -- N [implicit|explicit] [CONTACT_FREQUENCY_HZ]`

use mobman::plant::{CoriolisTreatment, PlantKind};
use mobman::simulation::Scenario;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let steps: usize = args.next().map_or(Ok(1000), |a| a.parse())?;
    let explicit = args.next().is_some_and(|a| a == "explicit");
    let contact_frequency: Option<f64> = args.next().map(|a| a.parse()).transpose()?;
    let path = format!("{}/scenarios/ch4_sim3.toml", env!("CARGO_MANIFEST_DIR"));
    let mut s = Scenario::load(&path)?;
    if explicit {
        s.config.plants.rapier.coriolis = CoriolisTreatment::Explicit;
    }
    if let Some(hz) = contact_frequency {
        s.config.plants.rapier.contact_frequency = hz;
    }
    let mut plant = s.plant(PlantKind::Rapier)?;
    let torques = [0.5, 0.4, 0.0, 35.0, 10.0];
    for _ in 0..steps {
        plant.set_torques(&torques)?;
        plant.step()?;
    }
    let q = plant.sense().q;
    println!(
        "{steps} steps: x = {:.9} m, y = {:.9} m, yaw = {:.9} rad",
        q[0], q[1], q[2]
    );
    Ok(())
}
