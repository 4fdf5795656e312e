//! The analysis core stands alone: a script that analyses recordings pulls no
//! terminal or file-watching code, and the core's sources reach nothing above them.

use std::path::Path;

fn manifest(crate_dir: &str) -> toml::Table {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(crate_dir)
        .join("Cargo.toml");
    std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .parse()
        .unwrap()
}

fn dependencies(manifest: &toml::Table) -> Vec<String> {
    ["dependencies", "dev-dependencies"]
        .iter()
        .filter_map(|k| manifest.get(*k).and_then(|d| d.as_table()))
        .flat_map(|t| t.keys().cloned())
        .collect()
}

const APPLICATION_ONLY: [&str; 5] = [
    "ratatui",
    "crossterm",
    "notify",
    "notify-debouncer-full",
    "furi-synth",
];

#[test]
fn the_core_depends_on_no_terminal_watcher_or_generator_crate() {
    let deps = dependencies(&manifest("crates/furi-core"));
    assert!(deps.iter().any(|d| d == "glam"), "{deps:?}");
    for banned in APPLICATION_ONLY {
        assert!(
            !deps.iter().any(|d| d == banned),
            "furi-core depends on {banned}"
        );
    }
}

#[test]
fn the_generator_depends_on_the_core_and_nothing_of_the_application() {
    let deps = dependencies(&manifest("crates/furi-synth"));
    assert!(deps.iter().any(|d| d == "furi-core"), "{deps:?}");
    for banned in &APPLICATION_ONLY[..4] {
        assert!(
            !deps.iter().any(|d| d == banned),
            "furi-synth depends on {banned}"
        );
    }
}

#[test]
fn no_core_source_names_the_application() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("crates/furi-core/src");
    let mut checked = 0;
    for entry in walkdir::WalkDir::new(&root) {
        let entry = entry.unwrap();
        if entry.path().extension().is_some_and(|e| e == "rs") {
            let text = std::fs::read_to_string(entry.path()).unwrap();
            for word in ["ratatui", "crossterm", "notify", "furi_synth", "furi::app"] {
                assert!(
                    !text
                        .lines()
                        .any(|l| !l.trim_start().starts_with("//") && l.contains(word)),
                    "{} names {word}",
                    entry.path().display()
                );
            }
            checked += 1;
        }
    }
    assert!(checked > 50, "{checked} files");
}
