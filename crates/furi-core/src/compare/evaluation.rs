//! Evaluation against ground truth: how far the furi found are from the true ones.
//!
//! The ground-truth file (`ground_truth.json` in a capture folder, as the samples
//! have) lists for each session file its story and the furi really danced, in order,
//! with their true start and end in seconds from the file's first frame.

use crate::analysis::{Options, analyze_session};
use crate::error::Error;
use crate::report::Report;
use crate::story::{Story, TakeChoice, load_story_choosing};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

pub use super::truth::{GroundTruth, SessionTruth as TruthSession, TruthSpan};

/// One true or found furi instance, matched where possible.
#[derive(Clone, Debug, Serialize)]
pub struct InstanceResult {
    pub session: String,
    pub name: String,
    /// "hit" (true and found), "missed" (true, not found), "false" (found, not true).
    pub outcome: String,
    pub true_start_s: Option<f64>,
    pub true_end_s: Option<f64>,
    pub found_start_s: Option<f64>,
    pub found_end_s: Option<f64>,
    pub start_error_s: Option<f64>,
    pub end_error_s: Option<f64>,
    pub duration_error_s: Option<f64>,
    pub duration_error_pct: Option<f64>,
    pub iou: Option<f64>,
    /// The confidence furi gave a found instance.
    pub confidence: Option<f64>,
}

/// A boundary error within this is right, for the confidence calibration.
pub const RIGHT_WITHIN_S: f64 = 0.25;

/// The confidence bins of the calibration table: lower edges, the last bin closed.
const CALIBRATION_EDGES: [f64; 6] = [0.0, 0.5, 0.7, 0.9, 0.95, 0.99];

/// One bin of the confidence calibration: of the furi shown with a confidence in
/// `[from, to)`, how many had both boundaries within [`RIGHT_WITHIN_S`] (a false
/// one is wrong).
#[derive(Clone, Debug, Serialize)]
pub struct CalibrationBin {
    pub from: f64,
    pub to: f64,
    pub shown: usize,
    pub right: usize,
    pub mean_confidence: f64,
}

#[derive(Clone, Debug, Serialize)]
pub struct Overall {
    pub sessions: usize,
    pub true_furi: usize,
    pub found_furi: usize,
    pub hits: usize,
    pub presence_precision: f64,
    pub presence_recall: f64,
    pub median_abs_boundary_error_s: f64,
    pub max_abs_boundary_error_s: f64,
    pub mean_signed_start_error_s: f64,
    pub mean_signed_end_error_s: f64,
    pub mean_abs_start_error_s: f64,
    pub mean_abs_end_error_s: f64,
    pub mean_signed_duration_error_pct: f64,
    pub mean_abs_duration_error_pct: f64,
    pub mean_iou: f64,
    pub calibration: Vec<CalibrationBin>,
}

#[derive(Clone, Debug, Serialize)]
pub struct Evaluation {
    pub criterion: String,
    pub overall: Overall,
    pub per_furi: BTreeMap<String, Overall>,
    /// Per kind of session (synthetic, real), where the ground truth says.
    pub per_kind: BTreeMap<String, Overall>,
    pub instances: Vec<InstanceResult>,
    pub errors: Vec<String>,
}

/// Reads the ground truth of a capture folder.
pub fn read_ground_truth(dir: &Path) -> Result<GroundTruth, Error> {
    let path = dir.join("ground_truth.json");
    let text = std::fs::read_to_string(&path).map_err(|e| Error::io(&path, e))?;
    serde_json::from_str(&text).map_err(|e| Error::config(&path, e.to_string()))
}

/// Analyses every session of the ground truth and compares.
pub fn evaluate(dir: &Path, options: &Options) -> Result<Evaluation, Error> {
    evaluate_choosing(dir, options, TakeChoice::First)
}

/// [`evaluate`] matching, of a furi with several teacher takes, the take `choice` says.
pub fn evaluate_choosing(
    dir: &Path,
    options: &Options,
    choice: TakeChoice,
) -> Result<Evaluation, Error> {
    let truth = read_ground_truth(dir)?;
    let mut stories: BTreeMap<String, Story> = BTreeMap::new();
    for s in &truth.sessions {
        if !stories.contains_key(&s.story) {
            let story =
                load_story_choosing(&dir.join("teacher").join(&s.story), options, None, choice)?;
            stories.insert(s.story.clone(), story);
        }
    }
    let analysed: Vec<(usize, Result<Report, Error>)> = truth
        .sessions
        .par_iter()
        .enumerate()
        .map(|(i, s)| {
            (
                i,
                analyze_session(&dir.join(&s.file), &stories[&s.story], options, &mut |_| {
                    true
                }),
            )
        })
        .collect();
    let mut instances = Vec::new();
    let mut errors = Vec::new();
    let mut kinds: BTreeMap<String, Vec<InstanceResult>> = BTreeMap::new();
    let mut sessions_of_kind: BTreeMap<String, usize> = BTreeMap::new();
    for (i, result) in analysed {
        let session = &truth.sessions[i];
        match result {
            Ok(report) => {
                let of_session = match_instances(session, &report);
                if let Some(kind) = &session.kind {
                    kinds
                        .entry(kind.clone())
                        .or_default()
                        .extend(of_session.iter().cloned());
                    *sessions_of_kind.entry(kind.clone()).or_default() += 1;
                }
                instances.extend(of_session);
            }
            Err(e) => errors.push(e.to_string()),
        }
    }
    let overall = summarise(&instances, truth.sessions.len());
    let per_kind = kinds
        .iter()
        .map(|(kind, of)| (kind.clone(), summarise(of, sessions_of_kind[kind])))
        .collect();
    let mut names: Vec<String> = instances.iter().map(|i| i.name.clone()).collect();
    names.sort();
    names.dedup();
    let per_furi = names
        .into_iter()
        .map(|n| {
            let of: Vec<InstanceResult> =
                instances.iter().filter(|i| i.name == n).cloned().collect();
            let sessions = of
                .iter()
                .map(|i| i.session.as_str())
                .collect::<std::collections::BTreeSet<_>>()
                .len();
            (n, summarise(&of, sessions))
        })
        .collect();
    Ok(Evaluation {
        criterion: options.criterion.name().to_string(),
        overall,
        per_furi,
        per_kind,
        instances,
        errors,
    })
}

fn iou(a: (f64, f64), b: (f64, f64)) -> f64 {
    let inter = (a.1.min(b.1) - a.0.max(b.0)).max(0.0);
    let union = (a.1.max(b.1) - a.0.min(b.0)).max(1e-12);
    inter / union
}

/// Pairs true and found instances of the same furi by overlap (greedy, best first).
fn match_instances(session: &TruthSession, report: &Report) -> Vec<InstanceResult> {
    let found: Vec<_> = report.furi.iter().filter(|f| f.present).collect();
    let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
    for (t, truth) in session.furi.iter().enumerate() {
        for (f, fu) in found.iter().enumerate() {
            if fu.name == truth.name {
                let o = iou((truth.start.0, truth.end.0), (fu.start_s, fu.end_s));
                if o > 0.0 {
                    pairs.push((o, t, f));
                }
            }
        }
    }
    pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
    let mut truth_used = vec![None; session.furi.len()];
    let mut found_used = vec![false; found.len()];
    for (_, t, f) in pairs {
        if truth_used[t].is_none() && !found_used[f] {
            truth_used[t] = Some(f);
            found_used[f] = true;
        }
    }
    let mut out = Vec::new();
    for (t, truth) in session.furi.iter().enumerate() {
        let base = InstanceResult {
            session: session.file.clone(),
            name: truth.name.clone(),
            outcome: "missed".into(),
            true_start_s: Some(truth.start.0),
            true_end_s: Some(truth.end.0),
            found_start_s: None,
            found_end_s: None,
            start_error_s: None,
            end_error_s: None,
            duration_error_s: None,
            duration_error_pct: None,
            iou: None,
            confidence: None,
        };
        out.push(match truth_used[t] {
            None => base,
            Some(f) => {
                let fu = found[f];
                let true_d = truth.end.0 - truth.start.0;
                let d_err = fu.duration_s - true_d;
                InstanceResult {
                    outcome: "hit".into(),
                    found_start_s: Some(fu.start_s),
                    found_end_s: Some(fu.end_s),
                    start_error_s: Some(fu.start_s - truth.start.0),
                    end_error_s: Some(fu.end_s - truth.end.0),
                    duration_error_s: Some(d_err),
                    duration_error_pct: Some(if true_d > 0.0 {
                        d_err / true_d * 100.0
                    } else {
                        0.0
                    }),
                    iou: Some(iou((truth.start.0, truth.end.0), (fu.start_s, fu.end_s))),
                    confidence: Some(fu.confidence),
                    ..base
                }
            }
        });
    }
    for (f, fu) in found.iter().enumerate() {
        if !found_used[f] {
            out.push(InstanceResult {
                session: session.file.clone(),
                name: fu.name.clone(),
                outcome: "false".into(),
                true_start_s: None,
                true_end_s: None,
                found_start_s: Some(fu.start_s),
                found_end_s: Some(fu.end_s),
                start_error_s: None,
                end_error_s: None,
                duration_error_s: None,
                duration_error_pct: None,
                iou: None,
                confidence: Some(fu.confidence),
            });
        }
    }
    out
}

/// Whether a found instance is right: true, with both boundaries within
/// [`RIGHT_WITHIN_S`].
fn is_right(i: &InstanceResult) -> bool {
    i.outcome == "hit"
        && [i.start_error_s, i.end_error_s]
            .iter()
            .all(|e| e.is_some_and(|e| e.abs() <= RIGHT_WITHIN_S))
}

/// The calibration table of the found instances.
fn calibration(instances: &[InstanceResult]) -> Vec<CalibrationBin> {
    let shown: Vec<(&InstanceResult, f64)> = instances
        .iter()
        .filter_map(|i| i.confidence.map(|c| (i, c)))
        .collect();
    CALIBRATION_EDGES
        .iter()
        .enumerate()
        .map(|(k, &from)| {
            let to = CALIBRATION_EDGES.get(k + 1).copied().unwrap_or(1.0);
            let last = k + 1 == CALIBRATION_EDGES.len();
            let inside: Vec<&(&InstanceResult, f64)> = shown
                .iter()
                .filter(|(_, c)| *c >= from && (*c < to || (last && *c <= to)))
                .collect();
            CalibrationBin {
                from,
                to,
                shown: inside.len(),
                right: inside.iter().filter(|(i, _)| is_right(i)).count(),
                mean_confidence: mean(&inside.iter().map(|(_, c)| *c).collect::<Vec<_>>()),
            }
        })
        .collect()
}

fn mean(values: &[f64]) -> f64 {
    if values.is_empty() {
        0.0
    } else {
        values.iter().sum::<f64>() / values.len() as f64
    }
}

fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        (values[n / 2 - 1] + values[n / 2]) / 2.0
    }
}

fn summarise(instances: &[InstanceResult], sessions: usize) -> Overall {
    let hits: Vec<&InstanceResult> = instances.iter().filter(|i| i.outcome == "hit").collect();
    let true_furi = instances.iter().filter(|i| i.outcome != "false").count();
    let found_furi = instances.iter().filter(|i| i.outcome != "missed").count();
    let mut boundary: Vec<f64> = hits
        .iter()
        .flat_map(|i| [i.start_error_s, i.end_error_s])
        .flatten()
        .map(f64::abs)
        .collect();
    let max_abs = boundary.iter().copied().fold(0.0, f64::max);
    let starts: Vec<f64> = hits.iter().filter_map(|i| i.start_error_s).collect();
    let ends: Vec<f64> = hits.iter().filter_map(|i| i.end_error_s).collect();
    let d_pct: Vec<f64> = hits.iter().filter_map(|i| i.duration_error_pct).collect();
    let ious: Vec<f64> = hits.iter().filter_map(|i| i.iou).collect();
    Overall {
        sessions,
        true_furi,
        found_furi,
        hits: hits.len(),
        presence_precision: if found_furi > 0 {
            hits.len() as f64 / found_furi as f64
        } else {
            1.0
        },
        presence_recall: if true_furi > 0 {
            hits.len() as f64 / true_furi as f64
        } else {
            1.0
        },
        median_abs_boundary_error_s: median(&mut boundary),
        max_abs_boundary_error_s: max_abs,
        mean_signed_start_error_s: mean(&starts),
        mean_signed_end_error_s: mean(&ends),
        mean_abs_start_error_s: mean(&starts.iter().map(|v| v.abs()).collect::<Vec<_>>()),
        mean_abs_end_error_s: mean(&ends.iter().map(|v| v.abs()).collect::<Vec<_>>()),
        mean_signed_duration_error_pct: mean(&d_pct),
        mean_abs_duration_error_pct: mean(&d_pct.iter().map(|v| v.abs()).collect::<Vec<_>>()),
        mean_iou: mean(&ious),
        calibration: calibration(instances),
    }
}
