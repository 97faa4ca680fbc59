use mobman::description::Description;
use mobman::model::Model;
use mobman::plant::{Plant, Rapier, RapierSettings};
use nalgebra::DVector;
fn main() {
    let d = Description::from_urdf_file("urdf/report_ch4.urdf").unwrap();
    let model = Model::with_gravity(&d, 9.81);
    let mut q0 = model.neutral();
    q0[6] = 0.6155; q0[7] = -1.231;
    let mut data = mobman::model::Data::new(&model);
    let g = mobman::model::gravity(&model, &mut data, &q0).clone();
    let hold: Vec<f64> = model.reduced_coordinates.iter().map(|&c| g[c]).collect();
    let mut plant = Rapier::new(&d, model.clone(), &q0, &DVector::zeros(model.nu()), 1e-3, &RapierSettings { friction: 0.3, friction_model: std::env::var("FM").unwrap_or("coulomb".into()), ..Default::default() }).unwrap();
    let mut prev_v = 0.0;
    for k in 0..1100 {
        let extra = 20.0 * k as f64 * 1e-3;
        let mut t = hold.clone(); t[0] += extra; t[1] += extra;
        plant.set_torques(&t).unwrap();
        plant.step().unwrap();
        let s = plant.sense();
        let sig = plant.signals();
        let acc = (s.v[0] - prev_v) / 1e-3; prev_v = s.v[0];
        if k % 50 == 0 { println!("tau {:6.2} load {:7.2} slip_long {:+.2e} acc {:+.4} wheel rate {:+.4} v {:+.4} pitch {:+.2e} loads {:?}", extra, sig[0], sig[1], acc, s.nu[0], s.v[0], plant.tilt().1, plant.ground_loads()); }
    }
}
