//! The capture folder's layout: which file is a session, a teacher reference, the
//! configuration, or none of furi's business, and where a session's report goes.
//!
//! ```text
//! DIR/furi.toml                    optional: [markers] and [analysis]
//! DIR/teacher/<story>/...          the teacher's furi of each story
//! DIR/sessions/<story>/.../<file>  sessions of a story
//! DIR/sessions/<file>              a session of unknown story (analysed against every story)
//! DIR/reports/<story>/.../<stem>.json, .csv, .html   written by furi, nothing else is
//! DIR/reports/<story>/<student>.student.html     all takes of one student
//! ```

use std::path::{Component, Path, PathBuf};

pub const TEACHER: &str = "teacher";
pub const SESSIONS: &str = "sessions";
pub const REPORTS: &str = "reports";
pub const CONFIG: &str = "furi.toml";

/// File extensions of marker files (case-insensitive); other files in `sessions/` are ignored.
pub const MARKER_EXTENSIONS: &[&str] = &["csv", "trc", "c3d", "tsv", "bvh"];

/// What a path inside the capture folder is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Kind {
    /// A session; `story` is its folder under `sessions/`, None for a file directly there.
    Session {
        story: Option<String>,
    },
    /// Any file of a story's teacher folder (including its story.toml).
    Teacher {
        story: String,
    },
    Config,
    /// A folder furi looks into (`sessions/`, `teacher/` and below).
    Folder,
    /// Not furi's business (reports/, other files, temporary names).
    Ignored,
}

/// Whether a name is a temporary one a writer renames later: `*.part`, `*.tmp`,
/// dot-files, editor backups (`*~`).
pub fn is_temporary_name(name: &str) -> bool {
    let lower = name.to_ascii_lowercase();
    name.starts_with('.')
        || name.ends_with('~')
        || lower.ends_with(".part")
        || lower.ends_with(".tmp")
}

fn has_marker_extension(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| MARKER_EXTENSIONS.iter().any(|m| m.eq_ignore_ascii_case(e)))
}

/// The capture folder.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CaptureLayout {
    pub root: PathBuf,
}

impl CaptureLayout {
    pub fn new(root: impl Into<PathBuf>) -> Self {
        CaptureLayout { root: root.into() }
    }

    pub fn teacher_dir(&self) -> PathBuf {
        self.root.join(TEACHER)
    }

    pub fn story_dir(&self, story: &str) -> PathBuf {
        self.teacher_dir().join(story)
    }

    pub fn sessions_dir(&self) -> PathBuf {
        self.root.join(SESSIONS)
    }

    pub fn reports_dir(&self) -> PathBuf {
        self.root.join(REPORTS)
    }

    pub fn config_path(&self) -> PathBuf {
        self.root.join(CONFIG)
    }

    /// The path's components under the root, or None when it is not inside it.
    fn parts<'a>(&self, path: &'a Path) -> Option<Vec<&'a str>> {
        let rel = path.strip_prefix(&self.root).ok()?;
        rel.components()
            .map(|c| match c {
                Component::Normal(s) => s.to_str(),
                _ => None,
            })
            .collect()
    }

    /// What `path` is. `is_dir` says whether it is a folder (the caller knows or stats).
    pub fn classify(&self, path: &Path, is_dir: bool) -> Kind {
        let Some(parts) = self.parts(path) else {
            return Kind::Ignored;
        };
        if parts.iter().any(|p| is_temporary_name(p)) {
            return Kind::Ignored;
        }
        match (parts.as_slice(), is_dir) {
            ([], true) => Kind::Folder,
            ([CONFIG], false) => Kind::Config,
            ([TEACHER | SESSIONS, ..], true) => Kind::Folder,
            ([TEACHER, story, _, ..], false) => Kind::Teacher {
                story: story.to_string(),
            },
            ([SESSIONS, _], false) if has_marker_extension(path) => Kind::Session { story: None },
            ([SESSIONS, story, _, ..], false) if has_marker_extension(path) => Kind::Session {
                story: Some(story.to_string()),
            },
            _ => Kind::Ignored,
        }
    }

    /// The path relative to the root with `/` separators, for display and logs.
    pub fn display(&self, path: &Path) -> String {
        match self.parts(path) {
            Some(parts) if !parts.is_empty() => parts.join("/"),
            _ => path.display().to_string(),
        }
    }

    /// Where the report of `session` goes when it was analysed against `story`:
    /// `reports/<story>/<folders below sessions/<story>/>/<stem>.json` and `.csv`.
    pub fn report_paths(&self, session: &Path, story: &str) -> ReportPaths {
        let mut dir = self.reports_dir().join(story);
        if let Some(parts) = self.parts(session) {
            // sessions/<story>/a/b/file: keep a/b so that takes in dated folders do not collide.
            if parts.len() > 3 && parts.first() == Some(&SESSIONS) {
                for p in &parts[2..parts.len() - 1] {
                    dir.push(p);
                }
            }
        }
        let stem = session
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "session".into());
        ReportPaths {
            json: dir.join(format!("{stem}.json")),
            csv: dir.join(format!("{stem}.csv")),
            html: dir.join(format!("{stem}.html")),
        }
    }

    /// Where a story's reports go: `reports/<story>/`.
    pub fn story_reports_dir(&self, story: &str) -> PathBuf {
        self.reports_dir().join(story)
    }

    /// The page of all takes of one student of a story:
    /// `reports/<story>/<student>.student.html` (see [`furi_core::students`]).
    pub fn student_page(&self, story: &str, student: &str) -> PathBuf {
        self.story_reports_dir(story).join(format!(
            "{}.{STUDENT_PAGE_SUFFIX}",
            furi_core::students::page_stem(student)
        ))
    }
}

/// How a student's page ends, after the student's name.
pub const STUDENT_PAGE_SUFFIX: &str = "student.html";

/// The files of one session's report.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ReportPaths {
    pub json: PathBuf,
    pub csv: PathBuf,
    /// The session's page.
    pub html: PathBuf,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classifies_the_folder_layout() {
        let l = CaptureLayout::new("/cap");
        let k = |p: &str| l.classify(Path::new(p), false);
        assert_eq!(
            k("/cap/sessions/s1/take1.csv"),
            Kind::Session {
                story: Some("s1".into())
            }
        );
        assert_eq!(
            k("/cap/sessions/s1/2024/take1.C3D"),
            Kind::Session {
                story: Some("s1".into())
            }
        );
        assert_eq!(k("/cap/sessions/take1.trc"), Kind::Session { story: None });
        assert_eq!(k("/cap/sessions/s1/notes.txt"), Kind::Ignored);
        assert_eq!(k("/cap/sessions/s1/take1.csv.part"), Kind::Ignored);
        assert_eq!(k("/cap/sessions/s1/.take1.csv"), Kind::Ignored);
        assert_eq!(
            k("/cap/teacher/s1/furi1.csv"),
            Kind::Teacher { story: "s1".into() }
        );
        assert_eq!(
            k("/cap/teacher/s1/story.toml"),
            Kind::Teacher { story: "s1".into() }
        );
        assert_eq!(k("/cap/teacher/loose.csv"), Kind::Ignored);
        assert_eq!(k("/cap/reports/s1/take1.json"), Kind::Ignored);
        assert_eq!(k("/cap/furi.toml"), Kind::Config);
        assert_eq!(k("/elsewhere/sessions/s1/take1.csv"), Kind::Ignored);
        assert_eq!(
            l.classify(Path::new("/cap/sessions/new"), true),
            Kind::Folder
        );
        assert_eq!(l.classify(Path::new("/cap/reports"), true), Kind::Ignored);
    }

    #[test]
    fn report_paths_mirror_nested_session_folders() {
        let l = CaptureLayout::new("/cap");
        let p = l.report_paths(Path::new("/cap/sessions/s1/day2/take1.csv"), "s1");
        assert_eq!(p.json, PathBuf::from("/cap/reports/s1/day2/take1.json"));
        assert_eq!(p.csv, PathBuf::from("/cap/reports/s1/day2/take1.csv"));
        assert_eq!(p.html, PathBuf::from("/cap/reports/s1/day2/take1.html"));
        assert_eq!(
            l.student_page("s1", "anna"),
            PathBuf::from("/cap/reports/s1/anna.student.html")
        );
        let loose = l.report_paths(Path::new("/cap/sessions/take9.c3d"), "s2");
        assert_eq!(loose.json, PathBuf::from("/cap/reports/s2/take9.json"));
    }
}
