//! Progress of long commands (`sweep`, `paper`) on stderr: indicatif's bar on a terminal,
//! otherwise one line every `DIVEPLANE_PROGRESS_INTERVAL_S` seconds (default 10).

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{channel, RecvTimeoutError, Sender};
use std::sync::Mutex;
use std::time::{Duration, Instant};

/// The environment variable that sets the interval between progress lines without a terminal.
pub const INTERVAL_VAR: &str = "DIVEPLANE_PROGRESS_INTERVAL_S";
/// The interval between progress lines when [`INTERVAL_VAR`] is unset.
pub const DEFAULT_INTERVAL_S: f64 = 10.0;

/// What is running: one process-wide record, so that the parallel runners can count their
/// runs without a handle being passed down to them.
struct State {
    label: Mutex<String>,
    /// When the current count started (its rate and time left are from here).
    since: Mutex<Option<Instant>>,
    done: AtomicU64,
    /// Runs already done when the count started (a resumed sweep's kept batches).
    baseline: AtomicU64,
    total: AtomicU64,
    failed: AtomicU64,
    /// Whether `baseline` was taken for the current count.
    based: AtomicBool,
}

static STATE: State = State {
    label: Mutex::new(String::new()),
    since: Mutex::new(None),
    done: AtomicU64::new(0),
    baseline: AtomicU64::new(0),
    total: AtomicU64::new(0),
    failed: AtomicU64::new(0),
    based: AtomicBool::new(false),
};

/// Starts a new count of `total` runs (0: unknown) under the current label.
pub(crate) fn count(total: u64) {
    STATE.total.store(total, Ordering::Relaxed);
    STATE.done.store(0, Ordering::Relaxed);
    STATE.failed.store(0, Ordering::Relaxed);
    STATE.baseline.store(0, Ordering::Relaxed);
    STATE.based.store(true, Ordering::Relaxed);
    *lock(&STATE.since) = Some(Instant::now());
}

/// One more run of the current count finished.
pub(crate) fn tick() {
    STATE.done.fetch_add(1, Ordering::Relaxed);
}

/// Sets the current count (runs done, total, failed), as a sweep reports it.
pub(crate) fn set(done: u64, total: u64, failed: u64) {
    if !STATE.based.swap(true, Ordering::Relaxed) {
        STATE.baseline.store(done, Ordering::Relaxed);
        *lock(&STATE.since) = Some(Instant::now());
    }
    STATE.total.store(total, Ordering::Relaxed);
    STATE.done.store(done, Ordering::Relaxed);
    STATE.failed.store(failed, Ordering::Relaxed);
}

fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// Names what runs now (shown in every progress line) and clears the count.
pub(crate) fn section(label: &str) {
    *lock(&STATE.label) = label.to_string();
    STATE.total.store(0, Ordering::Relaxed);
    STATE.done.store(0, Ordering::Relaxed);
    STATE.failed.store(0, Ordering::Relaxed);
    STATE.based.store(false, Ordering::Relaxed);
    *lock(&STATE.since) = Some(Instant::now());
}

/// Shows progress until dropped: a bar on a terminal, else periodic lines.
pub(crate) struct Reporter {
    stop: Option<Sender<()>>,
    thread: Option<std::thread::JoinHandle<()>>,
}

/// The interval of [`INTERVAL_VAR`], or the default (with a warning) when it is not a
/// positive number of seconds.
fn interval() -> Duration {
    let secs = match std::env::var(INTERVAL_VAR) {
        Err(_) => DEFAULT_INTERVAL_S,
        Ok(text) => match text.trim().parse::<f64>() {
            Ok(s) if s > 0.0 && s.is_finite() => s,
            _ => {
                eprintln!(
                    "warning: {INTERVAL_VAR}={text:?} is not a positive number of seconds; using {DEFAULT_INTERVAL_S}"
                );
                DEFAULT_INTERVAL_S
            }
        },
    };
    Duration::from_secs_f64(secs)
}

/// Seconds as `4.2 s`, `42 s`, `3 min 5 s` or `1 h 02 min`.
pub(crate) fn duration(secs: f64) -> String {
    let s = secs.max(0.0).round() as u64;
    match s {
        _ if secs < 9.95 => format!("{:.1} s", secs.max(0.0)),
        10..=59 => format!("{s} s"),
        60..=3599 => format!("{} min {} s", s / 60, s % 60),
        _ => format!("{} h {:02} min", s / 3600, (s % 3600) / 60),
    }
}

/// The progress line of the current state, `elapsed` seconds after the command started.
fn line(elapsed: f64) -> String {
    let label = lock(&STATE.label).clone();
    let total = STATE.total.load(Ordering::Relaxed);
    let done = STATE.done.load(Ordering::Relaxed);
    let mut text = format!("progress: {label}");
    if total > 0 {
        let failed = STATE.failed.load(Ordering::Relaxed);
        let new = done.saturating_sub(STATE.baseline.load(Ordering::Relaxed));
        let counted = lock(&STATE.since).map_or(0.0, |t| t.elapsed().as_secs_f64());
        text.push_str(&format!(": {done}/{total} runs"));
        if failed > 0 {
            text.push_str(&format!(" ({failed} failed)"));
        }
        if new > 0 && counted > 0.0 {
            let rate = new as f64 / counted;
            let left = total.saturating_sub(done) as f64 / rate;
            text.push_str(&format!(", {rate:.2} runs/s, about {} left", duration(left)));
        }
    }
    text.push_str(&format!(", {} elapsed", duration(elapsed)));
    text
}

impl Reporter {
    /// Starts reporting for `command` (its first label).
    pub(crate) fn start(command: &str) -> Reporter {
        use std::io::IsTerminal;
        section(command);
        let started = Instant::now();
        let (stop, wait) = channel::<()>();
        let thread = if std::io::stderr().is_terminal() {
            let bar = indicatif::ProgressBar::new(0);
            if let Ok(style) =
                indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {msg}, {per_sec}, eta {eta}")
            {
                bar.set_style(style);
            }
            std::thread::spawn(move || loop {
                bar.set_length(STATE.total.load(Ordering::Relaxed));
                bar.set_position(STATE.done.load(Ordering::Relaxed));
                let failed = STATE.failed.load(Ordering::Relaxed);
                bar.set_message(format!("{}, failed {failed}", lock(&STATE.label)));
                if !matches!(wait.recv_timeout(Duration::from_millis(200)), Err(RecvTimeoutError::Timeout)) {
                    bar.finish_and_clear();
                    return;
                }
            })
        } else {
            let every = interval();
            std::thread::spawn(move || {
                while let Err(RecvTimeoutError::Timeout) = wait.recv_timeout(every) {
                    eprintln!("{}", line(started.elapsed().as_secs_f64()));
                }
            })
        };
        Reporter { stop: Some(stop), thread: Some(thread) }
    }

    /// The callback a sweep reports to.
    pub(crate) fn sweep_callback(&self) -> diveplane_sweep::Progress {
        std::sync::Arc::new(set)
    }
}

impl Drop for Reporter {
    fn drop(&mut self) {
        drop(self.stop.take());
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_read_as_time() {
        assert_eq!(duration(4.44), "4.4 s");
        assert_eq!(duration(42.4), "42 s");
        assert_eq!(duration(185.0), "3 min 5 s");
        assert_eq!(duration(3720.0), "1 h 02 min");
    }
}
