//! tracing to a file (never to the screen, which the TUI owns).

use std::path::Path;

/// Log to `recordings/logs/ffpick.log` (appending). Level from `FFPICK_LOG` (default `info`).
pub fn init() {
    let dir = Path::new("recordings/logs");
    if std::fs::create_dir_all(dir).is_err() {
        return;
    }
    let Ok(file) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(dir.join("ffpick.log"))
    else {
        return;
    };
    let filter = tracing_subscriber::filter::LevelFilter::from_level(
        std::env::var("FFPICK_LOG")
            .ok()
            .and_then(|l| l.parse().ok())
            .unwrap_or(tracing::Level::INFO),
    );
    let _ = tracing_subscriber::fmt()
        .with_writer(std::sync::Mutex::new(file))
        .with_ansi(false)
        .with_max_level(filter)
        .try_init();
}
