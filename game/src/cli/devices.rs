use std::process::ExitCode;

use engine::compute::list_devices;

use crate::error::GameError;

/// `sph devices`: every OpenCL device, with the label `--device` matches.
pub fn devices() -> Result<ExitCode, GameError> {
    let devices = list_devices()?;
    for (i, d) in devices.iter().enumerate() {
        println!("{i}: {d}");
        let sharing = if d.has_extension("cl_khr_gl_sharing") { "yes" } else { "no" };
        println!("   cl_khr_gl_sharing: {sharing}, max work-group size {}", d.max_work_group_size);
    }
    println!("\npick one with --device SUBSTRING (matched against \"platform / device\", case-insensitive)");
    Ok(ExitCode::SUCCESS)
}
