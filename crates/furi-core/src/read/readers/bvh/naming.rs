//! The joint namings of the BVH files dance labs get, and which of them a skeleton
//! uses. Each naming says which joint is which for the method's roles; the
//! `bvh*` marker-set presets are built from these tables.

/// Which joint of a naming stands for what (joint names as the files spell them).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Naming {
    /// What `furi info` calls it.
    pub name: &'static str,
    /// The marker-set preset built from it.
    pub preset: &'static str,
    pub hips: &'static str,
    /// The hip joints (thigh roots).
    pub l_hip: &'static str,
    pub r_hip: &'static str,
    pub l_knee: &'static str,
    pub r_knee: &'static str,
    pub l_ankle: &'static str,
    pub r_ankle: &'static str,
    /// The shoulder joints (upper-arm roots, not the clavicles).
    pub l_shoulder: &'static str,
    pub r_shoulder: &'static str,
    pub l_elbow: &'static str,
    pub r_elbow: &'static str,
    pub l_wrist: &'static str,
    pub r_wrist: &'static str,
    /// The base of the neck, on the collar line between the shoulders: role 6.
    pub neck: &'static str,
    /// A thorax joint below the neck, as the sternum: role 18.
    pub thorax: &'static str,
    pub head: &'static str,
}

impl Naming {
    /// Every joint the naming needs.
    pub fn joints(&self) -> [&'static str; 16] {
        [
            self.hips,
            self.l_hip,
            self.r_hip,
            self.l_knee,
            self.r_knee,
            self.l_ankle,
            self.r_ankle,
            self.l_shoulder,
            self.r_shoulder,
            self.l_elbow,
            self.r_elbow,
            self.l_wrist,
            self.r_wrist,
            self.neck,
            self.thorax,
            self.head,
        ]
    }
}

/// Xsens MVN's BVH export.
pub const XSENS: Naming = Naming {
    name: "Xsens MVN",
    preset: "bvh-xsens",
    hips: "Hips",
    l_hip: "LeftHip",
    r_hip: "RightHip",
    l_knee: "LeftKnee",
    r_knee: "RightKnee",
    l_ankle: "LeftAnkle",
    r_ankle: "RightAnkle",
    l_shoulder: "LeftShoulder",
    r_shoulder: "RightShoulder",
    l_elbow: "LeftElbow",
    r_elbow: "RightElbow",
    l_wrist: "LeftWrist",
    r_wrist: "RightWrist",
    neck: "Neck",
    thorax: "Chest3",
    head: "Head",
};

/// Rokoko Studio's BVH export (Smartsuit).
pub const ROKOKO: Naming = Naming {
    name: "Rokoko",
    preset: "bvh-rokoko",
    hips: "Hips",
    l_hip: "LeftThigh",
    r_hip: "RightThigh",
    l_knee: "LeftShin",
    r_knee: "RightShin",
    l_ankle: "LeftFoot",
    r_ankle: "RightFoot",
    l_shoulder: "LeftArm",
    r_shoulder: "RightArm",
    l_elbow: "LeftForeArm",
    r_elbow: "RightForeArm",
    l_wrist: "LeftHand",
    r_wrist: "RightHand",
    neck: "Neck",
    thorax: "Spine3",
    head: "Head",
};

/// Perception Neuron (Axis Neuron / Axis Studio): MotionBuilder's names with four
/// spine joints.
pub const NEURON: Naming = Naming {
    name: "Perception Neuron",
    preset: "bvh-neuron",
    thorax: "Spine3",
    ..CMU
};

/// CMU's BVH conversions and MotionBuilder (HumanIK) skeletons.
pub const CMU: Naming = Naming {
    name: "CMU/MotionBuilder",
    preset: "bvh",
    hips: "Hips",
    l_hip: "LeftUpLeg",
    r_hip: "RightUpLeg",
    l_knee: "LeftLeg",
    r_knee: "RightLeg",
    l_ankle: "LeftFoot",
    r_ankle: "RightFoot",
    l_shoulder: "LeftArm",
    r_shoulder: "RightArm",
    l_elbow: "LeftForeArm",
    r_elbow: "RightForeArm",
    l_wrist: "LeftHand",
    r_wrist: "RightHand",
    neck: "Neck",
    thorax: "Spine1",
    head: "Head",
};

/// The namings, most particular first: the first whose joints a skeleton has all of
/// is the one it uses (a Perception Neuron skeleton also has every joint of the
/// CMU/MotionBuilder naming).
pub const NAMINGS: [Naming; 4] = [XSENS, ROKOKO, NEURON, CMU];

/// The naming whose joints are all among `joints` (compared without a `Subject:`
/// prefix, ignoring case).
pub fn detect<'a>(joints: impl Iterator<Item = &'a str> + Clone) -> Option<Naming> {
    NAMINGS.into_iter().find(|naming| {
        naming.joints().iter().all(|wanted| {
            joints
                .clone()
                .any(|j| crate::read::readers::strip_subject_prefix(j).eq_ignore_ascii_case(wanted))
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_most_particular_naming_that_fits_is_chosen() {
        let cmu = CMU.joints();
        assert_eq!(detect(cmu.iter().copied()), Some(CMU));
        let neuron: Vec<&str> = cmu.iter().copied().chain(["Spine2", "Spine3"]).collect();
        assert_eq!(detect(neuron.iter().copied()), Some(NEURON));
        let mixamo: Vec<String> = XSENS.joints().iter().map(|j| format!("mvn:{j}")).collect();
        assert_eq!(detect(mixamo.iter().map(String::as_str)), Some(XSENS));
        assert_eq!(detect(ROKOKO.joints().iter().copied()), Some(ROKOKO));
        assert_eq!(detect(["Root", "Spine"].into_iter()), None);
    }
}
