//! A set of generated `.m` files.

use std::path::Path;

use crate::error::MatlabError;

/// One generated file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MatlabFile {
    /// File name, e.g. `pendulum.m`.
    pub name: String,
    /// Its text.
    pub contents: String,
}

/// The files that make up one generated function (the main file first, then any overflow parts).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct MatlabFiles {
    files: Vec<MatlabFile>,
}

impl MatlabFiles {
    /// Adds a file.
    pub fn push(&mut self, name: String, contents: String) {
        self.files.push(MatlabFile { name, contents });
    }

    /// Appends all files of `other`.
    pub fn extend(&mut self, other: MatlabFiles) {
        self.files.extend(other.files);
    }

    /// The files, main file first.
    pub fn files(&self) -> &[MatlabFile] {
        &self.files
    }

    /// Writes every file into `dir` (created if needed).
    ///
    /// # Errors
    /// [`MatlabError::Io`] naming the file that could not be written.
    pub fn write_to(&self, dir: &Path) -> Result<(), MatlabError> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| MatlabError::Io { path, source }
        };
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        for f in &self.files {
            let path = dir.join(&f.name);
            std::fs::write(&path, &f.contents).map_err(io(&path))?;
        }
        Ok(())
    }
}
