//! Random choreography: furi that nobody wrote by hand, so that what furi finds does
//! not depend on the six furi of the samples (their key counts, durations, the
//! freedoms they move, the holds they make).
//!
//! A furi starts in the base pose and returns to it where its travel and turning have
//! left the dancer, as in the samples; in between, four to eight key poses, each
//! changing a random choice of arms, fan, trunk, head, koshi, travel and turning, with
//! transitions of 0.35-1.4 s. A "flowing" furi holds no key; the others hold some keys
//! for 0.15-0.6 s.

use crate::choreography::{Furi, Key};
use crate::pose::{Dof, Pose};
use crate::rng::Rng;
use glam::{DMat3, DVec3};

const NAMES: [&str; 24] = [
    "tsuki", "kaze", "hana", "yuki", "nami", "sakura", "ame", "kumo", "tori", "sode", "kasa",
    "mizu", "hoshi", "yume", "matsu", "take", "ume", "kawa", "yama", "hi", "tsuyu", "kiri",
    "momiji", "hotaru",
];

/// One arm's freedoms, left or right.
fn arm(pose: &mut Pose, rng: &mut Rng, left: bool) {
    let [elev, plane, rot, elbow, pron, wrist] = if left {
        [
            Dof::LElev,
            Dof::LPlane,
            Dof::LRot,
            Dof::LElbow,
            Dof::LPron,
            Dof::LWrist,
        ]
    } else {
        [
            Dof::RElev,
            Dof::RPlane,
            Dof::RRot,
            Dof::RElbow,
            Dof::RPron,
            Dof::RWrist,
        ]
    };
    pose[elev] = rng.range(10.0, 155.0);
    pose[plane] = rng.range(0.0, 115.0);
    pose[rot] = rng.range(-25.0, 75.0);
    pose[elbow] = rng.range(5.0, 125.0);
    pose[pron] = rng.range(-40.0, 60.0);
    pose[wrist] = rng.range(-40.0, 50.0);
}

/// The next key pose: the one before with a random choice of parts changed.
fn next_pose(previous: &Pose, rng: &mut Rng) -> Pose {
    let mut pose = *previous;
    let mut changed = false;
    if rng.chance(0.7) {
        arm(&mut pose, rng, true);
        changed = true;
    }
    if rng.chance(0.7) || !changed {
        arm(&mut pose, rng, false);
    }
    if rng.chance(0.5) {
        pose[Dof::Fan] = rng.range(20.0, 100.0);
    }
    if rng.chance(0.5) {
        pose[Dof::SpineFlex] = rng.range(-10.0, 40.0);
        pose[Dof::SpineSide] = rng.symmetric(15.0);
        pose[Dof::SpineTwist] = rng.symmetric(30.0);
    }
    if rng.chance(0.6) {
        pose[Dof::HeadYaw] = rng.symmetric(50.0);
        pose[Dof::HeadPitch] = rng.symmetric(25.0);
        pose[Dof::HeadRoll] = rng.symmetric(12.0);
    }
    if rng.chance(0.5) {
        pose[Dof::Koshi] = rng.range(10.0, 55.0);
        let knees = rng.range(0.0, 14.0);
        pose[Dof::LKneeIn] = knees;
        pose[Dof::RKneeIn] = knees;
    }
    if rng.chance(0.25) {
        // A sliding step in the dancer's own heading.
        let heading = DMat3::from_rotation_y(pose[Dof::Yaw].to_radians());
        let step = heading * DVec3::new(rng.symmetric(150.0), 0.0, rng.range(-120.0, 280.0));
        pose[Dof::RootX] += step.x;
        pose[Dof::RootZ] += step.z;
        pose[Dof::LFootZ] = rng.symmetric(60.0);
        pose[Dof::RFootZ] = rng.symmetric(60.0);
    }
    if rng.chance(0.2) {
        pose[Dof::Yaw] += rng.sign() * rng.range(20.0, 120.0);
    }
    pose.clamped()
}

/// A random furi, number `number` of its story.
pub fn random_furi(rng: &mut Rng, number: usize, flowing: bool) -> Furi {
    let name = NAMES[rng.below(NAMES.len())];
    let count = 4 + rng.below(5);
    let mut pose = Pose::base();
    let mut keys = Vec::with_capacity(count + 1);
    for _ in 0..count {
        pose = next_pose(&pose, rng);
        let hold = if !flowing && rng.chance(0.35) {
            rng.range(0.15, 0.6)
        } else {
            0.0
        };
        keys.push(Key {
            transition: rng.range(0.35, 1.4),
            hold,
            pose,
        });
    }
    let mut home = Pose::base();
    for dof in [Dof::RootX, Dof::RootZ, Dof::Yaw] {
        home[dof] = pose[dof];
    }
    keys.push(Key {
        transition: rng.range(0.6, 1.3),
        hold: 0.0,
        pose: home,
    });
    Furi {
        name: format!("{number:02}_{name}"),
        description: "a random phrase of the evaluation corpus",
        keys,
    }
}

/// The furi of one story: `count` of them, about half flowing.
pub fn random_story(rng: &mut Rng, count: usize) -> Vec<Furi> {
    (1..=count)
        .map(|n| {
            let flowing = rng.chance(0.5);
            random_furi(rng, n, flowing)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn random_furi_start_and_end_in_the_base_pose_and_stay_in_limits() {
        let mut rng = Rng::new(7);
        for _ in 0..50 {
            let resting = rng.chance(0.5);
            let furi = random_furi(&mut rng, 1, resting);
            assert!((5..=9).contains(&furi.keys.len()));
            let last = furi.keys.last().unwrap().pose;
            assert_eq!(last[Dof::Koshi], Pose::base()[Dof::Koshi]);
            for key in &furi.keys {
                assert!(key.transition >= 0.35 && key.transition <= 1.4);
                assert_eq!(key.pose, key.pose.clamped());
            }
            assert!(furi.duration() > 2.0 && furi.duration() < 16.0);
        }
    }
}
