//! The teacher's band on generated teachers whose takes vary as a teacher's do: the
//! spread three takes give against the spread of many takes of the same teacher, and
//! the z-scores of more takes of that teacher (students dancing exactly as she
//! varies) against the band of three.
//!
//! Parameters (the spread's smoothing) were chosen on the dev seeds; the test seeds
//! are only measured. `cargo test --test band -- --nocapture` prints the figures.

use furi::analysis::{Options, prepare_recording};
use furi::compare::band::{Band, TEACHER_SD_FLOOR_DEG};
use furi::story::takes::{TakeChoice, aligned_onto, group};
use furi::story::{Reference, TrimSource};
use furi::synth::teacher_takes::{render_teacher_take, varying_teacher};
use furi::synth::{SAMPLE_RATE, stories};
use furi::units::{Frame, FrameSpan};
use rayon::prelude::*;
use std::path::PathBuf;

/// Takes whose band stands for the teacher's true spread.
const POPULATION_TAKES: u32 = 16;
/// Takes after those, danced as students.
const STUDENT_TAKES: u32 = 6;

fn take(seed: &str, story: usize, furi: usize, take: u32) -> Reference {
    let stories = stories();
    let dancer = varying_teacher(seed);
    let (recording, span) =
        render_teacher_take(&dancer, &stories[story], furi, take, SAMPLE_RATE).unwrap();
    let name = stories[story].furi[furi].name.clone();
    let name = if take == 1 {
        name
    } else {
        format!("{name}.take{take}")
    };
    let file = PathBuf::from(format!("{name}.csv"));
    let prepared = prepare_recording(&file, recording, &Options::default()).unwrap();
    let rate = prepared.body.rate;
    let frames = FrameSpan::new(
        rate.frame_at(span.start),
        Frame(rate.frame_at(span.end).0 + 1),
    );
    Reference::on_frames(name, file, frames, TrimSource::StoryToml, prepared)
}

fn band_of(takes: &[Reference]) -> Reference {
    let (mut grouped, warnings) = group(takes.to_vec(), TakeChoice::First).unwrap();
    assert!(warnings.is_empty(), "{warnings:?}");
    assert_eq!(grouped.len(), 1);
    grouped.remove(0)
}

struct Figures {
    /// Per furi and angle: the three-take spread over the many-take spread.
    ratios: Vec<f64>,
    /// Every z of every student take, angle and aligned frame, where the true
    /// spread is above the floor (elsewhere z is divided by the floor, not the spread).
    z: Vec<f64>,
    /// The same where it is below.
    z_floored: Vec<f64>,
}

fn measure(seed: &str) -> Figures {
    let furi: Vec<(usize, usize)> = (0..2).flat_map(|s| (0..3).map(move |f| (s, f))).collect();
    let per_furi: Vec<Figures> = furi
        .par_iter()
        .map(|&(s, f)| {
            let takes: Vec<Reference> = (1..=POPULATION_TAKES + STUDENT_TAKES)
                .map(|k| take(seed, s, f, k))
                .collect();
            let population = band_of(&takes[..POPULATION_TAKES as usize]);
            let three = band_of(&takes[..3]);
            let (truth, band): (&Band, &Band) = (
                population.band.as_deref().unwrap(),
                three.band.as_deref().unwrap(),
            );
            let angles = three.prepared.angles.defs.len();
            let mut ratios = Vec::new();
            let mut floor_of = vec![false; angles];
            for (a, below) in floor_of.iter_mut().enumerate() {
                if let (Some(t), Some(e)) = (truth.angle_sd_deg(a), band.angle_sd_deg(a)) {
                    *below = t < TEACHER_SD_FLOOR_DEG;
                    if t >= TEACHER_SD_FLOOR_DEG {
                        ratios.push(e / t);
                    }
                }
            }
            let (mut z, mut z_floored) = (Vec::new(), Vec::new());
            for student in &takes[POPULATION_TAKES as usize..] {
                let (path, _) = aligned_onto(&three, student).unwrap();
                let path: Vec<(usize, usize)> = path.iter().map(|&(t, s)| (s, t)).collect();
                for (a, values) in band
                    .z_along(&student.prepared.angles, &path)
                    .iter()
                    .enumerate()
                {
                    if floor_of[a] {
                        z_floored.extend(values);
                    } else {
                        z.extend(values);
                    }
                }
            }
            Figures {
                ratios,
                z,
                z_floored,
            }
        })
        .collect();
    Figures {
        ratios: per_furi.iter().flat_map(|f| f.ratios.clone()).collect(),
        z: per_furi.iter().flat_map(|f| f.z.clone()).collect(),
        z_floored: per_furi.iter().flat_map(|f| f.z_floored.clone()).collect(),
    }
}

fn median(values: &[f64]) -> f64 {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn mean_sd(values: &[f64]) -> (f64, f64) {
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    (
        mean,
        (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt(),
    )
}

fn check(split: &str, seeds: &[&str]) {
    for seed in seeds {
        let f = measure(seed);
        let ratio = median(&f.ratios);
        let (z_mean, z_sd) = mean_sd(&f.z);
        let (zf_mean, zf_sd) = mean_sd(&f.z_floored);
        println!(
            "{split} {seed}: spread ratio median {ratio:.3} over {} angles; z mean {z_mean:.3} sd {z_sd:.3} (n {}); below the floor: z mean {zf_mean:.3} sd {zf_sd:.3} (n {})",
            f.ratios.len(),
            f.z.len(),
            f.z_floored.len()
        );
        assert!((0.8..=1.2).contains(&ratio), "{seed}: {ratio}");
        assert!(z_mean.abs() <= 0.2, "{seed}: {z_mean}");
        assert!((0.8..=1.25).contains(&z_sd), "{seed}: {z_sd}");
        assert!(f.ratios.len() >= 30, "{seed}: {} angles", f.ratios.len());
    }
}

#[test]
fn dev_three_takes_recover_the_spread_and_students_like_the_teacher_score_standard_normal() {
    check("dev", &["band dev 1", "band dev 2"]);
}

#[test]
fn test_three_takes_recover_the_spread_and_students_like_the_teacher_score_standard_normal() {
    check("test", &["band test 1", "band test 2"]);
}

mod matching {
    //! Matching with several teacher takes on the small evaluation corpus: the
    //! same corpus with one take of every synthetic furi and with three, the latter
    //! matched by the first take and by the medoid take. Chosen on dev (the first
    //! take), test only measured; `-- --nocapture` prints both.

    use furi::analysis::Options;
    use furi::evaluation::{Evaluation, evaluate_choosing};
    use furi::story::TakeChoice;
    use furi::synth::corpus::{Size, Split, write_corpus_with_takes};

    fn evaluated(split: Split, takes: u32, choice: TakeChoice) -> Evaluation {
        let dir = tempfile::tempdir().unwrap();
        let real = crate::util::real_dir();
        write_corpus_with_takes(dir.path(), split, Size::SMALL, &real, takes).unwrap();
        let e = evaluate_choosing(dir.path(), &Options::default(), choice).unwrap();
        assert!(e.errors.is_empty(), "{:?}", e.errors);
        e
    }

    fn row(label: &str, e: &Evaluation) -> String {
        let o = &e.overall;
        format!(
            "{label:<28} true {:>3} found {:>3} hits {:>3} precision {:.3} recall {:.3} median {:.4} s max {:.3} s mean |start| {:.4} s mean |end| {:.4} s IoU {:.4}",
            o.true_furi,
            o.found_furi,
            o.hits,
            o.presence_precision,
            o.presence_recall,
            o.median_abs_boundary_error_s,
            o.max_abs_boundary_error_s,
            o.mean_abs_start_error_s,
            o.mean_abs_end_error_s,
            o.mean_iou
        )
    }

    fn compare(split: Split) {
        let one = evaluated(split, 1, TakeChoice::First);
        let first = evaluated(split, 3, TakeChoice::First);
        let medoid = evaluated(split, 3, TakeChoice::Medoid);
        let barycenter = evaluated(split, 3, TakeChoice::Barycenter);
        for (label, e) in [
            ("one take", &one),
            ("three takes, first matched", &first),
            ("three takes, medoid matched", &medoid),
            ("three takes, barycenter", &barycenter),
        ] {
            println!("{} {}", split.name(), row(label, e));
        }
        // The first take is matched as with one take: the band changes no boundary.
        let o = (&one.overall, &first.overall);
        assert_eq!(o.0.hits, o.1.hits);
        assert_eq!(o.0.found_furi, o.1.found_furi);
        assert_eq!(
            o.0.median_abs_boundary_error_s,
            o.1.median_abs_boundary_error_s
        );
        assert_eq!(o.0.max_abs_boundary_error_s, o.1.max_abs_boundary_error_s);
        assert_eq!(o.0.mean_iou, o.1.mean_iou);
    }

    #[test]
    #[ignore = "writes and evaluates the small corpus three times per split (minutes)"]
    fn dev_several_takes_match_no_worse() {
        compare(Split::Dev);
    }

    #[test]
    #[ignore = "writes and evaluates the small corpus three times per split (minutes)"]
    fn test_several_takes_match_no_worse() {
        compare(Split::Test);
    }
}

mod folders {
    //! Story folders with several takes, and bad takes.

    use super::*;
    use furi::read::readers::native_csv::write_with_precision;
    use furi::story::load_story;
    use furi::story::takes::take_of;
    use std::path::Path;

    #[test]
    fn take_numbers_come_from_the_stem() {
        assert_eq!(take_of("01_nami"), ("01_nami", 1));
        assert_eq!(take_of("01_nami.take2"), ("01_nami", 2));
        assert_eq!(take_of("01_nami.take12"), ("01_nami", 12));
        // Not a take number: a furi of its own.
        assert_eq!(take_of("01_nami.take1"), ("01_nami.take1", 1));
        assert_eq!(take_of("01_nami.takeX"), ("01_nami.takeX", 1));
        assert_eq!(take_of("01_nami.take+2"), ("01_nami.take+2", 1));
        assert_eq!(take_of(".take2"), (".take2", 1));
    }

    /// Writes take `take` of the first sample story's furi `furi` as `stem.csv`,
    /// and returns its true span's line for story.toml.
    fn write_take(dir: &Path, furi: usize, take: u32, stem: &str) -> String {
        let stories = stories();
        let (recording, span) = render_teacher_take(
            &varying_teacher("band folders"),
            &stories[0],
            furi,
            take,
            SAMPLE_RATE,
        )
        .unwrap();
        let mut bytes = Vec::new();
        write_with_precision(&recording, 1, &mut bytes).unwrap();
        std::fs::write(dir.join(format!("{stem}.csv")), bytes).unwrap();
        format!(
            "[furi.\"{stem}\"]\nstart_s = {}\nend_s = {}\n",
            span.start.0, span.end.0
        )
    }

    fn story_folder(stems: &[(usize, u32, &str)]) -> (tempfile::TempDir, String) {
        let dir = tempfile::tempdir().unwrap();
        let toml: String = stems
            .iter()
            .map(|&(f, k, stem)| write_take(dir.path(), f, k, stem))
            .collect();
        (dir, toml)
    }

    #[test]
    fn three_takes_make_one_furi_with_a_band_and_the_report_keys() {
        let names: Vec<String> = stories()[0].furi.iter().map(|f| f.name.clone()).collect();
        let (a2, a3) = (format!("{}.take2", names[0]), format!("{}.take3", names[0]));
        let (dir, toml) = story_folder(&[
            (0, 1, &names[0]),
            (0, 2, &a2),
            (0, 3, &a3),
            (1, 1, &names[1]),
        ]);
        std::fs::write(dir.path().join("story.toml"), toml).unwrap();
        let story = load_story(dir.path(), &Options::default()).unwrap();
        assert!(
            story.folder_warnings.is_empty(),
            "{:?}",
            story.folder_warnings
        );
        assert_eq!(story.references.len(), 2, "two furi, not four");
        let first = &story.references[0];
        assert_eq!(first.name, names[0]);
        assert_eq!(first.takes.len(), 2);
        assert_eq!(first.band.as_ref().unwrap().takes, 3);
        assert!(story.references[1].band.is_none(), "one take: no band");

        // A session: take 4 of the first furi, then the second furi.
        let (session, _) = render_teacher_take(
            &varying_teacher("band folders"),
            &stories()[0],
            0,
            4,
            SAMPLE_RATE,
        )
        .unwrap();
        let prepared =
            prepare_recording(Path::new("take4.csv"), session, &Options::default()).unwrap();
        let report =
            furi::analysis::analyze_prepared(&prepared, &story, &Options::default(), &mut |_| true)
                .unwrap();
        let found = report
            .furi
            .iter()
            .find(|f| f.present && f.name == names[0])
            .unwrap();
        let band = found.band.as_ref().expect("several takes: band keys");
        assert_eq!(band.teacher_takes, 3);
        assert_eq!(band.teacher_durations_s.len(), 3);
        assert!(band.teacher_duration_sd_s >= 0.05);
        assert_eq!(band.within_teacher_range, band.duration_z.abs() <= 2.0);
        assert_eq!(band.tempo_z.len(), found.tempo_pct.len());
        assert!(!band.trace_band.is_empty());
        let r_elbow = found.angles.iter().find(|a| a.name == "r_elbow").unwrap();
        let z = r_elbow.band.as_ref().unwrap();
        assert!(z.teacher_sd_deg >= 1.0 && z.z_rms >= z.z.abs());
        // One more take of the teacher is inside her variation.
        assert!(z.z_rms < 3.0, "{z:?}");
        let json = report.to_json();
        for key in [
            "\"teacher_takes\"",
            "\"duration_z\"",
            "\"teacher_sd_deg\"",
            "\"z_rms\"",
            "\"within_teacher_range\"",
        ] {
            assert!(json.contains(key), "{key}");
        }
        let again = furi::report::Report::from_json(&json).unwrap();
        assert_eq!(again.furi.len(), report.furi.len());
        assert!(again.furi.iter().any(|f| f.band.is_some()));
    }

    #[test]
    fn takes_listed_in_story_toml_make_the_same_band_as_takes_named_so() {
        let name = stories()[0].furi[0].name.clone();
        let (a2, a3) = (format!("{name}.take2"), format!("{name}.take3"));
        let (named, toml) = story_folder(&[(0, 1, &name), (0, 2, &a2), (0, 3, &a3)]);
        std::fs::write(named.path().join("story.toml"), &toml).unwrap();
        // The same files under names of their own, listed under the furi.
        let (listed, _) = story_folder(&[(0, 1, &name), (0, 2, "monday"), (0, 3, "tuesday")]);
        let toml = toml
            .replace(&format!("\"{a2}\""), "monday")
            .replace(&format!("\"{a3}\""), "tuesday")
            .replacen(
                &format!("[furi.\"{name}\"]\n"),
                &format!("[furi.\"{name}\"]\ntakes = [\"monday.csv\", \"tuesday\"]\n"),
                1,
            );
        std::fs::write(listed.path().join("story.toml"), &toml).unwrap();
        let a = load_story(named.path(), &Options::default()).unwrap();
        let b = load_story(listed.path(), &Options::default()).unwrap();
        assert_eq!(b.references.len(), 1, "one furi, not three: {toml}");
        assert_eq!(b.references[0].name, name);
        assert_eq!(b.references[0].takes.len(), 2);
        let (ba, bb) = (a.references[0].band.as_ref(), b.references[0].band.as_ref());
        assert_eq!(bb.map(|b| b.takes), Some(3));
        assert_eq!(format!("{ba:?}"), format!("{bb:?}"), "the same band");
    }

    #[test]
    fn a_listed_take_that_names_no_file_or_the_furi_itself_is_an_error() {
        let name = stories()[0].furi[0].name.clone();
        let (dir, _) = story_folder(&[(0, 1, &name), (0, 2, "monday")]);
        for (list, says) in [
            ("[\"friday.csv\"]", "'friday.csv' names no teacher file"),
            (
                &format!("[\"{name}.csv\"]") as &str,
                "is the furi's own file",
            ),
            ("[\"monday\", \"monday.csv\"]", "is already a take of furi"),
        ] {
            let toml = format!("[furi.{name}]\ntakes = {list}\n");
            std::fs::write(dir.path().join("story.toml"), &toml).unwrap();
            let e = load_story(dir.path(), &Options::default())
                .unwrap_err()
                .to_string();
            assert!(e.contains("story.toml") && e.contains(says), "{toml}: {e}");
            assert_eq!(e.lines().count(), 1);
        }
        let toml = format!("[furi.{name}]\nstart_s = 1.0\ntakes = [\"monday\"]\n");
        std::fs::write(dir.path().join("story.toml"), &toml).unwrap();
        let e = load_story(dir.path(), &Options::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("both start_s and end_s, or neither"), "{e}");
    }

    #[test]
    fn a_take_without_its_first_take_is_an_error_naming_it() {
        let stem = format!("{}.take2", stories()[0].furi[1].name);
        let (dir, _) = story_folder(&[(0, 1, &stories()[0].furi[0].name), (1, 2, &stem)]);
        let e = load_story(dir.path(), &Options::default())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains(&format!("{stem}.csv")) && e.contains("without its first take"),
            "{e}"
        );
        assert_eq!(e.lines().count(), 1);
    }

    #[test]
    fn an_unreadable_take_is_an_error_naming_it() {
        let name = stories()[0].furi[0].name.clone();
        let (dir, _) = story_folder(&[(0, 1, &name)]);
        std::fs::write(
            dir.path().join(format!("{name}.take2.csv")),
            "not,a\nmarker file",
        )
        .unwrap();
        let e = load_story(dir.path(), &Options::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains(&format!("{name}.take2.csv")), "{e}");
    }

    #[test]
    fn a_take_of_another_length_is_left_out_with_a_warning() {
        let name = stories()[0].furi[0].name.clone();
        let take2 = format!("{name}.take2");
        let (dir, toml) = story_folder(&[(0, 1, &name), (0, 2, &take2)]);
        // The second take's span cut to a third of a second: not the same furi.
        let toml: String = toml
            .split("[furi.")
            .filter(|s| !s.is_empty())
            .map(|s| {
                if s.starts_with(&format!("\"{take2}\"")) {
                    format!("[furi.\"{take2}\"]\nstart_s = 1.3\nend_s = 1.6\n")
                } else {
                    format!("[furi.{s}")
                }
            })
            .collect();
        std::fs::write(dir.path().join("story.toml"), toml).unwrap();
        let story = load_story(dir.path(), &Options::default()).unwrap();
        assert_eq!(story.references.len(), 1);
        assert!(story.references[0].band.is_none());
        let w = story.warnings();
        assert!(
            w.iter().any(|w| w.contains(&format!("{take2}.csv"))
                && w.contains("left out of the teacher's band")),
            "{w:?}"
        );
    }
}

mod dba {
    use furi::features::Features;
    use furi::matching::barycenter::barycenter;
    use furi::units::Hz;

    fn wave(frames: usize, amplitude: f32, speed: f32) -> Features {
        let data = (0..frames)
            .flat_map(|i| {
                let t = i as f32 / frames as f32 * speed;
                [amplitude * (t * 6.0).sin(), amplitude * (t * 6.0).cos()]
            })
            .collect();
        Features {
            rate: Hz(30.0),
            dims: 2,
            data,
            filled: Vec::new(),
        }
    }

    #[test]
    fn the_barycenter_of_one_take_twice_is_that_take() {
        let a = wave(90, 1.0, 1.0);
        let b = barycenter(&[&a, &a]).unwrap();
        assert_eq!(b.frames(), a.frames());
        for (x, y) in a.data.iter().zip(&b.data) {
            assert!((x - y).abs() < 1e-6);
        }
    }

    #[test]
    fn the_barycenter_averages_amplitude_and_keeps_the_first_takes_length() {
        let (a, b) = (wave(90, 1.0, 1.0), wave(100, 1.2, 1.0));
        let c = barycenter(&[&a, &b]).unwrap();
        assert_eq!(c.frames(), 90);
        // Amplitude halfway, 1.1, away from the ends where the alignment pins.
        let radius: Vec<f32> = (10..80)
            .map(|i| (c.row(i)[0].powi(2) + c.row(i)[1].powi(2)).sqrt())
            .collect();
        let mean = radius.iter().sum::<f32>() / radius.len() as f32;
        assert!((mean - 1.1).abs() < 0.03, "{mean}");
    }
}
