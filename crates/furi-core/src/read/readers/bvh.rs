//! BVH (Biovision hierarchy): what inertial suits (Xsens, Perception Neuron,
//! Rokoko) and most dance motion databases give. Read by hand: the format is a small
//! grammar, and the crates that parse it stop at the channels, while furi needs the
//! joints' positions.
//!
//! `HIERARCHY`: a `ROOT` and nested `JOINT`s, each with an `OFFSET`, its `CHANNELS`
//! (any of `Xposition Yposition Zposition Xrotation Yrotation Zrotation`, in any
//! order: the rotation order of each joint is the order of its rotation channels)
//! and `End Site`s; `MOTION`: `Frames:`, `Frame Time:` and one line of channel values
//! per frame. Every joint and end site becomes a marker at its position, by forward
//! kinematics: a joint's rotation is the product of its rotation channels in the
//! order listed (degrees, about the parent's axes rotated so far), its translation
//! its OFFSET, or its position channels where it has them (they replace the offset,
//! as BVH writers mean them). End sites are named `<joint>_end`.
//!
//! **The waist and head triangles.** A skeleton has no markers on the pelvis or the
//! head, so when its joint naming is known (see [`naming`]) the reader adds six
//! virtual markers, moving with the hips and head joints:
//! `waist_back`, `waist_left`, `waist_right` (the method's 19, 20, 21) and
//! `head_left`, `head_right`, `head_centre` (2, 3, 4). With w the distance between
//! the two hip joints at rest, L, U, F the skeleton's left, up and front at rest (L
//! from the right to the left hip joint, U from the hips to the head made square
//! to L, F = L x U), m the midpoint of the hip joints and R the hips joint's
//! rotation at the frame:
//!
//! - `waist_left`  = m + R (+0.69 w L + 0.19 w F + 0.42 w U) (the front of the pelvis,
//!   ASIS),
//! - `waist_right` = m + R (-0.69 w L + 0.19 w F + 0.42 w U),
//! - `waist_back`  = m + R (-0.70 w F + 0.42 w U) (the sacrum, between the PSIS):
//!
//! Bell, Pedersen and Brand's hip-joint-centre regression (1990), turned round: the
//! hip joints lie at 36 % of the ASIS width to each side of the pelvis midline, 14 %
//! behind and 30 % below the ASIS; the pelvis is 64 % of the ASIS width deep. For the
//! head, with c the head joint moved up by half the head's end-site length (w if it
//! has none) and R its rotation: `head_left` = c + R (0.35 w L - 0.35 w F),
//! `head_right` = c + R (-0.35 w L - 0.35 w F), `head_centre` = c: the back pair of a
//! head band and its centre, as the presets of marker sets take them. So the body
//! frames, angles and matching run on a skeleton as on markers.
//!
//! **Units.** BVH states none. The skeleton's height at rest (head end site to the
//! lowest joint) decides: under 5 it is metres, under 500 centimetres, else
//! millimetres; a warning says which was taken.

pub mod naming;

use super::ReadOptions;
use super::unique_labels;
use crate::error::ReadError;
use crate::recording::{Format, LengthUnit, Recording, SourceMeta, UpAxis};
use crate::units::Hz;
use glam::{DMat3, DVec3, Vec3};
use naming::Naming;

/// Whether a file's first line is a BVH's.
pub(crate) fn looks_like_bvh(first_line: &str) -> bool {
    first_line.trim().eq_ignore_ascii_case("HIERARCHY")
}

/// Deepest nesting and most joints a hierarchy may have (real skeletons have tens
/// to a few hundred joints; a damaged file must not recurse without end).
const MAX_DEPTH: usize = 512;
const MAX_JOINTS: usize = 10_000;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Channel {
    Position(usize),
    Rotation(usize),
}

impl Channel {
    fn parse(name: &str) -> Option<Channel> {
        let lower = name.to_ascii_lowercase();
        let axis = match lower.as_bytes().first()? {
            b'x' => 0,
            b'y' => 1,
            b'z' => 2,
            _ => return None,
        };
        match &lower[1..] {
            "position" => Some(Channel::Position(axis)),
            "rotation" => Some(Channel::Rotation(axis)),
            _ => None,
        }
    }
}

#[derive(Debug)]
struct Joint {
    name: String,
    parent: Option<usize>,
    offset: DVec3,
    channels: Vec<Channel>,
    /// Index of its first channel in a motion line.
    first_channel: usize,
    /// An end site's offset (a joint without channels of its own).
    is_end: bool,
}

/// Whitespace-separated words with the line each is on.
struct Words<'a> {
    words: Vec<(&'a str, usize)>,
    at: usize,
}

impl<'a> Words<'a> {
    fn next(&mut self) -> Result<(&'a str, usize), ReadError> {
        let word = self.words.get(self.at).copied().ok_or_else(|| {
            ReadError::invalid("the hierarchy ends before MOTION (a '}' or a joint is missing)")
        })?;
        self.at += 1;
        Ok(word)
    }

    fn expect(&mut self, wanted: &str) -> Result<usize, ReadError> {
        let (word, line) = self.next()?;
        if word.eq_ignore_ascii_case(wanted) {
            Ok(line)
        } else {
            Err(ReadError::syntax(
                line,
                format!("'{word}' where '{wanted}' was expected"),
            ))
        }
    }

    fn number(&mut self) -> Result<f64, ReadError> {
        let (word, line) = self.next()?;
        super::text::number(word)
            .ok_or_else(|| ReadError::syntax(line, format!("'{word}' is not a number")))
    }

    fn offset(&mut self) -> Result<DVec3, ReadError> {
        self.expect("OFFSET")?;
        Ok(DVec3::new(self.number()?, self.number()?, self.number()?))
    }
}

struct Hierarchy {
    joints: Vec<Joint>,
    channels: usize,
}

fn parse_hierarchy(words: &mut Words) -> Result<Hierarchy, ReadError> {
    words.expect("HIERARCHY")?;
    let (root, line) = words.next()?;
    if !root.eq_ignore_ascii_case("ROOT") {
        return Err(ReadError::syntax(
            line,
            format!("'{root}' where 'ROOT' was expected"),
        ));
    }
    let mut hierarchy = Hierarchy {
        joints: Vec::new(),
        channels: 0,
    };
    parse_joint(words, None, 0, &mut hierarchy)?;
    // Some writers put several roots; furi takes the first skeleton only.
    Ok(hierarchy)
}

fn parse_joint(
    words: &mut Words,
    parent: Option<usize>,
    depth: usize,
    h: &mut Hierarchy,
) -> Result<(), ReadError> {
    let (name, line) = words.next()?;
    if depth > MAX_DEPTH || h.joints.len() >= MAX_JOINTS {
        return Err(ReadError::syntax(
            line,
            format!("the hierarchy is deeper than {MAX_DEPTH} or larger than {MAX_JOINTS} joints"),
        ));
    }
    words.expect("{")?;
    let offset = words.offset()?;
    let (word, line) = words.next()?;
    if !word.eq_ignore_ascii_case("CHANNELS") {
        return Err(ReadError::syntax(
            line,
            format!("joint '{name}': '{word}' where 'CHANNELS' was expected"),
        ));
    }
    let count = words.number()?;
    if !(0.0..=6.0).contains(&count) || count.fract() != 0.0 {
        return Err(ReadError::syntax(
            line,
            format!("joint '{name}': {count} channels (0 to 6)"),
        ));
    }
    let mut channels = Vec::with_capacity(count as usize);
    for _ in 0..count as usize {
        let (word, line) = words.next()?;
        let channel = Channel::parse(word).ok_or_else(|| {
            ReadError::syntax(line, format!("joint '{name}': unknown channel '{word}'"))
        })?;
        if channels.contains(&channel) {
            return Err(ReadError::syntax(
                line,
                format!("joint '{name}': channel '{word}' twice"),
            ));
        }
        channels.push(channel);
    }
    let index = h.joints.len();
    h.joints.push(Joint {
        name: name.to_string(),
        parent,
        offset,
        first_channel: h.channels,
        channels,
        is_end: false,
    });
    h.channels += count as usize;
    loop {
        let (word, line) = words.next()?;
        if word == "}" {
            return Ok(());
        }
        if word.eq_ignore_ascii_case("JOINT") {
            parse_joint(words, Some(index), depth + 1, h)?;
        } else if word.eq_ignore_ascii_case("End") {
            words.expect("Site")?;
            words.expect("{")?;
            let offset = words.offset()?;
            words.expect("}")?;
            h.joints.push(Joint {
                name: format!("{}_end", h.joints[index].name),
                parent: Some(index),
                offset,
                channels: Vec::new(),
                first_channel: h.channels,
                is_end: true,
            });
        } else {
            return Err(ReadError::syntax(
                line,
                format!(
                    "joint '{}': '{word}' where 'JOINT', 'End Site' or '}}' was expected",
                    h.joints[index].name
                ),
            ));
        }
    }
}

/// The rotation of one joint at one frame.
fn rotation(joint: &Joint, values: &[f64]) -> DMat3 {
    let mut r = DMat3::IDENTITY;
    for (k, channel) in joint.channels.iter().enumerate() {
        if let Channel::Rotation(axis) = channel {
            let angle = values[joint.first_channel + k].to_radians();
            r *= match axis {
                0 => DMat3::from_rotation_x(angle),
                1 => DMat3::from_rotation_y(angle),
                _ => DMat3::from_rotation_z(angle),
            };
        }
    }
    r
}

/// A joint's translation from its parent at one frame.
fn translation(joint: &Joint, values: &[f64]) -> DVec3 {
    let mut t = joint.offset;
    for (k, channel) in joint.channels.iter().enumerate() {
        if let Channel::Position(axis) = channel {
            t[*axis] = values[joint.first_channel + k];
        }
    }
    t
}

/// Positions and rotations of every joint at one frame (parents come before their
/// children in the file, so one pass suffices).
fn forward_kinematics(
    joints: &[Joint],
    values: &[f64],
    positions: &mut [DVec3],
    rotations: &mut [DMat3],
) {
    for (j, joint) in joints.iter().enumerate() {
        let t = translation(joint, values);
        let r = rotation(joint, values);
        match joint.parent {
            None => {
                positions[j] = t;
                rotations[j] = r;
            }
            Some(p) => {
                positions[j] = positions[p] + rotations[p] * t;
                rotations[j] = rotations[p] * r;
            }
        }
    }
}

/// Where the virtual waist and head markers sit in the hips' and head's frames.
struct Virtual {
    hips: usize,
    l_hip: usize,
    r_hip: usize,
    head: usize,
    /// Offsets from the hip joints' midpoint (in the hips' rest frame) and from the
    /// head joint (in the head's rest frame).
    waist: [DVec3; 3],
    head_offsets: [DVec3; 3],
}

const VIRTUAL_LABELS: [&str; 6] = [
    "waist_back",
    "waist_left",
    "waist_right",
    "head_left",
    "head_right",
    "head_centre",
];

fn find_joint(joints: &[Joint], name: &str) -> Option<usize> {
    joints
        .iter()
        .position(|j| !j.is_end && super::strip_subject_prefix(&j.name).eq_ignore_ascii_case(name))
}

fn virtual_markers(joints: &[Joint], naming: &Naming, rest: &[DVec3]) -> Result<Virtual, String> {
    let find = |name: &str| find_joint(joints, name).ok_or_else(|| format!("no joint '{name}'"));
    let (hips, l_hip, r_hip, head) = (
        find(naming.hips)?,
        find(naming.l_hip)?,
        find(naming.r_hip)?,
        find(naming.head)?,
    );
    let across = rest[l_hip] - rest[r_hip];
    let w = across.length();
    let up = rest[head] - rest[hips];
    let left = across.normalize_or_zero();
    let up = (up - up.dot(left) * left).normalize_or_zero();
    if w < 1e-9 || up == DVec3::ZERO || left == DVec3::ZERO {
        return Err("the hip joints coincide, or the head is level with them, at rest".into());
    }
    let front = left.cross(up);
    let head_length = joints
        .iter()
        .position(|j| j.is_end && j.parent == Some(head))
        .map_or(w, |e| joints[e].offset.length());
    let centre = 0.5 * head_length * up;
    Ok(Virtual {
        hips,
        l_hip,
        r_hip,
        head,
        waist: [
            w * (-0.70 * front + 0.42 * up),
            w * (0.69 * left + 0.19 * front + 0.42 * up),
            w * (-0.69 * left + 0.19 * front + 0.42 * up),
        ],
        head_offsets: [
            centre + w * (0.35 * left - 0.35 * front),
            centre + w * (-0.35 * left - 0.35 * front),
            centre,
        ],
    })
}

impl Virtual {
    fn place(&self, positions: &[DVec3], rotations: &[DMat3]) -> [DVec3; 6] {
        let mid = 0.5 * (positions[self.l_hip] + positions[self.r_hip]);
        let (rh, rd) = (rotations[self.hips], rotations[self.head]);
        let head = positions[self.head];
        [
            mid + rh * self.waist[0],
            mid + rh * self.waist[1],
            mid + rh * self.waist[2],
            head + rd * self.head_offsets[0],
            head + rd * self.head_offsets[1],
            head + rd * self.head_offsets[2],
        ]
    }
}

/// The unit the skeleton's rest height points to (see the module comment).
fn unit_from_height(height: f64) -> LengthUnit {
    if height < 5.0 {
        LengthUnit::M
    } else if height < 500.0 {
        LengthUnit::Cm
    } else {
        LengthUnit::Mm
    }
}

/// Reads a BVH file.
pub fn read(bytes: &[u8], _options: &ReadOptions) -> Result<Recording, ReadError> {
    let text = super::text::decode(bytes);
    let lines = super::text::lines(&text);
    let motion_at = lines
        .iter()
        .position(|l| l.trim().eq_ignore_ascii_case("MOTION"))
        .ok_or_else(|| ReadError::invalid("no MOTION line after the hierarchy"))?;
    let mut words = Words {
        words: lines[..motion_at]
            .iter()
            .enumerate()
            .flat_map(|(i, l)| l.split_whitespace().map(move |w| (w, i + 1)))
            .collect(),
        at: 0,
    };
    let hierarchy = parse_hierarchy(&mut words)?;
    let joints = &hierarchy.joints;
    let (frames_claimed, frame_time, data_at) = motion_header(&lines, motion_at)?;
    let mut meta = SourceMeta::new(Format::Bvh);
    meta.declared_up = Some(UpAxis::Y);
    meta.first_frame = 0;

    // The rest pose: every channel zero, except position channels, which then hold
    // the offsets' place; the root is put at the origin.
    let zeros = vec![0.0; hierarchy.channels];
    let mut rest = vec![DVec3::ZERO; joints.len()];
    let mut rest_rot = vec![DMat3::IDENTITY; joints.len()];
    let rest_joints: Vec<Joint> = joints
        .iter()
        .map(|j| Joint {
            name: String::new(),
            parent: j.parent,
            offset: if j.parent.is_none() {
                DVec3::ZERO
            } else {
                j.offset
            },
            channels: j
                .channels
                .iter()
                .filter(|c| matches!(c, Channel::Rotation(_)))
                .copied()
                .collect(),
            first_channel: 0,
            is_end: j.is_end,
        })
        .collect();
    forward_kinematics(&rest_joints, &zeros, &mut rest, &mut rest_rot);
    let height = rest.iter().map(|p| p.y).fold(f64::MIN, f64::max)
        - rest.iter().map(|p| p.y).fold(f64::MAX, f64::min);
    meta.units = unit_from_height(height);
    meta.warnings.push(format!(
        "BVH states no unit: the skeleton's height at rest, {height:.1}, is taken as {}",
        meta.units.name()
    ));
    let to_mm = f64::from(meta.units.to_mm());

    let naming = naming::detect(joints.iter().filter(|j| !j.is_end).map(|j| j.name.as_str()));
    let virtuals = match naming {
        Some(naming) => match virtual_markers(joints, &naming, &rest) {
            Ok(v) => Some(v),
            Err(why) => {
                meta.warnings.push(format!(
                    "no waist or head triangle from the {} joints: {why}",
                    naming.name
                ));
                None
            }
        },
        None => {
            meta.warnings.push(
                "joint naming not one furi knows (CMU/MotionBuilder, Xsens, Perception Neuron, Rokoko): no waist or head triangle; map the roles with --markers FILE".into(),
            );
            None
        }
    };
    let mut labels: Vec<String> = joints.iter().map(|j| j.name.clone()).collect();
    if virtuals.is_some() {
        labels.extend(VIRTUAL_LABELS.iter().map(|l| l.to_string()));
    }
    let labels = unique_labels(labels, &mut meta.warnings);
    let markers = labels.len();

    let data = &lines[data_at..];
    let data_bytes: usize = data.iter().map(|l| l.len() + 1).sum();
    let mut positions: Vec<Vec3> =
        Vec::with_capacity(data.len().saturating_mul(markers).min(data_bytes / 2));
    let mut values = Vec::with_capacity(hierarchy.channels);
    let mut joint_positions = vec![DVec3::ZERO; joints.len()];
    let mut joint_rotations = vec![DMat3::IDENTITY; joints.len()];
    let mut frames = 0usize;
    for (i, line) in data.iter().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let line_no = data_at + i + 1;
        values.clear();
        for word in line.split_whitespace() {
            let v = super::text::number(word)
                .ok_or_else(|| ReadError::syntax(line_no, format!("'{word}' is not a number")))?;
            values.push(v);
        }
        if values.len() != hierarchy.channels {
            return Err(ReadError::syntax(
                line_no,
                format!(
                    "{} values, the hierarchy has {} channels",
                    values.len(),
                    hierarchy.channels
                ),
            ));
        }
        forward_kinematics(joints, &values, &mut joint_positions, &mut joint_rotations);
        positions.extend(joint_positions.iter().map(|p| (*p * to_mm).as_vec3()));
        if let Some(v) = &virtuals {
            let placed = v.place(&joint_positions, &joint_rotations);
            positions.extend(placed.iter().map(|p| (*p * to_mm).as_vec3()));
        }
        frames += 1;
    }
    if let Some(n) = frames_claimed
        && n != frames
    {
        meta.warnings.push(format!(
            "header Frames is {n} but the file holds {frames} frames; the data is used"
        ));
    }
    meta.facts = vec![
        (
            "joints".into(),
            joints.iter().filter(|j| !j.is_end).count().to_string(),
        ),
        (
            "end_sites".into(),
            joints.iter().filter(|j| j.is_end).count().to_string(),
        ),
        ("channels".into(), hierarchy.channels.to_string()),
        ("frame_time_s".into(), frame_time.text.clone()),
        (
            "joint_naming".into(),
            naming.map_or("not recognised".into(), |n| n.name.to_string()),
        ),
        ("rotation_orders".into(), rotation_orders(joints)),
    ];
    Recording::new(frame_time.rate, labels, positions, meta)
}

/// The rotation orders the joints use, and how many use each (`ZXY 24, XYZ 1`).
fn rotation_orders(joints: &[Joint]) -> String {
    let mut counts: Vec<(String, usize)> = Vec::new();
    for joint in joints.iter().filter(|j| !j.is_end) {
        let order: String = joint
            .channels
            .iter()
            .filter_map(|c| match c {
                Channel::Rotation(axis) => Some(['X', 'Y', 'Z'][*axis]),
                Channel::Position(_) => None,
            })
            .collect();
        if order.is_empty() {
            continue;
        }
        match counts.iter_mut().find(|(o, _)| *o == order) {
            Some((_, n)) => *n += 1,
            None => counts.push((order, 1)),
        }
    }
    let parts: Vec<String> = counts.iter().map(|(o, n)| format!("{o} {n}")).collect();
    parts.join(", ")
}

struct FrameTime {
    rate: Hz,
    text: String,
}

/// `Frames:` and `Frame Time:` after MOTION; the index of the first data line.
fn motion_header(
    lines: &[&str],
    motion_at: usize,
) -> Result<(Option<usize>, FrameTime, usize), ReadError> {
    let mut frames = None;
    let mut frame_time = None;
    let mut at = motion_at + 1;
    while let Some(line) = lines.get(at) {
        let trimmed = line.trim();
        if trimmed.is_empty() {
            at += 1;
            continue;
        }
        let Some((key, value)) = trimmed.split_once(':') else {
            break;
        };
        let value = value.trim();
        match key.trim().to_ascii_lowercase().as_str() {
            "frames" => {
                frames = super::text::number(value)
                    .filter(|v| *v >= 0.0)
                    .map(|v| v as usize);
            }
            "frame time" => {
                let seconds = super::text::number(value)
                    .filter(|v| *v > 0.0)
                    .ok_or_else(|| {
                        ReadError::syntax(
                            at + 1,
                            format!("Frame Time '{value}' is not a positive number of seconds"),
                        )
                    })?;
                frame_time = Some(FrameTime {
                    rate: Hz(rate_of(seconds, value)),
                    text: value.to_string(),
                });
            }
            _ => break,
        }
        at += 1;
    }
    let frame_time =
        frame_time.ok_or_else(|| ReadError::invalid("no 'Frame Time:' line after MOTION"))?;
    Ok((frames, frame_time, at))
}

/// The rate from a frame time printed with a few decimals: 0.008333 s is 120 Hz,
/// where the printing alone explains the difference.
fn rate_of(seconds: f64, printed: &str) -> f64 {
    let decimals = printed.split_once('.').map_or(0, |(_, d)| d.len()) as i32;
    let resolution = 0.5 * 10f64.powi(-decimals);
    let rate = 1.0 / seconds;
    let nearest = rate.round();
    if (rate - nearest).abs() <= rate * resolution / seconds + 1e-9 {
        nearest
    } else {
        rate
    }
}

/// Writes a recording's markers as a BVH skeleton without rotations: one root
/// (`furi`, at the origin) and every marker a joint under it with its position
/// channels, so that forward kinematics gives back each marker's position. For
/// round trips in the tests; the writers `furi convert` offers are CSV, TRC and C3D.
pub fn write_point_cloud(
    recording: &Recording,
    out: &mut impl std::io::Write,
) -> std::io::Result<()> {
    use std::fmt::Write as _;
    // The first frame as the rest pose, so that the skeleton's height tells the unit.
    let mut text = String::from("HIERARCHY\nROOT furi\n{\n\tOFFSET 0 0 0\n\tCHANNELS 0\n");
    for (label, p) in recording
        .labels()
        .iter()
        .zip(recording.frame_points(crate::units::Frame(0)))
    {
        let p = if p.is_finite() { *p / 10.0 } else { Vec3::ZERO };
        let _ = writeln!(
            text,
            "\tJOINT {label}\n\t{{\n\t\tOFFSET {} {} {}\n\t\tCHANNELS 3 Xposition Yposition Zposition\n\t}}",
            p.x, p.y, p.z
        );
    }
    text.push_str("}\nMOTION\n");
    let _ = writeln!(text, "Frames: {}", recording.frame_count());
    let _ = writeln!(text, "Frame Time: {:.9}", 1.0 / recording.rate().0);
    out.write_all(text.as_bytes())?;
    for f in 0..recording.frame_count() {
        text.clear();
        for (k, p) in recording
            .frame_points(crate::units::Frame(f))
            .iter()
            .enumerate()
        {
            let sep = if k == 0 { "" } else { " " };
            let p = if p.is_finite() { *p } else { Vec3::ZERO };
            let _ = write!(text, "{sep}{} {} {}", p.x / 10.0, p.y / 10.0, p.z / 10.0);
        }
        text.push('\n');
        out.write_all(text.as_bytes())?;
    }
    Ok(())
}
