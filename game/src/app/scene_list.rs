//! The scenes the number keys switch between: the `.ron` files of a
//! folder, sorted by file name.

use std::path::{Path, PathBuf};

/// Scene files, sorted; key 1 is the first.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct SceneList {
    files: Vec<PathBuf>,
}

impl SceneList {
    /// The `.ron` files in `dir`; empty when the folder cannot be read.
    pub fn in_dir(dir: &Path) -> Self {
        let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
            .map(|entries| {
                entries
                    .filter_map(|entry| entry.ok().map(|entry| entry.path()))
                    .filter(|path| path.extension().is_some_and(|ext| ext == "ron"))
                    .collect()
            })
            .unwrap_or_default();
        files.sort();
        Self { files }
    }

    /// The `index`-th file (0-based), if there are that many.
    pub fn get(&self, index: usize) -> Option<&Path> {
        self.files.get(index).map(PathBuf::as_path)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_the_shipped_scenes_sorted() {
        let list = SceneList::in_dir(&Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/scenes"));
        let names: Vec<String> = (0..9)
            .filter_map(|i| list.get(i))
            .map(|path| path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default())
            .collect();
        assert_eq!(names.first().map(String::as_str), Some("dam_break_2d.ron"));
        assert!(names.windows(2).all(|pair| pair[0] < pair[1]), "{names:?}");
        assert!(names.iter().all(|name| name.ends_with(".ron")));
        assert!(SceneList::in_dir(Path::new("/no/such/folder")).get(0).is_none());
    }
}
