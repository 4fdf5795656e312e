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
