//! Furi with known holds, to choose the hold parameters on (the dev split) and to
//! measure them (the test split, other seeds): a random furi of the corpus
//! ([`crate::corpus::phrases`]) danced by the flowing dancer, some keys held
//! for 0.1-1.5 s, or (a flowing case) none held at all. What varies from case to
//! case: the furi, the holds, the dancer's body (1.45-1.83 m), sway (none, or 0.5-2
//! times a standing person's), marker noise (0.4-1.5 mm), the rate (60, 100, 120 Hz),
//! tempo (0.7-1.4) and where in the room the dancer stands and faces.
//!
//! Truth is the continuous time of each hold's first and last instant, seconds from
//! the take's first frame.

use super::capture::capture_motion;
use super::corpus::Split;
use super::corpus::flow::{Dancing, FlowBuilder};
use super::corpus::phrases::random_furi;
use super::dancer::Dancer;
use super::kinematics::markers;
use super::rng::{Rng, fnv1a};
use super::timeline::Placing;
use furi_core::error::AnalysisError;
use furi_core::recording::Recording;
use furi_core::units::{Hz, Seconds};

/// How one case is made.
#[derive(Clone, Debug, PartialEq)]
pub struct HoldSpec {
    pub seed: u64,
    /// No key is held: no hold may be found.
    pub flowing: bool,
    /// Sway relative to a standing person's (0: none).
    pub sway: f64,
    pub noise_mm: f64,
    pub rate: Hz,
    /// Factor on every transition and hold (above 1: slower).
    pub tempo: f64,
    pub placing: Placing,
}

impl HoldSpec {
    /// Case `index` of a split: every fourth flowing, every other one with sway.
    pub fn draw(split: Split, index: usize) -> HoldSpec {
        let seed = fnv1a(&format!("holds {} {index}", split.name()));
        let mut rng = Rng::derive(seed, "spec");
        HoldSpec {
            seed,
            flowing: index % 4 == 3,
            sway: if index.is_multiple_of(2) {
                0.0
            } else {
                rng.range(0.5, 2.0)
            },
            noise_mm: rng.range(0.4, 1.5),
            rate: Hz([60.0, 100.0, 120.0][rng.below(3)]),
            tempo: rng.range(0.7, 1.4),
            placing: Placing {
                x: rng.symmetric(1500.0),
                z: rng.symmetric(1500.0),
                yaw: rng.range(-180.0, 180.0),
            },
        }
    }
}

/// One rendered case.
#[derive(Clone, Debug)]
pub struct HoldCase {
    pub recording: Recording,
    /// The furi inside the take, seconds.
    pub furi: (Seconds, Seconds),
    /// The true holds inside the furi.
    pub holds: Vec<(Seconds, Seconds)>,
}

/// Standing before the furi (the noise floor is measured there) and after it.
const LEAD_S: f64 = 1.2;
const TAIL_S: f64 = 1.0;

/// Renders a case: standing, the furi, standing.
pub fn render(spec: &HoldSpec) -> Result<HoldCase, AnalysisError> {
    let mut rng = Rng::derive(spec.seed, "furi");
    let furi = random_furi(&mut rng, 1, spec.flowing);
    let last = furi.keys.len().saturating_sub(1);
    let keys: Vec<(f64, f64)> = furi
        .keys
        .iter()
        .enumerate()
        .map(|(k, key)| {
            let hold = if !spec.flowing && k < last && rng.chance(0.45) {
                rng.range(0.1, 1.5)
            } else {
                0.0
            };
            (key.transition * spec.tempo, hold * spec.tempo)
        })
        .collect();
    let mut dancer = Dancer::random_student(fnv1a(&format!("holds dancer {}", spec.seed)));
    dancer.style.sway = spec.sway;
    dancer.style.noise_mm = spec.noise_mm;
    let mut builder = FlowBuilder::new(&dancer, spec.placing);
    builder.hold(LEAD_S);
    let start = builder.time();
    let mut holds = Vec::new();
    let mut t = start;
    for &(transition, hold) in &keys {
        // FlowBuilder never moves faster than this between two keys.
        t += transition.max(0.05);
        if hold > 0.0 {
            holds.push((Seconds(t), Seconds(t + hold)));
        }
        t += hold;
    }
    let dancing = Dancing {
        keys,
        amplitude: [1.0; 5],
    };
    builder.furi(&furi, &dancing);
    let end = builder.time();
    builder.hold(TAIL_S);
    let (flow, _) = builder.finish(&mut Rng::derive(spec.seed, "sway"));
    let frames = (flow.duration() * spec.rate.0).floor() as usize + 1;
    let at = |t: f64| markers(&dancer.body, &dancer.placement, &flow.sample(t));
    let recording = capture_motion(
        &at,
        spec.noise_mm,
        spec.rate,
        frames,
        &mut Rng::derive(spec.seed, "noise"),
        &[],
    )?;
    Ok(HoldCase {
        recording,
        furi: (Seconds(start), Seconds(end)),
        holds,
    })
}

/// The holds furi finds in a case's furi with `params`, seconds from the take's start.
pub fn found(
    case: &HoldCase,
    params: &furi_core::body::holds::HoldParams,
) -> Result<Vec<(Seconds, Seconds)>, furi_core::error::Error> {
    Ok(found_in(&prepared(case)?, case, params))
}

/// A case's take read as furi reads a session.
pub fn prepared(
    case: &HoldCase,
) -> Result<furi_core::read::prepare::PreparedRecording, furi_core::error::Error> {
    furi_core::read::prepare::prepare_recording(
        std::path::Path::new("holds.csv"),
        case.recording.clone(),
        &furi_core::read::prepare::Options::default(),
    )
}

/// [`found`] on a take already prepared.
pub fn found_in(
    prepared: &furi_core::read::prepare::PreparedRecording,
    case: &HoldCase,
    params: &furi_core::body::holds::HoldParams,
) -> Vec<(Seconds, Seconds)> {
    let rate = prepared.body.rate;
    let first = (case.furi.0.0 * rate.0).ceil() as usize;
    let last = (case.furi.1.0 * rate.0).floor() as usize;
    let standing = rate.frames_in(furi_core::read::prepare::Options::default().standing);
    let offset = first as f64 / rate.0;
    furi_core::body::holds::in_range(&prepared.body, first..last + 1, standing, params)
        .into_iter()
        .map(|h| (Seconds(h.start.0 + offset), Seconds(h.end.0 + offset)))
        .collect()
}

/// How found holds compare with the truth of one case.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HoldScore {
    /// |found - true| of every start and end of the holds found, seconds.
    pub edge_errors: Vec<f64>,
    /// The true holds not found: their durations, seconds.
    pub missed: Vec<f64>,
    /// Holds found where there is none.
    pub false_holds: usize,
}

impl HoldScore {
    /// A found hold is the true hold it overlaps most (each true hold found once).
    pub fn of(found: &[(Seconds, Seconds)], truth: &[(Seconds, Seconds)]) -> HoldScore {
        let overlap = |a: (Seconds, Seconds), b: (Seconds, Seconds)| {
            (a.1.0.min(b.1.0) - a.0.0.max(b.0.0)).max(0.0)
        };
        let mut used = vec![false; truth.len()];
        let mut score = HoldScore::default();
        for &f in found {
            let best = (0..truth.len())
                .filter(|&k| !used[k] && overlap(f, truth[k]) > 0.0)
                .max_by(|&a, &b| overlap(f, truth[a]).total_cmp(&overlap(f, truth[b])));
            match best {
                Some(k) => {
                    used[k] = true;
                    score.edge_errors.push((f.0.0 - truth[k].0.0).abs());
                    score.edge_errors.push((f.1.0 - truth[k].1.0).abs());
                }
                None => score.false_holds += 1,
            }
        }
        score.missed = truth
            .iter()
            .zip(&used)
            .filter(|(_, u)| !**u)
            .map(|(t, _)| t.1.0 - t.0.0)
            .collect();
        score
    }

    pub fn add(&mut self, other: HoldScore) {
        self.edge_errors.extend(other.edge_errors);
        self.missed.extend(other.missed);
        self.false_holds += other.false_holds;
    }

    /// The median edge error, seconds (NaN with none).
    pub fn median_edge_error(&self) -> f64 {
        let mut e = self.edge_errors.clone();
        if e.is_empty() {
            return f64::NAN;
        }
        e.sort_by(f64::total_cmp);
        e[e.len() / 2]
    }

    /// The longest true hold missed, seconds (0 with none).
    pub fn longest_missed(&self) -> f64 {
        self.missed.iter().copied().fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_held_case_holds_and_a_flowing_one_does_not() {
        let held = (0..8)
            .map(|i| HoldSpec::draw(Split::Dev, i))
            .find(|s| !s.flowing)
            .unwrap();
        let case = render(&held).unwrap();
        let flowing = HoldSpec::draw(Split::Dev, 3);
        assert!(flowing.flowing);
        assert!(render(&flowing).unwrap().holds.is_empty());
        for &(a, b) in &case.holds {
            assert!(a.0 > case.furi.0.0 && b.0 < case.furi.1.0 && b.0 > a.0);
        }
    }

    #[test]
    fn scoring_pairs_overlapping_holds_and_counts_the_rest() {
        let s = |a: f64, b: f64| (Seconds(a), Seconds(b));
        let score = HoldScore::of(&[s(1.02, 1.5), s(3.0, 3.4)], &[s(1.0, 1.52), s(2.0, 2.5)]);
        assert_eq!(score.false_holds, 1);
        assert_eq!(score.missed, vec![0.5]);
        assert!((score.median_edge_error() - 0.02).abs() < 1e-9);
    }
}
