//! The output folder of every command that writes one: a lock against a second writer,
//! refusal of a non-empty folder without `--force`, and with it an atomic replacement.

use anyhow::{bail, Context, Result};
use std::path::{Path, PathBuf};

/// An output folder that never mixes two runs. An absent or empty `--out` is written in
/// place; a non-empty one is refused unless `--force`, and then the new output goes into a
/// fresh sibling folder that replaces the old one on [`OutputDir::commit`] (the old folder is
/// renamed aside, the new one renamed in, the old one deleted). Dropped without a commit,
/// the fresh folder is deleted and the old one is left as it was.
pub struct OutputDir {
    /// Held while the output is written: a second writer of the same `--out` is refused.
    lock: FolderLock,
    /// The folder the user named.
    target: PathBuf,
    /// Where the output is written: `target`, or the fresh sibling.
    work: PathBuf,
    /// `work` is a fresh sibling that replaces `target` on commit.
    replaces: bool,
    /// Committed (or nothing to clean up).
    done: bool,
}

impl OutputDir {
    /// Writes straight into `target` (for `sweep --resume`, which continues the folder's own output).
    pub fn in_place(target: &Path) -> Result<Self> {
        let lock = FolderLock::acquire(target)?;
        let dir = Self { lock, target: target.to_path_buf(), work: target.to_path_buf(), replaces: false, done: true };
        dir.remove_dead_writers_siblings();
        Ok(dir)
    }

    /// Refuses a non-empty `target` unless `force`; with it, the output goes into a fresh
    /// sibling that replaces `target` on [`OutputDir::commit`].
    pub fn prepare(target: &Path, force: bool) -> Result<Self> {
        match std::fs::metadata(target) {
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Self::in_place(target),
            Err(e) => bail!("{}: {e}", target.display()),
            Ok(meta) if !meta.is_dir() => {
                bail!("{}: exists and is not a folder; choose another --out", target.display())
            }
            Ok(_) => {}
        }
        let lock = FolderLock::acquire(target)?;
        remove_siblings(target, target, |pid| !process_alive(pid));
        let mut names: Vec<String> = std::fs::read_dir(target)
            .with_context(|| target.display().to_string())?
            .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
            .filter(|n| n != LOCK_INFO)
            .collect();
        if names.is_empty() {
            return Ok(Self {
                lock,
                target: target.to_path_buf(),
                work: target.to_path_buf(),
                replaces: false,
                done: true,
            });
        }
        if !force {
            names.sort();
            bail!(
                "{}: already holds output ({} entries, e.g. `{}`); pass --force to replace it, or choose another --out (nothing was overwritten)",
                target.display(),
                names.len(),
                names[0]
            );
        }
        let (parent, name) = Self::split(target)?;
        let work = parent.join(format!(".{name}.new-{}", std::process::id()));
        if work.exists() {
            std::fs::remove_dir_all(&work).with_context(|| work.display().to_string())?;
        }
        std::fs::create_dir(&work)
            .with_context(|| format!("{}: cannot create the new output folder", work.display()))?;
        Ok(Self { lock, target: target.to_path_buf(), work, replaces: true, done: false })
    }

    /// The parent folder and the name of `target`.
    fn split(target: &Path) -> Result<(PathBuf, String)> {
        let full = if target.file_name().is_some() {
            target.to_path_buf()
        } else {
            target.canonicalize().with_context(|| target.display().to_string())?
        };
        let name = full.file_name().map(|n| n.to_string_lossy().into_owned());
        let parent = full.parent().map(|p| if p.as_os_str().is_empty() { Path::new(".") } else { p });
        match (parent, name) {
            (Some(parent), Some(name)) => Ok((parent.to_path_buf(), name)),
            _ => bail!("{}: cannot be replaced (no parent folder); choose another --out", target.display()),
        }
    }

    /// Where to write.
    pub fn path(&self) -> &Path {
        &self.work
    }

    /// Removes the `.NAME.new-PID` and `.NAME.old-PID` folders that a killed `--force` run
    /// left beside `target`; called while `target` is locked, so no other writer has one.
    fn remove_stale_siblings(&self) {
        remove_siblings(&self.target, &self.work, |_| true);
    }

    /// Removes the siblings whose writer (the PID in the name) is no longer running: an
    /// interrupted `paper --force` (SIGINT, SIGKILL) left a 50 MB `.NAME.new-PID`, and the
    /// next run without `--force` is refused before any commit, so only this removes it.
    /// Called on every acquisition of the lock; a live writer's folder is kept.
    fn remove_dead_writers_siblings(&self) {
        remove_siblings(&self.target, &self.work, |pid| !process_alive(pid));
    }

    /// Puts the new output in place of the old.
    pub fn commit(mut self) -> Result<()> {
        self.done = true;
        if !self.replaces {
            self.remove_stale_siblings();
            return Ok(());
        }
        // While `target` is still locked: after the swap the lock is on the old folder's
        // inode, and a second writer could already have a `.NAME.new-PID` of its own.
        self.remove_stale_siblings();
        let (parent, name) = Self::split(&self.target)?;
        let old = parent.join(format!(".{name}.old-{}", std::process::id()));
        if old.exists() {
            std::fs::remove_dir_all(&old).with_context(|| old.display().to_string())?;
        }
        std::fs::rename(&self.target, &old)
            .with_context(|| format!("{}: cannot move the old output aside", self.target.display()))?;
        if let Err(e) = std::fs::rename(&self.work, &self.target) {
            let _ = std::fs::rename(&old, &self.target);
            let _ = std::fs::remove_dir_all(&self.work);
            bail!("{}: cannot move the new output in place: {e} (the old output was kept)", self.target.display());
        }
        if let Err(e) = std::fs::remove_dir_all(&old) {
            eprintln!("warning: {}: the replaced output could not be deleted: {e}", old.display());
        }
        self.lock.moved();
        Ok(())
    }
}

/// Removes the `.NAME.new-PID` / `.NAME.old-PID` folders beside `target` (other than
/// `work`) whose PID `remove` accepts.
fn remove_siblings(target: &Path, work: &Path, remove: impl Fn(u32) -> bool) {
    let Ok((parent, name)) = OutputDir::split(target) else { return };
    let Ok(entries) = std::fs::read_dir(&parent) else { return };
    let (new, old) = (format!(".{name}.new-"), format!(".{name}.old-"));
    for entry in entries.flatten() {
        let n = entry.file_name().to_string_lossy().into_owned();
        let pid = n.strip_prefix(&new).or_else(|| n.strip_prefix(&old)).and_then(|p| p.parse::<u32>().ok());
        if pid.is_some_and(&remove) && entry.path() != work && entry.path().is_dir() {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}

/// Whether a process with this PID runs (Linux: `/proc/PID`). Where that cannot be told
/// (no `/proc`), every writer counts as alive and nothing is removed before a commit.
fn process_alive(pid: u32) -> bool {
    if pid == std::process::id() {
        return true;
    }
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return true;
    }
    proc.join(pid.to_string()).exists()
}

/// [`diveplane::output::write_atomic`], removing its temporary `.NAME.tmpPID` when the
/// write fails (a full disk once left `.timeseries.csv.tmpPID` behind), the error naming
/// `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    diveplane::output::write_atomic(path, bytes).map_err(|e| {
        remove_temporary(path, "");
        anyhow::anyhow!("{}: {e}", path.display())
    })
}

/// Removes the temporary file that an atomic write of `path` (suffix `suffix`, e.g. `.png`)
/// left behind, if any.
pub fn remove_temporary(path: &Path, suffix: &str) {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let Some(name) = path.file_name().and_then(|n| n.to_str()) else { return };
    let name = if suffix.is_empty() { name.to_string() } else { name.trim_end_matches(suffix).to_string() };
    let _ = std::fs::remove_file(dir.join(format!(".{name}.tmp{}{suffix}", std::process::id())));
}

/// The file in a locked output folder that names the holder (removed on release).
const LOCK_INFO: &str = ".diveplane.lock";

/// An advisory lock (flock) on an output folder, held by the folder's own handle, so the
/// kernel releases it when the holder exits or is killed: nothing stale to detect. The
/// holder's PID and command line are written to [`LOCK_INFO`] for the refusal message.
struct FolderLock {
    dir: PathBuf,
    /// The locked handle; dropping it releases the lock.
    _handle: std::fs::File,
    /// We created the folder (it is removed again if nothing was written into it).
    created: bool,
}

impl FolderLock {
    fn acquire(dir: &Path) -> Result<Self> {
        let created = !dir.exists();
        std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create the output folder", dir.display()))?;
        let handle = std::fs::File::open(dir).with_context(|| dir.display().to_string())?;
        let info = dir.join(LOCK_INFO);
        if let Err(e) = handle.try_lock() {
            if let std::fs::TryLockError::WouldBlock = e {
                let holder = std::fs::read_to_string(&info).unwrap_or_default();
                let holder = holder.trim();
                bail!(
                    "{}: another diveplane is writing this folder ({}); wait for it to finish or choose another --out",
                    dir.display(),
                    if holder.is_empty() { "holder unknown" } else { holder }
                );
            }
            bail!("{}: cannot lock the output folder: {e:?}", dir.display());
        }
        let command: Vec<String> = std::env::args().collect();
        let text = format!("pid {}: {}\n", std::process::id(), command.join(" "));
        std::fs::write(&info, text).with_context(|| format!("{}: cannot write the lock file", info.display()))?;
        Ok(Self { dir: dir.to_path_buf(), _handle: handle, created })
    }

    /// The locked folder was replaced by the new output (and deleted with its lock file).
    fn moved(&mut self) {
        self.created = false;
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        let info = self.dir.join(LOCK_INFO);
        // Only our own record: after a `--force` swap the folder at `dir` is the new one.
        if std::fs::read_to_string(&info).is_ok_and(|t| t.starts_with(&format!("pid {}:", std::process::id()))) {
            let _ = std::fs::remove_file(&info);
        }
        if self.created {
            // Fails (and keeps it) unless it is empty: a refused input leaves no folder.
            let _ = std::fs::remove_dir(&self.dir);
        }
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if self.replaces && !self.done {
            let _ = std::fs::remove_dir_all(&self.work);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The names in `dir`, sorted.
    fn names(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> =
            std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        names.sort();
        names
    }

    /// A folder `out` in a fresh temporary folder, holding `old.txt`.
    fn non_empty() -> (tempfile::TempDir, PathBuf) {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("out");
        std::fs::create_dir(&out).unwrap();
        std::fs::write(out.join("old.txt"), "old").unwrap();
        (tmp, out)
    }

    #[test]
    fn an_absent_folder_is_created_and_written_in_place() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("new");
        let dir = OutputDir::prepare(&out, false).unwrap();
        assert_eq!(dir.path(), out);
        std::fs::write(dir.path().join("a.txt"), "a").unwrap();
        dir.commit().unwrap();
        assert_eq!(names(&out), ["a.txt"]);
    }

    #[test]
    fn an_absent_folder_left_empty_is_removed_again() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("new");
        drop(OutputDir::prepare(&out, false).unwrap());
        assert!(!out.exists(), "a refused input leaves no folder");
    }

    #[test]
    fn an_empty_folder_is_written_in_place_without_force() {
        let tmp = tempfile::tempdir().unwrap();
        let dir = OutputDir::prepare(tmp.path(), false).unwrap();
        assert_eq!(dir.path(), tmp.path());
        dir.commit().unwrap();
    }

    #[test]
    fn a_second_writer_is_refused_while_the_lock_is_held() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("out");
        let first = OutputDir::prepare(&out, false).unwrap();
        let holder = std::fs::read_to_string(out.join(LOCK_INFO)).unwrap();
        assert!(holder.starts_with(&format!("pid {}:", std::process::id())), "{holder}");
        for second in [OutputDir::prepare(&out, true), OutputDir::in_place(&out)] {
            let err = format!("{:#}", second.err().expect("refused"));
            assert!(err.contains("another diveplane is writing this folder"), "{err}");
            assert!(err.contains(holder.trim()), "the refusal names the holder: {err}");
        }
        first.commit().unwrap();
        // Released with its record: the folder is free again.
        assert!(!out.join(LOCK_INFO).exists());
        OutputDir::prepare(&out, false).unwrap().commit().unwrap();
    }

    #[test]
    fn a_non_empty_folder_without_force_is_refused_and_kept() {
        let (_tmp, out) = non_empty();
        let err = format!("{:#}", OutputDir::prepare(&out, false).err().expect("refused"));
        assert!(err.contains("pass --force") && err.contains("nothing was overwritten"), "{err}");
        assert!(err.contains("`old.txt`"), "{err}");
        assert_eq!(names(&out), ["old.txt"]);
    }

    #[test]
    fn a_file_is_refused_as_an_output_folder() {
        let tmp = tempfile::tempdir().unwrap();
        let file = tmp.path().join("file");
        std::fs::write(&file, "x").unwrap();
        let err = format!("{:#}", OutputDir::prepare(&file, true).err().expect("refused"));
        assert!(err.contains("is not a folder"), "{err}");
        assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");
    }

    #[test]
    fn force_writes_a_fresh_sibling_that_replaces_the_folder_on_commit() {
        let (tmp, out) = non_empty();
        let dir = OutputDir::prepare(&out, true).unwrap();
        assert_ne!(dir.path(), out, "the new output goes beside the old one");
        std::fs::write(dir.path().join("new.txt"), "new").unwrap();
        // Until the commit the old output is untouched.
        assert_eq!(names(&out), [LOCK_INFO, "old.txt"]);
        dir.commit().unwrap();
        assert_eq!(names(&out), ["new.txt"]);
        assert_eq!(names(tmp.path()), ["out"], "no sibling is left behind");
    }

    #[test]
    fn force_keeps_the_old_folder_when_the_new_write_fails() {
        let (tmp, out) = non_empty();
        let dir = OutputDir::prepare(&out, true).unwrap();
        std::fs::write(dir.path().join("half.txt"), "half").unwrap();
        // A failed write returns before the commit: the OutputDir is dropped.
        drop(dir);
        assert_eq!(names(&out), ["old.txt"]);
        assert_eq!(std::fs::read_to_string(out.join("old.txt")).unwrap(), "old");
        assert_eq!(names(tmp.path()), ["out"], "the fresh folder is deleted");
    }

    #[test]
    fn a_commit_removes_the_siblings_a_killed_force_run_left() {
        let (tmp, out) = non_empty();
        for stale in [".out.new-1", ".out.old-2"] {
            std::fs::create_dir(tmp.path().join(stale)).unwrap();
        }
        // Not ours: a name that only looks similar is kept.
        std::fs::create_dir(tmp.path().join(".out.new-x")).unwrap();
        let dir = OutputDir::prepare(&out, true).unwrap();
        dir.commit().unwrap();
        assert_eq!(names(tmp.path()), [".out.new-x", "out"]);
    }

    /// A dead pid: one past the kernel's limit, which no process can have.
    fn dead_pid() -> u32 {
        std::fs::read_to_string("/proc/sys/kernel/pid_max")
            .ok()
            .and_then(|t| t.trim().parse::<u32>().ok())
            .unwrap_or(4_194_304)
            + 1
    }

    /// An interrupted `paper --force` left its `.NAME.new-PID` (and a `.diveplane.lock`);
    /// the next run without `--force`, refused before any commit, once kept both.
    #[test]
    fn a_dead_writers_new_folder_and_lock_file_are_removed_by_the_next_run() {
        let (tmp, out) = non_empty();
        let dead = dead_pid();
        let alive = std::process::id() as u64;
        for stale in [format!(".out.new-{dead}"), format!(".out.old-{dead}")] {
            std::fs::create_dir(tmp.path().join(stale)).unwrap();
        }
        // A running writer's folder (this test's parent is alive: pid 1 always is) is kept.
        std::fs::create_dir(tmp.path().join(".out.new-1")).unwrap();
        std::fs::write(out.join(LOCK_INFO), format!("pid {dead}: diveplane paper --force\n")).unwrap();
        let e = OutputDir::prepare(&out, false).err().expect("refused without --force");
        assert!(e.to_string().contains("already holds output"), "{e}");
        assert_eq!(names(tmp.path()), [".out.new-1", "out"], "pid {alive}");
        assert_eq!(names(&out), ["old.txt"], "the dead writer's lock file is gone");
    }

    #[test]
    fn resume_writes_in_place_into_a_non_empty_folder() {
        let (_tmp, out) = non_empty();
        let dir = OutputDir::in_place(&out).unwrap();
        assert_eq!(dir.path(), out);
        std::fs::write(dir.path().join("more.txt"), "more").unwrap();
        dir.commit().unwrap();
        assert_eq!(names(&out), ["more.txt", "old.txt"]);
    }
}
