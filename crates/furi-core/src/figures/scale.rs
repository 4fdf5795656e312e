//! The geometry of the figures: value ranges of the axes, equal-scale boxes for the
//! stick figures, the aligned time axis of a furi, and unwrapped azimuths.
//!
//! plotters maps a range to pixels and places the ticks; what range to show is
//! decided here, where it can be tested without drawing.

use crate::report::FuriResult;

/// A closed range of values on one axis, `lo < hi`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Span {
    pub lo: f64,
    pub hi: f64,
}

impl Span {
    /// A range from `lo` to `hi`; a degenerate or reversed one is widened by one unit
    /// about its centre, a non-finite one is 0..1.
    pub fn new(lo: f64, hi: f64) -> Span {
        if !(lo.is_finite() && hi.is_finite()) {
            return Span { lo: 0.0, hi: 1.0 };
        }
        if hi > lo {
            Span { lo, hi }
        } else {
            let c = (lo + hi) / 2.0;
            Span {
                lo: c - 0.5,
                hi: c + 0.5,
            }
        }
    }

    /// The range of the finite values; None when there is none.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<Span> {
        let (lo, hi) = values
            .into_iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        lo.is_finite().then(|| Span::new(lo, hi))
    }

    pub fn width(self) -> f64 {
        self.hi - self.lo
    }

    pub fn centre(self) -> f64 {
        (self.lo + self.hi) / 2.0
    }

    /// At least `width` wide, about the same centre: a nearly still angle stays a
    /// nearly flat line instead of its noise filling the figure.
    pub(crate) fn at_least(self, width: f64) -> Span {
        if self.width() >= width {
            return self;
        }
        let c = self.centre();
        Span::new(c - width / 2.0, c + width / 2.0)
    }

    /// Widened by `fraction` of its width on both sides.
    pub(crate) fn padded(self, fraction: f64) -> Span {
        let pad = self.width() * fraction;
        Span::new(self.lo - pad, self.hi + pad)
    }

    /// Symmetric about zero, holding this range, in whole `step`s.
    pub fn symmetric(self, step: f64) -> Span {
        let top = self.lo.abs().max(self.hi.abs());
        let top = ((top / step).ceil() * step).max(step);
        Span::new(-top, top)
    }

    /// Widened outwards to whole multiples of `step`.
    pub fn snapped(self, step: f64) -> Span {
        Span::new(
            (self.lo / step).floor() * step,
            (self.hi / step).ceil() * step,
        )
    }

    /// Where `v` lies on the range, 0 at `lo` and 1 at `hi`.
    pub fn fraction(self, v: f64) -> f64 {
        (v - self.lo) / self.width()
    }

    pub fn contains(self, v: f64) -> bool {
        self.lo <= v && v <= self.hi
    }

    pub fn range(self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

/// Boxes for the two axes of a drawing of `size` pixels that hold `extent` (lower and
/// upper corner) with `pad` around it, with the same units per pixel on both axes, so
/// that a stick figure is not stretched. The extent is centred.
pub fn equal_scale(extent: ((f64, f64), (f64, f64)), pad: f64, size: (f64, f64)) -> (Span, Span) {
    let ((x0, y0), (x1, y1)) = extent;
    let w = (x1 - x0).max(0.0) + 2.0 * pad;
    let h = (y1 - y0).max(0.0) + 2.0 * pad;
    let (pw, ph) = (size.0.max(1.0), size.1.max(1.0));
    let per_pixel = (w / pw).max(h / ph).max(f64::MIN_POSITIVE);
    let (w, h) = (per_pixel * pw, per_pixel * ph);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    (
        Span::new(cx - w / 2.0, cx + w / 2.0),
        Span::new(cy - h / 2.0, cy + h / 2.0),
    )
}

/// The aligned time axis of a furi: for every trace point (`aligned_frames`), the
/// student's time in seconds from the start of the furi. The teacher's values at
/// the same points are the teacher at the aligned frames of the warping path, so
/// both traces share this axis.
pub(crate) fn aligned_seconds(furi: &FuriResult, rate_hz: f64) -> Vec<f64> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Vec::new();
    }
    furi.aligned_frames
        .iter()
        .map(|[s, _]| *s as f64 / rate_hz - furi.start_s)
        .collect()
}

/// Where the points of the tempo curve lie on the same axis: evenly along the furi,
/// from its first to its last frame.
pub(crate) fn tempo_seconds(furi: &FuriResult) -> Vec<f64> {
    let n = furi.tempo_pct.len();
    let last = n.saturating_sub(1).max(1) as f64;
    (0..n)
        .map(|i| i as f64 / last * furi.duration_s.max(0.0))
        .collect()
}

/// An azimuth trace (degrees, wrapped to -180..180) made continuous: each value is
/// moved by whole turns to lie within half a turn of the value before it, across
/// gaps too, so that a steady direction near the back is a flat line and not a
/// square wave between +180 and -180.
pub(crate) fn unwrap_degrees(values: &[Option<f64>]) -> Vec<Option<f64>> {
    let mut last: Option<f64> = None;
    values
        .iter()
        .map(|v| {
            let v = (*v).filter(|v| v.is_finite())?;
            let u = match last {
                None => v,
                Some(prev) => v + ((prev - v) / 360.0).round() * 360.0,
            };
            last = Some(u);
            Some(u)
        })
        .collect()
}

/// Another trace of the same kind of direction (degrees, wrapped) drawn against an
/// unwrapped `reference`: wherever both have a value, within half a turn of the
/// reference, at the wrapped difference the report measures; elsewhere continuous
/// with its own last value. The distance between the two lines is then the
/// difference the mean |Δ| is made of. Where that makes it jump by more than half a
/// turn from its last value (the reference came back a turn away after a gap), the
/// point is left out, so that no line is drawn across the jump.
pub fn follow(reference: &[Option<f64>], other: &[Option<f64>]) -> Vec<Option<f64>> {
    let mut last: Option<f64> = None;
    other
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let v = (*v).filter(|v| v.is_finite())?;
            let anchor = reference.get(i).copied().flatten().or(last);
            let u = match anchor {
                Some(a) => v + ((a - v) / 360.0).round() * 360.0,
                None => v,
            };
            let jumped = last.is_some_and(|l| (u - l).abs() > 180.0);
            last = Some(u);
            (!jumped).then_some(u)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_span_of_values_ignores_what_is_not_finite() {
        let s = Span::of([3.0, f64::NAN, -1.0, f64::INFINITY, 2.0]).unwrap();
        assert_eq!(s, Span { lo: -1.0, hi: 3.0 });
        assert_eq!(Span::of([f64::NAN]), None);
        // A single value is widened, never a zero-width range.
        assert_eq!(Span::of([5.0]).unwrap(), Span { lo: 4.5, hi: 5.5 });
        assert_eq!(Span::new(f64::NAN, 1.0), Span { lo: 0.0, hi: 1.0 });
    }

    #[test]
    fn scales_widen_centre_pad_and_snap() {
        let s = Span::new(100.0, 104.0);
        assert_eq!(
            s.at_least(10.0),
            Span {
                lo: 97.0,
                hi: 107.0
            }
        );
        assert_eq!(s.at_least(2.0), s);
        assert_eq!(
            Span::new(0.0, 10.0).padded(0.1),
            Span { lo: -1.0, hi: 11.0 }
        );
        assert_eq!(
            Span::new(-3.0, 14.0).symmetric(10.0),
            Span {
                lo: -20.0,
                hi: 20.0
            }
        );
        assert_eq!(
            Span::new(-0.5, 0.5).symmetric(10.0),
            Span {
                lo: -10.0,
                hi: 10.0
            }
        );
        assert_eq!(
            Span::new(12.0, 47.0).snapped(10.0),
            Span { lo: 10.0, hi: 50.0 }
        );
        assert_eq!(Span::new(10.0, 20.0).fraction(12.5), 0.25);
    }

    #[test]
    fn equal_scale_boxes_have_the_same_units_per_pixel_on_both_axes() {
        // A tall figure (400 x 1600 mm) in a wide drawing: the height decides.
        let (x, y) = equal_scale(((-200.0, 0.0), (200.0, 1600.0)), 50.0, (300.0, 200.0));
        assert!((y.width() - 1700.0).abs() < 1e-9);
        assert!((x.width() / 300.0 - y.width() / 200.0).abs() < 1e-9);
        assert!((x.centre() - 0.0).abs() < 1e-9 && (y.centre() - 800.0).abs() < 1e-9);
        // A wide one in a tall drawing: the width decides.
        let (x, y) = equal_scale(((0.0, 0.0), (1000.0, 100.0)), 0.0, (100.0, 400.0));
        assert!((x.width() - 1000.0).abs() < 1e-9);
        assert!((y.width() - 4000.0).abs() < 1e-9);
    }

    fn furi(start_s: f64, duration_s: f64, frames: &[[usize; 2]], tempo: usize) -> FuriResult {
        let json = serde_json::json!({
            "name": "f", "present": true, "confidence": 1.0, "start_s": start_s,
            "end_s": start_s + duration_s, "duration_s": duration_s, "teacher_duration_s": 1.0,
            "duration_diff_s": 0.0, "duration_diff_pct": 0.0, "cost": 0.0, "start_frame": 0,
            "end_frame": 0, "score": 0.0, "angles": [], "chains": [],
            "tempo_pct": vec![0.0; tempo], "traces": [], "aligned_frames": frames,
        });
        serde_json::from_value(json).unwrap()
    }

    #[test]
    fn the_aligned_time_axis_is_the_students_seconds_from_the_furi_start() {
        let f = furi(2.0, 1.0, &[[120, 7], [150, 30], [180, 41]], 5);
        assert_eq!(aligned_seconds(&f, 60.0), [0.0, 0.5, 1.0]);
        assert!(aligned_seconds(&f, 0.0).is_empty());
        // The tempo curve's points run evenly over the same seconds.
        assert_eq!(tempo_seconds(&f), [0.0, 0.25, 0.5, 0.75, 1.0]);
    }

    #[test]
    fn unwrapped_azimuths_do_not_jump_at_half_a_turn() {
        let wrapped = [
            Some(170.0),
            Some(179.0),
            Some(-178.0),
            None,
            Some(-170.0),
            Some(175.0),
        ];
        let u = unwrap_degrees(&wrapped);
        assert_eq!(
            u,
            [
                Some(170.0),
                Some(179.0),
                Some(182.0),
                None,
                Some(190.0),
                Some(175.0)
            ]
        );
        // Two full turns one way.
        let spin: Vec<Option<f64>> = (0..=16)
            .map(|i| Some(((i * 45) as f64 + 180.0).rem_euclid(360.0) - 180.0))
            .collect();
        let u = unwrap_degrees(&spin);
        assert_eq!(u.last().unwrap().unwrap() - u[0].unwrap(), 720.0);
        assert!(u.windows(2).all(|w| w[1].unwrap() - w[0].unwrap() == 45.0));
    }

    #[test]
    fn a_trace_drawn_against_a_reference_stays_within_half_a_turn_of_it() {
        let reference = [
            Some(190.0),
            Some(200.0),
            None,
            Some(230.0),
            Some(560.0),
            Some(565.0),
        ];
        let other = [
            Some(-165.0),
            Some(-150.0),
            Some(-140.0),
            Some(-130.0),
            Some(-170.0),
            Some(-160.0),
        ];
        // Where the reference has no value, the trace goes on from its own last one;
        // where the reference comes back two turns on, the jump is not drawn.
        assert_eq!(
            follow(&reference, &other),
            [
                Some(195.0),
                Some(210.0),
                Some(220.0),
                Some(230.0),
                None,
                Some(560.0)
            ]
        );
        assert_eq!(follow(&[None], &[Some(10.0)]), [Some(10.0)]);
        assert_eq!(follow(&[Some(0.0)], &[None]), [None]);
    }
}
