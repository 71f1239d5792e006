//! The one progress reporter of the commands that fly many episodes (or candidates): a bar
//! on a terminal, plain lines when stderr is redirected (a log file, CI), both fed the same
//! counts and the same estimate of the time left.
//!
//! The estimate divides the work left by the rate of the whole stage so far, in work units
//! that are comparable across episodes ([`EpisodeProgress`]): a 20 x 20 m episode counts
//! for four 5 x 5 m ones. A per-episode rate over the last few seconds (indicatif's own
//! estimate) reads the quick episodes that finish first as the pace of the whole stage.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressState, ProgressStyle};
use std::io::IsTerminal;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{Duration, Instant};
use trinav_eval::reproduce::Progress;
use trinav_eval::runner::EpisodeProgress;

/// Seconds between two plain lines at most (one also comes at every tenth of the work).
const LINE_EVERY_S: f64 = 10.0;

/// The counts of the current stage.
struct Stage {
    name: String,
    start: Instant,
    episodes: usize,
    episodes_done: usize,
    work: f64,
    work_done: f64,
    /// Seconds from the start to the last finished episode.
    at_last_done: f64,
    /// When the last plain line was printed, and the next tenth of the work that prints one.
    last_line: Instant,
    next_tenth: u32,
}

impl Stage {
    fn new(name: &str) -> Self {
        let now = Instant::now();
        Stage {
            name: name.to_string(),
            start: now,
            episodes: 0,
            episodes_done: 0,
            work: 0.0,
            work_done: 0.0,
            at_last_done: 0.0,
            last_line: now,
            next_tenth: 1,
        }
    }

    fn time_left(&self) -> Option<f64> {
        time_left(self.at_last_done, self.work_done, self.work, self.start.elapsed().as_secs_f64())
    }
}

/// Seconds left: the work left at the stage's average rate up to the last finished
/// episode (`at_last_done` s after the start, `done` of `total` work then), less the time
/// since; `None` before anything finished.
pub fn time_left(at_last_done: f64, done: f64, total: f64, now: f64) -> Option<f64> {
    if done <= 0.0 || at_last_done <= 0.0 {
        return None;
    }
    let left = (total - done).max(0.0) * at_last_done / done;
    Some((left - (now - at_last_done)).max(0.0))
}

/// `1:05`, `1:02:03`, or `?` when there is no estimate yet.
pub fn clock(s: Option<f64>) -> String {
    let Some(s) = s else { return "?".into() };
    let s = s.round() as u64;
    if s >= 3600 {
        format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
    } else {
        format!("{}:{:02}", s / 60, s % 60)
    }
}

/// Reports progress on stderr: a bar when it is a terminal, else a plain line at each
/// tenth of the work and at least every [`LINE_EVERY_S`] seconds; nothing when quiet.
pub struct Reporter {
    unit: &'static str,
    quiet: bool,
    terminal: bool,
    stage: Arc<Mutex<Stage>>,
    bar: Mutex<Option<ProgressBar>>,
}

impl Reporter {
    /// A reporter counting `unit` (`episodes`, `candidates`).
    pub fn new(unit: &'static str, quiet: bool) -> Self {
        Reporter {
            unit,
            quiet,
            terminal: std::io::stderr().is_terminal(),
            stage: Arc::new(Mutex::new(Stage::new(""))),
            bar: Mutex::new(None),
        }
    }

    fn lock_stage(&self) -> MutexGuard<'_, Stage> {
        self.stage.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn bar(&self) -> MutexGuard<'_, Option<ProgressBar>> {
        self.bar.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn new_bar(&self, episodes: usize) -> ProgressBar {
        let shared = Arc::clone(&self.stage);
        let left = move |_: &ProgressState, w: &mut dyn std::fmt::Write| {
            let st = shared.lock().unwrap_or_else(|e| e.into_inner());
            let _ = w.write_str(&clock(st.time_left()));
        };
        let template = format!(
            "{{msg:24}} {{elapsed_precise}} [{{bar:30}}] {{pos}}/{{len}} {} ({{left}} left)",
            self.unit
        );
        let style = ProgressStyle::with_template(&template)
            .expect("valid template")
            .with_key("left", left)
            .progress_chars("=> ");
        let bar = ProgressBar::with_draw_target(Some(episodes as u64), ProgressDrawTarget::stderr());
        bar.set_style(style);
        let name = self.lock_stage().name.clone();
        bar.set_message(name);
        // A steady tick, so the elapsed time and the estimate move between episodes.
        bar.enable_steady_tick(Duration::from_millis(500));
        bar
    }

    /// A plain line when the work crossed its next tenth or the last line is old enough.
    fn maybe_line(&self, st: &mut Stage) {
        let tenth = (10.0 * st.work_done / st.work.max(f64::MIN_POSITIVE)).floor() as u32;
        if tenth < st.next_tenth && st.last_line.elapsed().as_secs_f64() < LINE_EVERY_S {
            return;
        }
        st.next_tenth = tenth + 1;
        st.last_line = Instant::now();
        eprintln!(
            "{}: {}/{} {} ({:.0} % of the work), {} elapsed, about {} left",
            st.name,
            st.episodes_done,
            st.episodes,
            self.unit,
            100.0 * st.work_done / st.work.max(f64::MIN_POSITIVE),
            clock(Some(st.start.elapsed().as_secs_f64())),
            clock(st.time_left())
        );
    }
}

impl EpisodeProgress for Reporter {
    fn begin(&self, episodes: usize, work: f64) {
        let mut st = self.lock_stage();
        let name = std::mem::take(&mut st.name);
        *st = Stage { episodes, work, ..Stage::new(&name) };
        if self.quiet || episodes == 0 {
            return;
        }
        if self.terminal {
            drop(st);
            *self.bar() = Some(self.new_bar(episodes));
        } else {
            eprintln!("{}: {episodes} {} to run", st.name, self.unit);
        }
    }

    fn done(&self, work: f64) {
        let mut st = self.lock_stage();
        st.episodes_done += 1;
        st.work_done += work;
        st.at_last_done = st.start.elapsed().as_secs_f64();
        if self.quiet {
            return;
        }
        if self.terminal {
            drop(st);
            if let Some(b) = self.bar().as_ref() {
                b.inc(1);
            }
        } else {
            self.maybe_line(&mut st);
        }
    }
}

impl Progress for Reporter {
    fn stage(&self, name: &str) {
        *self.lock_stage() = Stage::new(name);
    }

    fn finish(&self) {
        if let Some(b) = self.bar().take() {
            b.finish_and_clear();
        }
        let st = self.lock_stage();
        if !self.quiet && !self.terminal && st.episodes > 0 {
            eprintln!(
                "{}: {} {} in {}",
                st.name,
                st.episodes_done,
                self.unit,
                clock(Some(st.start.elapsed().as_secs_f64()))
            );
        }
    }

    fn log(&self, msg: &str) {
        if self.quiet {
            return;
        }
        match self.bar().as_ref() {
            Some(b) => b.println(msg),
            None => eprintln!("{msg}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_time_left_is_the_work_left_at_the_stages_average_rate() {
        // A quarter of the work in 10 s: 30 s more, less the 4 s since.
        assert_eq!(time_left(10.0, 25.0, 100.0, 14.0), Some(26.0));
        // Quick episodes first do not make the stage look short when they are weighted:
        // 10 episodes of work 2.5 done in 5 s of 10 x 2.5 + 10 x 10 leave 100 of work.
        assert_eq!(time_left(5.0, 25.0, 125.0, 5.0), Some(20.0));
        assert_eq!(time_left(0.0, 0.0, 10.0, 3.0), None);
        assert_eq!(time_left(10.0, 10.0, 10.0, 30.0), Some(0.0));
    }

    #[test]
    fn clock_reads_minutes_and_hours() {
        assert_eq!(clock(Some(65.4)), "1:05");
        assert_eq!(clock(Some(3723.0)), "1:02:03");
        assert_eq!(clock(None), "?");
    }
}
