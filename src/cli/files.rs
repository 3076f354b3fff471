//! Where the command line reads and writes: standard streams for `-` (or no option), files
//! otherwise, and never at the cost of the user's data.
//!
//! A file output is written to a temporary file beside the target and renamed over it only when
//! the command has succeeded ([`Sink::commit`]), with the replaced file's permissions and owner.
//! A failure, a panic or a signal leaves the previous file as it was: SIGINT, SIGTERM and SIGHUP
//! stop the command and remove its temporaries ([`catch_signals`]); only SIGKILL may leave a hidden
//! temporary `.NAME.pardyn-XXXXXX` beside the target. A symlink is followed and its target
//! replaced; a path that is not a regular file (a device such as `/dev/null`, a FIFO) is written in
//! place, never replaced; a folder is an error. An output that is one of the command's inputs — the
//! same path, a symlink or a hard link to it — is refused before anything is opened for writing.

use std::fs::File;
use std::io::{self, BufWriter, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::{Context, Result, bail};
use tempfile::NamedTempFile;

/// `None` or `-`: the standard stream.
fn is_standard(path: Option<&Path>) -> bool {
    path.is_none_or(|p| p.as_os_str() == "-")
}

/// The input stream: standard input for `None` or `-`, else the file.
pub fn source(path: Option<&Path>) -> Result<Box<dyn Read + Send>> {
    match path {
        p if is_standard(p) => Ok(Box::new(io::stdin())),
        Some(p) => {
            Ok(Box::new(File::open(p).with_context(|| format!("cannot open the input {}", p.display()))?))
        }
        None => unreachable!("is_standard covers None"),
    }
}

/// The size of the input in bytes when it is a regular file (for a progress bar).
pub fn source_len(path: Option<&Path>) -> Option<u64> {
    if is_standard(path) {
        return None;
    }
    std::fs::metadata(path?).ok().filter(|m| m.is_file()).map(|m| m.len())
}

/// True when `a` and `b` name the same file: the same path, a symlink to it or a hard link.
pub fn same_file(a: &Path, b: &Path) -> bool {
    let (Ok(ma), Ok(mb)) = (std::fs::metadata(a), std::fs::metadata(b)) else {
        return false;
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        ma.dev() == mb.dev() && ma.ino() == mb.ino()
    }
    #[cfg(not(unix))]
    {
        let _ = (ma, mb);
        matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
    }
}

/// Refuses an output that is one of the inputs.
pub fn refuse_overwriting_inputs(output: &Path, inputs: &[&Path]) -> Result<()> {
    for input in inputs {
        if !is_standard(Some(input)) && same_file(output, input) {
            bail!(
                "the output {} is the input {} (the same file): refusing to overwrite the input; \
                 write to another file",
                output.display(),
                input.display()
            );
        }
    }
    Ok(())
}

/// Set by SIGINT, SIGTERM or SIGHUP: long commands stop at their next check
/// ([`interrupted`]) and keep what they computed where they can.
static SIGNALLED: AtomicBool = AtomicBool::new(false);

/// The temporaries of the outputs being written: removed when a signal ends the program.
static TEMPORARIES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// How long a signalled command has to stop on its own (finishing a summary, dropping its
/// temporaries) before the handler removes them and ends the program.
const SIGNAL_GRACE: std::time::Duration = std::time::Duration::from_secs(2);

/// The exit status after a signal (128 + SIGINT, whichever of SIGINT, SIGTERM, SIGHUP it was).
pub const SIGNAL_STATUS: i32 = 130;

/// Installs the handler of SIGINT, SIGTERM and SIGHUP: it raises the flag that long commands
/// check, and after [`SIGNAL_GRACE`] (or at a second signal) removes every temporary still
/// registered and exits with [`SIGNAL_STATUS`].
pub fn catch_signals() {
    // An error means a handler is already installed, which is what is wanted.
    let _ = ctrlc::set_handler(|| {
        if SIGNALLED.swap(true, Ordering::SeqCst) {
            remove_temporaries();
            std::process::exit(SIGNAL_STATUS);
        }
        std::thread::spawn(|| {
            std::thread::sleep(SIGNAL_GRACE);
            remove_temporaries();
            std::process::exit(SIGNAL_STATUS);
        });
    });
}

/// Whether a signal asked the program to stop.
pub fn interrupted() -> bool {
    SIGNALLED.load(Ordering::Relaxed)
}

fn remove_temporaries() {
    let list = TEMPORARIES.lock().map(|l| l.clone()).unwrap_or_default();
    for p in list {
        let _ = std::fs::remove_file(p);
    }
}

fn register(path: &Path) {
    if let Ok(mut l) = TEMPORARIES.lock() {
        l.push(path.to_path_buf());
    }
}

fn unregister(path: &Path) {
    if let Ok(mut l) = TEMPORARIES.lock() {
        l.retain(|p| p != path);
    }
}

/// The file a path finally names: symlinks followed (a dangling one to the path it points to),
/// at most 40 deep.
fn resolve(path: &Path) -> Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let link = std::fs::read_link(&p)
                    .with_context(|| format!("cannot read the link {}", p.display()))?;
                p = match p.parent() {
                    Some(dir) if link.is_relative() => dir.join(link),
                    _ => link,
                };
            }
            _ => return Ok(p),
        }
    }
    bail!("the output {} is a loop of symlinks", path.display())
}

/// An output: standard output, a temporary file that becomes the target on [`Sink::commit`], or
/// a special file written in place.
pub enum Sink {
    /// Standard output: written as it comes (a failure ends the stream early, with an error).
    Stdout(io::Stdout),
    /// A file being written beside its target (its temporary registered for removal at a
    /// signal; a dropped one removes itself).
    File {
        /// The temporary file, buffered.
        temp: BufWriter<NamedTempFile>,
        /// Where it goes on success (symlinks resolved).
        target: PathBuf,
    },
    /// A path that is not a regular file (a device, a FIFO): written in place, as it comes.
    InPlace(BufWriter<File>),
}

impl Sink {
    /// Opens the output `path` (`None` or `-`: standard output), refusing any of `inputs`.
    pub fn open(path: Option<&Path>, inputs: &[&Path]) -> Result<Sink> {
        let Some(target) = path.filter(|p| !is_standard(Some(p))) else {
            return Ok(Sink::Stdout(io::stdout()));
        };
        refuse_overwriting_inputs(target, inputs)?;
        let target = &resolve(target)?;
        match std::fs::metadata(target) {
            Ok(m) if m.is_dir() => bail!("the output {} is a folder; give a file name", target.display()),
            Ok(m) if !m.is_file() => {
                let file = std::fs::OpenOptions::new()
                    .write(true)
                    .open(target)
                    .with_context(|| format!("cannot open the output {}", target.display()))?;
                return Ok(Sink::InPlace(BufWriter::with_capacity(1 << 16, file)));
            }
            _ => {}
        }
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        let name = target.file_name().map_or_else(|| "output".into(), |n| n.to_string_lossy().into_owned());
        let temp =
            tempfile::Builder::new().prefix(&format!(".{name}.pardyn-")).tempfile_in(dir).with_context(
                || format!("cannot create a temporary file in {} for {}", dir.display(), target.display()),
            )?;
        register(temp.path());
        // Blocks of rows larger than the buffer go straight to the file.
        Ok(Sink::File { temp: BufWriter::with_capacity(1 << 16, temp), target: target.to_path_buf() })
    }

    /// Puts the output in place: flushes standard output or a special file, or renames the
    /// temporary file over the target (keeping the permissions and, where the program may, the
    /// owner of a file it replaces; a new file gets rw-r--r--).
    pub fn commit(self) -> Result<()> {
        match self {
            Sink::Stdout(mut s) => Ok(s.flush()?),
            Sink::InPlace(mut f) => Ok(f.flush()?),
            Sink::File { temp, target } => {
                let temp = temp.into_inner().map_err(|e| e.into_error())?;
                let file = temp.as_file();
                file.sync_all().ok();
                let old = std::fs::metadata(&target).ok();
                if let Some(p) = old.as_ref().map(|m| m.permissions()).or_else(new_file_permissions) {
                    file.set_permissions(p).ok();
                }
                #[cfg(unix)]
                if let Some(m) = &old {
                    use std::os::unix::fs::MetadataExt;
                    // Only root may give a file away; otherwise the new file is the user's, as
                    // any file they write.
                    let _ = std::os::unix::fs::fchown(file, Some(m.uid()), Some(m.gid()));
                }
                unregister(temp.path());
                temp.persist(&target)
                    .map_err(|e| e.error)
                    .with_context(|| format!("cannot write {}", target.display()))?;
                Ok(())
            }
        }
    }
}

#[cfg(unix)]
fn new_file_permissions() -> Option<std::fs::Permissions> {
    use std::os::unix::fs::PermissionsExt;
    Some(std::fs::Permissions::from_mode(0o644))
}

#[cfg(not(unix))]
fn new_file_permissions() -> Option<std::fs::Permissions> {
    None
}

impl Write for Sink {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match self {
            Sink::Stdout(s) => s.write(buf),
            Sink::File { temp, .. } => temp.write(buf),
            Sink::InPlace(f) => f.write(buf),
        }
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        match self {
            Sink::Stdout(s) => s.write_all(buf),
            Sink::File { temp, .. } => temp.write_all(buf),
            Sink::InPlace(f) => f.write_all(buf),
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        match self {
            Sink::Stdout(s) => s.flush(),
            Sink::File { temp, .. } => temp.flush(),
            Sink::InPlace(f) => f.flush(),
        }
    }
}

/// Writes a whole file at once, atomically: `write` fills it, and it replaces `path` only if
/// `write` succeeds.
pub fn write_file(path: &Path, write: impl FnOnce(&mut Sink) -> Result<()>) -> Result<()> {
    let mut sink = Sink::open(Some(path), &[])?;
    write(&mut sink)?;
    sink.commit()
}
