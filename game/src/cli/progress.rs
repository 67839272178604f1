//! Progress bars that also work in logs: on a terminal indicatif's bar;
//! when stderr is not a terminal (CI, `2> log`, a pipe), where indicatif
//! would draw nothing, its line printed every few seconds instead.

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle, TermLike};

use crate::sph::Stop;

/// How often a log gets a progress line.
pub const LOG_EVERY: Duration = Duration::from_secs(5);

/// A "terminal" that writes whole lines to stderr, at most one per `every`.
#[derive(Debug)]
struct LogLines {
    every: Duration,
    last: Mutex<Option<Instant>>,
}

impl LogLines {
    fn print(&self, line: &str) {
        let line = line.trim();
        if line.is_empty() {
            return;
        }
        let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
        if last.is_none_or(|t| t.elapsed() >= self.every) {
            eprintln!("{line}");
            *last = Some(Instant::now());
        }
    }
}

impl TermLike for LogLines {
    fn width(&self) -> u16 {
        120
    }
    fn move_cursor_up(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_down(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_right(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn move_cursor_left(&self, _: usize) -> std::io::Result<()> {
        Ok(())
    }
    fn write_line(&self, s: &str) -> std::io::Result<()> {
        self.print(s);
        Ok(())
    }
    fn write_str(&self, s: &str) -> std::io::Result<()> {
        self.print(s);
        Ok(())
    }
    fn clear_line(&self) -> std::io::Result<()> {
        Ok(())
    }
    fn flush(&self) -> std::io::Result<()> {
        Ok(())
    }
}

/// A bar over the steps or the simulated milliseconds of a run.
pub fn progress_bar(stop: Stop) -> ProgressBar {
    let (len, unit) = stop.progress_units();
    let bar = ProgressBar::new(len);
    if !super::verbosity::shows(super::verbosity::Verbosity::Normal) {
        // -q: no progress at all
        bar.set_draw_target(ProgressDrawTarget::hidden());
        return bar;
    }
    let template = if std::io::stderr().is_terminal() {
        format!("{{msg}} {{bar:40}} {{pos}}/{{len}} {unit} [{{elapsed_precise}}, eta {{eta}}]")
    } else {
        bar.set_draw_target(ProgressDrawTarget::term_like(Box::new(LogLines {
            every: LOG_EVERY,
            last: Mutex::new(None),
        })));
        format!("progress: {{pos}}/{{len}} {unit} ({{percent}}%), {{elapsed}} so far, eta {{eta}} {{msg}}")
    };
    if let Ok(style) = ProgressStyle::with_template(&template) {
        bar.set_style(style);
    }
    bar
}
