//! The windowed app end to end: the built `sph` binary under `xvfb-run`
//! runs 30 frames of the 2D dam break and captures them as PNGs (an event
//! loop cannot be made on a test thread, so the binary is run instead).

use std::path::{Path, PathBuf};
use std::process::Command;

fn xvfb_run_installed() -> bool {
    Command::new("xvfb-run").arg("--help").output().is_ok()
}

fn capture_dir() -> PathBuf {
    std::env::temp_dir().join(format!("sph-app-capture-{}", std::process::id()))
}

#[test]
fn app_captures_frames_in_which_the_fluid_moves() {
    if !xvfb_run_installed() {
        eprintln!("note: xvfb-run is not installed; skipping the windowed app test");
        return;
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let dir = capture_dir();
    std::fs::remove_dir_all(&dir).ok();
    let output = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1280x1024x24", env!("CARGO_BIN_EXE_sph"), "app"])
        .args(["data/scenes/dam_break_2d.ron", "--frames", "30", "--width", "640", "--height", "360", "--capture"])
        .arg(&dir)
        .current_dir(&root)
        .output()
        .expect("xvfb-run runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "sph app failed ({}): {stderr}", output.status);
    assert!(stderr.contains("device -> host -> GL"), "the CL->GL path is logged: {stderr}");

    let mut pngs: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("the capture folder exists")
        .filter_map(|entry| entry.ok().map(|entry| entry.path()))
        .filter(|path| path.extension().is_some_and(|ext| ext == "png"))
        .collect();
    pngs.sort();
    assert_eq!(pngs.len(), 30, "one PNG per frame: {pngs:?}");
    let read = |path: &Path| image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).to_rgba8();
    let (first, last) = (read(&pngs[0]), read(&pngs[29]));
    assert_eq!(first.dimensions(), (640, 360), "captured at the window's size");
    let changed = first.pixels().zip(last.pixels()).filter(|(a, b)| a != b).count();
    assert!(
        changed > 100,
        "only {changed} pixels differ between the first and last frame; frames in {}",
        dir.display()
    );
    let background = first.get_pixel(2, 2);
    let drawn = first.pixels().filter(|&pixel| pixel != background).count();
    assert!(drawn > 1000, "the fluid is drawn: {drawn} pixels differ from the background");
    std::fs::remove_dir_all(&dir).ok();
}
