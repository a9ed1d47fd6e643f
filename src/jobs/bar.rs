//! Progress on stderr for the command line and Python (`progress=True`): an indicatif bar for
//! work that takes more than a second, or, without a terminal, one line estimating the time.

/// A progress bar on stderr (indicatif) for work that takes more than a second: hidden for the
/// first second, when stderr is not a terminal, and with `--quiet`; after the first second it is
/// drawn (and its elapsed time kept moving) even before the first unit is done.
pub struct Bar {
    bar: indicatif::ProgressBar,
    start: std::time::Instant,
    shown: std::sync::Arc<std::sync::atomic::AtomicBool>,
    enabled: bool,
    /// Without a terminal (a log, CI) and not quiet: one line estimating the whole run's time
    /// at the first finished unit, when it will take more than 30 s.
    estimate: Option<(usize, String, std::sync::atomic::AtomicBool)>,
}

impl Bar {
    /// A bar over `total` units of `what` (e.g. "attitudes").
    pub fn new(total: usize, what: &str, quiet: bool) -> Self {
        let bar = indicatif::ProgressBar::with_draw_target(
            Some(total as u64),
            indicatif::ProgressDrawTarget::hidden(),
        );
        if let Ok(style) = indicatif::ProgressStyle::with_template(&format!(
            "{{bar:40}} {{pos}}/{{len}} {what}, {{elapsed}} elapsed, ETA {{eta}}"
        )) {
            bar.set_style(style);
        }
        let enabled = !quiet && std::io::IsTerminal::is_terminal(&std::io::stderr());
        let shown = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        if enabled {
            // Shown from the first second on even when no unit has finished yet (one TPMC batch
            // of a billion particles takes minutes): the elapsed time keeps moving.
            let (weak, flag) = (bar.downgrade(), shown.clone());
            std::thread::spawn(move || {
                std::thread::sleep(std::time::Duration::from_secs(1));
                if let Some(b) = weak.upgrade() {
                    if !b.is_finished() && !flag.swap(true, std::sync::atomic::Ordering::Relaxed) {
                        b.set_draw_target(indicatif::ProgressDrawTarget::stderr());
                    }
                    b.enable_steady_tick(std::time::Duration::from_millis(500));
                }
            });
        }
        let estimate = (!quiet && !enabled).then(|| {
            (
                total,
                what.to_string(),
                std::sync::atomic::AtomicBool::new(false),
            )
        });
        Self {
            bar,
            start: std::time::Instant::now(),
            shown,
            enabled,
            estimate,
        }
    }

    /// Reports `done` units finished (from any thread).
    pub fn tick(&self, done: usize) {
        if let Some((total, what, said)) = &self.estimate {
            let t = self.start.elapsed().as_secs_f64();
            let whole = t * *total as f64 / done.max(1) as f64;
            if done > 0 && whole > 30.0 && !said.swap(true, std::sync::atomic::Ordering::Relaxed) {
                eprintln!(
                    "fmfray: {done} of {total} {what} in {t:.1} s: about {} in all",
                    crate::output::duration(whole)
                );
            }
        }
        if !self.enabled {
            return;
        }
        if !self.shown.load(std::sync::atomic::Ordering::Relaxed)
            && self.start.elapsed().as_secs_f64() > 1.0
            && !self.shown.swap(true, std::sync::atomic::Ordering::Relaxed)
        {
            self.bar
                .set_draw_target(indicatif::ProgressDrawTarget::stderr());
        }
        self.bar.set_position(done as u64);
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        self.bar.finish_and_clear();
    }
}

/// A [`super::Progress`] on stderr: [`Bar`] (or its one-line estimate), made when the job says how
/// much work there is, and the job's notes, each through `words` (the command line renames fields
/// to its flags; Python keeps them).
pub struct StderrProgress {
    quiet: bool,
    words: fn(&str) -> String,
    bar: std::sync::OnceLock<Bar>,
}

impl StderrProgress {
    /// Silent with `quiet`; notes pass through `words`.
    pub fn new(quiet: bool, words: fn(&str) -> String) -> Self {
        Self {
            quiet,
            words,
            bar: std::sync::OnceLock::new(),
        }
    }
}

impl super::Progress for StderrProgress {
    fn start(&self, total: usize, unit: &str) {
        let _ = self.bar.set(Bar::new(total, unit, self.quiet));
    }
    fn tick(&self, done: usize) {
        if let Some(b) = self.bar.get() {
            b.tick(done);
        }
    }
    fn finish(&self) {
        if let Some(b) = self.bar.get() {
            b.bar.finish_and_clear();
        }
    }
    fn wants_notes(&self) -> bool {
        !self.quiet
    }
    fn note(&self, line: &str) {
        if !self.quiet {
            eprintln!("{}", (self.words)(line));
        }
    }
}
