//! Which takes belong to one student: a session's file stem names the student
//! before a final `take<N>` (`s1_take2`, `anna-take3`, `Kenji take10`), the same in
//! every folder of a story, so that the takes of several days group together. A
//! stem without `take<N>` is a student of its own with one take.

/// A session's stem split into its student and its take.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TakeName {
    /// Empty when the stem is only `take<N>`.
    pub student: String,
    /// `take<N>`, or the whole stem when it names no take.
    pub take: String,
}

impl TakeName {
    /// The take's number (`take12`: 12); None for a stem that names no take.
    pub fn number(&self) -> Option<u64> {
        let digits = self
            .take
            .trim_start_matches(|c: char| c.is_ascii_alphabetic());
        (digits.len() < self.take.len())
            .then(|| digits.parse().ok())
            .flatten()
    }
}

/// The student and the take a session's file stem names.
pub fn take_name(stem: &str) -> TakeName {
    let lower = stem.to_ascii_lowercase();
    let found = lower.rmatch_indices("take").find(|(i, _)| {
        let digits = &stem[i + 4..];
        let before = stem[..*i].chars().last();
        !digits.is_empty()
            && digits.bytes().all(|b| b.is_ascii_digit())
            && before.is_none_or(|c| matches!(c, '-' | '_' | ' ' | '.'))
    });
    match found {
        Some((i, _)) => TakeName {
            student: stem[..i].trim_end_matches(['-', '_', ' ', '.']).to_string(),
            take: stem[i..].to_string(),
        },
        None => TakeName {
            student: stem.to_string(),
            take: stem.to_string(),
        },
    }
}

/// A lab's own naming of takes, from furi.toml's `[students] pattern`: literal text
/// with `{student}` and `{take}` in it, as `"{student}_{take}"` or
/// `"{take}-{student}"`; a `{take}` is what follows or precedes the student.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct StemPattern {
    /// The literal text before, between and after the two fields.
    parts: [String; 3],
    student_first: bool,
}

impl StemPattern {
    pub fn parse(text: &str) -> Result<StemPattern, String> {
        let (s, t) = match (text.find("{student}"), text.find("{take}")) {
            (Some(s), Some(t)) => (s, t),
            _ => return Err(format!("'{text}' must hold {{student}} and {{take}}")),
        };
        let student_first = s < t;
        let (first, first_len, second, second_len) = if student_first {
            (s, 9, t, 6)
        } else {
            (t, 6, s, 9)
        };
        let between = &text[first + first_len..second];
        if between.is_empty() {
            return Err(format!(
                "'{text}': {{student}} and {{take}} need something between them"
            ));
        }
        Ok(StemPattern {
            parts: [
                text[..first].to_string(),
                between.to_string(),
                text[second + second_len..].to_string(),
            ],
            student_first,
        })
    }

    /// The student and the take of a stem, when the stem has this shape.
    pub fn split(&self, stem: &str) -> Option<TakeName> {
        let [before, between, after] = &self.parts;
        let inner = stem
            .strip_prefix(before.as_str())?
            .strip_suffix(after.as_str())?;
        let (a, b) = inner.split_once(between.as_str())?;
        if a.is_empty() || b.is_empty() {
            return None;
        }
        let (student, take) = if self.student_first { (a, b) } else { (b, a) };
        Some(TakeName {
            student: student.to_string(),
            take: take.to_string(),
        })
    }
}

/// The student and take of a stem: by the lab's pattern when it has one and the stem
/// fits it, else by [`take_name`].
pub fn take_name_with(stem: &str, pattern: Option<&StemPattern>) -> TakeName {
    pattern
        .and_then(|p| p.split(stem))
        .unwrap_or_else(|| take_name(stem))
}

/// The file stem of a student's page: the student's name, `takes` for takes that
/// name no student.
pub fn page_stem(student: &str) -> String {
    if student.is_empty() {
        "takes".to_string()
    } else {
        student.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn split(stem: &str) -> (String, String) {
        let t = take_name(stem);
        (t.student, t.take)
    }

    #[test]
    fn the_student_is_the_name_before_the_take() {
        assert_eq!(split("s1_take2"), ("s1".into(), "take2".into()));
        assert_eq!(split("anna-take3"), ("anna".into(), "take3".into()));
        assert_eq!(split("Kenji Take10"), ("Kenji".into(), "Take10".into()));
        assert_eq!(
            split("story404_student1-take1"),
            ("story404_student1".into(), "take1".into())
        );
        assert_eq!(split("take4"), ("".into(), "take4".into()));
        // Not a take: no digits, digits then more, or "take" inside a word.
        assert_eq!(split("s1_take"), ("s1_take".into(), "s1_take".into()));
        assert_eq!(split("s1_take2b"), ("s1_take2b".into(), "s1_take2b".into()));
        assert_eq!(split("retake2"), ("retake2".into(), "retake2".into()));
        assert_eq!(take_name("s1_take12").number(), Some(12));
        assert_eq!(take_name("s1_take").number(), None);
        assert_eq!(take_name("solo").number(), None);
        assert_eq!(page_stem(""), "takes");
        assert_eq!(page_stem("s1"), "s1");
    }

    #[test]
    fn a_lab_pattern_names_the_student() {
        let p = StemPattern::parse("{student}_{take}").unwrap();
        assert_eq!(
            take_name_with("kenji_t3", Some(&p)),
            TakeName {
                student: "kenji".into(),
                take: "t3".into()
            }
        );
        let p = StemPattern::parse("{take}-{student}").unwrap();
        assert_eq!(take_name_with("2024a-anna", Some(&p)).student, "anna");
        // A stem of another shape falls back to the usual rule.
        assert_eq!(take_name_with("s1_take2", Some(&p)).student, "s1");
        assert!(StemPattern::parse("{student}{take}").is_err());
        assert!(StemPattern::parse("{student}").is_err());
    }
}
