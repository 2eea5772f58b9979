//! DOP853: the explicit Runge–Kutta pair of order 8 with the error estimators of order 5
//! and 3 of Dormand & Prince, as given in Hairer, Nørsett & Wanner, *Solving Ordinary
//! Differential Equations I*, 2nd ed., §II.10, with its continuous extension of order 7
//! (three further stages, computed only for accepted steps).
//!
//! Stages are numbered from 0 here: stage `i` evaluates `f` at `t + C[i] h` and
//! `y + h Σ_j A[i][j] k_j`. Stage 12 is `f(t + h, y1)`, the next step's first stage (FSAL):
//! its row of `A` is the 8th-order weights `B`.

// The coefficients are written with all the digits published, so that they can be checked
// against the source; the compiler rounds them to the nearest double.
#![allow(clippy::excessive_precision)]

use super::dense::DenseStep;
use super::{OdeSystem, Vector};

/// Number of stages of the step itself (k0..k11) plus the FSAL stage k12.
const STEP_STAGES: usize = 13;
/// Stages including the three of the continuous extension (k13..k15).
const ALL_STAGES: usize = 16;

/// The order of the error estimate that steers the step size (Hairer's controller for
/// DOP853 uses the exponent 1/8).
pub(crate) const ERROR_ORDER: u32 = 7;

pub mod tableau {
    use super::ALL_STAGES;

    pub const C: [f64; ALL_STAGES] = [
        0.0,
        0.526001519587677318785587544488e-01,
        0.789002279381515978178381316732e-01,
        0.118350341907227396726757197510e+00,
        0.281649658092772603273242802490e+00,
        1.0 / 3.0,
        0.25,
        4.0 / 13.0,
        127.0 / 195.0,
        0.6,
        6.0 / 7.0,
        1.0,
        1.0,
        0.1,
        0.2,
        7.0 / 9.0,
    ];

    /// 8th-order weights (k0..k11).
    pub const B: [f64; 12] = [
        5.42937341165687622380535766363e-2,
        0.0,
        0.0,
        0.0,
        0.0,
        4.45031289275240888144113950566e0,
        1.89151789931450038304281599044e0,
        -5.8012039600105847814672114227e0,
        3.1116436695781989440891606237e-1,
        -1.52160949662516078556178806805e-1,
        2.01365400804030348374776537501e-1,
        4.47106157277725905176885569043e-2,
    ];

    /// The 3rd-order solution's weights on k0, k8 and k11 (`BHH` in Hairer's code).
    pub const BHH: [(usize, f64); 3] = [
        (0, 0.244094488188976377952755905512e+00),
        (8, 0.733846688281611857341361741547e+00),
        (11, 0.220588235294117647058823529412e-01),
    ];

    /// Weights of the 5th-order error estimate (k0..k11).
    pub const ER: [f64; 12] = [
        0.1312004499419488073250102996e-01,
        0.0,
        0.0,
        0.0,
        0.0,
        -0.1225156446376204440720569753e+01,
        -0.4957589496572501915214079952e+00,
        0.1664377182454986536961530415e+01,
        -0.3503288487499736816886487290e+00,
        0.3341791187130174790297318841e+00,
        0.8192320648511571246570742613e-01,
        -0.2235530786388629525884427845e-01,
    ];

    /// Nonzero entries of `A`, row by row: `(stage, [(j, a_ij)])`.
    pub const A: [&[(usize, f64)]; ALL_STAGES] = [
        &[],
        &[(0, 5.26001519587677318785587544488e-2)],
        &[
            (0, 1.97250569845378994544595329183e-2),
            (1, 5.91751709536136983633785987549e-2),
        ],
        &[
            (0, 2.95875854768068491816892993775e-2),
            (2, 8.87627564304205475450678981324e-2),
        ],
        &[
            (0, 2.41365134159266685502369798665e-1),
            (2, -8.84549479328286085344864962717e-1),
            (3, 9.24834003261792003115737966543e-1),
        ],
        &[
            (0, 3.7037037037037037037037037037e-2),
            (3, 1.70828608729473871279604482173e-1),
            (4, 1.25467687566822425016691814123e-1),
        ],
        &[
            (0, 3.7109375e-2),
            (3, 1.70252211019544039314978060272e-1),
            (4, 6.02165389804559606850219397283e-2),
            (5, -1.7578125e-2),
        ],
        &[
            (0, 3.70920001185047927108779319836e-2),
            (3, 1.70383925712239993810214054705e-1),
            (4, 1.07262030446373284651809199168e-1),
            (5, -1.53194377486244017527936158236e-2),
            (6, 8.27378916381402288758473766002e-3),
        ],
        &[
            (0, 6.24110958716075717114429577812e-1),
            (3, -3.36089262944694129406857109825e0),
            (4, -8.68219346841726006818189891453e-1),
            (5, 2.75920996994467083049415600797e1),
            (6, 2.01540675504778934086186788979e1),
            (7, -4.34898841810699588477366255144e1),
        ],
        &[
            (0, 4.77662536438264365890433908527e-1),
            (3, -2.48811461997166764192642586468e0),
            (4, -5.90290826836842996371446475743e-1),
            (5, 2.12300514481811942347288949897e1),
            (6, 1.52792336328824235832596922938e1),
            (7, -3.32882109689848629194453265587e1),
            (8, -2.03312017085086261358222928593e-2),
        ],
        &[
            (0, -9.3714243008598732571704021658e-1),
            (3, 5.18637242884406370830023853209e0),
            (4, 1.09143734899672957818500254654e0),
            (5, -8.14978701074692612513997267357e0),
            (6, -1.85200656599969598641566180701e1),
            (7, 2.27394870993505042818970056734e1),
            (8, 2.49360555267965238987089396762e0),
            (9, -3.0467644718982195003823669022e0),
        ],
        &[
            (0, 2.27331014751653820792359768449e0),
            (3, -1.05344954667372501984066689879e1),
            (4, -2.00087205822486249909675718444e0),
            (5, -1.79589318631187989172765950534e1),
            (6, 2.79488845294199600508499808837e1),
            (7, -2.85899827713502369474065508674e0),
            (8, -8.87285693353062954433549289258e0),
            (9, 1.23605671757943030647266201528e1),
            (10, 6.43392746015763530355970484046e-1),
        ],
        // Stage 12 is f(t + h, y1): its row is B (applied in `step`).
        &[],
        &[
            (0, 5.61675022830479523392909219681e-2),
            (6, 2.53500210216624811088794765333e-1),
            (7, -2.46239037470802489917441475441e-1),
            (8, -1.24191423263816360469010140626e-1),
            (9, 1.5329179827876569731206322685e-1),
            (10, 8.20105229563468988491666602057e-3),
            (11, 7.56789766054569976138603589584e-3),
            (12, -8.298e-3),
        ],
        &[
            (0, 3.18346481635021405060768473261e-2),
            (5, 2.83009096723667755288322961402e-2),
            (6, 5.35419883074385676223797384372e-2),
            (7, -5.49237485713909884646569340306e-2),
            (10, -1.08347328697249322858509316994e-4),
            (11, 3.82571090835658412954920192323e-4),
            (12, -3.40465008687404560802977114492e-4),
            (13, 1.41312443674632500278074618366e-1),
        ],
        &[
            (0, -4.28896301583791923408573538692e-1),
            (5, -4.69762141536116384314449447206e0),
            (6, 7.68342119606259904184240953878e0),
            (7, 4.06898981839711007970213554331e0),
            (8, 3.56727187455281109270669543021e-1),
            (12, -1.39902416515901462129418009734e-3),
            (13, 2.9475147891527723389556272149e0),
            (14, -9.15095847217987001081870187138e0),
        ],
    ];

    /// The four higher coefficients of the degree-7 interpolant, as weights on k0..k15
    /// (`D4`..`D7` in Hairer's code; k1..k4 do not appear).
    pub const D: [[f64; ALL_STAGES]; 4] = [
        [
            -0.84289382761090128651353491142e+01,
            0.0,
            0.0,
            0.0,
            0.0,
            0.56671495351937776962531783590e+00,
            -0.30689499459498916912797304727e+01,
            0.23846676565120698287728149680e+01,
            0.21170345824450282767155149946e+01,
            -0.87139158377797299206789907490e+00,
            0.22404374302607882758541771650e+01,
            0.63157877876946881815570249290e+00,
            -0.88990336451333310820698117400e-01,
            0.18148505520854727256656404962e+02,
            -0.91946323924783554000451984436e+01,
            -0.44360363875948939664310572000e+01,
        ],
        [
            0.10427508642579134603413151009e+02,
            0.0,
            0.0,
            0.0,
            0.0,
            0.24228349177525818288430175319e+03,
            0.16520045171727028198505394887e+03,
            -0.37454675472269020279518312152e+03,
            -0.22113666853125306036270938578e+02,
            0.77334326684722638389603898808e+01,
            -0.30674084731089398182061213626e+02,
            -0.93321305264302278729567221706e+01,
            0.15697238121770843886131091075e+02,
            -0.31139403219565177677282850411e+02,
            -0.93529243588444783865713862664e+01,
            0.35816841486394083752465898540e+02,
        ],
        [
            0.19985053242002433820987653617e+02,
            0.0,
            0.0,
            0.0,
            0.0,
            -0.38703730874935176555105901742e+03,
            -0.18917813819516756882830838328e+03,
            0.52780815920542364900561016686e+03,
            -0.11573902539959630126141871134e+02,
            0.68812326946963000169666922661e+01,
            -0.10006050966910838403183860980e+01,
            0.77771377980534432092869265740e+00,
            -0.27782057523535084065932004339e+01,
            -0.60196695231264120758267380846e+02,
            0.84320405506677161018159903784e+02,
            0.11992291136182789328035130030e+02,
        ],
        [
            -0.25693933462703749003312586129e+02,
            0.0,
            0.0,
            0.0,
            0.0,
            -0.15418974869023643374053993627e+03,
            -0.23152937917604549567536039109e+03,
            0.35763911791061412378285349910e+03,
            0.93405324183624310003907691704e+02,
            -0.37458323136451633156875139351e+02,
            0.10409964950896230045147246184e+03,
            0.29840293426660503123344363579e+02,
            -0.43533456590011143754432175058e+02,
            0.96324553959188282948394950600e+02,
            -0.39177261675615439165231486172e+02,
            -0.14972683625798562581422125276e+03,
        ],
    ];
}

/// One DOP853 step: the stages, the solution and the two error estimates.
#[derive(Clone, Debug)]
pub(crate) struct Dop853Step<const N: usize> {
    /// k0..k12 (k12 = f(t + h, y1)); k13..k15 are filled by [`Dop853Step::dense`].
    k: [Vector<N>; ALL_STAGES],
    pub y1: Vector<N>,
    /// The 5th- and 3rd-order error estimates, without the factor h.
    pub err5: Vector<N>,
    pub err3: Vector<N>,
}

/// `out = y + h Σ a_j k_j` over the row: the state of a stage. In place with fused
/// updates (for 272 unknowns the temporaries of `acc += k * a` cost more than the sums);
/// the same roundings as the sum written out: each product, then each addition.
fn stage_state<const N: usize>(y: &Vector<N>, h: f64, k: &[Vector<N>], row: &[(usize, f64)], out: &mut Vector<N>) {
    out.as_mut_slice().fill(0.0);
    for &(j, a) in row {
        out.axpy(a, &k[j], 1.0);
    }
    out.axpy(1.0, y, h);
}

/// One step of size `h` from `(t, y)` with `k0 = f(t, y)` into `s`: twelve new
/// evaluations (eleven stages and the FSAL stage). In place: for the variational equations a
/// step's stages are 35 kB, which moving by value would copy several times.
pub(crate) fn step_into<S: OdeSystem<N> + ?Sized, const N: usize>(
    sys: &S,
    t: f64,
    y: &Vector<N>,
    k0: &Vector<N>,
    h: f64,
    s: &mut Dop853Step<N>,
) {
    use tableau::*;
    s.k[0].copy_from(k0);
    let mut yi = Vector::<N>::zeros();
    for i in 1..12 {
        stage_state(y, h, &s.k[..i], A[i], &mut yi);
        sys.rhs(t + C[i] * h, &yi, &mut s.k[i]);
    }
    // bk in y1 until the end: y1 = y + h bk.
    s.y1.as_mut_slice().fill(0.0);
    s.err5.as_mut_slice().fill(0.0);
    for j in 0..12 {
        if B[j] != 0.0 {
            s.y1.axpy(B[j], &s.k[j], 1.0);
        }
        if ER[j] != 0.0 {
            s.err5.axpy(ER[j], &s.k[j], 1.0);
        }
    }
    s.err3.copy_from(&s.y1);
    for &(j, w) in &BHH {
        s.err3.axpy(-w, &s.k[j], 1.0);
    }
    s.y1.axpy(1.0, y, h);
    sys.rhs(t + h, &s.y1, &mut s.k[12]);
}

impl<const N: usize> Dop853Step<N> {
    /// A step's storage, to be filled by [`step_into`].
    pub fn boxed() -> Box<Self> {
        Box::new(Self {
            k: [Vector::<N>::zeros(); ALL_STAGES],
            y1: Vector::<N>::zeros(),
            err5: Vector::<N>::zeros(),
            err3: Vector::<N>::zeros(),
        })
    }

    /// `f(t + h, y1)`: the next step's first stage.
    pub fn k_end(&self) -> &Vector<N> {
        &self.k[STEP_STAGES - 1]
    }

    /// Hairer's error norm of DOP853: the 5th-order estimate, corrected by the 3rd-order
    /// one so that the estimate behaves like O(h⁸) for small h.
    pub fn error_norm(&self, h: f64, y0: &Vector<N>, rtol: &Vector<N>, atol: &Vector<N>) -> f64 {
        let (mut e5, mut e3) = (0.0, 0.0);
        for i in 0..N {
            let sc = atol[i] + rtol[i] * y0[i].abs().max(self.y1[i].abs());
            e5 += (self.err5[i] / sc).powi(2);
            e3 += (self.err3[i] / sc).powi(2);
        }
        let mut deno = e5 + 0.01 * e3;
        if deno <= 0.0 {
            deno = 1.0;
        }
        h.abs() * e5 * (1.0 / (N as f64 * deno)).sqrt()
    }

    /// Makes `d` the continuous extension of order 7 on `[t0, t0 + h]` (three more
    /// evaluations).
    pub fn fill_dense<S: OdeSystem<N> + ?Sized>(
        &mut self,
        sys: &S,
        d: &mut DenseStep<N>,
        t0: f64,
        h: f64,
        y0: &Vector<N>,
    ) {
        use tableau::*;
        let mut yi = Vector::<N>::zeros();
        for i in STEP_STAGES..ALL_STAGES {
            stage_state(y0, h, &self.k[..i], A[i], &mut yi);
            sys.rhs(t0 + C[i] * h, &yi, &mut self.k[i]);
        }
        let extra: [Vector<N>; 4] = std::array::from_fn(|r| {
            let mut acc = Vector::<N>::zeros();
            for (j, d) in D[r].iter().enumerate() {
                if *d != 0.0 {
                    acc.axpy(*d, &self.k[j], 1.0);
                }
            }
            acc *= h;
            acc
        });
        d.set_hermite_based(t0, h, y0, &self.k[0], &self.y1, self.k_end(), &extra);
    }
}
