//! The choreography: two stories of three furi, each furi a sequence of key poses.
//!
//! A furi is written for a 1.65 m dancer, in its own frame: it starts in the base
//! pose at the origin facing +z, and each key says where the body goes (a change
//! of some freedoms from the key before), how long the movement takes and how long
//! the pose is then held. The last key always returns to the base pose, wherever
//! the travel and turning of the furi have left the dancer.

use super::pose::{Dof, Pose};

/// One key pose of a furi.
#[derive(Clone, Debug, PartialEq)]
pub struct Key {
    /// Seconds to move from the previous key's pose to this one.
    pub transition: f64,
    /// Seconds this pose is then held.
    pub hold: f64,
    /// The pose, in the furi's frame (as the choreography writes it, before any dancer).
    pub pose: Pose,
}

/// A furi (a choreographic phrase).
#[derive(Clone, Debug, PartialEq)]
pub struct Furi {
    /// The file stem: `NN_name`, so that file-name order is story order.
    pub name: String,
    /// What the movement is.
    pub description: &'static str,
    pub keys: Vec<Key>,
}

impl Furi {
    /// The furi's length as the teacher dances it, seconds.
    pub fn duration(&self) -> f64 {
        self.keys.iter().map(|k| k.transition + k.hold).sum()
    }

    /// The pose the furi ends in (the base pose, moved and turned by the furi).
    pub fn end_pose(&self) -> Pose {
        self.keys.last().map_or_else(Pose::base, |k| k.pose)
    }
}

/// A story: its furi in order.
#[derive(Clone, Debug, PartialEq)]
pub struct Story {
    /// The folder name.
    pub name: &'static str,
    pub title: &'static str,
    pub furi: Vec<Furi>,
}

/// Writes a furi key by key; each key starts from the pose of the one before.
struct FuriBuilder {
    furi: Furi,
    pose: Pose,
}

impl FuriBuilder {
    fn new(number: usize, name: &str, description: &'static str) -> FuriBuilder {
        FuriBuilder {
            furi: Furi {
                name: format!("{number:02}_{name}"),
                description,
                keys: Vec::new(),
            },
            pose: Pose::base(),
        }
    }

    /// Moves to a new pose in `seconds`, changing the listed freedoms.
    fn to(mut self, seconds: f64, changes: &[(Dof, f64)]) -> FuriBuilder {
        for &(dof, value) in changes {
            self.pose[dof] = value;
        }
        self.furi.keys.push(Key {
            transition: seconds,
            hold: 0.0,
            pose: self.pose,
        });
        self
    }

    /// Holds the last pose.
    fn hold(mut self, seconds: f64) -> FuriBuilder {
        if let Some(key) = self.furi.keys.last_mut() {
            key.hold += seconds;
        }
        self
    }

    /// Returns to the base pose where the dancer now stands, and ends the furi.
    fn home(mut self, seconds: f64) -> Furi {
        let mut base = Pose::base();
        for dof in [Dof::RootX, Dof::RootZ, Dof::Yaw] {
            base[dof] = self.pose[dof];
        }
        self.furi.keys.push(Key {
            transition: seconds,
            hold: 0.0,
            pose: base,
        });
        self.furi
    }
}

/// The two sample stories.
pub fn stories() -> Vec<Story> {
    vec![
        Story {
            name: "fuji_musume",
            title: "Fuji Musume (the wisteria maiden)",
            furi: fuji_musume(),
        },
        Story {
            name: "haru_no_umi",
            title: "Haru no Umi (the spring sea)",
            furi: haru_no_umi(),
        },
    ]
}

fn fuji_musume() -> Vec<Furi> {
    use Dof::*;
    let sashi_ogi = FuriBuilder::new(
        1,
        "sashi_ogi",
        "the right foot slides forward and the fan points out, then sweeps up",
    )
    .to(
        0.95,
        &[
            (Koshi, 34.0),
            (RFootZ, 110.0),
            (RElev, 85.0),
            (RPlane, 70.0),
            (RRot, 0.0),
            (RElbow, 15.0),
            (RPron, 20.0),
            (RWrist, 10.0),
            (Fan, 75.0),
            (LElev, 30.0),
            (LPlane, 90.0),
            (LRot, 40.0),
            (LElbow, 100.0),
            (SpineTwist, -15.0),
            (HeadYaw, -20.0),
        ],
    )
    .hold(0.35)
    .to(
        0.95,
        &[
            (RElev, 125.0),
            (RPlane, 25.0),
            (RPron, -20.0),
            (RWrist, 30.0),
            (Fan, 60.0),
            (HeadPitch, -15.0),
            (HeadYaw, -35.0),
            (SpineSide, 8.0),
            (Koshi, 44.0),
        ],
    )
    .hold(0.4)
    .to(
        0.55,
        &[
            (RElev, 95.0),
            (RPlane, 45.0),
            (RPron, 40.0),
            (Fan, 45.0),
            (HeadPitch, -5.0),
            (SpineSide, 3.0),
        ],
    )
    .home(1.0);

    let mikaeri = FuriBuilder::new(
        2,
        "mikaeri",
        "sliding steps forward, a half turn to the left, a look back over the shoulder",
    )
    .to(
        0.7,
        &[
            (RootZ, 180.0),
            (LFootZ, 40.0),
            (RFootZ, -40.0),
            (Koshi, 38.0),
            (LElev, 25.0),
            (LPlane, 80.0),
            (LElbow, 80.0),
            (LRot, 50.0),
            (RElev, 25.0),
            (RPlane, 80.0),
            (RElbow, 85.0),
            (RRot, 50.0),
            (HeadPitch, 5.0),
        ],
    )
    .to(0.7, &[(RootZ, 380.0), (LFootZ, -40.0), (RFootZ, 40.0)])
    .to(
        1.0,
        &[
            (Yaw, 180.0),
            (RootZ, 430.0),
            (RootX, 120.0),
            (LFootZ, 0.0),
            (RFootZ, 0.0),
            (Koshi, 30.0),
        ],
    )
    .hold(0.15)
    .to(
        1.1,
        &[
            (HeadYaw, 65.0),
            (SpineTwist, 28.0),
            (HeadRoll, 12.0),
            (HeadPitch, -5.0),
            (LElev, 55.0),
            (LPlane, -25.0),
            (LElbow, 20.0),
            (LRot, 0.0),
            (LWrist, 25.0),
            (RElev, 60.0),
            (RPlane, 100.0),
            (RElbow, 90.0),
            (RPron, 80.0),
            (Fan, 60.0),
        ],
    )
    .hold(0.4)
    .home(0.9);

    let kazashi = FuriBuilder::new(
        3,
        "kazashi",
        "deep koshi, the fan held over the head, a slow quarter turn to the right",
    )
    .to(
        1.3,
        &[
            (Koshi, 60.0),
            (PelvisPitch, 6.0),
            (LFootX, 95.0),
            (RFootX, 95.0),
            (RElev, 160.0),
            (RPlane, 25.0),
            (RElbow, 60.0),
            (RRot, -70.0),
            (RPron, 90.0),
            (RWrist, 20.0),
            (Fan, 10.0),
            (LElev, 75.0),
            (LPlane, 15.0),
            (LElbow, 35.0),
            (LPron, 30.0),
            (HeadPitch, -22.0),
            (SpineFlex, -5.0),
        ],
    )
    .to(
        1.4,
        &[
            (Yaw, -90.0),
            (SpineSide, -10.0),
            (HeadRoll, -8.0),
            (LElev, 60.0),
            (LPlane, 40.0),
        ],
    )
    .hold(0.45)
    .to(0.45, &[(Koshi, 45.0), (RElev, 140.0), (HeadPitch, -10.0)])
    .home(1.0);
    vec![sashi_ogi, mikaeri, kazashi]
}

fn haru_no_umi() -> Vec<Furi> {
    use Dof::*;
    let nami = FuriBuilder::new(
        1,
        "nami",
        "waves: the open fan swept from side to side, the body rocking with the koshi",
    )
    .to(
        0.85,
        &[
            (Koshi, 42.0),
            (RElev, 70.0),
            (RPlane, 95.0),
            (RElbow, 20.0),
            (RPron, 0.0),
            (RWrist, 0.0),
            (Fan, 0.0),
            (SpineSide, -8.0),
            (LElev, 35.0),
            (LPlane, -10.0),
            (LElbow, 20.0),
            (PelvisRoll, 3.0),
        ],
    )
    .to(
        0.85,
        &[
            (RPlane, 15.0),
            (RPron, 85.0),
            (Fan, 20.0),
            (SpineSide, 9.0),
            (SpineTwist, 12.0),
            (Koshi, 25.0),
            (PelvisRoll, -3.0),
            (HeadYaw, 15.0),
        ],
    )
    .to(
        0.85,
        &[
            (RPlane, 95.0),
            (RPron, 0.0),
            (SpineSide, -8.0),
            (SpineTwist, -12.0),
            (Koshi, 45.0),
            (PelvisRoll, 3.0),
            (HeadYaw, -15.0),
        ],
    )
    .to(
        0.85,
        &[
            (RPlane, 20.0),
            (RPron, 85.0),
            (SpineSide, 8.0),
            (SpineTwist, 10.0),
            (Koshi, 28.0),
            (PelvisRoll, -2.0),
            (HeadYaw, 10.0),
        ],
    )
    .hold(0.25)
    .home(0.95);

    let tsukimi = FuriBuilder::new(
        2,
        "tsukimi",
        "moon viewing: a step back turning to the left, the left hand raised to the moon",
    )
    .to(
        1.5,
        &[
            (RootZ, -250.0),
            (RootX, -80.0),
            (Yaw, 120.0),
            (LFootZ, -60.0),
            (Koshi, 30.0),
            (LElev, 145.0),
            (LPlane, 45.0),
            (LElbow, 12.0),
            (LRot, -10.0),
            (LPron, -40.0),
            (HeadPitch, -32.0),
            (HeadYaw, 15.0),
            (RElev, 35.0),
            (RPlane, 90.0),
            (RElbow, 115.0),
            (RRot, 30.0),
            (RPron, 40.0),
            (Fan, 80.0),
        ],
    )
    .hold(0.6)
    .to(
        1.1,
        &[
            (LElev, 85.0),
            (LPlane, -5.0),
            (LElbow, 25.0),
            (HeadPitch, -10.0),
            (HeadYaw, 40.0),
            (Koshi, 48.0),
            (SpineTwist, 20.0),
            (LFootZ, 0.0),
        ],
    )
    .hold(0.3)
    .home(1.1);

    let ojigi = FuriBuilder::new(
        3,
        "ojigi",
        "a slide to the left opening the left arm, then a deep bow with the fan held level",
    )
    .to(
        0.85,
        &[
            (RootX, 220.0),
            (LFootX, 90.0),
            (RFootX, 70.0),
            (Koshi, 35.0),
            (LElev, 80.0),
            (LPlane, 0.0),
            (LElbow, 10.0),
            (RElev, 40.0),
            (RPlane, 60.0),
            (RPron, 30.0),
        ],
    )
    .hold(0.2)
    .to(
        1.1,
        &[
            (Koshi, 56.0),
            (SpineFlex, 40.0),
            (PelvisPitch, 12.0),
            (HeadPitch, 25.0),
            (LFootZ, 70.0),
            (RFootZ, 70.0),
            (LFootX, 55.0),
            (RFootX, 55.0),
            (LElev, 45.0),
            (LPlane, 90.0),
            (LElbow, 25.0),
            (LRot, 30.0),
            (RElev, 45.0),
            (RPlane, 90.0),
            (RElbow, 25.0),
            (RRot, 30.0),
            (RPron, 60.0),
            (Fan, 20.0),
        ],
    )
    .hold(0.8)
    .home(1.25);
    vec![nami, tsukimi, ojigi]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_furi_lasts_4_to_8_s_and_ends_in_the_base_pose() {
        for story in stories() {
            assert_eq!(story.furi.len(), 3);
            let mut names: Vec<&str> = story.furi.iter().map(|f| f.name.as_str()).collect();
            let in_order = names.clone();
            names.sort();
            assert_eq!(names, in_order, "file-name order is story order");
            for furi in &story.furi {
                assert!(
                    (4.0..=8.0).contains(&furi.duration()),
                    "{} lasts {}",
                    furi.name,
                    furi.duration()
                );
                let mut end = furi.end_pose();
                for dof in [Dof::RootX, Dof::RootZ, Dof::Yaw] {
                    end[dof] = 0.0;
                }
                assert_eq!(end, Pose::base(), "{} ends in the base pose", furi.name);
                assert!(furi.keys.iter().all(|k| k.transition > 0.3));
            }
        }
    }
}
