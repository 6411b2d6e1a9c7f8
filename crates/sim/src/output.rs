//! Writing a run's output directory atomically: every file goes into a temporary directory next to
//! the target, which replaces the target only once everything is written. On failure the temporary
//! directory is removed and the target is left as it was.

use std::fs;
use std::io;
use std::path::{Path, PathBuf};

/// An output that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write '{}': {source}", path.display())]
pub struct OutputError {
    /// The file or directory concerned.
    pub path: PathBuf,
    /// The operating system's error.
    #[source]
    pub source: io::Error,
}

fn at(path: &Path) -> impl FnOnce(io::Error) -> OutputError + '_ {
    move |source| OutputError {
        path: path.to_owned(),
        source,
    }
}

/// A directory being filled; [`StagedDir::commit`] puts it in place, dropping it uncommitted
/// removes it.
#[derive(Debug)]
pub struct StagedDir {
    target: PathBuf,
    staging: PathBuf,
    committed: bool,
}

impl StagedDir {
    /// Creates the staging directory next to `target` (which need not exist yet).
    ///
    /// # Errors
    /// When the parent directory cannot be created or written.
    pub fn new(target: &Path) -> Result<Self, OutputError> {
        let target = if target.as_os_str().is_empty() {
            PathBuf::from(".")
        } else {
            target.to_owned()
        };
        let parent = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map_or_else(|| PathBuf::from("."), Path::to_owned);
        fs::create_dir_all(&parent).map_err(at(&parent))?;
        let name = target
            .file_name()
            .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
        let staging = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if staging.exists() {
            fs::remove_dir_all(&staging).map_err(at(&staging))?;
        }
        fs::create_dir(&staging).map_err(at(&staging))?;
        Ok(Self {
            target,
            staging,
            committed: false,
        })
    }

    /// The path of file `name` inside the staging directory.
    pub fn file(&self, name: &str) -> PathBuf {
        self.staging.join(name)
    }

    /// Writes `name` with `write` (a buffered file writer).
    ///
    /// # Errors
    /// Creation, write or flush failures, naming the file.
    pub fn write(
        &self,
        name: &str,
        write: impl FnOnce(&mut io::BufWriter<fs::File>) -> io::Result<()>,
    ) -> Result<(), OutputError> {
        let path = self.file(name);
        let file = fs::File::create(&path).map_err(at(&path))?;
        let mut buf = io::BufWriter::new(file);
        write(&mut buf)
            .and_then(|()| io::Write::flush(&mut buf))
            .map_err(at(&path))
    }

    /// Replaces the target directory with the staged one.
    ///
    /// # Errors
    /// When the target exists and is not a directory, or a rename fails (then the target is
    /// unchanged or, if only the final cleanup failed, complete).
    pub fn commit(mut self) -> Result<PathBuf, OutputError> {
        let old = self.staging.with_file_name(format!(
            ".{}.old-{}",
            self.target
                .file_name()
                .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned()),
            std::process::id()
        ));
        let existed = match fs::symlink_metadata(&self.target) {
            Ok(meta) if meta.is_dir() => true,
            Ok(_) => {
                return Err(OutputError {
                    path: self.target.clone(),
                    source: io::Error::new(
                        io::ErrorKind::AlreadyExists,
                        "exists and is not a directory",
                    ),
                })
            }
            Err(_) => false,
        };
        if existed {
            fs::rename(&self.target, &old).map_err(at(&self.target))?;
        }
        if let Err(source) = fs::rename(&self.staging, &self.target) {
            if existed {
                // Put the previous output back; nothing half-written stays.
                let _ = fs::rename(&old, &self.target);
            }
            return Err(OutputError {
                path: self.target.clone(),
                source,
            });
        }
        self.committed = true;
        if existed {
            fs::remove_dir_all(&old).map_err(at(&old))?;
        }
        Ok(self.target.clone())
    }
}

impl Drop for StagedDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.staging);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("sim-output-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).expect("temp dir");
        dir
    }

    #[test]
    fn commit_replaces_an_existing_directory_whole() {
        let root = scratch("replace");
        let target = root.join("out");
        fs::create_dir_all(&target).expect("old out");
        fs::write(target.join("stale.txt"), "old").expect("old file");
        let staged = StagedDir::new(&target).expect("staging");
        staged
            .write("a.txt", |w| io::Write::write_all(w, b"new"))
            .expect("write");
        staged.commit().expect("commit");
        assert_eq!(
            fs::read_to_string(target.join("a.txt")).expect("a.txt"),
            "new"
        );
        assert!(!target.join("stale.txt").exists());
        assert_eq!(
            fs::read_dir(&root).expect("root").count(),
            1,
            "no staging or old directory left"
        );
        fs::remove_dir_all(&root).expect("cleanup");
    }

    #[test]
    fn dropping_uncommitted_leaves_nothing() {
        let root = scratch("drop");
        let target = root.join("out");
        {
            let staged = StagedDir::new(&target).expect("staging");
            staged
                .write("a.txt", |w| io::Write::write_all(w, b"x"))
                .expect("write");
        }
        assert_eq!(fs::read_dir(&root).expect("root").count(), 0);
        fs::remove_dir_all(&root).expect("cleanup");
    }
}
