//! Links the node binaries with packed relative relocations (RELR,
//! `-z pack-relative-relocs`) when the toolchain and the C library can.
//!
//! Why (issue 26, BENCHMARKS.md "Memory of the feature build"): a PIE
//! binary carries one 24-byte `.rela.dyn` entry per pointer to fix at load,
//! and ld.so reads all of them at start. The zenoh,security build has 70 k
//! of them (1.7 MB resident in every process, whether or not Zenoh or
//! security is used); RELR packs them into 20 kB. The binary stays PIE.
//!
//! Probe rather than assume: RELR needs a linker that knows the option
//! (LLD 15, binutils 2.38) and glibc 2.36 at run time (the binary then
//! requires `GLIBC_ABI_DT_RELR`). A tiny program is linked with the option
//! by the same rustc and linker and run; if either step fails, the
//! binaries are linked as before. `ADAPTIVE_LOS_NO_RELR=1` skips it.

use std::env;
use std::ffi::OsString;
use std::path::PathBuf;
use std::process::Command;

const RELR: &str = "-Wl,-z,pack-relative-relocs";

fn main() {
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-env-changed=ADAPTIVE_LOS_NO_RELR");
    if env::var_os("ADAPTIVE_LOS_NO_RELR").is_some_and(|v| v == "1") {
        return;
    }
    let linux_gnu = env::var("CARGO_CFG_TARGET_OS").is_ok_and(|os| os == "linux")
        && env::var("CARGO_CFG_TARGET_ENV").is_ok_and(|e| e == "gnu");
    // The probe must run what it links; a cross build keeps the default.
    let native = env::var("TARGET").ok() == env::var("HOST").ok();
    if linux_gnu && native && relr_links_and_runs() {
        println!("cargo:rustc-link-arg-bins={RELR}");
    }
}

fn relr_links_and_runs() -> bool {
    let (Some(rustc), Some(out_dir)) = (env::var_os("RUSTC"), env::var_os("OUT_DIR")) else {
        return false;
    };
    let dir = PathBuf::from(out_dir);
    let source = dir.join("relr_probe.rs");
    let binary = dir.join("relr_probe");
    if std::fs::write(&source, "fn main() {}\n").is_err() {
        return false;
    }
    let mut link = Command::new(rustc);
    link.arg(&source).arg("-o").arg(&binary);
    link.args(["-C", &format!("link-arg={RELR}")]);
    if let Some(linker) = env::var_os("RUSTC_LINKER") {
        let mut arg = OsString::from("linker=");
        arg.push(linker);
        link.arg("-C").arg(arg);
    }
    // The flags the binaries get (a linker choice, say), so the probe links
    // as they will.
    if let Ok(flags) = env::var("CARGO_ENCODED_RUSTFLAGS") {
        link.args(flags.split('\x1f').filter(|f| !f.is_empty()));
    }
    let linked = link.output().is_ok_and(|o| o.status.success());
    linked && Command::new(&binary).status().is_ok_and(|s| s.success())
}
