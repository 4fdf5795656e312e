//! Marker sets: which label (or mean of labels) plays each role of the method.
//!
//! The method names markers by the paper's numbers (METHOD.md); a marker set maps
//! each of those roles to the labels of a real recording, so that standard sets such
//! as Vicon Plug-in Gait can fill the same roles with virtual markers.

pub mod presets;

use crate::error::AnalysisError;
use crate::recording::Recording;
use crate::units::{Frame, Hz};
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A point of the method's body model, by the paper's marker number.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Role {
    HeadLeft,
    HeadRight,
    HeadTop,
    Chest,
    LShoulder,
    LElbow,
    LHand,
    RShoulder,
    RElbow,
    RHand,
    ShoulderRef,
    WaistBack,
    WaistLeft,
    WaistRight,
    LKnee,
    RKnee,
    LFoot,
    RFoot,
    Fan,
}

impl Role {
    pub const COUNT: usize = 19;

    pub const ALL: [Role; Role::COUNT] = [
        Role::HeadLeft,
        Role::HeadRight,
        Role::HeadTop,
        Role::Chest,
        Role::LShoulder,
        Role::LElbow,
        Role::LHand,
        Role::RShoulder,
        Role::RElbow,
        Role::RHand,
        Role::ShoulderRef,
        Role::WaistBack,
        Role::WaistLeft,
        Role::WaistRight,
        Role::LKnee,
        Role::RKnee,
        Role::LFoot,
        Role::RFoot,
        Role::Fan,
    ];

    pub fn index(self) -> usize {
        self as usize
    }

    /// The paper's marker number for this role.
    pub fn paper_number(self) -> u8 {
        match self {
            Role::HeadLeft => 2,
            Role::HeadRight => 3,
            Role::HeadTop => 4,
            Role::Chest => 6,
            Role::LShoulder => 8,
            Role::LElbow => 9,
            Role::LHand => 10,
            Role::RShoulder => 12,
            Role::RElbow => 14,
            Role::RHand => 15,
            Role::ShoulderRef => 18,
            Role::WaistBack => 19,
            Role::WaistLeft => 20,
            Role::WaistRight => 21,
            Role::LKnee => 24,
            Role::RKnee => 25,
            Role::LFoot => 26,
            Role::RFoot => 27,
            Role::Fan => 32,
        }
    }

    /// The role's name in marker-set files.
    pub fn key(self) -> &'static str {
        match self {
            Role::HeadLeft => "head_left",
            Role::HeadRight => "head_right",
            Role::HeadTop => "head_top",
            Role::Chest => "chest",
            Role::LShoulder => "l_shoulder",
            Role::LElbow => "l_elbow",
            Role::LHand => "l_hand",
            Role::RShoulder => "r_shoulder",
            Role::RElbow => "r_elbow",
            Role::RHand => "r_hand",
            Role::ShoulderRef => "shoulder_ref",
            Role::WaistBack => "waist_back",
            Role::WaistLeft => "waist_left",
            Role::WaistRight => "waist_right",
            Role::LKnee => "l_knee",
            Role::RKnee => "r_knee",
            Role::LFoot => "l_foot",
            Role::RFoot => "r_foot",
            Role::Fan => "fan",
        }
    }

    pub(crate) fn from_key(key: &str) -> Option<Role> {
        Role::ALL.into_iter().find(|r| r.key() == key)
    }

    /// Roles the analysis can do without (the fan is not held in every dance).
    pub(crate) fn is_optional(self) -> bool {
        matches!(self, Role::Fan)
    }
}

/// Where a role's position comes from.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(untagged)]
pub enum MarkerSource {
    /// One marker label.
    Label(String),
    /// The mean of several labels (a virtual marker); missing where any is missing.
    Mean(Vec<String>),
}

/// By hand rather than `untagged`, so that a wrong value says what was expected.
impl<'de> Deserialize<'de> for MarkerSource {
    fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct Visitor;
        impl<'de> serde::de::Visitor<'de> for Visitor {
            type Value = MarkerSource;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a marker label (\"LASI\") or a list of labels ([\"LPSI\", \"RPSI\"])")
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<MarkerSource, E> {
                Ok(MarkerSource::Label(v.to_string()))
            }
            fn visit_seq<A: serde::de::SeqAccess<'de>>(
                self,
                mut seq: A,
            ) -> Result<MarkerSource, A::Error> {
                let mut labels = Vec::new();
                while let Some(label) = seq.next_element::<String>()? {
                    labels.push(label);
                }
                Ok(MarkerSource::Mean(labels))
            }
        }
        deserializer.deserialize_any(Visitor)
    }
}

impl MarkerSource {
    fn labels(&self) -> Vec<&str> {
        match self {
            MarkerSource::Label(l) => vec![l.as_str()],
            MarkerSource::Mean(ls) => ls.iter().map(String::as_str).collect(),
        }
    }
}

/// A mapping of the method's roles to labels.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MarkerSet {
    pub name: String,
    sources: BTreeMap<Role, MarkerSource>,
}

/// The marker-set file format (also the `[markers]` table of `furi.toml`).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MarkerSetFile {
    /// A preset to start from; `roles` then overrides single roles.
    pub preset: Option<String>,
    #[serde(default)]
    pub roles: BTreeMap<String, MarkerSource>,
}

impl MarkerSet {
    pub fn new(
        name: impl Into<String>,
        sources: impl IntoIterator<Item = (Role, MarkerSource)>,
    ) -> Self {
        MarkerSet {
            name: name.into(),
            sources: sources.into_iter().collect(),
        }
    }

    /// The paper's own numbering: role N is label "N" (left hand 10).
    pub fn paper32() -> Self {
        MarkerSet::new(
            "paper32",
            Role::ALL
                .into_iter()
                .map(|r| (r, MarkerSource::Label(r.paper_number().to_string()))),
        )
    }

    pub fn source(&self, role: Role) -> Option<&MarkerSource> {
        self.sources.get(&role)
    }

    pub fn set(&mut self, role: Role, source: MarkerSource) {
        self.sources.insert(role, source);
    }

    /// Builds a marker set from a parsed marker-set file.
    pub fn from_file(file: &MarkerSetFile) -> Result<Self, String> {
        let mut set = match &file.preset {
            Some(name) => presets::by_name(name)?,
            None => MarkerSet::new("custom", []),
        };
        for (key, source) in &file.roles {
            let role = Role::from_key(key).ok_or_else(|| {
                let known: Vec<_> = Role::ALL.iter().map(|r| r.key()).collect();
                format!("unknown role '{key}' (roles: {})", known.join(", "))
            })?;
            if source.labels().is_empty() {
                return Err(format!("role '{key}' has an empty list of labels"));
            }
            set.set(role, source.clone());
        }
        if file.preset.is_some() && !file.roles.is_empty() {
            set.name = format!("{} (customised)", set.name);
        } else if file.preset.is_none() {
            set.name = "custom".into();
        }
        Ok(set)
    }

    /// Parses a marker-set TOML text.
    pub fn from_toml(text: &str) -> Result<Self, String> {
        let file: MarkerSetFile =
            toml::from_str(text).map_err(|e| crate::error::toml_message(text, &e))?;
        MarkerSet::from_file(&file)
    }

    /// Finds, for every role, the recording's markers that make it.
    pub fn resolve(&self, labels: &[String]) -> Result<ResolvedMarkerSet, AnalysisError> {
        let mut indices: [Vec<usize>; Role::COUNT] = Default::default();
        let mut unfilled = Vec::new();
        for role in Role::ALL {
            let Some(source) = self.sources.get(&role) else {
                if !role.is_optional() {
                    unfilled.push((role, None));
                }
                continue;
            };
            let found: Vec<Option<usize>> = source
                .labels()
                .iter()
                .map(|l| find_label(labels, l))
                .collect();
            if found.iter().all(Option::is_some) {
                indices[role.index()] = found.into_iter().flatten().collect();
            } else if !role.is_optional() {
                let absent: Vec<&str> = source
                    .labels()
                    .into_iter()
                    .zip(&found)
                    .filter(|(_, f)| f.is_none())
                    .map(|(l, _)| l)
                    .collect();
                unfilled.push((role, Some(absent)));
            }
        }
        if unfilled.is_empty() {
            return Ok(ResolvedMarkerSet {
                name: self.name.clone(),
                indices,
            });
        }
        let mut text = format!(
            "'{}' does not fit this file: {}",
            self.name,
            describe_unfilled(&unfilled)
        );
        if self.coverage(labels).0 == 0 {
            text.push_str("; none is in the file (map the roles with --markers FILE)");
        }
        Err(AnalysisError::MarkerSet(text))
    }

    /// How many of the set's labels a recording has (for choosing a preset).
    pub(crate) fn coverage(&self, labels: &[String]) -> (usize, usize) {
        let mut found = 0;
        let mut total = 0;
        for source in self.sources.values() {
            for label in source.labels() {
                total += 1;
                if find_label(labels, label).is_some() {
                    found += 1;
                }
            }
        }
        (found, total)
    }
}

/// Up to this many unfilled roles are told one by one (`r_hand needs RWRA, RWRB`).
const ROLES_TOLD_ONE_BY_ONE: usize = 4;

/// Labels a summary names before it only counts the rest.
const LABELS_NAMED: usize = 8;

/// What the unfilled roles lack, in one short line: role by role when they are few,
/// else the missing labels (the first [`LABELS_NAMED`], then a count) and how many
/// roles they leave empty.
fn describe_unfilled(unfilled: &[(Role, Option<Vec<&str>>)]) -> String {
    if unfilled.len() <= ROLES_TOLD_ONE_BY_ONE {
        let parts: Vec<String> = unfilled
            .iter()
            .map(|(role, absent)| match absent {
                Some(labels) => format!("{} needs {}", role.key(), labels.join(", ")),
                None => format!("{} (not mapped)", role.key()),
            })
            .collect();
        return parts.join("; ");
    }
    let mut labels: Vec<&str> = Vec::new();
    for label in unfilled.iter().filter_map(|(_, a)| a.as_ref()).flatten() {
        if !labels.iter().any(|l| l.eq_ignore_ascii_case(label)) {
            labels.push(label);
        }
    }
    let required = Role::ALL.iter().filter(|r| !r.is_optional()).count();
    let mut parts = Vec::new();
    if !labels.is_empty() {
        let shown = labels.len().min(LABELS_NAMED);
        let more = match labels.len() - shown {
            0 => String::new(),
            n => format!(" and {n} more"),
        };
        parts.push(format!(
            "{} of its labels missing: {}{more}",
            labels.len(),
            labels[..shown].join(", ")
        ));
    }
    let unmapped: Vec<&str> = unfilled
        .iter()
        .filter(|(_, a)| a.is_none())
        .map(|(r, _)| r.key())
        .collect();
    if !unmapped.is_empty() {
        parts.push(format!("roles not mapped: {}", unmapped.join(", ")));
    }
    format!(
        "{} ({} of {required} roles left empty)",
        parts.join("; "),
        unfilled.len()
    )
}

/// A label matches exactly, or after dropping a `Subject:` prefix, ignoring case.
fn find_label(labels: &[String], wanted: &str) -> Option<usize> {
    labels.iter().position(|l| l == wanted).or_else(|| {
        labels.iter().position(|l| {
            let bare = l.rsplit(':').next().unwrap_or(l).trim();
            bare.eq_ignore_ascii_case(wanted)
        })
    })
}

/// A marker set bound to one recording's marker indices.
#[derive(Clone, Debug)]
pub struct ResolvedMarkerSet {
    pub name: String,
    indices: [Vec<usize>; Role::COUNT],
}

impl ResolvedMarkerSet {
    pub fn has(&self, role: Role) -> bool {
        !self.indices[role.index()].is_empty()
    }

    /// The markers (indices into the recording) whose mean plays `role`.
    pub fn markers_of(&self, role: Role) -> &[usize] {
        &self.indices[role.index()]
    }

    /// The role positions of a whole recording.
    pub fn extract(&self, recording: &Recording) -> RoleTrajectories {
        self.extract_frames(recording, 0..recording.frame_count())
    }

    /// The role positions of the frames in `range` of a recording (frames are
    /// independent: on every core).
    pub fn extract_frames(
        &self,
        recording: &Recording,
        range: std::ops::Range<usize>,
    ) -> RoleTrajectories {
        use rayon::prelude::*;
        let range =
            range.start.min(recording.frame_count())..range.end.min(recording.frame_count());
        let points = range
            .into_par_iter()
            .map(|f| self.roles_at(recording.frame_points(Frame(f))))
            .collect();
        RoleTrajectories {
            rate: recording.rate(),
            points,
        }
    }

    fn roles_at(&self, markers: &[Vec3]) -> [Vec3; Role::COUNT] {
        let mut row = [Vec3::NAN; Role::COUNT];
        for (slot, idx) in row.iter_mut().zip(&self.indices) {
            if !idx.is_empty() {
                let sum: Vec3 = idx.iter().map(|&i| markers[i]).sum();
                *slot = sum / idx.len() as f32;
            }
        }
        row
    }
}

/// The position of every role at every frame in device coordinates (y up, mm),
/// NaN where missing.
#[derive(Clone, Debug, PartialEq)]
pub struct RoleTrajectories {
    pub rate: Hz,
    pub points: Vec<[Vec3; Role::COUNT]>,
}

impl RoleTrajectories {
    pub fn frame_count(&self) -> usize {
        self.points.len()
    }

    pub fn at(&self, frame: Frame, role: Role) -> Vec3 {
        self.points[frame.0][role.index()]
    }

    /// Whether the role has any sample at all.
    pub fn has(&self, role: Role) -> bool {
        self.points.iter().any(|p| p[role.index()].is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn labels(names: &[&str]) -> Vec<String> {
        names.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn paper32_resolves_numbered_labels_with_subject_prefix() {
        let names: Vec<String> = (1..=32).map(|n| format!("Dancer:{n}")).collect();
        let resolved = MarkerSet::paper32().resolve(&names).unwrap();
        assert!(resolved.has(Role::Fan));
        assert!(resolved.has(Role::WaistBack));
    }

    #[test]
    fn missing_labels_are_named() {
        // All but 21 and the fan's 32.
        let names: Vec<String> = (1..=31)
            .filter(|n| *n != 21)
            .map(|n| n.to_string())
            .collect();
        let err = MarkerSet::paper32()
            .resolve(&names)
            .unwrap_err()
            .to_string();
        assert!(err.contains("waist_right needs 21"), "{err}");
        assert!(!err.contains("fan"), "the fan is optional: {err}");
    }

    #[test]
    fn many_missing_labels_are_summarised_in_one_short_line() {
        let err = MarkerSet::paper32()
            .resolve(&labels(&["a", "b", "c"]))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("18 of its labels missing: 2, 3, 4, 6, 8, 9, 10, 12 and 10 more (18 of 18 roles left empty)"),
            "{err}"
        );
        assert!(
            err.contains("none is in the file (map the roles with --markers FILE)"),
            "{err}"
        );
        assert!(err.len() < 250, "{} chars: {err}", err.len());
        // A custom set with unmapped roles says so; shared labels are named once.
        let mut set = MarkerSet::new("custom", []);
        for role in [Role::WaistBack, Role::WaistLeft, Role::WaistRight] {
            set.set(role, MarkerSource::Mean(labels(&["P1", "P2"])));
        }
        let err = set.resolve(&labels(&["a"])).unwrap_err().to_string();
        assert!(err.contains("2 of its labels missing: P1, P2;"), "{err}");
        assert!(
            err.contains("roles not mapped: head_left, head_right"),
            "{err}"
        );
        assert!(err.contains("(18 of 18 roles left empty)"), "{err}");
    }

    #[test]
    fn toml_maps_roles_to_virtual_markers() {
        let set = MarkerSet::from_toml(
            r#"
            preset = "paper32"
            [roles]
            waist_back = ["LPSI", "RPSI"]
            "#,
        )
        .unwrap();
        assert_eq!(
            set.source(Role::WaistBack),
            Some(&MarkerSource::Mean(labels(&["LPSI", "RPSI"])))
        );
        assert_eq!(
            set.source(Role::WaistLeft),
            Some(&MarkerSource::Label("20".into()))
        );
        assert!(
            MarkerSet::from_toml("[roles]\nelbow = \"X\"")
                .unwrap_err()
                .contains("unknown role 'elbow'")
        );
    }

    #[test]
    fn virtual_marker_is_the_mean() {
        use crate::recording::{Format, SourceMeta};
        let set = MarkerSet::new(
            "t",
            [(Role::WaistBack, MarkerSource::Mean(labels(&["a", "b"])))],
        );
        let rec = Recording::new(
            Hz(10.0),
            labels(&["a", "b"]),
            vec![Vec3::ZERO, Vec3::new(2.0, 4.0, 6.0)],
            SourceMeta::new(Format::NativeCsv),
        )
        .unwrap();
        let mut full = set.clone();
        for role in Role::ALL {
            if role != Role::WaistBack {
                full.set(role, MarkerSource::Label("a".into()));
            }
        }
        let traj = full.resolve(rec.labels()).unwrap().extract(&rec);
        assert_eq!(traj.at(Frame(0), Role::WaistBack), Vec3::new(1.0, 2.0, 3.0));
    }
}
