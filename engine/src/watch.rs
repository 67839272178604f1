//! Live editing's first half: a thread (the `notify` crate's, inotify on
//! Linux) that watches folders and sends [`FileChanged`] through the event
//! manager's thread-safe [`EventSender`] for every file written, created or
//! moved into them. What a change means is the app's to decide.

use std::path::{Path, PathBuf};

use notify::event::{AccessKind, AccessMode, EventKind, ModifyKind};
use notify::{RecommendedWatcher, RecursiveMode, Watcher};

use crate::event::EventSender;

/// A file in a watched folder was written, created or moved there. Editors
/// save in several writes: one save may send several of these.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FileChanged {
    pub path: PathBuf,
}

/// Why a folder cannot be watched.
#[derive(Debug, thiserror::Error)]
#[error("cannot watch {path}: {source}")]
pub struct WatchError {
    pub path: PathBuf,
    source: notify::Error,
}

/// Watches folders (not their subfolders) until dropped.
pub struct FileWatcher {
    watcher: RecommendedWatcher,
    folders: Vec<PathBuf>,
}

impl FileWatcher {
    /// Starts the watching thread; changes go to `sender`.
    pub fn new(sender: EventSender) -> Result<Self, WatchError> {
        let watcher = notify::recommended_watcher(move |result: notify::Result<notify::Event>| {
            let Ok(event) = result else { return };
            if is_change(&event.kind) {
                for path in event.paths {
                    // the app is gone when this fails; there is nobody to tell
                    let _ = sender.send(FileChanged { path });
                }
            }
        })
        .map_err(|source| WatchError { path: PathBuf::new(), source })?;
        Ok(Self { watcher, folders: Vec::new() })
    }

    /// Watches `folder` too (once, however often it is asked).
    pub fn watch(&mut self, folder: &Path) -> Result<(), WatchError> {
        let folder = if folder.as_os_str().is_empty() { Path::new(".") } else { folder };
        if self.folders.iter().any(|watched| watched == folder) {
            return Ok(());
        }
        self.watcher
            .watch(folder, RecursiveMode::NonRecursive)
            .map_err(|source| WatchError { path: folder.to_path_buf(), source })?;
        self.folders.push(folder.to_path_buf());
        Ok(())
    }

    /// The folders watched.
    pub fn folders(&self) -> &[PathBuf] {
        &self.folders
    }
}

/// Whether an event can mean new contents: data written (or the file closed
/// after writing), a file created, or one moved into place.
fn is_change(kind: &EventKind) -> bool {
    match kind {
        EventKind::Create(_) => true,
        EventKind::Modify(ModifyKind::Metadata(_)) => false,
        EventKind::Modify(_) => true,
        EventKind::Access(AccessKind::Close(AccessMode::Write)) => true,
        _ => false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::event::EventManager;
    use std::time::{Duration, Instant};

    #[test]
    fn a_written_file_arrives_as_an_event_from_the_watching_thread() {
        let dir = std::env::temp_dir().join(format!("engine-watch-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut events = EventManager::new();
        let mut changes = events.reader::<FileChanged>();
        let mut watcher = FileWatcher::new(events.sender()).expect("a watcher");
        watcher.watch(&dir).expect("the folder is watched");
        watcher.watch(&dir).expect("twice is once");
        assert_eq!(watcher.folders().len(), 1);
        let file = dir.join("scene.ron");
        std::fs::write(&file, "Scene()").unwrap();
        let deadline = Instant::now() + Duration::from_secs(10);
        let mut seen = Vec::new();
        while seen.is_empty() && Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(20));
            events.update(Duration::MAX);
            seen.extend(changes.read(&events).map(|change| change.path.clone()));
        }
        assert!(seen.contains(&file), "{seen:?}");
        assert!(watcher.watch(&dir.join("no-such-folder")).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }
}
