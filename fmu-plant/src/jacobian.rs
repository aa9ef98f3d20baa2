//! The analytic Jacobian of the plant: partial derivatives of the state derivatives and of the
//! outputs with respect to the continuous states `[θ, ω, P1, P2]` and the two inputs
//! (`pump_speed_cmd`, `payload_force`), with the end stops' regime held (as between events).
//!
//! Written out by hand from the equations of [`crate::dynamics`], [`crate::hydraulics`] and
//! [`crate::mechanics`] (chain rule, no finite differences), so that one full evaluation costs
//! about as much as two right-hand sides. At the few points where the model is not
//! differentiable the one-sided derivative of the branch the model takes is returned: at the
//! motor limit |u_cmd| = u_max the saturated side (0), at payload_force = 0 the derivative of the
//! inertia's |F| is taken as 0. The measured outputs are sampled (discrete), so their partial
//! derivatives are zero.

use crate::dynamics::{Inputs, OMEGA, P1, P2, State, THETA};
use crate::hydraulics::{Flows, volumes};
use crate::mechanics::{Contact, STANDARD_GRAVITY, friction_slope, net_torque};
use crate::params::PlantParams;

/// Columns: the knowns, in this order.
pub const KNOWN_THETA: usize = 0;
pub const KNOWN_OMEGA: usize = 1;
pub const KNOWN_P1: usize = 2;
pub const KNOWN_P2: usize = 3;
pub const KNOWN_PUMP_SPEED_CMD: usize = 4;
pub const KNOWN_PAYLOAD_FORCE: usize = 5;
/// Number of knowns (four states, two inputs).
pub const KNOWNS: usize = 6;

/// The partial derivatives of one unknown with respect to every known.
pub type Row = [f64; KNOWNS];

/// The Jacobian of every unknown of the plant that depends on states or inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Partials {
    /// Rows of `[θ̇, ω̇, Ṗ1, Ṗ2]`.
    pub derivatives: [Row; 4],
    /// Row of the lumped disturbance output ζ4.
    pub zeta4: Row,
    /// Row of the `load_torque` output.
    pub load_torque: Row,
    /// Rows of the valve flows `q_check1`, `q_check2`, `q_relief1`, `q_relief2`.
    pub valve_flows: [Row; 4],
}

/// A row with one nonzero entry.
fn unit(column: usize, value: f64) -> Row {
    let mut row = [0.0; KNOWNS];
    row[column] = value;
    row
}

/// `a·x + b·y` element-wise.
fn combine(a: f64, x: &Row, b: f64, y: &Row) -> Row {
    std::array::from_fn(|j| a * x[j] + b * y[j])
}

/// d/dx of [`crate::hydraulics::pos`]: `½·(1 + x/√(x² + ε²))`, for x < 0 in the form
/// `½·ε²/(√(x² + ε²)·(√(x² + ε²) − x))` that does not cancel.
#[inline]
pub fn pos_slope(x: f64, eps: f64) -> f64 {
    let s = (x * x + eps * eps).sqrt();
    if x >= 0.0 {
        0.5 * (1.0 + x / s)
    } else {
        0.5 * eps * eps / (s * (s - x))
    }
}

/// d(friction slope)/dω: `−2·T_c·tanh(ω/v_c)·(1 − tanh²(ω/v_c))/v_c²`.
#[inline]
fn friction_curvature(omega: f64, p: &PlantParams) -> f64 {
    if p.t_c == 0.0 {
        return 0.0;
    }
    let t = libm::tanh(omega / p.v_c);
    -2.0 * p.t_c * t * (1.0 - t * t) / (p.v_c * p.v_c)
}

/// The Jacobian at state `x`, commanded pump speed `u_cmd` and payload force `force`, with the
/// end stops in regime `contact`.
pub fn partials(contact: Contact, x: &State, u_cmd: f64, force: f64, p: &PlantParams) -> Partials {
    let inp = Inputs::new(u_cmd, force, p);
    let [theta, omega, p1, p2] = *x;
    // The motor limit: beyond ±u_max the command has no effect.
    let du = if u_cmd.abs() < p.u_max { 1.0 } else { 0.0 };

    // Valve flows and their slopes.
    let crack = p.p_t - p.p_cr;
    let flows = Flows::at(p1, p2, inp.u, p);
    let check1 = unit(KNOWN_P1, -p.k_cv * pos_slope(crack - p1, p.eps_pos));
    let check2 = unit(KNOWN_P2, -p.k_cv * pos_slope(crack - p2, p.eps_pos));
    let relief1 = unit(KNOWN_P1, p.k_rv * pos_slope(p1 - p.p_set, p.eps_pos));
    let relief2 = unit(KNOWN_P2, p.k_rv * pos_slope(p2 - p.p_set, p.eps_pos));
    let mut pump = [0.0; KNOWNS];
    pump[KNOWN_P1] = -p.k_lk;
    pump[KNOWN_P2] = p.k_lk;
    pump[KNOWN_PUMP_SPEED_CMD] = p.d_p * du;
    let into1: Row = std::array::from_fn(|j| pump[j] + check1[j] - relief1[j]);
    let into2: Row = std::array::from_fn(|j| -pump[j] + check2[j] - relief2[j]);

    // Chamber pressures: Ṗ1 = β/V1·(q1 − D_R·ω), Ṗ2 = β/V2·(q2 + D_R·ω), V1,2 = V0 ± D_R·θ.
    let (v1, v2) = volumes(theta, p);
    let dp1 = p.beta_e / v1 * (flows.into_chamber1() - p.d_r * omega);
    let dp2 = p.beta_e / v2 * (flows.into_chamber2() + p.d_r * omega);
    let mut row_p1: Row = std::array::from_fn(|j| p.beta_e / v1 * into1[j]);
    row_p1[KNOWN_THETA] -= dp1 * p.d_r / v1;
    row_p1[KNOWN_OMEGA] -= p.beta_e * p.d_r / v1;
    let mut row_p2: Row = std::array::from_fn(|j| p.beta_e / v2 * into2[j]);
    row_p2[KNOWN_THETA] += dp2 * p.d_r / v2;
    row_p2[KNOWN_OMEGA] += p.beta_e * p.d_r / v2;

    // Shaft: ω̇ = T·(1/J_eff), T = D_R·(P1 − P2) − friction(ω) − F·r + end stop.
    let torque = net_torque(contact, *x, inp.t_load, p);
    let in_contact = contact.is_contact();
    let slope = friction_slope(omega, p);
    let mut row_torque = [0.0; KNOWNS];
    row_torque[KNOWN_THETA] = if in_contact { -p.k_es } else { 0.0 };
    row_torque[KNOWN_OMEGA] = -slope - if in_contact { p.c_es } else { 0.0 };
    row_torque[KNOWN_P1] = p.d_r;
    row_torque[KNOWN_P2] = -p.d_r;
    row_torque[KNOWN_PAYLOAD_FORCE] = -p.r;
    // d(1/J_eff)/dF with J_eff = J + |F|/g·r² (payload_inertia), else 0.
    let inv_j = inp.inv_inertia;
    let inv_j_slope = if p.payload_inertia && force != 0.0 {
        -inv_j * inv_j * force.signum() * p.r * p.r / STANDARD_GRAVITY
    } else {
        0.0
    };
    let row_inv_j = unit(KNOWN_PAYLOAD_FORCE, inv_j_slope);
    let alpha = torque * inv_j;
    let row_alpha = combine(inv_j, &row_torque, torque, &row_inv_j);

    // ζ4 = jerk − f̂(θ, ω) − ĝ(θ)·u, jerk = N·(1/J_eff) with
    // N = D_R·(Ṗ1 − Ṗ2) − friction_slope(ω)·ω̇ + end-stop rate (−k_es·ω − c_es·ω̇ in contact).
    let numerator = p.d_r * (dp1 - dp2) - slope * alpha
        + if in_contact {
            -p.k_es * omega - p.c_es * alpha
        } else {
            0.0
        };
    let curvature = friction_curvature(omega, p);
    let mut row_numerator: Row =
        std::array::from_fn(|j| p.d_r * (row_p1[j] - row_p2[j]) - slope * row_alpha[j]);
    row_numerator[KNOWN_OMEGA] -= curvature * alpha;
    if in_contact {
        for (j, n) in row_numerator.iter_mut().enumerate() {
            *n -= p.c_es * row_alpha[j];
        }
        row_numerator[KNOWN_OMEGA] -= p.k_es;
    }
    let row_jerk = combine(inv_j, &row_numerator, numerator, &row_inv_j);
    let nominal = &p.nominal;
    let mut zeta4 = row_jerk;
    // f̂ = −a(θ)·ω
    zeta4[KNOWN_THETA] += nominal.stiffness_slope(theta) * omega;
    zeta4[KNOWN_OMEGA] += nominal.stiffness(theta);
    zeta4[KNOWN_THETA] -= nominal.g_slope(theta) * inp.u;
    zeta4[KNOWN_PUMP_SPEED_CMD] -= nominal.g(theta) * du;

    Partials {
        derivatives: [unit(KNOWN_OMEGA, 1.0), row_alpha, row_p1, row_p2],
        zeta4,
        load_torque: unit(KNOWN_PAYLOAD_FORCE, p.r),
        valve_flows: [check1, check2, relief1, relief2],
    }
}

/// The column of state `index` (`THETA` … `P2` of [`crate::dynamics`]).
pub const fn state_column(index: usize) -> usize {
    match index {
        THETA => KNOWN_THETA,
        OMEGA => KNOWN_OMEGA,
        P1 => KNOWN_P1,
        P2 => KNOWN_P2,
        _ => KNOWNS,
    }
}

#[cfg(test)]
mod tests {
    use rand_xoshiro::Xoshiro256PlusPlus;
    use rand_xoshiro::rand_core::{Rng, SeedableRng};

    use super::*;
    use crate::dynamics::{rhs_in, zeta4};
    use crate::mechanics::load_torque;

    /// Every unknown of [`Partials`] as a plain function of the six knowns.
    fn unknowns(contact: Contact, k: &Row, p: &PlantParams) -> [f64; 10] {
        let x = [k[0], k[1], k[2], k[3]];
        let inp = Inputs::new(k[4], k[5], p);
        let dx = rhs_in(contact, &x, &inp, p);
        let f = Flows::at(x[P1], x[P2], inp.u, p);
        [
            dx[0],
            dx[1],
            dx[2],
            dx[3],
            zeta4(contact, &x, &inp, p),
            load_torque(k[5], p),
            f.check1,
            f.check2,
            f.relief1,
            f.relief2,
        ]
    }

    fn rows(j: &Partials) -> [Row; 10] {
        let d = j.derivatives;
        let v = j.valve_flows;
        [
            d[0],
            d[1],
            d[2],
            d[3],
            j.zeta4,
            j.load_torque,
            v[0],
            v[1],
            v[2],
            v[3],
        ]
    }

    fn uniform(rng: &mut Xoshiro256PlusPlus, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The analytic Jacobian against central differences at 1000 random points that cover both
    /// check valves and both relief valves open and shut, free and in contact with either stop,
    /// saturated and unsaturated pump, with and without Coulomb friction and payload inertia.
    /// Each entry is compared to 1e-6 relative to the larger of the two and of the row's scale
    /// (the largest |∂f/∂k·Δk_nominal| over the row divided by that known's nominal), so that a
    /// structurally zero entry beside large ones is judged by the row, not by itself.
    /// The few points within ten probe steps of a kink (motor limit, |F| = 0) are not compared;
    /// at least 990 of the 1000 must be, and each regime above must be among the compared ones
    /// at least 50 times (counted after the skip).
    /// Seen to fail with the c_es term of the contact rate in ζ4's row dropped.
    #[test]
    fn analytic_jacobian_matches_central_differences() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(15);
        // Probe steps: small against the valve regularisation (ε = 2 kPa) and the friction
        // velocity v_c, large against rounding; Richardson's extrapolation of two central
        // differences (h and h/2) leaves an error of order (h/ε)⁴.
        let steps: Row = [1e-4, 1e-5, 20.0, 20.0, 1e-2, 1e-1];
        let nominal: Row = [1.0, 1.0, 1e7, 1e7, 100.0, 100.0];
        let mut checked = 0usize;
        let mut regimes = std::collections::BTreeMap::<&str, usize>::new();
        for case in 0..1000 {
            let p = PlantParams {
                t_c: if case % 2 == 0 { 0.0 } else { 2.0 },
                payload_inertia: case % 3 == 0,
                ..PlantParams::default()
            };
            let valve = |rng: &mut Xoshiro256PlusPlus| match rng.next_u64() % 4 {
                // around the check valves' cracking pressure
                0 => uniform(rng, -p.p_cr - 2e4, -p.p_cr + 2e4),
                // around the relief setting
                1 => uniform(rng, p.p_set - 2e4, p.p_set + 2e4),
                _ => uniform(rng, -1e5, 1.2e7),
            };
            let theta = match rng.next_u64() % 3 {
                0 => uniform(&mut rng, -p.theta_max, p.theta_max),
                1 => uniform(&mut rng, 0.99 * p.theta_max, 1.01 * p.theta_max),
                _ => -uniform(&mut rng, 0.99 * p.theta_max, 1.01 * p.theta_max),
            };
            let omega = uniform(&mut rng, -3.0, 3.0) * if case % 5 == 0 { 1e-3 } else { 1.0 };
            let x = [theta, omega, valve(&mut rng), valve(&mut rng)];
            let u_cmd = uniform(&mut rng, -1.2 * p.u_max, 1.2 * p.u_max);
            let force = uniform(&mut rng, -500.0, 1500.0);
            // The regime of θ, or held past the boundary (as between the crossing and its event).
            let contact = match rng.next_u64() % 3 {
                0 => Contact::Free,
                _ if theta > 0.0 => Contact::Upper,
                _ => Contact::Lower,
            };
            let known: Row = [x[0], x[1], x[2], x[3], u_cmd, force];
            // Keep the probes off the kinks the model really has (motor limit, |F| at 0).
            if (u_cmd.abs() - p.u_max).abs() < 10.0 * steps[4] || force.abs() < 10.0 * steps[5] {
                continue;
            }
            checked += 1;
            let crack = p.p_t - p.p_cr;
            for (name, on) in [
                ("check valve 1 open", crack - x[P1] > 0.0),
                ("check valve 1 shut", crack - x[P1] <= 0.0),
                ("check valve 2 open", crack - x[P2] > 0.0),
                ("check valve 2 shut", crack - x[P2] <= 0.0),
                ("relief valve 1 open", x[P1] > p.p_set),
                ("relief valve 1 shut", x[P1] <= p.p_set),
                ("relief valve 2 open", x[P2] > p.p_set),
                ("relief valve 2 shut", x[P2] <= p.p_set),
                ("free", contact == Contact::Free),
                ("upper stop", contact == Contact::Upper),
                ("lower stop", contact == Contact::Lower),
                ("pump saturated", u_cmd.abs() > p.u_max),
                ("pump unsaturated", u_cmd.abs() < p.u_max),
                ("Coulomb friction", p.t_c > 0.0),
                ("no Coulomb friction", p.t_c == 0.0),
                ("payload inertia", p.payload_inertia),
                ("no payload inertia", !p.payload_inertia),
            ] {
                *regimes.entry(name).or_default() += usize::from(on);
            }
            let analytic = rows(&partials(contact, &x, u_cmd, force, &p));
            let mut numeric = [[0.0; KNOWNS]; 10];
            let central = |j: usize, h: f64| {
                let (mut plus, mut minus) = (known, known);
                plus[j] += h;
                minus[j] -= h;
                let (fp, fm) = (unknowns(contact, &plus, &p), unknowns(contact, &minus, &p));
                std::array::from_fn::<f64, 10, _>(|i| (fp[i] - fm[i]) / (2.0 * h))
            };
            for j in 0..KNOWNS {
                let (coarse, fine) = (central(j, steps[j]), central(j, steps[j] / 2.0));
                for i in 0..10 {
                    numeric[i][j] = (4.0 * fine[i] - coarse[i]) / 3.0;
                }
            }
            for i in 0..10 {
                let scale = (0..KNOWNS)
                    .map(|j| analytic[i][j].abs() * nominal[j])
                    .fold(0.0, f64::max);
                for j in 0..KNOWNS {
                    let (a, n) = (analytic[i][j], numeric[i][j]);
                    let tolerance = 1e-6 * a.abs().max(n.abs()).max(scale / nominal[j] * 1e-3);
                    assert!(
                        (a - n).abs() <= tolerance,
                        "case {case}: ∂unknown{i}/∂known{j} analytic {a:e} vs central difference {n:e} \
                         at x = {x:?}, u_cmd = {u_cmd}, F = {force}, {contact:?}, T_c = {}, inertia {}",
                        p.t_c,
                        p.payload_inertia
                    );
                }
            }
        }
        println!("{checked} of 1000 points compared; regimes: {regimes:?}");
        assert!(checked >= 990, "only {checked} of 1000 points compared");
        assert_eq!(regimes.len(), 17);
        let thin: Vec<_> = regimes.iter().filter(|&(_, &n)| n < 50).collect();
        assert!(
            thin.is_empty(),
            "regimes compared fewer than 50 times: {thin:?} (all: {regimes:?})"
        );
    }

    /// Seen to fail with the x < 0 branch written as ½(1 − |x|/s), which cancels to 0 far below
    /// the threshold.
    #[test]
    fn pos_slope_is_the_derivative_of_pos() {
        use crate::hydraulics::pos;
        let eps = 2e3;
        for x in [-1e7, -3e4, -10.0, 0.0, 5.0, 2e3, 1e6] {
            let h = 1e-3 * eps;
            let fd = (pos(x + h, eps) - pos(x - h, eps)) / (2.0 * h);
            assert!(
                (fd - pos_slope(x, eps)).abs() <= 1e-6 * fd.abs().max(1e-12),
                "x = {x}"
            );
        }
        // Far below the threshold the slope is ε²/(4x²), not 0 from cancellation.
        let far = pos_slope(-1e9, eps);
        assert!((far - eps * eps / 4e18).abs() < 1e-9 * far);
    }
}
