//! OptiTrack Motive CSV export (Format Version 1.2x).
//!
//! Row 1 holds key,value pairs (frame rates, `Length Units`...); then rows named in
//! their second cell (`Type`, `Name`, `ID`, `Parent`), a row saying `Rotation` or
//! `Position` per column, and `Frame,Time (Seconds),X,Y,Z,...`, all found by content,
//! not by count. Only the position columns of `Marker` type are kept: rigid-body
//! rotations and the model positions of rigid-body and bone markers are skipped.
//! Motive counts frames from 0 and its frame is Y up.

use super::text;
use super::{ReadOptions, unique_labels};
use crate::error::ReadError;
use crate::recording::{Format, LengthUnit, Recording, SourceMeta, UpAxis};
use crate::units::Hz;

/// Whether a file's first line is Motive's key,value row.
pub(crate) fn looks_like_motive(first_line: &str) -> bool {
    split(first_line.trim_start_matches('\u{feff}'))
        .first()
        .is_some_and(|c| c.eq_ignore_ascii_case("Format Version"))
}

/// Cells of one comma-separated line; a quoted cell may hold commas.
fn split(line: &str) -> Vec<String> {
    let mut cells = Vec::new();
    let mut cell = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                cell.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => cells.push(std::mem::take(&mut cell).trim().to_string()),
            _ => cell.push(c),
        }
    }
    cells.push(cell.trim().to_string());
    cells
}

/// The key,value pairs of row 1.
struct Settings(Vec<(String, String)>);

impl Settings {
    fn get(&self, key: &str) -> Option<&str> {
        self.0
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(key))
            .map(|(_, v)| v.as_str())
            .filter(|v| !v.is_empty())
    }
}

/// One kept marker: its label and its X, Y, Z columns.
struct MarkerColumns {
    label: String,
    xyz: [Option<usize>; 3],
}

/// Reads a Motive CSV file.
pub fn read(bytes: &[u8], options: &ReadOptions) -> Result<Recording, ReadError> {
    let text = text::decode(bytes);
    let lines = text::lines(&text);
    let first = lines.first().map(|l| split(l)).unwrap_or_default();
    let settings = Settings(
        first
            .chunks(2)
            .map(|kv| (kv[0].clone(), kv.get(1).cloned().unwrap_or_default()))
            .collect(),
    );
    let header_at = lines
        .iter()
        .position(|l| {
            let c = split(l);
            c.first().is_some_and(|f| f.eq_ignore_ascii_case("Frame"))
                && c.get(1)
                    .is_some_and(|t| t.to_ascii_lowercase().starts_with("time"))
        })
        .ok_or_else(|| ReadError::invalid("no 'Frame,Time (Seconds),X,Y,Z' row"))?;
    let named_row = |name: &str| -> Option<Vec<String>> {
        // The header rows lie between row 1 and the Frame row (none if it is row 1).
        let rows = lines.get(1..header_at).unwrap_or_default();
        rows.iter().map(|l| split(l)).find(|c| {
            c.first().is_some_and(|f| f.is_empty())
                && c.get(1).is_some_and(|n| n.eq_ignore_ascii_case(name))
        })
    };
    let types = named_row("Type")
        .ok_or_else(|| ReadError::invalid("no ',Type,' row before the 'Frame' row"))?;
    let names = named_row("Name")
        .ok_or_else(|| ReadError::invalid("no ',Name,' row before the 'Frame' row"))?;
    // The row just above `Frame` with its first two cells empty says Rotation/Position.
    let kinds: Vec<String> = lines[..header_at]
        .last()
        .map(|l| split(l))
        .filter(|c| c.len() > 2 && c[0].is_empty() && c[1].is_empty())
        .unwrap_or_default();
    let axes = split(lines[header_at]);
    let mut meta = SourceMeta::new(Format::MotiveCsv);
    meta.declared_up = Some(UpAxis::Y);
    meta.producer = Some(match settings.get("Format Version") {
        Some(v) => format!("OptiTrack Motive (CSV format {v})"),
        None => "OptiTrack Motive".into(),
    });
    let (markers, unlabeled) = marker_columns(&types, &names, &kinds, &axes);
    if markers.is_empty() {
        let mut kinds_found: Vec<&str> = types
            .iter()
            .skip(2)
            .map(String::as_str)
            .filter(|t| !t.is_empty())
            .collect();
        kinds_found.dedup();
        return Err(ReadError::invalid(format!(
            "no labelled Marker position columns (column types: {}{})",
            if kinds_found.is_empty() {
                "none".to_string()
            } else {
                kinds_found.join(", ")
            },
            if unlabeled > 0 {
                format!("; {unlabeled} unlabeled markers")
            } else {
                String::new()
            }
        )));
    }
    if unlabeled > 0 {
        meta.warnings
            .push(format!("{unlabeled} unlabeled markers are skipped"));
    }
    if let Some(incomplete) = markers.iter().find(|m| m.xyz.iter().any(Option::is_none)) {
        meta.warnings.push(format!(
            "marker '{}' lacks an X, Y or Z column; it is missing there",
            incomplete.label
        ));
    }
    meta.units = match settings.get("Length Units") {
        Some(u) => LengthUnit::parse(u).unwrap_or_else(|| {
            meta.warnings.push(format!(
                "unknown Length Units '{u}', taken as metres (Motive's own unit)"
            ));
            LengthUnit::M
        }),
        None => {
            meta.warnings
                .push("no Length Units, taken as metres (Motive's own unit)".into());
            LengthUnit::M
        }
    };
    let rate = ["Export Frame Rate", "Capture Frame Rate"]
        .iter()
        .find_map(|k| settings.get(k).and_then(text::number).filter(|r| *r > 0.0))
        .ok_or_else(|| {
            ReadError::syntax(1, "no usable 'Export Frame Rate' or 'Capture Frame Rate'")
        })?;
    let to_mm = meta.units.to_mm();
    let mut positions = Vec::new();
    let mut frames = 0usize;
    for (i, line) in lines.iter().enumerate().skip(header_at + 1) {
        let row = split(line);
        let cells: Vec<&str> = row.iter().map(String::as_str).collect();
        if text::is_blank(&cells) {
            continue;
        }
        let frame = cells.first().and_then(|c| text::number(c)).ok_or_else(|| {
            ReadError::syntax(
                i + 1,
                format!("frame number '{}' is not a number", cells[0]),
            )
        })?;
        if frames == 0 {
            meta.first_frame = frame.round() as i64;
        }
        for m in &markers {
            let mut xyz = [f32::NAN; 3];
            for (v, col) in xyz.iter_mut().zip(m.xyz) {
                if let Some(c) = col {
                    *v = text::coordinate(cells.get(c), i + 1, c + 1, false)?;
                }
            }
            positions.push(text::sample(
                xyz[0],
                xyz[1],
                xyz[2],
                to_mm,
                options.zeros_missing,
            ));
        }
        frames += 1;
    }
    if let Some(n) = settings.get("Total Exported Frames").and_then(text::number)
        && n as usize != frames
    {
        meta.warnings.push(format!(
            "Total Exported Frames is {n} but the file holds {frames} frames; the data is used"
        ));
    }
    let labels = unique_labels(
        markers.into_iter().map(|m| m.label).collect(),
        &mut meta.warnings,
    );
    Recording::new(Hz(rate), labels, positions, meta)
}

/// The labelled markers' position columns, in order of first appearance, and the
/// number of unlabeled markers left out.
fn marker_columns(
    types: &[String],
    names: &[String],
    kinds: &[String],
    axes: &[String],
) -> (Vec<MarkerColumns>, usize) {
    let mut markers: Vec<MarkerColumns> = Vec::new();
    let mut unlabeled: Vec<&str> = Vec::new();
    for (c, axis) in axes.iter().enumerate().skip(2) {
        let is_marker = types
            .get(c)
            .is_some_and(|t| t.eq_ignore_ascii_case("Marker"));
        let is_position = kinds
            .get(c)
            .is_none_or(|k| k.is_empty() || k.eq_ignore_ascii_case("Position"));
        let axis = match axis.to_ascii_uppercase().as_str() {
            "X" => 0,
            "Y" => 1,
            "Z" => 2,
            _ => continue,
        };
        if !is_marker || !is_position {
            continue;
        }
        let name = names.get(c).map(String::as_str).unwrap_or("");
        if name.to_ascii_lowercase().starts_with("unlabeled") {
            if !unlabeled.contains(&name) {
                unlabeled.push(name);
            }
            continue;
        }
        // A marker's three columns are adjacent; a name seen again later is another marker.
        match markers.last_mut() {
            Some(last) if last.label == name && last.xyz[axis].is_none() => {
                last.xyz[axis] = Some(c)
            }
            _ => {
                let mut xyz = [None; 3];
                xyz[axis] = Some(c);
                markers.push(MarkerColumns {
                    label: name.to_string(),
                    xyz,
                });
            }
        }
    }
    (markers, unlabeled.len())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::Frame;
    use glam::Vec3;

    /// A Motive 1.23 export with one rigid body (quaternion, position, mean error),
    /// its rigid-body markers, two labelled markers and an unlabeled one.
    fn sample_file(version: &str, units: &str, parent_row: bool) -> String {
        let parent = if parent_row {
            ",Parent,,,,,,,,,,,,,,,,,,,,,\n"
        } else {
            ""
        };
        format!(
            "\u{feff}Format Version,{version},Take Name,\"Take, 1\",Capture Frame Rate,120.000000,Export Frame Rate,60.000000,\
             Capture Start Time,2024-05-01 10.12.13.000 午前,Total Exported Frames,3,Rotation Type,Quaternion,\
             Length Units,{units},Coordinate Space,Global\n\
             \n\
             ,Type,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,\
             Rigid Body Marker,Rigid Body Marker,Rigid Body Marker,Marker,Marker,Marker,Marker,Marker,Marker,Marker,Marker,Marker\n\
             ,Name,Fan,Fan,Fan,Fan,Fan,Fan,Fan,Fan,Fan:Marker1,Fan:Marker1,Fan:Marker1,\
             Dancer:LFHD,Dancer:LFHD,Dancer:LFHD,Dancer:RFHD,Dancer:RFHD,Dancer:RFHD,Unlabeled 1003,Unlabeled 1003,Unlabeled 1003\n\
             ,ID,1,1,1,1,1,1,1,1,\"1\",\"1\",\"1\",2,2,2,3,3,3,4,4,4\n\
             {parent}\
             ,,Rotation,Rotation,Rotation,Rotation,Position,Position,Position,Mean Marker Error,\
             Position,Position,Position,Position,Position,Position,Position,Position,Position,Position,Position,Position\n\
             Frame,Time (Seconds),X,Y,Z,W,X,Y,Z,,X,Y,Z,X,Y,Z,X,Y,Z,X,Y,Z\n\
             0,0.000000,0.1,0.2,0.3,0.9,9,9,9,0.001,8,8,8,0.1,1.5,0.2,0.3,1.6,0.1,,,\n\
             1,0.016667,0.1,0.2,0.3,0.9,9,9,9,0.001,8,8,8,,,,0.3,1.6,0.1,1,1,1\n\
             2,0.033333,0.1,0.2,0.3,0.9,9,9,9,0.001,8,8,8,0.12,1.5,0.2,0.3,1.6,0.1,,,\n"
        )
    }

    #[test]
    fn keeps_labelled_marker_positions_only_in_millimetres() {
        let text = sample_file("1.23", "Meters", false);
        let rec = read(text.as_bytes(), &ReadOptions::default()).unwrap();
        assert_eq!(rec.labels(), ["Dancer:LFHD", "Dancer:RFHD"]);
        assert_eq!(rec.rate(), Hz(60.0));
        assert_eq!(rec.frame_count(), 3);
        assert_eq!(rec.meta.first_frame, 0);
        assert_eq!(rec.meta.units, LengthUnit::M);
        assert_eq!(rec.meta.declared_up, Some(UpAxis::Y));
        let p = rec.point(Frame(0), 0).unwrap();
        assert!((p - Vec3::new(100.0, 1500.0, 200.0)).length() < 1e-3, "{p}");
        assert_eq!(rec.point(Frame(1), 0), None);
        assert!(
            rec.meta
                .warnings
                .iter()
                .any(|w| w == "1 unlabeled markers are skipped"),
            "{:?}",
            rec.meta.warnings
        );
    }

    #[test]
    fn version_1_25_with_a_parent_row_and_millimetres() {
        let text = sample_file("1.25", "Millimeters", true);
        let rec = read(text.as_bytes(), &ReadOptions::default()).unwrap();
        assert_eq!(rec.labels(), ["Dancer:LFHD", "Dancer:RFHD"]);
        assert_eq!(rec.point(Frame(2), 1), Some(Vec3::new(0.3, 1.6, 0.1)));
        assert_eq!(
            rec.meta.producer.as_deref(),
            Some("OptiTrack Motive (CSV format 1.25)")
        );
    }

    #[test]
    fn a_file_of_rigid_bodies_only_says_so() {
        let text = "Format Version,1.23,Export Frame Rate,100,Length Units,Meters\n\n\
                    ,Type,Rigid Body,Rigid Body,Rigid Body\n,Name,A,A,A\n,ID,1,1,1\n\
                    ,,Position,Position,Position\nFrame,Time (Seconds),X,Y,Z\n0,0,1,2,3\n";
        let err = read(text.as_bytes(), &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert_eq!(
            err,
            "no labelled Marker position columns (column types: Rigid Body)"
        );
    }

    #[test]
    fn quoted_cells_may_hold_commas() {
        assert_eq!(
            split("a,\"b, c\",\"d\"\"e\", f "),
            ["a", "b, c", "d\"e", "f"]
        );
    }
}
