//! `cargo xtask test`, the FMI 3.0 step (`cargo xtask fmi3-check`): the binaries of
//! `target/fmu/fmi3/*.fmu` for x86_64-linux, x86_64-windows and aarch64-linux.
//!
//! - Symbol audit ([`super::symbols`]): every binary exports exactly the FMI 3.0 API (the 75
//!   functions of `fmi3Functions.h`); each DLL imports only DLLs every Windows has; each `.so`
//!   needs only the system libraries of the glibc audit (`DT_NEEDED`: libc, libm, libgcc_s, the
//!   dynamic loader, libpthread/libdl), and the newest glibc symbol version each one binds to is
//!   printed (`cargo xtask glibc-audit` holds it to <= 2.17); no binary imports a transcendental function of
//!   the platform's C library (the controller's exact `exp2`/`log2` of nalgebra's expm aside).
//! - The FMI 3.0 C host (`tests/wine/fmi3_host.c`, [`super::hosts::build_fmi3_hosts`]) runs S1
//!   (HOSMC + EHGO, the plan the FMI 2.0 check resolves from `scenarios/S1.toml` and the `.ssp`)
//!   through `fmi3DoStep`, and the plant's Model Exchange by explicit Euler through the fmi3 ME
//!   calls ([`super::traces`]): on x86_64 Linux natively, on Windows under Wine, on aarch64 under
//!   `qemu-aarch64 -L /usr/aarch64-linux-gnu`. The x86_64-linux traces must equal the FMI 2.0 C
//!   host's traces of the same runs bit for bit (the same model code behind both APIs), and the
//!   Windows and aarch64 traces the x86_64-linux ones.
//! - Under Wine and qemu: a wrong instantiation token gives NULL and a logged message; 200
//!   instantiate/free cycles.
//! - On all three: a panic inside a model (the fault FMU, `tests/fault-fmu/export-fmi3`, which
//!   exports exactly the fmi3* set) gives `fmi3Error` with the panic's message logged, and a new
//!   instance of the same library then runs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use anyhow::{Context, ensure};

use super::hosts::{build_fmi3_hosts, build_hosts, dll_arg, path_arg};
use super::symbols::{
    Api, CONTROLLER_EXPM_MATH, check_elf_api, check_elf_needs, check_no_platform_math_in_elf, check_pe_api,
};
use super::traces::{
    MeTrace, RECORDED, compare_me_traces_as, compare_traces_as, loop_spec, open_loop_pump_speed,
};
use super::{Wine, expect_success, extract_from, host_output, output_within};
use crate::cross::AARCH64_LINUX;
use crate::package::fmu_dir;
use crate::paths::target_dir;
use crate::platform::{self, Platform};

const QEMU: &str = "qemu-aarch64";
/// The aarch64 glibc of libc6-dev-arm64-cross: qemu-aarch64's prefix for the loader and libc.
const AARCH64_SYSROOT: &str = "/usr/aarch64-linux-gnu";
const PLATFORMS: [Platform; 3] = [
    Platform::X86_64Linux,
    Platform::X86_64Windows,
    Platform::Aarch64Linux,
];

/// One platform's FMI 3.0 binaries and how to run the FMI 3.0 host there.
struct Target {
    platform: Platform,
    /// Plant, controller.
    libraries: [PathBuf; 2],
}

pub fn run() -> anyhow::Result<()> {
    if platform::host()? != Platform::X86_64Linux {
        println!(
            "fmi3 check: skipped (the cross-built binaries run under Wine and qemu on x86_64 Linux only)"
        );
        return Ok(());
    }
    let work = target_dir().join("fmi3-check");
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(&work)?;
    let mut checks = 0;

    // ---- symbol audit
    let fmus = crate::fmi3::all();
    let mut targets = Vec::new();
    for p in PLATFORMS {
        let mut libs = Vec::new();
        for f in &fmus {
            let fmu = fmu_dir().join("fmi3").join(f.fmu.fmu_file_name());
            libs.push(extract_from(&fmu, p.fmi3_tuple(), p, f.fmu.identifier, &work)?);
        }
        let [plant, controller]: [PathBuf; 2] =
            libs.try_into().map_err(|_| anyhow::anyhow!("two FMI 3.0 FMUs"))?;
        targets.push(Target {
            platform: p,
            libraries: [plant, controller],
        });
    }
    let mut glibc_report = Vec::new();
    for t in &targets {
        for (lib, controller) in t.libraries.iter().zip([false, true]) {
            if t.platform == Platform::X86_64Windows {
                check_pe_api(lib, Api::Fmi3)?;
                checks += 1;
                continue;
            }
            check_elf_api(lib, Api::Fmi3)?;
            check_no_platform_math_in_elf(lib, if controller { CONTROLLER_EXPM_MATH } else { &[] })?;
            let needs = check_elf_needs(lib)?;
            let glibc = needs
                .max_glibc
                .map_or("none".into(), |(a, b)| format!("GLIBC_{a}.{b}"));
            glibc_report.push(format!(
                "{} {}: {glibc} ({})",
                t.platform.fmi3_tuple(),
                lib.file_name().and_then(|n| n.to_str()).unwrap_or("?"),
                needs.max_glibc_symbols.join(", ")
            ));
            checks += 3;
        }
    }

    // ---- hosts: the FMI 2.0 one (its Linux traces are the reference; the Windows build brings
    // the bcryptprimitives stand-in), the FMI 3.0 one for all three platforms
    let fmi2_hosts = build_hosts(&work)?;
    let hosts = build_fmi3_hosts(&work)?;
    let wine = Wine::new()?;
    let run_on = |p: Platform, args: &[String]| -> anyhow::Result<Output> {
        match p {
            Platform::X86_64Linux => host_output(&hosts.linux, args),
            Platform::X86_64Windows => wine.run(&hosts.windows, args),
            _ => qemu(&hosts.aarch64, args),
        }
    };

    // ---- S1 through fmi3DoStep
    let spec = loop_spec()?;
    let fmi2_sos = fmus
        .iter()
        .map(|f| {
            let f = &f.fmu;
            super::extract(
                &fmu_dir().join(f.fmu_file_name()),
                Platform::X86_64Linux,
                f.identifier,
                &work,
            )
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let fmi2_trace = work.join("linux64").join("fmi2_s1_trace.txt");
    let mut args = vec!["loop".to_owned()];
    args.extend(spec.args_for(&fmi2_sos, &fmi2_trace));
    expect_success(
        &host_output(&fmi2_hosts.linux, &args)?,
        "the FMI 2.0 host's S1 run",
    )?;
    let mut s1_traces = Vec::new();
    for t in &targets {
        let trace = work.join(t.platform.fmi3_tuple()).join("s1_trace.txt");
        let mut args = vec!["loop".to_owned()];
        args.extend(spec.args_for(&t.libraries, &trace));
        let started = std::time::Instant::now();
        expect_success(
            &run_on(t.platform, &args)?,
            &format!("the FMI 3.0 host's S1 run on {}", t.platform.fmi3_tuple()),
        )?;
        s1_traces.push((t.platform, trace, started.elapsed().as_secs_f64()));
    }
    let (linux_trace, linux_secs) = (&s1_traces[0].1, s1_traces[0].2);
    let (steps, max_error) = compare_traces_as(
        &fmi2_trace,
        linux_trace,
        ("FMI 2.0 x86_64-linux", "FMI 3.0 x86_64-linux"),
    )?;
    println!(
        "fmi3 check: S1 HOSMC + EHGO through fmi3DoStep, {steps} rows of {} columns bit-identical to the FMI 2.0 \
         host's run on x86_64-linux ({linux_secs:.1} s); max |theta - theta_ref| over t >= 2 s = {:.2} mrad",
        RECORDED.len(),
        max_error * 1e3
    );
    checks += 1;
    for (p, trace, secs) in &s1_traces[1..] {
        compare_traces_as(linux_trace, trace, ("x86_64-linux", p.fmi3_tuple()))?;
        println!(
            "fmi3 check: S1 through fmi3DoStep on {} ({}, {secs:.1} s) bit-identical to x86_64-linux",
            p.fmi3_tuple(),
            runner(*p)
        );
        checks += 1;
    }

    // ---- the plant's Model Exchange through the fmi3 ME calls (3 s, 10 µs Euler steps)
    let plant_info = <ehra_plant_model::PlantFmu as fmi2::Model>::info();
    let schedule: Vec<(&str, f64, f64)> = open_loop_pump_speed(300)
        .into_iter()
        .map(|(t, u)| ("pump_speed_cmd", t, u))
        .chain([("payload_force", 0.0, 50.0)])
        .collect();
    let me = MeTrace::new(
        plant_info,
        (3.0, 1e-5, 1000),
        &[],
        &schedule,
        &["theta", "omega", "p1", "p2", "theta_meas", "p1_meas", "p2_meas"],
    )?;
    let fmi2_me_trace = work.join("linux64").join("fmi2_me_trace.txt");
    let fmi2_summary = summary(&expect_success(
        &host_output(&fmi2_hosts.linux, &me.args_for(&fmi2_sos[0], &fmi2_me_trace))?,
        "the FMI 2.0 host's ME run of the plant",
    )?);
    let mut me_traces = Vec::new();
    for t in &targets {
        let trace = work.join(t.platform.fmi3_tuple()).join("me_trace.txt");
        // MeTrace and LoopSpec spell the paths for Wine when the library is a DLL.
        let args = me.args_for(&t.libraries[0], &trace);
        let out = expect_success(
            &run_on(t.platform, &args)?,
            &format!(
                "the FMI 3.0 host's ME run of the plant on {}",
                t.platform.fmi3_tuple()
            ),
        )?;
        me_traces.push((t.platform, trace, summary(&out)));
    }
    ensure!(
        me_traces[0].2 == fmi2_summary,
        "the plant's ME runs differ between FMI 2.0 and FMI 3.0 on x86_64-linux:\n  FMI 2.0 {fmi2_summary}\n  FMI 3.0 {}",
        me_traces[0].2
    );
    compare_me_traces_as(
        &fmi2_me_trace,
        &me_traces[0].1,
        me.rows(),
        ("FMI 2.0 x86_64-linux", "FMI 3.0 x86_64-linux"),
    )?;
    println!(
        "fmi3 check: the plant's Model Exchange through the fmi3 ME calls, {} rows bit-identical to the FMI 2.0 \
         host's on x86_64-linux ({})",
        me.rows(),
        fmi2_summary.trim_start_matches("result: ")
    );
    checks += 1;
    for (p, trace, s) in &me_traces[1..] {
        ensure!(
            *s == me_traces[0].2,
            "the plant's FMI 3.0 ME runs differ:\n  x86_64-linux {}\n  {} {s}",
            me_traces[0].2,
            p.fmi3_tuple()
        );
        compare_me_traces_as(
            &me_traces[0].1,
            trace,
            me.rows(),
            ("x86_64-linux", p.fmi3_tuple()),
        )?;
        println!(
            "fmi3 check: the plant's FMI 3.0 Model Exchange on {} ({}) bit-identical to x86_64-linux",
            p.fmi3_tuple(),
            runner(*p)
        );
        checks += 1;
    }

    // ---- hardening on the emulated platforms
    let plant_token = model_description::guid(plant_info);
    for t in &targets[1..] {
        let lib = lib_arg(t.platform, &t.libraries[0]);
        let text = expect_success(
            &run_on(t.platform, &["wrong-token".into(), lib.clone()])?,
            &format!("instantiating with a wrong token on {}", t.platform.fmi3_tuple()),
        )?;
        ensure!(
            text.contains("returned NULL") && text.contains("does not match"),
            "a wrong instantiation token on {}: expected NULL and a logged mismatch, got:\n{text}",
            t.platform.fmi3_tuple()
        );
        let text = expect_success(
            &run_on(
                t.platform,
                &["cycles".into(), lib, plant_token.clone(), "200".into()],
            )?,
            &format!("200 instantiate/free cycles on {}", t.platform.fmi3_tuple()),
        )?;
        ensure!(
            text.contains("200 instantiate/free cycles"),
            "cycles on {}:\n{text}",
            t.platform.fmi3_tuple()
        );
        println!(
            "fmi3 check: on {} a wrong token gives NULL with a logged reason; 200 instantiate/free cycles",
            t.platform.fmi3_tuple()
        );
        checks += 2;
    }

    // ---- a panic inside the model: fmi3Error with the message, and the host goes on (the fault
    // FMU through the FMI 3.0 adapter, built alone so that it exports the fmi3* set only)
    let faults = build_fault_fmu3(&work)?;
    let fault_token = model_description::guid(&fault_fmu::INFO);
    for (t, lib) in targets.iter().zip(&faults) {
        let args = [
            "panic".to_owned(),
            lib_arg(t.platform, lib),
            fault_token.clone(),
            fault_fmu::vr::FAULT_KIND.to_string(),
            fault_fmu::kind::PANIC.to_string(),
            fault_fmu::vr::FAULT_TIME.to_string(),
            "0.05".to_owned(),
        ];
        let what = format!("a panic inside the model on {}", t.platform.fmi3_tuple());
        let text = expect_success(&run_on(t.platform, &args)?, &what)?;
        ensure!(
            text.contains("returned fmi3Error")
                && text.contains("injected panic")
                && text.contains("a new instance ran 10 steps after the panic"),
            "{what}: expected fmi3Error, the panic's message logged and a new instance running, got:\n{text}"
        );
        println!(
            "fmi3 check: on {} ({}) a panic inside the model gives fmi3Error with its message; a new instance runs on",
            t.platform.fmi3_tuple(),
            runner(t.platform)
        );
        checks += 1;
    }

    println!("fmi3 check: newest glibc symbol version each .so needs:");
    for line in &glibc_report {
        println!("  {line}");
    }
    println!("fmi3 check: {checks} passed, 0 failed");
    Ok(())
}

/// The FMI 3.0 fault FMU (`tests/fault-fmu/export-fmi3`) for each of [`PLATFORMS`], copied into
/// `work/<tuple>/`: natively with the cargo that runs xtask, the others with their cross target.
fn build_fault_fmu3(work: &Path) -> anyhow::Result<Vec<PathBuf>> {
    const PACKAGE: &str = "fault-fmu3";
    const ID: &str = "fault_fmu3";
    let mut libs = Vec::new();
    for p in PLATFORMS {
        let built = match crate::cross::of(p) {
            Some(cross) => {
                cross.build(&[PACKAGE])?;
                cross.output(ID)
            }
            None => {
                crate::run::cargo(&["build", "--release", "-p", PACKAGE])?;
                target_dir().join("release").join(format!("lib{ID}.so"))
            }
        };
        let dir = work.join(p.fmi3_tuple());
        std::fs::create_dir_all(&dir)?;
        let lib = dir.join(built.file_name().context("a library file name")?);
        std::fs::copy(&built, &lib).with_context(|| format!("copying {}", built.display()))?;
        if p == Platform::X86_64Windows {
            check_pe_api(&lib, Api::Fmi3)?;
        } else {
            check_elf_api(&lib, Api::Fmi3)?;
        }
        libs.push(lib);
    }
    Ok(libs)
}

fn lib_arg(p: Platform, lib: &Path) -> String {
    if p == Platform::X86_64Windows {
        dll_arg(lib)
    } else {
        path_arg(lib)
    }
}

fn runner(p: Platform) -> &'static str {
    match p {
        Platform::X86_64Windows => "under Wine",
        Platform::Aarch64Linux => "under qemu-aarch64",
        _ => "native",
    }
}

fn summary(out: &str) -> String {
    out.lines()
        .find(|l| l.starts_with("result:"))
        .unwrap_or("")
        .to_owned()
}

/// Runs an aarch64 Linux program under qemu-user with the aarch64 glibc as its prefix.
fn qemu(exe: &Path, args: &[String]) -> anyhow::Result<Output> {
    ensure!(
        Path::new(AARCH64_SYSROOT).join("lib/libc.so.6").is_file(),
        "{AARCH64_SYSROOT}/lib/libc.so.6 is missing: run {}",
        AARCH64_LINUX.setup_scripts[0]
    );
    let mut cmd = Command::new(QEMU);
    cmd.arg("-L").arg(AARCH64_SYSROOT).arg(exe).args(args);
    output_within(cmd, &format!("{QEMU} {}", exe.display()))
        .with_context(|| format!("running {QEMU} (installed by {})", AARCH64_LINUX.setup_scripts[0]))
}
