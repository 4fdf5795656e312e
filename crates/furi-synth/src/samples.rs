//! The bundled capture folder: teacher files and `story.toml` per story, the
//! students' sessions, and `ground_truth.json`.
//!
//! ```text
//! samples/
//!   README.md
//!   ground_truth.json
//!   teacher/<story>/<NN>_<name>.csv, story.toml
//!   sessions/<story>/<student>_take<k>.csv
//! ```

use super::teacher_takes::{render_teacher_take, varying_teacher};
use super::{Dancer, SAMPLE_RATE, Story, render_session, render_teacher, stories};
use furi_core::compare::truth::{GroundTruth, SessionTruth, TeacherTruth, TruthSpan};
use furi_core::read::readers::native_csv::write_with_precision;
use furi_core::recording::Recording;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// One student session of the samples.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SessionPlan {
    /// Index into [`stories`].
    pub story: usize,
    /// Student number: 1 is `s1`.
    pub student: u32,
    pub take: u32,
    /// The furi danced, as indices into the story.
    pub order: Vec<usize>,
}

impl SessionPlan {
    /// The file's path in the capture folder.
    pub fn file(&self, story: &Story) -> String {
        format!(
            "sessions/{}/s{}_take{}.csv",
            story.name, self.student, self.take
        )
    }
}

/// Three students dance each story twice (like the paper); then two more takes for
/// the presence tests: s2 leaves out the middle furi of the first story, s3 dances
/// the second furi of the second story twice.
pub fn sample_sessions() -> Vec<SessionPlan> {
    let mut plans = Vec::new();
    for story in 0..2 {
        for student in 1..=3 {
            for take in 1..=2 {
                plans.push(SessionPlan {
                    story,
                    student,
                    take,
                    order: vec![0, 1, 2],
                });
            }
        }
    }
    plans.push(SessionPlan {
        story: 0,
        student: 2,
        take: 3,
        order: vec![0, 2],
    });
    plans.push(SessionPlan {
        story: 1,
        student: 3,
        take: 3,
        order: vec![0, 1, 1, 2],
    });
    plans
}

fn io_error(e: impl std::fmt::Display) -> io::Error {
    io::Error::other(e.to_string())
}

/// Writes one file, creating its folder.
fn write_file(dir: &Path, relative: &str, bytes: &[u8]) -> io::Result<PathBuf> {
    let path = dir.join(relative);
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent)?;
    }
    let mut file = io::BufWriter::new(std::fs::File::create(&path)?);
    file.write_all(bytes)?;
    file.flush()?;
    Ok(path)
}

fn csv_bytes(recording: &Recording) -> io::Result<Vec<u8>> {
    let mut out = Vec::with_capacity(recording.frame_count() * 700);
    // 0.1 mm: finer than any optical system's accuracy, and it keeps the folder small.
    write_with_precision(recording, 1, &mut out)?;
    Ok(out)
}

/// `story.toml`: the furi span of each teacher file.
fn story_toml(story: &Story, spans: &[TruthSpan]) -> String {
    let mut text = format!(
        "# {}: where the furi is inside each teacher file, seconds from its first frame.\n\
         # Written by `furi make-samples`; ../../ground_truth.json holds the same spans.\n",
        story.title
    );
    for span in spans {
        // A take's stem has a dot: quoted, as TOML wants it.
        let key = if span.name.contains('.') {
            format!("\"{}\"", span.name)
        } else {
            span.name.clone()
        };
        let _ = write!(
            text,
            "\n[furi.{key}]\nstart_s = {:.6}\nend_s = {:.6}\n",
            span.start.0, span.end.0
        );
    }
    text
}

/// The story whose teacher danced every furi three times, for the teacher's band:
/// `NN_<furi>.take2.csv` and `.take3.csv` beside each `NN_<furi>.csv`, all by the
/// samples' teacher with her take-to-take variation
/// ([`crate::teacher_takes::varying_teacher`]).
pub const BAND_STORY: &str = "haru_no_umi";
/// Takes of each furi of [`BAND_STORY`], the first included.
pub const BAND_TAKES: u32 = 3;

/// Every take of every furi of `story`, the first takes first, each named by its
/// file stem: all three by the one teacher, so that the first is one of her takes
/// like the others (and not the choreography danced exactly).
fn teacher_takes(story: &Story) -> io::Result<Vec<(Recording, TruthSpan)>> {
    let teacher = varying_teacher("teacher");
    (1..=BAND_TAKES)
        .flat_map(|k| (0..story.furi.len()).map(move |i| (i, k)))
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|(i, k)| {
            let (recording, mut span) =
                render_teacher_take(&teacher, story, i, k, SAMPLE_RATE).map_err(io_error)?;
            if k > 1 {
                span.name = format!("{}.take{k}", span.name);
            }
            Ok((recording, span))
        })
        .collect()
}

/// Writes the whole sample capture folder into `dir` (created if needed). Only the
/// files it makes are overwritten. Returns the paths written.
pub fn write_samples(dir: &Path) -> io::Result<Vec<PathBuf>> {
    let stories = stories();
    let teacher = Dancer::teacher();
    let mut written = Vec::new();
    let mut teacher_truth = Vec::new();
    for story in &stories {
        let rendered = if story.name == BAND_STORY {
            teacher_takes(story)?
        } else {
            (0..story.furi.len())
                .into_par_iter()
                .map(|i| render_teacher(&teacher, story, i, SAMPLE_RATE).map_err(io_error))
                .collect::<io::Result<_>>()?
        };
        let mut spans = Vec::new();
        for (recording, span) in rendered {
            let file = format!("teacher/{}/{}.csv", story.name, span.name);
            written.push(write_file(dir, &file, &csv_bytes(&recording)?)?);
            teacher_truth.push(TeacherTruth {
                file,
                story: story.name.to_string(),
                name: span.name.clone(),
                start_s: span.start.0,
                end_s: span.end.0,
            });
            spans.push(span);
        }
        written.push(write_file(
            dir,
            &format!("teacher/{}/story.toml", story.name),
            story_toml(story, &spans).as_bytes(),
        )?);
    }

    let plans = sample_sessions();
    let sessions: Vec<(SessionTruth, Vec<u8>)> = plans
        .par_iter()
        .map(|plan| {
            let story = stories
                .get(plan.story)
                .ok_or_else(|| io_error("a session plan names a story that does not exist"))?;
            let student = Dancer::student(plan.student);
            let (recording, furi) =
                render_session(&student, story, &plan.order, plan.take, SAMPLE_RATE)
                    .map_err(io_error)?;
            let truth = SessionTruth {
                file: plan.file(story),
                story: story.name.to_string(),
                student: student.name.clone(),
                take: plan.take,
                furi,
                kind: None,
            };
            Ok((truth, csv_bytes(&recording)?))
        })
        .collect::<io::Result<_>>()?;
    let mut session_truth = Vec::new();
    for (truth, bytes) in sessions {
        written.push(write_file(dir, &truth.file, &bytes)?);
        session_truth.push(truth);
    }

    let truth = GroundTruth {
        rate_hz: Some(SAMPLE_RATE.0),
        generator: "furi make-samples".into(),
        sessions: session_truth,
        teacher: teacher_truth,
    };
    let mut json = serde_json::to_string_pretty(&truth).map_err(io_error)?;
    json.push('\n');
    written.push(write_file(dir, "ground_truth.json", json.as_bytes())?);
    written.push(write_file(dir, "README.md", readme(&stories).as_bytes())?);
    Ok(written)
}

fn readme(stories: &[Story]) -> String {
    let mut text = String::from(
        "# furi sample capture folder\n\n\
         Synthetic nihon buyo motion capture made by `furi make-samples` (deterministic: running it\n\
         again gives the same files). A forward-kinematics dancer wears the paper's 32 markers\n\
         (labels `1`..`32`, roles as in METHOD.md, 32 the fan in the right hand); 60 Hz, millimetres,\n\
         y up, furi's native CSV. Empty cells are occluded markers.\n\n\
         - `teacher/<story>/NN_<furi>.csv`: the teacher dancing one furi alone, standing still for\n\
           1.2 s before and 1 s after; `story.toml` gives each furi's span in its file.\n\
         - `teacher/haru_no_umi/NN_<furi>.take2.csv`, `.take3.csv`: two more takes of each furi of\n\
           that story, for the teacher's band (docs/band.md). The teacher never dances a furi twice\n\
           the same way: from take to take her tempo varies within 6 %, each key's timing within\n\
           3 %, a warp inside the furi within 2.5 % and her amplitude within 3 % (the truth of the\n\
           band); the first take is the one matched, and one of her takes like the others.\n\
         - `sessions/<story>/<student>_take<k>.csv`: students s1, s2, s3 dancing the whole story,\n\
           twice each. `fuji_musume/s2_take3` leaves out the middle furi; `haru_no_umi/s3_take3`\n\
           dances the second furi twice.\n\
         - `ground_truth.json`: the true span of every furi in every file (seconds from the file's\n\
           first frame; start = the frame the motion leaves the base pose, end = the frame it is\n\
           back), for `furi eval`.\n\n\
         Students differ in height (1.55-1.75 m), marker placement, room position and heading,\n\
         tempo (0.8-1.25), timing of each key pose (up to 15 %), a smooth time warp inside each\n\
         furi, amplitude (0.85-1.15), posture, sway, marker noise (0.5-1 mm) and occlusions.\n",
    );
    for story in stories {
        let _ = write!(text, "\n## {} - {}\n\n", story.name, story.title);
        for furi in &story.furi {
            let _ = writeln!(
                text,
                "- `{}` ({:.1} s): {}",
                furi.name,
                furi.duration(),
                furi.description
            );
        }
    }
    text
}
