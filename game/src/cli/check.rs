use std::path::{Path, PathBuf};
use std::process::ExitCode;

use engine::actor::World;
use engine::data::{self, DataError};

use crate::scene;

/// `sph check FILE...`: validates each file with the loader the app uses
/// and prints every error as `FILE:LINE:COL: message`. Exit 1 on any error.
pub fn check(files: &[PathBuf]) -> ExitCode {
    let mut failed = false;
    // the actor files go into one world, as the app loads them together
    let mut actors = World::new();
    for file in files {
        match check_file(file, &mut actors) {
            Ok(kind) => println!("{}: ok ({kind})", file.display()),
            Err(error) => {
                failed = true;
                println!("{error}");
            }
        }
    }
    if failed { ExitCode::FAILURE } else { ExitCode::SUCCESS }
}

/// Checks one file: a scene (`Scene(...)`) or an actor (`Actor(...)`),
/// loaded into `actors` beside those checked before.
pub fn check_file(file: &Path, actors: &mut World) -> Result<&'static str, DataError> {
    let text = data::read_text(file)?;
    match first_identifier(&text) {
        Some("Scene") => scene::parse_scene(file, &text).map(|_| "scene"),
        Some("Actor") => crate::components::check_actor(file, &text, actors).map(|_| "actor"),
        _ => Err(DataError::new(
            file,
            Some(data::Location { line: 1, col: 1 }),
            "expected a scene file `Scene(...)` or an actor file `Actor(...)`",
        )),
    }
}

/// The first identifier after comments and RON attributes.
fn first_identifier(text: &str) -> Option<&str> {
    let mut rest = text;
    loop {
        rest = rest.trim_start();
        if let Some(after) = rest.strip_prefix("//") {
            rest = after.split_once('\n').map_or("", |(_, r)| r);
        } else if let Some(after) = rest.strip_prefix("/*") {
            rest = after.split_once("*/").map_or("", |(_, r)| r);
        } else if rest.starts_with("#![") {
            rest = rest.split_once(']').map_or("", |(_, r)| r);
        } else {
            break;
        }
    }
    let end = rest.find(|c: char| !(c.is_alphanumeric() || c == '_')).unwrap_or(rest.len());
    (end > 0).then(|| &rest[..end])
}
