//! Hostile and careless inputs, tried as an attacker and a careless user would, each probe
//! bounded in time: generated scripts run nothing but mobman, a rerun never deletes what mobman
//! did not write (nor anything through a link), a run folder read back never runs xacro, work
//! beyond a stated limit is refused with the number and the flag, and the smaller probes get
//! their clear messages. Nothing here may create a file outside its temporary folder.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn mobman() -> Command {
    Command::new(env!("CARGO_BIN_EXE_mobman"))
}

/// Runs `command`, killing it after `limit`: every probe is bounded in time.
fn bounded(mut command: Command, limit: Duration) -> Output {
    let mut child = command
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    let start = Instant::now();
    loop {
        if child.try_wait().expect("waits").is_some() {
            return child.wait_with_output().expect("ends");
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let out = child.wait_with_output().expect("ends");
            panic!(
                "still running after {limit:?}: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

fn text(out: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    )
}

/// A shipped scenario with its robot's path made absolute and `duration`, as `dir/name.toml`.
fn scenario(dir: &Path, name: &str, duration: f64) -> PathBuf {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/scenarios/{name}.toml"))
        .expect("read")
        .replace("../urdf/", &format!("{root}/urdf/"));
    let text = set_duration(&text, duration);
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).expect("write");
    path
}

fn set_duration(text: &str, duration: f64) -> String {
    text.lines()
        .map(|l| {
            if l.trim_start().starts_with("duration =") {
                format!("duration = {duration:?}")
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Every file and folder under `dir` whose name starts with `pwned`: what an injected command
/// would have made.
fn injected(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let path = entry.path();
            if entry.file_name().to_string_lossy().starts_with("pwned") {
                found.push(path.clone());
            }
            if entry.file_type().is_ok_and(|t| t.is_dir()) {
                stack.push(path);
            }
        }
    }
    found
}

/// A fake `sbatch` for the generated scripts: records its arguments and runs the job script
/// (every task of an array one after the other), as Slurm would, from the current folder.
const FAKE_SBATCH: &str = r#"#!/bin/bash
set -eu
printf '%s\n' "$@" >> "$FAKE_SBATCH_LOG"
script="${!#}"
last=$(sed -n 's/^#SBATCH --array=0-\([0-9]*\)$/\1/p' "$script")
if [ -n "$last" ]; then
    for task in $(seq 0 "$last"); do
        SLURM_ARRAY_TASK_ID=$task bash "$script" >> "$FAKE_SBATCH_LOG.jobs" 2>&1
    done
    echo 1001
else
    bash "$script" >> "$FAKE_SBATCH_LOG.jobs" 2>&1
    echo 1002
fi
"#;

#[test]
fn generated_slurm_scripts_run_nothing_but_mobman_from_a_hostile_folder() {
    let root = tempfile::tempdir().expect("temp dir");
    // A folder whose name holds a command substitution, backticks, quotes, spaces and `;`.
    let hostile = root
        .path()
        .join("w $(touch pwned1) `touch pwned2` 'q\" ; touch pwned3 ;'");
    std::fs::create_dir_all(&hostile).expect("mkdir");
    let file = scenario(&hostile, "mini_drive", 0.2);
    let sweep = hostile.join("sweep.toml");
    std::fs::write(
        &sweep,
        format!(
            "scenario = \"{}\"\nmetric = \"rms_error\"\n[grid]\nmu = [0.4, 0.8]\n",
            file.file_name().and_then(|n| n.to_str()).expect("name")
        ),
    )
    .expect("write");
    let out = hostile.join("o $(touch pwned4)");
    let mut command = mobman();
    command
        .current_dir(&hostile)
        .args(["sweep", "slurm"])
        .arg(&sweep)
        .args(["--shards", "2", "--out"])
        .arg(&out);
    let made = bounded(command, Duration::from_secs(60));
    assert!(made.status.success(), "{}", text(&made));
    let bin = root.path().join("bin");
    std::fs::create_dir_all(&bin).expect("mkdir");
    let fake = bin.join("sbatch");
    std::fs::write(&fake, FAKE_SBATCH).expect("write");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    }
    let log = root.path().join("sbatch.log");
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut submit = Command::new("bash");
    submit
        .arg(out.join("slurm/submit.sh"))
        .current_dir(&hostile)
        .env("PATH", path)
        .env("FAKE_SBATCH_LOG", &log);
    let submitted = bounded(submit, Duration::from_secs(300));
    let jobs = std::fs::read_to_string(log.with_extension("log.jobs")).unwrap_or_default();
    assert!(
        submitted.status.success(),
        "{}\njobs:\n{jobs}",
        text(&submitted)
    );
    assert_eq!(injected(root.path()), Vec::<PathBuf>::new(), "{jobs}");
    // The array ran both shards and the merge their table, in the hostile folder itself.
    let merged = std::fs::read_to_string(out.join("sweep.csv")).expect("merged");
    assert_eq!(merged.lines().count(), 3, "{merged}");
    // The log files were given to sbatch as single words.
    let arguments = std::fs::read_to_string(&log).expect("sbatch log");
    assert!(
        arguments
            .lines()
            .any(|l| l == format!("--output={}", out.join("slurm/shard_%a.log").display())),
        "{arguments}"
    );
    // A newline in a path would start a line of its own in a script: refused, nothing written.
    let newline = hostile.join("o\n#SBATCH --wrap=touch pwned5");
    let mut command = mobman();
    command
        .args(["sweep", "slurm"])
        .arg(&sweep)
        .args(["--shards", "2", "--out"])
        .arg(&newline);
    let refused = bounded(command, Duration::from_secs(60));
    assert!(!refused.status.success());
    assert!(text(&refused).contains("newline"), "{}", text(&refused));
    assert!(!newline.exists());
    // More shards than grid points, or a count that would overflow: refused, nothing written.
    for shards in ["10000000", "18446744073709551615"] {
        let mut command = mobman();
        command
            .args(["sweep", "slurm"])
            .arg(&sweep)
            .args(["--shards", shards, "--out"])
            .arg(root.path().join("many"));
        let refused = bounded(command, Duration::from_secs(60));
        assert!(!refused.status.success(), "{shards}");
        assert!(
            text(&refused).contains("2 grid points"),
            "{}",
            text(&refused)
        );
        assert!(!root.path().join("many/slurm/merge.sh").exists());
    }
}

/// `mobman run FILE --plant PLANTS --out OUT` with extra arguments.
fn run(file: &Path, plants: &str, out: &Path, extra: &[&str]) -> Output {
    let mut command = mobman();
    command
        .arg("run")
        .arg(file)
        .args(["--plant", plants, "--no-plots", "--out"])
        .arg(out)
        .args(extra);
    bounded(command, Duration::from_secs(300))
}

#[cfg(unix)]
#[test]
fn a_rerun_removes_only_its_own_files_and_never_through_a_link() {
    use std::os::unix::fs::symlink;
    let root = tempfile::tempdir().expect("temp dir");
    let file = scenario(root.path(), "mini_drive", 0.2);
    let victim = root.path().join("victim");
    std::fs::create_dir_all(&victim).expect("mkdir");
    for name in ["a.txt", "log.csv", "summary.json", "signals.json"] {
        std::fs::write(victim.join(name), "the user's own").expect("write");
    }
    let victim_files = || {
        let mut names: Vec<String> = std::fs::read_dir(&victim)
            .expect("victim")
            .flatten()
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    };
    let before = victim_files();

    // (a) A crafted manifest naming a file behind a link planted in the folder.
    let run1 = root.path().join("run1");
    let first = run(&file, "analytic", &run1, &[]);
    assert!(first.status.success(), "{}", text(&first));
    symlink(&victim, run1.join("evil")).expect("link");
    let manifest = run1.join(".mobman-outputs.json");
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&manifest).expect("manifest")).expect("json");
    let fingerprint = |path: &Path| {
        use sha2::Digest;
        let bytes = std::fs::read(path).expect("read");
        let hash: String = sha2::Sha256::digest(&bytes)
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        (bytes.len(), hash)
    };
    let (size, sha256) = fingerprint(&victim.join("a.txt"));
    json["files"].as_array_mut().expect("files").extend([
        serde_json::json!({"path": "evil/a.txt", "size": size, "sha256": sha256}),
        serde_json::json!("evil/log.csv"),
        serde_json::json!("../victim/a.txt"),
    ]);
    std::fs::write(&manifest, json.to_string()).expect("write");
    let again = run(&file, "analytic", &run1, &[]);
    assert!(again.status.success(), "{}", text(&again));
    assert_eq!(victim_files(), before, "(a) deleted through a link");

    // (b) No crafting: a plant's folder of a multi-plant run replaced by a link.
    let multi = root.path().join("multi");
    let both = run(&file, "analytic,slip", &multi, &[]);
    assert!(both.status.success(), "{}", text(&both));
    std::fs::remove_dir_all(multi.join("slip")).expect("rm");
    symlink(&victim, multi.join("slip")).expect("link");
    let one = run(&file, "analytic", &multi, &[]);
    assert!(one.status.success(), "{}", text(&one));
    assert_eq!(victim_files(), before, "(b) deleted through a link");
    // Writing through the link is refused too.
    let through = run(&file, "analytic,slip", &multi, &[]);
    assert!(!through.status.success());
    assert!(
        text(&through).contains("symbolic link"),
        "{}",
        text(&through)
    );
    assert_eq!(victim_files(), before, "(b) written through a link");
    for name in ["a.txt", "log.csv"] {
        assert_eq!(
            std::fs::read_to_string(victim.join(name)).expect("kept"),
            "the user's own"
        );
    }

    // A file mobman wrote but the user changed since is kept on a rerun.
    let summary = run1.join("summary.json");
    std::fs::write(&summary, "{\"mine\": true}").expect("write");
    let changed = run(&file, "analytic", &run1, &["--force"]);
    assert!(changed.status.success(), "{}", text(&changed));
    // It was overwritten by the new run (same name), not removed before it: the run's own.
    assert!(std::fs::read_to_string(&summary)
        .expect("summary")
        .contains("rms"));
}

#[test]
fn a_folder_of_the_users_own_files_is_refused_unless_forced() {
    let root = tempfile::tempdir().expect("temp dir");
    let file = scenario(root.path(), "mini_drive", 0.2);
    let mine = root.path().join("mine");
    std::fs::create_dir_all(&mine).expect("mkdir");
    std::fs::write(mine.join("log.csv"), "t\n0\n").expect("write");
    std::fs::write(mine.join("summary.json"), "{}").expect("write");
    let refused = run(&file, "analytic", &mine, &[]);
    assert!(!refused.status.success());
    assert!(
        text(&refused).contains("no mobman run recorded") && text(&refused).contains("--force"),
        "{}",
        text(&refused)
    );
    assert_eq!(
        std::fs::read_to_string(mine.join("log.csv")).expect("kept"),
        "t\n0\n"
    );
    let forced = run(&file, "analytic", &mine, &["--force"]);
    assert!(forced.status.success(), "{}", text(&forced));
    // Folders no run should write into: the root, the home folder, a repository.
    let repository = root.path().join("repo");
    std::fs::create_dir_all(repository.join(".git")).expect("mkdir");
    let mut home = mobman();
    home.env("HOME", root.path().join("home"));
    std::fs::create_dir_all(root.path().join("home")).expect("mkdir");
    for (out, why) in [
        (PathBuf::from("/"), "root of the file system"),
        (repository, "git repository"),
    ] {
        let refused = run(&file, "analytic", &out, &["--force"]);
        assert!(!refused.status.success(), "{}", out.display());
        assert!(text(&refused).contains(why), "{}", text(&refused));
    }
    let mut command = mobman();
    command
        .env("HOME", root.path().join("home"))
        .arg("run")
        .arg(&file)
        .args(["--no-plots", "--force", "--out"])
        .arg(root.path().join("home"));
    let refused = bounded(command, Duration::from_secs(60));
    assert!(!refused.status.success());
    assert!(text(&refused).contains("home folder"), "{}", text(&refused));
}

#[test]
fn work_beyond_a_stated_limit_is_refused_at_once_with_its_number_and_flag() {
    let root = tempfile::tempdir().expect("temp dir");
    let base = std::fs::read_to_string(scenario(root.path(), "mini_drive", 1.0)).expect("read");
    let probe = |name: &str, text: String| {
        let path = root.path().join(format!("{name}.toml"));
        std::fs::write(&path, text).expect("write");
        let mut command = mobman();
        command
            .arg("run")
            .arg(&path)
            .args(["--no-plots", "--out"])
            .arg(root.path().join(name));
        let started = Instant::now();
        let out = bounded(command, Duration::from_secs(30));
        (out, started.elapsed())
    };
    // More control steps than any run may take: refused while loading.
    for (name, duration) in [("forever", 1e300), ("billion", 1e9)] {
        let (out, took) = probe(name, set_duration(&base, duration));
        assert!(!out.status.success(), "{name}");
        assert!(
            text(&out).contains("control steps") && text(&out).contains("docs/cli.md"),
            "{}",
            text(&out)
        );
        assert!(took < Duration::from_secs(20), "{name} took {took:?}");
    }
    let tiny = base
        .replace("control_period = 0.001", "control_period = 1e-300")
        .replace("plant_step = 0.001", "plant_step = 1e-300");
    let (out, took) = probe("tiny", tiny);
    assert!(!out.status.success());
    assert!(text(&out).contains("control steps"), "{}", text(&out));
    assert!(took < Duration::from_secs(20), "tiny took {took:?}");
    // A log over the stated budget: refused before its first step, with the flag.
    let (out, _) = probe("long", set_duration(&base, 1e5));
    assert!(!out.status.success());
    assert!(
        text(&out).contains("over the limit") && text(&out).contains("--allow-large"),
        "{}",
        text(&out)
    );
    let summary = std::fs::read_to_string(root.path().join("long/summary.json")).expect("summary");
    assert!(summary.contains("over_budget"), "{summary}");
    // A square grid of `n` × `n` points, swept with `flags`: refused at load, with what it says.
    let sweep = root.path().join("sweep.toml");
    let square_grid = |n: usize, flags: &[&str]| {
        let values: Vec<String> = (0..n)
            .map(|k| format!("{}", 0.1 + k as f64 * 1e-5))
            .collect();
        std::fs::write(
            &sweep,
            format!(
                "scenario = \"mini_drive.toml\"\nmetric = \"rms_error\"\n[grid]\nmu = [{0}]\n\
                 payload = [{0}]\n",
                values.join(", ")
            ),
        )
        .expect("write");
        let mut command = mobman();
        command
            .arg("sweep")
            .arg(&sweep)
            .args(flags)
            .arg("--out")
            .arg(root.path().join("sw"));
        let out = bounded(command, Duration::from_secs(30));
        assert!(!out.status.success(), "{n}² points ran");
        text(&out)
    };
    // Over 10⁶ points: refused with its count and the flag.
    let said = square_grid(1001, &[]);
    assert!(
        said.contains("1002001") && said.contains("--allow-large"),
        "{said}"
    );
    // Allowed, a grid is still held in memory: beyond 10⁸ points it is never run.
    let said = square_grid(10_001, &["--allow-large"]);
    assert!(
        said.contains("100020001") && said.contains("split"),
        "{said}"
    );
    // `mobman step` with a billion steps.
    let mut command = mobman();
    command.args([
        "step",
        concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/report_ch4.urdf"),
        "--duration",
        "1e12",
        "--dt",
        "1e-3",
    ]);
    let out = bounded(command, Duration::from_secs(30));
    assert!(!out.status.success());
    assert!(text(&out).contains("over the limit"), "{}", text(&out));
}

#[test]
fn a_run_folder_read_back_never_runs_xacro() {
    let root = tempfile::tempdir().expect("temp dir");
    let file = scenario(root.path(), "mini_drive", 0.3);
    let out = root.path().join("run");
    let made = run(&file, "analytic", &out, &[]);
    assert!(made.status.success(), "{}", text(&made));
    // The folder keeps the robot it ran.
    let kept = std::fs::read_to_string(out.join("robot.urdf")).expect("robot.urdf");
    assert!(kept.contains("<robot"), "{kept}");
    assert!(out.join("robot.json").is_file());
    // A received folder whose summary names a .xacro: xacro is a program that would leave a
    // file. The folder's own robot.urdf is read instead; without it the folder is refused.
    let xacro = root.path().join("fake-xacro");
    std::fs::write(
        &xacro,
        format!(
            "#!/bin/sh\ntouch {}\n",
            root.path().join("pwned_xacro").display()
        ),
    )
    .expect("write");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&xacro, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    }
    let evil = root.path().join("evil.urdf.xacro");
    std::fs::write(&evil, "<robot name=\"x\"/>").expect("write");
    let summary_path = out.join("summary.json");
    let mut summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&summary_path).expect("summary"))
            .expect("json");
    summary["robot"]["urdf"] = serde_json::json!(evil.display().to_string());
    std::fs::write(&summary_path, summary.to_string()).expect("write");
    let view = |dir: &Path| {
        let mut command = mobman();
        command
            .env("MOBMAN_XACRO", &xacro)
            .arg("animate")
            .arg(dir)
            .args(["--fps", "2"]);
        bounded(command, Duration::from_secs(120))
    };
    let drawn = view(&out);
    assert!(drawn.status.success(), "{}", text(&drawn));
    std::fs::remove_file(out.join("robot.urdf")).expect("rm");
    let refused = view(&out);
    assert!(!refused.status.success());
    assert!(
        text(&refused).contains("xacro evaluates the Python"),
        "{}",
        text(&refused)
    );
    assert_eq!(injected(root.path()), Vec::<PathBuf>::new());
    // Named by the user, a .xacro is expanded, with a note on stderr and `--` before its path.
    let args_log = root.path().join("xacro-args");
    std::fs::write(
        &xacro,
        format!(
            "#!/bin/sh\nprintf '%s\\n' \"$@\" > {}\ncat {}\n",
            args_log.display(),
            concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/report_ch4.urdf")
        ),
    )
    .expect("write");
    let odd = root.path().join("-o.urdf.xacro");
    std::fs::write(&odd, "<robot/>").expect("write");
    let mut command = mobman();
    command.env("MOBMAN_XACRO", &xacro).arg("inspect").arg(&odd);
    let inspected = bounded(command, Duration::from_secs(60));
    assert!(inspected.status.success(), "{}", text(&inspected));
    let stderr = String::from_utf8_lossy(&inspected.stderr);
    assert!(
        stderr.contains("Python") && stderr.contains("-o.urdf.xacro"),
        "{stderr}"
    );
    let args = std::fs::read_to_string(&args_log).expect("args");
    assert_eq!(
        args.lines().collect::<Vec<_>>(),
        ["--", odd.display().to_string().as_str()]
    );
    // A failing xacro: its whole stderr in the error.
    std::fs::write(
        &xacro,
        "#!/bin/sh\necho 'first line of the trouble' >&2\necho 'last line' >&2\nexit 3\n",
    )
    .expect("write");
    let mut command = mobman();
    command.env("MOBMAN_XACRO", &xacro).arg("inspect").arg(&odd);
    let failed = bounded(command, Duration::from_secs(60));
    assert!(!failed.status.success());
    assert!(
        text(&failed).contains("first line of the trouble") && text(&failed).contains("last line"),
        "{}",
        text(&failed)
    );
}

/// A copy of `dir`'s run with its log replaced by `log` (a header and rows).
fn with_log(from: &Path, to: &Path, log: &str) {
    std::fs::create_dir_all(to).expect("mkdir");
    for entry in std::fs::read_dir(from).expect("read").flatten() {
        if entry.file_type().is_ok_and(|t| t.is_file()) {
            std::fs::copy(entry.path(), to.join(entry.file_name())).expect("copy");
        }
    }
    std::fs::write(to.join("log.csv"), log).expect("write");
}

#[test]
fn damaged_logs_are_refused_by_every_reader_with_the_row() {
    let root = tempfile::tempdir().expect("temp dir");
    let file = scenario(root.path(), "mini_drive", 0.3);
    let good = root.path().join("good");
    let made = run(&file, "analytic", &good, &[]);
    assert!(made.status.success(), "{}", text(&made));
    let log = std::fs::read_to_string(good.join("log.csv")).expect("log");
    let mut lines: Vec<String> = log.lines().map(str::to_string).collect();
    let header = lines[0].clone();
    let t_first = |line: &str, t: &str| {
        let mut cells: Vec<&str> = line.split(',').collect();
        cells[0] = t;
        cells.join(",")
    };
    // Only its header; time backwards; time NaN.
    let cases = [
        ("header_only", format!("{header}\n"), "no rows"),
        (
            "backwards",
            {
                lines[3] = t_first(&lines[3], "-1");
                lines.join("\n")
            },
            "runs forward",
        ),
        (
            "nan",
            {
                lines[3] = t_first(&lines[3], "NaN");
                lines.join("\n")
            },
            "not a finite number",
        ),
    ];
    for (name, text_of_log, expected) in cases {
        let dir = root.path().join(name);
        with_log(&good, &dir, &text_of_log);
        // A header-only log is what a run refused before its first step leaves: its figures
        // are empty, but there is no robot to draw.
        let readers: &[&str] = if name == "header_only" {
            &["view", "animate"]
        } else {
            &["view", "animate", "plot"]
        };
        for &command_name in readers {
            let mut command = mobman();
            command.arg(command_name).arg(&dir);
            let out = bounded(command, Duration::from_secs(60));
            assert!(!out.status.success(), "{command_name} {name}");
            assert!(
                text(&out).contains(expected) && !text(&out).contains("panicked"),
                "{command_name} {name}: {}",
                text(&out)
            );
        }
        if name != "header_only" {
            let mut command = mobman();
            command
                .arg("replay")
                .arg(dir.join("log.csv"))
                .arg("--scenario")
                .arg(&file)
                .args(["--duration", "0.2", "--out"])
                .arg(root.path().join(format!("replay_{name}")));
            let out = bounded(command, Duration::from_secs(60));
            assert!(!out.status.success(), "replay {name}");
            assert!(
                text(&out).contains(expected),
                "replay {name}: {}",
                text(&out)
            );
        }
    }
    // Two columns of one name.
    let twice = root.path().join("twice");
    with_log(
        &good,
        &twice,
        &log.replacen(&header, &header.replacen("base_x", "t", 1), 1),
    );
    let mut command = mobman();
    command.arg("plot").arg(&twice);
    let out = bounded(command, Duration::from_secs(60));
    assert!(text(&out).contains("twice"), "{}", text(&out));
}

#[test]
fn smaller_probes_get_their_clear_messages() {
    let root = tempfile::tempdir().expect("temp dir");
    // A mesh named but missing, a device, and a package path that leaves its package.
    let robot =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/urdf/report_ch4.urdf"))
            .expect("read");
    let urdf = |mesh: &str| {
        robot.replace(
            "</robot>",
            &format!(
                r#"<link name="extra"><collision><geometry><mesh filename="{mesh}"/></geometry>
                </collision></link><joint name="extra_joint" type="fixed"><parent link="base_link"/>
                <child link="extra"/></joint></robot>"#
            ),
        )
    };
    let pkg = root.path().join("pkg");
    std::fs::create_dir_all(&pkg).expect("mkdir");
    std::fs::write(
        pkg.join("package.xml"),
        "<package><name>pkg</name></package>",
    )
    .expect("write");
    std::fs::write(root.path().join("secret.stl"), "solid x\nendsolid x\n").expect("write");
    for (name, mesh, expected) in [
        ("missing", "meshes/none.stl", "does not exist"),
        ("device", "file:///dev/zero", "not a regular file"),
        (
            "escape",
            "package://pkg/../secret.stl",
            "leaves its package",
        ),
    ] {
        let path = pkg.join(format!("{name}.urdf"));
        std::fs::write(&path, urdf(mesh)).expect("write");
        let mut command = mobman();
        command.arg("inspect").arg(&path);
        let out = bounded(command, Duration::from_secs(30));
        let said = text(&out);
        assert!(said.contains(expected), "{name}: {said}");
        assert!(!said.contains("the file the file"), "{name}: {said}");
    }
    // A CSV trajectory with two x columns.
    let csv = root.path().join("path.csv");
    std::fs::write(&csv, "t,x,y,z,x\n0,0,0,0,1\n1,1,0,0,2\n").expect("write");
    let message = mobman::trajectory::SampledPath::from_csv(&csv)
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        message.contains("'x'") && message.contains("twice"),
        "{message}"
    );
    // A scenario that is a device, or huge: refused before reading.
    let message = mobman::simulation::Scenario::load("/dev/zero")
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(message.contains("not a regular file"), "{message}");
}
