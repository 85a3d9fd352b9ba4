//! Helpers shared by the integration tests: the `diveplane` binary and running it, temporary
//! folders, paths and edited copies of the paper files.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::Duration;

/// The longest a [`cli_bounded`] call (or a wait on a spawned CLI) may take: a kill-switch
/// so that a hang fails the test instead of hanging the suite (not an assertion on speed).
pub const CLI_TIMEOUT: Duration = Duration::from_secs(300);

/// The `diveplane` binary under test.
pub fn bin() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_diveplane"))
}

/// A command running the binary, to add arguments, a working directory or pipes to.
pub fn command() -> Command {
    Command::new(bin())
}

/// Runs the binary with `args` to completion and returns its status, stdout and stderr.
pub fn cli(args: &[&str]) -> Output {
    command().args(args).output().expect("the diveplane binary starts")
}

/// [`cli`] for inputs that might hang: killed and failed after [`CLI_TIMEOUT`].
pub fn cli_bounded(args: &[&str]) -> Output {
    output_within(command().args(args), &format!("{args:?}"))
}

/// Runs `cmd` to completion with stdout and stderr captured, killed and failed after [`CLI_TIMEOUT`].
pub fn output_within(cmd: &mut Command, shown: &str) -> Output {
    let child = cmd.stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().expect("the diveplane binary starts");
    let pid = child.id().to_string();
    let (finished, wait) = std::sync::mpsc::channel::<()>();
    // Kill from a watcher thread: reading both pipes here keeps a chatty child from blocking.
    let watcher = std::thread::spawn(move || {
        let timed_out = wait.recv_timeout(CLI_TIMEOUT).is_err();
        if timed_out {
            let _ = Command::new("kill").args(["-KILL", &pid]).status();
        }
        timed_out
    });
    let out = child.wait_with_output().unwrap();
    let _ = finished.send(());
    assert!(!watcher.join().unwrap(), "{shown} still running after {} s", CLI_TIMEOUT.as_secs());
    out
}

/// The stderr of `out` as text.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// The stdout of `out` as text.
pub fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A fresh temporary folder, removed when dropped.
pub fn tempdir() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary folder")
}

/// `p` as a command-line argument.
pub fn s(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 path")
}

/// The repository root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).parent().expect("the workspace root").to_path_buf()
}

/// A paper scenario file.
pub fn paper_scenario(name: &str) -> PathBuf {
    root().join("scenarios/paper").join(format!("{name}.toml"))
}

/// The paper vehicle file.
pub fn paper_vehicle() -> PathBuf {
    root().join("vehicles/paper.toml")
}

/// Writes `text` with each `(from, to)` replaced (each `from` must occur) to `dir/name`.
pub fn edited(src: &Path, edits: &[(&str, &str)], dir: &Path, name: &str) -> PathBuf {
    let mut text = std::fs::read_to_string(src).unwrap();
    for (from, to) in edits {
        assert!(text.contains(from), "{from:?} not in {}", src.display());
        text = text.replacen(from, to, 1);
    }
    let out = dir.join(name);
    std::fs::write(&out, text).unwrap();
    out
}

/// A copy of the Fig. 3 scenario pointing at `vehicle`, with extra edits.
pub fn fig3_with(dir: &Path, vehicle: &Path, edits: &[(&str, &str)]) -> PathBuf {
    let line = format!("vehicle = {:?}", vehicle.to_str().unwrap());
    let mut all: Vec<(&str, &str)> = vec![("vehicle = \"../../vehicles/paper.toml\"", line.as_str())];
    all.extend_from_slice(edits);
    edited(&paper_scenario("fig3_nominal"), &all, dir, "scenario.toml")
}
