//! The variable table of `ehra_plant.fmu` (SPEC §4): the single source of truth from which the
//! modelDescription.xml and the GUID are rendered. Each variable is declared once, in
//! [`fmi_model::variables!`]: its value reference (the `vr` constant), its table entry and its
//! binding to [`PlantFmu`] — the field a parameter or input is read from and written to
//! (`set(params.d_p)`), or what an output, a state derivative or an event indicator is read from
//! (`get(outputs.theta)`, `get(state_derivatives[0])`). The get/set dispatch of `fmu.rs` is
//! generated from those bindings. Start values of parameters are those of
//! [`PlantParams::DEFAULT`].

use model_description::{
    DefaultExperiment, ModelCapabilities, ModelExchangeInfo, ModelInfo, STANDARD_LOG_CATEGORIES, Variability,
};

use crate::fmu::PlantFmu;
use crate::params::PlantParams;

use vr::*;

// Dependencies of outputs and state derivatives on states and inputs (ModelStructure). A
// Co-Simulation master reads from them that no output depends directly on an input except
// `load_torque` and `zeta4`; Model Exchange reads the sparsity of the Jacobian.
/// Measured outputs are sampled (discrete): they depend on no continuous state or input.
const SAMPLED: &[u32] = &[];
/// `load_torque = payload_force·r`.
const FROM_PAYLOAD: &[u32] = &[PAYLOAD_FORCE];
/// `zeta4`: ζ̇3 − f̂(θ, ω) − ĝ(θ)·u involves every state, the pump speed and the payload.
const FROM_EVERYTHING: &[u32] = &[THETA, OMEGA, P1, P2, PUMP_SPEED_CMD, PAYLOAD_FORCE];
/// θ̇ = ω.
const DER_THETA_DEPS: &[u32] = &[OMEGA];
/// ω̇: torque from pressures, friction, end stops and payload (no pump speed).
const DER_OMEGA_DEPS: &[u32] = &[THETA, OMEGA, P1, P2, PAYLOAD_FORCE];
/// Ṗ1, Ṗ2: volumes (θ), displacement (ω), leakage and valves (P1, P2), pump flow.
const DER_P_DEPS: &[u32] = &[THETA, OMEGA, P1, P2, PUMP_SPEED_CMD];

const D: PlantParams = PlantParams::DEFAULT;

fmi_model::variables! {
    model: PlantFmu;
    /// Value references. Inputs 1–9, outputs 10–99, parameters 100–199.
    pub mod vr;
    /// Every variable of the plant FMU.
    pub const VARIABLES;

    real PUMP_SPEED_CMD = 1, "pump_speed_cmd", set(pump_speed_cmd), |v| v
        .input()
        .start(0.0)
        .unit("rad/s")
        .display_unit("rpm")
        .describe("Commanded pump shaft speed u; saturated at +-u_max inside the model (motor limit). Positive pumps oil into chamber 1 and turns theta positive");
    real PAYLOAD_FORCE = 2, "payload_force", set(payload_force), |v| v
        .input()
        .start(50.0)
        .unit("N")
        .describe("Gravity payload force on the drum; the payload torque payload_force*r opposes positive theta");
    real THETA_MEAS = 10, "theta_meas", get(outputs.theta_meas), |v| v
        .output()
        .unit("rad")
        .display_unit("deg")
        .variability(Variability::Discrete)
        .depends_on(SAMPLED)
        .describe("Encoder reading: (2*pi/enc_counts)*round((theta + noise)/(2*pi/enc_counts)), sampled at t0 + k*sensor_period and held in between");
    real P1_MEAS = 11, "p1_meas", get(outputs.p1_meas), |v| v
        .output()
        .unit("Pa")
        .display_unit("bar")
        .variability(Variability::Discrete)
        .depends_on(SAMPLED)
        .describe("Chamber 1 pressure transducer reading p1 + noise (sigma_p), sampled at t0 + k*sensor_period and held in between");
    real P2_MEAS = 12, "p2_meas", get(outputs.p2_meas), |v| v
        .output()
        .unit("Pa")
        .display_unit("bar")
        .variability(Variability::Discrete)
        .depends_on(SAMPLED)
        .describe("Chamber 2 pressure transducer reading p2 + noise (sigma_p), sampled at t0 + k*sensor_period and held in between");
    real THETA = 13, "theta", get(outputs.theta), |v| v
        .output()
        .unit("rad")
        .display_unit("deg")
        .depends_on(&[THETA])
        .describe("True shaft angle (0 = mid-stroke)");
    real OMEGA = 14, "omega", get(outputs.omega), |v| v
        .output()
        .unit("rad/s")
        .depends_on(&[OMEGA])
        .describe("True shaft angular velocity");
    real P1 = 15, "p1", get(outputs.p1), |v| v
        .output()
        .unit("Pa")
        .display_unit("bar")
        .depends_on(&[P1])
        .describe("True chamber 1 pressure (gauge)");
    real P2 = 16, "p2", get(outputs.p2), |v| v
        .output()
        .unit("Pa")
        .display_unit("bar")
        .depends_on(&[P2])
        .describe("True chamber 2 pressure (gauge)");
    real LOAD_TORQUE = 17, "load_torque", get(outputs.load_torque), |v| v
        .output()
        .unit("N.m")
        .depends_on(FROM_PAYLOAD)
        .describe("Payload torque payload_force*r (opposes positive theta)");
    real ZETA4 = 18, "zeta4", get(outputs.zeta4), |v| v
        .output()
        .unit("rad/s3")
        .depends_on(FROM_EVERYTHING)
        .describe("True lumped disturbance zeta4 = d/dt(domega/dt) - f_nom(theta, omega) - g_nom(theta)*u with the controller's nominal model (the *_nom parameters) and the saturated pump speed u");
    real Q_CHECK1 = 19, "q_check1", get(outputs.q_check1), |v| v
        .output()
        .unit("m3/s")
        .display_unit("l/min")
        .depends_on(&[P1])
        .describe("Check (supplement) valve flow, tank to chamber 1");
    real Q_CHECK2 = 20, "q_check2", get(outputs.q_check2), |v| v
        .output()
        .unit("m3/s")
        .display_unit("l/min")
        .depends_on(&[P2])
        .describe("Check (supplement) valve flow, tank to chamber 2");
    real Q_RELIEF1 = 21, "q_relief1", get(outputs.q_relief1), |v| v
        .output()
        .unit("m3/s")
        .display_unit("l/min")
        .depends_on(&[P1])
        .describe("Relief valve flow, chamber 1 to tank");
    real Q_RELIEF2 = 22, "q_relief2", get(outputs.q_relief2), |v| v
        .output()
        .unit("m3/s")
        .display_unit("l/min")
        .depends_on(&[P2])
        .describe("Relief valve flow, chamber 2 to tank");
    real D_P = 100, "D_p", set(params.d_p), |v| v
        .parameter()
        .start(D.d_p)
        .unit("m3/rad")
        .display_unit("cm3/rev")
        .min(0.0)
        .describe("Pump displacement (0.97 cc/rev)");
    real D_R = 101, "D_R", set(params.d_r), |v| v
        .parameter()
        .start(D.d_r)
        .unit("m3/rad")
        .display_unit("cm3/rev")
        .min(0.0)
        .describe("Actuator displacement (27.54 cc/rev); V1 = V01 + D_R*theta");
    real J = 102, "J", set(params.j), |v| v
        .parameter()
        .start(D.j)
        .unit("kg.m2")
        .min(0.0)
        .describe("Load inertia");
    real BETA_E = 103, "beta_e", set(params.beta_e), |v| v
        .parameter()
        .start(D.beta_e)
        .unit("Pa")
        .min(0.0)
        .describe("Effective bulk modulus of the oil");
    real K_LK = 104, "k_lk", set(params.k_lk), |v| v
        .parameter()
        .start(D.k_lk)
        .unit("m3/(s.Pa)")
        .display_unit("l/(min.bar)")
        .min(0.0)
        .describe("Lumped cross-port leakage (pump + actuator): leakage flow k_lk*(p1 - p2)");
    real B = 105, "B", set(params.b), |v| v
        .parameter()
        .start(D.b)
        .unit("N.m.s/rad")
        .min(0.0)
        .describe("Viscous friction coefficient");
    real T_C = 106, "T_c", set(params.t_c), |v| v
        .parameter()
        .start(D.t_c)
        .unit("N.m")
        .min(0.0)
        .describe("Coulomb friction torque T_c*tanh(omega/v_c) (1 N.m in the exp-like variant)");
    real V_C = 107, "v_c", set(params.v_c), |v| v
        .parameter()
        .start(D.v_c)
        .unit("rad/s")
        .min(0.0)
        .describe("Velocity scale of the tanh regularisation of Coulomb friction");
    real R = 108, "r", set(params.r), |v| v
        .parameter()
        .start(D.r)
        .unit("m")
        .min(0.0)
        .describe("Payload drum radius: load torque = payload_force*r");
    real V01 = 109, "V01", set(params.v01), |v| v
        .parameter()
        .start(D.v01)
        .unit("m3")
        .display_unit("cm3")
        .min(0.0)
        .describe("Chamber 1 volume (chamber + line) at theta = 0");
    real V02 = 110, "V02", set(params.v02), |v| v
        .parameter()
        .start(D.v02)
        .unit("m3")
        .display_unit("cm3")
        .min(0.0)
        .describe("Chamber 2 volume (chamber + line) at theta = 0");
    real P_T = 111, "P_T", set(params.p_t), |v| v
        .parameter()
        .start(D.p_t)
        .unit("Pa")
        .display_unit("bar")
        .describe("Tank pressure (gauge)");
    real P_CR = 112, "P_cr", set(params.p_cr), |v| v
        .parameter()
        .start(D.p_cr)
        .unit("Pa")
        .display_unit("bar")
        .min(0.0)
        .describe("Check valve cracking pressure: a check valve opens below P_T - P_cr");
    real K_CV = 113, "K_cv", set(params.k_cv), |v| v
        .parameter()
        .start(D.k_cv)
        .unit("m3/(s.Pa)")
        .display_unit("l/(min.bar)")
        .min(0.0)
        .describe("Check valve flow gradient");
    real P_SET = 114, "P_set", set(params.p_set), |v| v
        .parameter()
        .start(D.p_set)
        .unit("Pa")
        .display_unit("bar")
        .describe("Relief valve setting (gauge)");
    real K_RV = 115, "K_rv", set(params.k_rv), |v| v
        .parameter()
        .start(D.k_rv)
        .unit("m3/(s.Pa)")
        .display_unit("l/(min.bar)")
        .min(0.0)
        .describe("Relief valve flow gradient");
    real THETA_MAX = 116, "theta_max", set(params.theta_max), |v| v
        .parameter()
        .start(D.theta_max)
        .unit("rad")
        .display_unit("deg")
        .min(0.0)
        .describe("End-stop angle: the stroke is +-theta_max");
    real U_MAX = 117, "u_max", set(params.u_max), |v| v
        .parameter()
        .start(D.u_max)
        .unit("rad/s")
        .display_unit("rpm")
        .min(0.0)
        .describe("Pump speed limit (3000 rpm); pump_speed_cmd is saturated at +-u_max");
    integer ENC_COUNTS = 118, "enc_counts", set(params.enc_counts), |v| v
        .parameter()
        .start_int(D.enc_counts)
        .range_int(1, i32::MAX)
        .describe("Encoder counts per revolution (5000 P/R x 4 quadrature)");
    real SIGMA_THETA = 119, "sigma_theta", set(params.sigma_theta), |v| v
        .parameter()
        .start(D.sigma_theta)
        .unit("rad")
        .min(0.0)
        .describe("Standard deviation of the encoder noise added before quantisation");
    real SIGMA_P = 120, "sigma_p", set(params.sigma_p), |v| v
        .parameter()
        .start(D.sigma_p)
        .unit("Pa")
        .display_unit("bar")
        .min(0.0)
        .describe("Standard deviation of the pressure transducer noise");
    integer SEED = 121, "seed", set(params.seed), |v| v
        .parameter()
        .start_int(D.seed)
        .describe("Seed of the sensor noise generator (xoshiro256++); three normal draws per sensor sample, whatever the sigmas");
    real SENSOR_PERIOD = 127, "sensor_period", set(params.sensor_period), |v| v
        .parameter()
        .start(D.sensor_period)
        .unit("s")
        .min(crate::params::MIN_SENSOR_PERIOD)
        .describe("Sampling period of theta_meas, p1_meas and p2_meas: sampled at t0 + k*sensor_period (a time event in Model Exchange) and held in between, whatever the master's step");
    real THETA0 = 122, "theta0", set(params.theta0), |v| v
        .parameter()
        .start(D.theta0)
        .unit("rad")
        .display_unit("deg")
        .describe("Initial angle; the initial pressures hold the payload in static equilibrium");
    boolean PAYLOAD_INERTIA = 123, "payload_inertia", set(params.payload_inertia), |v| v
        .parameter()
        .start_bool(D.payload_inertia)
        .describe("Add the payload mass |payload_force|/g*r^2 to the inertia J");
    real K_ES = 124, "k_es", set(params.k_es), |v| v
        .parameter()
        .start(D.k_es)
        .unit("N.m/rad")
        .min(0.0)
        .describe("End-stop stiffness beyond +-theta_max");
    real C_ES = 125, "c_es", set(params.c_es), |v| v
        .parameter()
        .start(D.c_es)
        .unit("N.m.s/rad")
        .min(0.0)
        .describe("End-stop damping beyond +-theta_max");
    real EPS_POS = 126, "eps_pos", set(params.eps_pos), |v| v
        .parameter()
        .start(D.eps_pos)
        .unit("Pa")
        .display_unit("bar")
        .min(0.0)
        .describe("Width of the smooth regularisation pos(x) = (x + sqrt(x^2 + eps^2))/2 of the valve characteristics (0.02 bar)");
    real SOLVER_REL_TOL = 130, "solver_rel_tol", set(params.solver_rel_tol), |v| v
        .parameter()
        .start(D.solver_rel_tol)
        .unit("1")
        .min(0.0)
        .describe("Relative tolerance of the internal adaptive solver");
    real SOLVER_ABS_TOL_THETA = 131, "solver_abs_tol_theta", set(params.solver_abs_tol_theta), |v| v
        .parameter()
        .start(D.solver_abs_tol_theta)
        .unit("rad")
        .min(0.0)
        .describe("Absolute tolerance of the internal solver on theta");
    real SOLVER_ABS_TOL_OMEGA = 132, "solver_abs_tol_omega", set(params.solver_abs_tol_omega), |v| v
        .parameter()
        .start(D.solver_abs_tol_omega)
        .unit("rad/s")
        .min(0.0)
        .describe("Absolute tolerance of the internal solver on omega");
    real SOLVER_ABS_TOL_P = 133, "solver_abs_tol_p", set(params.solver_abs_tol_p), |v| v
        .parameter()
        .start(D.solver_abs_tol_p)
        .unit("Pa")
        .min(0.0)
        .describe("Absolute tolerance of the internal solver on the pressures");
    real SOLVER_MAX_STEP = 134, "solver_max_step", set(params.solver_max_step), |v| v
        .parameter()
        .start(D.solver_max_step)
        .unit("s")
        .min(0.0)
        .describe("Largest internal step of the solver (it never steps across a communication point)");
    integer SOLVER_MAX_SUBSTEPS = 135, "solver_max_substeps", set(params.solver_max_substeps), |v| v
        .parameter()
        .start_int(D.solver_max_substeps)
        .range_int(1, i32::MAX)
        .describe("Most internal step attempts per communication step; beyond it fmi2DoStep returns fmi2Discard");
    integer SOLVER = 136, "solver", set(params.solver), |v| v
        .parameter()
        .start_int(D.solver)
        .range_int(5, 8)
        .describe("Method of the internal solver, by its order: 5 = Dormand-Prince 5(4), 8 = Dormand-Prince 8(5,3) (other values are rejected)");
    real J_NOM = 140, "J_nom", set(params.nominal.j), |v| v
        .parameter()
        .start(D.nominal.j)
        .unit("kg.m2")
        .min(0.0)
        .describe("Nominal inertia of the controller's model, used for the zeta4 output");
    real D_R_NOM = 141, "D_R_nom", set(params.nominal.d_r), |v| v
        .parameter()
        .start(D.nominal.d_r)
        .unit("m3/rad")
        .display_unit("cm3/rev")
        .min(0.0)
        .describe("Nominal actuator displacement, used for the zeta4 output");
    real D_P_NOM = 142, "D_p_nom", set(params.nominal.d_p), |v| v
        .parameter()
        .start(D.nominal.d_p)
        .unit("m3/rad")
        .display_unit("cm3/rev")
        .min(0.0)
        .describe("Nominal pump displacement, used for the zeta4 output");
    real BETA_E_NOM = 143, "beta_e_nom", set(params.nominal.beta_e), |v| v
        .parameter()
        .start(D.nominal.beta_e)
        .unit("Pa")
        .min(0.0)
        .describe("Nominal bulk modulus, used for the zeta4 output");
    real V01_NOM = 144, "V01_nom", set(params.nominal.v01), |v| v
        .parameter()
        .start(D.nominal.v01)
        .unit("m3")
        .display_unit("cm3")
        .min(0.0)
        .describe("Nominal chamber 1 volume at theta = 0, used for the zeta4 output");
    real V02_NOM = 145, "V02_nom", set(params.nominal.v02), |v| v
        .parameter()
        .start(D.nominal.v02)
        .unit("m3")
        .display_unit("cm3")
        .min(0.0)
        .describe("Nominal chamber 2 volume at theta = 0, used for the zeta4 output");
    // State derivatives last, so that adding them moved no index of the variables before.
    /// State derivatives (Model Exchange), in the order of the continuous states.
    real DER_THETA = 30, "der(theta)", get(state_derivatives[0]), |v| v
        .derivative_of(THETA)
        .unit("rad/s")
        .depends_on(DER_THETA_DEPS)
        .describe("State derivative d(theta)/dt = omega (Model Exchange)");
    real DER_OMEGA = 31, "der(omega)", get(state_derivatives[1]), |v| v
        .derivative_of(OMEGA)
        .unit("rad/s2")
        .depends_on(DER_OMEGA_DEPS)
        .describe("State derivative d(omega)/dt: net torque over inertia, the end stops' regime held between events (Model Exchange)");
    real DER_P1 = 32, "der(p1)", get(state_derivatives[2]), |v| v
        .derivative_of(P1)
        .unit("Pa/s")
        .depends_on(DER_P_DEPS)
        .describe("State derivative d(p1)/dt: bulk modulus law of chamber 1 (Model Exchange)");
    real DER_P2 = 33, "der(p2)", get(state_derivatives[3]), |v| v
        .derivative_of(P2)
        .unit("Pa/s")
        .depends_on(DER_P_DEPS)
        .describe("State derivative d(p2)/dt: bulk modulus law of chamber 2 (Model Exchange)");
    // The event indicators last: FMI 3.0 declares them as variables, FMI 2.0 leaves them out.
    /// The event indicators as FMI 3.0 variables (FMI 2.0 only counts them).
    real EI_UPPER_STOP = 150, "event_indicator_upper_stop", get(event_indicator_values[0]), |v| v
        .event_indicator()
        .unit("rad")
        .describe("Event indicator theta - theta_max: the upper end stop is met where it changes sign (FMI 3.0 Model Exchange)");
    real EI_LOWER_STOP = 151, "event_indicator_lower_stop", get(event_indicator_values[1]), |v| v
        .event_indicator()
        .unit("rad")
        .describe("Event indicator theta + theta_max: the lower end stop is met where it changes sign (FMI 3.0 Model Exchange)");
}

/// The model description of the plant FMU.
pub static INFO: ModelInfo = ModelInfo {
    model_name: "EHRA plant",
    model_identifier: "ehra_plant",
    description: "Electro-hydraulic rotary actuator (pump-controlled vane actuator with check and relief \
                  valves, leakage, friction, gravity payload, end stops, encoder and pressure sensors) \
                  with its own adaptive solver",
    author: "EHRA FMU toolkit developers",
    version: env!("CARGO_PKG_VERSION"),
    generation_tool: concat!("ehra-plant-model ", env!("CARGO_PKG_VERSION")),
    variables: VARIABLES,
    enumeration_types: &[],
    real_types: &[],
    log_categories: STANDARD_LOG_CATEGORIES,
    default_experiment: DefaultExperiment {
        start_time: 0.0,
        stop_time: 20.0,
        tolerance: None,
        step_size: 0.01,
    },
    // The analytic Jacobian of src/jacobian.rs, in both interfaces.
    capabilities: ModelCapabilities {
        provides_directional_derivative: true,
        ..ModelCapabilities::DEFAULT
    },
    // θ − θ_max and θ + θ_max (the end stops); no step events.
    model_exchange: Some(ModelExchangeInfo {
        number_of_event_indicators: 2,
        completed_integrator_step_not_needed: true,
    }),
};
