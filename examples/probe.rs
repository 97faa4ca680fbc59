use mobman::description::Description;
use mobman::model::Model;
use mobman::plant::{Analytic, Plant, Rapier, RapierSettings};
use nalgebra::DVector;
fn main() {
    let d = Description::from_urdf_file("urdf/report_ch4.urdf").unwrap();
    let model = Model::with_gravity(&d, 9.8);
    let mut q0 = model.neutral();
    q0[6] = 0.6155; q0[7] = -1.231;
    let nu0 = DVector::zeros(model.nu());
    let sets = [RapierSettings::default(), RapierSettings { warmstart: 0.0, ..Default::default() }, RapierSettings { substeps: 16, ..Default::default() }];
    for (si, set) in sets.iter().enumerate().take(1) {
        let mut r = Rapier::new(&d, model.clone(), &q0, &nu0, 1e-3, set).unwrap();
        let mut a = Analytic::new(model.clone(), q0.clone(), nu0.clone(), 1e-3).unwrap();
        let mut data = mobman::model::Data::new(&model);
        for k in 0..2000 {
            let g = mobman::model::gravity(&model, &mut data, a.q()).clone();
            let tau = [3.0, -3.0 + 1.0 * (k as f64 * 1e-3).min(1.0), 0.0, g[6], g[7]];
            Plant::set_torques(&mut a, &tau).unwrap();
            Plant::set_torques(&mut r, &tau).unwrap();
            Plant::step(&mut a).unwrap();
            let before = Plant::sense(&r);
            Plant::step(&mut r).unwrap();
            let after = Plant::sense(&r);
            if k % 250 == 0 {
                let (gv, lv, av) = r.debug_root_velocity();
                println!("FD root x {:+.5} y {:+.5} | v origin {:+.5} {:+.5} | gv {:+.5} {:+.5} | com linvel {:+.5} {:+.5}", (after.q[0]-before.q[0])/1e-3, (after.q[1]-before.q[1])/1e-3, after.v[0], after.v[1], gv[0], gv[1], lv[0], lv[1]);
            }
            if k % 250 == 0 || k == 1 || k == 10 {
                let (sa, sr) = (Plant::sense(&a), Plant::sense(&r));
                println!("set {si} t {:.3} yaw a {:+.6} r {:+.6} | rate a {:+.5} r {:+.5} | x a {:+.5} r {:+.5} y a {:+.5} r {:+.5} | wheels a {:+.4} {:+.4} r {:+.4} {:+.4} slip {:?}", sa.time, sa.q[2], sr.q[2], sa.v[2], sr.v[2], sa.q[0], sr.q[0], sa.q[1], sr.q[1], sa.q[3], sa.q[4], sr.q[3], sr.q[4], &r.signals().iter().map(|x| (x*1e5).round()/1e5).collect::<Vec<_>>());
            }
        }
    }
}
