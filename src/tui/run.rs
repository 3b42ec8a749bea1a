//! The event loop (generic over the ratatui backend, so tests drive it on a `TestBackend`) and the
//! terminal session around it.

use super::app::{App, Command, Pane};
use super::apply::apply_event;
use super::event::AppEvent;
use super::keymap::map_key;
use super::services::Services;
use super::shared::ModelSlot;
use super::ui;
use super::update::update;
use super::worker::{Shared, TrainRequest, spawn_rig_worker, spawn_trainer};
use crate::profile::Profile;
use ratatui::Terminal;
use ratatui::backend::Backend;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, Sender};
use std::time::{Duration, Instant};

/// At most 20 frames a second.
pub const FRAME: Duration = Duration::from_millis(50);
/// How long `q` waits for the worker to halt the rig before leaving anyway.
const QUIT_GRACE: Duration = Duration::from_secs(15);

/// Feed one event to the app. Returns true if anything may have changed on screen.
pub fn handle_event(app: &mut App, ev: AppEvent) -> bool {
    match ev {
        AppEvent::Key(k) => match map_key(app, k) {
            Some(a) => {
                update(app, a);
                true
            }
            None => false,
        },
        AppEvent::Resize => true,
        // Samples only show on the Live pane: elsewhere they need no redraw (idle stays cheap).
        ev @ AppEvent::Samples { .. } => {
            apply_event(app, ev);
            app.pane == Pane::Live && !app.help
        }
        other => {
            apply_event(app, other);
            true
        }
    }
}

/// Draw on change (at most every [`FRAME`]), handle events, pass commands on, until the app
/// exits or every sender is gone.
pub fn run_loop<B: Backend>(
    terminal: &mut Terminal<B>,
    app: &mut App,
    events: &Receiver<AppEvent>,
    dispatch: &mut dyn FnMut(Command),
) -> Result<(), B::Error> {
    let mut dirty = true;
    let mut last_draw: Option<Instant> = None;
    let mut quit_at: Option<Instant> = None;
    loop {
        let since = last_draw.map_or(FRAME, |t| t.elapsed());
        if dirty && since >= FRAME {
            terminal.draw(|f| ui::draw(f, app))?;
            last_draw = Some(Instant::now());
            dirty = false;
        }
        if app.exit {
            return Ok(());
        }
        if app.quitting {
            let t = *quit_at.get_or_insert_with(Instant::now);
            if t.elapsed() > QUIT_GRACE {
                tracing::warn!("the rig worker did not stop in time; leaving anyway");
                return Ok(());
            }
        }
        // Idle: sleep until something happens (the clock is only needed for the quit grace).
        let wait = if dirty {
            FRAME.saturating_sub(since)
        } else {
            Duration::from_secs(1)
        };
        match events.recv_timeout(wait) {
            Ok(ev) => {
                dirty |= handle_event(app, ev);
                while let Ok(ev) = events.try_recv() {
                    dirty |= handle_event(app, ev);
                }
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => return Ok(()),
        }
        for cmd in app.outbox.drain(..) {
            dispatch(cmd);
        }
    }
}

/// Reads the terminal and forwards keys and resizes until `stop` is set.
fn spawn_input(tx: Sender<AppEvent>, stop: Arc<AtomicBool>) -> std::io::Result<()> {
    use crossterm::event::{Event, poll, read};
    std::thread::Builder::new()
        .name("ffpick-input".into())
        .spawn(move || {
            while !stop.load(Ordering::Relaxed) {
                match poll(Duration::from_millis(200)) {
                    Ok(true) => {}
                    Ok(false) => continue,
                    Err(e) => {
                        tracing::error!("terminal input: {e}");
                        return;
                    }
                }
                let ev = match read() {
                    Ok(Event::Key(k)) => AppEvent::Key(k),
                    Ok(Event::Resize(..)) => AppEvent::Resize,
                    Ok(_) => continue,
                    Err(e) => {
                        tracing::error!("terminal input: {e}");
                        return;
                    }
                };
                if tx.send(ev).is_err() {
                    return;
                }
            }
        })?;
    Ok(())
}

/// Panics on worker threads are caught and reported by the workers; only a panic on the UI
/// thread should restore the terminal (ratatui's hook, installed by `init`) and print.
fn quiet_worker_panics() {
    let ui_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let worker = std::thread::current()
            .name()
            .is_some_and(|n| n.starts_with("ffpick-"));
        if worker {
            tracing::error!("worker panic: {info}");
        } else {
            ui_hook(info);
        }
    }));
}

/// Restores the terminal when dropped (restoring twice is harmless).
struct RestoreTerminal;

impl Drop for RestoreTerminal {
    fn drop(&mut self) {
        ratatui::restore();
    }
}

/// Open the TUI on a real terminal: workers up, loop, orderly shutdown, terminal restored.
pub fn run(profile: Profile, services: Arc<dyn Services>) -> std::io::Result<()> {
    let (tx, rx) = mpsc::channel::<AppEvent>();
    let mut app = App::new(profile);
    let shared = Shared {
        services,
        profile: app.live_profile.clone(),
        model: ModelSlot::default(),
        control: app.control.clone(),
        events: tx.clone(),
    };
    let (cmd_tx, cmd_rx) = mpsc::channel::<Command>();
    let (train_tx, train_rx) = mpsc::channel::<TrainRequest>();
    let worker = spawn_rig_worker(shared.clone(), cmd_rx)?;
    // Shuts the rig down on every way out of this function (an early `?`, a panic).
    let mut worker = WorkerGuard {
        control: app.control.clone(),
        commands: cmd_tx.clone(),
        worker: Some(worker),
    };
    spawn_trainer(shared, train_rx)?;

    // The process-wide signal owner: a signal becomes a Terminate event (an orderly shutdown of
    // the rig); if that takes too long the backstop restores the terminal before it exits.
    crate::hw::signals::install();
    let _on_signal = {
        let tx = tx.clone();
        crate::hw::signals::on_stop(move || {
            let _ = tx.send(AppEvent::Terminate);
        })
    };
    let _on_exit = crate::hw::signals::on_exit(ratatui::restore);
    let mut terminal = ratatui::try_init()?;
    // Restores the terminal on every way out of this function, an early `?` and a panic's
    // unwinding included.
    let _restore = RestoreTerminal;
    quiet_worker_panics();
    let stop_input = Arc::new(AtomicBool::new(false));
    spawn_input(tx.clone(), stop_input.clone())?;
    drop(tx);
    let mut dispatch = |cmd: Command| {
        let sent = match TrainRequest::of(cmd) {
            Ok(req) => train_tx.send(req).is_ok(),
            Err(other) => cmd_tx.send(other).is_ok(),
        };
        if !sent {
            tracing::warn!("a worker has gone; command dropped");
        }
    };
    let result = run_loop(&mut terminal, &mut app, &rx, &mut dispatch);
    stop_input.store(true, Ordering::Relaxed);
    ratatui::restore();
    if !app.exit {
        // Left on an error (or the worker was slow): tell it now and give it the grace time.
        app.control.abort();
        let _ = cmd_tx.send(Command::Shutdown);
        let deadline = Instant::now() + QUIT_GRACE;
        while let Ok(ev) = rx.recv_timeout(deadline.saturating_duration_since(Instant::now())) {
            if matches!(ev, AppEvent::WorkerStopped) {
                break;
            }
        }
        // Waited its grace already.
        worker.worker = None;
    } else {
        worker.join();
    }
    result
}

/// Tells the rig worker to shut the rig down and waits for it (bounded), unless it was joined.
struct WorkerGuard {
    control: super::shared::RunControl,
    commands: mpsc::Sender<Command>,
    worker: Option<std::thread::JoinHandle<()>>,
}

impl WorkerGuard {
    fn join(&mut self) {
        if let Some(w) = self.worker.take() {
            let _ = w.join();
        }
    }
}

impl Drop for WorkerGuard {
    fn drop(&mut self) {
        let Some(w) = self.worker.take() else { return };
        self.control.abort();
        let _ = self.commands.send(Command::Shutdown);
        let deadline = Instant::now() + QUIT_GRACE;
        while !w.is_finished() && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(10));
        }
    }
}
