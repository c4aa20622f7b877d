//! Logging set-up: `log` records go to logcat on Android, to os_log on iOS
//! (feature `oslog`), and to stderr elsewhere; panics are logged.

use std::sync::Once;

use log::LevelFilter;

/// The most verbose level of log records that are kept.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, uniffi::Enum)]
pub enum LogLevel {
    Off,
    Error,
    Warn,
    Info,
    Debug,
    Trace,
}

impl From<LogLevel> for LevelFilter {
    fn from(l: LogLevel) -> Self {
        match l {
            LogLevel::Off => LevelFilter::Off,
            LogLevel::Error => LevelFilter::Error,
            LogLevel::Warn => LevelFilter::Warn,
            LogLevel::Info => LevelFilter::Info,
            LogLevel::Debug => LevelFilter::Debug,
            LogLevel::Trace => LevelFilter::Trace,
        }
    }
}

/// Sets up logging once (the platform logger and a panic hook that logs
/// panics); later calls only change the level. If the host already set a
/// `log` logger, that one is kept.
#[uniffi::export]
pub fn init_logging(level: LogLevel) {
    static INIT: Once = Once::new();
    // Nothing here can panic; the guard keeps that true if it changes.
    crate::error::guarded_or("init_logging", (), || {
        INIT.call_once(|| {
            install_logger();
            install_panic_hook();
        });
        log::set_max_level(level.into());
        log::debug!("hooke-ffi {} logging at {level:?}", env!("CARGO_PKG_VERSION"));
    });
}

#[cfg(target_os = "android")]
fn install_logger() {
    android_logger::init_once(android_logger::Config::default().with_max_level(LevelFilter::Trace).with_tag("hooke"));
}

#[cfg(all(target_os = "ios", feature = "oslog"))]
fn install_logger() {
    let _ = oslog::OsLogger::new("dev.hooke").init();
}

#[cfg(not(any(target_os = "android", all(target_os = "ios", feature = "oslog"))))]
fn install_logger() {
    let _ = log::set_logger(&StderrLogger);
}

/// Logs a panic's message and location as an error record (the panic itself
/// is caught at the FFI boundary and returned as `HookeError::Internal`).
fn install_panic_hook() {
    std::panic::set_hook(Box::new(|info| {
        let location = info.location().map(|l| format!(" at {}:{}", l.file(), l.line())).unwrap_or_default();
        let payload = info.payload();
        let message =
            payload.downcast_ref::<&str>().copied().or_else(|| payload.downcast_ref::<String>().map(String::as_str));
        log::error!("panic{location}: {}", message.unwrap_or("(no message)"));
    }));
}

/// One line per record on stderr: `[LEVEL target] message`.
#[cfg(not(any(target_os = "android", all(target_os = "ios", feature = "oslog"))))]
struct StderrLogger;

#[cfg(not(any(target_os = "android", all(target_os = "ios", feature = "oslog"))))]
impl log::Log for StderrLogger {
    fn enabled(&self, metadata: &log::Metadata) -> bool {
        metadata.level() <= log::max_level()
    }

    fn log(&self, record: &log::Record) {
        if self.enabled(record.metadata()) {
            use std::io::Write;
            // Not eprintln!: it panics when stderr is closed.
            let _ = writeln!(std::io::stderr(), "[{} {}] {}", record.level(), record.target(), record.args());
        }
    }

    fn flush(&self) {}
}
