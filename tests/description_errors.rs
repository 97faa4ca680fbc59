//! Bad robot descriptions give clear errors that name the file, the element and the fix.

mod common;

use common::data;

use mobman::description::roles::{Named, RoleOrigin};
use mobman::description::{Description, DescriptionError, RoleOverrides};

const WHEEL_PAIR: &str = r#"
  <link name="base_link">
    <inertial><origin xyz="0.1 0 0.05"/><mass value="20"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1.5"/></inertial>
  </link>
  <link name="wl">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial>
    <collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.1" length="0.03"/></geometry></collision>
  </link>
  <link name="wr">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial>
    <collision><origin rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.1" length="0.03"/></geometry></collision>
  </link>
  <joint name="left" type="continuous"><parent link="base_link"/><child link="wl"/><origin xyz="0 0.25 0"/><axis xyz="0 1 0"/></joint>
  <joint name="right" type="continuous"><parent link="base_link"/><child link="wr"/><origin xyz="0 -0.25 0"/><axis xyz="0 1 0"/></joint>
"#;

fn robot(body: &str) -> String {
    format!("<?xml version=\"1.0\"?>\n<robot name=\"t\">{body}</robot>")
}

fn load(body: &str) -> Result<Description, DescriptionError> {
    Description::from_urdf_str(&robot(body), "test.urdf", &RoleOverrides::default())
}

fn message(body: &str) -> String {
    load(body).expect_err("must be rejected").to_string()
}

#[test]
fn a_plain_two_wheel_robot_loads() {
    let d = load(WHEEL_PAIR).expect("loads");
    assert_eq!(d.joints[d.roles.right_wheel.joint].name, "right");
    assert_eq!(d.joints[d.roles.left_wheel.joint].name, "left");
    assert!((d.roles.right_wheel.radius - 0.1).abs() < 1e-15);
    assert!(d.roles.arm.is_empty() && d.roles.end_effector.is_none());
}

#[test]
fn malformed_xml() {
    let m = Description::from_urdf_str(
        "<robot name='x'><link name='a'>",
        "bad.urdf",
        &RoleOverrides::default(),
    )
    .expect_err("rejected")
    .to_string();
    assert!(m.starts_with("bad.urdf: malformed URDF"), "{m}");
}

#[test]
fn missing_parent_and_child_links() {
    let m = message(&format!(
        "{WHEEL_PAIR}<link name='x'/><joint name='j' type='fixed'><parent link='nowhere'/><child link='x'/></joint>"
    ));
    assert!(
        m.contains("joint 'j' names parent link 'nowhere'")
            && m.contains("<link name=\"nowhere\"/>"),
        "{m}"
    );
    let m = message(&format!("{WHEEL_PAIR}<joint name='j' type='fixed'><parent link='base_link'/><child link='ghost'/></joint>"));
    assert!(m.contains("child link 'ghost'"), "{m}");
}

#[test]
fn cycles_and_two_parents() {
    let m = message(
        "<link name='a'/><link name='b'/>\
         <joint name='ab' type='fixed'><parent link='a'/><child link='b'/></joint>\
         <joint name='ba' type='fixed'><parent link='b'/><child link='a'/></joint>",
    );
    assert!(
        m.contains("cycle") && m.contains('a') && m.contains('b'),
        "{m}"
    );
    let m = message(&format!(
        "{WHEEL_PAIR}<link name='x'/>\
         <joint name='j1' type='fixed'><parent link='base_link'/><child link='x'/></joint>\
         <joint name='j2' type='fixed'><parent link='wl'/><child link='x'/></joint>"
    ));
    assert!(
        m.contains("link 'x' is the child of joints 'j1' and 'j2'"),
        "{m}"
    );
}

#[test]
fn non_positive_mass_on_a_moving_body() {
    let body = WHEEL_PAIR.replacen("<mass value=\"1\"/>", "<mass value=\"0\"/>", 1);
    let m = message(&body.replacen(
        "<inertia ixx=\"0.01\" ixy=\"0\" ixz=\"0\" iyy=\"0.02\" iyz=\"0\" izz=\"0.01\"/>",
        "<inertia ixx=\"0\" ixy=\"0\" ixz=\"0\" iyy=\"0\" iyz=\"0\" izz=\"0\"/>",
        1,
    ));
    assert!(
        m.contains("link 'wl' moves (joint 'left')") && m.contains("mass value"),
        "{m}"
    );
    let m = message(&WHEEL_PAIR.replacen("<mass value=\"20\"/>", "<mass value=\"-3\"/>", 1));
    assert!(m.contains("base_link") && m.contains("-3"), "{m}");
}

#[test]
fn a_massless_root_fixed_to_a_real_base_is_normal() {
    let body = format!(
        "<link name='base_footprint'/><joint name='fp' type='fixed'><parent link='base_footprint'/><child link='base_link'/><origin xyz='0 0 0.1'/></joint>{WHEEL_PAIR}"
    );
    let d = load(&body).expect("loads");
    assert_eq!(d.links[d.root].name, "base_footprint");
    assert!(d.roles.ground_height.abs() < 1e-12);
}

#[test]
fn non_physical_inertias() {
    // Triangle inequality broken: 0.01 + 0.01 < 0.05.
    let m = message(&WHEEL_PAIR.replacen("iyy=\"0.02\"", "iyy=\"0.05\"", 1));
    assert!(
        m.contains("link 'wl'") && m.contains("triangle inequality"),
        "{m}"
    );
    // Negative principal moment.
    let m = message(&WHEEL_PAIR.replacen("ixx=\"0.01\"", "ixx=\"-0.01\"", 1));
    assert!(m.contains("link 'wl'") && m.contains("negative"), "{m}");
    // Positive semi-definite only (a rod with zero axial inertia) on a moving body.
    let m = message(&WHEEL_PAIR.replacen("iyy=\"0.02\"", "iyy=\"0\"", 1));
    assert!(
        m.contains("link 'wl'") && m.contains("not positive definite"),
        "{m}"
    );
}

#[test]
fn wheel_pair_errors() {
    // No wheel at all.
    let m = message("<link name='base_link'><inertial><mass value='1'/><inertia ixx='1' ixy='0' ixz='0' iyy='1' iyz='0' izz='1'/></inertial></link>");
    assert!(
        m.contains("no pair of driven wheels") && m.contains("right_wheel and left_wheel roles"),
        "{m}"
    );
    // Not coaxial: the left wheel 0.1 m ahead.
    let m =
        message(&WHEEL_PAIR.replace("<origin xyz=\"0 0.25 0\"/>", "<origin xyz=\"0.1 0.25 0\"/>"));
    assert!(
        m.contains("not coaxial") && m.contains("off the axis line"),
        "{m}"
    );
    // Several candidate pairs: a second coaxial pair further back.
    let extra = WHEEL_PAIR
        .replace("name=\"wl\"", "name=\"wl2\"")
        .replace("name=\"wr\"", "name=\"wr2\"")
        .replace("link=\"wl\"", "link=\"wl2\"")
        .replace("link=\"wr\"", "link=\"wr2\"")
        .replace("name=\"left\"", "name=\"left2\"")
        .replace("name=\"right\"", "name=\"right2\"")
        .replace("0 0.25 0", "-0.4 0.25 0")
        .replace("0 -0.25 0", "-0.4 -0.25 0");
    let extra = extra
        .split("<link name=\"wl2\">")
        .nth(1)
        .map(|s| format!("<link name=\"wl2\">{s}"))
        .unwrap_or_default();
    let m = message(&format!("{WHEEL_PAIR}{extra}"));
    assert!(
        m.contains("several pairs") && m.contains("left + right") || m.contains("right + left"),
        "{m}"
    );
}

#[test]
fn unsupported_joint_types() {
    for kind in ["floating", "planar"] {
        let m = message(&format!(
            "{WHEEL_PAIR}<link name='x'><inertial><mass value='1'/><inertia ixx='1' ixy='0' ixz='0' iyy='1' iyz='0' izz='1'/></inertial></link>\
             <joint name='free' type='{kind}'><parent link='base_link'/><child link='x'/></joint>"
        ));
        assert!(
            m.contains(&format!("joint 'free' has type '{kind}'")),
            "{m}"
        );
    }
}

#[test]
fn xacro_files_are_expanded_with_their_arguments_or_refused_naming_the_install() {
    let xacro = data("tippy_mm.urdf.xacro");
    let installed = mobman::description::xacro::installed();
    if installed {
        // Expanded: the same robot as tippy_mm.urdf, its tool where the argument puts it.
        let plain = Description::from_urdf_file(data("tippy_mm.urdf")).expect("loads");
        let expanded = Description::from_urdf_file(&xacro).expect("expands");
        assert_eq!(expanded.joints.len(), plain.joints.len());
        assert_eq!(expanded.roles.arm.len(), 1);
        let tool = |d: &Description| {
            d.joints
                .iter()
                .find(|j| j.name == "tool_joint")
                .map(|j| j.origin.translation.x)
                .expect("tool joint")
        };
        assert!((tool(&expanded) - 0.3).abs() < 1e-12);
        let overrides = RoleOverrides {
            xacro_args: vec!["tool_offset:=0.25".into()],
            ..RoleOverrides::default()
        };
        let shorter = Description::from_urdf_file_with(&xacro, &overrides).expect("expands");
        assert!((tool(&shorter) - 0.25).abs() < 1e-12);
        // An argument that is not name:=value, and a file xacro cannot expand.
        let bad = RoleOverrides {
            xacro_args: vec!["tool_offset=0.25".into()],
            ..RoleOverrides::default()
        };
        let m = Description::from_urdf_file_with(&xacro, &bad)
            .expect_err("refused")
            .to_string();
        assert!(m.contains("not name:=value"), "{m}");
        let dir = tempfile::tempdir().expect("temp dir");
        let broken = dir.path().join("broken.urdf.xacro");
        std::fs::write(
            &broken,
            "<robot xmlns:xacro=\"http://www.ros.org/wiki/xacro\">${nope}</robot>",
        )
        .expect("writes");
        let m = Description::from_urdf_file(&broken)
            .expect_err("refused")
            .to_string();
        assert!(
            m.contains("broken.urdf.xacro: could not expand it with xacro"),
            "{m}"
        );
    } else if std::env::var_os("MOBMAN_REQUIRE_XACRO").is_some() {
        panic!("xacro is not installed, and MOBMAN_REQUIRE_XACRO asks for this test: pip install xacro");
    } else {
        eprintln!("xacro is not installed (pip install xacro): its expansion is not tested here");
    }
    // Without the tool, the message names the install (the variable only reaches the child).
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mobman"))
        .args(["inspect", xacro.as_str()])
        .env("MOBMAN_XACRO", "/nonexistent/xacro")
        .output()
        .expect("runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("pip install xacro"), "{stderr}");
    assert!(stderr.contains("tippy_mm.urdf.xacro"), "{stderr}");
    // A missing xacro file is a missing file.
    let m = Description::from_urdf_file("robot.urdf.xacro")
        .expect_err("refused")
        .to_string();
    assert!(m.contains("cannot read the file"), "{m}");
    let m = Description::from_urdf_file("/nonexistent/robot.urdf")
        .expect_err("refused")
        .to_string();
    assert!(m.starts_with("/nonexistent/robot.urdf: cannot read"), "{m}");
}

#[test]
fn named_roles_are_checked_and_suggest_a_close_name() {
    let overrides = RoleOverrides {
        right_wheel: Some(Named {
            value: "rigth".into(),
            origin: RoleOrigin::Flag("--right-wheel".into()),
        }),
        left_wheel: Some(Named {
            value: "left".into(),
            origin: RoleOrigin::Flag("--left-wheel".into()),
        }),
        ..Default::default()
    };
    let m = Description::from_urdf_str(&robot(WHEEL_PAIR), "t.urdf", &overrides)
        .expect_err("typo")
        .to_string();
    assert!(
        m.contains("--right-wheel") && m.contains("'rigth'") && m.contains("did you mean 'right'"),
        "{m}"
    );
    // Swapped sides are caught.
    let swapped = RoleOverrides {
        right_wheel: Some(Named {
            value: "left".into(),
            origin: RoleOrigin::Flag("--right-wheel".into()),
        }),
        left_wheel: Some(Named {
            value: "right".into(),
            origin: RoleOrigin::Flag("--left-wheel".into()),
        }),
        ..Default::default()
    };
    let m = Description::from_urdf_str(&robot(WHEEL_PAIR), "t.urdf", &swapped)
        .expect_err("swapped")
        .to_string();
    assert!(m.contains("−y side") && m.contains("swap"), "{m}");
}

#[test]
fn sidecar_file_names_roles_and_rejects_typos() {
    let dir = tempfile::tempdir().expect("temp dir");
    let urdf = dir.path().join("bot.urdf");
    std::fs::write(&urdf, robot(WHEEL_PAIR)).expect("write");
    let sidecar = dir.path().join("bot.mobman.toml");
    std::fs::write(
        &sidecar,
        "[roles]\nright_wheel = \"right\"\nleft_wheel = \"left\"\nwheel_radius = 0.11\n",
    )
    .expect("write");
    let d = Description::from_urdf_file(&urdf).expect("loads");
    assert!((d.roles.right_wheel.radius - 0.11).abs() < 1e-15);
    assert!(d
        .roles
        .right_wheel_source
        .to_string()
        .contains("bot.mobman.toml"));
    std::fs::write(
        &sidecar,
        "[roles]\nright_wheel = \"right\"\nleft_whel = \"left\"\n",
    )
    .expect("write");
    let m = Description::from_urdf_file(&urdf)
        .expect_err("typo")
        .to_string();
    assert!(
        m.contains("bot.mobman.toml") && m.contains("line 3") && m.contains("left_whel"),
        "{m}"
    );
}

#[test]
fn realistic_description_roles() {
    let d = Description::from_urdf_file(common::data("realistic_mm.urdf")).expect("loads");
    let r = &d.roles;
    let name = |j: usize| d.joints[j].name.as_str();
    assert_eq!(name(r.right_wheel.joint), "wheel_right_joint");
    assert_eq!(name(r.left_wheel.joint), "wheel_left_joint");
    assert!((r.right_wheel.radius - 0.033).abs() < 1e-15);
    assert_eq!(
        r.casters
            .iter()
            .map(|&l| d.links[l].name.as_str())
            .collect::<Vec<_>>(),
        ["caster_back_link"]
    );
    assert_eq!(
        r.arm.iter().map(|&j| name(j)).collect::<Vec<_>>(),
        ["joint1", "joint2", "joint3", "joint4"]
    );
    assert_eq!(
        r.end_effector.map(|l| d.links[l].name.as_str()),
        Some("end_effector_link")
    );
    assert_eq!(
        r.other_joints.iter().map(|&j| name(j)).collect::<Vec<_>>(),
        ["gripper"]
    );
    let model = mobman::model::Model::new(&d);
    // The right wheel's axis points to −y: a positive rate drives it backwards.
    assert_eq!(model.wheels[0].forward_sign, -1.0);
    assert_eq!(model.wheels[1].forward_sign, 1.0);
    // The mimic joint follows the gripper in S(q).
    let s = mobman::nonholonomic::constraint_basis(&model, &model.neutral());
    let sub = model.coordinate_index("gripper_sub").expect("coordinate");
    let gripper_column = model
        .reduced_names
        .iter()
        .position(|n| n == "gripper")
        .expect("column");
    assert_eq!(s[(sub, gripper_column)], 1.0);
}
