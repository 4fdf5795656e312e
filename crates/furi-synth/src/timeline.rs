//! A dancer's whole take as timed key poses in stage coordinates, and the pose at
//! any instant: minimum-jerk between keys, a time warp inside each furi, and the
//! small sway and breathing of a standing person on top.

use super::choreography::Furi;
use super::dancer::{Dancer, Performance};
use super::pose::{Dof, Pose, minimum_jerk};
use super::rng::Rng;
use glam::DVec3;

/// Where a dancer stands and faces: floor position (mm) and heading (degrees).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placing {
    pub x: f64,
    pub z: f64,
    pub yaw: f64,
}

impl Placing {
    /// A furi-frame pose moved and turned to stand here.
    pub(crate) fn place(&self, mut pose: Pose) -> Pose {
        let local = DVec3::new(pose[Dof::RootX], 0.0, pose[Dof::RootZ]);
        let stage = glam::DMat3::from_rotation_y(self.yaw.to_radians()) * local;
        pose[Dof::RootX] = self.x + stage.x;
        pose[Dof::RootZ] = self.z + stage.z;
        pose[Dof::Yaw] += self.yaw;
        pose
    }

    /// Where a stage pose stands.
    pub(crate) fn of(pose: &Pose) -> Placing {
        Placing {
            x: pose[Dof::RootX],
            z: pose[Dof::RootZ],
            yaw: pose[Dof::Yaw],
        }
    }
}

#[derive(Clone, Copy, Debug)]
struct TimedPose {
    t: f64,
    pose: Pose,
}

/// A smooth monotone time warp of `[start, end]`.
#[derive(Clone, Copy, Debug)]
struct Warp {
    start: f64,
    end: f64,
    a: f64,
    b: f64,
}

impl Warp {
    fn apply(&self, t: f64) -> f64 {
        use std::f64::consts::TAU;
        let span = self.end - self.start;
        let u = (t - self.start) / span;
        let w = u + self.a * (TAU * u).sin() / TAU + self.b * (2.0 * TAU * u).sin() / (2.0 * TAU);
        self.start + span * w
    }
}

/// Slow sinusoids of a few freedoms: postural sway and breathing.
#[derive(Clone, Debug)]
struct Sway {
    terms: Vec<(Dof, f64, f64, f64)>,
}

impl Sway {
    fn new(rng: &mut Rng, strength: f64) -> Sway {
        let spec = [
            (Dof::RootX, 1.5),
            (Dof::RootX, 0.8),
            (Dof::RootZ, 1.5),
            (Dof::RootZ, 0.8),
            (Dof::Koshi, 0.3),
            (Dof::SpineFlex, 0.4),
            (Dof::HeadYaw, 0.5),
            (Dof::HeadPitch, 0.4),
            (Dof::LElbow, 0.5),
            (Dof::RElbow, 0.5),
        ];
        let terms = spec
            .iter()
            .map(|&(dof, amp)| {
                (
                    dof,
                    amp * strength,
                    rng.range(0.12, 0.45),
                    rng.range(0.0, std::f64::consts::TAU),
                )
            })
            .collect();
        Sway { terms }
    }

    fn add(&self, pose: &mut Pose, t: f64) {
        for &(dof, amp, freq, phase) in &self.terms {
            pose[dof] += amp * (std::f64::consts::TAU * freq * t + phase).sin();
        }
    }
}

/// The continuous motion of one take.
#[derive(Clone, Debug)]
pub struct Timeline {
    keys: Vec<TimedPose>,
    warps: Vec<Warp>,
    sway: Sway,
}

impl Timeline {
    /// The end of the last key, seconds.
    pub fn duration(&self) -> f64 {
        self.keys.last().map_or(0.0, |k| k.t)
    }

    /// The stage pose at time `t` (seconds from the take's start).
    pub fn sample(&self, t: f64) -> Pose {
        let key_time = self
            .warps
            .iter()
            .find(|w| w.start <= t && t < w.end)
            .map_or(t, |w| w.apply(t));
        let next = self.keys.partition_point(|k| k.t <= key_time);
        let mut pose = match (
            next.checked_sub(1).and_then(|i| self.keys.get(i)),
            self.keys.get(next),
        ) {
            (Some(a), Some(b)) => a
                .pose
                .lerp(&b.pose, minimum_jerk((key_time - a.t) / (b.t - a.t))),
            (Some(a), None) => a.pose,
            (None, Some(b)) => b.pose,
            (None, None) => Pose::base(),
        };
        self.sway.add(&mut pose, t);
        pose
    }
}

/// A furi's place in a take: from the instant it leaves the base pose to the instant
/// it is back in it, seconds.
#[derive(Clone, Debug, PartialEq)]
pub struct FuriTime {
    pub name: String,
    pub start: f64,
    pub end: f64,
}

/// Builds a take piece by piece: holds, furi, repositioning steps.
pub struct TimelineBuilder<'a> {
    dancer: &'a Dancer,
    keys: Vec<TimedPose>,
    warps: Vec<Warp>,
    furi: Vec<FuriTime>,
    here: Placing,
    t: f64,
    sway_rng: Rng,
}

impl<'a> TimelineBuilder<'a> {
    /// Starts in the dancer's base pose at `start`.
    pub fn new(dancer: &'a Dancer, start: Placing, sway_rng: Rng) -> TimelineBuilder<'a> {
        let pose = start.place(dancer.base_pose());
        TimelineBuilder {
            dancer,
            keys: vec![TimedPose { t: 0.0, pose }],
            warps: Vec::new(),
            furi: Vec::new(),
            here: start,
            t: 0.0,
            sway_rng,
        }
    }

    /// Seconds so far.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Stands in the base pose.
    pub fn hold(&mut self, seconds: f64) {
        self.t += seconds.max(0.0);
        let pose = self.here.place(self.dancer.base_pose());
        self.keys.push(TimedPose { t: self.t, pose });
    }

    /// Dances a furi from where the dancer stands.
    pub fn furi(&mut self, furi: &Furi, performance: &Performance) {
        let start = self.t;
        for (key, &(transition, hold)) in furi.keys.iter().zip(&performance.keys) {
            let pose = self
                .here
                .place(self.dancer.perform(&key.pose, &performance.amplitude));
            self.t += transition;
            self.keys.push(TimedPose { t: self.t, pose });
            if hold > 0.0 {
                self.t += hold;
                self.keys.push(TimedPose { t: self.t, pose });
            }
        }
        if let Some(last) = self.keys.last() {
            self.here = Placing::of(&last.pose);
        }
        let (a, b) = performance.warp;
        if a != 0.0 || b != 0.0 {
            self.warps.push(Warp {
                start,
                end: self.t,
                a,
                b,
            });
        }
        self.furi.push(FuriTime {
            name: furi.name.clone(),
            start,
            end: self.t,
        });
    }

    /// A small repositioning between furi: two little steps that move the dancer by
    /// (right, forward) mm in her own heading frame and turn her by `turn` degrees.
    pub fn step(&mut self, right: f64, forward: f64, turn: f64, seconds: f64) {
        let from = self.here;
        let offset =
            glam::DMat3::from_rotation_y(from.yaw.to_radians()) * DVec3::new(-right, 0.0, forward);
        let base = self.dancer.base_pose();
        let lift = 18.0 * self.dancer.body.scale();
        // Left foot up, down, right foot up, down: never both feet off the floor.
        let keys = [
            (Dof::LFootLift, lift),
            (Dof::LFootLift, 0.0),
            (Dof::RFootLift, lift),
            (Dof::RFootLift, 0.0),
        ];
        for (i, (foot, height)) in keys.into_iter().enumerate() {
            let fraction = (i + 1) as f64 / keys.len() as f64;
            let at = Placing {
                x: from.x + offset.x * fraction,
                z: from.z + offset.z * fraction,
                yaw: from.yaw + turn * fraction,
            };
            self.t += seconds / keys.len() as f64;
            self.keys.push(TimedPose {
                t: self.t,
                pose: at.place(base.with(foot, base[foot] + height)),
            });
            self.here = at;
        }
    }

    pub fn finish(mut self) -> (Timeline, Vec<FuriTime>) {
        let sway = Sway::new(&mut self.sway_rng, self.dancer.style.sway);
        (
            Timeline {
                keys: self.keys,
                warps: self.warps,
                sway,
            },
            self.furi,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::choreography::stories;

    #[test]
    fn warp_keeps_its_ends_and_order() {
        let w = Warp {
            start: 2.0,
            end: 6.0,
            a: 0.3,
            b: -0.15,
        };
        assert!((w.apply(2.0) - 2.0).abs() < 1e-12 && (w.apply(6.0) - 6.0).abs() < 1e-12);
        let ts: Vec<f64> = (0..=400).map(|i| w.apply(2.0 + i as f64 * 0.01)).collect();
        assert!(ts.windows(2).all(|p| p[1] > p[0]));
    }

    #[test]
    fn furi_span_is_where_the_pose_leaves_and_rejoins_the_base() {
        let dancer = Dancer::teacher();
        let furi = &stories()[1].furi[1];
        let mut b = TimelineBuilder::new(
            &dancer,
            Placing {
                x: 300.0,
                z: -200.0,
                yaw: 40.0,
            },
            Rng::new(1),
        );
        b.hold(1.0);
        b.furi(furi, &Performance::exact(furi));
        b.hold(1.0);
        let (timeline, spans) = b.finish();
        let span = &spans[0];
        assert!(
            (span.start - 1.0).abs() < 1e-12 && (span.end - 1.0 - furi.duration()).abs() < 1e-9
        );
        let koshi = |t: f64| timeline.sample(t)[Dof::Koshi];
        // Only sway before the start and after the end; real motion inside.
        assert!((koshi(0.5) - koshi(span.start)).abs() < 1.0);
        assert!((koshi(span.end) - koshi(span.end + 0.5)).abs() < 1.0);
        assert!((koshi(span.start + 0.8) - koshi(span.start)).abs() > 5.0);
        // The furi turned the dancer by its 120 degrees.
        let turned = timeline.sample(span.end + 0.5)[Dof::Yaw] - timeline.sample(0.5)[Dof::Yaw];
        assert!((turned - 120.0).abs() < 1.0, "{turned}");
    }
}
