//! Files that are either whole or absent: each is written under a
//! temporary name beside its final one, flushed to the disk, then renamed
//! over it (a rename within a folder is atomic on POSIX file systems). A
//! run killed or a disk filled mid-write leaves at most a `.STEM.partial.EXT`
//! file, never a truncated file under the final name.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::OutputError;

/// The temporary name of `path`: `.STEM.partial.EXT` in the same folder
/// (the extension kept, for encoders that choose the format by it).
pub fn partial_path(path: &Path) -> PathBuf {
    let part = |p: Option<&std::ffi::OsStr>| p.map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    match path.extension() {
        Some(ext) => path.with_file_name(format!(".{}.partial.{}", part(path.file_stem()), part(Some(ext)))),
        None => path.with_file_name(format!(".{}.partial", part(path.file_name()))),
    }
}

/// Writes `path` through a buffered writer given to `write`, atomically.
pub fn write_file(path: &Path, write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>) -> Result<(), OutputError> {
    write_via(path, |partial| {
        let written = (|| {
            let mut out = BufWriter::new(File::create(partial)?);
            write(&mut out)?;
            out.into_inner().map_err(|e| e.into_error())?.sync_all()
        })();
        written.map_err(OutputError::at(path))
    })
}

/// Writes `bytes` to `path`, atomically.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_file(path, |out| out.write_all(bytes))
}

/// Lets `write` make the file at the temporary path (for encoders that take
/// a path), then renames it to `path`; on failure the partial file is removed.
pub fn write_via<E: From<OutputError>>(path: &Path, write: impl FnOnce(&Path) -> Result<(), E>) -> Result<(), E> {
    let partial = partial_path(path);
    let result =
        write(&partial).and_then(|()| std::fs::rename(&partial, path).map_err(|e| OutputError::at(path)(e).into()));
    if result.is_err() {
        let _ = std::fs::remove_file(&partial);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failed_write_leaves_neither_the_file_nor_its_partial() {
        let dir = std::env::temp_dir().join(format!("sph-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("f.csv");
        write_file(&path, |out| writeln!(out, "a,b")).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "a,b\n");
        // a writer failing half-way: the old file stays whole, no partial is left
        let failed = write_file(&path, |out| {
            writeln!(out, "c,d")?;
            Err(std::io::Error::other("disk full"))
        });
        assert!(failed.unwrap_err().to_string().contains("disk full"));
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "a,b\n");
        assert!(!partial_path(&path).exists());
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
