//! Value checks of a parsed case file: every number finite and in its physical range, every
//! name one of the allowed ones, every vector of the case's dimension. All problems are
//! collected (not only the first), each naming its key path and what is allowed.

use super::model::{
    BodyMotion, BodySpec, Case, ContactSpec, FluidMaterial, FreeSurfaceDetection, ProbeQuantity,
    ProbeSpec, RegionKind, RegionSpec, ShapeSpec, SolverSettings,
};
use super::parse::closest;
use super::schema::{AngularVelocity, CaseFile, Shape};
use crate::fluid::rheology::{Regularisation, Rheology, ViscosityModel};
use crate::fluid::{
    BandCompletion, Shifting, ShiftingForm, ViscousForm, ViscousSolve, ViscousStencil,
};
use crate::kernel::KernelKind;
use crate::linalg::{KrylovOptions, Preconditioner};
use crate::operators::{GradientModel, LaplacianModel};
use std::path::Path;

/// One thing wrong with a case: its key path and what would be accepted.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// The key path, e.g. `regions[1].shape.radius`.
    pub key: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.key, self.message)
    }
}

/// Region kinds reserved for later solvers.
const RESERVED_KINDS: [&str; 1] = ["rigid"];

/// Material models of solids (`materials.NAME.model`).
const SOLID_MODELS: [&str; 3] = ["neo_hookean", "mohr_coulomb", "j2"];

/// Fluid constitutive laws (`materials.NAME.rheology`).
pub const RHEOLOGIES: [&str; 5] = [
    "newtonian",
    "bingham",
    "herschel_bulkley",
    "mohr_coulomb",
    "mu_i",
];

/// Regularisations of a yield stress (`materials.NAME.regularisation`).
pub const REGULARISATIONS: [&str; 2] = ["papanastasiou", "bi_viscous"];

/// The Papanastasiou exponent m (s) of a fluid material that gives none: the rest viscosity
/// is then μ_p + τ_y × 1000 s, the plug creeping at a rate ≈ τ/(τ_y × 1000 s).
pub const DEFAULT_PAPANASTASIOU_EXPONENT: f64 = 1000.0;

/// The case-file name of a viscous solve.
pub fn viscous_solve_name(v: ViscousSolve) -> &'static str {
    match v {
        ViscousSolve::Explicit => "explicit",
        ViscousSolve::Implicit => "implicit",
    }
}

/// The case-file name of a shifting form.
pub fn shifting_form_name(f: ShiftingForm) -> &'static str {
    match f {
        ShiftingForm::PerStep => "per_step",
        ShiftingForm::Velocity => "velocity",
    }
}

/// The case-file name of a viscous form.
pub fn viscous_form_name(v: ViscousForm) -> &'static str {
    match v {
        ViscousForm::Laplacian => "laplacian",
        ViscousForm::FullStress => "full_stress",
    }
}

/// The case-file name of a surface-band completion.
pub fn band_completion_name(b: BandCompletion) -> &'static str {
    match b {
        BandCompletion::Hydrostatic => "hydrostatic",
        BandCompletion::LastGradient => "last_gradient",
    }
}

/// The case-file name of a viscous stencil.
pub fn viscous_stencil_name(v: ViscousStencil) -> &'static str {
    match v {
        ViscousStencil::Operator => "operator",
        ViscousStencil::Projected => "projected",
    }
}

/// Collects problems while reading values.
struct Checker {
    problems: Vec<Problem>,
}

impl Checker {
    fn push(&mut self, key: impl Into<String>, message: impl Into<String>) {
        self.problems.push(Problem {
            key: key.into(),
            message: message.into(),
        });
    }

    /// A float that must be finite and satisfy `ok`; `allowed` says what is accepted.
    fn number(&mut self, key: &str, v: f64, ok: bool, allowed: &str) -> f64 {
        if !(v.is_finite() && ok) {
            self.push(key, format!("{v} is not allowed: expected {allowed}"));
        }
        v
    }

    /// A vector of `dim` finite components.
    fn vector(&mut self, key: &str, v: &[f64], dim: usize, unit: &str) -> Vec<f64> {
        if v.len() != dim {
            self.push(
                key,
                format!(
                    "has {} components; dimension = {dim} needs {dim} ({unit})",
                    v.len()
                ),
            );
            return vec![0.0; dim];
        }
        if let Some(x) = v.iter().find(|x| !x.is_finite()) {
            self.push(
                key,
                format!("component {x} is not allowed: expected finite values ({unit})"),
            );
        }
        v.to_vec()
    }

    /// A name from `allowed`, with the closest one suggested.
    fn name<T: Copy>(
        &mut self,
        key: &str,
        given: &str,
        options: &[T],
        name: fn(T) -> &'static str,
    ) -> Option<T> {
        if let Some(o) = options.iter().copied().find(|&o| name(o) == given) {
            return Some(o);
        }
        let allowed: Vec<&str> = options.iter().map(|&o| name(o)).collect();
        let hint = closest(given, &allowed)
            .map(|c| format!("did you mean `{c}`? "))
            .unwrap_or_default();
        self.push(
            key,
            format!(
                "`{given}` is not allowed: {hint}expected one of {}",
                allowed.join(", ")
            ),
        );
        None
    }
}

fn axis_name(k: usize) -> &'static str {
    ["x", "y", "z"][k.min(2)]
}

/// Checks every value of `raw` (read from `file`) and returns the validated case, or every
/// problem found.
pub fn validate_case(raw: &CaseFile, file: &Path) -> Result<Case, Vec<Problem>> {
    let mut c = Checker {
        problems: Vec::new(),
    };
    let s = &raw.simulation;
    let dim = match s.dimension {
        2 | 3 => s.dimension as usize,
        d => {
            c.push(
                "simulation.dimension",
                format!("{d} is not allowed: expected 2 or 3"),
            );
            2
        }
    };
    let name = s.name.clone().unwrap_or_else(|| {
        file.file_stem()
            .map_or("case".into(), |n| n.to_string_lossy().into_owned())
    });
    if name.is_empty() || name.contains(['/', '\\']) {
        c.push(
            "simulation.name",
            format!("`{name}` is not allowed: expected a non-empty name without / or \\"),
        );
    }
    let spacing = c.number(
        "simulation.spacing",
        s.spacing,
        s.spacing > 0.0,
        "a positive length (m)",
    );
    let smoothing_ratio = c.number(
        "simulation.smoothing_ratio",
        s.smoothing_ratio.unwrap_or(1.5),
        (1.0..=3.0).contains(&s.smoothing_ratio.unwrap_or(1.5)),
        "h/Δx in [1, 3]",
    );
    let kernel = c
        .name(
            "simulation.kernel",
            s.kernel.as_deref().unwrap_or("wendland_c2"),
            &KernelKind::ALL,
            KernelKind::name,
        )
        .unwrap_or(KernelKind::WendlandC2);
    let end_time = c.number(
        "simulation.end_time",
        s.end_time,
        s.end_time > 0.0,
        "a positive time (s)",
    );
    let gravity = match &s.gravity {
        Some(g) => c.vector("simulation.gravity", g, dim, "m/s²"),
        None => vec![0.0; dim],
    };
    let cfl = s.cfl.unwrap_or(0.2);
    let cfl = c.number(
        "simulation.cfl",
        cfl,
        cfl > 0.0 && cfl <= 1.0,
        "a number in (0, 1]",
    );
    let max_dt = s
        .max_dt
        .map(|v| c.number("simulation.max_dt", v, v > 0.0, "a positive time (s)"));
    let output_interval = s.output_interval.unwrap_or(end_time / 20.0);
    let output_interval = c.number(
        "simulation.output_interval",
        output_interval,
        output_interval > 0.0,
        "a positive time (s)",
    );
    let output_dir = s
        .output_dir
        .clone()
        .unwrap_or_else(|| format!("out/{name}"))
        .into();
    let checkpoint_steps = match s.checkpoint_steps {
        None | Some(0) => None,
        Some(n) if n > 0 => Some(n as u64),
        Some(n) => {
            c.push(
                "simulation.checkpoint_steps",
                format!("{n} is not allowed: expected a step count ≥ 0 (0: by wall time only)"),
            );
            None
        }
    };
    let cs = s.checkpoint_seconds.unwrap_or(600.0);
    let checkpoint_seconds = c.number(
        "simulation.checkpoint_seconds",
        cs,
        cs > 0.0,
        "a positive wall-clock time (s)",
    );
    let lattice_origin = match &s.lattice_origin {
        Some(o) => c.vector("simulation.lattice_origin", o, dim, "m"),
        None => vec![0.0; dim],
    };

    // [domain]
    let d = &raw.domain;
    let domain = match (&d.lower, &d.upper) {
        (Some(l), Some(u)) => {
            let l = c.vector("domain.lower", l, dim, "m");
            let u = c.vector("domain.upper", u, dim, "m");
            if l.iter().zip(&u).any(|(a, b)| a >= b) {
                c.push(
                    "domain.upper",
                    "must exceed domain.lower on every axis".to_string(),
                );
            }
            Some((l, u))
        }
        (None, None) => None,
        (Some(_), None) => {
            c.push(
                "domain.upper",
                "missing: give both domain.lower and domain.upper",
            );
            None
        }
        (None, Some(_)) => {
            c.push(
                "domain.lower",
                "missing: give both domain.lower and domain.upper",
            );
            None
        }
    };
    let mut periodic = Vec::new();
    for (i, a) in d.periodic.iter().flatten().enumerate() {
        let key = format!("domain.periodic[{i}]");
        match (0..dim).find(|&k| axis_name(k) == a) {
            Some(k) => {
                if domain.is_none() {
                    c.push(key, "a periodic axis needs domain.lower and domain.upper");
                } else {
                    periodic.push(k);
                }
            }
            None => c.push(
                key,
                format!(
                    "`{a}` is not allowed: expected an axis name of dimension {dim} ({})",
                    (0..dim).map(axis_name).collect::<Vec<_>>().join(", ")
                ),
            ),
        }
    }

    // [solver]
    let sv = &raw.solver;
    let method = sv.method.as_deref().unwrap_or("isph");
    if method != "isph" {
        c.push(
            "solver.method",
            format!("`{method}` is not allowed: expected isph (the only method so far)"),
        );
    }
    let laplacian = c
        .name(
            "solver.laplacian",
            sv.laplacian.as_deref().unwrap_or("2nd"),
            &LaplacianModel::ALL,
            LaplacianModel::name,
        )
        .unwrap_or(LaplacianModel::SecondOrder);
    let gradient = c
        .name(
            "solver.gradient",
            sv.gradient.as_deref().unwrap_or("corrected"),
            &GradientModel::ALL,
            GradientModel::name,
        )
        .unwrap_or(GradientModel::Corrected);
    let alpha = sv.alpha.unwrap_or(0.01);
    let alpha = c.number("solver.alpha", alpha, alpha >= 0.0, "a relaxation ≥ 0");
    let coefficient = sv.shifting.unwrap_or(0.2);
    let coefficient = c.number(
        "solver.shifting",
        coefficient,
        coefficient >= 0.0,
        "a coefficient ≥ 0 (0: no shifting)",
    );
    let cap = sv.shifting_cap.unwrap_or(0.2);
    let cap = c.number(
        "solver.shifting_cap",
        cap,
        cap > 0.0,
        "a positive fraction of h",
    );
    let shifting_form = c
        .name(
            "solver.shifting_form",
            sv.shifting_form.as_deref().unwrap_or("per_step"),
            &[ShiftingForm::PerStep, ShiftingForm::Velocity],
            shifting_form_name,
        )
        .unwrap_or_default();
    let tolerance = sv.tolerance.unwrap_or(1e-8);
    let tolerance = c.number(
        "solver.tolerance",
        tolerance,
        tolerance > 0.0 && tolerance < 1.0,
        "a relative residual in (0, 1)",
    );
    let max_iterations = match sv.max_iterations.unwrap_or(2000) {
        n if n >= 1 => n as usize,
        n => {
            c.push(
                "solver.max_iterations",
                format!("{n} is not allowed: expected at least 1"),
            );
            1
        }
    };
    const PRECONDITIONERS: [Preconditioner; 2] = [Preconditioner::Amg, Preconditioner::Jacobi];
    let preconditioner = c
        .name(
            "solver.preconditioner",
            sv.preconditioner.as_deref().unwrap_or("amg"),
            &PRECONDITIONERS,
            |p| match p {
                Preconditioner::Amg => "amg",
                Preconditioner::Jacobi => "jacobi",
            },
        )
        .unwrap_or(Preconditioner::Amg);
    let fst = sv.free_surface_threshold.unwrap_or(0.95);
    let free_surface_threshold = c.number(
        "solver.free_surface_threshold",
        fst,
        fst > 0.0 && fst < 1.0,
        "a kernel-sum fraction in (0, 1)",
    );
    let free_surface = c
        .name(
            "solver.free_surface",
            sv.free_surface.as_deref().unwrap_or("auto"),
            &FreeSurfaceDetection::ALL,
            FreeSurfaceDetection::name,
        )
        .unwrap_or(FreeSurfaceDetection::Auto);
    let dim_f = if dim == 3 { 3.0 } else { 2.0 };
    let fsd = sv
        .free_surface_divergence
        .unwrap_or(if dim == 3 { 2.4 } else { 1.5 });
    let free_surface_divergence = c.number(
        "solver.free_surface_divergence",
        fsd,
        fsd > 0.0 && fsd < dim_f,
        "a divergence of position in (0, dimension)",
    );
    let viscous_solve = sv.viscous_solve.as_deref().and_then(|v| {
        c.name(
            "solver.viscous_solve",
            v,
            &[ViscousSolve::Explicit, ViscousSolve::Implicit],
            viscous_solve_name,
        )
    });
    let viscous_form = c
        .name(
            "solver.viscous_form",
            sv.viscous_form.as_deref().unwrap_or("laplacian"),
            &[ViscousForm::Laplacian, ViscousForm::FullStress],
            viscous_form_name,
        )
        .unwrap_or(ViscousForm::Laplacian);
    let viscous_stencil = c
        .name(
            "solver.viscous_stencil",
            sv.viscous_stencil.as_deref().unwrap_or("operator"),
            &[ViscousStencil::Operator, ViscousStencil::Projected],
            viscous_stencil_name,
        )
        .unwrap_or(ViscousStencil::Operator);
    let band_completion = c
        .name(
            "solver.band_completion",
            sv.band_completion.as_deref().unwrap_or("hydrostatic"),
            &[BandCompletion::Hydrostatic, BandCompletion::LastGradient],
            band_completion_name,
        )
        .unwrap_or(BandCompletion::Hydrostatic);
    let collision = sv.collision.unwrap_or(0.0);
    let collision = c.number(
        "solver.collision",
        collision,
        (0.0..1.0).contains(&collision),
        "a fraction of the particle spacing in [0, 1) (0: no collisions)",
    );
    let restitution = sv.collision_restitution.unwrap_or(0.2);
    let restitution = c.number(
        "solver.collision_restitution",
        restitution,
        (0.0..=1.0).contains(&restitution),
        "a coefficient of restitution in [0, 1]",
    );
    let mut solver = SolverSettings {
        laplacian,
        gradient,
        alpha,
        shifting: (coefficient > 0.0).then_some(Shifting {
            coefficient,
            cap,
            form: shifting_form,
            ..Shifting::default()
        }),
        krylov: KrylovOptions {
            preconditioner,
            relative_tolerance: tolerance,
            max_iterations,
            ..KrylovOptions::default()
        },
        free_surface_threshold,
        free_surface,
        free_surface_divergence,
        // Set once the fluid materials are known (the default depends on them).
        viscous_solve: ViscousSolve::Explicit,
        viscous_form,
        viscous_stencil,
        // Set once the fluid materials are known (the default depends on them).
        predictor_pressure: false,
        free_surface_scan: sv.free_surface_scan.unwrap_or(false),
        band_completion,
        fluid_collision: (collision > 0.0).then_some(crate::fluid::FluidCollision {
            distance: collision,
            restitution,
        }),
    };

    // [materials]
    let mut materials = std::collections::BTreeMap::new();
    let mut solid_materials = std::collections::BTreeMap::new();
    // Every material with a solid model, valid or not (an invalid one has its own problem).
    let mut solid_model_names: Vec<String> = Vec::new();
    for (mname, m) in &raw.materials {
        let key = format!("materials.{mname}");
        if let Some(model) = m.model.as_deref().filter(|m| SOLID_MODELS.contains(m)) {
            solid_model_names.push(mname.clone());
            if let Some(sm) = solid_material(&mut c, m, model, &key, dim) {
                solid_materials.insert(mname.clone(), sm);
            }
            continue;
        }
        let rheology_keys = rheology_keys_given(m);
        let solid_keys: Vec<&str> = solid_keys_given(m)
            .into_iter()
            .filter(|k| !rheology_keys.contains(k))
            .collect();
        if let Some(k) = solid_keys.first() {
            c.push(
                format!("{key}.{k}"),
                format!(
                    "is a key of solid materials: expected model = one of {} with it (this material is a fluid)",
                    SOLID_MODELS.join(", ")
                ),
            );
        }
        match m.model.as_deref().unwrap_or("newtonian") {
            "newtonian" => {}
            other => c.push(
                format!("{key}.model"),
                format!(
                    "`{other}` is not allowed: expected newtonian (a fluid; its law is the `rheology` key: {}) or a solid model ({})",
                    RHEOLOGIES.join(", "),
                    SOLID_MODELS.join(", ")
                ),
            ),
        }
        let material = fluid_material(&mut c, m, &key);
        materials.insert(mname.clone(), material);
    }
    if materials.is_empty() {
        materials.insert("water".to_string(), FluidMaterial::WATER);
    }

    // [[regions]]
    let mut regions = Vec::new();
    let mut solids = Vec::new();
    // The fluid materials in order of first use by a fluid region: a particle's `material`.
    let mut fluid_materials: Vec<(String, FluidMaterial)> = Vec::new();
    let solid_case = raw.regions.iter().any(|r| r.kind == "solid");
    if raw.regions.is_empty() {
        c.push(
            "regions",
            "no regions: expected at least one [[regions]] of kind fluid",
        );
    }
    for (i, r) in raw.regions.iter().enumerate() {
        let key = format!("regions[{i}]");
        let rname = r.name.clone().unwrap_or_else(|| format!("region {i}"));
        if r.kind == "solid" {
            let invalid_material = match &r.material {
                Some(m) => solid_model_names.contains(m) && !solid_materials.contains_key(m),
                None => solid_model_names.len() == 1 && solid_materials.is_empty(),
            };
            if let Some(sr) = solid_region(
                &mut c,
                r,
                &key,
                rname,
                &solid_materials,
                invalid_material,
                dim,
            ) {
                solids.push(sr);
            }
            continue;
        }
        // Fluid and walls beside solids: only with a phase change, which steps them one
        // after the other (the solids first, then the fluid with the failed soil).
        let staged = raw.phase_change.is_some() && ["fluid", "wall"].contains(&r.kind.as_str());
        if solid_case
            && !staged
            && ["fluid", "wall", "inflow", "outflow"].contains(&r.kind.as_str())
        {
            c.push(
                format!("{key}.kind"),
                format!(
                    "`{}` in a case with solid regions is not supported: expected only solid regions (load them with [[platens]]), or fluid and wall regions with a [phase_change] table",
                    r.kind
                ),
            );
            continue;
        }
        if r.clamp.is_some() {
            c.push(
                format!("{key}.clamp"),
                "is a key of solid regions: expected kind = \"solid\" with it",
            );
        }
        let kind = match r.kind.as_str() {
            "fluid" => Some(RegionKind::Fluid),
            "wall" => Some(RegionKind::Wall),
            "inflow" => Some(RegionKind::Inflow),
            "outflow" => Some(RegionKind::Outflow),
            k if RESERVED_KINDS.contains(&k) => {
                c.push(
                    format!("{key}.kind"),
                    format!(
                        "`{k}` regions are not supported yet: expected fluid, wall, solid, inflow or outflow{}",
                        if k == "rigid" {
                            " (rigid bodies are [[bodies]] entries, not regions)"
                        } else {
                            ""
                        }
                    ),
                );
                None
            }
            k => {
                let all = ["fluid", "wall", "rigid", "solid", "inflow", "outflow"];
                let hint = closest(k, &all)
                    .map(|s| format!("did you mean `{s}`? "))
                    .unwrap_or_default();
                c.push(
                    format!("{key}.kind"),
                    format!(
                        "`{k}` is not allowed: {hint}expected fluid, wall, solid, inflow or outflow"
                    ),
                );
                None
            }
        };
        let mat = match &r.material {
            Some(m) => match materials.get(m) {
                Some(v) => Some((m.clone(), *v)),
                None => {
                    let names: Vec<&String> = materials.keys().collect();
                    let hint = closest(m, &names)
                        .map(|s| format!("did you mean `{s}`? "))
                        .unwrap_or_default();
                    c.push(
                        format!("{key}.material"),
                        format!(
                            "`{m}` is not a material of this case: {hint}expected one of {}",
                            materials.keys().cloned().collect::<Vec<_>>().join(", ")
                        ),
                    );
                    None
                }
            },
            None if materials.len() == 1 => materials.iter().next().map(|(k, v)| (k.clone(), *v)),
            None => {
                if kind.is_some_and(RegionKind::is_fluid) {
                    c.push(
                        format!("{key}.material"),
                        format!(
                            "missing: this case has several materials, so a{} region must name one",
                            if kind == Some(RegionKind::Fluid) {
                                " fluid"
                            } else {
                                "n inflow or outflow"
                            }
                        ),
                    );
                }
                None
            }
        };
        let mut material_index = 0u16;
        if let (Some(true), Some((mname, m))) = (kind.map(RegionKind::is_fluid), &mat) {
            match fluid_materials.iter().position(|(n, _)| n == mname) {
                Some(k) => material_index = k as u16,
                None => {
                    if fluid_materials.len() >= usize::from(u16::MAX) {
                        c.push(
                            format!("{key}.material"),
                            "one fluid material too many: expected fewer than 65535",
                        );
                    } else {
                        material_index = fluid_materials.len() as u16;
                        fluid_materials.push((mname.clone(), *m));
                    }
                }
            }
        }
        let shape = shape_spec(&mut c, &r.shape, &format!("{key}.shape"), dim);
        let velocity = match &r.velocity {
            Some(v) => c.vector(&format!("{key}.velocity"), v, dim, "m/s"),
            None => vec![0.0; dim],
        };
        if let (Some(kind), Some(shape)) = (kind, shape) {
            regions.push(RegionSpec {
                name: rname,
                key,
                kind,
                material: material_index,
                shape,
                velocity,
            });
        }
    }
    if !raw.regions.is_empty() && !solid_case && !raw.regions.iter().any(|r| r.kind == "fluid") {
        c.push("regions", "no region of kind fluid: expected at least one");
    }
    let (open, open_problems) = super::open::open_spec(
        &raw.regions,
        &regions,
        &super::open::Geometry {
            dim,
            spacing,
            support: kernel.support_factor() * smoothing_ratio * spacing,
            origin: &lattice_origin,
            periodic: &periodic,
            bodies: !raw.bodies.is_empty(),
        },
    );
    c.problems.extend(open_problems);
    let phase_change = phase_change_spec(
        &mut c,
        raw,
        &materials,
        &solid_materials,
        &mut fluid_materials,
        &solids,
        end_time,
    );
    if solid_case && phase_change.is_none() && !raw.probes.is_empty() {
        c.push(
            "probes[0]",
            "probes sample a fluid: not supported in a case with solid regions yet (platen reactions are in series.csv)",
        );
    }
    if !solid_case && !raw.platens.is_empty() {
        c.push(
            "platens[0]",
            "platens load solids: expected a region of kind solid",
        );
    }
    if !solid_case && raw.solid.is_some() {
        c.push(
            "solid",
            "holds the numerics of solids: expected a region of kind solid",
        );
    }
    let non_newtonian = fluid_materials.iter().any(|(_, m)| m.rheology.is_some());
    let frictional = fluid_materials
        .iter()
        .any(|(_, m)| m.rheology.is_some_and(|r| r.depends_on_pressure()));
    solver.predictor_pressure = sv.predictor_pressure.unwrap_or(frictional);
    solver.viscous_solve = viscous_solve.unwrap_or(if non_newtonian {
        ViscousSolve::Implicit
    } else {
        ViscousSolve::Explicit
    });
    let platens = platen_specs(&mut c, &raw.platens, dim, spacing);
    let solid_numerics = solid_numerics(&mut c, raw.solid.as_ref());
    let (bodies, contact) = body_specs(&mut c, raw, dim, solid_case);

    // [[probes]]
    let mut probes = Vec::new();
    for (i, p) in raw.probes.iter().enumerate() {
        let key = format!("probes[{i}]");
        let point = c.vector(&format!("{key}.point"), &p.point, dim, "m");
        const QUANTITIES: [ProbeQuantity; 2] = [ProbeQuantity::Pressure, ProbeQuantity::Velocity];
        let quantity = c.name(
            &format!("{key}.quantity"),
            &p.quantity,
            &QUANTITIES,
            |q| match q {
                ProbeQuantity::Pressure => "pressure",
                ProbeQuantity::Velocity => "velocity",
            },
        );
        if p.name.is_empty() || p.name.contains([',', '"', '\n']) {
            c.push(
                format!("{key}.name"),
                "expected a non-empty name without commas or quotes (it heads a CSV column)",
            );
        }
        if let Some(q) = quantity
            && raw.probes[..i]
                .iter()
                .any(|o| o.name == p.name && o.quantity == p.quantity)
        {
            c.push(
                format!("{key}.name"),
                format!(
                    "`{}` is already a {q:?} probe: expected names that give distinct series.csv columns",
                    p.name
                ),
            );
        }
        if let Some(quantity) = quantity {
            probes.push(ProbeSpec {
                name: p.name.clone(),
                point,
                quantity,
            });
        }
    }

    if !c.problems.is_empty() {
        return Err(c.problems);
    }
    Ok(Case {
        file: file.to_path_buf(),
        name,
        dimension: dim,
        spacing,
        kernel,
        smoothing_ratio,
        end_time,
        gravity,
        cfl,
        max_dt,
        output_interval,
        output_dir,
        checkpoint_steps,
        checkpoint_seconds,
        lattice_origin,
        domain,
        periodic,
        solver,
        fluid: fluid_materials
            .first()
            .map_or(FluidMaterial::WATER, |f| f.1),
        fluid_materials,
        regions,
        probes,
        solids,
        platens,
        solid_numerics,
        bodies,
        contact,
        open,
        phase_change,
    })
}

/// Checks `[phase_change]`: it needs solid regions and fluid regions beside them (or none); its
/// material is a fluid material of the case of the density of the solids' materials (a
/// particle keeps its mass and volume), appended to the fluid materials if no region uses it;
/// thresholds positive; the solid stage no longer than the run.
fn phase_change_spec(
    c: &mut Checker,
    raw: &super::schema::CaseFile,
    materials: &std::collections::BTreeMap<String, FluidMaterial>,
    solid_materials: &std::collections::BTreeMap<String, crate::solid::SolidMaterial>,
    fluid_materials: &mut Vec<(String, FluidMaterial)>,
    solids: &[super::model::SolidRegionSpec],
    end_time: f64,
) -> Option<super::model::PhaseChangeSpec> {
    let t = raw.phase_change.as_ref()?;
    if !raw.regions.iter().any(|r| r.kind == "solid") {
        c.push(
            "phase_change",
            "turns failed solid particles into fluid: expected a region of kind solid",
        );
        return None;
    }
    let material = match materials.get(&t.material) {
        Some(m) => Some(*m),
        None => {
            let names: Vec<&String> = materials.keys().collect();
            let hint = closest(&t.material, &names)
                .map(|s| format!("did you mean `{s}`? "))
                .unwrap_or_default();
            let why = if solid_materials.contains_key(&t.material) {
                "is a solid material"
            } else {
                "is not a material of this case"
            };
            c.push(
                "phase_change.material",
                format!(
                    "`{}` {why}: {hint}expected a fluid material ({})",
                    t.material,
                    names
                        .iter()
                        .map(|s| s.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            );
            None
        }
    };
    if let Some(m) = &material {
        for s in solids {
            let rho = s.material.elastic().density;
            if (rho - m.density).abs() > 1e-12 * rho {
                c.push(
                    "phase_change.material",
                    format!(
                        "`{}` has density {} kg/m³ but region `{}` is of {} kg/m³: expected the solid's density (a particle keeps its mass and its volume when it changes phase)",
                        t.material, m.density, s.name, rho
                    ),
                );
            }
        }
    }
    let plastic_strain = t.plastic_strain.unwrap_or(0.01);
    c.number(
        "phase_change.plastic_strain",
        plastic_strain,
        plastic_strain > 0.0,
        "an equivalent plastic strain > 0",
    );
    if let Some(f) = t.speed_fraction {
        c.number(
            "phase_change.speed_fraction",
            f,
            f > 0.0 && f <= 1.0,
            "a fraction of the fastest speed in (0, 1]",
        );
    }
    if let Some(d) = t.displacement {
        c.number(
            "phase_change.displacement",
            d,
            d > 0.0,
            "a distance > 0 (m)",
        );
    }
    let time = t.time.unwrap_or(end_time);
    c.number(
        "phase_change.time",
        time,
        time > 0.0 && time <= end_time,
        &format!("a time in (0, simulation.end_time = {end_time}] (s)"),
    );
    let coupled = match t.remaining.as_deref() {
        None | Some("wall") => false,
        Some("solid") => true,
        Some(other) => {
            c.push(
                "phase_change.remaining",
                format!("`{other}`: expected `wall` (the particles that have not failed become a wall at rest) or `solid` (they stay a solid coupled with the fluid)"),
            );
            false
        }
    };
    let m = material?;
    let index = match fluid_materials.iter().position(|(n, _)| *n == t.material) {
        Some(k) => k,
        None => {
            fluid_materials.push((t.material.clone(), m));
            fluid_materials.len() - 1
        }
    };
    Some(super::model::PhaseChangeSpec {
        material: u16::try_from(index).ok()?,
        measure: crate::solid::phase_change::FailureMeasureSpec {
            plastic_strain,
            speed_fraction: t.speed_fraction,
        },
        displacement: t.displacement,
        time,
        coupled,
    })
}

/// Checks `[[bodies]]` and `[contact]`: unique CSV-safe names, a body shape (box, circle or
/// sphere, polygon, l_shape), a positive density, a known motion (a fixed body has no initial
/// velocity), vectors of the case's dimension, contact laws in range naming known materials;
/// bodies only in a fluid case without periodic axes.
fn body_specs(
    c: &mut Checker,
    raw: &CaseFile,
    dim: usize,
    solid_case: bool,
) -> (Vec<BodySpec>, ContactSpec) {
    use super::model::{DEFAULT_BODY_MATERIAL, WALL_CONTACT_MATERIAL};
    use crate::rigid::{ContactLaw, ContactTable};
    let mut contact = ContactSpec::default();
    if raw.bodies.is_empty() {
        if raw.contact.is_some() {
            c.push(
                "contact",
                "holds the contact laws of rigid bodies: expected [[bodies]] with it",
            );
        }
        return (Vec::new(), contact);
    }
    if solid_case {
        c.push(
            "bodies[0]",
            "rigid bodies in a case with solid regions are not supported: expected a case of fluid and wall regions (bodies are coupled with the ISPH fluid only)",
        );
    }
    if let Some(p) = raw.domain.periodic.as_ref().filter(|p| !p.is_empty()) {
        c.push(
            "bodies[0]",
            format!(
                "rigid bodies in a case with periodic axes ({}) are not supported: expected no domain.periodic with [[bodies]]",
                p.join(", ")
            ),
        );
    }
    let mut bodies = Vec::new();
    for (i, b) in raw.bodies.iter().enumerate() {
        let key = format!("bodies[{i}]");
        let name = b.name.clone().unwrap_or_else(|| format!("body {i}"));
        if name.is_empty() || name.contains([',', '"', '\n']) {
            c.push(
                format!("{key}.name"),
                "expected a non-empty name without commas or quotes (it is a bodies.csv value)",
            );
        }
        if raw.bodies[..i]
            .iter()
            .enumerate()
            .any(|(k, o)| o.name.clone().unwrap_or_else(|| format!("body {k}")) == name)
        {
            c.push(
                format!("{key}.name"),
                format!("`{name}` names an earlier body: expected unique names"),
            );
        }
        let shape = body_shape(c, &b.shape, &format!("{key}.shape"), dim);
        let density = c.number(
            &format!("{key}.density"),
            b.density,
            b.density > 0.0,
            "a positive density (kg/m³)",
        );
        let motion = c
            .name(
                &format!("{key}.motion"),
                b.motion.as_deref().unwrap_or("free"),
                &BodyMotion::ALL,
                BodyMotion::name,
            )
            .unwrap_or(BodyMotion::Free);
        let velocity = match &b.velocity {
            Some(v) => c.vector(&format!("{key}.velocity"), v, dim, "m/s"),
            None => vec![0.0; dim],
        };
        let akey = format!("{key}.angular_velocity");
        let angular_velocity = match (&b.angular_velocity, dim) {
            (None, _) => [0.0; 3],
            (Some(AngularVelocity::Scalar(w)), 2) => [
                0.0,
                0.0,
                c.number(&akey, *w, true, "a finite angular velocity about z (rad/s)"),
            ],
            (Some(AngularVelocity::Vector(v)), 2) if v.len() == 1 => [
                0.0,
                0.0,
                c.number(
                    &akey,
                    v[0],
                    true,
                    "a finite angular velocity about z (rad/s)",
                ),
            ],
            (Some(AngularVelocity::Vector(v)), 3) => {
                let w = c.vector(&akey, v, 3, "rad/s");
                [w[0], w[1], w[2]]
            }
            (Some(_), 2) => {
                c.push(
                    &akey,
                    "expected one number in 2D: the angular velocity about z (rad/s)",
                );
                [0.0; 3]
            }
            (Some(_), _) => {
                c.push(&akey, "expected three components in 3D (rad/s)");
                [0.0; 3]
            }
        };
        if motion == BodyMotion::Fixed
            && (velocity.iter().any(|v| *v != 0.0) || angular_velocity.iter().any(|v| *v != 0.0))
        {
            c.push(
                if b.velocity.is_some() { format!("{key}.velocity") } else { akey.clone() },
                "a fixed body does not move: expected no (or zero) velocity and angular_velocity with motion = \"fixed\"",
            );
        }
        let mname = b.material.as_deref().unwrap_or(DEFAULT_BODY_MATERIAL);
        if mname.is_empty() {
            c.push(
                format!("{key}.material"),
                "expected a non-empty contact material name",
            );
        }
        let material = match contact.materials.iter().position(|m| m == mname) {
            Some(k) => k,
            None => {
                contact.materials.push(mname.to_string());
                contact.materials.len() - 1
            }
        };
        if let Some(shape) = shape {
            bodies.push(BodySpec {
                name,
                key,
                shape,
                density,
                motion,
                velocity,
                angular_velocity,
                material: material as u16,
            });
        }
    }
    // [contact]
    let section = raw.contact.clone().unwrap_or_default();
    let restitution = section.restitution.unwrap_or(0.5);
    let restitution = c.number(
        "contact.restitution",
        restitution,
        (0.0..=1.0).contains(&restitution),
        "a restitution in [0, 1]",
    );
    let friction = section.friction.unwrap_or(0.3);
    let friction = c.number(
        "contact.friction",
        friction,
        friction >= 0.0,
        "a friction coefficient ≥ 0",
    );
    let mut laws = ContactTable::uniform(restitution, friction);
    for (i, p) in section.pairs.iter().enumerate() {
        let key = format!("contact.pairs[{i}]");
        if p.materials.len() != 2 {
            c.push(
                format!("{key}.materials"),
                format!(
                    "has {} names: expected two contact materials (e.g. [\"wood\", \"{WALL_CONTACT_MATERIAL}\"])",
                    p.materials.len()
                ),
            );
            continue;
        }
        let mut index = [0u16; 2];
        let mut ok = true;
        for (k, m) in p.materials.iter().enumerate() {
            match contact.materials.iter().position(|n| n == m) {
                Some(j) => index[k] = j as u16,
                None => {
                    let hint = closest(m, &contact.materials)
                        .map(|s| format!("did you mean `{s}`? "))
                        .unwrap_or_default();
                    c.push(
                        format!("{key}.materials[{k}]"),
                        format!(
                            "`{m}` is not a contact material of this case: {hint}expected one of {} (`{WALL_CONTACT_MATERIAL}` for the box_shell walls, the others from bodies[].material)",
                            contact.materials.join(", ")
                        ),
                    );
                    ok = false;
                }
            }
        }
        let e = p.restitution.unwrap_or(restitution);
        let e = c.number(
            &format!("{key}.restitution"),
            e,
            (0.0..=1.0).contains(&e),
            "a restitution in [0, 1]",
        );
        let mu = p.friction.unwrap_or(friction);
        let mu = c.number(
            &format!("{key}.friction"),
            mu,
            mu >= 0.0,
            "a friction coefficient ≥ 0",
        );
        let pair = (index[0], index[1]);
        if ok
            && laws
                .pairs
                .iter()
                .any(|(q, _)| *q == pair || (q.1, q.0) == pair)
        {
            c.push(
                format!("{key}.materials"),
                format!(
                    "{:?} is listed by an earlier pair: expected each pair once",
                    p.materials
                ),
            );
        } else if ok {
            laws.pairs.push((
                pair,
                ContactLaw {
                    restitution: e,
                    friction: mu,
                },
            ));
        }
    }
    contact.laws = laws;
    (bodies, contact)
}

/// Checks a body's shape: `box`, `circle` (2D) / `sphere` (3D), `polygon` (2D, turned
/// counter-clockwise) or `l_shape` (2D: `lower`, `upper`, `thickness`; the arms along +x and +y
/// from the corner at `lower`), given as the [`ShapeSpec`] of its polygon.
fn body_shape(c: &mut Checker, s: &Shape, key: &str, dim: usize) -> Option<ShapeSpec> {
    const BODY_TYPES: [&str; 5] = ["box", "circle", "sphere", "polygon", "l_shape"];
    match s.kind.as_str() {
        "box" | "circle" | "sphere" | "polygon" => {
            let spec = shape_spec(c, s, key, dim)?;
            if let ShapeSpec::Polygon { vertices } = spec {
                let corners: Vec<nalgebra::Vector2<f64>> = vertices
                    .iter()
                    .map(|v| nalgebra::Vector2::new(v[0], v[1]))
                    .collect();
                let area = crate::rigid::polygon_area(&corners);
                if area == 0.0 || !area.is_finite() {
                    c.push(
                        format!("{key}.vertices"),
                        "enclose no area: expected a simple polygon with a positive area",
                    );
                    return None;
                }
                let mut vertices = vertices;
                if area < 0.0 {
                    vertices.reverse();
                }
                return Some(ShapeSpec::Polygon { vertices });
            }
            Some(spec)
        }
        "l_shape" => {
            if dim != 2 {
                c.push(
                    format!("{key}.type"),
                    "`l_shape` is a 2D shape: expected box or sphere for a body in 3D",
                );
                return None;
            }
            let mut ok = true;
            for (k, present) in [
                ("center", s.center.is_some()),
                ("radius", s.radius.is_some()),
                ("vertices", s.vertices.is_some()),
                ("layers", s.layers.is_some()),
                ("open", s.open.is_some()),
                ("shapes", s.shapes.is_some()),
            ] {
                if present {
                    c.push(
                        format!("{key}.{k}"),
                        "is not a key of an `l_shape`: expected `lower`, `upper`, `thickness`",
                    );
                    ok = false;
                }
            }
            for (k, present) in [
                ("lower", s.lower.is_some()),
                ("upper", s.upper.is_some()),
                ("thickness", s.thickness.is_some()),
            ] {
                if !present {
                    c.push(format!("{key}.{k}"), "missing: an `l_shape` needs it");
                    ok = false;
                }
            }
            if !ok {
                return None;
            }
            let lower = c.vector(&format!("{key}.lower"), s.lower.as_deref()?, 2, "m");
            let upper = c.vector(&format!("{key}.upper"), s.upper.as_deref()?, 2, "m");
            let (w, h) = (upper[0] - lower[0], upper[1] - lower[1]);
            if !(w > 0.0 && h > 0.0) {
                c.push(
                    format!("{key}.upper"),
                    format!(
                        "{upper:?} is not allowed: expected to exceed lower {lower:?} on every axis"
                    ),
                );
                return None;
            }
            let t = s.thickness?;
            let t = c.number(
                &format!("{key}.thickness"),
                t,
                t > 0.0 && t < w.min(h),
                &format!(
                    "an arm thickness in (0, {}) m (less than the width and height)",
                    w.min(h)
                ),
            );
            if !(t > 0.0 && t < w.min(h)) {
                return None;
            }
            let (x, y) = (lower[0], lower[1]);
            Some(ShapeSpec::Polygon {
                vertices: vec![
                    [x, y],
                    [x + w, y],
                    [x + w, y + t],
                    [x + t, y + t],
                    [x + t, y + h],
                    [x, y + h],
                ],
            })
        }
        other => {
            let hint = closest(other, &BODY_TYPES)
                .map(|t| format!("did you mean `{t}`? "))
                .unwrap_or_default();
            c.push(
                format!("{key}.type"),
                format!(
                    "`{other}` is not a body shape: {hint}expected {}",
                    if dim == 2 {
                        "box, circle, polygon or l_shape"
                    } else {
                        "box or sphere"
                    }
                ),
            );
            None
        }
    }
}

/// The solid-material keys given in `m`.
/// The keys of the non-Newtonian laws given in `m` (`cohesion`, `friction_angle` and
/// `yield_stress` are also keys of solid models).
/// Checks the keys `given` for a law (`what`, e.g. "`bingham` fluid") against its `required`
/// and `optional` keys: each unknown key and each missing one is reported under `key`. Returns
/// whether all were in order.
fn law_keys(
    c: &mut Checker,
    key: &str,
    what: &str,
    given: &[&str],
    required: &[&str],
    optional: &[&str],
) -> bool {
    let mut ok = true;
    for k in given {
        if !required.contains(k) && !optional.contains(k) {
            c.push(
                format!("{key}.{k}"),
                format!(
                    "is not a key of a {what}: expected {}",
                    required
                        .iter()
                        .chain(optional)
                        .map(|k| format!("`{k}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            );
            ok = false;
        }
    }
    for k in required {
        if !given.contains(k) {
            c.push(format!("{key}.{k}"), format!("missing: a {what} needs it"));
            ok = false;
        }
    }
    ok
}

fn rheology_keys_given(m: &super::schema::Material) -> Vec<&'static str> {
    [
        ("plastic_viscosity", m.plastic_viscosity.is_some()),
        ("yield_stress", m.yield_stress.is_some()),
        ("consistency", m.consistency.is_some()),
        ("index", m.index.is_some()),
        ("cohesion", m.cohesion.is_some()),
        ("friction_angle", m.friction_angle.is_some()),
        ("static_friction", m.static_friction.is_some()),
        ("limit_friction", m.limit_friction.is_some()),
        ("inertial_constant", m.inertial_constant.is_some()),
        ("grain_diameter", m.grain_diameter.is_some()),
        ("grain_density", m.grain_density.is_some()),
        ("regularisation", m.regularisation.is_some()),
        ("exponent", m.exponent.is_some()),
        ("yield_viscosity", m.yield_viscosity.is_some()),
        ("max_viscosity", m.max_viscosity.is_some()),
    ]
    .into_iter()
    .filter_map(|(k, given)| given.then_some(k))
    .collect()
}

/// Checks a fluid material: its density, and its `rheology` with the keys of that law (every
/// key of the law present, none of another law, every value in range); `viscosity` belongs to
/// a Newtonian fluid only. A friction angle is given in degrees and stored in radians.
fn fluid_material(c: &mut Checker, m: &super::schema::Material, key: &str) -> FluidMaterial {
    let density = m.density.unwrap_or(1000.0);
    let density = c.number(
        &format!("{key}.density"),
        density,
        density > 0.0,
        "a positive density (kg/m³)",
    );
    let Some(law) = c.name(
        &format!("{key}.rheology"),
        m.rheology.as_deref().unwrap_or("newtonian"),
        &RHEOLOGIES,
        |r| r,
    ) else {
        return FluidMaterial {
            density,
            viscosity: 0.0,
            rheology: None,
        };
    };
    if law == "newtonian" {
        let viscosity = m.viscosity.unwrap_or(1e-6);
        let viscosity = c.number(
            &format!("{key}.viscosity"),
            viscosity,
            viscosity >= 0.0,
            "a kinematic viscosity ≥ 0 (m²/s)",
        );
        if let Some(k) = rheology_keys_given(m).first() {
            c.push(
                format!("{key}.{k}"),
                format!(
                    "is not a key of a newtonian fluid (which takes `density` and `viscosity`): expected rheology = one of {} with it, or a solid model ({})",
                    RHEOLOGIES[1..].join(", "),
                    SOLID_MODELS.join(", ")
                ),
            );
        }
        return FluidMaterial {
            density,
            viscosity,
            rheology: None,
        };
    }
    let none = FluidMaterial {
        density,
        viscosity: 0.0,
        rheology: None,
    };
    if m.viscosity.is_some() {
        c.push(
            format!("{key}.viscosity"),
            format!(
                "is the kinematic viscosity of a newtonian fluid: a `{law}` fluid's viscosity comes from its law (e.g. plastic_viscosity, consistency; Pa·s)"
            ),
        );
    }
    const REG: [&str; 4] = [
        "regularisation",
        "exponent",
        "yield_viscosity",
        "max_viscosity",
    ];
    let (required, optional): (&[&str], &[&str]) = match law {
        "bingham" => (&["plastic_viscosity", "yield_stress"], &REG),
        "herschel_bulkley" => (
            &["consistency", "index"],
            &[
                "yield_stress",
                "regularisation",
                "exponent",
                "yield_viscosity",
                "max_viscosity",
            ],
        ),
        "mohr_coulomb" => (&["cohesion", "friction_angle", "plastic_viscosity"], &REG),
        _ => (
            &[
                "static_friction",
                "limit_friction",
                "inertial_constant",
                "grain_diameter",
                "grain_density",
            ],
            &REG,
        ),
    };
    let mut ok = true;
    let given = rheology_keys_given(m);
    ok &= law_keys(
        c,
        key,
        &format!("`{law}` fluid"),
        &given,
        required,
        optional,
    );
    // The regularisation and its parameter.
    let regularisation = match c.name(
        &format!("{key}.regularisation"),
        m.regularisation.as_deref().unwrap_or("papanastasiou"),
        &REGULARISATIONS,
        |r| r,
    ) {
        Some("papanastasiou") => {
            if m.yield_viscosity.is_some() {
                c.push(
                    format!("{key}.yield_viscosity"),
                    "is a key of the bi_viscous regularisation: expected regularisation = \"bi_viscous\" with it (papanastasiou takes `exponent`)",
                );
                ok = false;
            }
            let e = m.exponent.unwrap_or(DEFAULT_PAPANASTASIOU_EXPONENT);
            let exponent = c.number(
                &format!("{key}.exponent"),
                e,
                e > 0.0,
                "a Papanastasiou exponent > 0 (s)",
            );
            Regularisation::Papanastasiou { exponent }
        }
        Some(_) => {
            if m.exponent.is_some() {
                c.push(
                    format!("{key}.exponent"),
                    "is a key of the papanastasiou regularisation: expected regularisation = \"papanastasiou\" with it (bi_viscous takes `yield_viscosity`)",
                );
                ok = false;
            }
            match m.yield_viscosity {
                Some(v) => {
                    let yield_viscosity = c.number(
                        &format!("{key}.yield_viscosity"),
                        v,
                        v > 0.0,
                        "a viscosity of the unyielded material > 0 (Pa·s)",
                    );
                    Regularisation::BiViscous { yield_viscosity }
                }
                None => {
                    c.push(
                        format!("{key}.yield_viscosity"),
                        "missing: the bi_viscous regularisation needs the viscosity of the unyielded material (Pa·s)",
                    );
                    return none;
                }
            }
        }
        None => return none,
    };
    if !ok {
        return none;
    }
    let before = c.problems.len();
    let val = |c: &mut Checker, name: &str, v: Option<f64>, positive: bool| -> f64 {
        let v = v.unwrap_or(0.0);
        let (okv, allowed) = if positive {
            (v > 0.0, "a finite value > 0")
        } else {
            (v >= 0.0, "a finite value ≥ 0")
        };
        c.number(&format!("{key}.{name}"), v, okv, allowed)
    };
    let rheology = match law {
        "bingham" => Rheology::Bingham {
            plastic_viscosity: val(c, "plastic_viscosity", m.plastic_viscosity, false),
            yield_stress: val(c, "yield_stress", m.yield_stress, false),
            regularisation,
        },
        "herschel_bulkley" => Rheology::HerschelBulkley {
            consistency: val(c, "consistency", m.consistency, true),
            index: val(c, "index", m.index, true),
            yield_stress: val(c, "yield_stress", m.yield_stress, false),
            regularisation,
        },
        "mohr_coulomb" => {
            let phi = m.friction_angle.unwrap_or(0.0);
            let phi = c.number(
                &format!("{key}.friction_angle"),
                phi,
                (0.0..90.0).contains(&phi),
                "a friction angle in [0, 90) degrees",
            );
            Rheology::MohrCoulomb {
                cohesion: val(c, "cohesion", m.cohesion, false),
                friction_angle: phi.to_radians(),
                plastic_viscosity: val(c, "plastic_viscosity", m.plastic_viscosity, false),
                regularisation,
            }
        }
        _ => {
            let static_friction = val(c, "static_friction", m.static_friction, false);
            let limit_friction = m.limit_friction.unwrap_or(0.0);
            let limit_friction = c.number(
                &format!("{key}.limit_friction"),
                limit_friction,
                limit_friction >= static_friction,
                &format!("a friction coefficient ≥ static_friction = {static_friction}"),
            );
            Rheology::MuI {
                static_friction,
                limit_friction,
                inertial_constant: val(c, "inertial_constant", m.inertial_constant, true),
                grain_diameter: val(c, "grain_diameter", m.grain_diameter, true),
                grain_density: val(c, "grain_density", m.grain_density, true),
                regularisation,
            }
        }
    };
    let max_viscosity = match (m.max_viscosity, rheology) {
        (Some(v), _) => c.number(
            &format!("{key}.max_viscosity"),
            v,
            v > 0.0,
            "a viscosity cap > 0 (Pa·s)",
        ),
        (None, Rheology::HerschelBulkley { index, .. }) if index < 1.0 => {
            c.push(
                format!("{key}.max_viscosity"),
                format!(
                    "missing: a shear-thinning herschel_bulkley fluid (index = {index} < 1) has an infinite viscosity at rest: expected a viscosity cap > 0 (Pa·s)"
                ),
            );
            return none;
        }
        // The regularised law is bounded already: μ_p + τ_y m (papanastasiou), μ_y (bi_viscous).
        (None, _) => f64::INFINITY,
    };
    if c.problems.len() > before {
        return none;
    }
    let model = ViscosityModel {
        rheology,
        max_viscosity,
    };
    if let Err(e) = model.validate(key) {
        c.push(format!("{key}.rheology"), e.to_string());
        return none;
    }
    FluidMaterial {
        density,
        viscosity: 0.0,
        rheology: Some(model),
    }
}

fn solid_keys_given(m: &super::schema::Material) -> Vec<&'static str> {
    [
        ("young", m.young.is_some()),
        ("poisson", m.poisson.is_some()),
        ("cohesion", m.cohesion.is_some()),
        ("friction_angle", m.friction_angle.is_some()),
        ("dilatancy_angle", m.dilatancy_angle.is_some()),
        ("tension_cutoff", m.tension_cutoff.is_some()),
        ("brittle", m.brittle.is_some()),
        ("matching", m.matching.is_some()),
        ("yield_stress", m.yield_stress.is_some()),
        ("hardening", m.hardening.is_some()),
    ]
    .into_iter()
    .filter_map(|(k, given)| given.then_some(k))
    .collect()
}

/// Checks a solid material (`model` one of [`SOLID_MODELS`]): its required keys present, no key
/// of another model, every value in range (through [`crate::solid::SolidMaterial::validate`]).
fn solid_material(
    c: &mut Checker,
    m: &super::schema::Material,
    model: &str,
    key: &str,
    dim: usize,
) -> Option<crate::solid::SolidMaterial> {
    use crate::solid::{DpMatching, Elastic, J2, MohrCoulomb, SolidMaterial};
    let (required, optional): (&[&str], &[&str]) = match model {
        "neo_hookean" => (&["young", "poisson"], &[]),
        "mohr_coulomb" => (
            &["young", "poisson", "cohesion", "friction_angle"],
            &["dilatancy_angle", "tension_cutoff", "brittle", "matching"],
        ),
        _ => (&["young", "poisson", "yield_stress"], &["hardening"]),
    };
    let mut ok = true;
    if m.viscosity.is_some() {
        c.push(
            format!("{key}.viscosity"),
            format!("is a key of fluid materials: a `{model}` solid has none"),
        );
        ok = false;
    }
    let fluid_only: Vec<&str> = rheology_keys_given(m)
        .into_iter()
        .filter(|k| !["cohesion", "friction_angle", "yield_stress"].contains(k))
        .chain(m.rheology.is_some().then_some("rheology"))
        .collect();
    for k in &fluid_only {
        c.push(
            format!("{key}.{k}"),
            format!("is a key of fluid materials: a `{model}` solid has none"),
        );
        ok = false;
    }
    let given = solid_keys_given(m);
    ok &= law_keys(
        c,
        key,
        &format!("`{model}` material"),
        &given,
        required,
        optional,
    );
    if !ok {
        return None;
    }
    let density = m.density.unwrap_or(1000.0);
    let elastic = Elastic {
        density,
        young: m.young?,
        poisson: m.poisson?,
    };
    let material = match model {
        "neo_hookean" => SolidMaterial::NeoHookean(elastic),
        "mohr_coulomb" => {
            let phi = m.friction_angle?;
            let matching = match m.matching.as_deref() {
                None if dim == 2 => DpMatching::PlaneStrain,
                None => DpMatching::CompressionCone,
                Some("plane_strain") => DpMatching::PlaneStrain,
                Some("compression_cone") => DpMatching::CompressionCone,
                Some(other) => {
                    let hint = closest(other, &["plane_strain", "compression_cone"])
                        .map(|t| format!("did you mean `{t}`? "))
                        .unwrap_or_default();
                    c.push(
                        format!("{key}.matching"),
                        format!(
                            "`{other}` is not allowed: {hint}expected plane_strain or compression_cone"
                        ),
                    );
                    return None;
                }
            };
            SolidMaterial::MohrCoulomb(MohrCoulomb {
                elastic,
                cohesion: m.cohesion?,
                friction_angle: phi.to_radians(),
                dilatancy_angle: m.dilatancy_angle.unwrap_or(phi).to_radians(),
                tension_cutoff: m.tension_cutoff.unwrap_or(f64::INFINITY),
                brittle: m.brittle.unwrap_or(false),
                matching,
            })
        }
        _ => SolidMaterial::J2(J2 {
            elastic,
            yield_stress: m.yield_stress?,
            hardening: m.hardening.unwrap_or(0.0),
        }),
    };
    let finite = [
        m.density,
        m.young,
        m.poisson,
        m.cohesion,
        m.friction_angle,
        m.dilatancy_angle,
        m.tension_cutoff,
        m.yield_stress,
        m.hardening,
    ]
    .into_iter()
    .flatten()
    .all(f64::is_finite);
    if !finite {
        c.push(
            key.to_string(),
            "a non-finite value is not allowed: expected finite numbers (omit tension_cutoff for none)",
        );
        return None;
    }
    if let Err(e) = material.validate() {
        c.push(key.to_string(), format!("`{model}` material: {e}"));
        return None;
    }
    Some(material)
}

/// Checks a `solid` region: a solid material (named, or the case's only one), its shape, the
/// optional clamp shape and the initial velocity. `invalid_material`: the region's material has
/// a solid model but was rejected (its problem is already reported; no second one here).
fn solid_region(
    c: &mut Checker,
    r: &super::schema::Region,
    key: &str,
    name: String,
    materials: &std::collections::BTreeMap<String, crate::solid::SolidMaterial>,
    invalid_material: bool,
    dim: usize,
) -> Option<super::model::SolidRegionSpec> {
    let material = match &r.material {
        _ if invalid_material => None,
        Some(m) => match materials.get(m) {
            Some(v) => Some(*v),
            None => {
                let names: Vec<&String> = materials.keys().collect();
                let hint = closest(m, &names)
                    .map(|s| format!("did you mean `{s}`? "))
                    .unwrap_or_default();
                c.push(
                    format!("{key}.material"),
                    format!(
                        "`{m}` is not a solid material of this case: {hint}expected a material with model = one of {}{}",
                        SOLID_MODELS.join(", "),
                        if materials.is_empty() {
                            String::new()
                        } else {
                            format!(
                                " (this case has {})",
                                materials.keys().cloned().collect::<Vec<_>>().join(", ")
                            )
                        }
                    ),
                );
                None
            }
        },
        None if materials.len() == 1 => materials.values().next().copied(),
        None => {
            c.push(
                format!("{key}.material"),
                format!(
                    "missing: a solid region needs a material with model = one of {} ({} in this case)",
                    SOLID_MODELS.join(", "),
                    materials.len()
                ),
            );
            None
        }
    };
    let shape = shape_spec(c, &r.shape, &format!("{key}.shape"), dim);
    let clamp = match &r.clamp {
        Some(s) => Some(shape_spec(c, s, &format!("{key}.clamp"), dim)?),
        None => None,
    };
    let velocity = match &r.velocity {
        Some(v) => c.vector(&format!("{key}.velocity"), v, dim, "m/s"),
        None => vec![0.0; dim],
    };
    Some(super::model::SolidRegionSpec {
        name,
        key: key.to_string(),
        material: material?,
        shape: shape?,
        clamp,
        velocity,
    })
}

/// Checks the `[[platens]]`: unique CSV-safe names, vectors of the case's dimension, a
/// non-zero normal (normalised), a known contact, start, ramp and offset ≥ 0.
fn platen_specs(
    c: &mut Checker,
    raw: &[super::schema::PlatenTable],
    dim: usize,
    spacing: f64,
) -> Vec<super::model::PlatenSpec> {
    use crate::solid::PlatenContact;
    const CONTACTS: [PlatenContact; 3] = [
        PlatenContact::Frictionless,
        PlatenContact::Bonded,
        PlatenContact::Symmetric,
    ];
    let mut out = Vec::new();
    for (i, p) in raw.iter().enumerate() {
        let key = format!("platens[{i}]");
        if p.name.is_empty() || p.name.contains([',', '"', '\n']) {
            c.push(
                format!("{key}.name"),
                "expected a non-empty name without commas or quotes (it heads series.csv columns)",
            );
        }
        if raw[..i].iter().any(|o| o.name == p.name) {
            c.push(
                format!("{key}.name"),
                format!(
                    "`{}` names an earlier platen: expected unique names",
                    p.name
                ),
            );
        }
        let point = c.vector(&format!("{key}.point"), &p.point, dim, "m");
        let mut normal = c.vector(&format!("{key}.normal"), &p.normal, dim, "a direction");
        let len = normal.iter().map(|v| v * v).sum::<f64>().sqrt();
        if len.is_finite() && len > 0.0 {
            normal.iter_mut().for_each(|v| *v /= len);
        } else {
            c.push(
                format!("{key}.normal"),
                "is zero: expected a non-zero direction into the solid",
            );
        }
        let velocity = match &p.velocity {
            Some(v) => c.vector(&format!("{key}.velocity"), v, dim, "m/s"),
            None => vec![0.0; dim],
        };
        let contact = c
            .name(
                &format!("{key}.contact"),
                p.contact.as_deref().unwrap_or("frictionless"),
                &CONTACTS,
                |k| match k {
                    PlatenContact::Frictionless => "frictionless",
                    PlatenContact::Bonded => "bonded",
                    PlatenContact::Symmetric => "symmetric",
                },
            )
            .unwrap_or(PlatenContact::Frictionless);
        let start = p.start.unwrap_or(0.0);
        let start = c.number(
            &format!("{key}.start"),
            start,
            start >= 0.0,
            "a time ≥ 0 (s)",
        );
        let ramp = p.ramp.unwrap_or(0.0);
        let ramp = c.number(
            &format!("{key}.ramp"),
            ramp,
            ramp >= 0.0,
            "a duration ≥ 0 (s)",
        );
        let offset = p.offset.unwrap_or(0.5 * spacing);
        let offset = c.number(
            &format!("{key}.offset"),
            offset,
            offset >= 0.0,
            "a distance ≥ 0 (m)",
        );
        out.push(super::model::PlatenSpec {
            name: p.name.clone(),
            point,
            normal,
            velocity,
            contact,
            start,
            ramp,
            offset,
        });
    }
    out
}

/// Checks `[solid]` (defaults of [`crate::solid::SolidOptions`] where absent).
fn solid_numerics(
    c: &mut Checker,
    raw: Option<&super::schema::SolidNumerics>,
) -> super::model::SolidNumerics {
    use crate::solid::SolidGradient;
    let d = super::model::SolidNumerics::default();
    let Some(s) = raw else { return d };
    let hourglass = s.hourglass.unwrap_or(d.hourglass);
    let hourglass = c.number(
        "solid.hourglass",
        hourglass,
        hourglass >= 0.0,
        "a coefficient ≥ 0",
    );
    let damping = s.damping.unwrap_or(d.damping);
    let damping = c.number(
        "solid.damping",
        damping,
        damping >= 0.0,
        "a coefficient ≥ 0",
    );
    let cfl = s.cfl.unwrap_or(d.cfl);
    let cfl = c.number(
        "solid.cfl",
        cfl,
        cfl > 0.0 && cfl <= 1.0,
        "a number in (0, 1]",
    );
    const GRADIENTS: [SolidGradient; 2] = [SolidGradient::Corrected, SolidGradient::SecondOrder];
    let gradient = c
        .name(
            "solid.gradient",
            s.gradient.as_deref().unwrap_or("2nd"),
            &GRADIENTS,
            |g| match g {
                SolidGradient::Corrected => "corrected",
                SolidGradient::SecondOrder => "2nd",
            },
        )
        .unwrap_or(d.gradient);
    let gravity_ramp = s.gravity_ramp.unwrap_or(0.0);
    let gravity_ramp = c.number(
        "solid.gravity_ramp",
        gravity_ramp,
        gravity_ramp >= 0.0,
        "a time ≥ 0 (s)",
    );
    super::model::SolidNumerics {
        hourglass,
        damping,
        gradient,
        cfl,
        gravity_ramp,
    }
}

/// Checks one shape: the keys of its type present, the others absent, vectors of the case's
/// dimension, positive sizes.
fn shape_spec(c: &mut Checker, s: &Shape, key: &str, dim: usize) -> Option<ShapeSpec> {
    let given: Vec<(&str, bool)> = vec![
        ("lower", s.lower.is_some()),
        ("upper", s.upper.is_some()),
        ("center", s.center.is_some()),
        ("radius", s.radius.is_some()),
        ("vertices", s.vertices.is_some()),
        ("layers", s.layers.is_some()),
        ("open", s.open.is_some()),
        ("shapes", s.shapes.is_some()),
        ("thickness", s.thickness.is_some()),
    ];
    const TYPES: [&str; 7] = [
        "box",
        "circle",
        "sphere",
        "polygon",
        "box_shell",
        "union",
        "difference",
    ];
    let (required, optional): (&[&str], &[&str]) = match s.kind.as_str() {
        "box" => (&["lower", "upper"], &[]),
        "circle" | "sphere" => (&["center", "radius"], &[]),
        "polygon" => (&["vertices"], &[]),
        "box_shell" => (&["lower", "upper"], &["layers", "open"]),
        "union" | "difference" => (&["shapes"], &[]),
        other => {
            let hint = closest(other, &TYPES)
                .map(|t| format!("did you mean `{t}`? "))
                .unwrap_or_default();
            c.push(
                format!("{key}.type"),
                format!(
                    "`{other}` is not allowed: {hint}expected one of {}",
                    TYPES.join(", ")
                ),
            );
            return None;
        }
    };
    let mut ok = true;
    for (k, present) in &given {
        if *present && !required.contains(k) && !optional.contains(k) {
            c.push(
                format!("{key}.{k}"),
                format!(
                    "is not a key of a `{}` shape: expected {}",
                    s.kind,
                    required
                        .iter()
                        .chain(optional)
                        .map(|k| format!("`{k}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            );
            ok = false;
        }
        if !*present && required.contains(k) {
            c.push(
                format!("{key}.{k}"),
                format!("missing: a `{}` shape needs it", s.kind),
            );
            ok = false;
        }
    }
    if !ok {
        return None;
    }
    let corners = |c: &mut Checker| {
        let lower = c.vector(&format!("{key}.lower"), s.lower.as_deref()?, dim, "m");
        let upper = c.vector(&format!("{key}.upper"), s.upper.as_deref()?, dim, "m");
        if lower.iter().zip(&upper).any(|(a, b)| a >= b) {
            c.push(
                format!("{key}.upper"),
                format!(
                    "{upper:?} is not allowed: expected to exceed lower {lower:?} on every axis"
                ),
            );
            return None;
        }
        Some((lower, upper))
    };
    match s.kind.as_str() {
        "box" => corners(c).map(|(lower, upper)| ShapeSpec::Box { lower, upper }),
        "circle" | "sphere" => {
            let want = if dim == 2 { "circle" } else { "sphere" };
            if s.kind != want {
                c.push(
                    format!("{key}.type"),
                    format!(
                        "`{}` is not allowed in dimension {dim}: expected `{want}`",
                        s.kind
                    ),
                );
                return None;
            }
            let center = c.vector(&format!("{key}.center"), s.center.as_deref()?, dim, "m");
            let r = s.radius?;
            let radius = c.number(
                &format!("{key}.radius"),
                r,
                r > 0.0,
                "a positive length (m)",
            );
            Some(ShapeSpec::Ball { center, radius })
        }
        "polygon" => {
            if dim != 2 {
                c.push(
                    format!("{key}.type"),
                    "`polygon` is a 2D shape: expected box, sphere, box_shell, union or difference in 3D",
                );
                return None;
            }
            let v = s.vertices.as_ref()?;
            if v.len() < 3 {
                c.push(
                    format!("{key}.vertices"),
                    format!("has {} corners: expected at least 3", v.len()),
                );
                return None;
            }
            let mut vertices = Vec::new();
            for (i, p) in v.iter().enumerate() {
                let p = c.vector(&format!("{key}.vertices[{i}]"), p, 2, "m");
                vertices.push([p[0], p[1]]);
            }
            Some(ShapeSpec::Polygon { vertices })
        }
        "box_shell" => {
            let (lower, upper) = corners(c)?;
            let layers = match s.layers {
                None => None,
                Some(n) if (1..=64).contains(&n) => Some(n as usize),
                Some(n) => {
                    c.push(
                        format!("{key}.layers"),
                        format!("{n} is not allowed: expected 1 to 64 layers"),
                    );
                    return None;
                }
            };
            let open = match s.open.as_deref() {
                None => None,
                Some("top") => Some((dim - 1, true)),
                Some(o) => {
                    let found = (0..dim)
                        .flat_map(|k| [(k, false), (k, true)])
                        .find(|&(k, up)| {
                            o == format!("{}{}", axis_name(k), if up { "+" } else { "-" })
                        });
                    if found.is_none() {
                        let mut names: Vec<String> = (0..dim)
                            .flat_map(|k| {
                                [format!("{}-", axis_name(k)), format!("{}+", axis_name(k))]
                            })
                            .collect();
                        names.push("top".into());
                        c.push(
                            format!("{key}.open"),
                            format!("`{o}` is not allowed: expected one of {}", names.join(", ")),
                        );
                        return None;
                    }
                    found
                }
            };
            Some(ShapeSpec::BoxShell {
                lower,
                upper,
                layers,
                open,
            })
        }
        _ => {
            let list = s.shapes.as_ref()?;
            let need = if s.kind == "union" { 1 } else { 2 };
            if list.len() < need {
                c.push(
                    format!("{key}.shapes"),
                    format!(
                        "has {} shapes: a `{}` needs at least {need}",
                        list.len(),
                        s.kind
                    ),
                );
                return None;
            }
            let parts: Vec<Option<ShapeSpec>> = list
                .iter()
                .enumerate()
                .map(|(i, sub)| shape_spec(c, sub, &format!("{key}.shapes[{i}]"), dim))
                .collect();
            let parts: Option<Vec<ShapeSpec>> = parts.into_iter().collect();
            let parts = parts?;
            Some(if s.kind == "union" {
                ShapeSpec::Union(parts)
            } else {
                ShapeSpec::Difference(parts)
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::case::parse::parse_case_text;

    fn problems(text: &str) -> Vec<Problem> {
        let raw = parse_case_text(text, Path::new("t.toml")).expect("parses");
        validate_case(&raw, Path::new("t.toml")).expect_err("has problems")
    }

    #[test]
    fn every_problem_is_reported_with_its_key_not_only_the_first() {
        let p = problems(
            "[simulation]\ndimension = 2\nspacing = -1.0\nend_time = 1.0\ncfl = 2.0\n\
             [[regions]]\nkind = \"rigid\"\nshape = { type = \"circle\", center = [0.0, 0.0, 0.0], radius = 1.0 }\n",
        );
        let keys: Vec<&str> = p.iter().map(|p| p.key.as_str()).collect();
        for k in [
            "simulation.spacing",
            "simulation.cfl",
            "regions[0].kind",
            "regions[0].shape.center",
        ] {
            assert!(keys.contains(&k), "{k} missing from {keys:?}");
        }
        assert!(p.iter().any(|p| p.message.contains("not supported yet")));
    }

    #[test]
    fn a_misspelt_name_value_suggests_the_closest_allowed_one() {
        let p = problems(
            "[simulation]\ndimension = 2\nspacing = 0.1\nend_time = 1.0\nkernel = \"wendland_c3\"\n\
             [[regions]]\nkind = \"fluid\"\nshape = { type = \"bx\", lower = [0.0, 0.0], upper = [1.0, 1.0] }\n",
        );
        assert!(
            p.iter().any(|p| p.key == "simulation.kernel"
                && p.message.contains("did you mean `wendland_c2`"))
        );
        assert!(
            p.iter()
                .any(|p| p.key == "regions[0].shape.type"
                    && p.message.contains("did you mean `box`"))
        );
    }

    #[test]
    fn the_shifting_keys_reach_the_solver() {
        let case = |solver: &str| {
            let text = format!(
                "[simulation]\ndimension = 2\nspacing = 0.1\nend_time = 1.0\n{solver}\
                 [materials.water]\ndensity = 1000.0\nviscosity = 1.0e-3\n\
                 [[regions]]\nname = \"water\"\nkind = \"fluid\"\n\
                 shape = {{ type = \"box\", lower = [0.0, 0.0], upper = [1.0, 1.0] }}\n"
            );
            let raw = parse_case_text(&text, Path::new("t.toml")).expect("parses");
            validate_case(&raw, Path::new("t.toml")).expect("valid")
        };
        let s = case("").solver.shifting.expect("on by default");
        assert_eq!(
            (s.coefficient, s.cap, s.form),
            (0.2, 0.2, ShiftingForm::PerStep)
        );
        let s =
            case("[solver]\nshifting = 2.0\nshifting_cap = 0.1\nshifting_form = \"velocity\"\n")
                .solver
                .shifting
                .expect("on");
        assert_eq!(
            (s.coefficient, s.cap, s.form),
            (2.0, 0.1, ShiftingForm::Velocity)
        );
        assert!(case("[solver]\nshifting = 0.0\n").solver.shifting.is_none());
    }
}
