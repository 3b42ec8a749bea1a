//! Pseudo-terminal pairs for the virtual TK-01 links (and for tests of the serial driver).

use super::HwError;
use crate::fsio::{Lock, LockError};
use nix::fcntl::{FcntlArg, OFlag, fcntl};
use nix::sys::termios::{SetArg, cfmakeraw, tcgetattr, tcsetattr};
use std::io::Write;
use std::os::fd::OwnedFd;
use std::path::{Path, PathBuf};

/// The writing end of a pty; the reader opens [`Pty::path`] like any serial port.
pub struct Pty {
    master: std::fs::File,
    /// Kept open so the link does not hang up while no reader is attached.
    _slave: OwnedFd,
    pub path: PathBuf,
    /// Frames dropped because nobody was reading and the buffer was full.
    pub overruns: u64,
}

impl Pty {
    pub fn open() -> Result<Pty, HwError> {
        let e = |what: &str, err: nix::Error| HwError::Pty(format!("{what}: {err}"));
        let r = nix::pty::openpty(None, None).map_err(|x| e("openpty", x))?;
        let mut t = tcgetattr(&r.slave).map_err(|x| e("tcgetattr", x))?;
        cfmakeraw(&mut t);
        tcsetattr(&r.slave, SetArg::TCSANOW, &t).map_err(|x| e("tcsetattr", x))?;
        // Never block the simulation on a reader that is not there.
        fcntl(&r.master, FcntlArg::F_SETFL(OFlag::O_NONBLOCK)).map_err(|x| e("fcntl", x))?;
        let path = nix::unistd::ttyname(&r.slave).map_err(|x| e("ttyname", x))?;
        Ok(Pty {
            master: std::fs::File::from(r.master),
            _slave: r.slave,
            path,
            overruns: 0,
        })
    }

    /// Write bytes without blocking; a full buffer drops them (counted).
    pub fn send(&mut self, bytes: &[u8]) {
        match self.master.write(bytes) {
            Ok(n) if n == bytes.len() => {}
            Ok(_) | Err(_) => self.overruns += 1,
        }
    }

    /// Make `link` a symlink to `target`, holding a lock on `link` (`.NAME.ffpick.lock` beside
    /// it) for as long as the returned [`Lock`] lives. A link whose lock another process holds
    /// belongs to a running instance and is refused; one whose lock is free was left by an
    /// instance that died (kill -9) and is replaced, whatever its target now is. Anything that is
    /// not a symlink is refused.
    pub fn link_at(target: &Path, link: &Path) -> Result<Lock, HwError> {
        let name = link.file_name().map(|n| n.to_string_lossy().into_owned());
        let lock_path = link.with_file_name(format!(".{}.ffpick.lock", name.unwrap_or_default()));
        let lock = match Lock::try_acquire_file(&lock_path, link, "sim-cobotta") {
            Ok(l) => l,
            Err(LockError::Held { holder, .. }) => {
                let to = std::fs::read_link(link).unwrap_or_default();
                return Err(HwError::Pty(format!(
                    "{} already leads to {}, a pty of another running instance ({holder}); stop \
                     it or name other sensor_ports in the profile",
                    link.display(),
                    to.display()
                )));
            }
            Err(e) => return Err(HwError::Pty(e.to_string())),
        };
        if let Ok(meta) = std::fs::symlink_metadata(link) {
            if !meta.file_type().is_symlink() {
                return Err(HwError::Pty(format!(
                    "{} exists and is not a symlink; not replacing it",
                    link.display()
                )));
            }
            std::fs::remove_file(link)
                .map_err(|x| HwError::Pty(format!("remove {}: {x}", link.display())))?;
        }
        std::os::unix::fs::symlink(target, link)
            .map_err(|x| HwError::Pty(format!("symlink {}: {x}", link.display())))?;
        Ok(lock)
    }

    /// Remove `link` if it is still the symlink to `target` this instance made.
    pub fn unlink_own(target: &Path, link: &Path) {
        if std::fs::read_link(link).is_ok_and(|to| to == target) {
            let _ = std::fs::remove_file(link);
        }
    }
}
