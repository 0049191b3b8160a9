//! The command line: bad arguments give a clear message and exit code 2, never a panic.

mod common;
use common::ryushi;

#[test]
fn bad_arguments_exit_with_code_2_and_a_message() {
    let cases: &[(&[&str], &str)] = &[
        (&["frobnicate"], "unrecognized subcommand"),
        (
            &["validate", "operators", "--kernel", "gaussian"],
            "wendland_c2",
        ),
        (
            &["validate", "operators", "--n-2d", "40,20", "--no-plot"],
            "increasing",
        ),
        (
            &["validate", "operators", "--hdx-2d", "-1", "--no-plot"],
            "h/Δx",
        ),
        (&["validate", "operators", "--n-2d", "abc"], "invalid value"),
        (&["--threads", "0", "validate", "operators"], "0"),
        (&["validate", "cavity", "--re", "123"], "Ghia"),
        (&["validate", "cavity", "--nx", "5"], "--nx 5"),
        (
            &["validate", "cavity", "--laplacian", "fourth"],
            "standard, 2nd_decoupled, 2nd, cubic",
        ),
        (&["validate", "cavity", "--tolerance", "2"], "--tolerance"),
        (&["validate", "cavity", "--max-time", "0"], "--max-time"),
        (
            &["validate", "cavity", "--preconditioner", "ilu"],
            "jacobi or amg",
        ),
        (&["bench", "--steps", "0"], "--steps"),
    ];
    for (args, needle) in cases {
        let (code, _, err) = ryushi(args);
        assert_eq!(code, 2, "{args:?}: exit {code}, stderr {err}");
        assert!(
            err.contains(needle),
            "{args:?}: stderr lacks `{needle}`: {err}"
        );
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    }
}

#[test]
fn a_small_study_prints_json_on_stdout() {
    let dir = std::env::temp_dir().join(format!("ryushi-cli-{}", std::process::id()));
    let out = dir.to_string_lossy().into_owned();
    let (code, stdout, err) = ryushi(&[
        "validate",
        "operators",
        "--json",
        "--n-2d",
        "10,20",
        "--n-3d",
        "5,8",
        "--out",
        &out,
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).expect("stdout is one JSON object");
    assert_eq!(v["benchmark"], "operators");
    let results = v["results"].as_array().unwrap();
    assert!(
        results
            .iter()
            .any(|r| r["operator"] == "laplacian_cubic" && r["dimension"] == 3)
    );
    for key in [
        "dimension",
        "operator",
        "disorder",
        "support",
        "spacing",
        "rmse",
        "order",
    ] {
        assert!(results[0].get(key).is_some(), "missing {key}");
    }
    assert!(dir.join("convergence_2d_full.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn output_piped_into_a_reader_that_stops_early_ends_without_a_panic() {
    // `true` closes the pipe at once, before `check` has built its report and prints it.
    let script = format!(
        "'{}' check examples/landslide_into_reservoir.toml | true",
        env!("CARGO_BIN_EXE_ryushi")
    );
    let out = std::process::Command::new("sh")
        .args(["-c", &script])
        .output()
        .expect("sh runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert!(out.status.success(), "{err}");
}
