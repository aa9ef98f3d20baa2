//! `cargo xtask test`, last step: the packaged win64 binaries are what a Windows user needs and
//! compute what the Linux ones compute.
//!
//! - Each packaged DLL and `.so` exports exactly the FMI 2.0 functions of its interfaces: the 34
//!   Co-Simulation ones, or 44 with Model Exchange when its table offers it (`objdump -p`/`-T`);
//!   each DLL imports only DLLs that every Windows has (`x86_64-w64-mingw32-objdump -p`); neither
//!   the DLLs nor the linux64 `.so` files import a transcendental function of the platform's C
//!   library (they use the portable `libm` crate, which is what makes the next checks possible).
//! - One C host (`tests/wine/fmu_host.c`), built with gcc for Linux and with MinGW-w64 as a real
//!   Windows program, runs S1 (HOSMC + EHGO, 20 s, 10 ms; settings and wiring resolved by the
//!   harness from `scenarios/S1.toml` and the packaged `.ssp`) from the `.so` files natively and
//!   from the `.dll` files under Wine: both traces must be equal bit for bit, and the Linux one
//!   equal to the harness's own run of the same plan.
//! - The same host integrates one Model Exchange instance by explicit Euler (`fmu_host me`): the
//!   plant under the open-loop pump-speed schedule of its ME tests and the test-only bouncing
//!   ball; the linux64 and win64 traces must be equal bit for bit.
//! - Under Wine: a wrong GUID gives NULL and a logged message; a panic inside a model (the fault
//!   FMU, cross-built here) gives `fmi2Error` and the host carries on; 1000 instantiate/free cycles.
//!
//! Wine 8 (Debian 12) lacks Windows 10's `bcryptprimitives.dll`, which Rust's std imports; a
//! test-only stand-in (`tests/wine/bcryptprimitives_standin.c`) sits next to the Windows host.
//! The Wine prefix lives in `target/wine-prefix` (created by the first run, reused after).

//!
//! The parts: [`symbols`] (what the binaries export and import), [`hosts`] (the C host built for
//! both platforms, against the standard's headers), [`traces`] (the closed loop's plan, the
//! harness's own run of it, and the bit-for-bit comparison).

mod fmi3;
mod hosts;
mod symbols;
mod traces;

pub use fmi3::run as run_fmi3;

use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use anyhow::{Context, bail, ensure};
use child_timeout::CommandExt;

use crate::fmus;
use crate::package::{fmu_dir, test_fmu_dir};
use crate::paths::target_dir;
use crate::platform::{self, Packaging, Platform};
use crate::win64;

use hosts::{build_hosts, dll_arg};
use symbols::{CONTROLLER_EXPM_MATH, check_elf_exports, check_no_platform_math_in_elf, check_pe_interface};
use traces::{MeTrace, RECORDED, compare_me_traces, compare_traces, loop_spec, open_loop_pump_speed};

const WINE: &str = "/usr/lib/wine/wine64";
pub(super) const MINGW_OBJDUMP: &str = "x86_64-w64-mingw32-objdump";
pub fn run() -> anyhow::Result<()> {
    if platform::host()? != Platform::X86_64Linux {
        println!("wine check: skipped (the win64 binaries are cross-built and run under Wine on Linux only)");
        return Ok(());
    }
    let work = target_dir().join("wine-check");
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(&work)?;
    let mut checks = 0;

    // The packaged binaries, unpacked side by side per platform; each exports exactly the
    // functions of the interfaces its table offers.
    let mut dlls = Vec::new();
    let mut sos = Vec::new();
    let mut offers_me = Vec::new();
    for f in fmus::all() {
        let fmu = fmu_dir().join(f.fmu_file_name());
        dlls.push(extract(&fmu, Platform::X86_64Windows, f.identifier, &work)?);
        sos.push(extract(&fmu, Platform::X86_64Linux, f.identifier, &work)?);
        offers_me.push(f.model_info()?.model_exchange.is_some());
    }
    // The Model Exchange test FMU (target/test-fmu): its ME trace below.
    let ball = fmus::test_only()
        .into_iter()
        .find(|f| f.identifier == "bouncing_ball")
        .context("the bouncing ball is a test FMU")?;
    let ball_fmu = test_fmu_dir().join(ball.fmu_file_name());
    let ball_dll = extract(&ball_fmu, Platform::X86_64Windows, ball.identifier, &work)?;
    let ball_so = extract(&ball_fmu, Platform::X86_64Linux, ball.identifier, &work)?;
    dlls.push(ball_dll.clone());
    sos.push(ball_so.clone());
    offers_me.push(ball.model_info()?.model_exchange.is_some());
    for (dll, &me) in dlls.iter().zip(&offers_me) {
        check_pe_interface(dll, me)?;
        checks += 1;
    }
    for (so, &me) in sos.iter().zip(&offers_me) {
        check_elf_exports(so, me)?;
        let controller = so.file_stem().is_some_and(|n| n == "ehra_controller");
        check_no_platform_math_in_elf(so, if controller { CONTROLLER_EXPM_MATH } else { &[] })?;
        checks += 2;
    }

    // The fault FMU, cross-built with the same toolchain (std is already built in target/win64).
    win64::build(&["fault-fmu"])?;
    let fault_dll = work.join("win64").join("fault_fmu.dll");
    std::fs::copy(win64::output("fault_fmu"), &fault_dll)?;
    check_pe_interface(&fault_dll, false)?;
    checks += 1;

    let hosts = build_hosts(&work)?;
    let wine = Wine::new()?;

    // S1 from the .so files on Linux and from the .dll files under Wine.
    let spec = loop_spec()?;
    let linux_trace = work.join("linux64").join("s1_trace.txt");
    let windows_trace = work.join("win64").join("s1_trace.txt");
    let t = std::time::Instant::now();
    let mut args = vec!["loop".to_owned()];
    args.extend(spec.args_for(&sos, &linux_trace));
    println!("wine check: $ {} {}", hosts.linux.display(), args.join(" "));
    expect_success(&host_output(&hosts.linux, &args)?, "the Linux host's S1 run")?;
    let linux_secs = t.elapsed().as_secs_f64();
    let t = std::time::Instant::now();
    let mut args = vec!["loop".to_owned()];
    args.extend(spec.args_for(&dlls, &windows_trace));
    expect_success(
        &wine.run(&hosts.windows, &args)?,
        "the Windows host's S1 run under Wine",
    )?;
    let wine_secs = t.elapsed().as_secs_f64();
    let (steps, max_error) = compare_traces(&linux_trace, &windows_trace)?;
    println!(
        "wine check: S1 HOSMC + EHGO, {steps} rows of {} columns bit-identical on linux64 ({linux_secs:.1} s) \
         and win64 under Wine ({wine_secs:.1} s); max |theta - theta_ref| over t >= 2 s = {:.2} mrad",
        RECORDED.len(),
        max_error * 1e3
    );
    checks += 1;
    // The C host is a faithful master: its Linux trace is the harness's own run of S1.
    let ours = std::fs::read_to_string(&linux_trace)?;
    for (k, (c, h)) in ours.lines().zip(&spec.harness_rows).enumerate() {
        ensure!(
            c == h,
            "the C host and the harness differ at row {k} of S1:\n  C host  {c}\n  harness {h}"
        );
    }
    ensure!(
        ours.lines().count() == spec.harness_rows.len(),
        "the C host and the harness recorded different row counts"
    );
    println!("wine check: the C host's linux64 trace equals the harness's run of S1 bit for bit");
    checks += 1;

    // Model Exchange: the C host's explicit Euler over the ME interface, on linux64 natively and
    // on win64 under Wine, bit for bit: the plant with the open-loop input schedule (3 s, 10 µs
    // Euler steps, a row every 10 ms), and the bouncing ball (time and state events).
    let plant_info = <ehra_plant_model::PlantFmu as fmi2::Model>::info();
    let schedule: Vec<(&str, f64, f64)> = open_loop_pump_speed(300)
        .into_iter()
        .map(|(t, u)| ("pump_speed_cmd", t, u))
        .chain([("payload_force", 0.0, 50.0)])
        .collect();
    let plant_me = MeTrace::new(
        plant_info,
        (3.0, 1e-5, 1000),
        &[],
        &schedule,
        &["theta", "omega", "p1", "p2", "theta_meas", "p1_meas", "p2_meas"],
    )?;
    let ball_me = MeTrace::new(
        ball.model_info()?,
        (2.0, 1e-4, 100),
        &[],
        &[("u", 1.0, 2.0)],
        &["h", "v"],
    )?;
    for (name, trace, so, dll) in [
        ("ehra_plant", &plant_me, &sos[0], &dlls[0]),
        ("bouncing_ball", &ball_me, &ball_so, &ball_dll),
    ] {
        let linux_trace = work.join("linux64").join(format!("{name}_me_trace.txt"));
        let windows_trace = work.join("win64").join(format!("{name}_me_trace.txt"));
        let linux = expect_success(
            &host_output(&hosts.linux, &trace.args_for(so, &linux_trace))?,
            &format!("the Linux host's ME run of {name}"),
        )?;
        let windows = expect_success(
            &wine.run(&hosts.windows, &trace.args_for(dll, &windows_trace))?,
            &format!("the Windows host's ME run of {name} under Wine"),
        )?;
        let summary = |out: &str| {
            out.lines()
                .find(|l| l.starts_with("result:"))
                .unwrap_or("")
                .to_owned()
        };
        ensure!(
            summary(&linux) == summary(&windows),
            "the ME runs of {name} differ:\n  linux64 {}\n  win64   {}",
            summary(&linux),
            summary(&windows)
        );
        compare_me_traces(&linux_trace, &windows_trace, trace.rows())?;
        println!(
            "wine check: {name} Model Exchange by explicit Euler, {} rows bit-identical on linux64 and win64 \
             under Wine ({})",
            trace.rows(),
            summary(&linux).trim_start_matches("result: ")
        );
        checks += 1;
    }

    // Hardening, under Wine.
    let plant_dll = dll_arg(&dlls[0]);
    let out = wine.run(&hosts.windows, &["wrong-guid".into(), plant_dll.clone()])?;
    let text = expect_success(&out, "instantiating with a wrong GUID under Wine")?;
    ensure!(
        text.contains("fmi2Instantiate returned NULL") && text.contains("does not match"),
        "a wrong GUID under Wine: expected NULL and a logged mismatch, got:\n{text}"
    );
    checks += 1;

    let fault = <fault_fmu::FaultFmu as fmi2::Model>::info();
    let out = wine.run(
        &hosts.windows,
        &[
            "panic".into(),
            dll_arg(&fault_dll),
            model_description::guid(fault),
            fault_fmu::vr::FAULT_KIND.to_string(),
            fault_fmu::kind::PANIC.to_string(),
            fault_fmu::vr::FAULT_TIME.to_string(),
            "0.05".into(),
        ],
    )?;
    let text = expect_success(&out, "a panic inside the model under Wine")?;
    ensure!(
        text.contains("returned fmi2Error")
            && text.contains("injected panic")
            && text.contains("a new instance ran 10 steps after the panic"),
        "a panic inside the model under Wine: expected fmi2Error, the panic's message logged and \
         the host carrying on, got:\n{text}"
    );
    checks += 1;

    let plant_guid = model_description::guid(<ehra_plant_model::PlantFmu as fmi2::Model>::info());
    let out = wine.run(
        &hosts.windows,
        &["cycles".into(), plant_dll, plant_guid, "1000".into()],
    )?;
    let text = expect_success(&out, "1000 instantiate/free cycles under Wine")?;
    ensure!(
        text.contains("1000 instantiate/free cycles"),
        "cycles under Wine:\n{text}"
    );
    checks += 1;

    println!("wine check: {checks} passed, 0 failed");
    Ok(())
}

/// Unpacks `binaries/<platform>/<id>.<ext>` of a packaged FMI 2.0 FMU into `<work>/<platform>/`.
fn extract(fmu: &Path, platform: Platform, identifier: &str, work: &Path) -> anyhow::Result<PathBuf> {
    extract_from(fmu, platform.fmi_name(), platform, identifier, work)
}

/// Unpacks `binaries/<folder>/<id>.<ext>` of a packaged FMU into `<work>/<folder>/`.
fn extract_from(
    fmu: &Path,
    folder: &str,
    platform: Platform,
    identifier: &str,
    work: &Path,
) -> anyhow::Result<PathBuf> {
    let member = format!("binaries/{folder}/{}", platform.fmu_library_name(identifier));
    let file = std::fs::File::open(fmu)
        .with_context(|| format!("opening {} (run `cargo xtask package`)", fmu.display()))?;
    let mut zip = zip::ZipArchive::new(file).with_context(|| format!("reading {}", fmu.display()))?;
    let mut entry = zip
        .by_name(&member)
        .with_context(|| format!("{} has no {member}", fmu.display()))?;
    let mut data = Vec::new();
    entry.read_to_end(&mut data)?;
    let dir = work.join(folder);
    std::fs::create_dir_all(&dir)?;
    let path = dir.join(platform.fmu_library_name(identifier));
    std::fs::write(&path, data)?;
    Ok(path)
}

/// Wine with its own prefix in `target/wine-prefix`, no debug chatter and no Mono/Gecko
/// installers (the host is a console program).
struct Wine {
    prefix: PathBuf,
}

impl Wine {
    fn new() -> anyhow::Result<Self> {
        ensure!(
            Path::new(WINE).is_file(),
            "{WINE} is missing: run scripts/setup_windows_toolchain.sh"
        );
        let prefix = target_dir().join("wine-prefix");
        std::fs::create_dir_all(&prefix)?;
        Ok(Self { prefix })
    }

    fn run(&self, exe: &Path, args: &[String]) -> anyhow::Result<Output> {
        let mut cmd = Command::new(WINE);
        cmd.arg(exe)
            .args(args)
            .current_dir(exe.parent().context("the host has a directory")?)
            .env("WINEPREFIX", &self.prefix)
            .env("WINEDEBUG", "-all")
            .env("WINEDLLOVERRIDES", "mscoree,mshtml=")
            .env_remove("DISPLAY");
        output_within(cmd, &format!("{WINE} {}", exe.display()))
    }
}

fn host_output(exe: &Path, args: &[String]) -> anyhow::Result<Output> {
    let mut cmd = Command::new(exe);
    cmd.args(args);
    output_within(cmd, &exe.display().to_string())
}

/// How long one host run may take (S1 under qemu-aarch64 takes seconds; Wine's first start in a
/// new prefix well under a minute).
const HOST_RUN_LIMIT: std::time::Duration = std::time::Duration::from_secs(300);

/// Runs `cmd` to its end and returns what it printed; killed, and an error naming `what`, after
/// [`HOST_RUN_LIMIT`] (child-timeout's wait, the one every test's child runs under).
fn output_within(mut cmd: Command, what: &str) -> anyhow::Result<Output> {
    cmd.timed_output_within(HOST_RUN_LIMIT)
        .with_context(|| format!("running {what}"))
}

/// The host's stdout when it exited with 0, else an error with everything it printed.
fn expect_success(out: &Output, what: &str) -> anyhow::Result<String> {
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    if !out.status.success() {
        bail!(
            "{what} failed ({}):\n{stdout}{}",
            out.status,
            String::from_utf8_lossy(&out.stderr)
        );
    }
    Ok(stdout)
}
