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
}
