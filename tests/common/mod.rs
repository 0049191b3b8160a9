//! Helpers shared by the integration tests that drive the `ryushi` binary.

use std::process::Command;

/// Runs the `ryushi` binary with `args`: (exit code, stdout, stderr).
pub fn ryushi(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_ryushi"))
        .args(args)
        .output()
        .expect("the binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
