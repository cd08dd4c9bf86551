//! Runs the built `geosem` binary for the command-line tests: exit code,
//! stdout and stderr, and never a panic on stderr. Included by path
//! (`#[path = "support/cli.rs"] mod cli;`).

use std::process::Command;

/// `geosem ARGS`: (exit code, stdout, stderr).
pub(crate) fn geosem(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_geosem"))
        .args(args)
        .output()
        .expect("runs");
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout).to_string(),
        String::from_utf8_lossy(&out.stderr).to_string(),
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    (out.status.code().unwrap_or(-1), stdout, stderr)
}
