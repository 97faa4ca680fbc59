//! A run or a sweep stopped by a signal, sent to a real child process, keeps what it has: the
//! run its log so far, a summary that says `interrupted` and its figures, with a non-zero exit;
//! the sweep its finished rows, and `--resume` completes it into the file an uninterrupted
//! sweep writes.

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn mobman() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mobman"))
}

fn signal(pid: u32, name: &str) {
    let status = Command::new("kill")
        .args([&format!("-{name}"), &pid.to_string()])
        .status()
        .expect("kill runs");
    assert!(status.success());
}

/// A copy of a shipped scenario with `duration`, in `dir`.
fn scenario(dir: &Path, name: &str, from: &str, duration: f64) -> String {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/scenarios/{name}.toml"))
        .expect("read")
        .replace("../urdf/", &format!("{root}/urdf/"))
        .replace(from, &format!("duration = {duration}"));
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("write");
    path.display().to_string()
}

/// Waits until `path` exists (the child has started writing), at most 60 s.
fn wait_for(path: &Path) {
    let start = Instant::now();
    while !path.exists() {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "{} never appeared",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn an_interrupted_run_keeps_its_log_summary_and_figures() {
    let dir = tempfile::tempdir().expect("temp dir");
    let path = scenario(dir.path(), "ch4_sim1", "duration = 12.0", 3600.0);
    let out = dir.path().join("out");
    let child = mobman()
        .args(["run", &path, "--plant", "rapier", "--allow-large", "--out"])
        .arg(&out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    std::thread::sleep(Duration::from_millis(1500));
    signal(child.id(), "INT");
    let sent = Instant::now();
    let result = child.wait_with_output().expect("ends");
    // Stopped at its next step; what remains is writing the summary and the figures of the
    // 1.5 s it ran.
    assert!(
        sent.elapsed() < Duration::from_secs(3),
        "took {:?} to stop",
        sent.elapsed()
    );
    assert!(
        !result.status.success(),
        "an interrupted run exits non-zero"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).expect("summary"))
            .expect("json");
    assert_eq!(summary["failure"]["kind"], "interrupted", "{summary}");
    assert!(summary["failure"]["t"].as_f64().expect("its time") > 0.0);
    assert_eq!(
        result.status.code(),
        Some(130),
        "an interrupted run exits with 130"
    );
    let rows = std::fs::read_to_string(out.join("log.csv"))
        .expect("log")
        .lines()
        .count();
    assert!(rows > 100, "{rows} rows kept");
    assert!(out.join("xy_tracking.png").exists() && out.join("signals.json").exists());
}

#[test]
fn an_interrupted_sweep_keeps_its_rows_and_resumes_into_the_same_file() {
    let dir = tempfile::tempdir().expect("temp dir");
    let scenario = scenario(dir.path(), "ch5_sim1", "duration = 12.0", 3.0);
    let sweep = dir.path().join("sweep.toml");
    std::fs::write(
        &sweep,
        format!(
            "scenario = \"{scenario}\"\n[grid]\nplant = [\"slip\"]\nmu = [0.1, 0.2, 0.3, 0.4, 0.6, 0.8]\n"
        ),
    )
    .expect("write");
    let run = |out: &Path, resume: bool| {
        let mut c = mobman();
        c.args([
            "sweep",
            &sweep.display().to_string(),
            "--threads",
            "1",
            "--out",
        ])
        .arg(out)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
        if resume {
            c.arg("--resume");
        }
        c
    };
    // The reference: the whole sweep at once.
    let whole = dir.path().join("whole");
    let status = run(&whole, false).status().expect("runs");
    assert!(status.success());
    // Interrupted after its first row, then resumed.
    let part = dir.path().join("part");
    let child = run(&part, false).spawn().expect("starts");
    let csv = part.join("sweep.csv");
    wait_for(&csv);
    let start = Instant::now();
    while std::fs::read_to_string(&csv)
        .unwrap_or_default()
        .lines()
        .count()
        < 2
    {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "no row finished"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    signal(child.id(), "TERM");
    let sent = Instant::now();
    let result = child.wait_with_output().expect("ends");
    assert!(
        sent.elapsed() < Duration::from_secs(1),
        "took {:?} to stop",
        sent.elapsed()
    );
    assert_eq!(
        result.status.code(),
        Some(130),
        "an interrupted sweep exits with 130"
    );
    let kept = mobman::sweep::read_rows(&csv).expect("sweep.csv");
    assert!((1..6).contains(&kept.len()), "{} rows kept", kept.len());
    assert!(
        kept.iter().all(|r| !r.interrupted()),
        "interrupted runs are not kept as finished"
    );
    let status = run(&part, true).status().expect("runs");
    assert!(status.success());
    assert_eq!(
        std::fs::read(&csv).expect("resumed"),
        std::fs::read(whole.join("sweep.csv")).expect("whole"),
        "the resumed sweep is the uninterrupted one"
    );
}

/// A 60 s run of the small platform on the analytic plant (60 001 rows: reading it back and
/// drawing it takes a while), made once for the tests below.
fn long_run() -> &'static (tempfile::TempDir, std::path::PathBuf, std::path::PathBuf) {
    static RUN: std::sync::OnceLock<(tempfile::TempDir, std::path::PathBuf, std::path::PathBuf)> =
        std::sync::OnceLock::new();
    RUN.get_or_init(|| {
        let dir = tempfile::tempdir().expect("temp dir");
        let path = scenario(dir.path(), "mini_drive", "duration = 8.0", 60.0);
        // Replayed open loop, the arm drifts past a joint limit: recorded, not stopped at.
        let text = std::fs::read_to_string(&path).expect("read").replace(
            "[simulation]",
            "[simulation]\non_model_violation = \"warn\"",
        );
        std::fs::write(&path, text).expect("write");
        let out = dir.path().join("long");
        let status = mobman()
            .args(["run", &path, "--no-plots", "--out"])
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .status()
            .expect("runs");
        assert!(status.success());
        (dir, out, std::path::PathBuf::from(path))
    })
}

/// Starts `args`, waits for its first line on stderr (it has started its work), sends SIGTERM
/// and returns how long it took to end after the signal, and its exit status.
fn terminated_after_start(args: &[&std::ffi::OsStr]) -> (Duration, Option<i32>, String) {
    use std::io::BufRead;
    let mut child = mobman()
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    let stderr = child.stderr.take().expect("stderr");
    let mut lines = std::io::BufReader::new(stderr).lines();
    let first = lines.next().and_then(Result::ok).unwrap_or_default();
    signal(child.id(), "TERM");
    let sent = Instant::now();
    let status = child.wait().expect("ends");
    let took = sent.elapsed();
    let rest: Vec<String> = lines.map_while(Result::ok).collect();
    (took, status.code(), format!("{first}\n{}", rest.join("\n")))
}

/// The temporary files (`.name.tmp.ext`) left in `dir`.
fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .expect("read")
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with('.') && n.contains(".tmp"))
        .collect()
}

#[test]
fn animate_view_and_plot_stop_within_a_second_of_sigterm_and_leave_no_temporary_file() {
    let (_dir, run, _) = long_run();
    for command in ["animate", "view", "plot"] {
        let (took, code, said) = terminated_after_start(&[command.as_ref(), run.as_os_str()]);
        assert!(
            took < Duration::from_secs(1),
            "{command} took {took:?} to stop: {said}"
        );
        assert_eq!(code, Some(130), "{command}: {said}");
        assert!(
            said.contains("interrupted"),
            "{command} says why it stopped: {said}"
        );
        assert_eq!(temporaries(run), Vec::<String>::new(), "{command}");
        assert!(
            !run.join("animation.gif").exists() && !run.join("view.html").exists(),
            "{command} left a half-made output"
        );
    }
}

/// Runs `command` (which writes a run into `out`), sends SIGTERM after `wait` and checks that it
/// stops within a second with status 130 and a summary that says `interrupted`.
fn stops_within_a_second_of_sigterm(command: &mut Command, wait: Duration, out: &Path) {
    let mut child = command
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    std::thread::sleep(wait);
    signal(child.id(), "TERM");
    let sent = Instant::now();
    let status = child.wait().expect("ends");
    assert!(
        sent.elapsed() < Duration::from_secs(1),
        "{:?}",
        sent.elapsed()
    );
    assert_eq!(status.code(), Some(130));
    let summary = std::fs::read_to_string(out.join("summary.json")).expect("summary");
    assert!(summary.contains("interrupted"), "{summary}");
}

#[test]
fn a_replay_stops_within_a_second_of_sigterm() {
    let (dir, run, scenario) = long_run();
    let out = dir.path().join("replay");
    stops_within_a_second_of_sigterm(
        mobman()
            .arg("replay")
            .arg(run.join("log.csv"))
            .arg("--scenario")
            .arg(scenario)
            .args(["--plant", "rapier", "--duration", "60", "--out"])
            .arg(&out),
        Duration::from_millis(1500),
        &out,
    );
}

#[test]
fn a_run_without_figures_stops_within_a_second_of_sigterm() {
    let (dir, _, scenario) = long_run();
    let out = dir.path().join("stopped_run");
    stops_within_a_second_of_sigterm(
        mobman()
            .arg("run")
            .arg(scenario)
            .args(["--plant", "rapier", "--no-plots", "--out"])
            .arg(&out),
        Duration::from_millis(1000),
        &out,
    );
}
