//! The output files of a run, written into a staging directory and moved into
//! place as one set, shared by the main job and the thrust sweep.
//!
//! # What a run promises about its output files
//!
//! A run's files (for the main job: the CSVs, the plots, `summary.txt` and
//! `manifest.toml`, or `{stem}-summary.txt` and `{stem}-manifest.toml` for a
//! scenario file; for the thrust sweep: `thrust-sweep.csv`, `.png`, `.svg`
//! and `thrust-sweep-manifest.toml`) appear in the output directory all
//! together or not at all. Like SQLite's rollback journal:
//!
//! 1. **Refused before any work.** Every name is checked when the run starts,
//!    before the simulation: no longer than [`MAX_NAME_BYTES`], accepted by
//!    the file system (a file of that name is created and removed in the
//!    staging directory), and not taken by a directory, a special file or an
//!    immutable file in the output directory.
//! 2. **One run per output directory.** A run holds an exclusive lock on
//!    `{out}/`[`LOCK_FILE`] from start to end (and removes the file when it
//!    ends); a second run into the same directory, of either job, is refused
//!    at once with the first one's process id. The lock is the operating
//!    system's, released when a process dies, even by SIGKILL.
//! 3. **Written aside.** Every file is written into a staging directory
//!    `{out}/.lagrangian-staging-{pid}-{n}/` under a short name (so no
//!    temporary name is longer than the final names allow), and synced.
//! 4. **Replaced as a set.** The commit writes a journal (the names) into the
//!    staging directory, moves every previous file of the set's names aside
//!    into it (`previous/`), then moves every new file into place, then marks
//!    the journal committed and removes the staging directory. If any move
//!    fails (a name taken by a directory, an immutable file), every move
//!    done so far is undone: the previous files are back and no new file is
//!    left, and the error names the file. Should undoing fail too, the
//!    staging directory is kept and the error says where the previous files
//!    are.
//! 5. **Interrupted runs leave nothing.** SIGINT and SIGTERM (on Unix) remove
//!    the staging directory (waiting for a commit in progress to finish
//!    first) and then end the process as the signal would. A run killed
//!    otherwise (SIGKILL, a power cut) leaves its staging directory; the
//!    next run into the same directory, holding the lock, removes every
//!    staging directory it finds, first rolling back a commit that was cut
//!    short (its journal and `previous/` say what to restore). Staging
//!    directories of older versions (`.brick_rod-staging-*`) are removed too.
//! 6. **A failed run changes nothing else**: its staging directory is removed,
//!    and the output directory too when the run created it.
//!
//! Moves are renames within one directory tree on one file system, so each
//! file is replaced atomically; readers that look while a commit is under way
//! (a few renames) may see a mix. The files and the directory are synced
//! before the commit is marked done.

use std::fmt;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, MutexGuard, Once};

/// The lock file every job takes in its output directory.
pub const LOCK_FILE: &str = ".lagrangian-jobs.lock";
/// Staging directories are named `{STAGING_PREFIX}{pid}-{n}`.
pub const STAGING_PREFIX: &str = ".lagrangian-staging-";
/// The staging directories of versions before the lock (cleaned at start).
const LEGACY_PREFIX: &str = ".brick_rod-staging-";
/// The longest file name accepted, in bytes: `NAME_MAX` of Linux and macOS,
/// and the limit of Windows' file systems.
pub const MAX_NAME_BYTES: usize = 255;
/// The hard link of the immutability check (point 1), removed at once, or
/// by the next run if the process dies in between.
const LINK_PROBE_PREFIX: &str = ".lagrangian-link-probe-";
const JOURNAL: &str = "journal";
const COMMITTED: &str = "committed";
const PREVIOUS: &str = "previous";

/// Why the output files could not be prepared or put in place: the path,
/// what is wrong, and the operating system's error if there is one.
#[derive(Debug)]
pub struct OutputError {
    path: PathBuf,
    message: String,
    source: Option<io::Error>,
}

impl OutputError {
    fn new(path: &Path, message: impl Into<String>) -> Self {
        OutputError {
            path: path.to_path_buf(),
            message: message.into(),
            source: None,
        }
    }

    fn io(path: &Path, message: impl Into<String>, source: io::Error) -> Self {
        OutputError {
            source: Some(source),
            ..Self::new(path, message)
        }
    }

    /// The file or directory at fault.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl fmt::Display for OutputError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.message)?;
        match &self.source {
            Some(e) => write!(f, ": {e}"),
            None => Ok(()),
        }
    }
}

impl std::error::Error for OutputError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.source.as_ref().map(|e| e as _)
    }
}

/// What the manifest says beside the list of files.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Manifest {
    /// The manifest's own file name (one of the staged names).
    pub name: String,
    /// `brick_rod` or `thrust_sweep`.
    pub job: &'static str,
    /// Further `key = "value"` lines (the scenario, its hash, the arguments).
    pub entries: Vec<(&'static str, String)>,
}

/// A staging directory of live runs, removed by the signal handler.
struct Active {
    dir: PathBuf,
    out: PathBuf,
    created_out: bool,
}

/// The staging directories of this process's live runs. A commit holds the
/// lock for its whole duration, so the signal handler never removes a
/// staging directory mid-commit.
static ACTIVE: Mutex<Vec<Active>> = Mutex::new(Vec::new());

fn active() -> MutexGuard<'static, Vec<Active>> {
    ACTIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Installs, once per process, the SIGINT/SIGTERM handling of point 5.
fn install_signal_cleanup() {
    static INSTALL: Once = Once::new();
    INSTALL.call_once(|| {
        #[cfg(unix)]
        {
            use signal_hook::consts::{SIGINT, SIGTERM};
            // If the handler cannot be installed, signals keep their default
            // action and the next run cleans up (point 5).
            if let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) {
                let _ = std::thread::Builder::new()
                    .name("lagrangian-jobs-signals".into())
                    .spawn(move || {
                        if let Some(signal) = signals.forever().next() {
                            let mut runs = active();
                            for run in runs.drain(..) {
                                remove_run(&run);
                            }
                            let _ = signal_hook::low_level::emulate_default_handler(signal);
                            std::process::exit(128 + signal);
                        }
                    });
            }
        }
    });
}

/// Removes a failed or interrupted run's staging directory (and its output
/// directory when it created it and nothing else is in it).
fn remove_run(run: &Active) {
    let _ = fs::remove_dir_all(&run.dir);
    let _ = fs::remove_file(run.out.join(LOCK_FILE));
    if run.created_out {
        // Only succeeds when empty: never removes anything else.
        let _ = fs::remove_dir(&run.out);
    }
}

/// Files written into a staging directory inside the output directory, moved
/// into place by [`Staging::commit`]; dropped uncommitted, it removes the
/// staging directory (and the output directory if it created it).
pub(crate) struct Staging {
    out: PathBuf,
    dir: PathBuf,
    created_out: bool,
    /// Final names, in order; file `i` is staged as `staged[i]`.
    names: Vec<String>,
    staged: Vec<String>,
    /// Held until the run ends.
    _lock: File,
    /// Set once the files are in place, or when the staging directory holds
    /// previous files that could not be restored.
    done: bool,
}

impl Staging {
    /// Checks `names` and the output directory `out` (created if missing),
    /// takes its lock, removes stale staging directories and creates this
    /// run's: everything point 1 and 2 of the module documentation promise,
    /// before any work is done.
    pub(crate) fn new(out: &Path, names: Vec<String>) -> Result<Self, OutputError> {
        check_names(out, &names)?;
        let created_out = !out.exists();
        fs::create_dir_all(out)
            .map_err(|e| OutputError::io(out, "cannot create the output directory", e))?;
        let lock = match lock(out) {
            Ok(lock) => lock,
            Err(e) => {
                if created_out {
                    let _ = fs::remove_file(out.join(LOCK_FILE));
                    let _ = fs::remove_dir(out);
                }
                return Err(e);
            }
        };
        let mut staging = Staging {
            out: out.to_path_buf(),
            dir: PathBuf::new(),
            created_out,
            staged: staged_names(&names),
            names,
            _lock: lock,
            done: false,
        };
        clean_stale(out)?;
        staging.check_targets()?;
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let dir = out.join(format!("{STAGING_PREFIX}{}-{nanos}", std::process::id()));
        fs::create_dir(&dir)
            .map_err(|e| OutputError::io(&dir, "cannot create the staging directory", e))?;
        staging.dir = dir.clone();
        install_signal_cleanup();
        active().push(Active {
            dir,
            out: staging.out.clone(),
            created_out,
        });
        // The file system must take every final name (length, characters).
        for name in &staging.names {
            let probe = staging.dir.join(name);
            File::create_new(&probe)
                .and_then(|_| fs::remove_file(&probe))
                .map_err(|e| {
                    OutputError::io(
                        &staging.out.join(name),
                        "the file system refuses this output file name",
                        e,
                    )
                })?;
        }
        Ok(staging)
    }

    /// The staging path of the output file `name` (one of the names given to
    /// [`Staging::new`]).
    pub(crate) fn file(&self, name: &str) -> PathBuf {
        let i = self
            .names
            .iter()
            .position(|n| n == name)
            .unwrap_or_else(|| panic!("`{name}` is not one of the run's declared output names"));
        self.dir.join(&self.staged[i])
    }

    /// The final paths of the run's files, in the order declared.
    pub(crate) fn targets(&self) -> Vec<PathBuf> {
        self.names.iter().map(|n| self.out.join(n)).collect()
    }

    /// Writes the manifest, then moves every staged file into place as one
    /// set (point 4 of the module documentation).
    pub(crate) fn commit(mut self, manifest: &Manifest) -> Result<Vec<PathBuf>, OutputError> {
        // Held to the end: the signal handler waits for the commit.
        let mut runs = active();
        self.write_manifest(manifest)?;
        let outcome = self.replace();
        let unregister = |runs: &mut Vec<Active>, dir: &Path| runs.retain(|r| r.dir != dir);
        match outcome {
            Ok(()) => {
                self.done = true;
                unregister(&mut runs, &self.dir);
                let _ = fs::remove_dir_all(&self.dir);
                Ok(self.targets())
            }
            Err(e) => {
                let restored = rollback(&self.out, &self.dir);
                if let Err(undo) = restored {
                    self.done = true;
                    unregister(&mut runs, &self.dir);
                    return Err(OutputError::new(
                        &e.path,
                        format!(
                            "{e}; restoring the previous files failed too ({undo}): they are \
                             kept in {}",
                            self.dir.join(PREVIOUS).display()
                        ),
                    ));
                }
                Err(e)
            }
        }
    }

    fn write_manifest(&self, manifest: &Manifest) -> Result<(), OutputError> {
        let quote = |s: &str| toml_string(s);
        let mut text = format!(
            "# Written by lagrangian-jobs' {} run: what it ran, and the files it wrote\n\
             # as one set (see jobs/src/brick_rod/staging.rs).\n",
            manifest.job
        );
        text += &format!("job = {}\n", quote(manifest.job));
        let (unix, utc) = now();
        text += &format!("written_at = {}\nunix_time = {unix}\n", quote(&utc));
        for (key, value) in &manifest.entries {
            text += &format!("{key} = {}\n", quote(value));
        }
        for (name, staged) in self.names.iter().zip(&self.staged) {
            let bytes = if *name == manifest.name {
                None
            } else {
                let path = self.dir.join(staged);
                let meta = fs::metadata(&path).map_err(|e| {
                    OutputError::io(&self.out.join(name), "was not written by the run", e)
                })?;
                Some(meta.len())
            };
            text += &format!("\n[[file]]\nname = {}\n", quote(name));
            if let Some(bytes) = bytes {
                text += &format!("bytes = {bytes}\n");
            }
        }
        let path = self.file(&manifest.name);
        fs::write(&path, text)
            .map_err(|e| OutputError::io(&self.out.join(&manifest.name), "cannot write", e))
    }

    /// Points 1 to 4 of the commit; on error the caller rolls back.
    fn replace(&self) -> Result<(), OutputError> {
        for (name, staged) in self.names.iter().zip(&self.staged) {
            File::open(self.dir.join(staged))
                .and_then(|f| f.sync_all())
                .map_err(|e| OutputError::io(&self.out.join(name), "was not written", e))?;
        }
        let journal: String = self
            .names
            .iter()
            .zip(&self.staged)
            .map(|(name, staged)| format!("{staged}/{name}\n"))
            .collect();
        let journal_path = self.dir.join(JOURNAL);
        write_synced(&journal_path, journal.as_bytes())
            .map_err(|e| OutputError::io(&journal_path, "cannot write the journal", e))?;
        let previous = self.dir.join(PREVIOUS);
        fs::create_dir(&previous)
            .map_err(|e| OutputError::io(&previous, "cannot create the directory", e))?;
        sync_dir(&self.dir);
        for name in &self.names {
            let target = self.out.join(name);
            match fs::symlink_metadata(&target) {
                Ok(meta) if meta.is_dir() => {
                    return Err(OutputError::new(
                        &target,
                        "cannot be replaced: it is a directory",
                    ));
                }
                Ok(_) => fs::rename(&target, previous.join(name)).map_err(|e| {
                    OutputError::io(&target, "cannot be replaced (moving it aside failed)", e)
                })?,
                Err(e) if e.kind() == io::ErrorKind::NotFound => {}
                Err(e) => return Err(OutputError::io(&target, "cannot be inspected", e)),
            }
        }
        for (name, staged) in self.names.iter().zip(&self.staged) {
            let target = self.out.join(name);
            fs::rename(self.dir.join(staged), &target)
                .map_err(|e| OutputError::io(&target, "cannot be moved into place", e))?;
        }
        sync_dir(&self.out);
        let committed = self.dir.join(COMMITTED);
        write_synced(&committed, b"")
            .map_err(|e| OutputError::io(&committed, "cannot mark the commit done", e))?;
        Ok(())
    }

    /// Point 1's check of the existing files of the set's names.
    fn check_targets(&self) -> Result<(), OutputError> {
        for name in &self.names {
            let target = self.out.join(name);
            let Ok(meta) = fs::symlink_metadata(&target) else {
                continue;
            };
            let kind = meta.file_type();
            if kind.is_dir() {
                return Err(OutputError::new(
                    &target,
                    "cannot be replaced: it is a directory (move it away or choose another \
                     output directory)",
                ));
            }
            if !(kind.is_file() || kind.is_symlink()) {
                return Err(OutputError::new(
                    &target,
                    "cannot be replaced: it is not a regular file",
                ));
            }
            #[cfg(unix)]
            if kind.is_file() && refuses_link(&self.out, &target, &meta) {
                return Err(OutputError::new(
                    &target,
                    "cannot be replaced: it is immutable or append-only (chattr -i or -a to \
                     allow it)",
                ));
            }
        }
        Ok(())
    }
}

impl Drop for Staging {
    /// Removes the staging directory unless the run committed, and the lock
    /// file while still holding the lock (a run waiting on the removed file
    /// sees that it is no longer the one at the path, and takes a new one).
    fn drop(&mut self) {
        if !self.done && !self.dir.as_os_str().is_empty() {
            let mut runs = active();
            runs.retain(|r| r.dir != self.dir);
            let _ = fs::remove_dir_all(&self.dir);
        }
        let _ = fs::remove_file(self.out.join(LOCK_FILE));
        if !self.done && self.created_out {
            // Only succeeds when empty: never removes anything else.
            let _ = fs::remove_dir(&self.out);
        }
    }
}

/// Whether the file system refuses a hard link to `target` although we own
/// it: Linux refuses to link immutable and append-only files, which a
/// rename would then refuse to replace. A file owned by someone else is not
/// judged here (links to it may be refused for other reasons); the commit
/// still finds out, and restores the set.
#[cfg(unix)]
fn refuses_link(out: &Path, target: &Path, meta: &fs::Metadata) -> bool {
    use std::os::unix::fs::MetadataExt;
    let Ok(lock) = fs::metadata(out.join(LOCK_FILE)) else {
        return false;
    };
    if lock.uid() != meta.uid() {
        return false;
    }
    let probe = out.join(format!("{LINK_PROBE_PREFIX}{}", std::process::id()));
    match fs::hard_link(target, &probe) {
        Ok(()) => {
            let _ = fs::remove_file(&probe);
            false
        }
        Err(e) => e.kind() == io::ErrorKind::PermissionDenied,
    }
}

/// The short staging names: `f{i}` with the final name's extension (the
/// plot writer picks the format from it).
fn staged_names(names: &[String]) -> Vec<String> {
    names
        .iter()
        .enumerate()
        .map(|(i, name)| match Path::new(name).extension() {
            Some(ext) => format!("f{i}.{}", ext.to_string_lossy()),
            None => format!("f{i}"),
        })
        .collect()
}

fn check_names(out: &Path, names: &[String]) -> Result<(), OutputError> {
    for (i, name) in names.iter().enumerate() {
        let path = out.join(name);
        if name.is_empty() || name.contains(['/', '\\']) || name == "." || name == ".." {
            return Err(OutputError::new(&path, "is not a plain file name"));
        }
        if name.len() > MAX_NAME_BYTES {
            return Err(OutputError::new(
                out,
                format!(
                    "the output file name `{name}` is {} bytes long, more than the \
                     {MAX_NAME_BYTES} a file name may have: shorten the scenario file's name",
                    name.len()
                ),
            ));
        }
        if names[..i].contains(name) {
            return Err(OutputError::new(
                &path,
                "is named twice among the run's files",
            ));
        }
    }
    Ok(())
}

/// Takes the output directory's lock, or says who holds it.
fn lock(out: &Path) -> Result<File, OutputError> {
    let path = out.join(LOCK_FILE);
    for _ in 0..8 {
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(|e| OutputError::io(&path, "cannot open the output directory's lock", e))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(fs::TryLockError::WouldBlock) => {
                let holder = fs::read_to_string(&path).unwrap_or_default();
                let holder = match holder.trim() {
                    "" => String::new(),
                    pid => format!(" (process {pid})"),
                };
                return Err(OutputError::new(
                    out,
                    format!(
                        "another run{holder} is writing into this output directory (it holds \
                         {LOCK_FILE}): wait for it to end, or choose another output directory"
                    ),
                ));
            }
            Err(fs::TryLockError::Error(e)) => {
                return Err(OutputError::io(
                    &path,
                    "cannot lock the output directory",
                    e,
                ));
            }
        }
        // A run that created the directory and failed removes the lock file
        // while holding it: a lock on a removed file protects nothing.
        #[cfg(unix)]
        {
            use std::os::unix::fs::MetadataExt;
            let same = match (file.metadata(), fs::metadata(&path)) {
                (Ok(a), Ok(b)) => a.ino() == b.ino() && a.dev() == b.dev(),
                _ => false,
            };
            if !same {
                continue;
            }
        }
        let _ = file
            .set_len(0)
            .and_then(|()| write!(file, "{}", std::process::id()));
        return Ok(file);
    }
    Err(OutputError::new(
        &path,
        "cannot lock the output directory: the lock file keeps being removed",
    ))
}

/// Removes the staging directories of runs that are gone (the caller holds
/// the lock, so no live run owns one), rolling back a cut-short commit.
fn clean_stale(out: &Path) -> Result<(), OutputError> {
    let entries =
        fs::read_dir(out).map_err(|e| OutputError::io(out, "cannot list the directory", e))?;
    for entry in entries.flatten() {
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with(LINK_PROBE_PREFIX) {
            let _ = fs::remove_file(entry.path());
            continue;
        }
        if !(name.starts_with(STAGING_PREFIX) || name.starts_with(LEGACY_PREFIX)) {
            continue;
        }
        let dir = entry.path();
        if !dir.is_dir() {
            continue;
        }
        if dir.join(JOURNAL).exists() && !dir.join(COMMITTED).exists() {
            rollback(out, &dir).map_err(|e| {
                OutputError::new(
                    &dir,
                    format!(
                        "an interrupted run's commit could not be rolled back ({e}); its \
                         previous files are in {}",
                        dir.join(PREVIOUS).display()
                    ),
                )
            })?;
        }
        fs::remove_dir_all(&dir)
            .map_err(|e| OutputError::io(&dir, "cannot remove a stale staging directory", e))?;
    }
    Ok(())
}

/// Undoes a commit from its journal: removes the new files already moved
/// into place and moves the previous ones back.
fn rollback(out: &Path, dir: &Path) -> Result<(), OutputError> {
    let journal_path = dir.join(JOURNAL);
    let journal = match fs::read_to_string(&journal_path) {
        Ok(text) => text,
        Err(e) if e.kind() == io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(OutputError::io(&journal_path, "cannot read the journal", e)),
    };
    let previous = dir.join(PREVIOUS);
    for line in journal.lines() {
        let Some((staged, name)) = line.split_once('/') else {
            continue;
        };
        let target = out.join(name);
        let moved_in = !dir.join(staged).exists();
        let saved = previous.join(name);
        if saved.exists() {
            fs::rename(&saved, &target)
                .map_err(|e| OutputError::io(&target, "cannot restore the previous file", e))?;
        } else if moved_in && fs::symlink_metadata(&target).is_ok_and(|m| !m.is_dir()) {
            fs::remove_file(&target)
                .map_err(|e| OutputError::io(&target, "cannot remove the new file", e))?;
        }
    }
    sync_dir(out);
    Ok(())
}

fn write_synced(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut file = File::create(path)?;
    file.write_all(bytes)?;
    file.sync_all()
}

/// Best effort: a directory's entries reach the disk (not possible on every
/// platform).
fn sync_dir(dir: &Path) {
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
}

/// A TOML basic string.
fn toml_string(s: &str) -> String {
    let mut quoted = String::from('"');
    for c in s.chars() {
        match c {
            '"' => quoted += "\\\"",
            '\\' => quoted += "\\\\",
            '\n' => quoted += "\\n",
            '\t' => quoted += "\\t",
            c if c.is_control() => quoted += &format!("\\u{:04X}", c as u32),
            c => quoted.push(c),
        }
    }
    quoted.push('"');
    quoted
}

/// Seconds since the Unix epoch and the UTC time as `YYYY-MM-DDThh:mm:ssZ`.
fn now() -> (u64, String) {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    (secs, utc(secs))
}

/// `secs` after the epoch as UTC, by the civil-from-days algorithm of
/// H. Hinnant, "chrono-Compatible Low-Level Date Algorithms".
pub(crate) fn utc(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// FNV-1a, 64 bits, as 16 hex digits: tells which scenario text a manifest
/// was written from (an identity check, not a cryptographic hash).
pub(crate) fn fnv1a64(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_dates() {
        assert_eq!(utc(0), "1970-01-01T00:00:00Z");
        assert_eq!(utc(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(utc(1_781_000_000), "2026-06-09T10:13:20Z");
    }

    #[test]
    fn fnv_reference_values() {
        assert_eq!(fnv1a64(b""), "cbf29ce484222325");
        assert_eq!(fnv1a64(b"a"), "af63dc4c8601ec8c");
    }

    /// A commit that fails after moving earlier files aside (a directory
    /// appeared at the last name once the run had started) puts every
    /// previous file back and leaves no new one.
    #[test]
    fn a_failed_commit_restores_the_previous_set() {
        let out = std::env::temp_dir().join(format!("staging-rollback-{}", std::process::id()));
        let _ = fs::remove_dir_all(&out);
        fs::create_dir_all(&out).unwrap();
        fs::write(out.join("a.csv"), "old a").unwrap();
        fs::write(out.join("b.png"), "old b").unwrap();
        let names = ["a.csv", "b.png", "c.svg", "m.toml"]
            .map(String::from)
            .to_vec();
        let staging = Staging::new(&out, names).unwrap();
        for name in ["a.csv", "b.png", "c.svg"] {
            fs::write(staging.file(name), format!("new {name}")).unwrap();
        }
        fs::create_dir(out.join("m.toml")).unwrap();
        let manifest = Manifest {
            name: "m.toml".into(),
            job: "test",
            entries: vec![],
        };
        let e = staging.commit(&manifest).unwrap_err();
        assert!(e.to_string().contains("is a directory"), "{e}");
        assert_eq!(fs::read_to_string(out.join("a.csv")).unwrap(), "old a");
        assert_eq!(fs::read_to_string(out.join("b.png")).unwrap(), "old b");
        assert!(!out.join("c.svg").exists());
        let mut left: Vec<String> = fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(left, ["a.csv", "b.png", "m.toml"]);
        let _ = fs::remove_dir_all(&out);
    }

    #[test]
    fn toml_strings_are_escaped() {
        assert_eq!(toml_string("a\"b\\c\n"), r#""a\"b\\c\n""#);
    }
}
