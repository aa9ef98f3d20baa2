//! Issue 5, harness side, case 3: bad scenario and SSP files are rejected *before any FMU binary
//! is loaded*, with the file, the line and the key or element.
//!
//! The proof that nothing is loaded: every case runs against the paper's closed loop whose FMUs
//! carry the real `modelDescription.xml` but a binary of random bytes. Loading either binary fails
//! ("cannot load the FMU binary", checked by the control case), so a case that reports its own
//! mistake instead was rejected from the XML and TOML alone.

mod common;

use std::path::{Path, PathBuf};

use common::*;

const LOAD_ERROR: &str = "cannot load the FMU binary";

/// The packaged plant and controller with their binaries replaced by random bytes.
fn garbage_fmus(dir: &Path) -> (PathBuf, PathBuf) {
    let fmus = fmu_dir();
    let out = |name: &str, seed: u64| {
        let p = dir.join(format!("garbage_{name}"));
        rewrite_fmu(&fmus.join(name), &p, |n, d| {
            Some(if n.starts_with("binaries/") {
                garbage(4096, seed)
            } else {
                d
            })
        });
        p
    };
    (out("ehra_plant.fmu", 1), out("ehra_controller.fmu", 2))
}

/// Run `scenario` (a file in `dir`) and check: exit code 1, every `expected` text in the error, no
/// load error (nothing was loaded), no CSV, a clean temp dir.
fn assert_rejected_before_loading(dir: &Path, scenario: &Path, expected: &[&str]) {
    let what = scenario.file_name().unwrap().to_string_lossy().into_owned();
    let run = harness(&["run", scenario.to_str().unwrap(), "-o", "x.csv"], dir);
    run.assert_failed_cleanly(&what);
    run.assert_stderr_has(&what, expected);
    assert!(
        !run.stderr().contains(LOAD_ERROR),
        "{what}: a binary was loaded before the check:\n{}",
        run.stderr()
    );
    assert!(
        !dir.join("x.csv").exists() && !dir.join("x.incomplete.csv").exists(),
        "{what}"
    );
    run.assert_temp_clean(&what);
}

#[test]
fn control_a_valid_scenario_on_the_garbage_fmus_fails_to_load_them() {
    let dir = tempfile::tempdir().unwrap();
    let (plant, ctrl) = garbage_fmus(dir.path());
    let ssd = write_loop_ssd(dir.path(), &plant, &ctrl);
    let sc = write_scenario(dir.path(), "ok.toml", &ssd, "stop_time = 1.0\nstep = 0.01");
    let run = harness(&["run", sc.to_str().unwrap()], dir.path());
    run.assert_failed_cleanly("control");
    run.assert_stderr_has(
        "control",
        &[LOAD_ERROR, "garbage_ehra_plant.fmu", "component \"plant\""],
    );
    run.assert_temp_clean("control");
}

#[test]
fn bad_scenarios_are_rejected_with_file_line_and_key_before_loading() {
    let dir = tempfile::tempdir().unwrap();
    let (plant, ctrl) = garbage_fmus(dir.path());
    let ssd = write_loop_ssd(dir.path(), &plant, &ctrl);
    // Line 1 is `description`, line 2 `system`, the body starts on line 3.
    let cases: &[(&str, &str, &[&str])] = &[
        (
            "unknown_key.toml",
            "stop_time = 1.0\nstep = 0.01\ncolour = \"red\"",
            &["unknown_key.toml:5:1: unknown field `colour`"],
        ),
        (
            "unknown_input_key.toml",
            "stop_time = 1.0\nstep = 0.01\n[[inputs]]\nvariable = \"plant.payload_force\"\npoints = [[0.0, 1.0]]\ninterp = \"linear\"",
            &["unknown_input_key.toml:8:1: unknown field `interp`"],
        ),
        (
            "wrong_type_step.toml",
            "stop_time = 1.0\nstep = \"small\"",
            &["wrong_type_step.toml:4:8: invalid type: string \"small\", expected f64"],
        ),
        (
            "wrong_type_table.toml",
            "stop_time = 1.0\nstep = 0.01\nparameters = 3",
            &["wrong_type_table.toml:5:14: invalid type: integer `3`"],
        ),
        (
            "negative_step.toml",
            "stop_time = 1.0\nstep = -0.01",
            &["negative_step.toml:4:8: key `step`: the step must be positive and finite, got -0.01"],
        ),
        (
            "stop_before_start.toml",
            "start_time = 1.0\nstop_time = 0.5\nstep = 0.01",
            &["stop_before_start.toml:4:13: key `stop_time`: stop time 0.5 is not after start time 1"],
        ),
        (
            // The stop time comes from the system's DefaultExperiment (1 s).
            "start_after_system_stop.toml",
            "start_time = 5.0\nstep = 0.01",
            &[
                "start_after_system_stop.toml:3:14: key `start_time`: stop time 1 is not after start time 5",
                "loop.ssd",
            ],
        ),
        (
            "unknown_variable.toml",
            "stop_time = 1.0\nstep = 0.01\n[parameters.plant]\nbogus_gain = 1.0",
            &[
                "unknown_variable.toml:6:1: key `parameters.plant.bogus_gain`",
                "instance \"plant\" (EHRA plant) has no variable \"bogus_gain\"",
            ],
        ),
        (
            "wrong_value_type.toml",
            "stop_time = 1.0\nstep = 0.01\n[parameters.plant]\nT_c = true",
            &[
                "wrong_value_type.toml:6:1: key `parameters.plant.T_c`: \"plant.T_c\" is of type Real, but a Boolean",
            ],
        ),
        (
            "unknown_instance.toml",
            "stop_time = 1.0\nstep = 0.01\n[parameters.plnt]\nJ = 1.0",
            &["unknown_instance.toml:5:", "the system has no instance \"plnt\""],
        ),
        (
            "unknown_record.toml",
            "stop_time = 1.0\nstep = 0.01\nrecord = [\"plant.thetta\"]",
            &[
                "unknown_record.toml:5:10: key `record`",
                "instance \"plant\" has no variable \"thetta\"",
            ],
        ),
        (
            "schedule_on_output.toml",
            "stop_time = 1.0\nstep = 0.01\n[[inputs]]\nvariable = \"plant.theta\"\npoints = [[0.0, 1.0]]",
            &[
                "schedule_on_output.toml:6:12: key `inputs.variable`",
                "a schedule drives a Real input",
            ],
        ),
        (
            "two_schedules.toml",
            "stop_time = 1.0\nstep = 0.01\n[[inputs]]\nvariable = \"plant.payload_force\"\npoints = [[0.0, 1.0]]\n\
             [[inputs]]\nvariable = \"plant.payload_force\"\npoints = [[0.0, 2.0]]",
            &[
                "two_schedules.toml:9:12: key `inputs.variable`",
                "is already driven by an earlier schedule",
            ],
        ),
        (
            "ragged_grid.toml",
            "stop_time = 1.0\nstep = 0.3",
            &["ragged_grid.toml:4:8: key `step`: 1 − 0 is not a whole number of steps of 0.3"],
        ),
    ];
    for (name, body, expected) in cases {
        let sc = write_scenario(dir.path(), name, &ssd, body);
        assert_rejected_before_loading(dir.path(), &sc, expected);
    }
}

/// An .ssd text of the closed loop with the garbage FMUs, then `edit`ed.
fn edited_ssd(
    dir: &Path,
    name: &str,
    extra: &[(&str, &str, &str, &str)],
    edit: &dyn Fn(String) -> String,
) -> PathBuf {
    let (plant, ctrl) = (
        dir.join("garbage_ehra_plant.fmu"),
        dir.join("garbage_ehra_controller.fmu"),
    );
    let conns: Vec<_> = LOOP_CONNECTIONS.iter().chain(extra).copied().collect();
    let p = write_ssd(dir, name, &[("plant", &plant), ("controller", &ctrl)], &conns);
    let text = edit(std::fs::read_to_string(&p).unwrap());
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn bad_ssp_system_files_are_rejected_with_file_line_and_element_before_loading() {
    let dir = tempfile::tempdir().unwrap();
    garbage_fmus(dir.path());
    let same = |s: String| s;
    // write_ssd layout: components on lines 6–7, the four loop connections on lines 10–13, an
    // extra connection on line 14, the DefaultExperiment on line 16 (17 with an extra connection).
    type Case<'a> = (
        &'a str,
        Vec<(&'a str, &'a str, &'a str, &'a str)>,
        Box<dyn Fn(String) -> String>,
        Vec<&'a str>,
    );
    let cases: Vec<Case> = vec![
        (
            "duplicate_component.ssd",
            vec![],
            Box::new(|s: String| {
                s.replace(
                    "    </ssd:Elements>",
                    "      <ssd:Component name=\"plant\" source=\"garbage_ehra_plant.fmu\"/>\n    </ssd:Elements>",
                )
            }),
            vec![
                "duplicate_component.ssd:8:",
                "a second component named \"plant\" (names must be unique in a system)",
            ],
        ),
        (
            "unknown_element.ssd",
            vec![],
            Box::new(|s: String| {
                s.replace(
                    "    </ssd:Elements>",
                    "      <ssd:Componnent name=\"x\"/>\n    </ssd:Elements>",
                )
            }),
            vec![
                "unknown_element.ssd:8:",
                "unknown element <Componnent> in <Elements>",
            ],
        ),
        (
            "unknown_attribute.ssd",
            vec![],
            Box::new(|s: String| s.replacen("startConnector=", "startConector=", 1)),
            vec![
                "unknown_attribute.ssd:10:",
                "unknown attribute `startConector` of <Connection>",
            ],
        ),
        (
            "unknown_attribute_value.ssd",
            vec![],
            Box::new(|s: String| s.replace("stopTime=\"1\"", "stopTime=\"one\"")),
            vec![
                "unknown_attribute_value.ssd:16:",
                "attribute `stopTime`: `one` is not an xs:double",
            ],
        ),
        (
            "stop_before_start.ssd",
            vec![],
            Box::new(|s: String| {
                s.replace("startTime=\"0\" stopTime=\"1\"", "startTime=\"2\" stopTime=\"1\"")
            }),
            vec![
                "stop_before_start.ssd:16:",
                "stop time 1 is not after start time 2",
            ],
        ),
        (
            "negative_step.ssd",
            vec![],
            Box::new(|s: String| {
                s.replace(
                    "stopTime=\"1\"/>",
                    "stopTime=\"1\"><ssd:Annotations><ssc:Annotation type=\"com.opensimulationplatform\">\
                     <FixedStepAlgorithm baseStepSize=\"-0.01\"/></ssc:Annotation></ssd:Annotations></ssd:DefaultExperiment>",
                )
            }),
            vec![
                "negative_step.ssd:16:",
                "`baseStepSize`: the step must be positive and finite, got -0.01",
            ],
        ),
        (
            "dangling_component.ssd",
            vec![("plant", "zeta4", "controler", "theta_ref_ext")],
            Box::new(same),
            vec![
                "dangling_component.ssd:14:",
                "connection refers to unknown element \"controler\" (components: plant, controller)",
            ],
        ),
        (
            "dangling_variable.ssd",
            vec![("plant", "theta_mess", "controller", "theta_ref_ext")],
            Box::new(same),
            vec![
                "dangling_variable.ssd:14: connection plant.theta_mess → controller.theta_ref_ext",
                "instance \"plant\" has no variable \"theta_mess\"",
            ],
        ),
        (
            // The controller declares its connectors: a connection must use one of them.
            "undeclared_connector.ssd",
            vec![],
            Box::new(|s: String| {
                s.replacen(
                    "garbage_ehra_controller.fmu\" implementation=\"CoSimulation\"/>",
                    "garbage_ehra_controller.fmu\" implementation=\"CoSimulation\"><ssd:Connectors>\
                     <ssd:Connector name=\"theta_meas\" kind=\"input\"/><ssd:Connector name=\"p1_meas\" kind=\"input\"/>\
                     <ssd:Connector name=\"pump_speed_cmd\" kind=\"output\"/></ssd:Connectors></ssd:Component>",
                    1,
                )
            }),
            vec![
                "undeclared_connector.ssd:12:",
                "connector \"p2_meas\", which component \"controller\" does not declare (its connectors: theta_meas, p1_meas, pump_speed_cmd)",
            ],
        ),
        (
            "output_to_parameter.ssd",
            vec![("plant", "theta", "controller", "Kp")],
            Box::new(same),
            vec![
                "output_to_parameter.ssd:14:",
                "the end \"controller.Kp\" is parameter (must be an input)",
            ],
        ),
        (
            // zeta4 depends on the plant's pump input; the pump command on the external reference.
            "algebraic_loop.ssd",
            vec![("plant", "zeta4", "controller", "theta_ref_ext")],
            Box::new(same),
            vec![
                "algebraic_loop.ssd: algebraic loop:",
                "plant.zeta4",
                "controller.theta_ref_ext",
                "controller.pump_speed_cmd",
                "plant.pump_speed_cmd",
            ],
        ),
    ];
    for (name, extra, edit, expected) in cases {
        let ssd = edited_ssd(dir.path(), name, &extra, &*edit);
        let sc = write_scenario(
            dir.path(),
            &format!("{}.toml", name.trim_end_matches(".ssd")),
            &ssd,
            "stop_time = 1.0\nstep = 0.01",
        );
        assert_rejected_before_loading(dir.path(), &sc, &expected);
    }
}

#[test]
fn a_bad_parameter_file_is_rejected_with_its_line_before_loading() {
    let dir = tempfile::tempdir().unwrap();
    let (plant, ctrl) = garbage_fmus(dir.path());
    let ssd = write_loop_ssd(dir.path(), &plant, &ctrl);
    std::fs::write(
        dir.path().join("gains.ssv"),
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="g">
  <ssv:Parameters>
    <ssv:Parameter name="Kp"><ssv:Reel value="1.0"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>
"#,
    )
    .unwrap();
    let sc = write_scenario(
        dir.path(),
        "ssv.toml",
        &ssd,
        "stop_time = 1.0\nstep = 0.01\nparameter_files = [{ instance = \"controller\", file = \"gains.ssv\" }]",
    );
    assert_rejected_before_loading(
        dir.path(),
        &sc,
        &[
            "ssv.toml:5:",
            "key `parameter_files.file`",
            "gains.ssv:4:",
            "unknown element <Reel> in <Parameter>",
        ],
    );
}

#[test]
fn paper_also_checks_every_scenario_before_loading() {
    let dir = tempfile::tempdir().unwrap();
    let (plant, ctrl) = garbage_fmus(dir.path());
    let ssd = write_loop_ssd(dir.path(), &plant, &ctrl);
    let scen = dir.path().join("scenarios");
    std::fs::create_dir_all(&scen).unwrap();
    write_scenario(
        &scen,
        "S9.toml",
        &ssd,
        "stop_time = 1.0\nstep = 0.01\n[parameters.controller]\nKpp = 1.0",
    );
    let run = harness(&["paper", "--scenarios", "scenarios", "--out", "out"], dir.path());
    run.assert_failed_cleanly("paper");
    run.assert_stderr_has("paper", &["S9.toml:6:1: key `parameters.controller.Kpp`"]);
    assert!(!run.stderr().contains(LOAD_ERROR), "{}", run.stderr());
    run.assert_temp_clean("paper");
}
