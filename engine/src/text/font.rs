//! The one TrueType font the app's text is drawn in (chart labels, the
//! frame's overlay), found at run time so that no fontconfig or system font
//! library is needed, read once per process.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The environment variable naming the TTF file to use. When it is set, only
/// that file is tried.
pub const FONT_ENV: &str = "SPH_FONT";

/// Where a TTF is looked for, in this order, when [`FONT_ENV`] is not set:
/// DejaVu Sans as Debian/Ubuntu (`fonts-dejavu-core`, which
/// `tools/setup.sh` installs), Fedora and Arch place it, then Liberation Sans,
/// then the macOS and Windows system fonts.
pub const FONT_PATHS: [&str; 7] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu-sans-fonts/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/usr/share/fonts/liberation-sans/LiberationSans-Regular.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
    "C:\\Windows\\Fonts\\arial.ttf",
];

/// A font file read into memory for the rest of the process.
#[derive(Debug, Clone, Copy)]
pub struct FontFile {
    pub path: &'static Path,
    pub bytes: &'static [u8],
}

static FONT: OnceLock<Result<FontFile, String>> = OnceLock::new();

/// The process's font, or a one-line reason why there is none (without a
/// font, text is left out and everything else is drawn). The first call
/// looks for it; later calls give the same answer.
pub fn app_font() -> Result<FontFile, &'static str> {
    FONT.get_or_init(|| {
        let chosen = std::env::var_os(FONT_ENV).map(PathBuf::from);
        load(chosen.as_deref(), &FONT_PATHS.map(Path::new))
    })
    .as_ref()
    .copied()
    .map_err(String::as_str)
}

/// Finds the font (see [`find`]) and checks that it parses.
fn load(chosen: Option<&Path>, candidates: &[&Path]) -> Result<FontFile, String> {
    let (path, bytes) = find(chosen, candidates)?;
    if ab_glyph::FontRef::try_from_slice(&bytes).is_err() {
        return Err(format!("{} is not a TrueType/OpenType font", path.display()));
    }
    // text renderers keep `&'static [u8]`: the bytes live as long as the process
    Ok(FontFile { path: Box::leak(path.into_boxed_path()), bytes: Box::leak(bytes.into_boxed_slice()) })
}

/// The font file and its bytes: `chosen` (the value of [`FONT_ENV`]) when
/// given, else the first of `candidates` that can be read.
fn find(chosen: Option<&Path>, candidates: &[&Path]) -> Result<(PathBuf, Vec<u8>), String> {
    if let Some(path) = chosen {
        return std::fs::read(path)
            .map(|bytes| (path.to_path_buf(), bytes))
            .map_err(|e| format!("{FONT_ENV}={}: cannot read the font ({e})", path.display()));
    }
    candidates
        .iter()
        .find_map(|path| std::fs::read(path).ok().map(|bytes| (path.to_path_buf(), bytes)))
        .ok_or_else(|| format!("no TTF font found (set {FONT_ENV} to a .ttf file or install fonts-dejavu-core)"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_path(name: &str) -> PathBuf {
        std::env::temp_dir().join(format!("engine_font_{}_{name}", std::process::id()))
    }

    #[test]
    fn find_takes_the_first_readable_candidate() {
        let missing = temp_path("missing.ttf");
        let first = temp_path("first.ttf");
        let second = temp_path("second.ttf");
        std::fs::write(&first, b"first").unwrap();
        std::fs::write(&second, b"second").unwrap();
        let (path, bytes) = find(None, &[&missing, &first, &second]).unwrap();
        assert_eq!((path, bytes), (first.clone(), b"first".to_vec()));
        std::fs::remove_file(first).unwrap();
        std::fs::remove_file(second).unwrap();
    }

    #[test]
    fn the_chosen_font_is_the_only_one_tried() {
        let missing = temp_path("chosen_missing.ttf");
        let present = temp_path("present.ttf");
        std::fs::write(&present, b"present").unwrap();
        let notice = find(Some(&missing), &[&present]).unwrap_err();
        assert!(notice.starts_with(&format!("{FONT_ENV}={}", missing.display())), "{notice}");
        std::fs::remove_file(present).unwrap();
    }

    #[test]
    fn no_font_is_a_one_line_notice() {
        let notice = find(None, &[&temp_path("nowhere.ttf")]).unwrap_err();
        assert!(notice.contains(FONT_ENV) && !notice.contains('\n'), "{notice}");
    }

    #[test]
    fn a_file_that_is_no_font_is_a_notice_not_a_panic() {
        let bogus = temp_path("bogus.ttf");
        std::fs::write(&bogus, b"definitely not a font").unwrap();
        let notice = load(Some(&bogus), &[]).unwrap_err();
        assert!(notice.contains("not a TrueType/OpenType font"), "{notice}");
        std::fs::remove_file(bogus).unwrap();
    }
}
