//! A dancer's pose as a vector of degrees of freedom, so that key poses can be
//! interpolated, scaled and offset one number at a time.
//!
//! Angles are degrees, lengths millimetres. Body directions: x left, y up, z front.
//! A right-side freedom means the same anatomical movement as its left mirror.

use std::ops::{Index, IndexMut};

/// One degree of freedom of the synthetic dancer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Dof {
    /// Pelvis position on the floor (stage x, z; in a furi's own frame while designed).
    RootX,
    RootZ,
    /// Heading: rotation about the vertical, positive turns the front towards the left.
    Yaw,
    /// Pelvis tilt: positive tips its top forwards.
    PelvisPitch,
    /// Pelvis roll: positive lowers its right side.
    PelvisRoll,
    /// Koshi: the knee flexion (0 straight) the pelvis height is lowered to.
    Koshi,
    /// Left ankle relative to the pelvis in the heading frame: outward, forward, lift.
    LFootX,
    LFootZ,
    LFootLift,
    RFootX,
    RFootZ,
    RFootLift,
    /// Knee turned in towards the midline about the hip-ankle line.
    LKneeIn,
    RKneeIn,
    /// Trunk: forward flexion, bend to the left, twist to the left.
    SpineFlex,
    SpineSide,
    SpineTwist,
    /// Head: turn to the left, nod down, tilt to the left (kashige).
    HeadYaw,
    HeadPitch,
    HeadRoll,
    /// Left arm: elevation from hanging (0) to overhead (180), plane of elevation
    /// (0 sideways, 90 forwards), internal rotation of the upper arm, elbow flexion,
    /// forearm pronation, wrist flexion.
    LElev,
    LPlane,
    LRot,
    LElbow,
    LPron,
    LWrist,
    RElev,
    RPlane,
    RRot,
    RElbow,
    RPron,
    RWrist,
    /// The closed fan's angle in the right hand: 0 along the thumb, 90 along the fingers.
    Fan,
}

/// How a freedom is scaled by a performer's amplitude and body size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DofGroup {
    /// Travel on the floor and foot placement: millimetres, scaled with body size.
    Travel,
    /// Turning of the whole body.
    Turn,
    Legs,
    Trunk,
    Arms,
}

impl Dof {
    pub const COUNT: usize = 33;

    pub const ALL: [Dof; Dof::COUNT] = [
        Dof::RootX,
        Dof::RootZ,
        Dof::Yaw,
        Dof::PelvisPitch,
        Dof::PelvisRoll,
        Dof::Koshi,
        Dof::LFootX,
        Dof::LFootZ,
        Dof::LFootLift,
        Dof::RFootX,
        Dof::RFootZ,
        Dof::RFootLift,
        Dof::LKneeIn,
        Dof::RKneeIn,
        Dof::SpineFlex,
        Dof::SpineSide,
        Dof::SpineTwist,
        Dof::HeadYaw,
        Dof::HeadPitch,
        Dof::HeadRoll,
        Dof::LElev,
        Dof::LPlane,
        Dof::LRot,
        Dof::LElbow,
        Dof::LPron,
        Dof::LWrist,
        Dof::RElev,
        Dof::RPlane,
        Dof::RRot,
        Dof::RElbow,
        Dof::RPron,
        Dof::RWrist,
        Dof::Fan,
    ];

    pub fn index(self) -> usize {
        self as usize
    }

    pub fn group(self) -> DofGroup {
        use Dof::*;
        match self {
            RootX | RootZ | LFootX | LFootZ | LFootLift | RFootX | RFootZ | RFootLift => {
                DofGroup::Travel
            }
            Yaw => DofGroup::Turn,
            PelvisPitch | PelvisRoll | Koshi | LKneeIn | RKneeIn => DofGroup::Legs,
            SpineFlex | SpineSide | SpineTwist | HeadYaw | HeadPitch | HeadRoll => DofGroup::Trunk,
            _ => DofGroup::Arms,
        }
    }

    /// Whether the freedom is a length (scaled with body size).
    pub fn is_length(self) -> bool {
        self.group() == DofGroup::Travel
    }

    /// The range a performed pose is kept in, so that amplitude scaling never makes
    /// an impossible body (a knee bent backwards, an arm through the head).
    pub fn limits(self) -> (f64, f64) {
        use Dof::*;
        match self {
            Koshi => (6.0, 75.0),
            LFootX | RFootX => (35.0, 400.0),
            LFootLift | RFootLift => (0.0, 150.0),
            LElev | RElev => (0.0, 172.0),
            LElbow | RElbow => (0.0, 145.0),
            LWrist | RWrist => (-60.0, 70.0),
            HeadPitch => (-45.0, 45.0),
            HeadYaw => (-80.0, 80.0),
            SpineFlex => (-20.0, 60.0),
            _ => (f64::NEG_INFINITY, f64::INFINITY),
        }
    }
}

/// A whole pose: one value per [`Dof`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose(pub [f64; Dof::COUNT]);

impl Index<Dof> for Pose {
    type Output = f64;
    fn index(&self, dof: Dof) -> &f64 {
        &self.0[dof.index()]
    }
}

impl IndexMut<Dof> for Pose {
    fn index_mut(&mut self, dof: Dof) -> &mut f64 {
        &mut self.0[dof.index()]
    }
}

impl Pose {
    /// The base pose of nihon buyo for a 1.65 m dancer at the origin facing +z:
    /// upright, knees slightly bent and turned in, feet close together, arms relaxed
    /// with the hands in front of the thighs, the closed fan in the right hand.
    pub fn base() -> Pose {
        use Dof::*;
        let mut p = Pose([0.0; Dof::COUNT]);
        let values = [
            (Koshi, 18.0),
            (LFootX, 55.0),
            (RFootX, 55.0),
            (LKneeIn, 6.0),
            (RKneeIn, 6.0),
            (SpineFlex, 2.0),
            (LElev, 8.0),
            (LPlane, 35.0),
            (LRot, 15.0),
            (LElbow, 30.0),
            (LPron, 10.0),
            (LWrist, 5.0),
            (RElev, 8.0),
            (RPlane, 35.0),
            (RRot, 15.0),
            (RElbow, 30.0),
            (RPron, 10.0),
            (RWrist, 5.0),
            (Fan, 30.0),
        ];
        for (dof, v) in values {
            p[dof] = v;
        }
        p
    }

    pub fn with(mut self, dof: Dof, value: f64) -> Pose {
        self[dof] = value;
        self
    }

    /// The pose a fraction `s` of the way from `self` to `other`.
    pub fn lerp(&self, other: &Pose, s: f64) -> Pose {
        let mut out = *self;
        for (o, (a, b)) in out.0.iter_mut().zip(self.0.iter().zip(&other.0)) {
            *o = a + (b - a) * s;
        }
        out
    }

    /// Every freedom kept inside its [`Dof::limits`].
    pub fn clamped(mut self) -> Pose {
        for dof in Dof::ALL {
            let (lo, hi) = dof.limits();
            self[dof] = self[dof].clamp(lo, hi);
        }
        self
    }
}

/// The minimum-jerk profile (Flash and Hogan 1985): position fraction at time
/// fraction `u`, with zero velocity and acceleration at both ends.
pub fn minimum_jerk(u: f64) -> f64 {
    let u = u.clamp(0.0, 1.0);
    u * u * u * (10.0 - 15.0 * u + 6.0 * u * u)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dof_table_is_complete_and_in_order() {
        for (i, dof) in Dof::ALL.iter().enumerate() {
            assert_eq!(dof.index(), i);
        }
    }

    #[test]
    fn minimum_jerk_is_monotone_from_0_to_1() {
        assert_eq!(minimum_jerk(0.0), 0.0);
        assert!((minimum_jerk(1.0) - 1.0).abs() < 1e-12);
        assert!((minimum_jerk(0.5) - 0.5).abs() < 1e-12);
        let samples: Vec<f64> = (0..=100).map(|i| minimum_jerk(i as f64 / 100.0)).collect();
        assert!(samples.windows(2).all(|w| w[1] >= w[0]));
        // Starts gently: a twentieth of the way in it has moved about a thousandth.
        assert!(minimum_jerk(0.05) < 0.002);
    }

    #[test]
    fn lerp_ends_at_its_ends() {
        let a = Pose::base();
        let b = a.with(Dof::Koshi, 60.0);
        assert_eq!(a.lerp(&b, 0.0), a);
        assert_eq!(a.lerp(&b, 1.0), b);
        assert!((a.lerp(&b, 0.5)[Dof::Koshi] - 39.0).abs() < 1e-12);
    }
}
