//! The output files, written into a staging directory and moved into place
//! only once every profile has succeeded.

use std::path::{Path, PathBuf};

use super::AppError;

/// Files written into a staging directory inside the output directory, moved
/// into place by [`Staging::commit`]; dropped uncommitted, it removes the
/// staging directory (and the output directory if it created it and it is
/// empty).
pub(super) struct Staging {
    out: PathBuf,
    dir: PathBuf,
    created_out: bool,
    names: Vec<String>,
    committed: bool,
}

impl Staging {
    pub(super) fn new(out: &Path) -> Result<Self, AppError> {
        let io = |action, path: &Path| {
            let path = path.to_path_buf();
            move |source| AppError::Io {
                action,
                path,
                source,
            }
        };
        let created_out = !out.exists();
        std::fs::create_dir_all(out).map_err(io("create the output directory", out))?;
        let nanos = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(0, |d| d.subsec_nanos());
        let dir = out.join(format!(".brick_rod-staging-{}-{nanos}", std::process::id()));
        let staging = Staging {
            out: out.to_path_buf(),
            dir: dir.clone(),
            created_out,
            names: Vec::new(),
            committed: false,
        };
        std::fs::create_dir(&dir).map_err(io("create the staging directory", &dir))?;
        Ok(staging)
    }

    /// The staging path of the output file `name`.
    pub(super) fn file(&mut self, name: String) -> PathBuf {
        let path = self.dir.join(&name);
        self.names.push(name);
        path
    }

    /// Moves every staged file into the output directory.
    pub(super) fn commit(mut self) -> Result<Vec<PathBuf>, AppError> {
        let mut files = Vec::new();
        for name in &self.names {
            let (from, to) = (self.dir.join(name), self.out.join(name));
            std::fs::rename(&from, &to).map_err(|source| AppError::Io {
                action: "move into place",
                path: to.clone(),
                source,
            })?;
            files.push(to);
        }
        std::fs::remove_dir(&self.dir).map_err(|source| AppError::Io {
            action: "remove the staging directory",
            path: self.dir.clone(),
            source,
        })?;
        self.committed = true;
        Ok(files)
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.dir);
            if self.created_out {
                // Only succeeds when empty: never removes anything else.
                let _ = std::fs::remove_dir(&self.out);
            }
        }
    }
}
