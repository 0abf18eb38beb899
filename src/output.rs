//! Writing output files so that none is lost or left half written.
//!
//! Every file is written to a temporary file beside its target (same directory, so same file
//! system) and renamed over the target only once every byte has been written, flushed and
//! synced. A failed write (a full disk, a quota) leaves the old file untouched and removes the
//! temporary; two writers of one path never interleave (each renames its own whole file: the
//! last rename wins). [`refuse_input`] keeps an output from replacing one of the run's inputs.

use std::fmt;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// An output file being written: a temporary beside the target, renamed over it by
/// [`AtomicFile::commit`]. Dropped without a commit, the temporary is removed and the target
/// is left as it was.
pub struct AtomicFile {
    target: PathBuf,
    writer: io::BufWriter<tempfile::NamedTempFile>,
}

impl AtomicFile {
    /// Creates the temporary for `target` in its directory (which must exist:
    /// [`create_parent`] makes it).
    pub fn create(target: &Path) -> io::Result<AtomicFile> {
        let dir = match target.parent().filter(|d| !d.as_os_str().is_empty()) {
            Some(d) => d.to_path_buf(),
            None => PathBuf::from("."),
        };
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        // A hidden name that says what it is, should a crash leave it behind.
        let tmp = tempfile::Builder::new().prefix(&format!(".{name}.")).suffix(".tmp").tempfile_in(dir)?;
        Ok(AtomicFile { target: target.to_path_buf(), writer: io::BufWriter::with_capacity(1 << 16, tmp) })
    }

    /// The file this will replace.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Writes what is buffered and waits until the temporary's data is on disk (a long
    /// writer's way to spread the work of [`AtomicFile::commit`]'s sync over its run).
    pub fn sync_data(&mut self) -> io::Result<()> {
        self.writer.flush()?;
        self.writer.get_ref().as_file().sync_data()
    }

    /// Flushes, syncs and renames the temporary over the target.
    pub fn commit(self) -> io::Result<()> {
        let tmp = self.writer.into_inner().map_err(io::IntoInnerError::into_error)?;
        // Data on disk before the rename: a crash never leaves a renamed, empty file.
        tmp.as_file().sync_all()?;
        tmp.persist(&self.target).map_err(|e| e.error)?;
        Ok(())
    }
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer.write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.writer.write_all(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.writer.flush()
    }
}

/// Creates the directory `path` is in, when missing (the program's default outputs go to
/// `vdcgen-out/`).
pub fn create_parent(path: &Path) -> io::Result<()> {
    match path.parent().filter(|d| !d.as_os_str().is_empty()) {
        Some(d) => std::fs::create_dir_all(d),
        None => Ok(()),
    }
}

/// Writes `bytes` to `path` through an [`AtomicFile`].
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes)?;
    f.commit()
}

/// An output path that names one of the run's input files.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputIsInput {
    /// The output as given.
    pub output: PathBuf,
    /// The input it names.
    pub input: PathBuf,
}

impl fmt::Display for OutputIsInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "the output {} is the input {}: refusing to overwrite it (choose another output path)",
            self.output.display(),
            self.input.display()
        )
    }
}

impl std::error::Error for OutputIsInput {}

/// Refuses `output` when it is the same file as one of `inputs` (hard links and symbolic links
/// included: the files are compared by device and inode where the output exists).
pub fn refuse_input<'a>(
    output: &Path,
    inputs: impl IntoIterator<Item = &'a Path>,
) -> Result<(), OutputIsInput> {
    for input in inputs {
        if same_file(output, input) {
            return Err(OutputIsInput { output: output.to_path_buf(), input: input.to_path_buf() });
        }
    }
    Ok(())
}

/// Whether two paths name one existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
        false
    }
    #[cfg(not(unix))]
    {
        match (std::fs::canonicalize(a), std::fs::canonicalize(b)) {
            (Ok(x), Ok(y)) => x == y,
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("vdcgen-output-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn an_uncommitted_file_leaves_the_old_one_and_no_temporary() {
        let d = dir("drop");
        let p = d.join("a.csv");
        std::fs::write(&p, "old").unwrap();
        {
            let mut f = AtomicFile::create(&p).unwrap();
            f.write_all(b"new, half written").unwrap();
        }
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1, "the temporary is removed");
        write_atomic(&p, b"new").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn an_output_that_is_an_input_is_refused_also_through_a_link() {
        let d = dir("input");
        let p = d.join("m.yaml");
        std::fs::write(&p, "x").unwrap();
        let other = d.join("other.rs");
        assert!(refuse_input(&other, [p.as_path()]).is_ok(), "a new file is not an input");
        let dotted = d.join(".").join("m.yaml");
        assert!(refuse_input(&dotted, [p.as_path()]).is_err());
        #[cfg(unix)]
        {
            let link = d.join("link.yaml");
            std::os::unix::fs::symlink(&p, &link).unwrap();
            let e = refuse_input(&link, [p.as_path()]).unwrap_err();
            assert!(e.to_string().contains("refusing to overwrite"), "{e}");
        }
        std::fs::remove_dir_all(&d).unwrap();
    }
}
