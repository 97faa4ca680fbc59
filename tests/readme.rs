//! Every concrete `mobman …` command that the README and the docs show runs as written and
//! succeeds: the lines of their `sh` blocks and the inline commands without placeholders
//! (`SCENARIO`, `DIR`, `[--flag]`, `<name>`, `…` mark a synopsis, not a command). A line of an
//! `sh` block whose comment says `exit status N` must exit with N instead.

use std::path::Path;
use std::process::Command;

/// The exit status a command's `sh` comment announces (`# exit status 3: …`), else 0.
fn announced_status(line: &str) -> i32 {
    line.split_once(" #")
        .and_then(|(_, comment)| comment.split("exit status ").nth(1))
        .and_then(|rest| rest.split(|c: char| !c.is_ascii_digit()).next())
        .and_then(|code| code.parse().ok())
        .unwrap_or(0)
}

/// The commands of one Markdown file, with the exit status each must give.
fn commands(text: &str) -> Vec<(String, i32)> {
    let mut out = Vec::new();
    let mut in_sh = false;
    for line in text.lines() {
        if line.starts_with("```") {
            in_sh = line == "```sh" && !in_sh;
            continue;
        }
        if in_sh {
            let command = line.split(" #").next().unwrap_or("").trim();
            if command.starts_with("mobman ") {
                out.push((command.to_string(), announced_status(line)));
            }
        } else {
            // Spans closed on their line only (a span broken over two lines is prose).
            let pieces: Vec<&str> = line.split('`').collect();
            for i in (1..pieces.len().saturating_sub(1)).step_by(2) {
                if pieces[i].starts_with("mobman ") {
                    out.push((pieces[i].to_string(), 0));
                }
            }
        }
    }
    out.retain(|(c, _)| {
        let placeholder = c.split_whitespace().any(|w| {
            w.len() >= 3
                && w.chars()
                    .all(|ch| ch.is_ascii_uppercase() || ch == '_' || ch == '.')
        });
        let synopsis = ['[', '<', '…', '|'].iter().any(|m| c.contains(*m)) || c.contains("...");
        // A bare subcommand named in prose is not a command line.
        !placeholder && !synopsis && c.split_whitespace().count() > 2
    });
    out
}

#[test]
fn every_command_of_the_readme_and_the_docs_runs_as_written() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("README.md")];
    let mut docs: Vec<_> = std::fs::read_dir(root.join("docs"))
        .expect("docs")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    files.extend(docs);
    // A fresh folder holding the repository's inputs, as a clone has them.
    let dir = tempfile::tempdir().expect("temp dir");
    for folder in ["scenarios", "sweeps", "urdf", "tests"] {
        std::os::unix::fs::symlink(root.join(folder), dir.path().join(folder)).expect("link");
    }
    // A command on a .xacro robot needs the xacro tool: CI installs it (and asks for it with
    // MOBMAN_REQUIRE_XACRO); elsewhere it is skipped without the tool, and said so.
    let xacro = mobman::description::xacro::installed()
        || std::env::var_os("MOBMAN_REQUIRE_XACRO").is_some();
    let mut ran = Vec::new();
    for file in &files {
        let text = std::fs::read_to_string(file).expect("reads");
        for (command, status) in commands(&text) {
            if ran.contains(&command) {
                continue;
            }
            if command.contains(".xacro") && !xacro {
                eprintln!("skipped (xacro is not installed): {command}");
                continue;
            }
            let args: Vec<&str> = command.split_whitespace().skip(1).collect();
            let output = Command::new(env!("CARGO_BIN_EXE_mobman"))
                .args(&args)
                .current_dir(dir.path())
                .output()
                .expect("starts");
            assert!(
                output.status.code() == Some(status),
                "{}: `{command}` gave {} (expected exit status {status}):\n{}",
                file.display(),
                output.status,
                String::from_utf8_lossy(&output.stderr)
            );
            ran.push(command);
        }
    }
    // The README's tour alone has ten.
    assert!(ran.len() >= 10, "ran only {ran:#?}");
}
