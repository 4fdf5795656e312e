//! Flowing motion: key poses at key times joined by a cubic Hermite spline whose
//! tangents come from the neighbouring keys (Catmull-Rom on uneven times), so that the
//! body passes through a key without stopping unless the key is held.
//!
//! The samples' dancer stops at every key (minimum jerk from rest to rest), which is
//! exactly the assumption a boundary rule that looks for stillness leans on. This
//! dancer stops only where a key is held, so that furi can flow into each other.

use crate::choreography::Furi;
use crate::dancer::Dancer;
use crate::pose::{Dof, Pose};
use crate::rng::Rng;
use crate::timeline::{FuriTime, Placing};
use glam::DVec3;

/// One key of a flowing take.
#[derive(Clone, Copy, Debug)]
struct FlowKey {
    t: f64,
    pose: Pose,
    /// The body is at rest here (a held pose, or the start and end of the take).
    still: bool,
}

/// How much of the Catmull-Rom tangent a key keeps: below 1 the motion eases a little
/// into each key without stopping.
const TENSION: f64 = 0.85;

/// A take as a spline through its keys, with a standing person's sway on top.
#[derive(Clone, Debug)]
pub struct Flow {
    keys: Vec<FlowKey>,
    tangents: Vec<[f64; Dof::COUNT]>,
    sway: Vec<(Dof, f64, f64, f64)>,
}

impl Flow {
    fn new(mut keys: Vec<FlowKey>, sway: Vec<(Dof, f64, f64, f64)>, rests_at_keys: bool) -> Flow {
        if let Some(first) = keys.first_mut() {
            first.still = true;
        }
        if let Some(last) = keys.last_mut() {
            last.still = true;
        }
        let tangents = (0..keys.len())
            .map(|k| {
                let mut m = [0.0; Dof::COUNT];
                if keys[k].still || k == 0 || k + 1 == keys.len() || rests_at_keys {
                    return m;
                }
                let (a, b) = (&keys[k - 1], &keys[k + 1]);
                let dt = (b.t - a.t).max(1e-6);
                for (i, v) in m.iter_mut().enumerate() {
                    *v = TENSION * (b.pose.0[i] - a.pose.0[i]) / dt;
                }
                m
            })
            .collect();
        Flow {
            keys,
            tangents,
            sway,
        }
    }

    /// Seconds from the first key to the last.
    pub fn duration(&self) -> f64 {
        self.keys.last().map_or(0.0, |k| k.t)
    }

    /// The stage pose at time `t`.
    pub fn sample(&self, t: f64) -> Pose {
        let next = self.keys.partition_point(|k| k.t <= t);
        let mut pose = match (next.checked_sub(1), self.keys.get(next)) {
            (Some(i), Some(b)) => {
                let a = &self.keys[i];
                let h = (b.t - a.t).max(1e-9);
                let u = ((t - a.t) / h).clamp(0.0, 1.0);
                let (u2, u3) = (u * u, u * u * u);
                let (h00, h10, h01, h11) = (
                    2.0 * u3 - 3.0 * u2 + 1.0,
                    u3 - 2.0 * u2 + u,
                    -2.0 * u3 + 3.0 * u2,
                    u3 - u2,
                );
                let (ma, mb) = (&self.tangents[i], &self.tangents[next]);
                let mut p = a.pose;
                for d in 0..Dof::COUNT {
                    p.0[d] =
                        h00 * a.pose.0[d] + h10 * h * ma[d] + h01 * b.pose.0[d] + h11 * h * mb[d];
                }
                p
            }
            (Some(i), None) => self.keys[i].pose,
            (None, Some(b)) => b.pose,
            (None, None) => Pose::base(),
        };
        for &(dof, amp, freq, phase) in &self.sway {
            pose[dof] += amp * (std::f64::consts::TAU * freq * t + phase).sin();
        }
        pose.clamped()
    }
}

/// How one dancing of one furi is timed and sized.
#[derive(Clone, Debug, PartialEq)]
pub struct Dancing {
    /// (transition, hold) seconds of each key of the furi.
    pub keys: Vec<(f64, f64)>,
    /// Factor on deviations from the base pose: travel, turning, legs, trunk, arms.
    pub amplitude: [f64; 5],
}

impl Dancing {
    /// The furi exactly as written.
    pub fn exact(furi: &Furi) -> Dancing {
        Dancing {
            keys: furi.keys.iter().map(|k| (k.transition, k.hold)).collect(),
            amplitude: [1.0; 5],
        }
    }
}

/// Builds a flowing take: holds, furi, small "ma" movements between them, steps.
pub struct FlowBuilder<'a> {
    dancer: &'a Dancer,
    keys: Vec<FlowKey>,
    furi: Vec<FuriTime>,
    here: Placing,
    t: f64,
    rests_at_keys: bool,
}

impl<'a> FlowBuilder<'a> {
    /// Starts at rest in the dancer's base pose at `start`.
    pub fn new(dancer: &'a Dancer, start: Placing) -> FlowBuilder<'a> {
        FlowBuilder {
            dancer,
            keys: vec![FlowKey {
                t: 0.0,
                pose: start.place(dancer.base_pose()),
                still: true,
            }],
            furi: Vec::new(),
            here: start,
            t: 0.0,
            rests_at_keys: false,
        }
    }

    /// Makes the body stop at every key, as a dancer who marks each pose does (the
    /// samples' dancer does): without a held pose between two furi, but with a
    /// moment of rest at their boundary.
    pub fn resting_at_keys(mut self) -> Self {
        self.rests_at_keys = true;
        self
    }

    pub fn time(&self) -> f64 {
        self.t
    }

    fn push(&mut self, pose: Pose, still: bool) {
        self.keys.push(FlowKey {
            t: self.t,
            pose,
            still,
        });
    }

    /// Holds the current pose: the key before and the key after are both at rest.
    pub fn hold(&mut self, seconds: f64) {
        if seconds <= 0.0 {
            return;
        }
        let pose = self.keys.last().map_or_else(Pose::base, |k| k.pose);
        if let Some(last) = self.keys.last_mut() {
            last.still = true;
        }
        self.t += seconds;
        self.push(pose, true);
    }

    /// Dances a furi from where the dancer stands, starting from the current key
    /// (moving or at rest, as the take arrived there).
    pub fn furi(&mut self, furi: &Furi, dancing: &Dancing) {
        let start = self.t;
        for (key, &(transition, hold)) in furi.keys.iter().zip(&dancing.keys) {
            let pose = self
                .here
                .place(self.dancer.perform(&key.pose, &dancing.amplitude));
            self.t += transition.max(0.05);
            self.push(pose, false);
            self.hold(hold);
        }
        if let Some(last) = self.keys.last() {
            self.here = Placing::of(&last.pose);
        }
        self.furi.push(FuriTime {
            name: furi.name.clone(),
            start,
            end: self.t,
        });
    }

    /// A small movement between two furi that does not stop: through one or two
    /// poses near the base pose and back into it, in `seconds`.
    pub fn ma(&mut self, rng: &mut Rng, seconds: f64) {
        let count = 1 + rng.below(2);
        let base = self.dancer.base_pose();
        for _ in 0..count {
            let mut pose = base;
            for (dof, half) in [
                (Dof::HeadYaw, 15.0),
                (Dof::HeadPitch, 8.0),
                (Dof::SpineTwist, 8.0),
                (Dof::Koshi, 6.0),
                (Dof::LElev, 12.0),
                (Dof::RElev, 12.0),
                (Dof::LElbow, 15.0),
                (Dof::RElbow, 15.0),
                (Dof::Fan, 15.0),
            ] {
                pose[dof] += rng.symmetric(half);
            }
            self.t += seconds / (count + 1) as f64;
            let placed = self.here.place(pose.clamped());
            self.push(placed, false);
        }
        self.t += seconds / (count + 1) as f64;
        let back = self.here.place(base);
        self.push(back, false);
    }

    /// A repositioning between furi at rest: two small steps that move the dancer by
    /// (right, forward) mm and turn her by `turn` degrees in `seconds`, then stillness.
    pub fn step(&mut self, right: f64, forward: f64, turn: f64, seconds: f64) {
        let from = self.here;
        let offset =
            glam::DMat3::from_rotation_y(from.yaw.to_radians()) * DVec3::new(-right, 0.0, forward);
        let base = self.dancer.base_pose();
        let lift = 15.0 * self.dancer.body.scale();
        if let Some(last) = self.keys.last_mut() {
            last.still = true;
        }
        for (i, (foot, height)) in [
            (Dof::LFootLift, lift),
            (Dof::LFootLift, 0.0),
            (Dof::RFootLift, lift),
            (Dof::RFootLift, 0.0),
        ]
        .into_iter()
        .enumerate()
        {
            let fraction = (i + 1) as f64 / 4.0;
            let at = Placing {
                x: from.x + offset.x * fraction,
                z: from.z + offset.z * fraction,
                yaw: from.yaw + turn * fraction,
            };
            self.t += seconds / 4.0;
            self.push(at.place(base.with(foot, base[foot] + height)), i == 3);
            self.here = at;
        }
    }

    pub fn finish(self, sway_rng: &mut Rng) -> (Flow, Vec<FuriTime>) {
        let strength = self.dancer.style.sway;
        let sway = [
            (Dof::RootX, 1.2),
            (Dof::RootZ, 1.2),
            (Dof::Koshi, 0.4),
            (Dof::SpineFlex, 0.4),
            (Dof::HeadYaw, 0.6),
            (Dof::HeadPitch, 0.4),
            (Dof::LElbow, 0.4),
            (Dof::RElbow, 0.4),
        ]
        .into_iter()
        .map(|(dof, amp)| {
            (
                dof,
                amp * strength,
                sway_rng.range(0.1, 0.5),
                sway_rng.range(0.0, std::f64::consts::TAU),
            )
        })
        .collect();
        (Flow::new(self.keys, sway, self.rests_at_keys), self.furi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::choreography::stories;

    fn speed(flow: &Flow, t: f64) -> f64 {
        let (a, b) = (flow.sample(t - 0.005), flow.sample(t + 0.005));
        a.0.iter()
            .zip(&b.0)
            .map(|(x, y)| (y - x).powi(2))
            .sum::<f64>()
            .sqrt()
            / 0.01
    }

    #[test]
    fn contiguous_furi_pass_their_boundary_without_stopping() {
        let mut dancer = Dancer::teacher();
        dancer.style.sway = 0.0;
        let story = &stories()[0];
        let mut b = FlowBuilder::new(
            &dancer,
            Placing {
                x: 0.0,
                z: 0.0,
                yaw: 0.0,
            },
        );
        b.hold(1.0);
        b.furi(&story.furi[0], &Dancing::exact(&story.furi[0]));
        b.ma(&mut Rng::new(3), 0.6);
        b.furi(&story.furi[1], &Dancing::exact(&story.furi[1]));
        b.hold(1.0);
        let (flow, spans) = b.finish(&mut Rng::new(1));
        assert_eq!(spans.len(), 2);
        // At rest inside the first hold, moving at the start of the second furi.
        assert!(speed(&flow, 0.5) < 1e-6);
        assert!(
            speed(&flow, spans[1].start) > 5.0,
            "{}",
            speed(&flow, spans[1].start)
        );
        // The spline goes through its keys.
        let at_end = flow.sample(flow.duration());
        assert!((at_end[Dof::Koshi] - dancer.base_pose()[Dof::Koshi]).abs() < 1e-9);
    }
}
