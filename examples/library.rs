//! mobman as a library: load a URDF, build a plant and a controller, run 2 s, print the result.
use mobman::controller::{Interaction, InteractionGains};
use mobman::description::Description;
use mobman::model::Model;
use mobman::plant::{PlantSetup, Rapier, RapierSettings};
use mobman::simulation::{run, RunConfig, Timing};
use mobman::trajectory::{Term, Trajectory};
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let description = Description::from_urdf_file("urdf/report_ch4.urdf")?;
    let model = Model::with_gravity(&description, 9.8);
    let mut q0 = model.neutral();
    (q0[model.arm[1]], q0[model.arm[2]]) = (0.6155, -1.2310); // the report's optimal posture
    let nu0 = nalgebra::DVector::zeros(model.nu());
    let timing = Timing::every_step(1e-3)?; // the controller at every 1 ms plant step
    let setup = PlantSetup::new(&description, &model, &q0, &nu0, timing.plant_step());
    let mut plant = Rapier::new(&setup, &RapierSettings::default())?;
    let mut controller = Interaction::new(model.clone(), InteractionGains::default())?;
    let trajectory = Trajectory::new(
        vec![Term::constant(1.0528), Term::ramp(0.1)], // Chapter 4, Simulation I
        vec![],
        vec![
            Term::constant(0.5125),
            Term::sine(0.1, std::f64::consts::PI / 6.0),
        ],
    );
    let config = RunConfig::new("library", &model, timing, 2.0);
    let outcome = run(&mut plant, &mut controller, &trajectory, &config);
    print!("{}", outcome.summary.text());
    Ok(outcome.summary.failure.map_or(Ok(()), Err)?)
}
