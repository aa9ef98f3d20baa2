//! Issue 5, harness side, case 1: broken FMU files. Each one, put in place of the plant in the
//! paper's closed loop, must make `harness run` fail with exit code 1 and a message naming the
//! file and what is wrong, write no result file, and leave nothing in its temporary directory.
//! The broken archives are made here from the packaged plant FMU.

mod common;

use std::path::Path;

use child_timeout::CommandExt as _;

use common::*;

/// Rewrites one entry of an archive: new bytes, or `None` to drop it.
type EntryEdit = Box<dyn Fn(&str, Vec<u8>) -> Option<Vec<u8>>>;

/// How to make a broken plant FMU from the good one.
enum Make {
    /// Replace the whole file.
    Bytes(Vec<u8>),
    /// Rewrite the entries of the archive.
    Edit(EntryEdit),
}

fn edit_md(f: impl Fn(String) -> String + 'static) -> Make {
    Make::Edit(Box::new(move |n, d| {
        if n == "modelDescription.xml" {
            Some(f(String::from_utf8(d).unwrap()).into_bytes())
        } else {
            Some(d)
        }
    }))
}

/// The archive bytes with 64 bytes flipped inside the compressed data of entry `name` (found
/// after its local file header), leaving the zip's directory intact.
fn damage_entry(archive: &[u8], name: &str) -> Vec<u8> {
    let at = archive
        .windows(name.len())
        .position(|w| w == name.as_bytes())
        .expect("the entry's local header");
    let mut out = archive.to_vec();
    for b in &mut out[at + name.len() + 4096..at + name.len() + 4096 + 64] {
        *b ^= 0x5a;
    }
    out
}

#[test]
fn broken_fmu_files_fail_with_the_file_and_the_reason_and_leave_no_temp_files() {
    let fmus = fmu_dir();
    let plant = fmus.join("ehra_plant.fmu");
    let ctrl = fmus.join("ehra_controller.fmu");
    let good = std::fs::read(&plant).unwrap();
    let cases: Vec<(&str, Make, Vec<&str>)> = vec![
        (
            "random_bytes.fmu",
            Make::Bytes(garbage(4096, 7)),
            vec!["random_bytes.fmu: not a zip archive"],
        ),
        (
            "truncated.fmu",
            Make::Bytes(good[..good.len() / 2].to_vec()),
            vec!["truncated.fmu: not a zip archive"],
        ),
        (
            // A zip whose directory is intact but whose compressed binary is damaged. The reason
            // depends on the bytes the damage lands in, so on the binary: an invalid code gives
            // "corrupt deflate stream", a stream that still decodes fails its CRC-32 ("Invalid
            // checksum", seen with the zig-linked .so). Either way the entry is named.
            "corrupt_entry.fmu",
            Make::Bytes(damage_entry(&good, "binaries/linux64/ehra_plant.so")),
            vec!["corrupt_entry.fmu: entry \"binaries/linux64/ehra_plant.so\": cannot extract it: "],
        ),
        (
            "no_model_description.fmu",
            Make::Edit(Box::new(|n, d| (n != "modelDescription.xml").then_some(d))),
            vec!["no_model_description.fmu: the archive has no modelDescription.xml at its root"],
        ),
        (
            "fmi4.fmu",
            edit_md(|s| s.replacen("fmiVersion=\"2.0\"", "fmiVersion=\"4.0\"", 1)),
            vec![
                "fmi4.fmu!/modelDescription.xml:",
                "fmiVersion is \"4.0\": only FMI 2.0 and FMI 3.0 are supported",
            ],
        ),
        // An FMI 2.0 description relabelled 3.0 is read as FMI 3.0, which names the token.
        (
            "fmi3.fmu",
            edit_md(|s| s.replacen("fmiVersion=\"2.0\"", "fmiVersion=\"3.0\"", 1)),
            vec![
                "fmi3.fmu!/modelDescription.xml:2:1:",
                "lacks the required attribute `instantiationToken`",
            ],
        ),
        (
            "other_root.fmu",
            edit_md(|_| "<?xml version=\"1.0\"?>\n<html><body>not a model</body></html>\n".into()),
            vec![
                "other_root.fmu!/modelDescription.xml:2:1:",
                "root element is <html>, not <fmiModelDescription>",
            ],
        ),
        (
            "not_xml.fmu",
            edit_md(|_| "plant = { J = 1.0 }\n".into()),
            vec!["not_xml.fmu!/modelDescription.xml:1:1:"],
        ),
        (
            "half_xml.fmu",
            edit_md(|s| s[..s.len() / 2].to_string()),
            vec!["half_xml.fmu!/modelDescription.xml:"],
        ),
        (
            "no_binary.fmu",
            Make::Edit(Box::new(|n, d| (!n.starts_with("binaries/")).then_some(d))),
            vec![
                "no_binary.fmu: missing binary binaries/linux64/ehra_plant.so",
                "no shared library for this platform",
            ],
        ),
        (
            "garbage_binary.fmu",
            Make::Edit(Box::new(|n, d| {
                Some(if n.starts_with("binaries/") {
                    garbage(8192, 3)
                } else {
                    d
                })
            })),
            vec![
                "component \"plant\"",
                "garbage_binary.fmu",
                "cannot load the FMU binary",
            ],
        ),
        (
            "wrong_guid.fmu",
            edit_md(|s| {
                let i = s.find("guid=\"").unwrap() + 6;
                let j = i + s[i..].find('"').unwrap();
                format!("{}{{00000000-0000-0000-0000-000000000000}}{}", &s[..i], &s[j..])
            }),
            vec![
                "fmi2Instantiate of \"plant\" from ",
                "wrong_guid.fmu failed (returned NULL; GUID {00000000-0000-0000-0000-000000000000})",
                "the FMU's last message: ",
            ],
        ),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (name, make, expected) in cases {
        let sub = dir.path().join(name.trim_end_matches(".fmu"));
        std::fs::create_dir_all(&sub).unwrap();
        let bad = sub.join(name);
        match make {
            Make::Bytes(b) => std::fs::write(&bad, b).unwrap(),
            Make::Edit(f) => rewrite_fmu(&plant, &bad, f),
        }
        let ssd = write_loop_ssd(&sub, &bad, &ctrl);
        let sc = write_scenario(&sub, "s.toml", &ssd, "stop_time = 1.0\nstep = 0.01");
        let run = harness(&["run", sc.to_str().unwrap(), "-o", "x.csv"], &sub);
        run.assert_failed_cleanly(name);
        // Every message names the broken file (the loader adds the component and system).
        run.assert_stderr_has(name, &[name]);
        run.assert_stderr_has(name, &expected);
        assert!(
            !sub.join("x.csv").exists(),
            "{name}: no result for a run that never started"
        );
        assert!(
            !sub.join("x.incomplete.csv").exists(),
            "{name}: nothing was computed"
        );
        run.assert_temp_clean(name);
    }
}

#[test]
fn the_harness_unpacks_into_tmpdir_so_the_clean_temp_checks_mean_something() {
    let fmus = fmu_dir();
    let dir = tempfile::tempdir().unwrap();
    let ssd = write_loop_ssd(
        dir.path(),
        &fmus.join("ehra_plant.fmu"),
        &fmus.join("ehra_controller.fmu"),
    );
    let sc = write_scenario(dir.path(), "s.toml", &ssd, "stop_time = 0.1\nstep = 0.01");
    // A TMPDIR that cannot be written: the harness must fail to unpack, so it does use TMPDIR.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_harness"))
        .args(["run", sc.to_str().unwrap(), "-o", "x.csv"])
        .current_dir(dir.path())
        .env("TMPDIR", Path::new("/nonexistent/harness-tmp"))
        .timed_output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("cannot create a temporary directory"), "{err}");
    // And a good run through `harness()` leaves its TMPDIR empty too.
    let run = harness(&["run", sc.to_str().unwrap(), "-o", "ok.csv"], dir.path());
    assert!(run.out.status.success(), "{}", run.stderr());
    run.assert_temp_clean("good run");
}
