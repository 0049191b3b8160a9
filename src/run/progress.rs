//! Run progress: an indicatif bar (simulated time, steps, particle-steps/s, ETA) when stdout
//! is a terminal, plain lines otherwise (at every frame and at least every 10 s).

use crate::fluid::StepReport;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// Where progress goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProgressMode {
    /// A bar on a terminal, plain lines otherwise.
    Auto,
    /// Plain lines.
    Plain,
    /// Nothing.
    Quiet,
}

/// Progress of one run.
#[derive(Debug)]
pub struct Progress {
    bar: Option<ProgressBar>,
    plain: bool,
    start: Instant,
    last_line: Instant,
    start_time: f64,
    start_step: usize,
    end_time: f64,
    particles: usize,
}

/// Bar resolution: positions per run.
const TICKS: u64 = 1000;

impl Progress {
    /// Progress of a run from `start_time` (step `start_step`) to `end_time` over `particles`.
    pub fn new(
        mode: ProgressMode,
        start_time: f64,
        start_step: usize,
        end_time: f64,
        particles: usize,
    ) -> Self {
        let tty = std::io::stdout().is_terminal();
        let bar = (mode == ProgressMode::Auto && tty).then(|| {
            let b = ProgressBar::new(TICKS);
            let style = ProgressStyle::with_template("{bar:30.cyan/blue} {percent:>3}% {msg}")
                .unwrap_or_else(|_| ProgressStyle::default_bar());
            b.set_style(style);
            b.enable_steady_tick(Duration::from_millis(250));
            b
        });
        Progress {
            plain: mode == ProgressMode::Plain || (mode == ProgressMode::Auto && !tty),
            bar,
            start: Instant::now(),
            last_line: Instant::now(),
            start_time,
            start_step,
            end_time,
            particles,
        }
    }

    /// One line describing the state after step `r`.
    fn describe(&self, r: &StepReport) -> String {
        let wall = self.start.elapsed().as_secs_f64();
        let steps = r.step.saturating_sub(self.start_step);
        let rate = if wall > 0.0 {
            (self.particles * steps) as f64 / wall
        } else {
            0.0
        };
        let done = r.time - self.start_time;
        let eta = if done > 0.0 {
            format!("{:.0} s", wall * (self.end_time - r.time).max(0.0) / done)
        } else {
            "?".into()
        };
        format!(
            "t = {:.4} / {} s, step {}, dt = {:.2e} s, |u|max = {:.3e} m/s, {:.2e} particle-steps/s, ETA {eta}",
            r.time, self.end_time, r.step, r.dt, r.max_speed, rate
        )
    }

    /// Reports step `r`; `frame` says a particle file was just written (a plain line then).
    pub fn update(&mut self, r: &StepReport, frame: bool) {
        if let Some(b) = &self.bar {
            b.set_position(((r.time / self.end_time).min(1.0) * TICKS as f64) as u64);
            b.set_message(self.describe(r));
        } else if self.plain && (frame || self.last_line.elapsed() >= Duration::from_secs(10)) {
            println!("{}", self.describe(r));
            self.last_line = Instant::now();
        }
    }

    /// Prints a line above the bar (or plainly).
    pub fn line(&self, text: &str) {
        match &self.bar {
            Some(b) => b.println(text),
            None if self.plain => println!("{text}"),
            None => {}
        }
    }

    /// Removes the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
