//! Zero-lag Butterworth low-pass filtering of marker trajectories (`--lowpass HZ`).
//!
//! A digital Butterworth low-pass of even order N (bilinear transform with
//! pre-warping, as N/2 second-order sections) is run forward and then backward over
//! each continuous run of seen samples: the phase cancels (zero lag) and the magnitude
//! is squared, so the effective order is 2N (the default, N = 2, gives a 4th-order
//! zero-lag filter). Squaring the magnitude moves the half-power point down; the
//! one-pass design cut-off is raised so that the double pass is at -3 dB at the cut-off
//! asked for (Winter's correction, exact for a digital Butterworth:
//! tan(pi fd / fs) = tan(pi fc / fs) / (sqrt 2 - 1)^(1 / 2N)).
//!
//! Each run is padded at both ends by its odd reflection (2 x0 - x[k]) and every
//! section starts in the steady state of the run's first padded sample, so that the ends
//! carry no step transient. A missing sample is never filtered across: the two sides of
//! a remaining gap are filtered apart and the gap stays missing. Apply after gap filling.

use crate::error::AnalysisError;
use crate::recording::Recording;
use crate::units::{FrameSpan, Hz};
use glam::Vec3;
use std::f64::consts::PI;

/// The order of one pass that `--lowpass` uses.
pub const DEFAULT_ORDER: usize = 2;

/// One second-order section, transposed direct form II, `a0` = 1.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
}

impl Biquad {
    /// The low-pass section of quality `q` at the pre-warped frequency `k` = tan(pi f / fs).
    fn low_pass(k: f64, q: f64) -> Biquad {
        let norm = 1.0 / (1.0 + k / q + k * k);
        let b0 = k * k * norm;
        Biquad {
            b: [b0, 2.0 * b0, b0],
            a: [2.0 * (k * k - 1.0) * norm, (1.0 - k / q + k * k) * norm],
        }
    }

    /// Filters in place, starting as if the input had always been `samples[0]`.
    fn run(&self, samples: &mut [f64]) {
        let Some(&first) = samples.first() else {
            return;
        };
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        // The steady state of a constant input (the section's DC gain is 1).
        let mut z2 = (b2 - a2) * first;
        let mut z1 = (b1 - a1) * first + z2;
        for x in samples.iter_mut() {
            let input = *x;
            let y = b0 * input + z1;
            z1 = b1 * input - a1 * y + z2;
            z2 = b2 * input - a2 * y;
            *x = y;
        }
    }
}

/// A zero-lag Butterworth low-pass filter for one sampling rate.
#[derive(Clone, Debug, PartialEq)]
pub struct Butterworth {
    cutoff: Hz,
    rate: Hz,
    order: usize,
    design_cutoff: Hz,
    sections: Vec<Biquad>,
}

impl Butterworth {
    /// A low-pass of `order` per pass (even, at least 2) whose forward-backward run is
    /// at -3 dB at `cutoff`. Refuses a cut-off that is not positive or not below the
    /// Nyquist frequency (half the rate).
    pub(crate) fn low_pass(
        cutoff: Hz,
        rate: Hz,
        order: usize,
    ) -> Result<Butterworth, AnalysisError> {
        if !rate.is_usable() {
            return Err(AnalysisError::Invalid(format!(
                "low-pass filter: frame rate {} is not usable",
                rate.0
            )));
        }
        let nyquist = rate.0 / 2.0;
        if !(cutoff.0.is_finite() && cutoff.0 > 0.0) {
            return Err(AnalysisError::Invalid(format!(
                "low-pass cut-off {} Hz is not a positive number",
                cutoff.0
            )));
        }
        if cutoff.0 >= nyquist {
            return Err(AnalysisError::Invalid(format!(
                "low-pass cut-off {} Hz is at or above the Nyquist frequency {} Hz of this {} Hz recording",
                cutoff.0, nyquist, rate.0
            )));
        }
        if order < 2 || !order.is_multiple_of(2) {
            return Err(AnalysisError::Invalid(format!(
                "low-pass order {order} is not an even number of at least 2"
            )));
        }
        let correction = (2f64.sqrt() - 1.0).powf(1.0 / (2 * order) as f64);
        let k = (PI * cutoff.0 / rate.0).tan() / correction;
        let sections = (0..order / 2)
            .map(|i| {
                let angle = PI * (2 * i + 1) as f64 / (2 * order) as f64;
                Biquad::low_pass(k, 1.0 / (2.0 * angle.cos()))
            })
            .collect();
        Ok(Butterworth {
            cutoff,
            rate,
            order,
            design_cutoff: Hz(k.atan() * rate.0 / PI),
            sections,
        })
    }

    /// The order of one pass.
    pub fn order(&self) -> usize {
        self.order
    }

    /// The order of the forward-backward filter as a whole.
    pub(crate) fn effective_order(&self) -> usize {
        2 * self.order
    }

    /// The one-pass cut-off that puts the double pass at -3 dB at the cut-off asked for.
    #[cfg(test)]
    fn design_cutoff(&self) -> Hz {
        self.design_cutoff
    }

    /// One line saying exactly what the filter is.
    pub fn describe(&self) -> String {
        format!(
            "Butterworth low-pass {} Hz at {} Hz: {} order run forward and back = {} order zero-lag \
             (one-pass design cut-off {:.2} Hz corrects for the double pass), odd-reflection padded, \
             each run of seen samples filtered alone, gaps left missing",
            trim(self.cutoff.0),
            trim(self.rate.0),
            ordinal(self.order),
            ordinal(self.effective_order()),
            self.design_cutoff.0
        )
    }

    /// Samples of padding at each end of a run: three periods of the design cut-off,
    /// enough for the sections' transient to die out, and at least scipy's 9.
    fn pad_len(&self) -> usize {
        let periods = 3.0 * self.rate.0 / self.design_cutoff.0;
        (periods.ceil() as usize).clamp(9, 10_000)
    }

    /// Filters one continuous run of samples (no missing values) in place, zero-lag.
    pub(crate) fn filtfilt(&self, run: &mut [f64]) {
        let n = run.len();
        if n < 2 {
            return;
        }
        let pad = self.pad_len().min(n - 1);
        let (first, last) = (run[0], run[n - 1]);
        let mut padded = Vec::with_capacity(n + 2 * pad);
        padded.extend((1..=pad).rev().map(|k| 2.0 * first - run[k]));
        padded.extend_from_slice(run);
        padded.extend((1..=pad).map(|k| 2.0 * last - run[n - 1 - k]));
        for section in &self.sections {
            section.run(&mut padded);
        }
        padded.reverse();
        for section in &self.sections {
            section.run(&mut padded);
        }
        padded.reverse();
        run.copy_from_slice(&padded[pad..pad + n]);
    }

    /// Filters every marker of a recording per axis over its runs of seen samples;
    /// returns how many runs were filtered.
    pub fn apply(&self, recording: &mut Recording) -> usize {
        let mut runs = 0;
        for m in 0..recording.marker_count() {
            let mut trajectory = recording.trajectory(m);
            for run in seen_runs(&trajectory) {
                let samples = &mut trajectory[run];
                for axis in 0..3 {
                    let mut values: Vec<f64> = samples.iter().map(|p| f64::from(p[axis])).collect();
                    self.filtfilt(&mut values);
                    for (p, v) in samples.iter_mut().zip(values) {
                        p[axis] = v as f32;
                    }
                }
                runs += 1;
            }
            recording.set_trajectory(m, &trajectory);
        }
        runs
    }
}

/// Low-passes a recording with the default order (4th order zero-lag) at `cutoff`;
/// returns the filter's description for the report.
pub fn lowpass(recording: &mut Recording, cutoff: Hz) -> Result<String, AnalysisError> {
    let filter = Butterworth::low_pass(cutoff, recording.rate(), DEFAULT_ORDER)?;
    let runs = filter.apply(recording);
    Ok(format!("{} ({runs} runs)", filter.describe()))
}

/// The maximal runs of seen (finite) samples.
fn seen_runs(trajectory: &[Vec3]) -> Vec<std::ops::Range<usize>> {
    FrameSpan::runs_where(trajectory.iter().map(|p| p.is_finite()))
        .into_iter()
        .map(FrameSpan::range)
        .collect()
}

fn ordinal(n: usize) -> String {
    let suffix = match (n % 10, n % 100) {
        (_, 11..=13) => "th",
        (1, _) => "st",
        (2, _) => "nd",
        (3, _) => "rd",
        _ => "th",
    };
    format!("{n}{suffix}")
}

/// A number without trailing zeros ("6", "6.5", "65.036").
fn trim(value: f64) -> String {
    let text = format!("{value:.3}");
    text.trim_end_matches('0').trim_end_matches('.').to_string()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recording::{Format, SourceMeta};
    use crate::units::Frame;

    const RATE: f64 = 100.0;

    fn sine(freq: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| 100.0 * (2.0 * PI * freq * i as f64 / RATE).sin())
            .collect()
    }

    fn filtered(signal: &[f64], cutoff: f64) -> Vec<f64> {
        let mut out = signal.to_vec();
        Butterworth::low_pass(Hz(cutoff), Hz(RATE), DEFAULT_ORDER)
            .unwrap()
            .filtfilt(&mut out);
        out
    }

    /// The amplitude of a sine in the middle half of a signal.
    fn amplitude(signal: &[f64]) -> f64 {
        let n = signal.len();
        signal[n / 4..3 * n / 4]
            .iter()
            .fold(0.0f64, |a, v| a.max(v.abs()))
    }

    #[test]
    fn a_slow_sine_passes_without_lag() {
        let input = sine(1.0, 500);
        let output = filtered(&input, 6.0);
        // The largest error anywhere, ends included; a one-frame lag alone would be 6 mm.
        let worst = input
            .iter()
            .zip(&output)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst < 0.5, "worst error {worst} mm on a 100 mm sine");
        assert!((amplitude(&output) / amplitude(&input) - 1.0).abs() < 0.005);
    }

    #[test]
    fn the_double_pass_is_at_half_power_at_the_cutoff() {
        let gain = amplitude(&filtered(&sine(6.0, 1000), 6.0)) / 100.0;
        assert!(
            (gain - std::f64::consts::FRAC_1_SQRT_2).abs() < 0.01,
            "gain {gain}"
        );
        // The uncorrected design would be at 0.5 (-6 dB) there.
        let f = Butterworth::low_pass(Hz(6.0), Hz(RATE), 2).unwrap();
        assert!(
            f.design_cutoff().0 > 7.0 && f.design_cutoff().0 < 8.0,
            "{}",
            f.design_cutoff().0
        );
    }

    #[test]
    fn a_fast_sine_is_attenuated() {
        let gain = amplitude(&filtered(&sine(20.0, 1000), 6.0)) / 100.0;
        assert!(gain < 0.03, "gain {gain}");
        let mut four = sine(20.0, 1000);
        Butterworth::low_pass(Hz(6.0), Hz(RATE), 4)
            .unwrap()
            .filtfilt(&mut four);
        assert!(amplitude(&four) / 100.0 < gain, "a higher order cuts more");
    }

    #[test]
    fn a_ramp_keeps_its_ends() {
        let input: Vec<f64> = (0..200).map(|i| 3.0 * i as f64).collect();
        let output = filtered(&input, 6.0);
        let worst = input
            .iter()
            .zip(&output)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-3, "worst {worst} mm");
    }

    #[test]
    fn gaps_are_never_filtered_across() {
        // 0 before the gap, 100 after: filtering across would blur both sides.
        let n = 120;
        let positions: Vec<Vec3> = (0..n)
            .map(|f| match f {
                0..50 => Vec3::ZERO,
                50..60 => Vec3::NAN,
                _ => Vec3::splat(100.0),
            })
            .collect();
        let mut rec = Recording::new(
            Hz(RATE),
            vec!["a".into()],
            positions,
            SourceMeta::new(Format::NativeCsv),
        )
        .unwrap();
        let text = lowpass(&mut rec, Hz(6.0)).unwrap();
        assert!(text.contains("(2 runs)"), "{text}");
        for f in 0..n {
            let expected = match f {
                0..50 => Some(Vec3::ZERO),
                50..60 => None,
                _ => Some(Vec3::splat(100.0)),
            };
            let got = rec.point(Frame(f), 0);
            match (got, expected) {
                (Some(g), Some(e)) => assert!((g - e).length() < 1e-3, "frame {f}: {g}"),
                (None, None) => {}
                _ => panic!("frame {f}: {got:?} instead of {expected:?}"),
            }
        }
    }

    #[test]
    fn short_runs_are_safe() {
        let mut one = vec![5.0];
        let f = Butterworth::low_pass(Hz(6.0), Hz(RATE), 2).unwrap();
        f.filtfilt(&mut one);
        assert_eq!(one, vec![5.0]);
        let mut two = vec![1.0, 2.0];
        f.filtfilt(&mut two);
        assert!(two.iter().all(|v| v.is_finite()));
        f.filtfilt(&mut []);
    }

    #[test]
    fn bad_cutoffs_and_orders_are_refused() {
        let err = Butterworth::low_pass(Hz(50.0), Hz(RATE), 2)
            .unwrap_err()
            .to_string();
        assert!(err.contains("Nyquist frequency 50 Hz"), "{err}");
        assert!(Butterworth::low_pass(Hz(60.0), Hz(RATE), 2).is_err());
        assert!(Butterworth::low_pass(Hz(49.9), Hz(RATE), 2).is_ok());
        for bad in [0.0, -3.0, f64::NAN, f64::INFINITY] {
            assert!(
                Butterworth::low_pass(Hz(bad), Hz(RATE), 2).is_err(),
                "{bad}"
            );
        }
        assert!(
            Butterworth::low_pass(Hz(6.0), Hz(RATE), 3)
                .unwrap_err()
                .to_string()
                .contains("order 3")
        );
        assert!(Butterworth::low_pass(Hz(6.0), Hz(RATE), 0).is_err());
    }

    #[test]
    fn description_states_the_effective_order() {
        let f = Butterworth::low_pass(Hz(6.0), Hz(120.0), DEFAULT_ORDER).unwrap();
        assert_eq!(f.effective_order(), 4);
        let text = f.describe();
        assert!(
            text.starts_with(
                "Butterworth low-pass 6 Hz at 120 Hz: 2nd order run forward and back = 4th order zero-lag"
            ),
            "{text}"
        );
        assert!(
            Butterworth::low_pass(Hz(6.0), Hz(120.0), 4)
                .unwrap()
                .describe()
                .contains("= 8th order zero-lag")
        );
    }
}
