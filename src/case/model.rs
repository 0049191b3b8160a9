//! The validated case: every value checked and converted to the type the library uses, the
//! same for 2D and 3D (vectors are `Vec<f64>` of the case's dimension).

use crate::kernel::KernelKind;
use crate::linalg::KrylovOptions;
use crate::operators::{GradientModel, LaplacianModel};
use std::path::PathBuf;

/// A case, validated: every key present, every value in its range.
#[derive(Debug, Clone)]
pub struct Case {
    /// The case file it came from.
    pub file: PathBuf,
    /// Case name.
    pub name: String,
    /// 2 or 3.
    pub dimension: usize,
    /// Particle spacing Δx (m).
    pub spacing: f64,
    /// Smoothing kernel.
    pub kernel: KernelKind,
    /// h/Δx.
    pub smoothing_ratio: f64,
    /// Simulated end time (s).
    pub end_time: f64,
    /// Body force per unit mass (m/s²).
    pub gravity: Vec<f64>,
    /// CFL number.
    pub cfl: f64,
    /// Largest time step (s).
    pub max_dt: Option<f64>,
    /// Simulated time between particle files (s).
    pub output_interval: f64,
    /// Output folder.
    pub output_dir: PathBuf,
    /// Checkpoint every this many steps.
    pub checkpoint_steps: Option<u64>,
    /// Checkpoint every this many wall-clock seconds.
    pub checkpoint_seconds: f64,
    /// Lattice origin (m).
    pub lattice_origin: Vec<f64>,
    /// Domain box (m), when given.
    pub domain: Option<(Vec<f64>, Vec<f64>)>,
    /// Periodic axes.
    pub periodic: Vec<usize>,
    /// Solver settings.
    pub solver: SolverSettings,
    /// The material of the first fluid region (its density is the ISPH reference density ρ₀).
    pub fluid: FluidMaterial,
    /// The fluid materials of the fluid regions, in order of first use (names and materials):
    /// a fluid particle's `material` index is its position here (walls take 0). Each is
    /// incompressible at its own density. Empty for a solid case.
    pub fluid_materials: Vec<(String, FluidMaterial)>,
    /// Regions, in file order.
    pub regions: Vec<RegionSpec>,
    /// Probes, in file order.
    pub probes: Vec<ProbeSpec>,
    /// Solid regions, in file order (a solid case has no fluid or wall regions).
    pub solids: Vec<SolidRegionSpec>,
    /// Platens, in file order.
    pub platens: Vec<PlatenSpec>,
    /// TLSPH numerics (defaults when the case has no `[solid]`).
    pub solid_numerics: SolidNumerics,
    /// Rigid bodies, in file order (none: a plain ISPH case).
    pub bodies: Vec<BodySpec>,
    /// The contact materials and laws of the bodies.
    pub contact: ContactSpec,
    /// The open channel of a case with an `inflow` and an `outflow` region (`None`: no open
    /// boundaries).
    pub open: Option<OpenSpec>,
    /// The phase change of a case with solid and fluid regions.
    pub phase_change: Option<PhaseChangeSpec>,
}

/// The open channel of a case: an `inflow` region (the inlet buffer) and an `outflow` region
/// (the outlet buffer) along one axis, as particle buffers of the ISPH solver (Lastiwka, Basa &
/// Quinlan 2009, IJNMF 61:709; Tafuni et al. 2018, CMAME 342:604;
/// [`crate::boundary::OpenChannel`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OpenSpec {
    /// The channel the solver opens ([`crate::fluid::Isph::set_open_channel`]): flow axis,
    /// inlet plane (the inflow box's downstream face), outlet plane (the outflow box's
    /// upstream face), buffer layers (the inflow box's depth over Δx), spacing and profile.
    pub channel: crate::boundary::OpenChannel,
    /// Index of the inflow region in [`Case::regions`].
    pub inflow: usize,
    /// Index of the outflow region in [`Case::regions`].
    pub outflow: usize,
}

/// How a rigid body moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BodyMotion {
    /// Moved by the fluid, gravity and contacts.
    Free,
    /// Held in place (an obstacle that other bodies hit).
    Fixed,
}

impl BodyMotion {
    /// Every motion, in the order the case format lists them.
    pub const ALL: [BodyMotion; 2] = [BodyMotion::Free, BodyMotion::Fixed];

    /// The name in case files.
    pub fn name(self) -> &'static str {
        match self {
            BodyMotion::Free => "free",
            BodyMotion::Fixed => "fixed",
        }
    }
}

/// A `[[bodies]]` entry, validated.
#[derive(Debug, Clone)]
pub struct BodySpec {
    /// Its name (unique; a `bodies.csv` value).
    pub name: String,
    /// Its key in the file, e.g. `bodies[1]`.
    pub key: String,
    /// The space it fills at t = 0, in world coordinates: a [`ShapeSpec::Box`],
    /// [`ShapeSpec::Ball`] or counter-clockwise [`ShapeSpec::Polygon`] (an `l_shape` is
    /// given as its polygon).
    pub shape: ShapeSpec,
    /// Density (kg/m³).
    pub density: f64,
    /// Free or fixed.
    pub motion: BodyMotion,
    /// Initial velocity of the centre of mass (m/s).
    pub velocity: Vec<f64>,
    /// Initial angular velocity (rad/s), three components ((0, 0, ω) in 2D).
    pub angular_velocity: [f64; 3],
    /// Index of its contact material in [`ContactSpec::materials`].
    pub material: u16,
}

/// The contact materials and laws of a case with bodies.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSpec {
    /// Contact material names: `wall` (the `box_shell` walls) first, then the bodies' materials
    /// in order of first use; a body's or plane's material is an index into this list.
    pub materials: Vec<String>,
    /// Restitution and friction per material pair.
    pub laws: crate::rigid::ContactTable,
}

/// The contact material of the `box_shell` walls.
pub const WALL_CONTACT_MATERIAL: &str = "wall";

/// The contact material of a body that names none.
pub const DEFAULT_BODY_MATERIAL: &str = "body";

impl Default for ContactSpec {
    fn default() -> Self {
        ContactSpec {
            materials: vec![WALL_CONTACT_MATERIAL.to_string()],
            laws: crate::rigid::ContactTable::uniform(0.5, 0.3),
        }
    }
}

/// A `solid` region, validated: one TLSPH body.
#[derive(Debug, Clone)]
pub struct SolidRegionSpec {
    /// Its name.
    pub name: String,
    /// Its key in the file, e.g. `regions[0]`.
    pub key: String,
    /// Its material.
    pub material: crate::solid::SolidMaterial,
    /// The space it fills.
    pub shape: ShapeSpec,
    /// Where its particles are clamped, if anywhere.
    pub clamp: Option<ShapeSpec>,
    /// Initial velocity (m/s).
    pub velocity: Vec<f64>,
}

/// A platen, validated.
#[derive(Debug, Clone)]
pub struct PlatenSpec {
    /// Column prefix in `series.csv`.
    pub name: String,
    /// A point of the plane at t = 0 (m).
    pub point: Vec<f64>,
    /// Unit normal into the solid.
    pub normal: Vec<f64>,
    /// Full velocity (m/s).
    pub velocity: Vec<f64>,
    /// How it acts on the solid.
    pub contact: crate::solid::PlatenContact,
    /// Start time (s).
    pub start: f64,
    /// Ramp duration (s).
    pub ramp: f64,
    /// Contact distance (m).
    pub offset: f64,
}

/// `[solid]`, validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolidNumerics {
    /// Hourglass coefficient α_HG.
    pub hourglass: f64,
    /// Kelvin–Voigt damping ζ.
    pub damping: f64,
    /// Reference gradient of F.
    pub gradient: crate::solid::SolidGradient,
    /// Time step over h/c_p.
    pub cfl: f64,
    /// Gravity ramp time (s; 0: gravity at once).
    pub gravity_ramp: f64,
}

impl Default for SolidNumerics {
    fn default() -> Self {
        let o = crate::solid::SolidOptions::<2>::default();
        SolidNumerics {
            hourglass: o.hourglass,
            damping: o.viscosity,
            gradient: o.gradient,
            cfl: o.cfl,
            gravity_ramp: 0.0,
        }
    }
}

/// `[phase_change]`, validated: the staged solid-to-fluid phase change of a case with solid
/// and fluid regions.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseChangeSpec {
    /// The fluid material the failed particles become: its index in
    /// [`Case::fluid_materials`].
    pub material: u16,
    /// What makes a particle fail.
    pub measure: crate::solid::phase_change::FailureMeasureSpec,
    /// The solid stage ends once a solid particle has moved this far (m).
    pub displacement: Option<f64>,
    /// The solid stage ends at this time at the latest (s).
    pub time: f64,
    /// Whether the particles that have not failed stay a deforming solid coupled with the
    /// fluid (`remaining = "solid"`) instead of a wall at rest (`"wall"`, the default).
    pub coupled: bool,
}

/// `[solver]`, validated.
#[derive(Debug, Clone)]
pub struct SolverSettings {
    /// Laplacian model.
    pub laplacian: LaplacianModel,
    /// Gradient model.
    pub gradient: GradientModel,
    /// Relaxation α.
    pub alpha: f64,
    /// Shifting coefficient and cap, `None` for none.
    pub shifting: Option<crate::fluid::Shifting>,
    /// PPE solve settings.
    pub krylov: KrylovOptions,
    /// Kernel-sum threshold of a free-surface particle.
    pub free_surface_threshold: f64,
    /// How free-surface particles are detected.
    pub free_surface: FreeSurfaceDetection,
    /// Divergence-of-position threshold of a free-surface particle (∇·r < it).
    pub free_surface_divergence: f64,
    /// Explicit or implicit viscous term (default implicit with a non-Newtonian fluid).
    pub viscous_solve: crate::fluid::ViscousSolve,
    /// Laplacian or full-stress form of a variable-viscosity term.
    pub viscous_form: crate::fluid::ViscousForm,
    /// The viscous term's stencil: the Laplacian operator or the projected pair form.
    pub viscous_stencil: crate::fluid::ViscousStencil,
    /// The last pressure gradient in the predictor ([`crate::fluid::IsphOptions::predictor_pressure`]).
    pub predictor_pressure: bool,
    /// Marrone et al.'s scan in the free-surface detection ([`crate::fluid::FreeSurface::scan`]).
    pub free_surface_scan: bool,
    /// The surface band's completion ([`crate::fluid::BandCompletion`]).
    pub band_completion: crate::fluid::BandCompletion,
    /// Fluid–fluid particle collisions ([`crate::fluid::FluidCollision`]), `None`: off.
    pub fluid_collision: Option<crate::fluid::FluidCollision>,
}

/// `solver.free_surface`: the free-surface detection of the ISPH step (NOTES §1.5).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FreeSurfaceDetection {
    /// Kernel-sum detection when a fluid particle's support is less than
    /// `free_surface_threshold` full at t = 0, none (an enclosed flow) otherwise.
    Auto,
    /// Kernel sum Σ_j V_j W_ij < `free_surface_threshold`.
    KernelSum,
    /// Divergence of position ∇·r_i < `free_surface_divergence`.
    PositionDivergence,
    /// None: the fluid is enclosed by walls.
    Off,
}

impl FreeSurfaceDetection {
    /// Every detection, in the order the case format lists them.
    pub const ALL: [FreeSurfaceDetection; 4] = [
        FreeSurfaceDetection::Auto,
        FreeSurfaceDetection::KernelSum,
        FreeSurfaceDetection::PositionDivergence,
        FreeSurfaceDetection::Off,
    ];

    /// The name in case files.
    pub fn name(self) -> &'static str {
        match self {
            FreeSurfaceDetection::Auto => "auto",
            FreeSurfaceDetection::KernelSum => "kernel_sum",
            FreeSurfaceDetection::PositionDivergence => "position_divergence",
            FreeSurfaceDetection::Off => "off",
        }
    }
}

/// A fluid material: its density, Newtonian viscosity and constitutive law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FluidMaterial {
    /// ρ₀ (kg/m³).
    pub density: f64,
    /// ν (m²/s) of a Newtonian fluid; 0 for a non-Newtonian one (its law gives μ_app).
    pub viscosity: f64,
    /// The non-Newtonian law (`None`: Newtonian with `viscosity`).
    pub rheology: Option<crate::fluid::rheology::ViscosityModel>,
}

impl FluidMaterial {
    /// The built-in water: ρ₀ = 1000 kg/m³, ν = 10⁻⁶ m²/s, Newtonian.
    pub const WATER: FluidMaterial = FluidMaterial {
        density: 1000.0,
        viscosity: 1e-6,
        rheology: None,
    };

    /// The material's law as a [`ViscosityModel`](crate::fluid::rheology::ViscosityModel):
    /// its non-Newtonian law, or the Newtonian μ = ρ₀ ν.
    pub fn viscosity_model(&self) -> crate::fluid::rheology::ViscosityModel {
        self.rheology.unwrap_or_else(|| {
            crate::fluid::rheology::ViscosityModel::newtonian(self.density * self.viscosity)
        })
    }
}

/// What a region's particles are.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RegionKind {
    /// Fluid particles.
    Fluid,
    /// Wall (dummy) particles.
    Wall,
    /// Fluid particles that become the inlet buffer of the open channel ([`OpenSpec`]): they
    /// move with the prescribed inflow, and each one that crosses the inlet plane becomes fluid
    /// and is replaced a buffer depth upstream (Lastiwka et al. 2009; Tafuni et al. 2018).
    Inflow,
    /// Fluid particles that become the outlet buffer of the open channel ([`OpenSpec`]):
    /// p = 0, each keeps the velocity it left the channel with, and is deleted at the buffer's
    /// end (Lastiwka et al. 2009).
    Outflow,
}

impl RegionKind {
    /// Whether the region is filled with fluid particles at t = 0 (fluid, inflow, outflow).
    pub fn is_fluid(self) -> bool {
        matches!(
            self,
            RegionKind::Fluid | RegionKind::Inflow | RegionKind::Outflow
        )
    }

    /// The name in case files.
    pub fn name(self) -> &'static str {
        match self {
            RegionKind::Fluid => "fluid",
            RegionKind::Wall => "wall",
            RegionKind::Inflow => "inflow",
            RegionKind::Outflow => "outflow",
        }
    }
}

/// A region, validated.
#[derive(Debug, Clone)]
pub struct RegionSpec {
    /// Its name.
    pub name: String,
    /// Its key in the file, e.g. `regions[2]`.
    pub key: String,
    /// Fluid, wall, inflow or outflow.
    pub kind: RegionKind,
    /// A fluid (or inflow, outflow) region's index into [`Case::fluid_materials`] (its
    /// particles' `material`); 0 for a wall.
    pub material: u16,
    /// The space it fills.
    pub shape: ShapeSpec,
    /// Initial (fluid, outflow) or prescribed (wall, inflow) velocity (m/s).
    pub velocity: Vec<f64>,
}

/// A shape, validated (vectors have the case's dimension).
#[derive(Debug, Clone, PartialEq)]
pub enum ShapeSpec {
    /// The axis-aligned box lower < x < upper.
    Box {
        /// Lower corner.
        lower: Vec<f64>,
        /// Upper corner.
        upper: Vec<f64>,
    },
    /// The open disc (2D) or ball (3D) |x − center| < radius.
    Ball {
        /// Centre.
        center: Vec<f64>,
        /// Radius.
        radius: f64,
    },
    /// A simple polygon (2D), inside by the even–odd rule.
    Polygon {
        /// Corners, in order.
        vertices: Vec<[f64; 2]>,
    },
    /// `layers` lattice layers outside the box [lower, upper], corners included, except the
    /// part straight across the `open` face.
    BoxShell {
        /// Lower corner of the box the shell surrounds.
        lower: Vec<f64>,
        /// Upper corner.
        upper: Vec<f64>,
        /// Layers, `None` for enough for a full kernel support.
        layers: Option<usize>,
        /// The open face `(axis, upper side)`.
        open: Option<(usize, bool)>,
    },
    /// Inside any of the shapes.
    Union(Vec<ShapeSpec>),
    /// Inside the first shape and none of the others.
    Difference(Vec<ShapeSpec>),
}

/// What a probe samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ProbeQuantity {
    /// Pressure (Pa).
    Pressure,
    /// Velocity (m/s), one column per component.
    Velocity,
}

/// A probe, validated.
#[derive(Debug, Clone)]
pub struct ProbeSpec {
    /// Column prefix.
    pub name: String,
    /// Where (m).
    pub point: Vec<f64>,
    /// What.
    pub quantity: ProbeQuantity,
}
