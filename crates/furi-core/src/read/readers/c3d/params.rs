//! The C3D parameter section: groups and parameters, each found from the previous
//! one's offset. Every offset and size is checked against the file.

use super::processor::Processor;
use crate::error::ReadError;

/// The type of a parameter's elements.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    Char,
    Byte,
    Int16,
    Float,
}

impl Kind {
    fn from_code(code: i8) -> Option<Kind> {
        match code {
            -1 => Some(Kind::Char),
            1 => Some(Kind::Byte),
            2 => Some(Kind::Int16),
            4 => Some(Kind::Float),
            _ => None,
        }
    }

    fn size(self) -> usize {
        match self {
            Kind::Char | Kind::Byte => 1,
            Kind::Int16 => 2,
            Kind::Float => 4,
        }
    }
}

#[derive(Clone, Debug)]
pub(super) struct Parameter<'a> {
    /// Upper case, as C3D names are compared without case.
    pub group: String,
    pub name: String,
    pub kind: Kind,
    pub dims: Vec<usize>,
    pub data: &'a [u8],
}

/// All parameters of a file.
#[derive(Debug)]
pub(super) struct Parameters<'a> {
    pub processor: Processor,
    list: Vec<Parameter<'a>>,
    pub warnings: Vec<String>,
}

/// A checked slice of the file, or an error that says what it would have held.
fn slice(
    file: &[u8],
    at: usize,
    len: usize,
    what: impl FnOnce() -> String,
) -> Result<&[u8], ReadError> {
    at.checked_add(len)
        .and_then(|end| file.get(at..end))
        .ok_or_else(|| {
            ReadError::Truncated(format!(
                "{} (byte {at}, {len} bytes) is past the end of the file ({} bytes)",
                what(),
                file.len()
            ))
        })
}

fn name_of(bytes: &[u8]) -> String {
    printable(
        String::from_utf8_lossy(bytes)
            .trim_matches(|c: char| c == '\0' || c.is_whitespace())
            .to_ascii_uppercase(),
    )
}

/// Text from the file with control characters shown as '?': a damaged section's
/// "names" are bytes of anything, and an error must stay on one line.
fn printable(text: String) -> String {
    if text.chars().any(char::is_control) {
        text.chars()
            .map(|c| if c.is_control() { '?' } else { c })
            .collect()
    } else {
        text
    }
}

impl<'a> Parameters<'a> {
    /// Reads the parameter section that starts at 1-based `block`.
    pub(super) fn parse(file: &'a [u8], block: usize) -> Result<Parameters<'a>, ReadError> {
        if block < 2 {
            return Err(ReadError::invalid(format!(
                "the header puts the parameter section at block {block}, inside the header"
            )));
        }
        let base = (block - 1) * 512;
        let head = slice(file, base, 4, || {
            format!("the parameter section (block {block})")
        })?;
        let processor = Processor::from_code(head[3]).ok_or_else(|| {
            ReadError::invalid(format!(
                "unknown processor type {} in the parameter section (84 Intel, 85 DEC, 86 MIPS)",
                head[3]
            ))
        })?;
        let mut warnings = Vec::new();
        let mut groups: Vec<(u8, String)> = Vec::new();
        let mut raw: Vec<(u8, Parameter<'a>)> = Vec::new();
        let mut pos = base + 4;
        loop {
            let (Some(&len_byte), Some(&id_byte)) = (file.get(pos), file.get(pos + 1)) else {
                warnings.push(
                    "the parameter section ends at the end of the file without a terminator".into(),
                );
                break;
            };
            let name_len = (len_byte as i8).unsigned_abs() as usize;
            let id = id_byte as i8;
            // A zero-length name (Motive) or id 0 ends the list.
            if name_len == 0 || id == 0 {
                break;
            }
            let name = name_of(slice(file, pos + 2, name_len, || {
                "a parameter name".into()
            })?);
            let offset_at = pos + 2 + name_len;
            let offset_bytes = slice(file, offset_at, 2, || {
                format!("the offset after parameter '{name}'")
            })?;
            let next = processor.i16([offset_bytes[0], offset_bytes[1]]);
            let body = offset_at + 2;
            if id < 0 {
                groups.push((id.unsigned_abs(), name.clone()));
            } else {
                // Groups usually come first; name the parameter with its group in errors.
                let full_name = match groups.iter().find(|(g, _)| *g == id.unsigned_abs()) {
                    Some((_, group)) => format!("{group}:{name}"),
                    None => name.clone(),
                };
                let param = parse_parameter(file, body, &full_name)?;
                match param {
                    Some(p) => raw.push((id.unsigned_abs(), p)),
                    None => warnings.push(format!(
                        "parameter '{name}' has an unknown type and is skipped"
                    )),
                }
            }
            if next == 0 {
                break;
            }
            if next < 0 {
                return Err(ReadError::invalid(format!(
                    "parameter '{name}' points backwards ({next} bytes) in the parameter section"
                )));
            }
            let next_pos = offset_at + next as usize;
            if next_pos >= file.len() {
                return Err(ReadError::Truncated(format!(
                    "parameter '{name}' points to byte {next_pos}, past the end of the file ({} bytes)",
                    file.len()
                )));
            }
            pos = next_pos;
        }
        let list = raw
            .into_iter()
            .map(|(id, mut p)| {
                p.group = groups
                    .iter()
                    .find(|(g, _)| *g == id)
                    .map(|(_, n)| n.clone())
                    .unwrap_or_default();
                p
            })
            .collect();
        Ok(Parameters {
            processor,
            list,
            warnings,
        })
    }

    pub(super) fn get(&self, group: &str, name: &str) -> Option<&Parameter<'a>> {
        self.list
            .iter()
            .find(|p| p.group == group && p.name == name)
    }

    /// The numbers of a parameter, whatever its type. Integers are taken as
    /// unsigned 16-bit words, as counts over 32767 are written that way.
    pub(super) fn numbers(&self, group: &str, name: &str) -> Option<Vec<f64>> {
        let p = self.get(group, name)?;
        let values = match p.kind {
            Kind::Char => return None,
            Kind::Byte => p.data.iter().map(|&b| f64::from(b)).collect(),
            Kind::Int16 => p
                .data
                .chunks_exact(2)
                .map(|c| f64::from(self.processor.u16([c[0], c[1]])))
                .collect(),
            Kind::Float => p
                .data
                .chunks_exact(4)
                .map(|c| f64::from(self.processor.f32([c[0], c[1], c[2], c[3]])))
                .collect(),
        };
        Some(values)
    }

    pub(crate) fn first_number(&self, group: &str, name: &str) -> Option<f64> {
        self.numbers(group, name)?
            .first()
            .copied()
            .filter(|v| v.is_finite())
    }

    /// The strings of a character parameter (first dimension is the length),
    /// trimmed of spaces and NULs.
    pub(crate) fn strings(&self, group: &str, name: &str) -> Option<Vec<String>> {
        let p = self.get(group, name)?;
        if p.kind != Kind::Char {
            return None;
        }
        let width = p.dims.first().copied().unwrap_or(1);
        if width == 0 {
            return Some(Vec::new());
        }
        Some(
            p.data
                .chunks(width)
                .map(|c| {
                    printable(
                        String::from_utf8_lossy(c)
                            .trim_matches(|ch: char| ch == '\0' || ch.is_whitespace())
                            .to_string(),
                    )
                })
                .collect(),
        )
    }

    /// A character parameter as one text, or `None` when absent or empty.
    pub(super) fn text(&self, group: &str, name: &str) -> Option<String> {
        let joined = self
            .strings(group, name)?
            .into_iter()
            .filter(|s| !s.is_empty())
            .collect::<Vec<_>>()
            .join(" ");
        (!joined.is_empty()).then_some(joined)
    }
}

/// One parameter's type, dimensions and data, starting at `body`.
fn parse_parameter<'a>(
    file: &'a [u8],
    body: usize,
    name: &str,
) -> Result<Option<Parameter<'a>>, ReadError> {
    let head = slice(file, body, 2, || format!("the type of parameter '{name}'"))?;
    let Some(kind) = Kind::from_code(head[0] as i8) else {
        return Ok(None);
    };
    let ndims = usize::from(head[1]);
    let dims: Vec<usize> = slice(file, body + 2, ndims, || {
        format!("the dimensions of parameter '{name}'")
    })?
    .iter()
    .map(|&d| usize::from(d))
    .collect();
    // At most 255^255 by the format; products past the file size fail the slice below.
    let count = dims.iter().try_fold(1usize, |acc, &d| acc.checked_mul(d));
    let size = count
        .and_then(|c| c.checked_mul(kind.size()))
        .ok_or_else(|| {
            ReadError::invalid(format!(
                "parameter '{name}' has impossibly large dimensions"
            ))
        })?;
    let data = slice(file, body + 2 + ndims, size, || {
        format!("the data of parameter '{name}'")
    })?;
    // The group is filled in once all groups are known.
    let bare = name.rsplit(':').next().unwrap_or(name).to_string();
    Ok(Some(Parameter {
        group: String::new(),
        name: bare,
        kind,
        dims,
        data,
    }))
}
