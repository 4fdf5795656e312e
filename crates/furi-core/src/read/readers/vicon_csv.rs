//! Vicon Nexus CSV export: sections (`Devices`, `Joints`, `Model Outputs`,
//! `Segments`, `Trajectories`) separated by blank lines. Only `Trajectories` is
//! read: its name line, its rate line, the `Subject:Label` names each over three
//! columns, `Frame,Sub Frame,X,Y,Z,...`, the units line, then rows until a blank
//! line. Some locales write `;` between cells and `,` as the decimal mark.

use super::text::{self, cells};
use super::{ReadOptions, unique_labels};
use crate::error::ReadError;
use crate::recording::{Format, LengthUnit, Recording, SourceMeta, UpAxis};
use crate::units::Hz;

const SECTIONS: &[&str] = &[
    "Trajectories",
    "Devices",
    "Joints",
    "Model Outputs",
    "Segments",
];

fn first_cell(line: &str) -> &str {
    line.split([',', ';'])
        .next()
        .unwrap_or("")
        .trim()
        .trim_matches('"')
}

/// Whether a file starts with a Nexus section name followed by a rate line.
pub(crate) fn looks_like_vicon(first_line: &str, second_line: &str) -> bool {
    let name = first_cell(first_line);
    SECTIONS.iter().any(|s| s.eq_ignore_ascii_case(name))
        && text::number(&first_cell(second_line).replace(',', ".")).is_some()
}

/// Reads the Trajectories section of a Vicon Nexus CSV file.
pub fn read(bytes: &[u8], options: &ReadOptions) -> Result<Recording, ReadError> {
    let text = text::decode(bytes);
    let lines = text::lines(&text);
    let start = lines
        .iter()
        .position(|l| first_cell(l).eq_ignore_ascii_case("Trajectories"))
        .ok_or_else(|| {
            let found: Vec<&str> = lines
                .iter()
                .map(|l| first_cell(l))
                .filter(|c| SECTIONS.iter().any(|s| s.eq_ignore_ascii_case(c)))
                .collect();
            ReadError::invalid(format!(
                "no Trajectories section (the file has: {})",
                if found.is_empty() {
                    "none".to_string()
                } else {
                    found.join(", ")
                }
            ))
        })?;
    let header_at = (start + 1..lines.len())
        .find(|&i| {
            let c = first_cell(lines[i]);
            c.eq_ignore_ascii_case("Frame")
        })
        .ok_or_else(|| {
            ReadError::invalid("the Trajectories section has no 'Frame,Sub Frame,X,Y,Z' line")
        })?;
    let separator = if lines[header_at].trim_start().starts_with("Frame;")
        || lines[header_at].contains(";Sub Frame")
    {
        ';'
    } else {
        ','
    };
    let decimal_comma = separator == ';';
    let rate_line = start + 1;
    let rate_cell = cells(lines[rate_line], separator)
        .first()
        .map(|c| c.replace(',', "."))
        .unwrap_or_default();
    let rate = text::number(&rate_cell)
        .filter(|r| *r > 0.0)
        .ok_or_else(|| {
            ReadError::syntax(rate_line + 1, format!("'{rate_cell}' is not a frame rate"))
        })?;
    let names = if header_at >= 1 && header_at - 1 > rate_line {
        cells(lines[header_at - 1], separator)
    } else {
        Vec::new()
    };
    let header = cells(lines[header_at], separator);
    let markers = header.len().saturating_sub(2) / 3;
    if markers == 0 {
        return Err(ReadError::syntax(
            header_at + 1,
            "no X,Y,Z columns after 'Frame,Sub Frame'",
        ));
    }
    let mut meta = SourceMeta::new(Format::ViconCsv);
    meta.producer = Some("Vicon Nexus".into());
    meta.declared_up = Some(UpAxis::Z);
    let labels: Vec<String> = (0..markers)
        .map(|m| names.get(2 + 3 * m).copied().unwrap_or("").to_string())
        .collect();
    let labels = unique_labels(labels, &mut meta.warnings);
    // The units line follows the X,Y,Z line unless data does.
    let units_line = lines
        .get(header_at + 1)
        .map(|l| cells(l, separator))
        .unwrap_or_default();
    let has_units =
        units_line.first().is_some_and(|c| c.is_empty()) && !text::is_blank(&units_line);
    let unit_of = |m: usize| units_line.get(2 + 3 * m).and_then(|u| LengthUnit::parse(u));
    let file_unit = if has_units { unit_of(0) } else { None };
    meta.units = file_unit.unwrap_or_else(|| {
        meta.warnings
            .push("no units line in the Trajectories section, taken as millimetres".into());
        LengthUnit::Mm
    });
    let scales: Vec<f32> = (0..markers)
        .map(|m| unit_of(m).unwrap_or(meta.units).to_mm())
        .collect();
    if scales.iter().any(|s| *s != meta.units.to_mm()) {
        meta.warnings
            .push("markers are in different units; each is converted to millimetres".into());
    }
    let data_at = header_at + 1 + usize::from(has_units);
    let mut positions = Vec::new();
    let mut first_frame = None;
    let mut sub_frames = 0usize;
    for (i, line) in lines.iter().enumerate().skip(data_at) {
        let row = cells(line, separator);
        if text::is_blank(&row) {
            break;
        }
        let Some(frame) = row.first().and_then(|c| text::number(c)) else {
            break;
        };
        if row
            .get(1)
            .and_then(|c| text::number(c))
            .is_some_and(|s| s != 0.0)
        {
            sub_frames += 1;
            continue;
        }
        first_frame.get_or_insert(frame.round() as i64);
        for (m, scale) in scales.iter().enumerate() {
            let c = 2 + 3 * m;
            let x = text::coordinate(row.get(c), i + 1, c + 1, decimal_comma)?;
            let y = text::coordinate(row.get(c + 1), i + 1, c + 2, decimal_comma)?;
            let z = text::coordinate(row.get(c + 2), i + 1, c + 3, decimal_comma)?;
            positions.push(text::sample(x, y, z, *scale, options.zeros_missing));
        }
    }
    if sub_frames > 0 {
        meta.warnings.push(format!(
            "{sub_frames} rows with a non-zero Sub Frame are skipped"
        ));
    }
    meta.first_frame = first_frame.unwrap_or(1);
    Recording::new(Hz(rate), labels, positions, meta)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::units::Frame;
    use glam::Vec3;

    #[test]
    fn reads_trajectories_after_other_sections_with_crlf_and_blanks() {
        let text = "Devices\r\n1000\r\n,,Force Plate,,\r\nFrame,Sub Frame,Fx,Fy,Fz\r\n,,N,N,N\r\n1,0,1,2,3\r\n\r\n\
                    Trajectories\r\n100\r\n,,Dancer:LFHD,,,Dancer:RFHD,,,\r\nFrame,Sub Frame,X,Y,Z,X,Y,Z\r\n,,mm,mm,mm,mm,mm,mm\r\n\
                    3,0,1.5,2,3,,,\r\n4,0,4,5,6,7,8,9\r\n\r\nJoints\r\n100\r\n";
        let rec = read(text.as_bytes(), &ReadOptions::default()).unwrap();
        assert_eq!(rec.labels(), ["Dancer:LFHD", "Dancer:RFHD"]);
        assert_eq!(rec.rate(), Hz(100.0));
        assert_eq!(rec.frame_count(), 2);
        assert_eq!(rec.meta.first_frame, 3);
        assert_eq!(rec.meta.declared_up, Some(UpAxis::Z));
        assert_eq!(rec.point(Frame(0), 0), Some(Vec3::new(1.5, 2.0, 3.0)));
        assert_eq!(rec.point(Frame(0), 1), None);
        assert_eq!(rec.point(Frame(1), 1), Some(Vec3::new(7.0, 8.0, 9.0)));
    }

    #[test]
    fn semicolons_with_decimal_commas_and_metres() {
        let text = "Trajectories\n100\n;;S:A;;\nFrame;Sub Frame;X;Y;Z\n;;m;m;m\n1;0;0,5;1,25;2\n2;0;1;1;1\n";
        let rec = read(text.as_bytes(), &ReadOptions::default()).unwrap();
        assert_eq!(rec.meta.units, LengthUnit::M);
        assert_eq!(
            rec.point(Frame(0), 0),
            Some(Vec3::new(500.0, 1250.0, 2000.0))
        );
    }

    #[test]
    fn a_file_without_trajectories_says_what_it_has() {
        let err = read(
            b"Devices\n1000\n,,F,,\nFrame,Sub Frame,Fx,Fy,Fz\n",
            &ReadOptions::default(),
        )
        .unwrap_err()
        .to_string();
        assert_eq!(err, "no Trajectories section (the file has: Devices)");
    }

    #[test]
    fn a_bad_number_names_its_line_and_column() {
        let text = "Trajectories\n100\n,,S:A,,\nFrame,Sub Frame,X,Y,Z\n,,mm,mm,mm\n1,0,1,2,3\n2,0,1,oops,3\n";
        let err = read(text.as_bytes(), &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert_eq!(err, "line 7: column 4: 'oops' is not a number");
    }
}
