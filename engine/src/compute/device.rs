//! Listing OpenCL devices once per process and choosing one.

use std::fmt;
use std::sync::OnceLock;

use ocl::enums::{DeviceInfo, DeviceInfoResult};
use ocl::flags::DeviceType;
use ocl::{Device, Platform};

use super::ComputeError;

/// The broad kind of a device; a GPU is preferred when nothing is asked for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeviceKind {
    Gpu,
    Cpu,
    Accelerator,
    Other,
}

/// One OpenCL device, with what a person needs to pick it.
#[derive(Clone, Debug)]
pub struct DeviceEntry {
    pub platform: Platform,
    pub device: Device,
    pub platform_name: String,
    pub name: String,
    pub kind: DeviceKind,
    pub compute_units: u32,
    pub global_memory_bytes: u64,
    pub max_allocation_bytes: u64,
    pub max_work_group_size: usize,
    pub extensions: String,
}

/// Short names people call platforms by, matched besides the label: PoCL
/// names its platform "Portable Computing Language".
const PLATFORM_ALIASES: [(&str, &str); 1] = [("Portable Computing Language", "pocl")];

impl DeviceEntry {
    /// `platform / device`, the string `--device` substrings are matched against.
    pub fn label(&self) -> String {
        format!("{} / {}", self.platform_name, self.name)
    }

    /// Whether `wanted` (lower case) is a substring of the label or of the
    /// platform's short name (`pocl`).
    fn matches(&self, wanted: &str) -> bool {
        let alias = PLATFORM_ALIASES.iter().find(|(name, _)| *name == self.platform_name).map(|(_, alias)| *alias);
        self.label().to_lowercase().contains(wanted) || alias.is_some_and(|alias| alias.contains(wanted))
    }

    pub fn has_extension(&self, extension: &str) -> bool {
        self.extensions.split_whitespace().any(|e| e == extension)
    }
}

impl fmt::Display for DeviceEntry {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} [{:?}, {} compute units, {:.1} GiB, max allocation {:.1} GiB]",
            self.label(),
            self.kind,
            self.compute_units,
            self.global_memory_bytes as f64 / (1u64 << 30) as f64,
            self.max_allocation_bytes as f64 / (1u64 << 30) as f64,
        )
    }
}

static DEVICES: OnceLock<Result<Vec<DeviceEntry>, String>> = OnceLock::new();

/// All devices of all platforms, looked up once per process: PoCL's
/// `clGetDeviceIDs` fails with `CL_DEVICE_NOT_FOUND` when several threads
/// look devices up for the first time at once (see PLATFORM.md).
pub fn list_devices() -> Result<&'static [DeviceEntry], ComputeError> {
    match DEVICES.get_or_init(|| query_devices().map_err(|e| e.to_string())) {
        Ok(list) if list.is_empty() => Err(ComputeError::NoPlatform),
        Ok(list) => Ok(list),
        Err(message) => Err(ComputeError::Ocl { doing: "listing OpenCL devices".into(), message: message.clone() }),
    }
}

fn query_devices() -> Result<Vec<DeviceEntry>, ComputeError> {
    // `Platform::list` panics when the ICD loader finds no platform; the core call reports it
    let Ok(ids) = ocl::core::get_platform_ids() else {
        return Ok(Vec::new());
    };
    let platforms = Platform::list_from_core(ids);
    let mut entries = Vec::new();
    for platform in platforms {
        let platform_name = platform.name().unwrap_or_else(|_| "unknown platform".into());
        let devices = match Device::list_all(platform) {
            Ok(d) => d,
            Err(_) => continue,
        };
        for device in devices {
            entries.push(describe(platform, platform_name.clone(), device)?);
        }
    }
    Ok(entries)
}

fn describe(platform: Platform, platform_name: String, device: Device) -> Result<DeviceEntry, ComputeError> {
    let info = |what| device.info(what).map_err(|e| ComputeError::ocl("querying a device", e));
    let kind = match info(DeviceInfo::Type)? {
        DeviceInfoResult::Type(t) if t.contains(DeviceType::GPU) => DeviceKind::Gpu,
        DeviceInfoResult::Type(t) if t.contains(DeviceType::CPU) => DeviceKind::Cpu,
        DeviceInfoResult::Type(t) if t.contains(DeviceType::ACCELERATOR) => DeviceKind::Accelerator,
        _ => DeviceKind::Other,
    };
    let number = |r: DeviceInfoResult| match r {
        DeviceInfoResult::MaxComputeUnits(n) => n as u64,
        DeviceInfoResult::GlobalMemSize(n) | DeviceInfoResult::MaxMemAllocSize(n) => n,
        DeviceInfoResult::MaxWorkGroupSize(n) => n as u64,
        _ => 0,
    };
    Ok(DeviceEntry {
        platform,
        device,
        platform_name,
        name: device.name().unwrap_or_else(|_| "unknown device".into()).trim().to_string(),
        kind,
        compute_units: number(info(DeviceInfo::MaxComputeUnits)?) as u32,
        global_memory_bytes: number(info(DeviceInfo::GlobalMemSize)?),
        max_allocation_bytes: number(info(DeviceInfo::MaxMemAllocSize)?),
        max_work_group_size: number(info(DeviceInfo::MaxWorkGroupSize)?) as usize,
        extensions: info(DeviceInfo::Extensions)?.to_string(),
    })
}

/// Chooses a device: the first whose `platform / device` label (or
/// platform's short name) contains `wanted` (case-insensitive), or with no
/// wish the first GPU, else the first device; `nth` > 0 takes the nth
/// after it among those (counting round), so that the ranks of one host
/// take a device each. The second value is a notice for the user when
/// falling back.
pub fn choose<'a>(
    devices: &'a [DeviceEntry],
    wanted: Option<&str>,
    nth: usize,
) -> Result<(&'a DeviceEntry, Option<String>), ComputeError> {
    let pick = |candidates: Vec<&'a DeviceEntry>| candidates.get(nth % candidates.len().max(1)).copied();
    if let Some(wanted) = wanted {
        let needle = wanted.to_lowercase();
        return pick(devices.iter().filter(|d| d.matches(&needle)).collect()).map(|d| (d, None)).ok_or_else(|| {
            ComputeError::NoDevice {
                wanted: wanted.to_string(),
                available: devices.iter().map(|d| format!("  {d}")).collect::<Vec<_>>().join("\n"),
            }
        });
    }
    if let Some(gpu) = pick(devices.iter().filter(|d| d.kind == DeviceKind::Gpu).collect()) {
        return Ok((gpu, None));
    }
    let first = pick(devices.iter().collect()).ok_or(ComputeError::NoPlatform)?;
    Ok((first, Some(format!("no GPU found; running on {}", first.label()))))
}
