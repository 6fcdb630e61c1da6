//! The FMI 2.0 platforms an FMU can carry, how each is built on this host, and the static
//! checks every binary passes before it is packed.
//!
//! | folder   | Rust target                     | built with                            |
//! |----------|---------------------------------|---------------------------------------|
//! | linux64  | `x86_64-unknown-linux-gnu.2.17` | cargo-zigbuild (zig links glibc 2.17) |
//! | win64    | `x86_64-pc-windows-gnu`         | cargo and mingw-w64's gcc as linker   |
//! | darwin64 | `x86_64-apple-darwin`           | cargo and Rust's own lld (`ld64.lld`) |
//!
//! darwin64 is not linked by zig: zig's Mach-O linker ignores `-exported_symbols_list`, so
//! its dylib exports about 2,000 Rust symbols, and it declares macOS 15 as the minimum.
//! Rust's `rust-lld` honours the list and Rust's deployment target (macOS 10.12); the
//! symbols of libSystem come from the `libSystem.tbd` stub that the ziglang package ships,
//! less the `arm64e.x1` entries lld does not know.
//!
//! Without zig, linux64 falls back to the host's toolchain and then needs the host's glibc;
//! `--all-platforms` refuses that fallback, so release FMUs always reach the 2.17 baseline.

use std::path::{Path, PathBuf};
use std::process::Command;

use goblin::Object;

use crate::{setup, Result};

/// The oldest glibc the linux64 binary may need: manylinux2014's baseline (RHEL 7/8,
/// Ubuntu 18.04 and 20.04 load it), and the oldest Rust's std supports.
pub const GLIBC_BASELINE: (u32, u32) = (2, 17);

/// Every function of `fmi2Functions.h`: the exports of a binary, no more and no less.
pub const FMI2_FUNCTIONS: [&str; 44] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
    "fmi2CompletedIntegratorStep",
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2GetNominalsOfContinuousStates",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Os {
    Linux,
    Windows,
    Mac,
}

/// One FMI 2.0 platform folder and the Rust target whose binary goes into it.
pub struct Platform {
    /// The folder under `binaries/`.
    pub folder: &'static str,
    pub os: Os,
    /// The Rust target triple (cargo's output folder under `target/`).
    pub triple: &'static str,
    /// The file cargo writes.
    pub artifact: &'static str,
    /// The extension of `<modelIdentifier><ext>` inside the FMU.
    pub ext: &'static str,
}

/// In packing order.
pub const PLATFORMS: [Platform; 3] = [
    Platform {
        folder: "linux64",
        os: Os::Linux,
        triple: "x86_64-unknown-linux-gnu",
        artifact: "libvehicle_fmu.so",
        ext: ".so",
    },
    Platform {
        folder: "win64",
        os: Os::Windows,
        triple: "x86_64-pc-windows-gnu",
        artifact: "vehicle_fmu.dll",
        ext: ".dll",
    },
    Platform {
        folder: "darwin64",
        os: Os::Mac,
        triple: "x86_64-apple-darwin",
        artifact: "libvehicle_fmu.dylib",
        ext: ".dylib",
    },
];

/// How a platform's binary is built here.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Build {
    /// `cargo zigbuild --target <triple><suffix>` (the suffix pins linux64's glibc).
    Zig { cargo_zigbuild: PathBuf, suffix: &'static str },
    /// `cargo build --target <triple>`, with the target's default linker.
    Cargo,
    /// `cargo build --target <triple>`, linked by `rust_lld` as `ld64.lld` against the
    /// stubs of the SDK folder `sdk` (darwin64 from another host).
    Lld { rust_lld: PathBuf, sdk: PathBuf },
}

/// Why a platform cannot be built here, and what would fix it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Missing {
    pub what: String,
    pub install: String,
}

/// The tools this host has, as far as the platforms care.
pub struct Tools {
    pub host: Option<Os>,
    /// `rustup target list --installed`, or the host's triple alone without rustup.
    pub rust_targets: Vec<String>,
    pub mingw_gcc: bool,
    /// cargo-zigbuild with a zig it can run: the project's `target/cross-venv` first.
    pub cargo_zigbuild: Option<PathBuf>,
    /// The toolchain's own lld (`<sysroot>/lib/rustlib/<host>/bin/rust-lld`).
    pub rust_lld: Option<PathBuf>,
    /// macOS's `libSystem.tbd`, from the ziglang package of `target/cross-venv`.
    pub libsystem_tbd: Option<PathBuf>,
}

impl Tools {
    pub fn detect(root: &Path) -> Tools {
        let host = if cfg!(target_os = "linux") {
            Some(Os::Linux)
        } else if cfg!(target_os = "windows") {
            Some(Os::Windows)
        } else if cfg!(target_os = "macos") {
            Some(Os::Mac)
        } else {
            None
        };
        let rust_targets = Command::new("rustup")
            .args(["target", "list", "--installed"])
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).lines().map(|l| l.trim().to_string()).collect())
            .unwrap_or_else(|| PLATFORMS.iter().filter(|p| Some(p.os) == host).map(|p| p.triple.to_string()).collect());
        let venv_zigbuild = setup::cross_venv_bin(root).join(exe("cargo-zigbuild"));
        let cargo_zigbuild = if venv_zigbuild.is_file() {
            Some(venv_zigbuild)
        } else if setup::in_path("cargo-zigbuild") && setup::in_path("zig") {
            Some(PathBuf::from("cargo-zigbuild"))
        } else {
            None
        };
        Tools {
            host,
            rust_targets,
            mingw_gcc: setup::in_path(MINGW_GCC),
            cargo_zigbuild,
            rust_lld: rust_lld(),
            libsystem_tbd: libsystem_tbd(root),
        }
    }

    fn has_target(&self, p: &Platform) -> bool {
        self.rust_targets.iter().any(|t| t == p.triple)
    }
}

/// `rustc --print sysroot` and the host triple of `rustc -vV`, joined to rust-lld's path.
fn rust_lld() -> Option<PathBuf> {
    let rustc = |args: &[&str]| {
        Command::new(std::env::var_os("RUSTC").unwrap_or_else(|| "rustc".into()))
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
    };
    let sysroot = rustc(&["--print", "sysroot"])?;
    let version = rustc(&["-vV"])?;
    let host = version.lines().find_map(|l| l.strip_prefix("host: "))?;
    let path = Path::new(sysroot.trim()).join("lib/rustlib").join(host.trim()).join("bin").join(exe("rust-lld"));
    path.is_file().then_some(path)
}

/// `<cross-venv>/lib/python3.X/site-packages/ziglang/lib/libc/darwin/libSystem.tbd`.
fn libsystem_tbd(root: &Path) -> Option<PathBuf> {
    let lib = setup::cross_venv(root).join("lib");
    std::fs::read_dir(lib).ok()?.flatten().find_map(|python| {
        let tbd = python.path().join("site-packages/ziglang/lib/libc/darwin/libSystem.tbd");
        tbd.is_file().then_some(tbd)
    })
}

/// Writes an SDK folder for `ld64.lld -syslibroot`: `usr/lib/lib{System,c,m,pthread}.tbd`,
/// each the stub of libSystem (as in Apple's SDK, where they are links to it), without the
/// `arm64e.x1` targets that lld rejects as an unknown architecture.
fn write_darwin_sdk(tbd: &Path, sdk: &Path) -> Result<()> {
    let text = std::fs::read_to_string(tbd).map_err(|e| format!("cannot read {}: {e}", tbd.display()))?;
    let mut cleaned = String::with_capacity(text.len());
    let mut rest = text.as_str();
    // Drop every `arm64e.x1-<os>` list item with the separator before it.
    while let Some(at) = rest.find("arm64e.x1-") {
        let before = rest[..at].trim_end_matches([' ', '\n']);
        let tail = &rest[at..];
        let end = tail.find([',', ' ', ']', '\n']).unwrap_or(tail.len());
        if let Some(head) = before.strip_suffix(',') {
            cleaned.push_str(head);
            rest = &tail[end..];
        } else {
            // First in its list: keep `[ `, drop the item's own separator.
            cleaned.push_str(&rest[..at]);
            rest = tail[end..].trim_start_matches([',', ' ', '\n']);
        }
    }
    cleaned.push_str(rest);
    let lib = sdk.join("usr").join("lib");
    std::fs::create_dir_all(&lib).map_err(|e| format!("cannot create {}: {e}", lib.display()))?;
    for name in ["libSystem.tbd", "libc.tbd", "libm.tbd", "libpthread.tbd"] {
        let path = lib.join(name);
        std::fs::write(&path, &cleaned).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
    }
    Ok(())
}

fn exe(name: &str) -> String {
    format!("{name}{}", std::env::consts::EXE_SUFFIX)
}

/// mingw-w64's gcc, the default linker of `x86_64-pc-windows-gnu`.
pub const MINGW_GCC: &str = "x86_64-w64-mingw32-gcc";

/// What `cargo xtask setup` does, as one command to quote in messages.
const SETUP: &str = "cargo xtask setup";

impl Platform {
    /// How to build this platform here. `strict` (release builds) refuses linux64's
    /// fallback to the host toolchain, whose glibc is newer than [`GLIBC_BASELINE`].
    pub fn plan(&self, tools: &Tools, strict: bool) -> std::result::Result<Build, Missing> {
        let target = |tools: &Tools| {
            (!tools.has_target(self)).then(|| Missing {
                what: format!("the Rust target {} is not installed", self.triple),
                install: format!("rustup target add {}", self.triple),
            })
        };
        let zig = |tools: &Tools, suffix| match &tools.cargo_zigbuild {
            Some(path) => Ok(Build::Zig { cargo_zigbuild: path.clone(), suffix }),
            None => Err(Missing {
                what: "cargo-zigbuild and zig are not installed".into(),
                install: format!(
                    "{SETUP} (cargo-zigbuild and zig from xtask/cross-requirements.txt into target/cross-venv)"
                ),
            }),
        };
        match self.os {
            Os::Linux => {
                if let Some(m) = target(tools) {
                    return Err(m);
                }
                match zig(tools, ".2.17") {
                    Err(_) if !strict && tools.host == Some(Os::Linux) => Ok(Build::Cargo),
                    other => other,
                }
            }
            Os::Windows if tools.host == Some(Os::Windows) => Ok(Build::Cargo),
            Os::Windows => {
                if let Some(m) = target(tools) {
                    return Err(m);
                }
                if !tools.mingw_gcc {
                    return Err(Missing {
                        what: format!("its linker {MINGW_GCC} (mingw-w64) is not installed"),
                        install: "apt-get install gcc-mingw-w64-x86-64".into(),
                    });
                }
                Ok(Build::Cargo)
            }
            Os::Mac if tools.host == Some(Os::Mac) => Ok(Build::Cargo),
            Os::Mac => {
                if let Some(m) = target(tools) {
                    return Err(m);
                }
                let Some(rust_lld) = tools.rust_lld.clone() else {
                    return Err(Missing {
                        what: "the toolchain has no rust-lld".into(),
                        install: "rustup component add llvm-tools (or a rustup toolchain, which ships rust-lld)".into(),
                    });
                };
                if tools.libsystem_tbd.is_none() {
                    return Err(Missing {
                        what: "macOS's libSystem.tbd stub (from the ziglang package) is not installed".into(),
                        install: format!("{SETUP} (ziglang from xtask/cross-requirements.txt into target/cross-venv)"),
                    });
                }
                Ok(Build::Lld { rust_lld, sdk: PathBuf::from("darwin-sdk") })
            }
        }
    }

    /// Builds the library for this platform in release mode and returns its path.
    pub fn build(&self, root: &Path, how: &Build) -> Result<PathBuf> {
        let mut cmd = match how {
            Build::Zig { cargo_zigbuild, suffix } => {
                let mut cmd = Command::new(cargo_zigbuild);
                // cargo-zigbuild runs `python3 -m ziglang` when there is no `zig`: the venv's.
                if let Some(bin) = cargo_zigbuild.parent().filter(|d| !d.as_os_str().is_empty()) {
                    cmd.env("PATH", setup::path_with(bin));
                }
                cmd.args(["zigbuild", "--release", "-p", "vehicle-fmu", "--target"])
                    .arg(format!("{}{suffix}", self.triple));
                cmd
            }
            Build::Cargo => {
                let mut cmd = crate::cargo();
                if self.os == Os::Windows {
                    // GNU ld stamps the link time into the PE header and the export table:
                    // without this, no two builds of the DLL are the same bytes.
                    let env = self.triple.to_uppercase().replace('-', "_");
                    cmd.env(format!("CARGO_TARGET_{env}_RUSTFLAGS"), "-C link-arg=-Wl,--no-insert-timestamp");
                }
                cmd.args(["build", "--release", "-p", "vehicle-fmu", "--target", self.triple]);
                cmd
            }
            Build::Lld { rust_lld, sdk } => {
                let tbd = libsystem_tbd(root).ok_or("libSystem.tbd vanished from target/cross-venv")?;
                let sdk = crate::target_dir(root).join(sdk);
                write_darwin_sdk(&tbd, &sdk)?;
                let env = self.triple.to_uppercase().replace('-', "_");
                let mut cmd = crate::cargo();
                // The install name is the file's own name, not a path of this machine.
                let flags = [
                    "-C linker-flavor=ld64.lld".to_string(),
                    format!("-C link-arg=-install_name -C link-arg=@rpath/{}", self.artifact),
                ];
                // rustc passes SDKROOT to the linker as -syslibroot.
                cmd.env("SDKROOT", &sdk)
                    .env(format!("CARGO_TARGET_{env}_LINKER"), rust_lld)
                    .env(format!("CARGO_TARGET_{env}_RUSTFLAGS"), flags.join(" "))
                    .args(["build", "--release", "-p", "vehicle-fmu", "--target", self.triple]);
                cmd
            }
        };
        crate::run(cmd.current_dir(root))?;
        Ok(crate::target_dir(root).join(self.triple).join("release").join(self.artifact))
    }
}

/// What the static checks read off a binary that passed them.
#[derive(Debug, PartialEq, Eq)]
pub struct Facts {
    /// The libraries it links, as the binary names them.
    pub libraries: Vec<String>,
    /// linux64: the newest `GLIBC_2.x` symbol version it needs.
    pub glibc: Option<(u32, u32)>,
    /// darwin64: the oldest macOS it declares (`LC_BUILD_VERSION` or `LC_VERSION_MIN_MACOSX`).
    pub macos: Option<(u32, u32)>,
}

/// Checks `bytes` as this platform's binary: the right format and architecture, the 44
/// fmi2 functions as its only exports, system libraries only (nothing to ship beside it),
/// and for linux64 built with zig, no glibc newer than `glibc_limit`.
pub fn check(p: &Platform, bytes: &[u8], glibc_limit: Option<(u32, u32)>) -> Result<Facts> {
    let fail = |why: String| format!("{}: the binary fails its static checks: {why}", p.folder);
    let object = Object::parse(bytes).map_err(|e| fail(format!("not an executable format goblin reads: {e}")))?;
    let (exports, libraries, glibc, macos): (Vec<String>, Vec<String>, _, _) = match (p.os, object) {
        (Os::Linux, Object::Elf(elf)) => {
            if elf.header.e_machine != goblin::elf::header::EM_X86_64 || !elf.is_64 {
                return Err(fail(format!("ELF for machine {} instead of x86-64", elf.header.e_machine)).into());
            }
            let exports: Vec<String> = elf
                .dynsyms
                .iter()
                .filter(|s| s.st_shndx != 0 && s.st_bind() != goblin::elf::sym::STB_LOCAL && s.st_name != 0)
                .filter_map(|s| elf.dynstrtab.get_at(s.st_name).map(str::to_string))
                .collect();
            let mut glibc = None;
            if let Some(verneed) = &elf.verneed {
                for need in verneed.iter() {
                    for aux in need.iter() {
                        let name = elf.dynstrtab.get_at(aux.vna_name).unwrap_or("");
                        if let Some(v) = name.strip_prefix("GLIBC_").and_then(parse_version) {
                            glibc = glibc.max(Some(v));
                        }
                    }
                }
            }
            let libraries: Vec<String> = elf.libraries.iter().map(|s| s.to_string()).collect();
            (exports, libraries, glibc, None)
        }
        (Os::Windows, Object::PE(pe)) => {
            if pe.header.coff_header.machine != goblin::pe::header::COFF_MACHINE_X86_64 || !pe.is_lib {
                return Err(fail("not an x86-64 DLL".into()).into());
            }
            // A link time in the header would make every build's bytes differ.
            if pe.header.coff_header.time_date_stamp != 0 {
                return Err(fail(format!(
                    "the DLL carries the link time {} in its header, so no two builds are the same bytes",
                    pe.header.coff_header.time_date_stamp
                ))
                .into());
            }
            let exports = pe.exports.iter().map(|e| e.name.unwrap_or("<by ordinal>").to_string()).collect();
            let libraries = pe.libraries.iter().map(|s| s.to_string()).collect();
            (exports, libraries, None, None)
        }
        (Os::Mac, Object::Mach(goblin::mach::Mach::Binary(macho))) => {
            if macho.header.cputype != goblin::mach::cputype::CPU_TYPE_X86_64
                || macho.header.filetype != goblin::mach::header::MH_DYLIB
            {
                return Err(fail("not an x86-64 Mach-O dylib".into()).into());
            }
            let exports = macho
                .exports()
                .map_err(|e| fail(format!("unreadable export trie: {e}")))?
                .into_iter()
                .map(|e| e.name.strip_prefix('_').unwrap_or(&e.name).to_string())
                .collect();
            // goblin lists the dylib itself too: as "self", or by its install name.
            let own = macho.name.unwrap_or("self");
            let libraries = macho.libs.iter().filter(|l| **l != "self" && **l != own).map(|s| s.to_string()).collect();
            (exports, libraries, None, macos_minimum(&macho))
        }
        (_, other) => return Err(fail(format!("wrong format for this platform: {}", format_name(&other))).into()),
    };
    let mut sorted_exports = exports.clone();
    sorted_exports.sort();
    let mut expected: Vec<String> = FMI2_FUNCTIONS.iter().map(|s| s.to_string()).collect();
    expected.sort();
    if sorted_exports != expected {
        let extra: Vec<_> = sorted_exports.iter().filter(|e| !expected.contains(e)).take(5).collect();
        let absent: Vec<_> = expected.iter().filter(|e| !sorted_exports.contains(e)).collect();
        return Err(fail(format!(
            "its exports must be exactly the 44 fmi2 functions: {} exported, extra (first 5) {extra:?}, missing {absent:?}",
            exports.len()
        ))
        .into());
    }
    let foreign: Vec<&String> = libraries.iter().filter(|l| !is_system_library(p.os, l)).collect();
    if !foreign.is_empty() {
        return Err(fail(format!("it links libraries a user's system does not have: {foreign:?}")).into());
    }
    if let (Some(limit), found) = (glibc_limit, glibc) {
        match found {
            Some(v) if v <= limit => {}
            Some(v) => {
                return Err(fail(format!(
                    "it needs glibc {}.{}, newer than the baseline {}.{}",
                    v.0, v.1, limit.0, limit.1
                ))
                .into())
            }
            None => return Err(fail("no GLIBC_2.x symbol version found".into()).into()),
        }
    }
    Ok(Facts { libraries, glibc, macos })
}

fn format_name(o: &Object<'_>) -> &'static str {
    match o {
        Object::Elf(_) => "ELF",
        Object::PE(_) => "PE",
        Object::Mach(_) => "Mach-O",
        _ => "other",
    }
}

fn parse_version(s: &str) -> Option<(u32, u32)> {
    let (major, minor) = s.split_once('.')?;
    let minor = minor.split('.').next()?;
    Some((major.parse().ok()?, minor.parse().ok()?))
}

/// The oldest macOS the dylib declares it runs on.
fn macos_minimum(macho: &goblin::mach::MachO<'_>) -> Option<(u32, u32)> {
    use goblin::mach::load_command::CommandVariant;
    macho
        .load_commands
        .iter()
        .find_map(|lc| match &lc.command {
            CommandVariant::BuildVersion(b) => Some(b.minos),
            CommandVariant::VersionMinMacosx(v) => Some(v.version),
            _ => None,
        })
        // X.Y.Z encoded as xxxx.yy.zz nibbles.
        .map(|v| (v >> 16, (v >> 8) & 0xff))
}

/// Libraries every installation of the OS has: glibc's on Linux, Windows' own DLLs
/// (never mingw's libgcc_s_seh-1 or libwinpthread-1), and macOS's under /usr/lib.
pub fn is_system_library(os: Os, name: &str) -> bool {
    match os {
        Os::Linux => ["libc.so.6", "libm.so.6", "libdl.so.2", "libpthread.so.0", "librt.so.1", "ld-linux-x86-64.so.2"]
            .contains(&name),
        Os::Windows => {
            let lower = name.to_ascii_lowercase();
            lower.starts_with("api-ms-win-")
                || [
                    "kernel32.dll",
                    "ntdll.dll",
                    "msvcrt.dll",
                    "userenv.dll",
                    "ws2_32.dll",
                    "bcryptprimitives.dll",
                    "bcrypt.dll",
                    "advapi32.dll",
                ]
                .contains(&lower.as_str())
        }
        Os::Mac => name.starts_with("/usr/lib/") || name.starts_with("/System/Library/"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tools(host: Os, targets: &[&str], mingw: bool, zig: bool) -> Tools {
        Tools {
            host: Some(host),
            rust_targets: targets.iter().map(|s| s.to_string()).collect(),
            mingw_gcc: mingw,
            cargo_zigbuild: zig.then(|| PathBuf::from("cargo-zigbuild")),
            rust_lld: Some(PathBuf::from("rust-lld")),
            libsystem_tbd: zig.then(|| PathBuf::from("libSystem.tbd")),
        }
    }

    #[test]
    fn each_missing_tool_is_named_with_its_install_command() {
        let linux = &PLATFORMS[0];
        let win = &PLATFORMS[1];
        let mac = &PLATFORMS[2];
        let bare = tools(Os::Linux, &["x86_64-unknown-linux-gnu"], false, false);
        let err = win.plan(&bare, false).unwrap_err();
        assert_eq!(err.install, "rustup target add x86_64-pc-windows-gnu");
        let with_target = tools(Os::Linux, &["x86_64-unknown-linux-gnu", "x86_64-pc-windows-gnu"], false, false);
        assert_eq!(win.plan(&with_target, false).unwrap_err().install, "apt-get install gcc-mingw-w64-x86-64");
        assert!(mac.plan(&bare, false).unwrap_err().install.starts_with("rustup target add x86_64-apple-darwin"));
        let mac_target = tools(Os::Linux, &["x86_64-apple-darwin"], false, false);
        assert!(mac.plan(&mac_target, false).unwrap_err().install.starts_with(SETUP));
        // linux64 without zig: the host's toolchain, except for release builds.
        assert_eq!(linux.plan(&bare, false), Ok(Build::Cargo));
        assert!(linux.plan(&bare, true).unwrap_err().install.starts_with(SETUP));
        let full =
            tools(Os::Linux, &["x86_64-unknown-linux-gnu", "x86_64-pc-windows-gnu", "x86_64-apple-darwin"], true, true);
        assert!(matches!(linux.plan(&full, true), Ok(Build::Zig { suffix: ".2.17", .. })));
        assert_eq!(win.plan(&full, true), Ok(Build::Cargo));
        assert!(matches!(mac.plan(&full, true), Ok(Build::Lld { .. })));
    }

    #[test]
    fn a_binary_of_another_format_is_refused() {
        let elf_header = b"\x7fELF\x02\x01\x01\0\0\0\0\0\0\0\0\0";
        for p in &PLATFORMS {
            assert!(check(p, b"not a binary at all", None).is_err(), "{}", p.folder);
        }
        assert!(check(&PLATFORMS[1], elf_header, None).is_err());
    }

    #[test]
    fn mingw_runtime_dlls_are_not_system_libraries() {
        assert!(is_system_library(Os::Windows, "KERNEL32.dll"));
        assert!(is_system_library(Os::Windows, "api-ms-win-core-synch-l1-2-0.dll"));
        assert!(!is_system_library(Os::Windows, "libgcc_s_seh-1.dll"));
        assert!(!is_system_library(Os::Windows, "libwinpthread-1.dll"));
        assert!(!is_system_library(Os::Linux, "libgcc_s.so.1"));
        assert!(is_system_library(Os::Mac, "/usr/lib/libSystem.B.dylib"));
        assert!(!is_system_library(Os::Mac, "@rpath/libfoo.dylib"));
    }

    #[test]
    fn glibc_versions_compare_numerically() {
        assert_eq!(parse_version("2.17"), Some((2, 17)));
        assert_eq!(parse_version("2.2.5"), Some((2, 2)));
        assert!(parse_version("2.2.5") < parse_version("2.17"));
    }
}

#[cfg(test)]
mod sdk_tests {
    use super::*;

    #[test]
    fn the_darwin_sdk_drops_only_the_arm64e_x1_targets() {
        let dir = std::env::temp_dir().join(format!("vehicle-fmu-sdk-{}", std::process::id()));
        let tbd = dir.join("in.tbd");
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(
            &tbd,
            "targets:         [ x86_64-macos, arm64e-macos, \n                   arm64e.x1-macos, arm64e.x1-maccatalyst ]\n\
             targets: [ arm64e.x1-macos, x86_64-macos ]\nsymbols: [ _strlen ]\n",
        )
        .unwrap();
        write_darwin_sdk(&tbd, &dir.join("sdk")).unwrap();
        let out = std::fs::read_to_string(dir.join("sdk/usr/lib/libc.tbd")).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(
            out,
            "targets:         [ x86_64-macos, arm64e-macos ]\ntargets: [ x86_64-macos ]\nsymbols: [ _strlen ]\n"
        );
    }
}
