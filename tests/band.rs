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
    let name = if take == 1 { name } else { format!("{name}.take{take}") };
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
            for a in 0..angles {
                if let (Some(t), Some(e)) = (truth.angle_sd_deg(a), band.angle_sd_deg(a)) {
                    floor_of[a] = t < TEACHER_SD_FLOOR_DEG;
                    if t >= TEACHER_SD_FLOOR_DEG {
                        ratios.push(e / t);
                    }
                }
            }
            let (mut z, mut z_floored) = (Vec::new(), Vec::new());
            for student in &takes[POPULATION_TAKES as usize..] {
                let (path, _) = aligned_onto(&three, student).unwrap();
                let path: Vec<(usize, usize)> = path.iter().map(|&(t, s)| (s, t)).collect();
                for (a, values) in band.z_along(&student.prepared.angles, &path).iter().enumerate() {
                    if floor_of[a] {
                        z_floored.extend(values);
                    } else {
                        z.extend(values);
                    }
                }
            }
            Figures { ratios, z, z_floored }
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
    (mean, (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt())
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
    use std::path::Path;

    fn evaluated(split: Split, takes: u32, choice: TakeChoice) -> Evaluation {
        let dir = tempfile::tempdir().unwrap();
        let real = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/real");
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
        for (label, e) in [
            ("one take", &one),
            ("three takes, first matched", &first),
            ("three takes, medoid matched", &medoid),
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
