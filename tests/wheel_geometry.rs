//! A wheel's radius from the geometry that rolls (issue 32, item 2): a box-shaped collision
//! mesh gives the radius it rests on, not its corners'; a round one its rim; a visual mesh that
//! disagrees by more than 2 mm is a warning of `check`.

use mobman::description::Description;
use std::f64::consts::PI;
use std::path::Path;

/// An ASCII STL of these triangles.
fn stl(triangles: &[[[f64; 3]; 3]]) -> String {
    let mut out = String::from("solid m\n");
    for t in triangles {
        out += "facet normal 0 0 0\nouter loop\n";
        for v in t {
            out += &format!("vertex {} {} {}\n", v[0], v[1], v[2]);
        }
        out += "endloop\nendfacet\n";
    }
    out + "endsolid m\n"
}

/// A box of half-sides `h` (x, y) and `w` (z, the wheel's axis in its link frame).
fn box_mesh(h: f64, w: f64) -> String {
    let c = |i: usize| {
        [
            if i & 1 == 0 { -h } else { h },
            if i & 2 == 0 { -h } else { h },
            if i & 4 == 0 { -w } else { w },
        ]
    };
    let faces = [
        [0, 1, 3, 2],
        [4, 5, 7, 6],
        [0, 1, 5, 4],
        [2, 3, 7, 6],
        [0, 2, 6, 4],
        [1, 3, 7, 5],
    ];
    let triangles: Vec<[[f64; 3]; 3]> = faces
        .iter()
        .flat_map(|f| [[c(f[0]), c(f[1]), c(f[2])], [c(f[0]), c(f[2]), c(f[3])]])
        .collect();
    stl(&triangles)
}

/// A cylinder of `n` sides, radius `r` and half-width `w` about z.
fn round_mesh(r: f64, w: f64, n: usize) -> String {
    let p = |k: usize, z: f64| {
        let a = 2.0 * PI * k as f64 / n as f64;
        [r * a.cos(), r * a.sin(), z]
    };
    let triangles: Vec<[[f64; 3]; 3]> = (0..n)
        .flat_map(|k| {
            [
                [p(k, -w), p(k + 1, -w), p(k + 1, w)],
                [p(k, -w), p(k + 1, w), p(k, w)],
            ]
        })
        .collect();
    stl(&triangles)
}

/// The 1 kg test platform (33 mm wheels) with both wheels' collisions made `collision` and
/// their visuals `visual`, in `dir`.
fn platform(dir: &Path, collision: &str, visual: &str) -> std::path::PathBuf {
    let root = env!("CARGO_MANIFEST_DIR");
    let text =
        std::fs::read_to_string(format!("{root}/tests/data/tiny_platform.urdf")).expect("URDF");
    let cylinder = r#"<collision>
      <geometry><cylinder length="0.012" radius="0.033"/></geometry>
    </collision>"#;
    assert_eq!(text.matches(cylinder).count(), 2);
    let meshes = r#"<collision><geometry><mesh filename="wheel_collision.stl"/></geometry></collision>
    <visual><geometry><mesh filename="wheel_visual.stl"/></geometry></visual>"#;
    std::fs::write(dir.join("wheel_collision.stl"), collision).expect("mesh");
    std::fs::write(dir.join("wheel_visual.stl"), visual).expect("mesh");
    let path = dir.join("platform.urdf");
    std::fs::write(&path, text.replace(cylinder, meshes)).expect("URDF");
    path
}

#[test]
fn a_box_shaped_wheel_mesh_rolls_on_its_face_not_its_corners() {
    let dir = tempfile::tempdir().expect("temp dir");
    let urdf = platform(
        dir.path(),
        &box_mesh(0.033, 0.006),
        &round_mesh(0.033, 0.006, 48),
    );
    let d = Description::from_urdf_file(&urdf).expect("loads");
    // Its corners are 46.7 mm from the axis; it rests on the face 33 mm below it.
    assert!(
        (d.roles.right_wheel.radius - 0.033).abs() < 1e-9,
        "{}",
        d.roles.right_wheel.radius
    );
    assert!((d.roles.left_wheel.radius - 0.033).abs() < 1e-6);
    let notes: Vec<String> = d.notes.iter().map(ToString::to_string).collect();
    assert!(
        notes
            .iter()
            .any(|n| n.contains("the mesh is not round: 0.0467 m from the axis")),
        "{notes:?}"
    );
    // The casters rest on the plane of the wheels: both found, no gap.
    let report = mobman::check::check(&d);
    assert_eq!(d.roles.casters.len(), 2, "{notes:?}");
    assert!(report.caster_gaps.is_empty(), "{:?}", report.caster_gaps);
    assert!(
        !report.warnings.iter().any(|w| w.contains("visual mesh")),
        "{:?}",
        report.warnings
    );
}

#[test]
fn a_round_wheel_mesh_gives_its_rim_and_a_visual_that_disagrees_is_a_warning() {
    let dir = tempfile::tempdir().expect("temp dir");
    let urdf = platform(
        dir.path(),
        &round_mesh(0.033, 0.006, 32),
        &round_mesh(0.040, 0.006, 48),
    );
    let d = Description::from_urdf_file(&urdf).expect("loads");
    // The rim's vertices: 0.033 m (read as f32), the largest distance (a 32-gon dips 0.16 mm
    // below it).
    assert!(
        (d.roles.right_wheel.radius - 0.033).abs() < 1e-6,
        "{}",
        d.roles.right_wheel.radius
    );
    let report = mobman::check::check(&d);
    let warning = report
        .warnings
        .iter()
        .find(|w| w.contains("visual mesh"))
        .expect("the visual disagrees by 7 mm");
    assert!(
        warning.contains("radius is read as 0.0330 m, but its visual mesh reaches 0.0400 m")
            && warning.contains("--wheel-radius"),
        "{warning}"
    );
}

#[test]
fn check_warns_of_any_support_off_the_wheels_plane_and_of_a_platform_that_misses_it() {
    let root = env!("CARGO_MANIFEST_DIR");
    let text =
        std::fs::read_to_string(format!("{root}/tests/data/tiny_platform.urdf")).expect("URDF");
    let dir = tempfile::tempdir().expect("temp dir");
    let load = |text: &str, roles: &mobman::description::RoleOverrides| {
        let path = dir.path().join("robot.urdf");
        std::fs::write(&path, text).expect("write");
        Description::from_urdf_file_with(&path, roles).expect("loads")
    };
    // Both casters 5 mm up: beyond the 2 mm that makes a caster, nothing but the wheels touches
    // the plane; check names the nearest link and its height.
    let lifted = text.replace(
        r#"<origin xyz="-0.09 0.04 -0.023" rpy="0 0 0"/>"#,
        r#"<origin xyz="-0.09 0.04 -0.018" rpy="0 0 0"/>"#,
    );
    let lifted = lifted.replace(
        r#"<origin xyz="-0.09 -0.04 -0.023" rpy="0 0 0"/>"#,
        r#"<origin xyz="-0.09 -0.04 -0.018" rpy="0 0 0"/>"#,
    );
    let d = load(&lifted, &Default::default());
    assert!(d.roles.casters.is_empty());
    let report = mobman::check::check(&d);
    let warning = report
        .warnings
        .iter()
        .find(|w| w.contains("nothing but the wheels reaches their ground plane"))
        .unwrap_or_else(|| panic!("{:?}", report.warnings));
    assert!(
        warning.contains("'caster_") && warning.contains("5.00 mm above it"),
        "{warning}"
    );
    // A declared support 0.5 mm above the plane is a warning as a caster's would be.
    let roles = mobman::description::RoleOverrides {
        casters: Some(mobman::description::roles::Named {
            value: Vec::new(),
            origin: mobman::description::roles::RoleOrigin::Caller("test".into()),
        }),
        supports: Some(mobman::description::roles::Named {
            value: vec![mobman::description::roles::DeclaredSupport {
                link: "base_link".into(),
                xyz: [-0.09, 0.0, -0.0225],
                radius: 0.01,
            }],
            origin: mobman::description::roles::RoleOrigin::Caller("test".into()),
        }),
        ..Default::default()
    };
    let d = load(&text, &roles);
    let report = mobman::check::check(&d);
    assert!(
        report
            .warnings
            .iter()
            .any(|w| w.contains("declared support '")
                && w.contains("0.50 mm above the ground plane")),
        "{:?}",
        report.warnings
    );
}
