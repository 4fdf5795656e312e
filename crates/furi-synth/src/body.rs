//! A dancer's body: segment lengths from standard anthropometry, and where each of
//! the 32 markers sits on it.
//!
//! Segment lengths are fractions of standing height after Drillis and Contini as
//! tabled by Winter (Biomechanics and Motor Control of Human Movement, fig. 4.1);
//! the hip joint centres follow Bell, Pedersen and Brand (1990) from the pelvis width.

use super::rng::Rng;
use glam::DVec3;

/// The number of markers of the paper's set (labels "1".."32").
pub const MARKERS: usize = 32;

/// The 32 labels, "1".."32".
pub fn labels() -> Vec<String> {
    (1..=MARKERS).map(|n| n.to_string()).collect()
}

/// Index of the paper's marker number `n` (1-based) in the marker array.
pub const fn marker(n: usize) -> usize {
    n - 1
}

/// Segment lengths in millimetres.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// Standing height.
    pub height: f64,
    /// Ankle joint above the floor when the foot is flat.
    pub ankle_height: f64,
    pub thigh: f64,
    pub shank: f64,
    /// Distance between the two front waist markers (ASIS).
    pub pelvis_width: f64,
    /// Hip joint centre from the midline.
    pub hip_half: f64,
    /// Shoulder joint centre from the midline.
    pub shoulder_half: f64,
    /// Hip joint centres to the lumbar joint, lumbar to thoracic, thoracic to neck.
    pub lumbar: f64,
    pub thoracic: f64,
    pub neck: f64,
    pub upper_arm: f64,
    pub forearm: f64,
    /// The closed fan, grip to the marker at its tip (a fan is the same for everybody).
    pub fan: f64,
}

/// The height the choreography's lengths are written for.
pub const DESIGN_HEIGHT_MM: f64 = 1650.0;

impl Body {
    /// Standard proportions for a standing height in millimetres.
    pub fn standard(height: f64) -> Body {
        let pelvis_width = 0.145 * height;
        Body {
            height,
            ankle_height: 0.039 * height,
            thigh: 0.245 * height,
            shank: 0.246 * height,
            pelvis_width,
            hip_half: 0.36 * pelvis_width,
            shoulder_half: 0.115 * height,
            lumbar: 0.10 * height,
            thoracic: 0.12 * height,
            neck: 0.12 * height,
            upper_arm: 0.186 * height,
            forearm: 0.146 * height,
            fan: 230.0,
        }
    }

    /// Standard proportions, each segment varied by up to 3 %: no two people are alike.
    pub fn varied(height: f64, rng: &mut Rng) -> Body {
        let mut body = Body::standard(height);
        let mut vary = |x: &mut f64| *x *= 1.0 + rng.symmetric(0.03);
        vary(&mut body.thigh);
        vary(&mut body.shank);
        vary(&mut body.pelvis_width);
        vary(&mut body.shoulder_half);
        vary(&mut body.thoracic);
        vary(&mut body.upper_arm);
        vary(&mut body.forearm);
        body.hip_half = 0.36 * body.pelvis_width;
        body
    }

    /// Size relative to the design height (lengths of the choreography scale by it).
    pub fn scale(&self) -> f64 {
        self.height / DESIGN_HEIGHT_MM
    }

    /// Hip to ankle distance with the knee flexed `flex_deg` (0 straight).
    pub fn leg_reach(&self, flex_deg: f64) -> f64 {
        let (t, s) = (self.thigh, self.shank);
        (t * t + s * s + 2.0 * t * s * flex_deg.to_radians().cos())
            .max(0.0)
            .sqrt()
    }
}

/// Where each marker is stuck, relative to its nominal place, in its segment's frame
/// (mm). Real markers are never exactly on the landmark.
#[derive(Clone, Debug, PartialEq)]
pub struct Placement {
    pub offsets: [DVec3; MARKERS],
}

impl Placement {
    /// Every marker exactly on its landmark.
    pub fn exact() -> Placement {
        Placement {
            offsets: [DVec3::ZERO; MARKERS],
        }
    }

    /// A few millimetres off everywhere (sd `sd_mm`, at most 15 mm per axis), and the
    /// waist markers placed so that the waist triangle tilts a few degrees: the
    /// sacrum marker 6-14 mm high or low, one front waist marker a little higher.
    pub fn random(rng: &mut Rng, sd_mm: f64) -> Placement {
        let mut offsets = [DVec3::ZERO; MARKERS];
        for o in &mut offsets {
            let mut axis = || (rng.gaussian() * sd_mm).clamp(-15.0, 15.0);
            *o = DVec3::new(axis(), axis(), axis());
        }
        offsets[marker(19)].y = rng.sign() * rng.range(6.0, 14.0);
        let side = if rng.chance(0.5) {
            marker(20)
        } else {
            marker(21)
        };
        offsets[side].y = rng.range(2.0, 7.0);
        Placement { offsets }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standard_body_has_human_proportions() {
        let b = Body::standard(1650.0);
        // Leg length (hip joint height) about 0.53 of the height.
        let hip = b.ankle_height + b.thigh + b.shank;
        assert!((hip / b.height - 0.53).abs() < 0.01, "{hip}");
        assert!((200.0..260.0).contains(&b.pelvis_width));
        assert!(b.leg_reach(0.0) > b.leg_reach(30.0) && b.leg_reach(30.0) > b.leg_reach(90.0));
        assert!((b.leg_reach(0.0) - (b.thigh + b.shank)).abs() < 1e-9);
    }

    #[test]
    fn placement_offsets_stay_small() {
        let mut rng = Rng::new(3);
        let p = Placement::random(&mut rng, 5.0);
        assert!(p.offsets.iter().all(|o| o.abs().max_element() <= 15.0));
        assert!(p.offsets[marker(19)].y.abs() >= 6.0);
    }
}
