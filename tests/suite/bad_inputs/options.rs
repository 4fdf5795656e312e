//! Bad inputs: marker sets and options.

use super::story::session;
use super::*;

#[test]
fn an_unknown_preset() {
    let out = furi(&[
        "analyze",
        s(&session()),
        "--teacher",
        s(&teacher()),
        "--markers",
        "nope",
    ]);
    fails(&out, "nope", "unknown marker-set preset 'nope'");
}

#[test]
fn a_marker_set_file_with_an_unknown_label_role_or_value() {
    let dir = TempDir::new().unwrap();
    let run = |text: &str| {
        let path = write(&dir, "markers.toml", text);
        furi(&[
            "analyze",
            s(&session()),
            "--teacher",
            s(&teacher()),
            "--markers",
            s(&path),
        ])
    };
    // The label is not in the files: the first file read is named.
    fails(
        &run("preset = \"paper32\"\n[roles]\nwaist_back = \"NOPE\"\n"),
        "01_sashi_ogi.csv",
        "marker set: 'paper32 (customised)' does not fit this file: waist_back needs NOPE",
    );
    fails(
        &run("[roles]\nwaist_butt = \"19\"\n"),
        "markers.toml",
        "unknown role 'waist_butt'",
    );
    fails(
        &run("preset = \"paper32\"\n[roles]\nfan = 3\n"),
        "markers.toml",
        "line 3: invalid type: integer `3`, expected a marker label",
    );
    fails(
        &run("preset = \"paper32\"\n[roles]\nwaist_back = []\n"),
        "markers.toml",
        "role 'waist_back' has an empty list of labels",
    );
    fails(
        &run("preset = \"nope\"\n"),
        "markers.toml",
        "unknown marker-set preset 'nope'",
    );
}

#[test]
fn a_wrong_command_line_is_clap_s_exit_2_not_a_panic() {
    let out = furi(&[
        "analyze",
        s(&session()),
        "--teacher",
        s(&teacher()),
        "--up",
        "w",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let out = furi(&[
        "analyze",
        s(&session()),
        "--teacher",
        s(&teacher()),
        "--standing=-1",
    ]);
    fails(&out, "--standing", "must be a positive number of seconds");
}

#[test]
fn a_malformed_furi_toml_gives_the_defaults_and_one_line() {
    use furi::app::config::{load_options, parse_furi_toml};
    let dir = TempDir::new().unwrap();
    let path = dir.path().join("furi.toml");
    for (text, what) in [
        ("[analysis\nup = \"z\"\n", "furi.toml: line 1: "),
        ("[analysis]\nup = \"w\"\n", "unknown vertical axis 'w'"),
        (
            "[analysis]\nstanding = -1\n",
            "standing must be a positive number",
        ),
        ("[analysis]\nspeed = 2\n", "unknown field `speed`"),
        (
            "[markers]\npreset = \"nope\"\n",
            "[markers]: unknown marker-set preset 'nope'",
        ),
        (
            "[markers.roles]\nfan = [1]\n",
            "line 2: invalid type: integer `1`, expected a string",
        ),
    ] {
        std::fs::write(&path, text).unwrap();
        let (options, error) = load_options(&path, None);
        let error = error.unwrap_or_else(|| panic!("{text:?} was accepted"));
        assert!(error.starts_with("furi.toml: "), "{error}");
        assert!(error.contains(what), "{text:?}: {error}");
        assert!(error.ends_with("(defaults used)"), "{error}");
        assert!(!error.contains('\n'), "{error}");
        assert_eq!(options.standing.0, 0.5);
        assert!(parse_furi_toml(text).is_err());
    }
}
