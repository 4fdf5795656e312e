//! The TUI's state: the session model plus what the operator looks at (selection,
//! focus, the point of the furi shown, help). Events and keys change it; drawing
//! only reads it.

use super::listing::{self, SortKey};
use super::theme::ColorMode;
use super::ui;
use crate::app::event::{
    AppEvent, Effect, FigureJob, JobId, Outcome, PageJob, SessionFigures, WatchEvent, WatcherMode,
    WorkerEvent,
};
use crate::app::layout::CaptureLayout;
use crate::app::sessions::{Session, Sessions};
use furi_core::report::{FuriResult, Report};
use ratatui::crossterm::event::{Event, KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pane {
    Sessions,
    Furi,
    Detail,
}

/// What the detail pane shows when the wide layout has no room for all three.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DetailView {
    Angles,
    Tempo,
    Figure,
}

/// A view over the whole screen but the status line.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum View {
    /// Everything about the selected session: options, provenance, warnings, gaps.
    Details,
    /// The selected session's student across their takes.
    History,
}

/// The stick-figure poses of one session, for the report they were made for.
#[derive(Clone, Debug)]
pub enum FigureState {
    Pending {
        job: JobId,
        report: Arc<Report>,
    },
    Ready {
        figures: Arc<SessionFigures>,
        report: Arc<Report>,
    },
    Failed {
        reason: String,
        report: Arc<Report>,
    },
}

impl FigureState {
    fn report(&self) -> &Arc<Report> {
        match self {
            FigureState::Pending { report, .. }
            | FigureState::Ready { report, .. }
            | FigureState::Failed { report, .. } => report,
        }
    }
}

/// The last thing that happened, for the status line.
#[derive(Clone, Debug, PartialEq)]
pub struct LastEvent {
    pub at: Duration,
    pub text: String,
    pub problem: bool,
}

pub struct App {
    pub sessions: Sessions,
    /// The capture folder as the operator named it.
    pub dir_label: String,
    pub mode: Option<WatcherMode>,
    pub config_error: Option<String>,
    pub last_event: Option<LastEvent>,
    pub focus: Pane,
    pub detail: DetailView,
    pub selected: Option<PathBuf>,
    /// The selection follows the newest session until the operator moves it away.
    pub follow: bool,
    pub furi: usize,
    /// First angle shown in the traces.
    pub angle: usize,
    /// The trace point shown by the cursor and the figure.
    pub point: usize,
    pub help: bool,
    pub quit: bool,
    /// Why the TUI had to stop, if it had to.
    pub fatal: Option<String>,
    pub size: (u16, u16),
    pub figures: HashMap<PathBuf, FigureState>,
    /// Pages being written on the operator's request: the session's name by job.
    pub pages: HashMap<JobId, String>,
    /// What the terminal can show.
    pub colors: ColorMode,
    /// A whole-screen view, if one is open, and how far it is scrolled.
    pub view: Option<View>,
    pub view_scroll: u16,
    /// The detail pane (angles, tempo or figure) over the whole screen.
    pub zoom: bool,
    /// The sessions filter, and whether it is being typed.
    pub filter: String,
    pub filter_editing: bool,
    pub sort: SortKey,
    pub errors_first: bool,
    /// Angles sorted by their mean |Δ|, the worst first.
    pub worst_first: bool,
}

impl App {
    pub fn new(layout: CaptureLayout, dir_label: impl Into<String>) -> Self {
        App {
            sessions: Sessions::new(layout),
            dir_label: dir_label.into(),
            mode: None,
            config_error: None,
            last_event: None,
            focus: Pane::Sessions,
            detail: DetailView::Angles,
            selected: None,
            follow: true,
            furi: 0,
            angle: 0,
            point: 0,
            help: false,
            quit: false,
            fatal: None,
            size: (80, 24),
            figures: HashMap::new(),
            pages: HashMap::new(),
            colors: ColorMode::default(),
            view: None,
            view_scroll: 0,
            zoom: false,
            filter: String::new(),
            filter_editing: false,
            sort: SortKey::default(),
            errors_first: false,
            worst_first: false,
        }
    }

    /// The sessions listed: filtered, in the order asked for.
    pub fn rows(&self) -> Vec<&Session> {
        let pattern = self.sessions.student_pattern();
        let mut rows: Vec<&Session> = self
            .sessions
            .sorted()
            .into_iter()
            .filter(|s| listing::matches(s, &self.filter, pattern))
            .collect();
        listing::arrange(&mut rows, self.sort, self.errors_first);
        rows
    }

    /// The selected furi's traces in the order shown: as the report lists them, or
    /// the worst first.
    pub fn angle_order(&self) -> Vec<usize> {
        match self.selected_furi() {
            Some(f) if self.worst_first => furi_core::figures::traces::worst_first(f),
            Some(f) => (0..f.traces.len()).collect(),
            None => Vec::new(),
        }
    }

    /// The session time (seconds) at the cursor, where the report says.
    pub fn cursor_time(&self) -> Option<f64> {
        let report = self.selected_report()?;
        let furi = self.selected_furi()?;
        let [frame, _] = furi.aligned_frames.get(self.point)?;
        (report.session.rate_hz > 0.0).then(|| *frame as f64 / report.session.rate_hz)
    }

    pub fn selected_session(&self) -> Option<&Session> {
        self.selected.as_ref().and_then(|p| self.sessions.get(p))
    }

    pub fn selected_report(&self) -> Option<&Arc<Report>> {
        self.selected_session().and_then(|s| s.report.as_ref())
    }

    pub fn selected_furi(&self) -> Option<&FuriResult> {
        self.selected_report().and_then(|r| r.furi.get(self.furi))
    }

    /// Number of trace points of the selected furi.
    pub fn points(&self) -> usize {
        self.selected_furi()
            .map(|f| {
                f.traces
                    .iter()
                    .map(|t| t.student.len())
                    .max()
                    .unwrap_or(0)
                    .max(f.aligned_frames.len())
            })
            .unwrap_or(0)
    }

    fn note(&mut self, now: Duration, text: String, problem: bool) {
        self.last_event = Some(LastEvent {
            at: now,
            text,
            problem,
        });
    }

    fn name_of(&self, path: &std::path::Path) -> String {
        self.sessions
            .get(path)
            .map(|s| s.name.clone())
            .unwrap_or_else(|| self.sessions.layout().display(path))
    }

    /// One event in; the effects to carry out.
    pub fn handle(&mut self, event: AppEvent, now: Duration) -> Vec<Effect> {
        let mut out = match event {
            AppEvent::Watch(w) => self.on_watch(w, now),
            AppEvent::Worker(w) => self.on_worker(w, now),
            AppEvent::Input(Event::Key(key)) => self.on_key(key, now),
            AppEvent::Input(Event::Resize(w, h)) => {
                self.size = (w, h);
                Vec::new()
            }
            AppEvent::Input(_) => Vec::new(),
            AppEvent::Fatal(reason) => {
                self.fatal = Some(reason);
                self.quit = true;
                Vec::new()
            }
        };
        self.settle_selection();
        out.extend(self.figure_request());
        out
    }

    fn on_watch(&mut self, w: WatchEvent, now: Duration) -> Vec<Effect> {
        match &w {
            WatchEvent::Mode(m) => {
                if let WatcherMode::Polling {
                    reason: Some(r), ..
                } = m
                {
                    self.note(now, format!("native events failed ({r}): polling"), true);
                }
                self.mode = Some(m.clone());
            }
            WatchEvent::Config { error, .. } => self.config_error = error.clone(),
            WatchEvent::SessionWaiting { path, .. } => {
                let text = format!("writing {}", self.display_new(path));
                self.note(now, text, false);
            }
            WatchEvent::SessionReady { path, .. } => {
                let text = format!("complete {}", self.display_new(path));
                self.note(now, text, false);
            }
            WatchEvent::SessionGone { path } => {
                let text = format!("gone {}", self.name_of(path));
                self.note(now, text, false);
                self.figures.remove(path);
            }
            WatchEvent::Notice(t) => self.note(now, t.clone(), false),
            WatchEvent::Problem(t) => self.note(now, t.clone(), true),
            WatchEvent::Stories(_)
            | WatchEvent::TeacherChanged { .. }
            | WatchEvent::SessionCurrent { .. } => {}
        }
        self.sessions.on_watch(w, now)
    }

    /// A path written in the capture folder as the operator can open it: under the
    /// folder as they named it.
    fn shown_path(&self, path: &std::path::Path) -> String {
        let layout = self.sessions.layout();
        match path.strip_prefix(&layout.root) {
            Ok(rel) => std::path::Path::new(&self.dir_label)
                .join(rel)
                .display()
                .to_string(),
            Err(_) => path.display().to_string(),
        }
    }

    /// A session's name as the model will name it, before it has a row.
    fn display_new(&self, path: &std::path::Path) -> String {
        let layout = self.sessions.layout();
        path.strip_prefix(layout.sessions_dir())
            .map(|p| {
                p.components()
                    .map(|c| c.as_os_str().to_string_lossy())
                    .collect::<Vec<_>>()
                    .join("/")
            })
            .unwrap_or_else(|_| layout.display(path))
    }

    fn on_worker(&mut self, w: WorkerEvent, now: Duration) -> Vec<Effect> {
        match &w {
            WorkerEvent::Figures { job, result } => {
                let slot = self
                    .figures
                    .iter_mut()
                    .find(|(_, s)| matches!(s, FigureState::Pending { job: j, .. } if j == job));
                if let Some((_, state)) = slot {
                    let report = state.report().clone();
                    *state = match result {
                        Ok(figures) => FigureState::Ready {
                            figures: figures.clone(),
                            report,
                        },
                        Err(reason) => FigureState::Failed {
                            reason: reason.clone(),
                            report,
                        },
                    };
                }
                return Vec::new();
            }
            WorkerEvent::Finished { job, outcome } => {
                let path = self.sessions_job_path(*job);
                if let Some(path) = path {
                    let name = self.name_of(&path);
                    match outcome {
                        Outcome::Analysed {
                            report,
                            write_error: None,
                            ..
                        } => self.note(
                            now,
                            format!("done {name} (score {:.1})", report.summary.score),
                            false,
                        ),
                        Outcome::Analysed {
                            write_error: Some(e),
                            ..
                        } => self.note(now, format!("{name}: {e}"), true),
                        Outcome::Failed(reason) => {
                            self.note(now, format!("error {name}: {reason}"), true)
                        }
                        Outcome::Cancelled | Outcome::Gone | Outcome::Unsettled { .. } => {}
                    }
                }
            }
            WorkerEvent::Written { error: None, .. } => {
                self.note(now, "report written after retry".into(), false)
            }
            WorkerEvent::PageWritten { job, path, error } => {
                if let Some(name) = self.pages.remove(job) {
                    match error {
                        None => {
                            let shown = self.shown_path(path);
                            self.note(now, format!("page of {name}: {shown}"), false)
                        }
                        Some(e) => self.note(now, format!("page of {name}: {e}"), true),
                    }
                }
                return Vec::new();
            }
            _ => {}
        }
        self.sessions.on_worker(w, now)
    }

    fn sessions_job_path(&self, job: JobId) -> Option<PathBuf> {
        self.sessions
            .sorted()
            .into_iter()
            .find(|s| s.job == Some(job))
            .map(|s| s.path.clone())
    }

    /// The stories' options for the details view: furi.toml's or the defaults.
    pub fn options_source(&self) -> &'static str {
        if self.sessions.options_from_file() {
            "furi.toml"
        } else if self.config_error.is_some() {
            "defaults (furi.toml cannot be used)"
        } else {
            "defaults (no furi.toml)"
        }
    }

    /// Keeps the selection on an existing session (the newest when there is none yet)
    /// and the furi, angle and point inside their ranges.
    fn settle_selection(&mut self) {
        let rows = self.rows();
        let valid = self
            .selected
            .as_ref()
            .is_some_and(|p| rows.iter().any(|s| &s.path == p));
        if !valid || self.follow {
            let first = rows.first().map(|s| s.path.clone());
            if first != self.selected {
                self.furi = 0;
                self.point = 0;
            }
            self.selected = first;
        }
        let furi_count = self.selected_report().map(|r| r.furi.len()).unwrap_or(0);
        self.furi = self.furi.min(furi_count.saturating_sub(1));
        let angles = self.selected_furi().map(|f| f.traces.len()).unwrap_or(0);
        self.angle = self.angle.min(angles.saturating_sub(1));
        self.point = self.point.min(self.points().saturating_sub(1));
        if !self.visible_panes().contains(&self.focus) {
            self.focus = Pane::Sessions;
        }
        if self.zoom && ui::areas(self.screen()).detail.is_none() {
            self.zoom = false;
        }
        let views = self.detail_views();
        if !views.is_empty() && !views.contains(&self.detail) {
            self.detail = views[0];
        }
    }

    fn screen(&self) -> ratatui::layout::Rect {
        ratatui::layout::Rect::new(0, 0, self.size.0, self.size.1)
    }

    /// Panes that can take the focus at the current size.
    pub fn visible_panes(&self) -> Vec<Pane> {
        if self.zoom {
            return vec![Pane::Detail];
        }
        let areas = ui::areas(self.screen());
        let mut panes = vec![Pane::Sessions];
        if areas.furi.is_some() {
            panes.push(Pane::Furi);
        }
        if areas.detail.is_some() {
            panes.push(Pane::Detail);
        }
        panes
    }

    /// The views the detail pane cycles through: those without a pane of their own
    /// (all three when it fills the screen).
    pub fn detail_views(&self) -> Vec<DetailView> {
        if self.zoom {
            return vec![DetailView::Angles, DetailView::Tempo, DetailView::Figure];
        }
        let areas = ui::areas(self.screen());
        let mut views = vec![DetailView::Angles];
        if areas.tempo.is_none() {
            views.push(DetailView::Tempo);
        }
        if areas.figure.is_none() {
            views.push(DetailView::Figure);
        }
        views
    }

    /// Whether the stick figure is on screen (its own pane, or the detail view).
    pub fn figure_visible(&self) -> bool {
        if self.view.is_some() {
            return false;
        }
        if self.zoom {
            return self.detail == DetailView::Figure;
        }
        let areas = ui::areas(self.screen());
        areas.figure.is_some() || (areas.detail.is_some() && self.detail == DetailView::Figure)
    }

    /// Asks for the selected session's poses when the figure is shown and they are
    /// missing or were made for an older report.
    fn figure_request(&mut self) -> Vec<Effect> {
        if !self.figure_visible() {
            return Vec::new();
        }
        let Some(session) = self.selected_session() else {
            return Vec::new();
        };
        let Some(report) = session.report.clone() else {
            return Vec::new();
        };
        let path = session.path.clone();
        if self
            .figures
            .get(&path)
            .is_some_and(|f| Arc::ptr_eq(f.report(), &report))
        {
            return Vec::new();
        }
        let job = self.sessions.new_job_id();
        self.figures.insert(
            path.clone(),
            FigureState::Pending {
                job,
                report: report.clone(),
            },
        );
        vec![Effect::Figures(FigureJob {
            id: job,
            report,
            source: self.sessions.pose_source(&path),
        })]
    }

    /// Writes the selected session's page (with the poses the figure has, if it has
    /// them for this report); the status line shows where once it is written.
    fn write_page(&mut self, now: Duration) -> Vec<Effect> {
        let Some(session) = self.selected_session() else {
            return Vec::new();
        };
        let name = session.name.clone();
        let Some(report) = session.report.clone() else {
            self.note(now, format!("no page for {name}: not analysed yet"), true);
            return Vec::new();
        };
        let paths = self.sessions.report_paths(session, &report);
        let figures = match self.figures.get(&session.path) {
            Some(FigureState::Ready { figures, report: r }) if Arc::ptr_eq(r, &report) => {
                Some(figures.clone())
            }
            _ => None,
        };
        let source = self.sessions.pose_source(&session.path);
        let id = self.sessions.new_job_id();
        self.pages.insert(id, name.clone());
        self.note(now, format!("writing the page of {name}"), false);
        vec![Effect::Page(PageJob {
            id,
            report,
            paths,
            source,
            figures,
        })]
    }

    fn move_session(&mut self, delta: isize) {
        let sorted = self.rows();
        if sorted.is_empty() {
            return;
        }
        let current = self
            .selected
            .as_ref()
            .and_then(|p| sorted.iter().position(|s| &s.path == p))
            .unwrap_or(0);
        let next = (current as isize + delta).clamp(0, sorted.len() as isize - 1) as usize;
        let path = sorted[next].path.clone();
        self.follow = next == 0;
        if Some(&path) != self.selected.as_ref() {
            self.selected = Some(path);
            self.furi = 0;
            self.point = 0;
            self.angle = 0;
        }
    }

    fn move_furi(&mut self, delta: isize) {
        let n = self.selected_report().map(|r| r.furi.len()).unwrap_or(0);
        if n == 0 {
            return;
        }
        let next = (self.furi as isize + delta).clamp(0, n as isize - 1) as usize;
        if next != self.furi {
            self.furi = next;
            self.point = 0;
        }
    }

    /// Sorts the angles worst first (and shows the worst), or back in report order.
    fn toggle_worst_first(&mut self, now: Duration) {
        self.worst_first = !self.worst_first;
        self.angle = 0;
        let with_band = self.selected_furi().is_some_and(|f| f.band.is_some());
        let text = if self.worst_first && with_band {
            "angles: worst first (largest z against the teacher's band)"
        } else if self.worst_first {
            "angles: worst first (largest mean |Δ|)"
        } else {
            "angles: in the report's order"
        };
        self.note(now, text.into(), false);
    }

    /// Keys while the filter is being typed: text, Backspace, Enter to keep it, Esc
    /// to drop it.
    fn filter_key(&mut self, key: KeyEvent) {
        match key.code {
            KeyCode::Enter => self.filter_editing = false,
            KeyCode::Esc => {
                self.filter.clear();
                self.filter_editing = false;
            }
            KeyCode::Backspace => {
                self.filter.pop();
            }
            KeyCode::Char(c) if !c.is_control() => self.filter.push(c),
            _ => {}
        }
        self.follow = true;
    }

    /// Keys of a whole-screen view: scrolling; Esc, or its own key, closes it.
    fn view_key(&mut self, view: View, key: KeyEvent) -> bool {
        let closes = match view {
            View::Details => KeyCode::Char('d'),
            View::History => KeyCode::Char('H'),
        };
        match key.code {
            KeyCode::Esc => self.view = None,
            code if code == closes => self.view = None,
            KeyCode::Up | KeyCode::Char('k') => {
                self.view_scroll = self.view_scroll.saturating_sub(1)
            }
            KeyCode::Down | KeyCode::Char('j') => {
                self.view_scroll = self.view_scroll.saturating_add(1)
            }
            KeyCode::PageUp => self.view_scroll = self.view_scroll.saturating_sub(10),
            KeyCode::PageDown | KeyCode::Char(' ') => {
                self.view_scroll = self.view_scroll.saturating_add(10)
            }
            KeyCode::Home | KeyCode::Char('g') => self.view_scroll = 0,
            // Other keys act on the session as usual (the view follows the selection).
            _ => return false,
        }
        true
    }

    fn open_view(&mut self, view: View) {
        self.view = if self.view == Some(view) {
            None
        } else {
            Some(view)
        };
        self.view_scroll = 0;
    }

    fn move_angle(&mut self, delta: isize) {
        let n = self.selected_furi().map(|f| f.traces.len()).unwrap_or(0);
        if n > 0 {
            self.angle = (self.angle as isize + delta).rem_euclid(n as isize) as usize;
        }
    }

    fn move_point(&mut self, delta: isize) {
        let n = self.points();
        if n > 0 {
            self.point = (self.point as isize + delta).clamp(0, n as isize - 1) as usize;
        }
    }

    fn cycle_focus(&mut self, forward: bool) {
        let panes = self.visible_panes();
        let i = panes.iter().position(|p| *p == self.focus).unwrap_or(0);
        let n = panes.len();
        self.focus = panes[if forward {
            (i + 1) % n
        } else {
            (i + n - 1) % n
        }];
    }

    fn cycle_detail(&mut self) {
        let views = self.detail_views();
        let i = views.iter().position(|v| *v == self.detail).unwrap_or(0);
        self.detail = views[(i + 1) % views.len()];
    }

    pub fn on_key(&mut self, key: KeyEvent, now: Duration) -> Vec<Effect> {
        if key.kind == KeyEventKind::Release {
            return Vec::new();
        }
        let ctrl = key.modifiers.contains(KeyModifiers::CONTROL);
        if matches!(key.code, KeyCode::Char('q'))
            || (ctrl && matches!(key.code, KeyCode::Char('c')))
        {
            self.quit = true;
            return Vec::new();
        }
        if self.filter_editing {
            self.filter_key(key);
            return Vec::new();
        }
        if self.help {
            // Any key closes the help.
            self.help = false;
            return Vec::new();
        }
        if let Some(view) = self.view
            && self.view_key(view, key)
        {
            return Vec::new();
        }
        let step = (self.points() / 50).max(1) as isize;
        match key.code {
            KeyCode::Char('?') => self.help = true,
            KeyCode::Char('/') => {
                self.filter_editing = true;
                self.view = None;
            }
            KeyCode::Esc => {
                if self.zoom {
                    self.zoom = false;
                } else if !self.filter.is_empty() {
                    self.filter.clear();
                    self.follow = true;
                }
            }
            KeyCode::Char('s') => {
                self.sort = self.sort.next();
                self.follow = true;
                self.note(now, format!("sessions by {}", self.sort.name()), false);
            }
            KeyCode::Char('e') => {
                self.errors_first = !self.errors_first;
                self.follow = true;
            }
            KeyCode::Char('d') => self.open_view(View::Details),
            KeyCode::Char('H') => self.open_view(View::History),
            KeyCode::Char('w') => self.toggle_worst_first(now),
            KeyCode::Char('z') => {
                self.zoom = !self.zoom && ui::areas(self.screen()).detail.is_some();
                if self.zoom {
                    self.focus = Pane::Detail;
                }
            }
            KeyCode::Tab => self.cycle_focus(true),
            KeyCode::BackTab => self.cycle_focus(false),
            KeyCode::Enter => {
                self.focus = match self.focus {
                    Pane::Sessions => Pane::Furi,
                    _ => Pane::Detail,
                };
                if !self.visible_panes().contains(&self.focus) {
                    self.focus = Pane::Sessions;
                }
            }
            KeyCode::Up | KeyCode::Char('k') => self.move_in_focus(-1),
            KeyCode::Down | KeyCode::Char('j') => self.move_in_focus(1),
            KeyCode::PageUp => self.move_session(-10),
            KeyCode::PageDown => self.move_session(10),
            KeyCode::Home | KeyCode::Char('g') => self.move_session(isize::MIN / 2),
            KeyCode::End | KeyCode::Char('G') => self.move_session(isize::MAX / 2),
            KeyCode::Left | KeyCode::Char('h') => self.move_point(-step),
            KeyCode::Right | KeyCode::Char('l') => self.move_point(step),
            KeyCode::Char('[') => self.move_furi(-1),
            KeyCode::Char(']') => self.move_furi(1),
            KeyCode::Char('a') => self.move_angle(1),
            KeyCode::Char('A') => self.move_angle(-1),
            KeyCode::Char('v') => self.cycle_detail(),
            KeyCode::Char('p') => return self.write_page(now),
            KeyCode::Char('r') => {
                if let Some(path) = self.selected.clone() {
                    let name = self.name_of(&path);
                    self.note(now, format!("re-analysing {name}"), false);
                    return self.sessions.reanalyse(&path);
                }
            }
            _ => {}
        }
        Vec::new()
    }

    fn move_in_focus(&mut self, delta: isize) {
        match self.focus {
            Pane::Sessions => self.move_session(delta),
            Pane::Furi => self.move_furi(delta),
            Pane::Detail => self.move_angle(delta),
        }
    }
}
