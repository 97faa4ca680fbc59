//! `mobman sweep`: every grid point runs, a failure is a row, the file is the same whatever
//! the thread count, and typos in a sweep file are errors with their line.

use mobman::sweep::{run_sweep, Sweep};
use std::path::Path;

/// A sweep of the Chapter 5 scenario cut to `duration` seconds, written beside a copy of it.
fn sweep_file(dir: &Path, duration: f64, grid: &str) -> std::path::PathBuf {
    sweep_of("ch5_sim1", "duration = 12.0", dir, duration, grid)
}

fn sweep_of(
    name: &str,
    duration_line: &str,
    dir: &Path,
    duration: f64,
    grid: &str,
) -> std::path::PathBuf {
    let root = env!("CARGO_MANIFEST_DIR");
    let scenario = std::fs::read_to_string(format!("{root}/scenarios/{name}.toml"))
        .expect("read")
        .replace("../urdf/", &format!("{root}/urdf/"))
        .replace(duration_line, &format!("duration = {duration}"));
    std::fs::write(dir.join("ch5.toml"), scenario).expect("write");
    let path = dir.join("sweep.toml");
    std::fs::write(
        &path,
        format!("scenario = \"ch5.toml\"\nmetric = \"rms_error\"\n[grid]\n{grid}"),
    )
    .expect("write");
    path
}

#[test]
fn a_sweep_runs_every_point_keeps_failures_as_rows_and_ignores_the_thread_count() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = sweep_file(
        dir.path(),
        1.5,
        "plant = [\"analytic\", \"slip\"]\nmu = [0.2, 0.8]\nspeed = [1.0, 60.0]\n",
    );
    let sweep = Sweep::load(&path).expect("loads");
    assert_eq!(sweep.variations().len(), 8);
    let one = run_sweep(&sweep, &dir.path().join("one"), 1, false).expect("runs");
    let two = run_sweep(&sweep, &dir.path().join("two"), 2, false).expect("runs");
    for (a, b) in one.iter().zip(&two) {
        assert_eq!((&a.variation, &a.failure), (&b.variation, &b.failure));
        let bits = |r: &mobman::sweep::Row| {
            mobman::sweep::Metrics::names()
                .iter()
                .map(|m| r.metrics.get(m).map(f64::to_bits))
                .collect::<Vec<_>>()
        };
        assert_eq!(bits(a), bits(b), "run {}", a.variation.index);
    }
    let text = |d: &str| std::fs::read(dir.path().join(d).join("sweep.csv")).expect("csv");
    assert_eq!(
        text("one"),
        text("two"),
        "sweep.csv is the same on 1 and 2 threads"
    );
    assert!(dir.path().join("one/sweep.png").exists());
    // 60 times faster is beyond the robot: those runs stop early and are rows with the reason.
    for row in &one {
        let fast = row.variation.speed > 1.0;
        assert_eq!(row.failure.is_some(), fast, "{:?}", row.variation);
        if !fast {
            let rms = row.metrics.rms_error.expect("defined");
            assert!(rms > 0.0 && rms < 0.05);
        }
    }
    let csv = String::from_utf8(text("one")).expect("utf8");
    assert_eq!(csv.lines().count(), 9);
    assert!(csv
        .lines()
        .next()
        .expect("header")
        .starts_with("index,plant,mu,speed"));
}

#[test]
fn sweep_file_typos_name_the_key_and_line() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = sweep_file(dir.path(), 1.0, "plnt = [\"slip\"]\n");
    let message = Sweep::load(&path)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        message.contains("sweep.toml") && message.contains("plnt") && message.contains("line 4"),
        "{message}"
    );
    let path = sweep_file(dir.path(), 1.0, "mu = [-0.1]\n");
    let message = Sweep::load(&path)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(message.contains("[grid] mu"), "{message}");
}

#[test]
fn a_gain_scale_makes_every_loop_that_much_faster() {
    // Chapter 3's channels are critically damped at 5 rad/s; twice the gains (K1 × 2, K2 × 4)
    // put them at 10 rad/s, so the error settles in about half the time.
    let dir = tempfile::tempdir().expect("temp dir");
    let path = sweep_of(
        "ch3_sim1",
        "duration = 10.0",
        dir.path(),
        4.0,
        "gain_scale = [1.0, 2.0]\n",
    );
    let rows = run_sweep(&Sweep::load(&path).expect("loads"), dir.path(), 1, false).expect("runs");
    let settle = |i: usize| rows[i].metrics.convergence_time_10mm.expect("settles");
    let ratio = settle(1) / settle(0);
    assert!(
        (0.4..0.65).contains(&ratio),
        "settles at {} s against {} s",
        settle(1),
        settle(0)
    );
}

#[test]
fn shards_merge_into_the_sweep_of_one_machine() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = sweep_file(
        dir.path(),
        1.0,
        "plant = [\"analytic\", \"slip\"]\nmu = [0.2, 0.5, 0.8]\n",
    );
    let sweep = Sweep::load(&path).expect("loads");
    run_sweep(&sweep, &dir.path().join("whole"), 2, false).expect("runs");
    let mut shards = Vec::new();
    for k in 0..4 {
        let out = dir.path().join(format!("shard_{k}"));
        let shard = format!("{k}/4").parse().expect("shard");
        let rows = mobman::sweep::run_sweep_with(&sweep, &out, 1, false, false, Some(shard))
            .expect("runs");
        assert!(rows.iter().all(|r| r.variation.index % 4 == k));
        shards.push(out);
    }
    let merged = dir.path().join("merged");
    mobman::sweep::merge(&shards, &merged).expect("merges");
    assert_eq!(
        std::fs::read(merged.join("sweep.csv")).expect("merged"),
        std::fs::read(dir.path().join("whole/sweep.csv")).expect("whole"),
        "the merged shards are byte-identical to the whole sweep"
    );
    assert!(merged.join("sweep.png").exists());
    // A missing shard is named.
    let message = mobman::sweep::merge(&shards[..3], &dir.path().join("bad"))
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(message.contains("in no shard"), "{message}");
    // The Slurm job array: one task per shard and a merge that waits for them all.
    let slurm = mobman::sweep::slurm_scripts(
        &path,
        &dir.path().join("cluster"),
        4,
        Path::new("/usr/bin/mobman"),
    )
    .expect("writes");
    let array = std::fs::read_to_string(slurm.join("array.sh")).expect("array");
    assert!(
        array.contains("#SBATCH --array=0-3")
            && array.contains("--shard \"${SLURM_ARRAY_TASK_ID}\"/4"),
        "{array}"
    );
    let submit = std::fs::read_to_string(slurm.join("submit.sh")).expect("submit");
    assert!(
        submit.contains("--dependency=afterok:\"${array}\""),
        "{submit}"
    );
    let merge = std::fs::read_to_string(slurm.join("merge.sh")).expect("merge");
    assert!(merge.contains("sweep merge") && merge.contains("shard_3"));
}

#[test]
fn a_sweep_figure_is_one_panel_per_platform_law_on_a_log_axis_in_the_plants_colours() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = sweep_file(
        dir.path(),
        0.5,
        "plant = [\"analytic\", \"slip\"]\nmu = [0.4, 0.8]\nplatform = [\"pd\", \"sliding_mode\"]\n",
    );
    let sweep = Sweep::load(&path).expect("loads");
    let rows = run_sweep(&sweep, dir.path(), 2, false).expect("runs");
    let panels = mobman::sweep::figure(&sweep, &rows);
    let titles: Vec<&str> = panels.iter().map(|p| p.title.as_str()).collect();
    assert_eq!(titles, ["platform pd", "platform sliding mode"]);
    for panel in &panels {
        assert!(panel.log_y, "{}", panel.title);
        // One line per plant (μ is the x axis), each in its plant's colour.
        let labels: Vec<&str> = panel.series.iter().map(|s| s.label.as_str()).collect();
        assert_eq!(labels, ["analytic", "slip"], "{}", panel.title);
        let colours: Vec<Option<usize>> = panel.series.iter().map(|s| s.colour).collect();
        let expected = [
            mobman::plot::plant_colour(mobman::plant::PlantKind::Analytic),
            mobman::plot::plant_colour(mobman::plant::PlantKind::Slip),
        ];
        assert_eq!(colours, expected.map(Some), "{}", panel.title);
        // The metric's own values (mm), not their logarithm.
        assert!(panel
            .series
            .iter()
            .flat_map(|s| &s.points)
            .all(|p| p.1 > 0.0 && p.1 < 50.0));
    }
    assert!(dir.path().join("sweep.png").exists() && dir.path().join("sweep.svg").exists());
}

#[test]
fn a_grade_axis_tilts_the_ground_and_its_rows_say_where_the_no_slip_model_stops_holding() {
    // The report's robot parked on μ = 0.3 (scenarios/terrain/grade_slide.toml, cut to 0.3 s):
    // on a 10 % grade it holds; on 50 %, steeper than μ allows, the no-slip plant stops at
    // once with its typed traction failure, a row with its kind.
    let dir = tempfile::tempdir().expect("temp dir");
    let root = env!("CARGO_MANIFEST_DIR");
    let scenario = std::fs::read_to_string(format!("{root}/scenarios/terrain/grade_slide.toml"))
        .expect("read")
        .replace("../../urdf/", &format!("{root}/urdf/"))
        .replace("duration = 2.0", "duration = 0.3");
    std::fs::write(dir.path().join("slide.toml"), scenario).expect("write");
    let path = dir.path().join("sweep.toml");
    std::fs::write(
        &path,
        "scenario = \"slide.toml\"\nmetric = \"slip_max\"\nx = \"grade\"\n[grid]\n\
         plant = [\"analytic\", \"slip\"]\ngrade = [0.1, 0.5]\n",
    )
    .expect("write");
    let sweep = Sweep::load(&path).expect("loads");
    let rows = run_sweep(&sweep, &dir.path().join("out"), 2, false).expect("runs");
    let grades: Vec<_> = rows.iter().map(|r| r.variation.grade).collect();
    assert_eq!(grades, [Some(0.1), Some(0.5), Some(0.1), Some(0.5)]);
    use mobman::simulation::FailureKind;
    let kinds: Vec<_> = rows
        .iter()
        .map(|r| r.failure.as_ref().map(|f| f.kind))
        .collect();
    assert_eq!(kinds, [None, Some(FailureKind::TractionLost), None, None]);
    // The slip plant slides on 50 % (1 m/s by 0.3 s) and on 10 % only settles onto its tyres
    // (a few mm/s as they deflect, the study's threshold of sliding is 1 cm/s).
    let slip = |i: usize| rows[i].metrics.slip_max.expect("a slip plant's slip");
    assert!(
        slip(2) < 0.01 && slip(3) > 0.5,
        "{} and {} m/s",
        slip(2),
        slip(3)
    );
    let csv = std::fs::read_to_string(dir.path().join("out/sweep.csv")).expect("csv");
    let header = csv.lines().next().expect("header");
    assert!(header.split(',').any(|c| c == "grade"), "{header}");

    // A scenario without a [terrain] table gets one with the swept grade.
    let path = sweep_file(dir.path(), 1.0, "grade = [0.05]\n");
    let sweep = Sweep::load(&path).expect("loads");
    let v = &sweep.variations()[0];
    let s = sweep.scenario(v).expect("builds");
    assert_eq!(s.config.terrain.as_ref().map(|t| t.grade), Some(0.05));
    let bad = sweep_file(dir.path(), 1.0, "grade = [1.5]\n");
    let message = Sweep::load(&bad)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(message.contains("[grid] grade"), "{message}");
}
