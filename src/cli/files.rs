//! Where the command line reads and writes: standard streams for `-` (or no option), files
//! otherwise, and never at the cost of the user's data.
//!
//! A file output is written to a temporary file beside the target and renamed over it only when
//! the command has succeeded ([`Sink::commit`]). A failure, a panic or a kill leaves the previous
//! file as it was (a kill may leave the hidden temporary `.NAME.pardyn-XXXXXX` beside it). An output
//! that is one of the command's inputs — the same path, a symlink or a hard link to it — is refused
//! before anything is opened for writing.

use std::fs::File;
use std::io::{self, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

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

/// An output: standard output, or a temporary file that becomes the target on [`Sink::commit`].
pub enum Sink {
    /// Standard output: written as it comes (a failure ends the stream early, with an error).
    Stdout(io::Stdout),
    /// A file being written beside its target.
    File {
        /// The temporary file, buffered.
        temp: BufWriter<NamedTempFile>,
        /// Where it goes on success.
        target: PathBuf,
    },
}

impl Sink {
    /// Opens the output `path` (`None` or `-`: standard output), refusing any of `inputs`.
    pub fn open(path: Option<&Path>, inputs: &[&Path]) -> Result<Sink> {
        let Some(target) = path.filter(|p| !is_standard(Some(p))) else {
            return Ok(Sink::Stdout(io::stdout()));
        };
        refuse_overwriting_inputs(target, inputs)?;
        if target.is_dir() {
            bail!("the output {} is a folder; give a file name", target.display());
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
        // Blocks of rows larger than the buffer go straight to the file.
        Ok(Sink::File { temp: BufWriter::with_capacity(1 << 16, temp), target: target.to_path_buf() })
    }

    /// Puts the output in place: flushes standard output, or renames the temporary file over the
    /// target (keeping the permissions of a file it replaces; a new file gets rw-r--r--).
    pub fn commit(self) -> Result<()> {
        match self {
            Sink::Stdout(mut s) => Ok(s.flush()?),
            Sink::File { temp, target } => {
                let temp = temp.into_inner().map_err(|e| e.into_error())?;
                temp.as_file().sync_all().ok();
                let permissions = match std::fs::metadata(&target) {
                    Ok(m) => Some(m.permissions()),
                    Err(_) => new_file_permissions(),
                };
                if let Some(p) = permissions {
                    temp.as_file().set_permissions(p).ok();
                }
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
        }
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        match self {
            Sink::Stdout(s) => s.write_all(buf),
            Sink::File { temp, .. } => temp.write_all(buf),
        }
    }
    fn flush(&mut self) -> io::Result<()> {
        match self {
            Sink::Stdout(s) => s.flush(),
            Sink::File { temp, .. } => temp.flush(),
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
