//! A redundant prismatic arm respects its limits (issue 32, item 5): a lift and four telescoping
//! stages reaching out farther than one stage can, under both weightings, on the three plants.

use mobman::plant::PlantKind;
use mobman::simulation::{RunFailure, Scenario, ScenarioFile};

/// The Chapter 4 platform with a lift (0–0.6 m) and four telescoping stages along x (0–0.13 m
/// each, the distal ones lighter), its URDF written into `dir`.
fn telescope(dir: &std::path::Path) -> std::path::PathBuf {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/urdf/report_ch4.urdf")).expect("URDF");
    let (start, end) = (
        text.find(r#"<link name="link1">"#).expect("link1"),
        text.find(r#"<link name="tool"/>"#).expect("tool"),
    );
    let mut arm = String::from(
        r#"<link name="lift"><inertial><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="joint_lift" type="prismatic"><parent link="base_link"/><child link="lift"/>
    <origin xyz="0.3 0 0.3"/><axis xyz="0 0 1"/><limit lower="0" upper="0.6" effort="500" velocity="1"/></joint>
"#,
    );
    let mut parent = "lift".to_string();
    for (k, mass) in [1.2, 0.9, 0.6, 0.3].iter().enumerate() {
        let x = if k == 0 { 0.05 } else { 0.0 };
        arm += &format!(
            r#"<link name="stage{k}"><inertial><origin xyz="0.1 0 0"/><mass value="{mass}"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.004"/></inertial></link>
  <joint name="joint_arm_l{k}" type="prismatic"><parent link="{parent}"/><child link="stage{k}"/>
    <origin xyz="{x} 0 0"/><axis xyz="1 0 0"/><limit lower="0" upper="0.13" effort="100" velocity="0.5"/></joint>
"#
        );
        parent = format!("stage{k}");
    }
    let text = format!("{}{arm}{}", &text[..start], &text[end..]).replace(
        r#"<parent link="link3"/>"#,
        &format!(r#"<parent link="{parent}"/>"#),
    );
    let path = dir.join("telescope.urdf");
    std::fs::write(&path, text).expect("write");
    path
}

/// A reach of 0.2 m out and 0.2 m up over 4 s, from the stages 30 mm out.
fn reach(urdf: &std::path::Path, weighting: &str, limit_margin: f64) -> Scenario {
    let text = format!(
        "name = \"telescope_reach\"\n[robot]\nurdf = \"{}\"\n[controller]\nkind = \"task_space\"\n\
         k1 = [10.0, 10.0, 10.0]\nk2 = [25.0, 25.0, 25.0]\nweighting = \"{weighting}\"\n\
         posture_frequency = 2.0\nlimit_margin = {limit_margin}\n[trajectory]\nrelative = true\n\
         x = [{{ kind = \"ramp\", rate = 0.05 }}]\nz = [{{ kind = \"ramp\", rate = 0.05 }}]\n\
         [initial]\nbase = [0.0, 0.0, 0.0]\njoints = {{ joint_lift = 0.2, joint_arm_l0 = 0.03, \
         joint_arm_l1 = 0.03, joint_arm_l2 = 0.03, joint_arm_l3 = 0.03 }}\n[simulation]\n\
         duration = 4.0\ncontrol_period = 0.001\nplant_step = 0.001\n",
        urdf.display()
    );
    let config = ScenarioFile::parse(&text).expect("parses");
    Scenario::from_config(config, "telescope_reach.toml", std::path::Path::new(".")).expect("loads")
}

#[test]
fn a_telescoping_arm_reaches_out_with_no_stage_past_its_limit_under_either_weighting() {
    let dir = tempfile::tempdir().expect("temp dir");
    let urdf = telescope(dir.path());
    for weighting in ["inertia", "identity"] {
        let scenario = reach(&urdf, weighting, 0.1);
        for plant in PlantKind::ALL {
            let outcome = scenario.run(plant, false).expect("runs");
            let s = &outcome.summary;
            assert_eq!(s.failure, None, "{weighting} on {plant}");
            assert!(s.model_violations.is_empty(), "{weighting} on {plant}");
            assert!(
                s.rms_error < 5e-3,
                "{weighting} on {plant}: {}",
                s.rms_error
            );
            for k in 0..4 {
                let column = outcome
                    .log
                    .column(&format!("joint_arm_l{k}"))
                    .expect("a stage");
                let most = column.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                assert!(
                    most <= 0.13,
                    "{weighting} on {plant}: stage {k} at {most} m"
                );
            }
        }
    }
}

#[test]
fn without_a_limit_margin_the_lightest_stage_takes_the_reach_and_passes_its_limit() {
    // What the weighted least norm prevents: the inertia weighting gives the motion to the
    // stage that moves the least mass, and the task drives it through its stop.
    let dir = tempfile::tempdir().expect("temp dir");
    let scenario = reach(&telescope(dir.path()), "inertia", 0.0);
    let outcome = scenario.run(PlantKind::Analytic, false).expect("runs");
    match outcome.summary.failure {
        Some(RunFailure::JointLimit { ref joint, .. }) => assert_eq!(joint, "joint_arm_l3"),
        ref other => panic!("{other:?}"),
    }
}
