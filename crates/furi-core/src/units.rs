//! Quantities that must not be mixed up: frame indices and seconds, rates.
//!
//! A frame index counts from 0 in the order the frames are stored in the file,
//! whatever the file's own first frame number is.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::ops::{Add, Sub};

/// A time or a duration in seconds.
#[derive(Clone, Copy, Debug, Default, PartialEq, PartialOrd, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Seconds(pub f64);

impl Seconds {
    pub fn value(self) -> f64 {
        self.0
    }
}

impl Add for Seconds {
    type Output = Seconds;
    fn add(self, rhs: Seconds) -> Seconds {
        Seconds(self.0 + rhs.0)
    }
}

impl Sub for Seconds {
    type Output = Seconds;
    fn sub(self, rhs: Seconds) -> Seconds {
        Seconds(self.0 - rhs.0)
    }
}

impl fmt::Display for Seconds {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:.3} s", self.0)
    }
}

/// A sampling rate in frames per second.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Hz(pub f64);

impl Hz {
    /// Whether the rate can be used to convert between frames and seconds.
    pub fn is_usable(self) -> bool {
        self.0.is_finite() && self.0 > 0.0
    }

    /// Time of a frame, counted from the first stored frame.
    pub fn time_of(self, frame: Frame) -> Seconds {
        Seconds(frame.0 as f64 / self.0)
    }

    /// Length of a number of frames.
    pub(crate) fn duration_of(self, frames: Frames) -> Seconds {
        Seconds(frames.0 as f64 / self.0)
    }

    /// The number of whole frames nearest to a duration.
    pub fn frames_in(self, duration: Seconds) -> Frames {
        Frames((duration.0 * self.0).round().max(0.0) as usize)
    }

    /// The frame nearest to a time counted from the first stored frame.
    pub fn frame_at(self, time: Seconds) -> Frame {
        Frame((time.0 * self.0).round().max(0.0) as usize)
    }
}

impl fmt::Display for Hz {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} Hz", self.0)
    }
}

/// The index of a stored frame, from 0.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize,
)]
#[serde(transparent)]
pub struct Frame(pub usize);

/// A count of frames (a length, not a position).
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize,
)]
#[serde(transparent)]
pub struct Frames(pub usize);

impl Sub for Frame {
    type Output = Frames;
    fn sub(self, rhs: Frame) -> Frames {
        Frames(self.0.saturating_sub(rhs.0))
    }
}

impl Add<Frames> for Frame {
    type Output = Frame;
    fn add(self, rhs: Frames) -> Frame {
        Frame(self.0 + rhs.0)
    }
}

/// A half-open range of frames `[start, end)`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct FrameSpan {
    pub start: Frame,
    pub end: Frame,
}

impl FrameSpan {
    pub fn new(start: Frame, end: Frame) -> Self {
        FrameSpan { start, end }
    }

    pub fn len(self) -> Frames {
        self.end - self.start
    }

    pub fn is_empty(self) -> bool {
        self.end <= self.start
    }

    pub fn contains(self, frame: Frame) -> bool {
        self.start <= frame && frame < self.end
    }

    pub fn range(self) -> std::ops::Range<usize> {
        self.start.0..self.end.0
    }

    /// The maximal runs of frames where `flags` (one per frame, from frame 0) holds.
    pub fn runs_where(flags: impl IntoIterator<Item = bool>) -> Vec<FrameSpan> {
        let mut runs = Vec::new();
        let mut start = None;
        let mut frames = 0;
        for (f, flag) in flags.into_iter().enumerate() {
            match (flag, start) {
                (true, None) => start = Some(f),
                (false, Some(s)) => {
                    runs.push(FrameSpan::new(Frame(s), Frame(f)));
                    start = None;
                }
                _ => {}
            }
            frames = f + 1;
        }
        if let Some(s) = start {
            runs.push(FrameSpan::new(Frame(s), Frame(frames)));
        }
        runs
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_are_maximal_and_one_may_reach_the_end() {
        let span = |a, b| FrameSpan::new(Frame(a), Frame(b));
        let runs = |flags: &[u8]| FrameSpan::runs_where(flags.iter().map(|&f| f == 1));
        assert_eq!(runs(&[]), vec![]);
        assert_eq!(runs(&[0, 0]), vec![]);
        assert_eq!(
            runs(&[1, 1, 0, 1, 0, 0, 1, 1]),
            vec![span(0, 2), span(3, 4), span(6, 8)]
        );
    }

    #[test]
    fn frame_and_time_round_trip() {
        let rate = Hz(120.0);
        assert_eq!(rate.frame_at(rate.time_of(Frame(360))), Frame(360));
        assert_eq!(rate.frames_in(Seconds(0.25)), Frames(30));
        assert!((rate.duration_of(Frames(60)).0 - 0.5).abs() < 1e-12);
    }

    #[test]
    fn span_length_never_underflows() {
        let span = FrameSpan::new(Frame(10), Frame(4));
        assert!(span.is_empty());
        assert_eq!(span.len(), Frames(0));
    }
}
