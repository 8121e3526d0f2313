//! The grip's conic program: the servo torques that keep every state of the disturbance set
//! inside the friction cones and the torque limits (`super` explains the model).

use super::super::forces::Rows;
use super::resisted::{MAX_DEFLECTION, MAX_SHIFT, MAX_TURN};
use super::{DIRECTIONS, GripError, GripProblem, Response, sphere_directions};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolution, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::{DMatrix, DVector, Vector3, Vector6};

/// What the disturbance set asks of each contact and DOF, constant in the forces.
struct Demands {
    /// The local force change when the weight is removed (3k).
    unload: DVector<f64>,
    /// Per contact: `max_|d|≤D (‖Δx_t(d)‖ − μ Δx_n(d))`.
    ball: Vec<f64>,
    /// Per DOF: the largest rise and fall of its torque over the set.
    torque: Vec<(f64, f64)>,
}

fn demands(p: &GripProblem, resp: &Response, tmap: &DMatrix<f64>) -> Demands {
    let k = p.contacts.len();
    let d = p.options.disturbance;
    let force = |v: &Vector3<f64>| Vector6::new(v.x, v.y, v.z, 0.0, 0.0, 0.0);
    let unload = &resp.local * force(&-p.weight);
    let dirs = sphere_directions(DIRECTIONS);
    let per_dir: Vec<DVector<f64>> = dirs.iter().map(|u| &resp.local * force(u)).collect();
    let ball = (0..k)
        .map(|i| {
            per_dir
                .iter()
                .map(|x| d * ((x[3 * i + 1].powi(2) + x[3 * i + 2].powi(2)).sqrt() - p.friction * x[3 * i]))
                .fold(0.0, f64::max)
        })
        .collect();
    // A torque row a: over the ball a·Δ ranges ±D‖a‖ (exactly), about no load and the unload.
    let tr = tmap * resp.local.columns(0, 3);
    let torque = (0..tmap.nrows())
        .map(|dof| {
            let radius = d * tr.row(dof).norm();
            let off = (0..3 * k).map(|j| tmap[(dof, j)] * unload[j]).sum::<f64>();
            ((off + radius).max(radius), (off - radius).min(-radius))
        })
        .collect();
    Demands { unload, ball, torque }
}

/// The largest total normal force, in units of (|w| + D)/μ (the least that friction alone
/// would need to carry the weight and the disturbance).
pub const SQUEEZE: f64 = 6.0;

pub(super) fn solve(
    p: &GripProblem,
    resp: &Response,
    tmap: &DMatrix<f64>,
    margin: f64,
    capped: bool,
) -> Result<DVector<f64>, GripError> {
    let k = p.contacts.len();
    let nf = resp.free.len();
    let nx = nf + 1;
    let s_ix = nf;
    let mu = p.friction;
    let dem = demands(p, resp, tmap);
    let g: Vec<f64> = resp.free.iter().map(|&d| p.hand.gravity_torque[d]).collect();
    // Local force j as an affine function of the servo torques y: x_j = L_j·y + c_j.
    let c: Vec<f64> =
        (0..3 * k).map(|j| resp.rest[j] - (0..nf).map(|v| resp.torque[(j, v)] * g[v]).sum::<f64>()).collect();
    let lin = |j: usize, scale: f64| -> Vec<(usize, f64)> {
        (0..nf).map(|v| (v, -scale * resp.torque[(j, v)])).collect()
    };
    let mut rows = Rows::default();
    // 0 ≤ s ≤ 1; each limited DOF's torque, commanded and at its largest rise and fall.
    let mut nonneg = 2;
    rows.row(&[(s_ix, -1.0)], 0.0);
    rows.row(&[(s_ix, 1.0)], 1.0);
    let mut limited = false;
    for (v, &dof) in resp.free.iter().enumerate() {
        // Headroom: the commanded torque stays a margin below the limit, a reserve for what the
        // linear model misses (the start-up transient, contacts that shift).
        let Some(e) = p.hand.effort[dof].map(|e| e * (1.0 - p.options.torque_margin)) else { continue };
        limited = true;
        let (rise, fall) = dem.torque[dof];
        rows.row(&[(v, 1.0)], e);
        rows.row(&[(v, 1.0), (s_ix, rise)], e);
        rows.row(&[(v, -1.0)], e);
        rows.row(&[(v, -1.0), (s_ix, -fall)], e);
        nonneg += 4;
    }
    // The planned state is an equilibrium where it was simulated: the servo torques may deflect
    // a finger and shift the object only a little (the model is linear about that state).
    let t_of = |m: &DMatrix<f64>, m0: &DVector<f64>, r: usize| -> (Vec<(usize, f64)>, f64) {
        let row: Vec<(usize, f64)> = (0..nf).map(|v| (v, m[(r, v)])).collect();
        let off = m0[r] - (0..nf).map(|v| m[(r, v)] * g[v]).sum::<f64>();
        (row, off)
    };
    let mut bound = |row: Vec<(usize, f64)>, off: f64, limit: f64| {
        rows.row(&row, limit - off);
        let neg: Vec<(usize, f64)> = row.iter().map(|(j, v)| (*j, -v)).collect();
        rows.row(&neg, limit + off);
    };
    for r in 0..nf {
        let (row, off) = t_of(&resp.deflect.0, &resp.deflect.1, r);
        bound(row, off, MAX_DEFLECTION);
        nonneg += 2;
    }
    for r in 0..6 {
        let (row, off) = t_of(&resp.shift.0, &resp.shift.1, r);
        bound(row, off, if r < 3 { MAX_SHIFT } else { MAX_TURN });
        nonneg += 2;
    }
    // The squeeze at most SQUEEZE × (|w| + D)/μ in all (when `capped`): where the whole set
    // cannot be met, the planned fraction would otherwise drive every torque to its limit.
    if capped {
        let cap = SQUEEZE * (p.weight.norm() + p.options.disturbance) / mu;
        let total: Vec<(usize, f64)> =
            (0..nf).map(|v| (v, (0..k).map(|i| resp.torque[(3 * i, v)]).sum())).collect();
        let total0: f64 = (0..k).map(|i| c[3 * i]).sum();
        rows.row(&total, cap - total0);
        nonneg += 1;
    }
    rows.cones.push(SupportedConeT::NonnegativeConeT(nonneg));
    // The cones, per contact: the commanded force inside the narrowed cone; then the set's two
    // balls, about no load and about the weight removed (that centre exact), through the
    // sufficient condition μ x_n − ‖x_t‖ ≥ s·c (the triangle inequality, exact when a push's
    // tangential change lies along the tangential force, conservative otherwise).
    for i in 0..k {
        let (n, t1, t2) = (3 * i, 3 * i + 1, 3 * i + 2);
        let mut cone = |axis_scale: f64, s_axis: f64, t1s: f64, t2s: f64| {
            let mut a = lin(n, axis_scale);
            a.push((s_ix, s_axis));
            rows.row(&a, axis_scale * c[n]);
            let mut a1 = lin(t1, 1.0);
            a1.push((s_ix, -t1s));
            rows.row(&a1, c[t1]);
            let mut a2 = lin(t2, 1.0);
            a2.push((s_ix, -t2s));
            rows.row(&a2, c[t2]);
            rows.cones.push(SupportedConeT::SecondOrderConeT(3));
        };
        cone(mu * (1.0 - margin), 0.0, 0.0, 0.0);
        let ball = dem.ball[i];
        cone(mu, ball, 0.0, 0.0);
        let u = &dem.unload;
        cone(mu, ball - mu * u[n], u[t1], u[t2]);
    }
    // Maximise s, then (weighted far below) least total normal force.
    let scale = p.weight.norm() + p.options.disturbance + 1e-9;
    let mut q = vec![0.0; nx];
    q[s_ix] = -1.0;
    for (v, qv) in q.iter_mut().take(nf).enumerate() {
        *qv = (0..k).map(|i| resp.torque[(3 * i, v)]).sum::<f64>() * 1e-4 / scale;
    }
    let a = CscMatrix::new_from_triplets(rows.b.len(), nx, rows.i, rows.j, rows.v);
    // Without iterative refinement first (on these small programs a quarter of the cost, the
    // same answers to 1e-6); a program that does not end cleanly solved or infeasible that way
    // is solved again with it, and the better-ended of the two is kept.
    let run = |refine: bool| -> Result<DefaultSolution<f64>, GripError> {
        let settings = DefaultSettings {
            verbose: false,
            max_iter: 200,
            iterative_refinement_enable: refine,
            ..DefaultSettings::default()
        };
        let mut solver =
            DefaultSolver::new(&CscMatrix::zeros((nx, nx)), &q, &a, &rows.b, &rows.cones, settings)
                .map_err(|_| GripError::Unbalanced)?;
        solver.solve();
        Ok(solver.solution)
    };
    let clean = |s: SolverStatus| matches!(s, SolverStatus::Solved | SolverStatus::PrimalInfeasible);
    let usable = |s: SolverStatus| {
        clean(s) || matches!(s, SolverStatus::AlmostSolved | SolverStatus::AlmostPrimalInfeasible)
    };
    let first = run(false)?;
    let solution = if clean(first.status) {
        first
    } else {
        let second = run(true)?;
        if usable(second.status) || !usable(first.status) { second } else { first }
    };
    match solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(DVector::from_vec(solution.x)),
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            Err(if limited { GripError::TorqueLimit } else { GripError::Unbalanced })
        }
        _ => Err(GripError::Unbalanced),
    }
}
