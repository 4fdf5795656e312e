//! The bundled samples: regenerated they are the committed files, their ground truth
//! is consistent, they are small, every file reads, and the motion is plausible.

use furi::readers::read_path;
use furi::recording::Recording;
use furi::synth::{self, GroundTruth};
use furi::units::Frame;
use glam::Vec3;
use std::path::{Path, PathBuf};

fn samples_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("samples")
}

/// Every file under `dir`, relative to it, sorted; not `reports/`, which the TUI
/// writes when it runs on the samples (and .gitignore keeps out of the repository).
fn files_under(dir: &Path) -> Vec<PathBuf> {
    fn walk(root: &Path, dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if dir == root && path.file_name().is_some_and(|n| n == "reports") {
                continue;
            }
            if path.is_dir() {
                walk(root, &path, out);
            } else {
                out.push(path.strip_prefix(root).unwrap().to_path_buf());
            }
        }
    }
    let mut out = Vec::new();
    walk(dir, dir, &mut out);
    out.sort();
    out
}

fn sample_csvs() -> Vec<PathBuf> {
    files_under(&samples_dir())
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "csv"))
        .collect()
}

fn ground_truth() -> GroundTruth {
    let text = std::fs::read_to_string(samples_dir().join("ground_truth.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn read(relative: &str) -> Recording {
    read_path(&samples_dir().join(relative)).unwrap()
}

/// Two recordings are the same take: labels, frames, the same missing samples, and
/// positions equal to the printed 0.1 mm (a different libm may flip the last digit).
fn assert_same_recording(a: &Recording, b: &Recording, name: &Path) {
    assert_eq!(a.labels(), b.labels(), "{}", name.display());
    assert_eq!(a.frame_count(), b.frame_count(), "{}", name.display());
    assert_eq!(a.rate(), b.rate(), "{}", name.display());
    for (i, (p, q)) in a.positions().iter().zip(b.positions()).enumerate() {
        assert_eq!(
            p.is_finite(),
            q.is_finite(),
            "{}: sample {i} missing in one only",
            name.display()
        );
        if p.is_finite() {
            assert!(
                (*p - *q).abs().max_element() <= 0.1 + 1e-3,
                "{}: sample {i}: {p} vs {q}",
                name.display()
            );
        }
    }
}

fn assert_same_json(a: &serde_json::Value, b: &serde_json::Value, at: &str) {
    use serde_json::Value;
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!((x - y).abs() <= 1e-6, "{at}: {x} vs {y}");
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}");
            for (i, (x, y)) in x.iter().zip(y).enumerate() {
                assert_same_json(x, y, &format!("{at}[{i}]"));
            }
        }
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(
                x.keys().collect::<Vec<_>>(),
                y.keys().collect::<Vec<_>>(),
                "{at}"
            );
            for (k, v) in x {
                assert_same_json(v, &y[k], &format!("{at}.{k}"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

#[test]
fn regenerated_samples_match_the_committed_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let written = synth::write_samples(tmp.path()).unwrap();
    let mut generated: Vec<PathBuf> = written
        .iter()
        .map(|p| p.strip_prefix(tmp.path()).unwrap().to_path_buf())
        .collect();
    generated.sort();
    assert_eq!(
        generated,
        files_under(tmp.path()),
        "write_samples reports every file it writes"
    );
    assert_eq!(
        generated,
        files_under(&samples_dir()),
        "samples/ holds exactly the generated files (run `furi make-samples`)"
    );
    for relative in &generated {
        let fresh = std::fs::read(tmp.path().join(relative)).unwrap();
        let committed = std::fs::read(samples_dir().join(relative)).unwrap();
        if fresh == committed {
            continue;
        }
        match relative.extension().and_then(|e| e.to_str()) {
            Some("csv") => assert_same_recording(
                &read_path(&tmp.path().join(relative)).unwrap(),
                &read_path(&samples_dir().join(relative)).unwrap(),
                relative,
            ),
            Some("json") => assert_same_json(
                &serde_json::from_slice(&fresh).unwrap(),
                &serde_json::from_slice(&committed).unwrap(),
                &relative.display().to_string(),
            ),
            _ => panic!("{} differs from the generated file", relative.display()),
        }
    }
}

#[test]
fn samples_folder_stays_under_15_mb() {
    let bytes: u64 = files_under(&samples_dir())
        .iter()
        .map(|p| std::fs::metadata(samples_dir().join(p)).unwrap().len())
        .sum();
    assert!(bytes < 15_000_000, "samples/ is {bytes} bytes");
}

#[test]
fn every_sample_file_reads_with_the_paper_labels() {
    let labels: Vec<String> = (1..=32).map(|n| n.to_string()).collect();
    let csvs = sample_csvs();
    // Six teacher furi, two more takes of each of haru_no_umi's three, 14 sessions.
    assert_eq!(csvs.len(), 6 + 6 + 14);
    for relative in csvs {
        let rec = read_path(&samples_dir().join(&relative)).unwrap();
        assert_eq!(rec.labels(), labels.as_slice(), "{}", relative.display());
        // Times are printed to 1 us, so the rate read back is 60 Hz to that precision.
        assert!(
            (rec.rate().0 - 60.0).abs() < 1e-4,
            "{}: {}",
            relative.display(),
            rec.rate()
        );
        assert!(rec.frame_count() > 300, "{}", relative.display());
        furi::marker_set::MarkerSet::paper32()
            .resolve(rec.labels())
            .unwrap();
    }
}

/// Mean distance the markers moved between two frames (mm), over markers seen in both.
fn mean_displacement(rec: &Recording, a: usize, b: usize) -> f32 {
    let pairs: Vec<f32> = rec
        .frame_points(Frame(a))
        .iter()
        .zip(rec.frame_points(Frame(b)))
        .filter(|(p, q)| p.is_finite() && q.is_finite())
        .map(|(p, q)| (*p - *q).length())
        .collect();
    pairs.iter().sum::<f32>() / pairs.len().max(1) as f32
}

#[test]
fn ground_truth_is_ordered_inside_each_file_and_matches_the_motion() {
    let truth = ground_truth();
    assert_eq!(truth.rate_hz, Some(60.0));
    assert_eq!(truth.generator, "furi make-samples");
    assert_eq!(truth.sessions.len(), 14);
    let stories = synth::stories();
    for session in &truth.sessions {
        let rec = read(&session.file);
        let last = (rec.frame_count() - 1) as f64 / rec.rate().0;
        let story = stories.iter().find(|s| s.name == session.story).unwrap();
        assert!(session.file.starts_with(&format!(
            "sessions/{}/{}_take",
            session.story, session.student
        )));
        for span in &session.furi {
            let (start, end) = (span.start.0, span.end.0);
            assert!(
                story.furi.iter().any(|f| f.name == span.name),
                "{}: {}",
                session.file,
                span.name
            );
            assert!(
                samples_dir()
                    .join(format!("teacher/{}/{}.csv", session.story, span.name))
                    .is_file()
            );
            assert!(
                start >= 1.0 && end + 0.8 < last && start < end,
                "{}: {start}..{end} of {last}",
                session.file
            );
            assert!(
                (3.0..9.0).contains(&(end - start)),
                "{}: {} lasts {}",
                session.file,
                span.name,
                end - start
            );
            for t in [start, end] {
                assert!(
                    (t * 60.0 - (t * 60.0).round()).abs() < 1e-3,
                    "{} is not on a frame",
                    t
                );
            }
            // Still before the start and after the end, moving soon after the start.
            let (s, e) = (
                (start * 60.0).round() as usize,
                (end * 60.0).round() as usize,
            );
            assert!(
                mean_displacement(&rec, s - 18, s) < 6.0,
                "{}: moving before {}",
                session.file,
                span.name
            );
            assert!(
                mean_displacement(&rec, e, e + 18) < 6.0,
                "{}: moving after {}",
                session.file,
                span.name
            );
            assert!(
                mean_displacement(&rec, s, s + 30) > 15.0,
                "{}: {} does not start",
                session.file,
                span.name
            );
        }
        for pair in session.furi.windows(2) {
            assert!(
                pair[0].end.0 + 0.4 < pair[1].start.0,
                "{}: furi overlap or touch",
                session.file
            );
        }
    }
    // Like the paper: 3 students x 2 stories x 2 takes of the whole story.
    let whole = truth
        .sessions
        .iter()
        .filter(|s| s.furi.len() == 3 && s.take <= 2)
        .count();
    assert_eq!(whole, 12);
    let names = |s: &synth::SessionTruth| s.furi.iter().map(|f| f.name.clone()).collect::<Vec<_>>();
    let left_out = truth.sessions.iter().find(|s| s.furi.len() == 2).unwrap();
    assert_eq!(names(left_out), ["01_sashi_ogi", "03_kazashi"]);
    let repeated = truth.sessions.iter().find(|s| s.furi.len() == 4).unwrap();
    assert_eq!(
        names(repeated),
        ["01_nami", "02_tsukimi", "02_tsukimi", "03_ojigi"]
    );

    assert_eq!(
        truth.teacher.len(),
        6 + 6,
        "haru_no_umi's furi in three takes"
    );
    for teacher in &truth.teacher {
        let rec = read(&teacher.file);
        let last = (rec.frame_count() - 1) as f64 / rec.rate().0;
        assert!((teacher.start_s - synth::TEACHER_LEAD_S).abs() < 1e-9);
        assert!(teacher.end_s + 0.9 < last, "{}", teacher.file);
        let toml_text = std::fs::read_to_string(
            samples_dir().join(format!("teacher/{}/story.toml", teacher.story)),
        )
        .unwrap();
        let table: toml::Table = toml::from_str(&toml_text).unwrap();
        let entry = &table["furi"][teacher.name.as_str()];
        assert!((entry["start_s"].as_float().unwrap() - teacher.start_s).abs() < 1e-6);
        assert!((entry["end_s"].as_float().unwrap() - teacher.end_s).abs() < 1e-6);
        let s = (teacher.start_s * 60.0).round() as usize;
        assert!(
            mean_displacement(&rec, s - 18, s) < 4.0 && mean_displacement(&rec, s, s + 30) > 15.0,
            "{}",
            teacher.file
        );
    }
}

fn angle_at(a: Vec3, b: Vec3, c: Vec3) -> f32 {
    (a - b).angle_between(c - b).to_degrees()
}

#[test]
fn sample_motion_is_plausible() {
    for relative in sample_csvs() {
        let rec = read_path(&samples_dir().join(&relative)).unwrap();
        let name = relative.display();
        let m = |f: usize, n: usize| rec.frame_points(Frame(f))[n - 1];
        let mut knees = (f32::MAX, f32::MIN);
        for f in 0..rec.frame_count() {
            let pts = rec.frame_points(Frame(f));
            assert!(
                pts.iter().filter(|p| p.is_finite()).all(|p| p.y > 5.0),
                "{name} frame {f}: a marker under the floor"
            );
            for (a, b, c) in [(21, 25, 27), (20, 24, 26)] {
                let knee = angle_at(m(f, a), m(f, b), m(f, c));
                if knee.is_finite() {
                    knees = (knees.0.min(knee), knees.1.max(knee));
                }
            }
            let (back, left, right) = (m(f, 19), m(f, 20), m(f, 21));
            if (back + left + right).is_finite() {
                let width = (left - right).length();
                let depth = (left - right).cross(back - right).length() / width;
                assert!(
                    width > 180.0 && depth > 120.0,
                    "{name} frame {f}: waist triangle {width} x {depth}"
                );
            }
            if f > 0 {
                for (p, q) in rec.frame_points(Frame(f - 1)).iter().zip(pts) {
                    let speed = (*p - *q).length() * 60.0;
                    assert!(
                        !speed.is_finite() || speed < 5000.0,
                        "{name} frame {f}: {speed} mm/s"
                    );
                }
            }
        }
        assert!(
            knees.0 >= 90.0 && knees.1 <= 180.0 && knees.0 < 150.0,
            "{name}: knee angles {knees:?}"
        );
    }
}

/// haru_no_umi's teacher danced every furi three times: the story folder makes one
/// furi of each three takes, with the band, and the band's duration spread is that of
/// the takes' true spans.
#[test]
fn the_band_story_holds_three_takes_of_every_furi() {
    let story = furi::story::load_story(
        &samples_dir().join("teacher/haru_no_umi"),
        &furi::analysis::Options::default(),
    )
    .unwrap();
    assert_eq!(story.references.len(), 3);
    let truth = ground_truth();
    for r in &story.references {
        assert_eq!(r.takes.len(), 2, "{}", r.name);
        let band = r.band.as_ref().unwrap();
        assert_eq!(band.takes, 3);
        let durations: Vec<f64> = truth
            .teacher
            .iter()
            .filter(|t| t.name == r.name || t.name.starts_with(&format!("{}.take", r.name)))
            .map(|t| t.end_s - t.start_s)
            .collect();
        assert_eq!(durations.len(), 3, "{}", r.name);
        // The takes differ as a teacher's do: by a few percent, not at all or by half.
        let (lo, hi) = durations
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(l, h), d| (l.min(*d), h.max(*d)));
        assert!(
            hi / lo > 1.005 && hi / lo < 1.2,
            "{}: {durations:?}",
            r.name
        );
    }
}
