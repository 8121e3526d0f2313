//! `semgrasp._native.plan`: the automatic planner on one object, as `semgrasp plan --json`
//! runs it (same hands for a family name and side, same options and defaults, same seed: the
//! same grasps), the result as a dict with the plan JSON's field names and NumPy arrays.

use crate::arrays;
use crate::hand::Hand;
use crate::object::Object;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use semgrasp_core::grasp::hand::{Side, builtin};
use semgrasp_core::grasp::planner::threads as planner_threads;
use semgrasp_core::grasp::planner::{
    PlanHand, PlanObject, PlanOptions, PlanResult, Problem, Rank, plan as run_plan,
};
use semgrasp_core::grasp::superquadric::DecomposeOptions;
use semgrasp_core::semantics::annotation::{self, AnnotationFile};
use semgrasp_core::semantics::manual_plane;
use std::path::PathBuf;

/// The planner's options from keywords (`None`: the CLI's default).
#[derive(Debug, Clone, FromPyObject)]
#[pyo3(from_item_all)]
pub struct Options {
    /// `--candidates`.
    pub candidates: Option<usize>,
    /// `--max-grasps`.
    pub max_grasps: Option<usize>,
    /// `--preshapes`.
    pub preshapes: Option<Vec<String>>,
    /// `--rolls`.
    pub rolls: Option<usize>,
    /// `--standoff`.
    pub standoff: Option<f64>,
    /// `--friction`.
    pub friction: Option<f64>,
    /// `--min-epsilon`.
    pub min_epsilon: Option<f64>,
    /// `--mass`.
    pub mass: Option<f64>,
    /// `--disturbance`.
    pub disturbance: Option<f64>,
    /// `--cone-margin`.
    pub cone_margin: Option<f64>,
    /// `--min-planned`.
    pub min_planned: Option<f64>,
    /// `--rank`.
    pub rank: Option<String>,
    /// `--gravity`.
    pub gravity: Option<[f64; 3]>,
    /// `--seed`.
    pub seed: Option<u64>,
    /// `--stable-planes`.
    pub stable_planes: bool,
    /// `--bimanual` with `--middle-plane`.
    pub bimanual: Option<usize>,
}

impl Options {
    pub fn to_plan(&self) -> PyResult<PlanOptions> {
        let d = PlanOptions::default();
        let rank = match self.rank.as_deref() {
            None | Some("epsilon") => Rank::Epsilon,
            Some("disturbance") => Rank::Disturbance,
            Some(r) => {
                return Err(crate::error::msg(format!("rank must be epsilon or disturbance, not {r:?}")));
            }
        };
        if let Some(g) = self.gravity.filter(|g| g.iter().any(|v| !v.is_finite())) {
            return Err(crate::error::msg(format!("gravity needs finite numbers, not {g:?}")));
        }
        Ok(PlanOptions {
            candidates: self.candidates.unwrap_or(d.candidates),
            preshapes: self.preshapes.clone().unwrap_or_default(),
            rolls: self.rolls.unwrap_or(d.rolls),
            standoff: self.standoff.unwrap_or(d.standoff),
            max_grasps: self.max_grasps.unwrap_or(d.max_grasps),
            min_epsilon: self.min_epsilon.unwrap_or(d.min_epsilon),
            friction: self.friction,
            mass: self.mass,
            disturbance: self.disturbance,
            cone_margin: self.cone_margin.unwrap_or(d.cone_margin),
            min_planned: self.min_planned.unwrap_or(d.min_planned),
            rank,
            gravity: self.gravity.map_or(d.gravity, Into::into),
            seed: self.seed.unwrap_or(d.seed),
            stable_planes: self.stable_planes,
            bimanual: self.bimanual,
            ..d
        })
    }
}

/// The sides a `side=` keyword names, as `plan --side` (`bimanual` takes both).
fn sides(side: &str, bimanual: bool) -> PyResult<&'static [Side]> {
    match (bimanual, side) {
        (true, _) | (false, "both") => Ok(&[Side::Left, Side::Right]),
        (false, "right") => Ok(&[Side::Right]),
        (false, "left") => Ok(&[Side::Left]),
        (false, s) => Err(crate::error::msg(format!("side must be right, left or both, not {s:?}"))),
    }
}

/// The hands a family name (or hand name or path) stands for on `side`, as `plan --hand
/// --side` ([`builtin::family`]).
pub fn family(
    name: &str,
    side: &str,
    bimanual: bool,
    hand_path: &[PathBuf],
) -> PyResult<Vec<semgrasp_core::grasp::hand::Hand>> {
    builtin::family(name, sides(side, bimanual)?, &crate::hand::search(hand_path))
        .map_err(|e| crate::error::with("", &e))
}

/// Hands made ready for the planner (their collision bodies built).
pub fn prepare(hands: Vec<semgrasp_core::grasp::hand::Hand>) -> PyResult<Vec<PlanHand>> {
    hands
        .into_iter()
        .map(|h| {
            let name = h.name.clone();
            PlanHand::new(h).map_err(|e| crate::error::with(&format!("hand {name}"), &e))
        })
        .collect()
}

/// The planner's pool of `threads` workers, checked as the CLI checks `--threads`.
pub fn pool(threads: Option<usize>) -> PyResult<rayon::ThreadPool> {
    planner_threads::check("threads", threads).map_err(|e| crate::error::with("", &e))?;
    planner_threads::builder(threads, planner_threads::PLANNER_THREADS)
        .build()
        .map_err(|e| crate::error::with("starting the planner threads", &e))
}

/// The hands of a call: a `Hand`, or a family name and side.
fn hands(
    hand: &Bound<'_, PyAny>,
    side: &str,
    bimanual: bool,
    hand_path: &[PathBuf],
) -> PyResult<Vec<PlanHand>> {
    let loaded = if let Ok(h) = hand.cast::<Hand>() {
        vec![(*h.get().hand).clone()]
    } else {
        let name: String = hand
            .extract()
            .map_err(|_| crate::error::msg("hand must be a hand name, a path or a semgrasp.Hand"))?;
        family(&name, side, bimanual, hand_path)?
    };
    prepare(loaded)
}

/// Plans grasps on `object` (see `semgrasp.plan`).
#[pyfunction]
#[pyo3(signature = (object, hand, side, options, annotations=None, threads=None, hand_path=Vec::new()))]
#[expect(clippy::too_many_arguments, reason = "the Python wrapper's keywords, one for one")]
pub fn plan<'py>(
    py: Python<'py>,
    object: &Object,
    hand: &Bound<'py, PyAny>,
    side: &str,
    options: Options,
    annotations: Option<PathBuf>,
    threads: Option<usize>,
    hand_path: Vec<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let model = object.model.clone();
    let file = match &annotations {
        Some(p) => {
            let mut f = annotation::load(p).map_err(|e| crate::error::with("", &e))?;
            let pr = &model.properties;
            f.planes = manual_plane::checked_all(
                &f.planes,
                &pr.stable_planes,
                &pr.hull.vertices,
                &pr.center_of_mass,
            )
            .map_err(|e| crate::error::with(&p.display().to_string(), &e))?;
            f
        }
        None => AnnotationFile::default(),
    };
    let hands = hands(hand, side, options.bimanual.is_some(), &hand_path)?;
    let opts = options.to_plan()?;
    let pool = pool(threads)?;
    let name = object.name.clone();
    let (result, planes, decomposition_seconds) = crate::cancel::run(py, "semgrasp-py-plan", |token| {
        pool.install(|| -> PyResult<_> {
            let po = PlanObject::new(&name, &model, &DecomposeOptions::default())
                .map_err(|e| crate::error::with(&format!("preparing {name}"), &e))?;
            let po = if file.planes.is_empty() {
                po
            } else {
                let planes = manual_plane::effective(&model.properties.stable_planes, &file.planes)
                    .map_err(|e| crate::error::with("", &e))?;
                po.with_stable_planes(planes)
            };
            let problem =
                Problem { object: &po, hands: &hands, annotations: &file.primitives, options: opts.clone() };
            let r = run_plan(&problem, token, |_| {}).map_err(|e| crate::error::with("", &e))?;
            Ok((r, po.stable_planes.clone(), po.decomposition.seconds))
        })
    })??;
    let d = report(py, object, &hands, &result, &opts, pool.current_num_threads(), decomposition_seconds)?;
    let sp = PyList::empty(py);
    for (k, s) in planes.iter().enumerate() {
        let e = PyDict::new(py);
        e.set_item("normal", arrays::vector(py, s.normal.as_slice()))?;
        e.set_item("point", arrays::vector(py, s.point.coords.as_slice()))?;
        e.set_item("probability", s.probability)?;
        e.set_item("manual", manual_plane::name_at(&file.planes, model.properties.stable_planes.len(), k))?;
        sp.append(e)?;
    }
    d.set_item("stable_planes", sp)?;
    Ok(d)
}

/// The plan JSON's fields (`docs/cli.md`), arrays as NumPy arrays.
fn report<'py>(
    py: Python<'py>,
    object: &Object,
    hands: &[PlanHand],
    r: &PlanResult,
    opts: &PlanOptions,
    threads: usize,
    decomposition_seconds: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let m = &object.model;
    let d = PyDict::new(py);
    d.set_item("object", &object.name)?;
    d.set_item("source", &m.source)?;
    d.set_item("units", m.units.name())?;
    d.set_item("hands", hands.iter().map(|h| h.hand.name.clone()).collect::<Vec<_>>())?;
    d.set_item("candidates", r.candidates)?;
    d.set_item("force_closure", r.force_closure)?;
    d.set_item("seconds", r.seconds)?;
    d.set_item("threads", threads)?;
    d.set_item("torque_radius", r.torque_radius)?;
    d.set_item("friction", arrays::vector(py, &r.friction))?;
    d.set_item("mass", opts.mass.unwrap_or(m.properties.mass))?;
    d.set_item("gravity", arrays::vector(py, opts.gravity.as_slice()))?;
    d.set_item("seed", opts.seed)?;
    d.set_item("cancelled", r.cancelled)?;
    let s = PyDict::new(py);
    s.set_item("per_candidate_ms", r.stats.per_candidate_ms)?;
    s.set_item("toc_queries", r.stats.toc_queries)?;
    s.set_item("ca_iterations_mean", r.stats.ca_iterations_mean)?;
    s.set_item("rejections", r.stats.rejections.clone())?;
    s.set_item("first_grasp_seconds", r.stats.first_grasp_seconds)?;
    s.set_item("grasp_300_seconds", r.stats.grasp_300_seconds)?;
    s.set_item("superquadrics", r.stats.superquadrics)?;
    s.set_item("decomposition_seconds", decomposition_seconds)?;
    let per = PyList::empty(py);
    for p in &r.stats.per_rest {
        let e = PyDict::new(py);
        e.set_item("plane", p.plane)?;
        e.set_item("roll_deg", p.roll.to_degrees())?;
        e.set_item("candidates", p.candidates)?;
        e.set_item("force_closure", p.force_closure)?;
        e.set_item("kept", p.kept)?;
        e.set_item("rejections", p.rejections.clone())?;
        per.append(e)?;
    }
    s.set_item("per_plane", per)?;
    d.set_item("stats", s)?;
    let grasps = PyList::empty(py);
    for g in &r.grasps {
        let hand = &hands[g.hand].hand;
        let e = PyDict::new(py);
        e.set_item("hand", &hand.name)?;
        e.set_item("side", g.side.name())?;
        e.set_item("half", g.half.map(|h| h.name()))?;
        e.set_item("preshape", &g.preshape)?;
        e.set_item("palm_pose", arrays::pose(py, &g.palm_pose)?)?;
        e.set_item("start_palm_pose", arrays::pose(py, &g.start_pose)?)?;
        e.set_item("start_dofs", arrays::vector(py, &g.start_dofs))?;
        e.set_item("approach", arrays::vector(py, g.approach.as_slice()))?;
        e.set_item("dofs", arrays::vector(py, &g.dofs))?;
        let points: Vec<[f64; 3]> = g.contacts.iter().map(|c| c.point.coords.into()).collect();
        let normals: Vec<[f64; 3]> = g.contacts.iter().map(|c| c.normal.into()).collect();
        e.set_item("contact_points", arrays::rows(py, &points)?)?;
        e.set_item("contact_normals", arrays::rows(py, &normals)?)?;
        e.set_item(
            "contact_links",
            g.contacts.iter().map(|c| hand.links[c.link].name.clone()).collect::<Vec<_>>(),
        )?;
        e.set_item("epsilon", g.epsilon)?;
        e.set_item("epsilon_upper", g.epsilon_upper)?;
        e.set_item("volume", g.volume)?;
        e.set_item("gravity", arrays::vector(py, g.gravity.as_slice()))?;
        e.set_item("forces", arrays::rows(py, &g.forces)?)?;
        e.set_item("resisted_force", g.resisted_force)?;
        e.set_item("resisted_torque", g.resisted_torque)?;
        e.set_item("planned_disturbance", g.planned_disturbance)?;
        e.set_item("torques", arrays::vector(py, &g.torques))?;
        e.set_item("theta_ref", arrays::vector(py, &g.theta_ref))?;
        e.set_item("stable_planes", g.stable_planes.clone())?;
        e.set_item("regrasp_pairs", g.regrasp_pairs.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>())?;
        e.set_item("bimanual_pairs", g.bimanual_pairs.clone())?;
        e.set_item("rest", g.rest.map(|(plane, roll)| (plane, roll.to_degrees())))?;
        grasps.append(e)?;
    }
    d.set_item("grasps", grasps)?;
    Ok(d)
}
