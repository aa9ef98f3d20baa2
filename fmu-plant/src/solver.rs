//! The plant's internal solver (SPEC §1.5): an embedded explicit Runge–Kutta method with a
//! PI step-size controller, written out by hand so that its whole state is plain data (the FMU
//! state is then a bit-exact clone or serialisation). Two methods, chosen by the `solver`
//! parameter ([`Method`]):
//!
//! - Dormand–Prince 5(4) with FSAL (Hairer, Nørsett & Wanner's DOPRI5), 6 new right-hand sides
//!   a step;
//! - Dormand–Prince 8(5,3) (Hairer & Wanner's DOP853: 8th-order solution, error estimated from
//!   the 5th- and 3rd-order embedded ones), 12 new right-hand sides a step; its step grows as
//!   tol^(1/8) instead of tol^(1/5), so at tight tolerances it needs fewer steps.
//!
//! Why explicit and adaptive: with the valves closed the plant is mildly stiff (eigenvalues
//! ≈ −111, −24 s⁻¹) and the solver takes steps of a millisecond or more; when a valve opens, a
//! fast mode λ ≈ −β_e·K/V appears and the error estimate shrinks the step to its stability
//! bound (|h·λ| ≲ 3.3) only while the valve is open. Raising the valve gradients tenfold just
//! makes those stretches ten times denser in steps, it cannot make the method unstable.
//!
//! Each call integrates exactly from `t` to `t + h` (the last sub-step is shortened to land on
//! `t + h`); inputs are constant within the call. FSAL is used within a call only, since the
//! inputs may change at the communication point.

use serde::{Deserialize, Serialize};

use crate::params::PlantParams;

/// Dimension of the state.
pub const N: usize = 4;
type Vector = [f64; N];

/// The integration method (`solver` parameter: its value is the method's order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Method {
    /// Dormand–Prince 5(4), `solver = 5`.
    DormandPrince54,
    /// Dormand–Prince 8(5,3), `solver = 8`.
    DormandPrince853,
}

impl Method {
    /// The method of a `solver` parameter value (its order), `None` for any other value.
    pub const fn from_order(order: i32) -> Option<Method> {
        match order {
            5 => Some(Method::DormandPrince54),
            8 => Some(Method::DormandPrince853),
            _ => None,
        }
    }
    pub const fn order(self) -> i32 {
        match self {
            Method::DormandPrince54 => 5,
            Method::DormandPrince853 => 8,
        }
    }
    pub const fn name(self) -> &'static str {
        match self {
            Method::DormandPrince54 => "Dormand-Prince 5(4)",
            Method::DormandPrince853 => "Dormand-Prince 8(5,3)",
        }
    }
}

/// Solver settings, taken from the plant parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Tolerances {
    pub rel: f64,
    /// Absolute tolerance per state component.
    pub abs: Vector,
    pub max_step: f64,
    pub max_substeps: u32,
    pub method: Method,
}

impl Tolerances {
    pub fn from_params(p: &PlantParams) -> Self {
        Self {
            rel: p.solver_rel_tol,
            abs: [
                p.solver_abs_tol_theta,
                p.solver_abs_tol_omega,
                p.solver_abs_tol_p,
                p.solver_abs_tol_p,
            ],
            max_step: p.solver_max_step,
            max_substeps: u32::try_from(p.solver_max_substeps.max(1)).unwrap_or(1),
            // `validate` admits only the orders of a method; 5 stands for anything else.
            method: Method::from_order(p.solver).unwrap_or(Method::DormandPrince54),
        }
    }
}

/// Work done by the last call of [`Integrator::advance`].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct StepStats {
    pub accepted: u32,
    pub rejected: u32,
    pub rhs_evaluations: u32,
}

/// The solver's memory between calls: step-size proposal and controller history.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Integrator {
    /// Step size to try first in the next call; `None` before the first call.
    next_step: Option<f64>,
    /// Error norm of the last accepted step (for the PI controller).
    last_error: f64,
    pub stats: StepStats,
}

impl Default for Integrator {
    fn default() -> Self {
        Self::new()
    }
}

/// First trial step of a fresh solver, before anything is known about the solution [s].
const FIRST_STEP: f64 = 1e-5;

#[inline]
fn combine<const K: usize>(y: &Vector, h: f64, terms: [(f64, &Vector); K]) -> Vector {
    std::array::from_fn(|i| {
        let mut s = 0.0;
        for (a, k) in &terms {
            s += a * k[i];
        }
        y[i] + h * s
    })
}

/// One attempted step of a method: the new state, `f` at it if the method needed it for its
/// error estimate (FSAL), and the scaled error norm (≤ 1: accept).
struct Attempt {
    y_new: Vector,
    f_new: Option<Vector>,
    err: f64,
}

/// An embedded explicit Runge–Kutta pair and the constants of its step-size controller.
trait Pair {
    /// Exponents of the PI controller: the new step is h·err^−α·last^β (Hairer's notation).
    const ALPHA: f64;
    const BETA: f64;
    const SAFETY: f64;
    /// Largest shrink and growth factors per step.
    const MIN_FACTOR: f64;
    const MAX_FACTOR: f64;
    /// Right-hand sides one [`Pair::attempt`] evaluates.
    const RHS_PER_ATTEMPT: u32;
    fn attempt<F: Fn(&Vector) -> Vector>(f: &F, y: &Vector, k1: &Vector, h: f64, tol: &Tolerances)
    -> Attempt;
}

/// Dormand–Prince 5(4) (DOPRI5). The system is autonomous (inputs are held over a call), so the
/// nodes c_i are not needed.
struct Dp54;

mod dp54 {
    pub const A21: f64 = 1.0 / 5.0;
    pub const A31: f64 = 3.0 / 40.0;
    pub const A32: f64 = 9.0 / 40.0;
    pub const A41: f64 = 44.0 / 45.0;
    pub const A42: f64 = -56.0 / 15.0;
    pub const A43: f64 = 32.0 / 9.0;
    pub const A51: f64 = 19372.0 / 6561.0;
    pub const A52: f64 = -25360.0 / 2187.0;
    pub const A53: f64 = 64448.0 / 6561.0;
    pub const A54: f64 = -212.0 / 729.0;
    pub const A61: f64 = 9017.0 / 3168.0;
    pub const A62: f64 = -355.0 / 33.0;
    pub const A63: f64 = 46732.0 / 5247.0;
    pub const A64: f64 = 49.0 / 176.0;
    pub const A65: f64 = -5103.0 / 18656.0;
    pub const A71: f64 = 35.0 / 384.0;
    pub const A73: f64 = 500.0 / 1113.0;
    pub const A74: f64 = 125.0 / 192.0;
    pub const A75: f64 = -2187.0 / 6784.0;
    pub const A76: f64 = 11.0 / 84.0;
    // Error weights: 5th-order minus embedded 4th-order weights.
    pub const E1: f64 = 71.0 / 57600.0;
    pub const E3: f64 = -71.0 / 16695.0;
    pub const E4: f64 = 71.0 / 1920.0;
    pub const E5: f64 = -17253.0 / 339200.0;
    pub const E6: f64 = 22.0 / 525.0;
    pub const E7: f64 = -1.0 / 40.0;
}

impl Pair for Dp54 {
    // PI step-size control (Hairer, Nørsett & Wanner, DOPRI5 defaults).
    const ALPHA: f64 = 0.2 - 0.75 * Self::BETA;
    const BETA: f64 = 0.04;
    const SAFETY: f64 = 0.9;
    const MIN_FACTOR: f64 = 0.2;
    const MAX_FACTOR: f64 = 10.0;
    const RHS_PER_ATTEMPT: u32 = 6;

    #[inline]
    fn attempt<F: Fn(&Vector) -> Vector>(
        f: &F,
        y: &Vector,
        k1: &Vector,
        h: f64,
        tol: &Tolerances,
    ) -> Attempt {
        use dp54::*;
        let k2 = f(&combine(y, h, [(A21, k1)]));
        let k3 = f(&combine(y, h, [(A31, k1), (A32, &k2)]));
        let k4 = f(&combine(y, h, [(A41, k1), (A42, &k2), (A43, &k3)]));
        let k5 = f(&combine(y, h, [(A51, k1), (A52, &k2), (A53, &k3), (A54, &k4)]));
        let k6 = f(&combine(
            y,
            h,
            [(A61, k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)],
        ));
        let y_new = combine(y, h, [(A71, k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)]);
        let k7 = f(&y_new);

        // Scaled RMS norm of the local error estimate.
        let mut sum = 0.0;
        for i in 0..N {
            let e = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            let scale = tol.abs[i] + tol.rel * y[i].abs().max(y_new[i].abs());
            sum += (e / scale) * (e / scale);
        }
        Attempt {
            y_new,
            f_new: Some(k7),
            err: (sum / N as f64).sqrt(),
        }
    }
}

/// Dormand–Prince 8(5,3) (Hairer, Nørsett & Wanner, Solving ODEs I, §II.10; the coefficients of
/// Hairer's DOP853): twelve stages, the 8th-order solution propagated, its error estimated by
/// the 5th-order embedded solution, corrected by the 3rd-order one as DOP853 does. Written from
/// the published coefficients; checked by the tests below (row sums, quadrature and
/// simplifying conditions, observed order 8).
struct Dp853;

#[allow(clippy::excessive_precision)]
mod dp853 {
    // Nodes (only to check the row sums; the system is autonomous).
    #[cfg(test)]
    pub const C: [f64; 12] = [
        0.0,
        0.526001519587677318785587544488e-01,
        0.789002279381515978178381316732e-01,
        0.118350341907227396726757197510e+00,
        0.281649658092772603273242802490e+00,
        0.333333333333333333333333333333e+00,
        0.25e+00,
        0.307692307692307692307692307692e+00,
        0.651282051282051282051282051282e+00,
        0.6e+00,
        0.857142857142857142857142857142e+00,
        1.0,
    ];
    pub const A21: f64 = 5.26001519587677318785587544488e-2;
    pub const A31: f64 = 1.97250569845378994544595329183e-2;
    pub const A32: f64 = 5.91751709536136983633785987549e-2;
    pub const A41: f64 = 2.95875854768068491816892993775e-2;
    pub const A43: f64 = 8.87627564304205475450678981324e-2;
    pub const A51: f64 = 2.41365134159266685502369798665e-1;
    pub const A53: f64 = -8.84549479328286085344864962717e-1;
    pub const A54: f64 = 9.24834003261792003115737966543e-1;
    pub const A61: f64 = 3.7037037037037037037037037037e-2;
    pub const A64: f64 = 1.70828608729473871279604482173e-1;
    pub const A65: f64 = 1.25467687566822425016691814123e-1;
    pub const A71: f64 = 3.7109375e-2;
    pub const A74: f64 = 1.70252211019544039314978060272e-1;
    pub const A75: f64 = 6.02165389804559606850219397283e-2;
    pub const A76: f64 = -1.7578125e-2;
    pub const A81: f64 = 3.70920001185047927108779319836e-2;
    pub const A84: f64 = 1.70383925712239993810214054705e-1;
    pub const A85: f64 = 1.07262030446373284651809199168e-1;
    pub const A86: f64 = -1.53194377486244017527936158236e-2;
    pub const A87: f64 = 8.27378916381402288758473766002e-3;
    pub const A91: f64 = 6.24110958716075717114429577812e-1;
    pub const A94: f64 = -3.36089262944694129406857109825e0;
    pub const A95: f64 = -8.68219346841726006818189891453e-1;
    pub const A96: f64 = 2.75920996994467083049415600797e1;
    pub const A97: f64 = 2.01540675504778934086186788979e1;
    pub const A98: f64 = -4.34898841810699588477366255144e1;
    pub const A101: f64 = 4.77662536438264365890433908527e-1;
    pub const A104: f64 = -2.48811461997166764192642586468e0;
    pub const A105: f64 = -5.90290826836842996371446475743e-1;
    pub const A106: f64 = 2.12300514481811942347288949897e1;
    pub const A107: f64 = 1.52792336328824235832596922938e1;
    pub const A108: f64 = -3.32882109689848629194453265587e1;
    pub const A109: f64 = -2.03312017085086261358222928593e-2;
    pub const A111: f64 = -9.3714243008598732571704021658e-1;
    pub const A114: f64 = 5.18637242884406370830023853209e0;
    pub const A115: f64 = 1.09143734899672957818500254654e0;
    pub const A116: f64 = -8.14978701074692612513997267357e0;
    pub const A117: f64 = -1.85200656599969598641566180701e1;
    pub const A118: f64 = 2.27394870993505042818970056734e1;
    pub const A119: f64 = 2.49360555267965238987089396762e0;
    pub const A1110: f64 = -3.0467644718982195003823669022e0;
    pub const A121: f64 = 2.27331014751653820792359768449e0;
    pub const A124: f64 = -1.05344954667372501984066689879e1;
    pub const A125: f64 = -2.00087205822486249909675718444e0;
    pub const A126: f64 = -1.79589318631187989172765950534e1;
    pub const A127: f64 = 2.79488845294199600508499808837e1;
    pub const A128: f64 = -2.85899827713502369474065508674e0;
    pub const A129: f64 = -8.87285693353062954433549289258e0;
    pub const A1210: f64 = 1.23605671757943030647266201528e1;
    pub const A1211: f64 = 6.43392746015763530355970484046e-1;
    // 8th-order weights (b2 … b5 are zero).
    pub const B1: f64 = 5.42937341165687622380535766363e-2;
    pub const B6: f64 = 4.45031289275240888144113950566e0;
    pub const B7: f64 = 1.89151789931450038304281599044e0;
    pub const B8: f64 = -5.8012039600105847814672114227e0;
    pub const B9: f64 = 3.1116436695781989440891606237e-1;
    pub const B10: f64 = -1.52160949662516078556178806805e-1;
    pub const B11: f64 = 2.01365400804030348374776537501e-1;
    pub const B12: f64 = 4.47106157277725905176885569043e-2;
    // The 3rd-order embedded weights (on stages 1, 9, 12).
    pub const BHH1: f64 = 0.244094488188976377952755905512e+00;
    pub const BHH2: f64 = 0.733846688281611857341361741547e+00;
    pub const BHH3: f64 = 0.220588235294117647058823529412e-01;
    // The 8th-order minus the 5th-order embedded weights.
    pub const ER1: f64 = 0.1312004499419488073250102996e-01;
    pub const ER6: f64 = -0.1225156446376204440720569753e+01;
    pub const ER7: f64 = -0.4957589496572501915214079952e+00;
    pub const ER8: f64 = 0.1664377182454986536961530415e+01;
    pub const ER9: f64 = -0.3503288487499736816886487290e+00;
    pub const ER10: f64 = 0.3341791187130174790297318841e+00;
    pub const ER11: f64 = 0.8192320648511571246570742613e-01;
    pub const ER12: f64 = -0.2235530786388629525884427845e-01;

    /// The whole tableau as a dense lower-triangular matrix (row i: stage i + 1), for the tests.
    #[cfg(test)]
    pub fn matrix() -> [[f64; 12]; 12] {
        let mut a = [[0.0; 12]; 12];
        a[1][0] = A21;
        a[2][..2].copy_from_slice(&[A31, A32]);
        a[3][..3].copy_from_slice(&[A41, 0.0, A43]);
        a[4][..4].copy_from_slice(&[A51, 0.0, A53, A54]);
        a[5][..5].copy_from_slice(&[A61, 0.0, 0.0, A64, A65]);
        a[6][..6].copy_from_slice(&[A71, 0.0, 0.0, A74, A75, A76]);
        a[7][..7].copy_from_slice(&[A81, 0.0, 0.0, A84, A85, A86, A87]);
        a[8][..8].copy_from_slice(&[A91, 0.0, 0.0, A94, A95, A96, A97, A98]);
        a[9][..9].copy_from_slice(&[A101, 0.0, 0.0, A104, A105, A106, A107, A108, A109]);
        a[10][..10].copy_from_slice(&[A111, 0.0, 0.0, A114, A115, A116, A117, A118, A119, A1110]);
        a[11][..11].copy_from_slice(&[A121, 0.0, 0.0, A124, A125, A126, A127, A128, A129, A1210, A1211]);
        a
    }
    #[cfg(test)]
    pub const B: [f64; 12] = [B1, 0.0, 0.0, 0.0, 0.0, B6, B7, B8, B9, B10, B11, B12];
    #[cfg(test)]
    pub const ER: [f64; 12] = [ER1, 0.0, 0.0, 0.0, 0.0, ER6, ER7, ER8, ER9, ER10, ER11, ER12];
}

impl Pair for Dp853 {
    // DOP853's defaults: no PI term (β = 0), exponent 1/8, the step shrinks at most to 1/3
    // and grows at most sixfold per step (fac1 = 0.333, fac2 = 6).
    const ALPHA: f64 = 1.0 / 8.0;
    const BETA: f64 = 0.0;
    const SAFETY: f64 = 0.9;
    const MIN_FACTOR: f64 = 0.333;
    const MAX_FACTOR: f64 = 6.0;
    const RHS_PER_ATTEMPT: u32 = 11;

    #[inline]
    fn attempt<F: Fn(&Vector) -> Vector>(
        f: &F,
        y: &Vector,
        k1: &Vector,
        h: f64,
        tol: &Tolerances,
    ) -> Attempt {
        use dp853::*;
        let k2 = f(&combine(y, h, [(A21, k1)]));
        let k3 = f(&combine(y, h, [(A31, k1), (A32, &k2)]));
        let k4 = f(&combine(y, h, [(A41, k1), (A43, &k3)]));
        let k5 = f(&combine(y, h, [(A51, k1), (A53, &k3), (A54, &k4)]));
        let k6 = f(&combine(y, h, [(A61, k1), (A64, &k4), (A65, &k5)]));
        let k7 = f(&combine(y, h, [(A71, k1), (A74, &k4), (A75, &k5), (A76, &k6)]));
        let k8 = f(&combine(
            y,
            h,
            [(A81, k1), (A84, &k4), (A85, &k5), (A86, &k6), (A87, &k7)],
        ));
        let k9 = f(&combine(
            y,
            h,
            [
                (A91, k1),
                (A94, &k4),
                (A95, &k5),
                (A96, &k6),
                (A97, &k7),
                (A98, &k8),
            ],
        ));
        let k10 = f(&combine(
            y,
            h,
            [
                (A101, k1),
                (A104, &k4),
                (A105, &k5),
                (A106, &k6),
                (A107, &k7),
                (A108, &k8),
                (A109, &k9),
            ],
        ));
        let k11 = f(&combine(
            y,
            h,
            [
                (A111, k1),
                (A114, &k4),
                (A115, &k5),
                (A116, &k6),
                (A117, &k7),
                (A118, &k8),
                (A119, &k9),
                (A1110, &k10),
            ],
        ));
        let k12 = f(&combine(
            y,
            h,
            [
                (A121, k1),
                (A124, &k4),
                (A125, &k5),
                (A126, &k6),
                (A127, &k7),
                (A128, &k8),
                (A129, &k9),
                (A1210, &k10),
                (A1211, &k11),
            ],
        ));
        let mut y_new = [0.0; N];
        let (mut err5, mut err3) = (0.0, 0.0);
        for i in 0..N {
            let slope = B1 * k1[i]
                + B6 * k6[i]
                + B7 * k7[i]
                + B8 * k8[i]
                + B9 * k9[i]
                + B10 * k10[i]
                + B11 * k11[i]
                + B12 * k12[i];
            y_new[i] = y[i] + h * slope;
            let scale = tol.abs[i] + tol.rel * y[i].abs().max(y_new[i].abs());
            let e3 = (slope - BHH1 * k1[i] - BHH2 * k9[i] - BHH3 * k12[i]) / scale;
            let e5 = (ER1 * k1[i]
                + ER6 * k6[i]
                + ER7 * k7[i]
                + ER8 * k8[i]
                + ER9 * k9[i]
                + ER10 * k10[i]
                + ER11 * k11[i]
                + ER12 * k12[i])
                / scale;
            err3 += e3 * e3;
            err5 += e5 * e5;
        }
        // DOP853's norm: the 5th-order estimate, scaled down where the 3rd-order one says the
        // step is well resolved (err5/√(err5 + 0.01·err3) behaves as h^8 for small h).
        let mut deno = err5 + 0.01 * err3;
        if deno <= 0.0 {
            deno = 1.0;
        }
        Attempt {
            y_new,
            f_new: None,
            err: h.abs() * err5 * (1.0 / (N as f64 * deno)).sqrt(),
        }
    }
}

impl Integrator {
    pub const fn new() -> Self {
        Self {
            next_step: None,
            last_error: 1e-4,
            stats: StepStats {
                accepted: 0,
                rejected: 0,
                rhs_evaluations: 0,
            },
        }
    }

    /// Integrates `y' = f(y)` from `t` to `t + h` in place with `tol.method`. On error `y` is
    /// left unchanged and the message names the time reached and the reason.
    pub fn advance<F>(&mut self, f: F, y: &mut Vector, t: f64, h: f64, tol: &Tolerances) -> Result<(), String>
    where
        F: Fn(&Vector) -> Vector,
    {
        let mut stats = StepStats::default();
        let result = match tol.method {
            Method::DormandPrince54 => self.advance_inner::<Dp54, F>(&f, y, t, h, tol, &mut stats),
            Method::DormandPrince853 => self.advance_inner::<Dp853, F>(&f, y, t, h, tol, &mut stats),
        };
        self.stats = stats;
        result
    }

    fn advance_inner<P: Pair, F>(
        &mut self,
        f: &F,
        y_out: &mut Vector,
        t: f64,
        h_comm: f64,
        tol: &Tolerances,
        stats: &mut StepStats,
    ) -> Result<(), String>
    where
        F: Fn(&Vector) -> Vector,
    {
        let mut y = *y_out;
        // Local time τ ∈ [0, h_comm]: the end is reached exactly, whatever the rounding of t.
        let mut tau = 0.0;
        let mut h = self.next_step.unwrap_or(FIRST_STEP).min(tol.max_step);
        let mut k1 = f(&y);
        stats.rhs_evaluations += 1;
        if k1.iter().any(|v| !v.is_finite()) {
            return Err(format!(
                "solver: non-finite right-hand side {k1:?} at t = {t} for state {y:?}"
            ));
        }
        let mut last_error = self.last_error;
        let mut rejected_last = false;
        loop {
            if stats.accepted + stats.rejected >= tol.max_substeps {
                return Err(format!(
                    "solver: more than solver_max_substeps = {} internal steps between t = {t} and \
                     t = {} (stopped at t = {}, step {h:e} s); the model is too stiff for the \
                     tolerances or a parameter is extreme",
                    tol.max_substeps,
                    t + h_comm,
                    t + tau
                ));
            }
            let remaining = h_comm - tau;
            // Land exactly on the communication point; avoid leaving a sliver behind.
            let last = h >= remaining * (1.0 - 1e-12) || h * 1.01 >= remaining;
            let h_try = if last { remaining } else { h };
            if h_try <= 1e-14 * h_comm.max(1e-300) || tau + h_try == tau {
                return Err(format!(
                    "solver: step size underflow ({h_try:e} s) at t = {}",
                    t + tau
                ));
            }

            let Attempt { y_new, f_new, err } = P::attempt(f, &y, &k1, h_try, tol);
            stats.rhs_evaluations += P::RHS_PER_ATTEMPT;
            let finite = err.is_finite() && y_new.iter().all(|v| v.is_finite());
            // A method whose error estimate did not need f(y_new) evaluates it once accepted.
            let f_new = match f_new {
                None if finite && err <= 1.0 => {
                    stats.rhs_evaluations += 1;
                    Some(f(&y_new))
                }
                other => other,
            };
            if !finite || f_new.is_some_and(|k| k.iter().any(|v| !v.is_finite())) {
                // Non-finite values: try a much smaller step before giving up.
                stats.rejected += 1;
                h = h_try * P::MIN_FACTOR;
                rejected_last = true;
                continue;
            }

            if let (true, Some(f_new)) = (err <= 1.0, f_new) {
                stats.accepted += 1;
                // err^α / last^β as one exp of logs: the portable pow costs twice the platform's,
                // and a step-size factor needs no last-bit accuracy.
                let mut factor =
                    libm::exp(P::ALPHA * libm::log(err.max(1e-10)) - P::BETA * libm::log(last_error))
                        / P::SAFETY;
                factor = factor.clamp(1.0 / P::MAX_FACTOR, 1.0 / P::MIN_FACTOR);
                let mut h_next = h_try / factor;
                let was_rejected = rejected_last;
                if was_rejected {
                    h_next = h_next.min(h_try);
                }
                last_error = err.max(1e-4);
                rejected_last = false;
                y = y_new;
                k1 = f_new; // FSAL
                if last {
                    // A shortened landing step says little about the step the solution allows:
                    // keep the untruncated trial step if it was larger.
                    let proposal = if h_try < h && !was_rejected {
                        h_next.max(h)
                    } else {
                        h_next
                    };
                    self.next_step = Some(proposal.min(tol.max_step));
                    self.last_error = last_error;
                    *y_out = y;
                    return Ok(());
                }
                tau += h_try;
                h = h_next.min(tol.max_step);
            } else {
                stats.rejected += 1;
                let factor = (libm::pow(err, P::ALPHA) / P::SAFETY).min(1.0 / P::MIN_FACTOR);
                h = h_try / factor;
                rejected_last = true;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const METHODS: [Method; 2] = [Method::DormandPrince54, Method::DormandPrince853];

    fn tol_with(method: Method, rel: f64, abs: f64) -> Tolerances {
        Tolerances {
            rel,
            abs: [abs; N],
            max_step: 1.0,
            max_substeps: 100_000,
            method,
        }
    }

    fn tol(rel: f64, abs: f64) -> Tolerances {
        tol_with(Method::DormandPrince54, rel, abs)
    }

    /// A linear test problem with a known solution: two decoupled decays and a rotation.
    fn linear(y: &Vector) -> Vector {
        [-y[0], -1000.0 * y[1], y[3], -y[2]]
    }

    #[test]
    fn lands_exactly_and_is_accurate_on_a_known_solution() {
        for method in METHODS {
            let mut s = Integrator::new();
            let mut y = [1.0, 1.0, 0.0, 1.0];
            let t_tol = tol_with(method, 1e-10, 1e-12);
            let mut t = 0.0;
            for _ in 0..100 {
                s.advance(linear, &mut y, t, 0.01, &t_tol).unwrap();
                t += 0.01;
            }
            assert!((y[0] - (-1.0f64).exp()).abs() < 1e-9, "{method:?}");
            assert!(y[1].abs() < 1e-9, "{method:?}");
            assert!((y[2] - 1.0f64.sin()).abs() < 1e-9, "{method:?}: {}", y[2]);
            assert!((y[3] - 1.0f64.cos()).abs() < 1e-9, "{method:?}");
        }
    }

    #[test]
    fn tighter_tolerance_gives_smaller_error() {
        for method in METHODS {
            let run = |rel: f64| {
                let mut s = Integrator::new();
                let mut y = [1.0, 0.0, 0.0, 1.0];
                s.advance(linear, &mut y, 0.0, 10.0, &tol_with(method, rel, rel))
                    .unwrap();
                (y[2] - 10.0f64.sin()).abs()
            };
            let coarse = run(1e-5);
            let fine = run(1e-9);
            assert!(
                fine < coarse / 100.0,
                "{method:?}: coarse {coarse:e}, fine {fine:e}"
            );
        }
    }

    #[test]
    fn stiff_decay_stays_stable_with_large_communication_steps() {
        let stiff = |y: &Vector| [-1e5 * (y[0] - 1.0), -y[1], 0.0, 0.0];
        for method in METHODS {
            let mut s = Integrator::new();
            let mut y = [0.0, 1.0, 0.0, 0.0];
            s.advance(stiff, &mut y, 0.0, 1.0, &tol_with(method, 1e-6, 1e-9))
                .unwrap();
            assert!((y[0] - 1.0).abs() < 1e-6, "{method:?}");
            assert!((y[1] - (-1.0f64).exp()).abs() < 1e-6, "{method:?}");
        }
    }

    #[test]
    fn too_few_substeps_is_an_error_naming_the_time() {
        for method in METHODS {
            let mut s = Integrator::new();
            let mut y = [1.0, 1.0, 0.0, 1.0];
            let mut t_tol = tol_with(method, 1e-10, 1e-12);
            t_tol.max_substeps = 3;
            let err = s.advance(linear, &mut y, 2.0, 1.0, &t_tol).unwrap_err();
            assert!(err.contains("solver_max_substeps = 3"), "{err}");
            assert!(err.contains("t = 2"), "{err}");
            assert_eq!(y, [1.0, 1.0, 0.0, 1.0], "state must be untouched on failure");
        }
    }

    #[test]
    fn non_finite_right_hand_side_is_an_error() {
        for method in METHODS {
            let mut s = Integrator::new();
            let mut y = [1.0, 1.0, 1.0, 1.0];
            let err = s
                .advance(
                    |_| [f64::NAN; N],
                    &mut y,
                    0.5,
                    0.01,
                    &tol_with(method, 1e-6, 1e-6),
                )
                .unwrap_err();
            assert!(err.contains("t = 0.5"), "{err}");
        }
    }

    /// A right-hand side that turns non-finite away from the start (beyond y0 = 1.5) makes the
    /// 8th-order method, which evaluates f(y_new) only after accepting, shrink its step and end
    /// with a clear error, never return a non-finite state.
    #[test]
    fn a_right_hand_side_that_blows_up_later_is_an_error_not_a_nan_state() {
        let f = |y: &Vector| {
            if y[0] > 1.5 {
                [f64::NAN; N]
            } else {
                [1.0, 0.0, 0.0, 0.0]
            }
        };
        for method in METHODS {
            let mut s = Integrator::new();
            let mut y = [1.0, 0.0, 0.0, 0.0];
            let mut t_tol = tol_with(method, 1e-6, 1e-6);
            t_tol.max_substeps = 2000;
            let r = s.advance(f, &mut y, 0.0, 1.0, &t_tol);
            assert!(r.is_err(), "{method:?}: {y:?}");
            assert_eq!(y, [1.0, 0.0, 0.0, 0.0], "{method:?}");
        }
    }

    // ------------------------------------------------ the DOP853 tableau against its theory

    /// A rooted tree as the canonical (sorted) list of its root's subtrees.
    #[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Debug)]
    struct Tree(Vec<Tree>);

    impl Tree {
        fn order(&self) -> usize {
            1 + self.0.iter().map(Tree::order).sum::<usize>()
        }
        /// γ(t) = |t| · Π γ(subtrees).
        fn density(&self) -> f64 {
            self.order() as f64 * self.0.iter().map(Tree::density).product::<f64>()
        }
        /// Every tree made by attaching one leaf to one node of this tree.
        fn grown(&self) -> Vec<Tree> {
            let mut out = Vec::new();
            let mut leaf = self.0.clone();
            leaf.push(Tree(Vec::new()));
            leaf.sort();
            out.push(Tree(leaf));
            for (i, child) in self.0.iter().enumerate() {
                for g in child.grown() {
                    let mut kids = self.0.clone();
                    kids[i] = g;
                    kids.sort();
                    out.push(Tree(kids));
                }
            }
            out
        }
        /// The stage vector Π_j (A·u(t_j)) of the elementary weight b·u(t).
        fn stages(&self, a: &[[f64; 12]; 12]) -> [f64; 12] {
            let mut u = [1.0; 12];
            for child in &self.0 {
                let v = child.stages(a);
                for i in 0..12 {
                    u[i] *= (0..12).map(|j| a[i][j] * v[j]).sum::<f64>();
                }
            }
            u
        }
    }

    /// All rooted trees of order 1 ..= `max`.
    fn trees(max: usize) -> Vec<Tree> {
        let mut all = vec![Tree(Vec::new())];
        let mut last = all.clone();
        for _ in 1..max {
            let mut next: Vec<Tree> = last.iter().flat_map(Tree::grown).collect();
            next.sort();
            next.dedup();
            all.extend(next.iter().cloned());
            last = next;
        }
        all
    }

    fn dot(w: &[f64; 12], u: &[f64; 12]) -> f64 {
        w.iter().zip(u).map(|(a, b)| a * b).sum()
    }

    /// The tree count is right (1, 1, 2, 4, 9, 20, 48, 115 of orders 1–8: 200), so the
    /// condition check below covers every condition.
    #[test]
    fn the_tree_generator_finds_every_rooted_tree() {
        let t = trees(8);
        let count = |n| t.iter().filter(|x| x.order() == n).count();
        assert_eq!(
            (1..=8).map(count).collect::<Vec<_>>(),
            [1, 1, 2, 4, 9, 20, 48, 115]
        );
    }

    /// Every order condition of the transcribed DOP853 tableau: the nodes are the row sums, the
    /// 8th-order weights satisfy all 200 conditions up to order 8, the 5th-order embedded
    /// weights (b − er) all 17 up to order 5 (and not all of order 6: it is an error estimate),
    /// the 3rd-order ones (bhh on stages 1, 9, 12) all 4 up to order 3. Seen to fail with one
    /// digit of A96 changed (2.759… → 2.758…e1) and with ER7 of the wrong sign.
    #[test]
    fn the_dop853_tableau_satisfies_its_order_conditions() {
        let a = dp853::matrix();
        for (i, row) in a.iter().enumerate() {
            let sum: f64 = row.iter().sum();
            assert!(
                (sum - dp853::C[i]).abs() < 1e-14,
                "row {}: Σa = {sum}, c = {}",
                i + 1,
                dp853::C[i]
            );
        }
        let b = dp853::B;
        let b5: [f64; 12] = std::array::from_fn(|i| b[i] - dp853::ER[i]);
        let mut b3 = [0.0; 12];
        (b3[0], b3[8], b3[11]) = (dp853::BHH1, dp853::BHH2, dp853::BHH3);
        let mut worst = [0.0f64; 3];
        let mut order6_residual = 0.0f64;
        for t in trees(8) {
            let u = t.stages(&a);
            let exact = 1.0 / t.density();
            let r8 = (dot(&b, &u) - exact).abs();
            assert!(
                r8 < 1e-12,
                "order-8 weights: tree {t:?} (order {}): residual {r8:e}",
                t.order()
            );
            worst[0] = worst[0].max(r8);
            if t.order() <= 5 {
                let r5 = (dot(&b5, &u) - exact).abs();
                assert!(r5 < 1e-12, "5th-order weights: tree {t:?}: residual {r5:e}");
                worst[1] = worst[1].max(r5);
            } else if t.order() == 6 {
                order6_residual = order6_residual.max((dot(&b5, &u) - exact).abs());
            }
            if t.order() <= 3 {
                let r3 = (dot(&b3, &u) - exact).abs();
                assert!(r3 < 1e-12, "3rd-order weights: tree {t:?}: residual {r3:e}");
                worst[2] = worst[2].max(r3);
            }
        }
        assert!(
            order6_residual > 1e-6,
            "the 5th-order estimate is of higher order"
        );
        println!(
            "largest residuals: order 8 {:e}, order 5 {:e}, order 3 {:e}",
            worst[0], worst[1], worst[2]
        );
    }

    /// Kepler's problem (eccentricity 0.6), one period with fixed steps: the orbit closes, so
    /// the error is known exactly; halving the step divides DOP853's error by about 2^8 and
    /// DOPRI5's by about 2^5 (observed order within ±0.6 of the design order).
    #[test]
    fn the_observed_convergence_order_is_the_design_order() {
        let e: f64 = 0.6;
        let y0 = [1.0 - e, 0.0, 0.0, ((1.0 + e) / (1.0 - e)).sqrt()];
        let kepler = |y: &Vector| {
            let r3 = (y[0] * y[0] + y[1] * y[1]).powf(1.5);
            [y[2], y[3], -y[0] / r3, -y[1] / r3]
        };
        let period = 2.0 * std::f64::consts::PI;
        let t = tol(1e-6, 1e-6);
        let error = |method: Method, n: u32| {
            let h = period / f64::from(n);
            let mut y = y0;
            for _ in 0..n {
                let k1 = kepler(&y);
                y = match method {
                    Method::DormandPrince54 => Dp54::attempt(&kepler, &y, &k1, h, &t).y_new,
                    Method::DormandPrince853 => Dp853::attempt(&kepler, &y, &k1, h, &t).y_new,
                };
            }
            (0..N).map(|i| (y[i] - y0[i]).abs()).fold(0.0, f64::max)
        };
        for (method, n, design) in [
            (Method::DormandPrince54, 400, 5.0),
            (Method::DormandPrince853, 200, 8.0),
        ] {
            let (coarse, fine) = (error(method, n), error(method, 2 * n));
            let order = (coarse / fine).log2();
            println!(
                "{method:?}: error {coarse:e} at {n} steps, {fine:e} at {}: order {order:.2}",
                2 * n
            );
            assert!((order - design).abs() < 0.6, "{method:?}: observed order {order}");
        }
    }

    /// At the same tight tolerance on a smooth problem the 8th-order method needs markedly
    /// fewer right-hand sides (the reason to have it): at least 1.5× fewer here.
    #[test]
    fn dop853_needs_fewer_right_hand_sides_at_a_tight_tolerance() {
        let smooth = |y: &Vector| [-y[0], 0.0, y[3], -y[2]];
        let evals = |method: Method| {
            let mut s = Integrator::new();
            let mut y = [1.0, 0.0, 0.0, 1.0];
            let mut total = 0;
            for k in 0..100 {
                s.advance(
                    smooth,
                    &mut y,
                    f64::from(k) * 0.1,
                    0.1,
                    &tol_with(method, 1e-10, 1e-12),
                )
                .unwrap();
                total += s.stats.rhs_evaluations;
            }
            total
        };
        let (dp5, dp8) = (evals(Method::DormandPrince54), evals(Method::DormandPrince853));
        assert!(3 * dp8 < 2 * dp5, "DOPRI5 {dp5}, DOP853 {dp8} right-hand sides");
    }
}
