//! Writing a run's files without ever touching anything else.
//!
//! An output directory may hold the user's own files (`cbf run --out .`, or a directory of notes
//! next to the results), so nothing here deletes, empties or replaces a directory. Each output
//! file is written whole under a temporary name next to its final name, in the same directory
//! (`.cbf-PID-N.NAME`, created with `O_EXCL`, so it can never be someone else's file), flushed to
//! disk (`fsync`), and only then renamed over its final name, which replaces that one file
//! atomically. A [`Staging`] collects the files of one run and renames them all together at the
//! end ([`Staging::commit`]), after every one of them is complete; until then the previous
//! outputs stay as they were, byte for byte.
//!
//! On any error (or when a [`Staging`] is dropped without being committed) its temporary files
//! are removed, and so are the directories it created for the outputs if they are still empty.
//! A process killed part-way can leave its hidden temporaries behind (it gets no chance to clean
//! up), but never a half-written file under a final name.

use std::collections::HashSet;
use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// An output that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write '{}': {source}", path.display())]
pub struct OutputError {
    /// The file or directory concerned.
    pub path: PathBuf,
    /// The operating system's error (or a description of what is in the way, kind
    /// [`io::ErrorKind::AlreadyExists`], [`io::ErrorKind::NotADirectory`],
    /// [`io::ErrorKind::IsADirectory`] or [`io::ErrorKind::InvalidInput`]).
    #[source]
    pub source: io::Error,
}

impl OutputError {
    fn new(path: &Path, kind: io::ErrorKind, what: &str) -> Self {
        Self {
            path: path.to_owned(),
            source: io::Error::new(kind, what.to_owned()),
        }
    }
}

fn at(path: &Path) -> impl FnOnce(io::Error) -> OutputError + '_ {
    move |source| OutputError {
        path: path.to_owned(),
        source,
    }
}

/// One staged file: its temporary name and the name it takes on commit.
#[derive(Debug)]
struct Staged {
    temp: PathBuf,
    target: PathBuf,
    /// Directory and file name of `target`, the directory canonicalized, to catch one target
    /// staged twice under two spellings.
    key: (PathBuf, std::ffi::OsString),
}

/// The output files of one run, each in a temporary file next to its final name until
/// [`Staging::commit`] puts them all in place. Dropping it uncommitted removes the temporaries
/// (and the directories [`Staging::prepare_dir`] created, if still empty).
#[derive(Debug, Default)]
pub struct Staging {
    files: Vec<Staged>,
    /// Directories created by [`Staging::prepare_dir`], outermost first.
    created: Vec<PathBuf>,
    committed: bool,
    counter: usize,
}

impl Staging {
    /// An empty staging.
    pub fn new() -> Self {
        Self::default()
    }

    /// Makes `dir` a directory that files can be written into: creates it and any missing
    /// parent, checks that it is a directory, and that a file can be created in it (a hidden
    /// probe file, removed at once). Directories created here are removed again when the staging
    /// is dropped uncommitted and they are still empty.
    ///
    /// # Errors
    /// An empty path ([`io::ErrorKind::InvalidInput`]), a path that exists and is not a directory
    /// ([`io::ErrorKind::NotADirectory`]), a directory that cannot be created or written into.
    pub fn prepare_dir(&mut self, dir: &Path) -> Result<(), OutputError> {
        if dir.as_os_str().is_empty() {
            return Err(OutputError::new(
                dir,
                io::ErrorKind::InvalidInput,
                "empty path",
            ));
        }
        let mut missing = Vec::new();
        for ancestor in dir.ancestors().filter(|a| !a.as_os_str().is_empty()) {
            match fs::symlink_metadata(ancestor) {
                Err(e) if e.kind() == io::ErrorKind::NotFound => missing.push(ancestor.to_owned()),
                _ => break,
            }
        }
        let created_before = self.created.len();
        // Record before creating, so that a partial failure still cleans up what it made.
        self.created.extend(missing.into_iter().rev());
        if let Err(e) = fs::create_dir_all(dir) {
            return Err(match fs::metadata(dir) {
                Ok(meta) if !meta.is_dir() => not_a_directory(dir),
                _ => OutputError {
                    path: dir.to_owned(),
                    source: e,
                },
            });
        }
        match fs::metadata(dir) {
            Ok(meta) if meta.is_dir() => {}
            Ok(_) => return Err(not_a_directory(dir)),
            Err(e) => return Err(at(dir)(e)),
        }
        if self.created.len() == created_before {
            // An existing directory: make sure a file can be created in it, before a long run.
            let (probe, file) = self.create_unique(dir, "probe")?;
            drop(file);
            fs::remove_file(&probe).map_err(at(&probe))?;
        }
        Ok(())
    }

    /// Creates the temporary file for `target` (in `target`'s directory, which must exist) and
    /// returns it, open for writing; [`Staging::commit`] renames it to `target`.
    ///
    /// # Errors
    /// A `target` without a file name, or staged already ([`io::ErrorKind::InvalidInput`]), an
    /// existing directory at `target` ([`io::ErrorKind::IsADirectory`]), or the creation's error.
    pub fn create(&mut self, target: &Path) -> Result<fs::File, OutputError> {
        let (Some(name), Some(parent)) = (target.file_name(), target.parent()) else {
            return Err(OutputError::new(
                target,
                io::ErrorKind::InvalidInput,
                "not a file name",
            ));
        };
        let dir = if parent.as_os_str().is_empty() {
            Path::new(".")
        } else {
            parent
        };
        let key = (fs::canonicalize(dir).map_err(at(dir))?, name.to_os_string());
        if self.files.iter().any(|f| f.key == key) {
            return Err(OutputError::new(
                target,
                io::ErrorKind::InvalidInput,
                "the same file is to be written twice by this run",
            ));
        }
        refuse_directory(target)?;
        let (temp, file) = self.create_unique(dir, &name.to_string_lossy())?;
        self.files.push(Staged {
            temp,
            target: target.to_owned(),
            key,
        });
        Ok(file)
    }

    /// Stages `target` with the bytes `write` puts into a buffered writer.
    ///
    /// # Errors
    /// Those of [`Staging::create`], and write or flush failures, naming the file.
    pub fn write(
        &mut self,
        target: &Path,
        write: impl FnOnce(&mut io::BufWriter<fs::File>) -> io::Result<()>,
    ) -> Result<(), OutputError> {
        let file = self.create(target)?;
        let mut buf = io::BufWriter::new(file);
        write(&mut buf)
            .and_then(|()| buf.flush())
            .map_err(at(target))
    }

    /// Creates the temporary file for `target`, like [`Staging::create`], and gives its path, for
    /// writers that take a path (the plots): they may overwrite it, it is this staging's own file.
    ///
    /// # Errors
    /// Those of [`Staging::create`].
    pub fn create_path(&mut self, target: &Path) -> Result<PathBuf, OutputError> {
        drop(self.create(target)?);
        Ok(self.files[self.files.len() - 1].temp.clone())
    }

    /// The final names staged so far, in staging order.
    pub fn targets(&self) -> impl ExactSizeIterator<Item = &Path> + '_ {
        self.files.iter().map(|f| f.target.as_path())
    }

    /// Puts every staged file in place: checks first that no final name is a directory, flushes
    /// every temporary file to disk, then renames each over its final name (replacing that file,
    /// or a symbolic link itself, never what a link points to) and flushes the directories.
    ///
    /// # Errors
    /// When a final name is a directory (then nothing was renamed), or a flush or rename fails
    /// (then the files renamed before it are in place and whole, the others are as they were).
    pub fn commit(mut self) -> Result<Vec<PathBuf>, OutputError> {
        for f in &self.files {
            refuse_directory(&f.target)?;
        }
        for f in &self.files {
            fs::OpenOptions::new()
                .write(true)
                .open(&f.temp)
                .and_then(|file| file.sync_all())
                .map_err(at(&f.target))?;
        }
        let mut dirs = HashSet::new();
        let mut written = Vec::with_capacity(self.files.len());
        while !self.files.is_empty() {
            let f = &self.files[0];
            fs::rename(&f.temp, &f.target).map_err(at(&f.target))?;
            let f = self.files.remove(0);
            dirs.insert(f.key.0);
            written.push(f.target);
        }
        self.committed = true;
        for dir in dirs {
            sync_dir(&dir).map_err(at(&dir))?;
        }
        Ok(written)
    }

    /// Creates `dir/.cbf-PID-N.NAME`, a name no other file has (`create_new`).
    fn create_unique(
        &mut self,
        dir: &Path,
        name: &str,
    ) -> Result<(PathBuf, fs::File), OutputError> {
        loop {
            let path = dir.join(format!(
                ".cbf-{}-{}.{name}",
                std::process::id(),
                self.counter
            ));
            self.counter += 1;
            match fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(file) => return Ok((path, file)),
                // A leftover of an earlier process with this id: take the next number.
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists && self.counter < 1000 => {}
                Err(e) => return Err(at(dir)(e)),
            }
        }
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        for f in &self.files {
            let _ = fs::remove_file(&f.temp);
        }
        if !self.committed {
            // Innermost first; `remove_dir` only removes an empty directory.
            for dir in self.created.iter().rev() {
                let _ = fs::remove_dir(dir);
            }
        }
    }
}

fn not_a_directory(path: &Path) -> OutputError {
    OutputError::new(
        path,
        io::ErrorKind::NotADirectory,
        "exists and is not a directory",
    )
}

/// An error when `target` is an existing directory (a file is never renamed over one).
fn refuse_directory(target: &Path) -> Result<(), OutputError> {
    match fs::symlink_metadata(target) {
        Ok(meta) if meta.is_dir() => Err(OutputError::new(
            target,
            io::ErrorKind::IsADirectory,
            "is a directory",
        )),
        _ => Ok(()),
    }
}

/// Flushes a directory's entries (the renames) to disk; a no-op where directories cannot be
/// opened as files.
fn sync_dir(dir: &Path) -> io::Result<()> {
    #[cfg(unix)]
    {
        fs::File::open(dir)?.sync_all()
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        Ok(())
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

    fn names(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .expect("dir")
            .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn commit_replaces_only_the_staged_files() {
        let root = scratch("replace");
        let target = root.join("out");
        fs::create_dir_all(&target).expect("old out");
        fs::write(target.join("mine.txt"), "the user's").expect("user file");
        fs::write(target.join("a.txt"), "old").expect("old output");
        let mut staged = Staging::new();
        staged.prepare_dir(&target).expect("prepare");
        staged
            .write(&target.join("a.txt"), |w| w.write_all(b"new"))
            .expect("write");
        staged
            .write(&target.join("b.txt"), |w| w.write_all(b"b"))
            .expect("write");
        assert_eq!(
            fs::read_to_string(target.join("a.txt")).expect("a"),
            "old",
            "nothing in place before the commit"
        );
        let written = staged.commit().expect("commit");
        assert_eq!(written, [target.join("a.txt"), target.join("b.txt")]);
        assert_eq!(fs::read_to_string(target.join("a.txt")).expect("a"), "new");
        assert_eq!(
            fs::read_to_string(target.join("mine.txt")).expect("mine"),
            "the user's"
        );
        assert_eq!(
            names(&target),
            ["a.txt", "b.txt", "mine.txt"],
            "no temporaries"
        );
        fs::remove_dir_all(&root).expect("cleanup");
    }

    #[test]
    fn dropping_uncommitted_leaves_nothing_new() {
        let root = scratch("drop");
        fs::write(root.join("keep.txt"), "x").expect("user file");
        let target = root.join("new/deeper/out");
        {
            let mut staged = Staging::new();
            staged.prepare_dir(&target).expect("prepare");
            staged
                .write(&target.join("a.txt"), |w| w.write_all(b"x"))
                .expect("write");
            assert!(target.is_dir());
        }
        assert_eq!(names(&root), ["keep.txt"], "created directories removed");
        fs::remove_dir_all(&root).expect("cleanup");
    }

    #[test]
    fn a_directory_in_the_way_fails_before_any_rename() {
        let root = scratch("dir-in-way");
        fs::write(root.join("a.txt"), "old a").expect("old a");
        fs::create_dir(root.join("b.txt")).expect("a directory named b.txt");
        let mut staged = Staging::new();
        staged.prepare_dir(&root).expect("prepare");
        staged
            .write(&root.join("a.txt"), |w| w.write_all(b"new a"))
            .expect("write");
        let e = staged
            .create(&root.join("b.txt"))
            .expect_err("a directory is refused");
        assert_eq!(e.source.kind(), io::ErrorKind::IsADirectory);
        drop(staged);
        assert_eq!(fs::read_to_string(root.join("a.txt")).expect("a"), "old a");
        assert_eq!(names(&root), ["a.txt", "b.txt"]);
        fs::remove_dir_all(&root).expect("cleanup");
    }

    #[test]
    fn bad_directories_and_doubles_are_refused() {
        let root = scratch("refused");
        fs::write(root.join("file"), "x").expect("a file");
        let mut staged = Staging::new();
        let kind = |r: Result<(), OutputError>| r.expect_err("refused").source.kind();
        assert_eq!(
            kind(staged.prepare_dir(Path::new(""))),
            io::ErrorKind::InvalidInput
        );
        assert_eq!(
            kind(staged.prepare_dir(&root.join("file"))),
            io::ErrorKind::NotADirectory
        );
        assert!(staged.prepare_dir(&root.join("file/sub")).is_err());
        staged.prepare_dir(&root).expect("prepare");
        staged.create(&root.join("x.txt")).expect("first");
        let twice = staged
            .create(&root.join(".").join("x.txt"))
            .expect_err("the same file twice");
        assert_eq!(twice.source.kind(), io::ErrorKind::InvalidInput);
        drop(staged);
        assert_eq!(names(&root), ["file"]);
        fs::remove_dir_all(&root).expect("cleanup");
    }
}
