//! Optimal contact forces by conic optimisation (clarabel).
//!
//! In: contacts, the friction coefficient, the contact model, the external wrench to balance
//! (the object's weight along gravity about the centre of mass, plus an optional disturbance),
//! a minimum normal force, optional joint-torque rows, and an objective. Out: the forces the
//! fingers apply to the object (object frame), soft contacts' torsional moments, and the solver
//! status — infeasibility is a status, not an error. Variables per contact are
//! `(f_n, f_t1, f_t2)` in the tangent basis of `docs/conventions.md`, exact cones
//! `‖f_t‖ ≤ μ f_n` (second-order); with `lmi` the same cones as 2 × 2 PSD matrices
//! `[[μ f_n + f_t1, f_t2], [f_t2, μ f_n − f_t1]] ⪰ 0` (Han, Trinkle & Li 2000).

use super::contact::{Contact, ContactModel};
use super::wrench::tangent_basis;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{Point3, Vector3, Vector6};
use serde::Serialize;

/// What to optimise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// Minimise the sum of normal forces.
    MinTotalNormal,
    /// Minimise the largest normal force.
    MinMaxNormal,
    /// Minimise the squared norm of all contact forces.
    MinSquared,
    /// Maximise the smallest friction-cone margin `μ f_n − ‖f_t‖` (kept ≥ 0, so the forces stay
    /// inside the cones), each normal force at most `max_normal_force` (the stand-in for Han et
    /// al.'s determinant maximisation).
    MaxMargin,
}

/// How the friction cones enter the problem.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ConeForm {
    /// Second-order cones.
    SecondOrder,
    /// 2 × 2 positive semidefinite matrices (the `lmi` feature).
    #[cfg(feature = "lmi")]
    Lmi,
}

/// A contact-force problem.
#[derive(Debug, Clone)]
pub struct ForceProblem<'a> {
    /// The contacts.
    pub contacts: &'a [Contact],
    /// Centre of mass (moments are taken about it).
    pub center_of_mass: Point3<f64>,
    /// Friction coefficient μ.
    pub friction: f64,
    /// Contact model.
    pub model: ContactModel,
    /// Torsional friction γ (m) for soft contacts.
    pub torsional_friction: f64,
    /// The wrench the contacts must balance, `(F, τ)` in N and N·m about the centre of mass
    /// (e.g. the weight `(m g, 0)`).
    pub external: Vector6<f64>,
    /// Minimum normal force (N).
    pub min_normal_force: f64,
    /// Upper bound on each normal force (N), used by [`Objective::MaxMargin`].
    pub max_normal_force: f64,
    /// Linear limits `|a · x| ≤ limit` on the force variables (joint torques), `a` over the
    /// stacked per-contact `(f_n, f_t1, f_t2)`.
    pub torque_rows: Vec<(Vec<f64>, f64)>,
    /// The objective.
    pub objective: Objective,
}

/// The solver's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ForceStatus {
    /// Optimal forces found.
    Solved,
    /// No forces balance the wrench within the cones and limits.
    Infeasible,
    /// The solver stopped without a verdict (iterations, numerics).
    Failed,
}

/// Optimal forces.
#[derive(Debug, Clone, Serialize)]
pub struct ForceSolution {
    /// Verdict.
    pub status: ForceStatus,
    /// Force each finger applies to the object (object frame, N).
    pub forces: Vec<[f64; 3]>,
    /// Local `(f_n, f_t1, f_t2)` per contact.
    pub local: Vec<[f64; 3]>,
    /// Torsional moments about the normals (soft contacts, N·m).
    pub torsional_moments: Vec<f64>,
    /// The objective's value.
    pub objective_value: f64,
}

/// Contact `i`'s wrench columns for `(f_n, f_t1, f_t2)` and, for soft contacts, torsion.
fn columns(c: &Contact, com: &Point3<f64>) -> [Vector6<f64>; 4] {
    let n = c.normal.into_inner();
    let (t1, t2) = tangent_basis(&n);
    let r = c.point - com;
    let col = |f: Vector3<f64>| {
        let t = r.cross(&f);
        Vector6::new(f.x, f.y, f.z, t.x, t.y, t.z)
    };
    [col(n), col(t1), col(t2), Vector6::new(0.0, 0.0, 0.0, n.x, n.y, n.z)]
}

/// A conic program's constraint rows `s = b − A x ∈ K`, built one row at a time.
#[derive(Default)]
pub(super) struct Rows {
    pub(super) i: Vec<usize>,
    pub(super) j: Vec<usize>,
    pub(super) v: Vec<f64>,
    pub(super) b: Vec<f64>,
    pub(super) cones: Vec<SupportedConeT<f64>>,
}

impl Rows {
    /// Appends the row `entries` (column, value) with right-hand side `b`.
    pub(super) fn row(&mut self, entries: &[(usize, f64)], b: f64) {
        let r = self.b.len();
        for &(j, v) in entries {
            if v != 0.0 {
                self.i.push(r);
                self.j.push(j);
                self.v.push(v);
            }
        }
        self.b.push(b);
    }
}

/// Solves a force problem.
pub fn solve(p: &ForceProblem, form: ConeForm) -> ForceSolution {
    let k = p.contacts.len();
    let soft = p.model == ContactModel::Soft;
    let per = if soft { 4 } else { 3 };
    let nf = per * k;
    let aux = matches!(p.objective, Objective::MinMaxNormal | Objective::MaxMargin);
    let nx = nf + usize::from(aux);
    let t_ix = nf;
    let fi = |c: usize, a: usize| per * c + a;
    let mut rows = Rows { i: Vec::new(), j: Vec::new(), v: Vec::new(), b: Vec::new(), cones: Vec::new() };
    // Equilibrium: Σ G_i x_i = −w_ext.
    let cols: Vec<[Vector6<f64>; 4]> = p.contacts.iter().map(|c| columns(c, &p.center_of_mass)).collect();
    for r in 0..6 {
        let mut e = Vec::new();
        for (c, col) in cols.iter().enumerate() {
            let used = if p.model == ContactModel::Frictionless { 1 } else { 3 };
            for (a, v) in col.iter().take(used).enumerate() {
                e.push((fi(c, a), v[r]));
            }
            if soft {
                e.push((fi(c, 3), col[3][r]));
            }
        }
        rows.row(&e, -p.external[r]);
    }
    let frictionless_rows = if p.model == ContactModel::Frictionless { 2 * k } else { 0 };
    rows.cones.push(SupportedConeT::ZeroConeT(6 + frictionless_rows));
    if p.model == ContactModel::Frictionless {
        for c in 0..k {
            rows.row(&[(fi(c, 1), 1.0)], 0.0);
            rows.row(&[(fi(c, 2), 1.0)], 0.0);
        }
    }
    // Linear inequalities: s = b − A x ≥ 0.
    let mut nonneg = 0;
    for c in 0..k {
        rows.row(&[(fi(c, 0), -1.0)], -p.min_normal_force); // f_n ≥ f_min
        nonneg += 1;
        if soft {
            rows.row(&[(fi(c, 0), -p.torsional_friction), (fi(c, 3), 1.0)], 0.0); // m ≤ γ f_n
            rows.row(&[(fi(c, 0), -p.torsional_friction), (fi(c, 3), -1.0)], 0.0); // −m ≤ γ f_n
            nonneg += 2;
        }
        match p.objective {
            Objective::MinMaxNormal => {
                rows.row(&[(fi(c, 0), 1.0), (t_ix, -1.0)], 0.0); // f_n ≤ t
                nonneg += 1;
            }
            Objective::MaxMargin => {
                rows.row(&[(fi(c, 0), 1.0)], p.max_normal_force);
                nonneg += 1;
            }
            _ => {}
        }
    }
    if p.objective == Objective::MaxMargin {
        rows.row(&[(t_ix, -1.0)], 0.0); // t ≥ 0: the shifted cones imply the exact ones
        nonneg += 1;
    }
    for (a, limit) in &p.torque_rows {
        let e: Vec<(usize, f64)> = a.iter().enumerate().map(|(j, v)| (j, *v)).collect();
        rows.row(&e, *limit);
        let neg: Vec<(usize, f64)> = e.iter().map(|(j, v)| (*j, -v)).collect();
        rows.row(&neg, *limit);
        nonneg += 2;
    }
    rows.cones.push(SupportedConeT::NonnegativeConeT(nonneg));
    if p.model != ContactModel::Frictionless {
        // The margin objective shifts every cone's axis by t: μ f_n − t ≥ ‖f_t‖.
        let shift = if p.objective == Objective::MaxMargin { Some(t_ix) } else { None };
        for c in 0..k {
            let (n, t1, t2) = (fi(c, 0), fi(c, 1), fi(c, 2));
            let mut axis = vec![(n, -p.friction)];
            if let Some(t) = shift {
                axis.push((t, 1.0));
            }
            match form {
                ConeForm::SecondOrder => {
                    rows.row(&axis, 0.0);
                    rows.row(&[(t1, -1.0)], 0.0);
                    rows.row(&[(t2, -1.0)], 0.0);
                    rows.cones.push(SupportedConeT::SecondOrderConeT(3));
                }
                #[cfg(feature = "lmi")]
                ConeForm::Lmi => {
                    // svec of [[a + f_t1, f_t2], [f_t2, a − f_t1]], a = μ f_n (− t).
                    let s2 = std::f64::consts::SQRT_2;
                    let mut r0 = axis.clone();
                    r0.push((t1, -1.0));
                    rows.row(&r0, 0.0);
                    rows.row(&[(t2, -s2)], 0.0);
                    let mut r2 = axis;
                    r2.push((t1, 1.0));
                    rows.row(&r2, 0.0);
                    rows.cones.push(SupportedConeT::PSDTriangleConeT(2));
                }
            }
        }
    }
    // Objective.
    let mut q = vec![0.0; nx];
    let mut pm = CscMatrix::zeros((nx, nx));
    match p.objective {
        Objective::MinTotalNormal => (0..k).for_each(|c| q[fi(c, 0)] = 1.0),
        Objective::MinMaxNormal => q[t_ix] = 1.0,
        Objective::MaxMargin => q[t_ix] = -1.0,
        Objective::MinSquared => {
            let idx: Vec<usize> = (0..k).flat_map(|c| [fi(c, 0), fi(c, 1), fi(c, 2)]).collect();
            pm = CscMatrix::new_from_triplets(nx, nx, idx.clone(), idx, vec![2.0; 3 * k]);
        }
    }
    let a = CscMatrix::new_from_triplets(rows.b.len(), nx, rows.i, rows.j, rows.v);
    let failed = || ForceSolution {
        status: ForceStatus::Failed,
        forces: Vec::new(),
        local: Vec::new(),
        torsional_moments: Vec::new(),
        objective_value: f64::NAN,
    };
    // First without iterative refinement of the KKT solves (a third of the solver's time on
    // these small problems); anything short of a clean solve is repeated with it.
    let run = |refine: bool| {
        let settings = DefaultSettings {
            verbose: false,
            max_iter: 200,
            iterative_refinement_enable: refine,
            ..DefaultSettings::default()
        };
        let mut solver = DefaultSolver::new(&pm, &q, &a, &rows.b, &rows.cones, settings).ok()?;
        solver.solve();
        Some(solver)
    };
    let Some(solver) = run(false).filter(|s| s.solution.status == SolverStatus::Solved).or_else(|| run(true))
    else {
        return failed();
    };
    let status = match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => ForceStatus::Solved,
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => ForceStatus::Infeasible,
        _ => ForceStatus::Failed,
    };
    if status != ForceStatus::Solved {
        return ForceSolution { status, ..failed() };
    }
    let x = &solver.solution.x;
    let mut forces = Vec::with_capacity(k);
    let mut local = Vec::with_capacity(k);
    let mut torsion = Vec::new();
    for (c, contact) in p.contacts.iter().enumerate() {
        let n = contact.normal.into_inner();
        let (t1, t2) = tangent_basis(&n);
        let (a, b, d) = (x[fi(c, 0)], x[fi(c, 1)], x[fi(c, 2)]);
        let f = n * a + t1 * b + t2 * d;
        forces.push([f.x, f.y, f.z]);
        local.push([a, b, d]);
        if soft {
            torsion.push(x[fi(c, 3)]);
        }
    }
    ForceSolution {
        status,
        forces,
        local,
        torsional_moments: torsion,
        objective_value: solver.solution.obj_val,
    }
}

/// The point-contact forces of least total normal force that hold an object of weight
/// `weight` (N, object frame: mass × gravity) at its centre of mass, normal forces bounded by
/// 10 × |weight| + 1 N; `None` when no such forces exist.
pub fn hold_weight(
    contacts: &[Contact],
    center_of_mass: Point3<f64>,
    friction: f64,
    weight: Vector3<f64>,
) -> Option<Vec<[f64; 3]>> {
    let external = Vector6::new(weight.x, weight.y, weight.z, 0.0, 0.0, 0.0);
    let sol = solve(
        &ForceProblem {
            contacts,
            center_of_mass,
            friction,
            model: ContactModel::Point,
            torsional_friction: 0.0,
            external,
            min_normal_force: 0.0,
            max_normal_force: 10.0 * external.norm() + 1.0,
            torque_rows: Vec::new(),
            objective: Objective::MinTotalNormal,
        },
        ConeForm::SecondOrder,
    );
    (sol.status == ForceStatus::Solved).then_some(sol.forces)
}

/// Force closure without a hull: maximise s with `G f = 0`, `Σ f_n = 1`,
/// `‖f_t,i‖ ≤ μ f_n,i − s` (point contacts). Returns s; the grasp is force closure when s > 0
/// and the grasp matrix has rank 6 (the caller checks the rank).
pub fn closure_margin(contacts: &[Contact], center_of_mass: Point3<f64>, friction: f64) -> Option<f64> {
    let k = contacts.len();
    let nx = 3 * k + 1;
    let s = 3 * k;
    let mut rows = Rows { i: Vec::new(), j: Vec::new(), v: Vec::new(), b: Vec::new(), cones: Vec::new() };
    let cols: Vec<[Vector6<f64>; 4]> = contacts.iter().map(|c| columns(c, &center_of_mass)).collect();
    for r in 0..6 {
        let e: Vec<(usize, f64)> = cols
            .iter()
            .enumerate()
            .flat_map(|(c, col)| (0..3).map(move |a| (3 * c + a, col[a][r])))
            .collect();
        rows.row(&e, 0.0);
    }
    rows.row(&(0..k).map(|c| (3 * c, 1.0)).collect::<Vec<_>>(), 1.0);
    rows.cones.push(SupportedConeT::ZeroConeT(7));
    for c in 0..k {
        rows.row(&[(3 * c, -friction), (s, 1.0)], 0.0);
        rows.row(&[(3 * c + 1, -1.0)], 0.0);
        rows.row(&[(3 * c + 2, -1.0)], 0.0);
        rows.cones.push(SupportedConeT::SecondOrderConeT(3));
    }
    let mut q = vec![0.0; nx];
    q[s] = -1.0;
    let a = CscMatrix::new_from_triplets(rows.b.len(), nx, rows.i, rows.j, rows.v);
    let settings = DefaultSettings { verbose: false, max_iter: 200, ..DefaultSettings::default() };
    let mut solver =
        DefaultSolver::new(&CscMatrix::zeros((nx, nx)), &q, &a, &rows.b, &rows.cones, settings).ok()?;
    solver.solve();
    matches!(solver.solution.status, SolverStatus::Solved | SolverStatus::AlmostSolved)
        .then(|| solver.solution.x[s])
}
