//! The dancers: the teacher, and students who differ from her (and from each other)
//! in body, marker placement, tempo, timing, amplitude and posture.

use super::body::{Body, Placement};
use super::choreography::Furi;
use super::pose::{Dof, DofGroup, Pose};
use super::rng::{Rng, fnv1a};

/// How a dancer moves, compared with the choreography as the teacher dances it.
#[derive(Clone, Debug, PartialEq)]
pub struct Style {
    /// Duration factor of every furi (1 is the teacher's tempo; 1.2 is 20 % slower).
    pub tempo: f64,
    /// Each key's timing strays by up to this fraction of its duration.
    pub timing_jitter: f64,
    /// Largest coefficient of the smooth time warp inside a furi (0: none, < 0.5).
    pub warp: f64,
    /// Factor on deviations from the base pose, for travel, turning, legs, trunk, arms.
    pub amplitude: [f64; 5],
    /// The dancer's own posture: added to every pose (degrees, or mm for the feet).
    pub offsets: [f64; Dof::COUNT],
    /// Standing sway and breathing, relative to a typical standing person.
    pub sway: f64,
    /// Marker noise, standard deviation per coordinate, mm.
    pub noise_mm: f64,
    /// Whether markers drop out now and then.
    pub occlusions: bool,
    /// How much tempo and amplitude change from one take to the next (fraction).
    pub take_spread: f64,
}

impl Style {
    /// The choreography exactly, at its own tempo: the teacher.
    pub fn exact() -> Style {
        Style {
            tempo: 1.0,
            timing_jitter: 0.0,
            warp: 0.0,
            amplitude: [1.0; 5],
            offsets: [0.0; Dof::COUNT],
            sway: 0.6,
            noise_mm: 0.5,
            occlusions: false,
            take_spread: 0.0,
        }
    }

    pub fn amplitude_of(&self, group: DofGroup) -> f64 {
        self.amplitude[group_index(group)]
    }
}

fn group_index(group: DofGroup) -> usize {
    match group {
        DofGroup::Travel => 0,
        DofGroup::Turn => 1,
        DofGroup::Legs => 2,
        DofGroup::Trunk => 3,
        DofGroup::Arms => 4,
    }
}

/// A dancer: body, markers and style.
#[derive(Clone, Debug, PartialEq)]
pub struct Dancer {
    pub name: String,
    pub seed: u64,
    pub body: Body,
    pub placement: Placement,
    pub style: Style,
}

impl Dancer {
    /// The teacher: 1.62 m, dances every furi exactly, carefully placed markers.
    pub fn teacher() -> Dancer {
        let seed = fnv1a("teacher");
        Dancer {
            name: "teacher".into(),
            seed,
            body: Body::varied(1620.0, &mut Rng::derive(seed, "body")),
            placement: Placement::random(&mut Rng::derive(seed, "placement"), 3.0),
            style: Style::exact(),
        }
    }

    /// Student `n` (1, 2, 3 are the samples' s1, s2, s3; any number gives a student).
    pub fn student(n: u32) -> Dancer {
        Dancer::from_seed(format!("s{n}"), fnv1a(&format!("student {n}")), n)
    }

    /// A student drawn from a seed; `stratum` spreads heights and tempos so that
    /// consecutive students are tall and slow, short and fast, and in between.
    fn from_seed(name: String, seed: u64, stratum: u32) -> Dancer {
        let mut rng = Rng::derive(seed, "style");
        let (height, tempo) = match stratum % 3 {
            1 => (rng.range(1680.0, 1750.0), rng.range(1.08, 1.25)),
            2 => (rng.range(1550.0, 1610.0), rng.range(0.80, 0.92)),
            _ => (rng.range(1610.0, 1680.0), rng.range(0.92, 1.08)),
        };
        let overall = rng.range(0.85, 1.15);
        let mut amplitude = [0.0; 5];
        for (i, a) in amplitude.iter_mut().enumerate() {
            // Travel and turning follow the room more than the dancer's flourish.
            let weight = [0.6, 0.3, 1.0, 1.0, 1.0][i];
            *a = 1.0 + ((overall + rng.symmetric(0.03)).clamp(0.85, 1.15) - 1.0) * weight;
        }
        let mut offsets = [0.0; Dof::COUNT];
        for dof in Dof::ALL {
            offsets[dof.index()] = match dof {
                Dof::RootX
                | Dof::RootZ
                | Dof::Yaw
                | Dof::LFootLift
                | Dof::RFootLift
                | Dof::LFootZ
                | Dof::RFootZ => 0.0,
                Dof::LFootX | Dof::RFootX => rng.symmetric(10.0),
                Dof::Koshi => rng.symmetric(4.0),
                Dof::PelvisPitch | Dof::PelvisRoll => rng.symmetric(2.0),
                _ => rng.symmetric(3.0),
            };
        }
        Dancer {
            name,
            seed,
            body: Body::varied(height, &mut Rng::derive(seed, "body")),
            placement: Placement::random(&mut Rng::derive(seed, "placement"), 4.5),
            style: Style {
                tempo,
                timing_jitter: 0.15,
                warp: 0.2,
                amplitude,
                offsets,
                sway: rng.range(0.8, 1.3),
                noise_mm: rng.range(0.5, 1.0),
                occlusions: true,
                take_spread: 0.03,
            },
        }
    }

    /// A student for benchmarks and tests, any seed.
    pub fn random_student(seed: u64) -> Dancer {
        Dancer::from_seed(format!("student {seed:x}"), seed, (seed % 3) as u32)
    }

    /// This dancer's base pose at the origin facing +z.
    pub fn base_pose(&self) -> Pose {
        self.perform(&Pose::base(), &self.style.amplitude)
    }

    /// A designed pose (for a 1.65 m dancer, in the furi's frame) as this dancer makes
    /// it: deviations from the base pose scaled by size and amplitude, the dancer's own
    /// posture added, every freedom kept in its limits.
    pub fn perform(&self, design: &Pose, amplitude: &[f64; 5]) -> Pose {
        let base = Pose::base();
        let scale = self.body.scale();
        let mut out = base;
        for dof in Dof::ALL {
            let size = if dof.is_length() { scale } else { 1.0 };
            let deviation = (design[dof] - base[dof]) * size * amplitude[group_index(dof.group())];
            out[dof] = base[dof] * size + deviation + self.style.offsets[dof.index()];
        }
        out.clamped()
    }

    /// How this dancer dances one furi in one take (`occurrence` counts repeats of the
    /// same furi in the take). Most of the variation is the dancer's own habit, the
    /// rest changes from take to take.
    pub fn performance(&self, furi: &Furi, take: u32, occurrence: usize) -> Performance {
        let style = &self.style;
        let mut habit = Rng::derive(self.seed, &format!("furi {}", furi.name));
        let mut today = Rng::derive(
            self.seed,
            &format!("take {take} furi {} #{occurrence}", furi.name),
        );
        let tempo = style.tempo * (1.0 + today.symmetric(style.take_spread));
        let jitter = |habit: &mut Rng, today: &mut Rng| {
            1.0 + 0.7 * habit.symmetric(style.timing_jitter)
                + 0.3 * today.symmetric(style.timing_jitter)
        };
        let keys = furi
            .keys
            .iter()
            .map(|k| {
                (
                    k.transition * tempo * jitter(&mut habit, &mut today),
                    k.hold * tempo * jitter(&mut habit, &mut today),
                )
            })
            .collect();
        let warp_a = 0.75 * habit.symmetric(style.warp) + 0.25 * today.symmetric(style.warp);
        let warp_b =
            0.5 * (0.75 * habit.symmetric(style.warp) + 0.25 * today.symmetric(style.warp));
        let amplitude = style
            .amplitude
            .map(|a| a * (1.0 + today.symmetric(0.5 * style.take_spread)));
        Performance {
            keys,
            warp: (warp_a, warp_b),
            amplitude,
        }
    }
}

/// One dancing of one furi: the timing of each key, the warp, the amplitude.
#[derive(Clone, Debug, PartialEq)]
pub struct Performance {
    /// (transition, hold) seconds of each key.
    pub keys: Vec<(f64, f64)>,
    /// Coefficients (a, b) of the time warp w(u) = u + a sin(2 pi u)/(2 pi) + b sin(4 pi u)/(4 pi).
    pub warp: (f64, f64),
    pub amplitude: [f64; 5],
}

impl Performance {
    /// The furi exactly as written.
    pub fn exact(furi: &Furi) -> Performance {
        Performance {
            keys: furi.keys.iter().map(|k| (k.transition, k.hold)).collect(),
            warp: (0.0, 0.0),
            amplitude: [1.0; 5],
        }
    }

    pub fn duration(&self) -> f64 {
        self.keys.iter().map(|(t, h)| t + h).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::choreography::stories;

    #[test]
    fn students_differ_and_stay_in_the_briefed_ranges() {
        let students: Vec<Dancer> = (1..=3).map(Dancer::student).collect();
        for s in &students {
            assert!(
                (1550.0..1750.0).contains(&s.body.height),
                "{}",
                s.body.height
            );
            assert!((0.8..=1.25).contains(&s.style.tempo));
            assert!(s.style.amplitude.iter().all(|a| (0.84..=1.16).contains(a)));
            assert!((0.5..=1.0).contains(&s.style.noise_mm));
        }
        assert_ne!(students[0].body, students[1].body);
        let tempos: Vec<f64> = students.iter().map(|s| s.style.tempo).collect();
        assert!(
            tempos.iter().any(|&t| t > 1.05) && tempos.iter().any(|&t| t < 0.95),
            "{tempos:?}"
        );
        let heights: Vec<f64> = students.iter().map(|s| s.body.height).collect();
        let spread = heights.iter().cloned().fold(f64::MIN, f64::max)
            - heights.iter().cloned().fold(f64::MAX, f64::min);
        assert!(spread > 80.0, "{heights:?}");
    }

    #[test]
    fn performances_vary_key_times_within_fifteen_percent() {
        let furi = &stories()[0].furi[1];
        let s = Dancer::student(2);
        let a = s.performance(furi, 1, 0);
        let b = s.performance(furi, 2, 0);
        assert_ne!(a, b, "takes differ");
        for (p, k) in a.keys.iter().zip(&furi.keys) {
            // +-15 % of the key, on top of +-3 % for the take's tempo.
            let ratio = p.0 / (k.transition * s.style.tempo);
            assert!((0.82..=1.19).contains(&ratio), "{ratio}");
        }
        let teacher = Dancer::teacher().performance(furi, 1, 0);
        assert!((teacher.duration() - furi.duration()).abs() < 1e-9);
        assert!(a.warp.0.abs() + a.warp.1.abs() < 0.5);
    }
}
