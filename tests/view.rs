//! `mobman view`: the page of a three-plant run is self-contained, and a real browser (headless
//! Chromium) draws it: each plant's robot in its colour where it should be, moved between the
//! first and the last frame, with no error on the page.
//!
//! The browser part needs Chromium (Debian's `chromium`; `MOBMAN_CHROMIUM` names another
//! binary). Without it the test says it skipped, unless `MOBMAN_REQUIRE_CHROMIUM=1` (CI, which
//! installs it) makes that a failure.

mod common;

use mobman::plant::PlantKind;
use mobman::simulation::Scenario;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The plants' colours in every figure (`plot::plant_colour`): analytic, rapier, slip.
const COLOURS: [(PlantKind, [u8; 3]); 3] = [
    (PlantKind::Analytic, [31, 119, 180]),
    (PlantKind::Rapier, [44, 160, 44]),
    (PlantKind::Slip, [255, 127, 14]),
];

/// The large platform's drive on the three plants, cut to `duration`, in `dir/<plant>`.
fn three_plant_run(dir: &Path, duration: f64) {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/big_drive.toml");
    let mut s = Scenario::load(path).expect("loads");
    s.config.simulation.duration = duration;
    for (plant, _) in COLOURS {
        let outcome = s.run(plant, false).expect("runs");
        assert_eq!(outcome.summary.failure, None);
        mobman::simulation::write_outputs(&outcome, &dir.join(plant.name())).expect("writes");
    }
}

fn chromium() -> Option<PathBuf> {
    if let Ok(named) = std::env::var("MOBMAN_CHROMIUM") {
        return Some(PathBuf::from(named));
    }
    ["chromium", "chromium-browser", "google-chrome"]
        .iter()
        .find_map(|name| {
            let ok = Command::new(name)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success());
            ok.then(|| PathBuf::from(name))
        })
}

/// [`chromium`], or `None` after saying that the browser part is skipped (a failure when
/// `MOBMAN_REQUIRE_CHROMIUM` is set: CI installs it).
fn chromium_or_skip() -> Option<PathBuf> {
    let found = chromium();
    if found.is_none() {
        assert!(
            std::env::var("MOBMAN_REQUIRE_CHROMIUM").is_err(),
            "MOBMAN_REQUIRE_CHROMIUM is set but no chromium was found"
        );
        eprintln!("skipped the browser part: no chromium (apt-get install chromium)");
    }
    found
}

/// Chromium headless on the page with `query`, with a fresh profile in `profile`; `action` is
/// `--screenshot=FILE` or `--dump-dom`. Returns standard output.
fn browse(chromium: &Path, profile: &Path, page: &Path, query: &str, action: &str) -> String {
    let url = format!("file://{}?{query}", page.display());
    let out = Command::new(chromium)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--enable-unsafe-swiftshader",
            "--use-angle=swiftshader",
            "--window-size=1200,800",
            "--virtual-time-budget=20000",
            "--hide-scrollbars",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(action)
        .arg(&url)
        .output()
        .expect("chromium starts");
    assert!(
        out.status.success(),
        "chromium failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The page's status element in a dumped DOM: "ready: …" once drawn, "error: …" on any error
/// or rejection.
fn page_status(dom: &str) -> &str {
    dom.split("id=\"status\"")
        .nth(1)
        .and_then(|rest| rest.split("</div>").next())
        .unwrap_or("")
}

/// Per plant: how many pixels have its colour, and their centroid.
fn plant_pixels(png: &Path) -> Vec<(usize, [f64; 2])> {
    let image = image::open(png).expect("a PNG").to_rgb8();
    COLOURS
        .iter()
        .map(|(_, c)| {
            let (mut n, mut sx, mut sy) = (0usize, 0.0, 0.0);
            for (x, y, p) in image.enumerate_pixels() {
                let d: i32 = (0..3)
                    .map(|i| (i32::from(p[i]) - i32::from(c[i])).abs())
                    .sum();
                if d <= 9 {
                    n += 1;
                    sx += f64::from(x);
                    sy += f64::from(y);
                }
            }
            (n, [sx / n.max(1) as f64, sy / n.max(1) as f64])
        })
        .collect()
}

#[test]
fn a_three_plant_run_is_one_offline_page_that_a_browser_draws() {
    let dir = tempfile::tempdir().expect("temp dir");
    three_plant_run(dir.path(), 1.0);
    let page = dir.path().join("view.html");
    let out = Command::new(env!("CARGO_BIN_EXE_mobman"))
        .arg("view")
        .arg(dir.path())
        .arg("--out")
        .arg(&page)
        .output()
        .expect("runs");
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("3 runs, 61 frames at 60 per second"),
        "{text}"
    );
    let html = std::fs::read_to_string(&page).expect("page");
    // Self-contained: nothing is fetched.
    for fetch in ["<script src", "<link ", "@import", "url(http"] {
        assert!(!html.contains(fetch), "the page fetches: {fetch}");
    }
    assert!(
        html.contains("three.js 0.187.0"),
        "the embedded three.js is named"
    );
    assert!(html.len() < 4_000_000, "{} bytes", html.len());

    let Some(chromium) = chromium_or_skip() else {
        return;
    };
    let profile = tempfile::tempdir().expect("profile");
    let query = "side=1&flat=1&play=0";
    let dom = browse(
        &chromium,
        profile.path(),
        &page,
        &format!("{query}&frame=last"),
        "--dump-dom",
    );
    let status = page_status(&dom);
    assert!(
        status.contains("data-ready=\"1\"") && status.contains("ready: 61 frames"),
        "the page did not get ready: {status}"
    );
    assert!(
        !status.contains("error"),
        "the page logged an error: {status}"
    );
    let mut shots = Vec::new();
    for frame in ["first", "last"] {
        let png = dir.path().join(format!("{frame}.png"));
        browse(
            &chromium,
            profile.path(),
            &page,
            &format!("{query}&frame={frame}"),
            &format!("--screenshot={}", png.display()),
        );
        shots.push(plant_pixels(&png));
    }
    let (first, last) = (&shots[0], &shots[1]);
    for (k, (plant, _)) in COLOURS.iter().enumerate() {
        // Drawn: the robot covers thousands of pixels of its colour in both frames.
        assert!(
            first[k].0 > 2000 && last[k].0 > 2000,
            "{plant}: {first:?} {last:?}"
        );
        // It moved (0.4 m forward in the second): its pixels' centroid by tens of pixels.
        let moved = (first[k].1[0] - last[k].1[0]).hypot(first[k].1[1] - last[k].1[1]);
        assert!(moved > 20.0, "{plant} moved {moved} px");
    }
    // Side by side, three distinct robots: their centroids far apart.
    for a in 0..3 {
        for b in 0..a {
            let apart = (last[a].1[0] - last[b].1[0]).hypot(last[a].1[1] - last[b].1[1]);
            assert!(apart > 100.0, "plants {a} and {b} overlap: {last:?}");
        }
    }
}

#[test]
fn the_page_follows_the_library_poses_the_gif_draws_with() {
    // The page's poses are `plot::poses::RunPoses` (tested against forward kinematics in its
    // module); a run whose plant logs its tilt and height carries them into the page's data.
    let dir = tempfile::tempdir().expect("temp dir");
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/ch4_sim1.toml");
    let mut s = Scenario::load(path).expect("loads");
    s.config.simulation.duration = 0.2;
    let o = s.run(PlantKind::Rapier, false).expect("runs");
    mobman::simulation::write_outputs(&o, dir.path()).expect("writes");
    let page = dir.path().join("view.html");
    let stats = mobman::plot::view::view(dir.path(), &page).expect("writes");
    assert_eq!((stats.runs, stats.frames), (1, 13));
    assert!(o.log.column("base_z").is_some() && o.log.column("base_pitch").is_some());
    // A folder without a run is an error that says so.
    let empty = tempfile::tempdir().expect("temp dir");
    let e = mobman::plot::view::view(empty.path(), &empty.path().join("v.html")).unwrap_err();
    assert!(e.to_string().contains("no run here"), "{e}");
}

#[test]
fn every_shipped_scenario_on_every_plant_has_its_page() {
    // Each scenario's first 0.3 s on the three plants, in one page per scenario.
    for path in common::shipped_scenarios() {
        let dir = tempfile::tempdir().expect("temp dir");
        let mut s = Scenario::load(&path).expect("loads");
        s.config.simulation.duration = 0.3;
        for plant in PlantKind::ALL {
            let o = s.run(plant, false).expect("runs");
            mobman::simulation::write_outputs(&o, &dir.path().join(plant.name())).expect("writes");
        }
        let page = dir.path().join("view.html");
        let stats = mobman::plot::view::view(dir.path(), &page)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!((stats.runs, stats.frames), (3, 19), "{}", path.display());
        let html = std::fs::read_to_string(&page).expect("page");
        assert!(html.contains("\"tracks\""), "{}", path.display());
    }
}

#[test]
fn a_robot_that_tips_over_on_rapier_is_drawn_on_its_side() {
    // The tipping reach on Rapier, told to go on after the tip-over: the platform ends tilted,
    // and the page's root pose at its last frame carries that tilt (roll, pitch and height).
    use base64::Engine;
    let dir = tempfile::tempdir().expect("temp dir");
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/tippy_reach.toml");
    let mut s = Scenario::load(path).expect("loads");
    s.config.simulation.on_model_violation = mobman::simulation::OnModelViolation::Warn;
    let o = s.run(PlantKind::Rapier, false).expect("runs");
    assert!(!o.summary.model_violations.is_empty(), "it tips");
    mobman::simulation::write_outputs(&o, dir.path()).expect("writes");
    let page = dir.path().join("view.html");
    mobman::plot::view::view(dir.path(), &page).expect("writes");
    let html = std::fs::read_to_string(&page).expect("page");
    let start = html
        .find("<script id=\"scene\" type=\"application/json\">")
        .expect("scene")
        + "<script id=\"scene\" type=\"application/json\">".len();
    let end = start + html[start..].find("</script>").expect("end");
    let scene: serde_json::Value = serde_json::from_str(&html[start..end]).expect("json");
    let track = &scene["tracks"][0];
    let bodies = track["bodies"].as_u64().expect("bodies") as usize;
    let root = track["root"].as_u64().expect("root") as usize;
    let bytes = base64::engine::general_purpose::STANDARD
        .decode(track["poses"].as_str().expect("poses"))
        .expect("base64");
    let poses: Vec<f32> = bytes
        .chunks_exact(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    let frames = scene["frames"].as_u64().expect("frames") as usize;
    assert_eq!(poses.len(), frames * bodies * 7);
    let at = |frame: usize| {
        let o = (frame * bodies + root) * 7;
        let q = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            f64::from(poses[o + 6]),
            f64::from(poses[o + 3]),
            f64::from(poses[o + 4]),
            f64::from(poses[o + 5]),
        ));
        // The angle between the platform's z axis and the vertical.
        let up = q * nalgebra::Vector3::z();
        (up.z.clamp(-1.0, 1.0).acos(), f64::from(poses[o + 2]))
    };
    let (tilt_start, _) = at(0);
    let (tilt_end, _) = at(frames - 1);
    assert!(tilt_start < 0.05, "level at the start: {tilt_start} rad");
    assert!(tilt_end > 0.3, "tipped at the end: {tilt_end} rad");
    // The same tilt as the log's last row (roll and pitch of the root frame, ZYX).
    let last = o.log.rows.len() - 1;
    let (roll, pitch) = (
        o.log.column("base_roll").expect("roll")[last],
        o.log.column("base_pitch").expect("pitch")[last],
    );
    let logged = (roll.cos() * pitch.cos()).clamp(-1.0, 1.0).acos();
    assert!(
        (logged - tilt_end).abs() < 1e-3,
        "{logged} against {tilt_end}"
    );
}

#[test]
fn a_hostile_scenario_name_cannot_end_or_comment_out_the_pages_script() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/big_drive.toml");
    let mut s = Scenario::load(path).expect("loads");
    s.config.simulation.duration = 0.5;
    let hostile = "x<!--<script>y</script>z\u{2028}";
    s.config.name = hostile.to_string();
    let outcome = s.run(PlantKind::Analytic, false).expect("runs");
    mobman::simulation::write_outputs(&outcome, dir.path()).expect("writes");
    let page = dir.path().join("view.html");
    mobman::plot::view::view(dir.path(), &page).expect("a page");
    let html = std::fs::read_to_string(&page).expect("page");
    let data = html
        .split("<script id=\"scene\" type=\"application/json\">")
        .nth(1)
        .and_then(|rest| rest.split("</script>").next())
        .expect("the scene element");
    // No `<` at all in the data: nothing in it opens a comment or ends the element.
    assert!(!data.contains('<'), "{}", &data[..data.len().min(300)]);
    let scene: serde_json::Value = serde_json::from_str(data).expect("the data is JSON");
    assert_eq!(
        scene["title"].as_str().map(|t| t.contains(hostile)),
        Some(true)
    );
    let Some(chromium) = chromium_or_skip() else {
        return;
    };
    let profile = tempfile::tempdir().expect("profile");
    let dom = browse(
        &chromium,
        profile.path(),
        &page,
        "side=1&flat=1&play=0&frame=last",
        "--dump-dom",
    );
    let status = page_status(&dom);
    assert!(
        status.contains("data-ready=\"1\"") && !status.contains("error"),
        "the page did not get ready: {status}"
    );
    // The name is shown as text, never parsed as markup.
    assert!(
        !dom.contains("<script>y</script>"),
        "the name became markup"
    );
}
