//! The work–precision study of the plant's Co-Simulation solver (issue 15 item 7), run by
//! `cargo xtask work-precision` (a release build of this program):
//!
//! 1. for each paper scenario and each of the four controllers, record the closed loop's input
//!    sequence (pump speed command and payload force at every communication point) from an
//!    in-process run with the plant's solver settings as they are;
//! 2. replay each sequence open loop through the plant with each candidate method (`solver` 5 and
//!    8) at the relative tolerances 1e-4 … 1e-10 (absolute tolerances scaled with it,
//!    `integration_tests::work_precision`), and judge each replay against the independent
//!    reference (the SPEC's right-hand side written again, under classical RK4 at two fine fixed
//!    steps: their disagreement bounds its own error, and is added to every error);
//! 3. measure where the steps go at the shipped tolerance (accepted and rejected steps per
//!    communication step, the histogram of the mean sub-step per communication step) and what a
//!    forced stop costs (inputs held over 50 ms, replayed in 10 ms and in 50 ms calls);
//! 4. write `work_precision.csv` (one row per run, method and tolerance), `reference_check.csv`,
//!    `steps.csv`, `work_precision.svg` (every method's curve in one plot) and
//!    `work_precision.md` (the summary per method and tolerance) into the output folder.
//!
//! It also replays issue 2's valve-heavy square wave (full pump speed against 50 N, 20 s), which
//! the default must keep within 1e-6 rad and 100 Pa (fmu-plant/tests/solver_accuracy.rs), as a
//! separate "stress" section: it is not a paper scenario.
//!
//! Exits non-zero, naming the run, if a replay fails or the reference is not converged far below
//! the bounds it judges (1e-7 rad, 10 Pa).

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use ehra_controller_model::ControllerKind;
use ehra_plant_model::PlantParams;
use integration_tests::scenario_loop::{InputRecord, PAPER_SCENARIOS, ScenarioModels};
use integration_tests::work_precision::{
    ABS_PER_REL, CSV_HEADER, Errors, PRESSURE_BOUND, REL_TOLS, Reference, Row, SOLVERS, Summary, THETA_BOUND,
    csv_line, independent_reference, replay_timed, with_scaled_tol, with_solver,
};

#[derive(Parser)]
#[command(
    name = "work_precision",
    about = "Work–precision study of the plant's CS solver"
)]
struct Args {
    /// Output folder [default: <workspace>/target/work-precision].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Scenarios to run (comma-separated names of scenarios/*.toml) [default: the paper's seven].
    #[arg(long, value_delimiter = ',')]
    scenarios: Vec<String>,
    /// RK4 steps per communication step of the middle independent reference run (the
    /// reference takes twice as many, its convergence check half as many).
    #[arg(long, default_value_t = 4000)]
    rk4_substeps: u32,
    /// The candidate methods (`solver` values) [default: 5,8].
    #[arg(long, value_delimiter = ',')]
    solvers: Vec<i32>,
    /// Replays per tolerance; the fastest one's wall time is reported.
    #[arg(long, default_value_t = 3)]
    repeat: u32,
    /// Absolute tolerances per unit of relative tolerance for θ [rad], ω [rad/s], P [Pa] (the
    /// study's scaling; the reference always uses the default one).
    #[arg(long, value_delimiter = ',', default_values_t = ABS_PER_REL)]
    abs_per_rel: Vec<f64>,
    /// Skip the valve-heavy square-wave stress case.
    #[arg(long)]
    no_stress: bool,
}

impl Args {
    fn scaling(&self) -> [f64; 3] {
        [self.abs_per_rel[0], self.abs_per_rel[1], self.abs_per_rel[2]]
    }
}

/// The name of the square-wave stress case in the tables.
const STRESS: &str = "stress";

/// Issue 2's bounds for the stress case (1e-6 rad, 100 Pa) over the paper's (1e-7 rad, 10 Pa).
const STRESS_LOOSER: f64 = 10.0;

/// A recorded input sequence and where it came from.
struct Run {
    scenario: String,
    controller: String,
    params: PlantParams,
    record: InputRecord,
}

/// Issue 2 §4's input: ±u_max square wave of period 1 s, the positive part 51 % of it centred on
/// t = 0, against 50 N, 20 s in 10 ms steps (as fmu-plant/tests/solver_accuracy.rs).
fn stress_run() -> Run {
    let params = PlantParams::default();
    let (step, steps, force) = (0.01, 2000, 50.0);
    let duty = 0.51;
    let pump = (0..steps)
        .map(|k| {
            let phase = (f64::from(k) * step).rem_euclid(1.0);
            if phase < duty / 2.0 || phase >= 1.0 - duty / 2.0 {
                params.u_max
            } else {
                -params.u_max
            }
        })
        .collect();
    Run {
        scenario: STRESS.into(),
        controller: "square_wave".into(),
        record: InputRecord {
            step,
            pump_speed_cmd: pump,
            payload_force: vec![force; steps as usize],
            states: Vec::new(),
        },
        params,
    }
}

fn record_runs(names: &[String]) -> Result<Vec<Run>, String> {
    let mut runs = Vec::new();
    for name in names {
        let sc = ScenarioModels::load(name)?;
        let params = sc.plant_params().clone();
        for kind in ControllerKind::ALL {
            let record = sc.record_inputs(kind, &params)?;
            runs.push(Run {
                scenario: sc.name.clone(),
                controller: kind.name().to_owned(),
                params: params.clone(),
                record,
            });
        }
    }
    Ok(runs)
}

struct Checked {
    run: Run,
    reference: Reference,
    rows: Vec<Row>,
    /// At the shipped tolerance, per method: accepted and rejected steps of every communication
    /// step.
    steps: Vec<(i32, Vec<(u32, u32)>)>,
}

/// Accepted and rejected sub-steps of every communication step of a replay.
fn steps_per_comm_step(
    params: &PlantParams,
    rec: &integration_tests::scenario_loop::InputRecord,
) -> Result<Vec<(u32, u32)>, String> {
    let mut plant = ehra_plant_model::Plant::new(params.clone(), rec.payload_force[0])?;
    let mut out = Vec::with_capacity(rec.len());
    for (k, (&u, &f)) in rec.pump_speed_cmd.iter().zip(&rec.payload_force).enumerate() {
        plant.set_pump_speed_cmd(u);
        plant.set_payload_force(f);
        plant.step(k as f64 * rec.step, rec.step)?;
        let s = plant.solver_stats();
        out.push((s.accepted, s.rejected));
    }
    Ok(out)
}

fn study(run: Run, args: &Args, solvers: &[i32]) -> Result<Checked, String> {
    let what = format!("{} {}", run.scenario, run.controller);
    let reference = independent_reference(&run.params, &run.record, args.rk4_substeps);
    let b = reference.self_check;
    // The reference must be good to a tenth of the bounds it judges (the stress case is judged
    // by issue 2's bounds, ten times looser).
    let looser = if run.scenario == STRESS {
        STRESS_LOOSER
    } else {
        1.0
    };
    if b.theta > 0.1 * looser * THETA_BOUND || b.pressure > 0.1 * looser * PRESSURE_BOUND {
        return Err(format!(
            "{what}: the reference is not converged enough: its error may reach {:.2e} rad, \
             {:.2e} Pa; raise --rk4-substeps",
            b.theta, b.pressure
        ));
    }
    let mut rows = Vec::new();
    let mut steps = Vec::new();
    for &solver in solvers {
        let base = with_solver(&run.params, solver);
        for &rel in &REL_TOLS {
            let r = replay_timed(
                &with_scaled_tol(&base, rel, args.scaling()),
                &run.record,
                args.repeat,
            )
            .map_err(|e| format!("{what} solver {solver}: {e}"))?;
            rows.push(Row::new(
                &run.scenario,
                &run.controller,
                solver,
                rel,
                &r,
                &reference,
            ));
        }
        steps.push((solver, steps_per_comm_step(&base, &run.record)?));
    }
    for &solver in solvers {
        let shipped = PlantParams::default().solver_rel_tol;
        if let Some(r) = rows.iter().find(|r| r.solver == solver && r.rel_tol == shipped) {
            eprintln!(
                "{what} solver {solver}: rel {shipped:e}: {:.1} RHS/step, |Δθ| ≤ {:.2e} rad, |ΔP| ≤ {:.2e} Pa",
                r.rhs_per_step, r.errors.theta, r.errors.pressure
            );
        }
    }
    Ok(Checked {
        run,
        reference,
        rows,
        steps,
    })
}

/// What a forced stop costs: the run's inputs held over 50 ms (the value of every fifth step),
/// replayed once in 10 ms calls with the sensors sampled every 10 ms, and once in 50 ms calls
/// with the sensors sampled every 50 ms (same inputs, so nearly the same trajectory; the
/// sensors do not feed back into the state): the difference in RHS evaluations per 50 ms is the
/// cost of four stops (a communication point and a sensor sample each).
fn stop_cost(run: &Run, solver: i32) -> Result<(f64, f64), String> {
    let params = with_solver(&run.params, solver);
    let rec = &run.record;
    let n = rec.len() / 5 * 5;
    let held = |v: &[f64]| (0..n).map(|k| v[k / 5 * 5]).collect::<Vec<f64>>();
    let (pump, force) = (held(&rec.pump_speed_cmd), held(&rec.payload_force));
    let total = |calls: usize, h: f64, stride: usize| -> Result<f64, String> {
        let sampled = PlantParams {
            sensor_period: h,
            ..params.clone()
        };
        let mut plant = ehra_plant_model::Plant::new(sampled, force[0])?;
        let mut sum = 0u64;
        for c in 0..calls {
            plant.set_pump_speed_cmd(pump[c * stride]);
            plant.set_payload_force(force[c * stride]);
            plant.step(c as f64 * h, h)?;
            sum += u64::from(plant.solver_stats().rhs_evaluations);
        }
        Ok(sum as f64 / (n / 5) as f64)
    };
    Ok((total(n, rec.step, 1)?, total(n / 5, 5.0 * rec.step, 5)?))
}

/// The spectral radius max |λ| of the state Jacobian (analytic, `ehra_plant_model::jacobian`) at
/// the end of every communication step of a run, with the inputs of that step.
fn spectral_radii(run: &Run) -> Vec<f64> {
    use ehra_plant_model::mechanics::Contact;
    let p = &run.params;
    let rec = &run.record;
    rec.states
        .iter()
        .zip(rec.pump_speed_cmd.iter().zip(&rec.payload_force))
        .map(|(x, (&u, &f))| {
            let j = ehra_plant_model::jacobian::partials(Contact::of(x[0], p), x, u, f, p).derivatives;
            let m = nalgebra::Matrix4::from_fn(|r, c| j[r][c]);
            m.complex_eigenvalues()
                .iter()
                .map(|l| l.norm())
                .fold(0.0, f64::max)
        })
        .collect()
}

/// One log–log plot of every method's work–precision curve (worst pressure error bound over the
/// paper runs against mean RHS evaluations per step, and the same for θ), as plain SVG.
fn svg_plot(rows: &[Row], solvers: &[i32]) -> String {
    let (w, h, m) = (720.0, 420.0, 70.0);
    let (x0, x1) = (1.0f64, 3.0f64); // log10 RHS/step: 10 … 1000
    let (y0, y1) = (-12.0f64, 5.0f64); // log10 error
    let px = |x: f64| m + (x.log10() - x0) / (x1 - x0) * (w - 1.5 * m);
    let py = |y: f64| h - m - (y.max(1e-12).log10() - y0) / (y1 - y0) * (h - 1.5 * m);
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n\
         <rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    );
    for e in (y0 as i32)..=(y1 as i32) {
        let y = py(10f64.powi(e));
        let _ = writeln!(
            s,
            "<line x1=\"{m}\" y1=\"{y:.1}\" x2=\"{:.1}\" y2=\"{y:.1}\" stroke=\"#ddd\"/><text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"end\">1e{e}</text>",
            w - 0.5 * m,
            m - 5.0,
            y + 4.0
        );
    }
    for e in (x0 as i32)..=(x1 as i32) {
        let x = px(10f64.powi(e));
        let _ = writeln!(
            s,
            "<line x1=\"{x:.1}\" y1=\"{:.1}\" x2=\"{x:.1}\" y2=\"{:.1}\" stroke=\"#ddd\"/><text x=\"{x:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>",
            0.5 * m,
            h - m,
            h - m + 16.0,
            10u32.pow(e as u32)
        );
    }
    let _ = writeln!(
        s,
        "<text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">RHS evaluations per 10 ms step (mean over the paper runs)</text>\n\
         <text x=\"16\" y=\"{:.1}\" transform=\"rotate(-90 16 {:.1})\" text-anchor=\"middle\">worst error bound over the paper runs</text>",
        m + (w - 1.5 * m) / 2.0,
        h - m + 36.0,
        h / 2.0,
        h / 2.0
    );
    let colours = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd"];
    let mut legend_y = 0.5 * m + 10.0;
    for (i, &solver) in solvers.iter().enumerate() {
        let c = colours[i % colours.len()];
        let pts: Vec<Summary> = REL_TOLS
            .iter()
            .filter_map(|&r| Summary::of(rows, solver, r))
            .collect();
        for (unit, dash, key) in [
            (
                "Pa",
                "",
                (|m: &Summary| m.worst_pressure.0) as fn(&Summary) -> f64,
            ),
            ("rad", "6,4", |m: &Summary| m.worst_theta.0),
        ] {
            let path: Vec<String> = pts
                .iter()
                .map(|m| format!("{:.1},{:.1}", px(m.rhs_per_step_mean), py(key(m))))
                .collect();
            let _ = writeln!(
                s,
                "<polyline fill=\"none\" stroke=\"{c}\" stroke-width=\"2\" stroke-dasharray=\"{dash}\" points=\"{}\"/>",
                path.join(" ")
            );
            for m in &pts {
                let _ = writeln!(
                    s,
                    "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"3\" fill=\"{c}\"><title>solver {solver}, rel {:e}: {:.3e} {unit}</title></circle>",
                    px(m.rhs_per_step_mean),
                    py(key(m)),
                    m.rel_tol,
                    key(m)
                );
            }
            let name = if solver == 8 {
                "Dormand-Prince 8(5,3)"
            } else {
                "Dormand-Prince 5(4)"
            };
            let _ = writeln!(
                s,
                "<line x1=\"{:.1}\" y1=\"{legend_y:.1}\" x2=\"{:.1}\" y2=\"{legend_y:.1}\" stroke=\"{c}\" stroke-width=\"2\" stroke-dasharray=\"{dash}\"/><text x=\"{:.1}\" y=\"{:.1}\">solver = {solver} ({name}), pressure [{unit}]</text>",
                w - 3.9 * m,
                w - 3.5 * m,
                w - 3.4 * m,
                legend_y + 4.0
            );
            legend_y += 16.0;
        }
    }
    s.push_str("</svg>\n");
    s
}

/// The summary per tolerance; the margin is to the bounds × `looser` (1 for the paper runs).
fn summary_table(rows: &[Row], solvers: &[i32], scaling: [f64; 3], looser: f64) -> String {
    let mut s = format!(
        "| solver | rel_tol | abs_tol θ, ω, P | RHS evals / step (mean, max run) | wall / step | \
         max \\|Δθ\\| [rad] (run) | max \\|ΔP\\| [Pa] (run) | margin to {:e} rad, {} Pa |\n\
         |---|---|---|---|---|---|---|---|\n",
        THETA_BOUND * looser,
        PRESSURE_BOUND * looser
    );
    for &solver in solvers {
        for &rel in &REL_TOLS {
            let Some(m) = Summary::of(rows, solver, rel) else {
                continue;
            };
            let t = with_scaled_tol(&PlantParams::default(), rel, scaling);
            let _ = writeln!(
                s,
                "| {solver} | {rel:e} | {:.0e}, {:.0e}, {:.0e} | {:.1}, {:.1} | {:.0} ns | {:.2e} ({}) | {:.2e} ({}) | {:.1}× |",
                t.solver_abs_tol_theta,
                t.solver_abs_tol_omega,
                t.solver_abs_tol_p,
                m.rhs_per_step_mean,
                m.rhs_per_step_max,
                m.ns_per_step_mean,
                m.worst_theta.0,
                m.worst_theta.1,
                m.worst_pressure.0,
                m.worst_pressure.1,
                m.margin() * looser
            );
        }
    }
    s
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

fn run(args: &Args) -> Result<(), String> {
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/work-precision"));
    let names: Vec<String> = if args.scenarios.is_empty() {
        PAPER_SCENARIOS.iter().map(|s| s.to_string()).collect()
    } else {
        args.scenarios.clone()
    };
    if args.abs_per_rel.len() != 3 || args.abs_per_rel.iter().any(|&v| !(v > 0.0 && v.is_finite())) {
        return Err(format!(
            "--abs-per-rel {:?}: expected three positive numbers (θ, ω, P), e.g. 1e-2,1,1e7",
            args.abs_per_rel
        ));
    }
    let load_before = load_average();
    let shipped = PlantParams::default();
    eprintln!(
        "recording {} scenario(s) × 4 controllers at the shipped solver settings (rel {:e}, abs {:e} rad, {:e} rad/s, {:e} Pa)",
        names.len(),
        shipped.solver_rel_tol,
        shipped.solver_abs_tol_theta,
        shipped.solver_abs_tol_omega,
        shipped.solver_abs_tol_p
    );
    let mut runs = record_runs(&names)?;
    if !args.no_stress {
        runs.push(stress_run());
    }
    let solvers: Vec<i32> = if args.solvers.is_empty() {
        SOLVERS.to_vec()
    } else {
        args.solvers.clone()
    };
    let mut results = Vec::new();
    for r in runs {
        results.push(study(r, args, &solvers)?);
    }

    std::fs::create_dir_all(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let write = |name: &str, text: &str| {
        let path = out.join(name);
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))
    };
    let mut csv = format!("{CSV_HEADER}\n");
    for c in &results {
        for r in &c.rows {
            csv.push_str(&csv_line(r));
            csv.push('\n');
        }
    }
    write("work_precision.csv", &csv)?;

    let mut check_csv = String::from(
        "scenario,controller,rk4_substeps,rk4_self_check_theta_rad,rk4_self_check_pressure_pa\n",
    );
    let mut worst_ref = Errors::default();
    for c in &results {
        let k = c.reference.self_check;
        let _ = writeln!(
            check_csv,
            "{},{},{},{:.3e},{:.3e}",
            c.run.scenario, c.run.controller, c.reference.substeps, k.theta, k.pressure
        );
        worst_ref.theta = worst_ref.theta.max(k.theta);
        worst_ref.pressure = worst_ref.pressure.max(k.pressure);
    }
    write("reference_check.csv", &check_csv)?;

    // Where the steps go, at the shipped tolerance, over the paper runs.
    let mut steps_csv = String::from("scenario,controller,solver,step,accepted,rejected\n");
    let mut steps_md = String::from(
        "| solver | accepted / comm. step: mean, p50, p90, p99, max | rejected / comm. step: mean, max | \
         mean sub-step per comm. step: share in < 0.1 ms, 0.1–0.3 ms, 0.3–1 ms, 1–3 ms, ≥ 3 ms |\n|---|---|---|---|\n",
    );
    for &solver in &solvers {
        let mut acc = Vec::new();
        let mut rej = Vec::new();
        for c in results.iter().filter(|c| c.run.scenario != STRESS) {
            for (sv, list) in &c.steps {
                if *sv != solver {
                    continue;
                }
                for (k, &(a, r)) in list.iter().enumerate() {
                    let _ = writeln!(
                        steps_csv,
                        "{},{},{solver},{k},{a},{r}",
                        c.run.scenario, c.run.controller
                    );
                    acc.push(a);
                    rej.push(r);
                }
            }
        }
        if acc.is_empty() {
            continue;
        }
        let n = acc.len() as f64;
        let mean = |v: &[u32]| v.iter().map(|&x| f64::from(x)).sum::<f64>() / n;
        let mut sorted = acc.clone();
        sorted.sort_unstable();
        let pct = |q: f64| sorted[((q * (n - 1.0)).round() as usize).min(sorted.len() - 1)];
        let edges = [1e-4, 3e-4, 1e-3, 3e-3];
        let mut bins = [0usize; 5];
        for &a in &acc {
            let mean_step = 0.01 / f64::from(a.max(1));
            bins[edges.iter().filter(|&&e| mean_step >= e).count()] += 1;
        }
        let share: Vec<String> = bins
            .iter()
            .map(|&b| format!("{:.1} %", 100.0 * b as f64 / n))
            .collect();
        let _ = writeln!(
            steps_md,
            "| {solver} | {:.2}, {}, {}, {}, {} | {:.2}, {} | {} |",
            mean(&acc),
            pct(0.5),
            pct(0.9),
            pct(0.99),
            sorted[sorted.len() - 1],
            mean(&rej),
            rej.iter().max().copied().unwrap_or(0),
            share.join(", ")
        );
    }
    write("steps.csv", &steps_csv)?;

    // The cost of forced stops, on the S1 and S3 runs with HOSMC + EHGO and SMC + EHGO.
    let mut stops_md = String::from(
        "| run | solver | RHS per 50 ms in 10 ms calls | in 50 ms calls | cost of 4 stops |\n|---|---|---|---|---|\n",
    );
    for c in results.iter().filter(|c| {
        matches!(c.run.scenario.as_str(), "S1" | "S3")
            && matches!(c.run.controller.as_str(), "HOSMC_EHGO" | "SMC_EHGO")
    }) {
        for &solver in &solvers {
            let (short, long) = stop_cost(&c.run, solver)?;
            let _ = writeln!(
                stops_md,
                "| {} {} | {solver} | {short:.1} | {long:.1} | {:.1} RHS ({:.0} %) |",
                c.run.scenario,
                c.run.controller,
                short - long,
                100.0 * (short - long) / short
            );
        }
    }

    // The Jacobian's spectrum along the closed loops (at every 10 ms point).
    let mut spectrum_md = String::from(
        "| run | max \\|λ\\| [1/s]: p50, p90, p99, max | share of time above 1000 1/s | \
         explicit stability limit at p90 / max: DOPRI5 (\\|hλ\\| ≤ 3.3), DOP853 (\\|hλ\\| ≤ 6) |\n|---|---|---|---|\n",
    );
    for c in results
        .iter()
        .filter(|c| c.run.scenario != STRESS && c.run.controller == "HOSMC_EHGO")
    {
        let mut r = spectral_radii(&c.run);
        if r.is_empty() {
            continue;
        }
        r.sort_by(f64::total_cmp);
        let q = |f: f64| r[((f * (r.len() - 1) as f64).round() as usize).min(r.len() - 1)];
        let above = r.iter().filter(|&&l| l > 1000.0).count() as f64 / r.len() as f64;
        let max = r[r.len() - 1];
        let _ = writeln!(
            spectrum_md,
            "| {} {} | {:.0}, {:.0}, {:.0}, {:.3e} | {:.1} % | {:.1} / {:.3} ms, {:.1} / {:.3} ms |",
            c.run.scenario,
            c.run.controller,
            q(0.5),
            q(0.9),
            q(0.99),
            max,
            100.0 * above,
            3.3e3 / q(0.9),
            3.3e3 / max,
            6e3 / q(0.9),
            6e3 / max
        );
    }

    let paper: Vec<Row> = results
        .iter()
        .filter(|c| c.run.scenario != STRESS)
        .flat_map(|c| c.rows.iter().cloned())
        .collect();
    let stress: Vec<Row> = results
        .iter()
        .filter(|c| c.run.scenario == STRESS)
        .flat_map(|c| c.rows.iter().cloned())
        .collect();
    write("work_precision.svg", &svg_plot(&paper, &solvers))?;
    let mut md = String::from("# Work–precision of the plant's CS solver\n\n");
    let _ = writeln!(
        md,
        "Written by `cargo xtask work-precision`. Inputs recorded from the in-process closed loop \
         of {} with each of the four controllers, at the shipped settings (solver = {}, \
         solver_rel_tol = {:e}); replayed open loop, 10 ms communication steps, with solver = {:?}. \
         Absolute tolerances = rel × ({:e} rad, {:e} rad/s, {:e} Pa).\n",
        names.join(", "),
        shipped.solver,
        shipped.solver_rel_tol,
        solvers,
        args.abs_per_rel[0],
        args.abs_per_rel[1],
        args.abs_per_rel[2]
    );
    let _ = writeln!(
        md,
        "Errors are bounds against the independent reference (the SPEC's right-hand side written \
         again, classical RK4 at h/{}; its error, estimated from its convergence at h/{} and \
         h/{} — at most {:.2e} rad, {:.2e} Pa over all runs — is added to every error).\n",
        2 * args.rk4_substeps.next_multiple_of(2),
        args.rk4_substeps.next_multiple_of(2),
        args.rk4_substeps.div_ceil(2),
        worst_ref.theta,
        worst_ref.pressure
    );
    let _ = writeln!(
        md,
        "Wall time: the fastest of {} replays, release build, load average {} before the run, {} after.\n",
        args.repeat,
        load_before,
        load_average()
    );
    md.push_str("## Paper scenarios (worst run over all of them)\n\n");
    md.push_str(&summary_table(&paper, &solvers, args.scaling(), 1.0));
    if !stress.is_empty() {
        md.push_str("\n## Stress: issue 2's valve-heavy square wave (bound there: 1e-6 rad, 100 Pa)\n\n");
        md.push_str(&summary_table(&stress, &solvers, args.scaling(), STRESS_LOOSER));
    }
    let _ = writeln!(
        md,
        "\n## Where the steps go (paper runs, shipped tolerance rel {:e})\n\n{steps_md}",
        shipped.solver_rel_tol
    );
    let _ = writeln!(
        md,
        "## The cost of forced stops (inputs held over 50 ms, shipped tolerance)\n\n{stops_md}"
    );
    let _ = writeln!(
        md,
        "## The Jacobian's spectrum along the runs (HOSMC + EHGO, every 10 ms)\n\n{spectrum_md}"
    );
    md.push_str(
        "Per run, method and tolerance: `work_precision.csv`; reference self-check: `reference_check.csv`; \
         steps per communication step: `steps.csv`; plot: `work_precision.svg`.\n",
    );
    write("work_precision.md", &md)?;
    println!("{md}");
    eprintln!("wrote {}", out.display());
    Ok(())
}

fn main() -> ExitCode {
    let args = Args::parse();
    match run(&args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("work_precision: {e}");
            ExitCode::FAILURE
        }
    }
}
