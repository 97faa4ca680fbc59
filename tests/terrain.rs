//! Terrain (issue 35): the three plants on an inclined plane, on a friction map and against a
//! step, each where its model holds and typed where it stops holding; the force-angle measure
//! on a slope against a computation by hand; malformed terrain refused.

use mobman::plant::PlantKind;
use mobman::simulation::{FailureKind, RunOutcome, Scenario};
use nalgebra::Vector3;

fn terrain_scenario(name: &str) -> Scenario {
    let path = format!(
        "{}/scenarios/terrain/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// `s`'s run on `plant`, which must stop with a failure of `kind`, and that failure.
fn stops_typed(
    s: &Scenario,
    plant: PlantKind,
    kind: FailureKind,
) -> (RunOutcome, mobman::simulation::RunFailure) {
    let run = s.run(plant, false).expect("runs");
    let failure = run.summary.failure.clone().expect("the plant stops");
    assert_eq!(failure.kind(), kind, "{plant}: {failure}");
    (run, failure)
}

/// The last value of `name` in `s`'s run on `plant`, which must run to its end.
fn final_value(s: &Scenario, plant: PlantKind, name: &str) -> f64 {
    let run = s.run(plant, false).expect("runs");
    assert_eq!(run.summary.failure, None, "{plant}");
    *column(&run, name).last().expect("rows")
}

fn column(outcome: &RunOutcome, name: &str) -> Vec<f64> {
    outcome
        .log
        .column(name)
        .unwrap_or_else(|| panic!("column {name}"))
}

/// The largest distance between two runs' platforms and the largest heading difference over
/// the rows both have.
fn apart(a: &RunOutcome, b: &RunOutcome) -> (f64, f64) {
    let (xa, ya, ha) = (
        column(a, "base_x"),
        column(a, "base_y"),
        column(a, "base_yaw"),
    );
    let (xb, yb, hb) = (
        column(b, "base_x"),
        column(b, "base_y"),
        column(b, "base_yaw"),
    );
    let n = xa.len().min(xb.len());
    let position = (0..n)
        .map(|i| (xa[i] - xb[i]).hypot(ya[i] - yb[i]))
        .fold(0.0, f64::max);
    let heading = (0..n).map(|i| (ha[i] - hb[i]).abs()).fold(0.0, f64::max);
    (position, heading)
}

#[test]
fn up_a_ten_percent_grade_and_across_it_the_three_plants_agree() {
    let s = terrain_scenario("grade_drive");
    let runs: Vec<RunOutcome> = PlantKind::ALL
        .iter()
        .map(|&p| s.run(p, false).expect("runs"))
        .collect();
    for (run, plant) in runs.iter().zip(PlantKind::ALL) {
        assert_eq!(run.summary.failure, None, "{plant}");
    }
    // 5 m up the slope by t = 10.9 s (0.5 m/s, the ramp's start), then the turn across it.
    let x = column(&runs[0], "base_x");
    assert!(x[10_900] > 5.0, "climbed {} m", x[10_900]);
    for i in 0..3 {
        for j in i + 1..3 {
            let (position, heading) = apart(&runs[i], &runs[j]);
            let pair = format!("{} vs {}", PlantKind::ALL[i], PlantKind::ALL[j]);
            assert!(position < 0.01, "{pair}: platforms {position} m apart");
            assert!(heading < 2e-3, "{pair}: headings {heading} rad apart");
        }
    }
}

#[test]
fn parked_on_a_twenty_percent_grade_the_robot_stays_on_every_plant() {
    let s = terrain_scenario("grade_park");
    for plant in PlantKind::ALL {
        let run = s.run(plant, false).expect("runs");
        assert_eq!(run.summary.failure, None, "{plant}");
        let (x, y) = (column(&run, "base_x"), column(&run, "base_y"));
        let n = x.len();
        let moved = (x[n - 1] - x[0]).hypot(y[n - 1] - y[0]);
        let last_second = (x[n - 1] - x[n - 1001]).hypot(y[n - 1] - y[n - 1001]);
        match plant {
            // The rolling constraint and the exact gravity compensation: not a bit.
            PlantKind::Analytic => assert!(moved < 1e-12, "{plant}: {moved} m"),
            // Sticking contacts: Rapier's soft contact creeps by micrometres.
            PlantKind::Rapier => assert!(moved < 1e-4 && last_second < 1e-5, "{plant}: {moved} m"),
            // The tyres hold the robot by their deflection F / k, k = C / σ (its law at
            // standstill: a spring), then it stands still.
            PlantKind::Slip => {
                let mass: f64 = s.plant_model.total_mass();
                let along = mass * 9.8 * (0.2_f64.atan()).sin();
                let k = 40034.0 / 0.075;
                let both_wheels = along / 2.0 / k;
                assert!(
                    moved > 0.5 * both_wheels && moved < 3.0 * both_wheels,
                    "{plant}: moved {moved} m against the tyres' F / k = {both_wheels} m"
                );
                assert!(
                    last_second < 1e-9,
                    "{plant}: still creeping {last_second} m/s"
                );
            }
        }
    }
}

#[test]
fn steeper_than_mu_allows_the_contact_plants_slide_alike_and_the_no_slip_plant_stops_typed() {
    let s = terrain_scenario("grade_slide");
    let (_, failure) = stops_typed(&s, PlantKind::Analytic, FailureKind::TractionLost);
    assert!(failure.time() < 0.01, "at once: {failure}");
    // The speed down the slope at the end: its last 0.1 s.
    let speed = |plant| final_value(&s, plant, "base_x_rate");
    let (rapier, slip) = (speed(PlantKind::Rapier), speed(PlantKind::Slip));
    assert!(
        rapier < -1.0 && slip < -1.0,
        "both slide down: {rapier}, {slip} m/s"
    );
    assert!(
        ((rapier - slip) / rapier).abs() < 0.05,
        "within 5 %: Rapier {rapier} m/s, slip {slip} m/s"
    );
}

#[test]
fn braking_on_split_mu_the_contact_plants_yaw_alike_and_the_no_slip_plant_stops_typed() {
    let s = terrain_scenario("split_mu_brake");
    let (_, failure) = stops_typed(&s, PlantKind::Analytic, FailureKind::TractionLost);
    assert!(failure.time() >= 2.0, "when it brakes: {failure}");
    let yaw = |plant| final_value(&s, plant, "base_yaw");
    let (rapier, slip) = (yaw(PlantKind::Rapier), yaw(PlantKind::Slip));
    // The right wheel grips, the left slides: the robot turns right (clockwise).
    assert!(rapier < -0.05 && slip < -0.05, "yaw {rapier}, {slip} rad");
    assert!(
        ((rapier - slip) / rapier).abs() < 0.10,
        "within 10 %: Rapier {rapier} rad, slip {slip} rad"
    );
}

#[test]
fn a_two_centimetre_step_is_climbed_by_rapier_and_stops_the_planar_plants_where_the_wheels_reach_it(
) {
    let s = terrain_scenario("step_climb");
    let rapier = s.run(PlantKind::Rapier, false).expect("runs");
    assert_eq!(rapier.summary.failure, None);
    let (x, z) = (column(&rapier, "base_x"), column(&rapier, "base_z"));
    let n = x.len();
    // The wheels (r = 7.5 cm) are up on the step: the axle 2 cm higher, well past its edge.
    assert!(x[n - 1] < -0.8, "backed to {} m", x[n - 1]);
    assert!(
        (z[n - 1] - (0.075 + 0.02)).abs() < 1e-3,
        "axle at {} m",
        z[n - 1]
    );
    // The rim of a wheel of radius r meets a step of height h at √(r² − (r − h)²) ahead of
    // its contact point: the axle, at the wheels' contact, is that far from the edge.
    let reach = (0.075_f64.powi(2) - 0.055_f64.powi(2)).sqrt();
    for plant in [PlantKind::Analytic, PlantKind::Slip] {
        let (run, failure) = stops_typed(&s, plant, FailureKind::UnevenGround);
        let text = failure.to_string();
        assert!(text.contains("wheel") && text.contains("20.0 mm"), "{text}");
        let x = *column(&run, "base_x").last().expect("rows");
        let edge = -0.5;
        assert!(
            (x - (edge + reach)).abs() < 0.01,
            "{plant} stopped with its axle at {x} m, the rim reaching the edge at {} m",
            edge + reach
        );
    }
}

#[test]
fn the_force_angle_margin_on_a_slope_equals_a_computation_by_hand() {
    let s = terrain_scenario("grade_park");
    let model = &s.plant_model;
    let supports = mobman::stability::Supports::of(&s.description, model);
    let mut data = mobman::model::Data::new(model);
    let (_, stability) =
        mobman::check::resting_stability(model, &mut data, &supports, &s.q0).expect("a polygon");
    // By hand: the supports on the ground, the centre of mass c, and the force on it besides
    // the ground's, m g (gravity in the plane's frame, tilted by atan 0.2 = 11.3° towards −x,
    // down the slope).
    let c = mobman::model::center_of_mass(model, &mut data, &s.q0);
    let mut points = Vec::new();
    supports.world_points_into([s.q0[0], s.q0[1], s.q0[2]], &mut points);
    let (sin, cos) = 0.2_f64.atan().sin_cos();
    let f = model.total_mass() * 9.8 * Vector3::new(-sin, 0.0, -cos);
    // The supports are three: each pair is an edge of the triangle. For each, in the plane
    // normal to the edge: u the outward horizontal normal, w = z; l the perpendicular from c to
    // the edge, θ the angle from l to f (positive: f's line passes inside the edge), d the
    // distance of f's line through c from the edge.
    let centroid = points.iter().sum::<Vector3<f64>>() / points.len() as f64;
    let mut best = f64::INFINITY;
    for (i, j) in [(0, 1), (1, 2), (2, 0)] {
        let (p, q) = (points[i], points[j]);
        let along = (q - p).normalize();
        let mut u = along.cross(&Vector3::z());
        if u.dot(&(p - centroid)) < 0.0 {
            u = -u;
        }
        let w = Vector3::z();
        let (l_u, l_w) = ((p - c).dot(&u), (p - c).dot(&w));
        let (f_u, f_w) = (f.dot(&u), f.dot(&w));
        // Angles from the downward vertical, towards the outside (u) positive.
        let angle_l = l_u.atan2(-l_w);
        let angle_f = f_u.atan2(-f_w);
        let theta = angle_l - angle_f;
        let f_norm = f_u.hypot(f_w);
        let d = (l_u * f_w - l_w * f_u).abs() / f_norm;
        best = best.min(theta * d * f_norm);
    }
    assert!(
        (stability.margin - best).abs() < 1e-9 * best.abs().max(1.0),
        "library {} N m, by hand {best} N m",
        stability.margin
    );
    // And the slope matters: on the flat the margin is another.
    let mut flat = model.clone();
    flat.gravity = Vector3::new(0.0, 0.0, -9.8);
    let (_, level) =
        mobman::check::resting_stability(&flat, &mut data, &supports, &s.q0).expect("polygon");
    assert!((level.margin - stability.margin).abs() > 1.0);
}

#[test]
fn the_force_angle_margin_logged_at_rest_on_the_slope_is_the_static_one() {
    let s = terrain_scenario("grade_park");
    let run = s.run(PlantKind::Analytic, false).expect("runs");
    let logged = *column(&run, "stability_margin").last().expect("rows");
    let model = &s.plant_model;
    let supports = mobman::stability::Supports::of(&s.description, model);
    let mut data = mobman::model::Data::new(model);
    let (_, at_rest) =
        mobman::check::resting_stability(model, &mut data, &supports, &s.q0).expect("polygon");
    assert!(
        (logged - at_rest.margin).abs() < 1e-6 * at_rest.margin.abs(),
        "logged {logged}, static {}",
        at_rest.margin
    );
}

#[test]
fn a_flat_terrain_table_changes_nothing() {
    // `[terrain]` with nothing raised and no regions: the same log as without it.
    let path = format!("{}/scenarios/twist_drive.toml", env!("CARGO_MANIFEST_DIR"));
    let plain = Scenario::load(&path).expect("loads");
    let text = std::fs::read_to_string(&path).expect("reads");
    let dir = tempfile_dir("flat");
    let with = dir.join("with_terrain.toml");
    std::fs::write(
        &with,
        text.replace("../urdf/", &format!("{}/urdf/", env!("CARGO_MANIFEST_DIR")))
            + "\n[terrain]\ngrade = 0.0\n",
    )
    .expect("writes");
    let flat = Scenario::load(&with).expect("loads");
    for plant in PlantKind::ALL {
        let (a, b) = (
            plain.run(plant, false).unwrap(),
            flat.run(plant, false).unwrap(),
        );
        assert_eq!(a.log.columns, b.log.columns);
        let first = (a.log.rows.iter().zip(&b.log.rows).enumerate()).find_map(|(i, (x, y))| {
            let j = (0..x.len()).find(|&j| x[j].to_bits() != y[j].to_bits())?;
            Some((i, a.log.columns[j].clone(), x[j], y[j]))
        });
        assert_eq!(first, None, "{plant}: bit for bit");
    }
}

fn tempfile_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("mobman-terrain-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir
}

#[test]
fn malformed_out_of_range_and_enormous_terrain_is_refused_with_its_place() {
    let path = format!(
        "{}/scenarios/terrain/grade_park.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).expect("reads").replace(
        "../../urdf/",
        &format!("{}/urdf/", env!("CARGO_MANIFEST_DIR")),
    );
    let dir = tempfile_dir("bad");
    let refused = |edit: &str, grid: Option<(&str, &[u8])>| {
        if let Some((name, bytes)) = grid {
            std::fs::write(dir.join(name), bytes).expect("writes");
        }
        let file = dir.join("bad.toml");
        std::fs::write(&file, format!("{text}\n{edit}\n")).expect("writes");
        match Scenario::load(&file) {
            Ok(_) => panic!("accepted: {edit}"),
            Err(e) => e.to_string(),
        }
    };
    let e = refused("[[terrain.regions]]\nmu = 0.2\n", None);
    assert!(
        e.contains("region 0") && e.contains("exactly one shape"),
        "{e}"
    );
    let e = refused(
        "[[terrain.obstacles]]\nbox = { center = [1, 0], size = [1, 1, -0.1] }\n",
        None,
    );
    assert!(e.contains("obstacle 0") && e.contains("sizes"), "{e}");
    let e = refused(
        "[[terrain.regions]]\nmu = 0.2\ndisk = { center = [0, 0], radius = 1 }\n",
        None,
    );
    assert!(e.contains("disk"), "{e}");
    let e = refused(
        "[terrain.heightfield]\nfile = \"g.csv\"\ncell = 0.1\n",
        Some(("g.csv", b"0, 0, 0\n0, 0.01, zero\n")),
    );
    assert!(
        e.contains("g.csv:2: column 3") && e.contains("'zero'"),
        "{e}"
    );
    // Enormous: refused from its header or its size, before the heights are allocated.
    let mut png = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut png, 100_000, 2);
        encoder.set_color(png::ColorType::Grayscale);
        encoder.set_depth(png::BitDepth::Sixteen);
        let mut writer = encoder.write_header().expect("header");
        writer
            .write_image_data(&vec![0; 100_000 * 2 * 2])
            .expect("data");
    }
    let e = refused(
        "[terrain.heightfield]\nfile = \"huge.png\"\ncell = 0.1\n",
        Some(("huge.png", &png)),
    );
    assert!(e.contains("huge.png") && e.contains("samples"), "{e}");
    let e = refused(
        "[terrain.heightfield]\ncell = 0.1\ngenerate = { rows = 100000, cols = 100000, amplitude = 0.01, seed = 1 }\n",
        None,
    );
    assert!(e.contains("at most"), "{e}");
}

#[test]
fn over_rough_ground_rapier_drives_on_and_the_planar_plants_stop_where_a_support_meets_a_bump() {
    let s = terrain_scenario("rough_ground");
    let rapier = s.run(PlantKind::Rapier, false).expect("runs");
    assert_eq!(rapier.summary.failure, None);
    let z = column(&rapier, "base_z");
    let (low, high) = z
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &z| {
            (a.min(z), b.max(z))
        });
    assert!(
        high - low > 3e-3,
        "the platform rode the bumps: {low}..{high} m"
    );
    // Every support carries load all along: each ball on its contact plane, one contact.
    let caster = column(&rapier, "support_load_caster");
    let unloaded = caster[1000..].iter().filter(|&&f| f <= 100.0).count();
    assert_eq!(unloaded, 0, "the caster unloaded on {unloaded} steps");
    // The run folder holds the ground the run drove on, which reads back as the same grid.
    let dir = tempfile_dir("rough-folder");
    mobman::simulation::write_outputs(&rapier, &dir).expect("writes");
    let again = edited_terrain_scenario("rough_ground", |text| {
        let csv = dir.join("heightfield.csv");
        text.replace(
            "generate = { rows = 256, cols = 256, amplitude = 0.01, seed = 35, feature = 4, \
             clear_radius = 1.0 }",
            &format!("file = {:?}", csv.display().to_string()),
        )
    });
    let (grid, read) = (
        s.terrain.as_ref().and_then(|t| t.grid.as_ref()),
        again.terrain.as_ref().and_then(|t| t.grid.as_ref()),
    );
    assert!(grid.is_some() && read.is_some(), "both have a grid");
    let read_from = again
        .terrain
        .as_ref()
        .and_then(|t| t.config.heightfield.as_ref());
    assert!(
        read_from.is_some_and(|h| h.file.is_some()),
        "read from the file"
    );
    assert_eq!(read, grid, "heightfield.csv is the run's grid");
    let mut stops = Vec::new();
    for plant in [PlantKind::Analytic, PlantKind::Slip] {
        let (_, failure) = stops_typed(&s, plant, FailureKind::UnevenGround);
        stops.push(failure.time());
    }
    // The same ground under the same path: both stop within a few steps of each other.
    assert!((stops[0] - stops[1]).abs() < 0.05, "{stops:?}");
    assert!(stops[0] > 1.0, "not before the bumps: {stops:?}");
}

/// The shipped terrain scenario `name` with `edit` applied to its text, loaded from a folder of
/// its own (its robot's path made absolute).
fn edited_terrain_scenario(name: &str, edit: impl Fn(String) -> String) -> Scenario {
    let root = env!("CARGO_MANIFEST_DIR");
    let text =
        std::fs::read_to_string(format!("{root}/scenarios/terrain/{name}.toml")).expect("reads");
    static EDITS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let edit_number = EDITS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = tempfile_dir(&format!("edited-{name}-{edit_number}"));
    let path = dir.join(format!("{name}.toml"));
    let text = text.replace("../../urdf/", &format!("{root}/urdf/"));
    std::fs::write(&path, edit(text)).expect("writes");
    Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn a_regions_own_tyre_holds_on_it_and_the_tyre_elsewhere() {
    // Everywhere a region that gives the [slip] table's own tyre: the same run, bit for bit
    // (the lookup at every wheel, every stage, changes nothing it should not).
    let shipped = terrain_scenario("split_mu_brake");
    let everywhere = edited_terrain_scenario("split_mu_brake", |text| {
        let (head, _) = text.split_once("[slip]").expect("a [slip] table");
        head.replace(
            "[[terrain.regions]]                  # from x = 1 m",
            "[[terrain.regions]]\nmu = 0.8\ncx = 40034.0\ncy = 40034.0\n\
             strip = { from = -inf, to = inf }\n\n[[terrain.regions]]                  # from x = 1 m",
        )
        .replace("mu = 0.1\n", "mu = 0.1\ncx = 40034.0\ncy = 40034.0\n")
    });
    let (a, b) = (
        shipped.run(PlantKind::Slip, false).expect("runs"),
        everywhere.run(PlantKind::Slip, false).expect("runs"),
    );
    assert_eq!(a.log.columns, b.log.columns);
    assert!(
        (a.log.rows.iter().zip(&b.log.rows))
            .all(|(x, y)| x.iter().zip(y).all(|(p, q)| p.to_bits() == q.to_bits())),
        "bit for bit"
    );

    // Up the 10 % grade at a steady 0.5 m/s each wheel pulls F = m g sin α / 2 below its grip,
    // where Dugoff's law is linear: the slip ratio is F / C_x. On a patch whose tyre has half
    // the C_x, it doubles; off the patch it is the tyre's own again.
    let patch = edited_terrain_scenario("grade_drive", |text| {
        text + "\n[[terrain.regions]]\nname = \"soft\"\nmu = 0.8\ncx = 200170.0\n\
                rectangle = { min = [2.0, -5.0], max = [3.5, 5.0] }\n"
    });
    let run = patch.run(PlantKind::Slip, false).expect("runs");
    assert_eq!(run.summary.failure, None);
    let (x, kappa) = (
        column(&run, "base_x"),
        column(&run, "slip_ratio_right_wheel_joint"),
    );
    let mean_over = |from: f64, to: f64| {
        let picked: Vec<f64> = (0..x.len())
            .filter(|&i| x[i] > from && x[i] < to)
            .map(|i| kappa[i])
            .collect();
        picked.iter().sum::<f64>() / picked.len() as f64
    };
    let (before, on, after) = (
        mean_over(1.2, 1.7),
        mean_over(2.6, 3.1),
        mean_over(4.0, 4.5),
    );
    assert!(before > 1e-5, "the climbing wheel creeps: κ = {before}");
    assert!(
        (on / before - 2.0).abs() < 0.05,
        "κ = {on} on the soft patch against {before} before it"
    );
    assert!(
        (after / before - 1.0).abs() < 0.02,
        "κ = {after} after it, {before} before"
    );
}

#[test]
fn a_region_whose_tyre_is_too_stiff_for_the_step_is_refused_by_name() {
    let stiff = edited_terrain_scenario("split_mu_brake", |text| {
        text.replace("mu = 0.1\n", "mu = 0.1\ncx = 4e15\n")
    });
    let error = match stiff.run(PlantKind::Slip, false) {
        Ok(_) => panic!("a tyre of 4e15 N per unit slip is refused"),
        Err(e) => e.to_string(),
    };
    assert!(
        error.contains("tyre on wet") && error.contains("[[terrain.regions]] wet cx"),
        "{error}"
    );
    let negative = std::panic::catch_unwind(|| {
        edited_terrain_scenario("split_mu_brake", |text| {
            text.replace("mu = 0.1\n", "mu = 0.1\ncy = -1.0\n")
        })
    });
    let message = match negative {
        Ok(_) => panic!("a negative cy is refused on load"),
        Err(e) => e.downcast_ref::<String>().cloned().unwrap_or_default(),
    };
    assert!(message.contains("wet: cy = -1"), "{message}");
}

/// A published robot's shipped scenario (tests/published/) on a grade, with `extra` set.
fn published_on_grade(name: &str, grade: f64, extra: &[&str]) -> Scenario {
    use mobman::simulation::Override;
    let path = format!(
        "{}/tests/published/scenarios/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut sets = vec![Override::parse(&format!("terrain.grade={grade}")).expect("parses")];
    sets.extend(extra.iter().map(|s| Override::parse(s).expect("parses")));
    Scenario::load_overridden(&path, &Default::default(), &sets)
        .unwrap_or_else(|e| panic!("{e}"))
        .0
}

#[test]
fn published_robots_as_their_makers_published_them_drive_a_ten_percent_grade_on_every_plant() {
    // The Burger and the MiR100 driving, turning and stopping on a 10 % grade: the no-slip and
    // Rapier plants agree as on the flat. The slip plant's default tyre (C = 10 F_z) creeps by
    // its own law, κ = F / C, under the grade's steady pull (on the flat it agrees within
    // 1.1 mm); ten times the stiffness takes the creep ten times down.
    for (name, creep) in [("turtlebot3_burger_drive", 0.006), ("mir100_drive", 0.016)] {
        let s = published_on_grade(name, 0.1, &[]);
        let runs: Vec<RunOutcome> = PlantKind::ALL
            .iter()
            .map(|&p| s.run(p, false).expect("runs"))
            .collect();
        for (run, plant) in runs.iter().zip(PlantKind::ALL) {
            assert_eq!(run.summary.failure, None, "{name} on {plant}");
        }
        let (position, heading) = apart(&runs[0], &runs[2]);
        assert!(
            position < 3e-3 && heading < 1e-3,
            "{name}: analytic and Rapier {position} m, {heading} rad apart"
        );
        let (soft, _) = apart(&runs[0], &runs[1]);
        assert!(
            soft < creep,
            "{name}: the slip plant {soft} m from the no-slip one"
        );
        let stiff = published_on_grade(name, 0.1, &["slip.load_stiffness=100"]);
        let (hard, _) = apart(&runs[0], &stiff.run(PlantKind::Slip, false).expect("runs"));
        assert!(
            hard < 0.15 * soft,
            "{name}: a tyre ten times stiffer creeps {hard} m against {soft} m"
        );
    }
}
