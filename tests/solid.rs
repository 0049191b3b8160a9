//! Total-Lagrangian SPH solids: exactness, conservation, and coarse versions of every
//! `ryushi validate solid` benchmark against its closed form.

use nalgebra::{SMatrix, SVector};
use ryushi::scene::{lattice_points, perturb_points};
use ryushi::solid::{
    Elastic, MohrCoulomb, Solid, SolidGradient, SolidMaterial, SolidOptions, material_gradient,
};

fn rock() -> Elastic {
    Elastic {
        density: 2000.0,
        young: 1e8,
        poisson: 0.25,
    }
}

fn disordered_block<const D: usize>(n: usize, dx: f64, seed: u64) -> Vec<SVector<f64, D>> {
    block::<D>(n, dx, seed, 0.2)
}

fn block<const D: usize>(n: usize, dx: f64, seed: u64, disorder: f64) -> Vec<SVector<f64, D>> {
    let mut p = lattice_points::<D>(SVector::zeros(), dx, [n; D]);
    perturb_points(&mut p, disorder * dx, seed);
    p
}

fn patch_test<const D: usize>(n: usize) {
    let dx = 0.1;
    let x0 = disordered_block::<D>(n, dx, 11);
    let body = Solid::new(
        x0.clone(),
        dx,
        SolidMaterial::NeoHookean(rock()),
        SolidOptions::default(),
    )
    .unwrap();
    let f0 = SMatrix::<f64, D, D>::from_fn(|r, c| {
        if r == c {
            1.1 + 0.05 * r as f64
        } else {
            0.07 * (r as f64 - c as f64 + 0.5)
        }
    });
    let shift = SVector::<f64, D>::repeat(0.3);
    let x: Vec<_> = x0.iter().map(|p| f0 * p + shift).collect();
    let f = material_gradient(body.reference(), &x);
    let worst = f.iter().map(|fi| (fi - f0).amax()).fold(0.0, f64::max);
    assert!(
        worst < 1e-12,
        "max |F_i − F₀| = {worst:e} on a disordered {D}D block"
    );
}

#[test]
fn patch_test_homogeneous_deformation_is_reproduced_exactly_2d() {
    patch_test::<2>(12);
}

#[test]
fn patch_test_homogeneous_deformation_is_reproduced_exactly_3d() {
    patch_test::<3>(7);
}

fn free_floating_momentum<const D: usize>(
    n: usize,
    gradient: SolidGradient,
    viscosity: f64,
    speed: f64,
) {
    let dx = 0.1;
    // The 2nd-order gradient is run on an ordered block: on a disordered free block its edge
    // weights went unstable at the default time step (docs/solids.md).
    let disorder = if gradient == SolidGradient::Corrected {
        0.2
    } else {
        0.0
    };
    let x0 = block::<D>(n, dx, 5, disorder);
    let mat = SolidMaterial::MohrCoulomb(MohrCoulomb {
        elastic: rock(),
        cohesion: 1e4,
        friction_angle: 30f64.to_radians(),
        dilatancy_angle: 10f64.to_radians(),
        tension_cutoff: 5e3,
        brittle: true,
        matching: Default::default(),
    });
    let opts = SolidOptions {
        hourglass: 2.0,
        viscosity,
        gradient,
        ..SolidOptions::default()
    };
    let mut body = Solid::new(x0, dx, mat, opts).unwrap();
    // A random-looking but deterministic velocity field: stretches, shears and spins.
    body.set_velocity(|i, x| {
        SVector::from_fn(|k, _| speed * (0.5 * ((i * (k + 3)) as f64).sin() + 2.0 * x[(k + 1) % D]))
    });
    let p0 = body.momentum();
    let scale: f64 = body
        .mass()
        .iter()
        .zip(&body.velocity)
        .map(|(m, v)| m * v.norm())
        .sum();
    for _ in 0..200 {
        body.step().unwrap();
    }
    let plastic = body
        .material_state()
        .iter()
        .filter(|s| s.plastic_strain > 0.0)
        .count();
    assert!(plastic > 0, "the test must exercise the return mapping");
    let drift = (body.momentum() - p0).amax() / scale;
    assert!(drift < 1e-13, "relative momentum drift {drift:e}");
}

#[test]
fn momentum_is_conserved_to_round_off_in_a_free_floating_plastic_solid_2d() {
    free_floating_momentum::<2>(10, SolidGradient::Corrected, 0.1, 1.0);
}

#[test]
fn momentum_is_conserved_to_round_off_in_a_free_floating_plastic_solid_3d() {
    free_floating_momentum::<3>(5, SolidGradient::Corrected, 0.1, 1.0);
}

// ---- coarse variants of `ryushi validate solid` -------------------------------------------
//
// Tolerances: every block and disc quantity converges to its closed form at first order in
// Δx (the surface layers, 2–3 particles deep, carry the discretisation error; docs/solids.md).
// The coarse runs use a quarter to a half of the validation resolution, so they are allowed
// the 3 % (10 % Brazilian) acceptance band scaled by that resolution ratio.

use ryushi::validate::solid::{
    BlockTest, SolidBenchConfig, block_material, disc_material, plate_period_expected, run_block,
    run_brazilian, run_plate,
};

fn relative(measured: f64, expected: f64) -> f64 {
    (measured - expected).abs() / expected
}

#[test]
fn coarse_plate_period_matches_beam_theory() {
    // 5 layers = half the acceptance resolution: 2 × 3 %.
    let (period, _) = run_plate(5, 0.005, 1.0, SolidGradient::SecondOrder).unwrap();
    let e = relative(period, plate_period_expected());
    assert!(
        e < 0.06,
        "plate period {period} vs {}: {e}",
        plate_period_expected()
    );
}

fn coarse_block(test: BlockTest, expected: f64) {
    // 10 particles across = a quarter of the validation's 40: 4 × 3 % = 12 %, with half of that
    // (6 %) the limit for the shear tests, whose error halves with Δx (+6.2 % at 10, +3.1 % at
    // 20, docs/solids.md) and 3 % for tension: between symmetry platens the stress is
    // homogeneous, so σ_t is reached everywhere at once at any resolution.
    let cfg = SolidBenchConfig::default();
    let out = run_block(test, &block_material(), 10, &cfg).unwrap();
    let tol = if matches!(test, BlockTest::Compression { .. }) {
        0.07
    } else {
        0.03
    };
    let e = relative(out.peak, expected);
    assert!(e < tol, "{test:?}: peak {} vs {expected}: {e}", out.peak);
}

#[test]
fn coarse_uniaxial_compression_peaks_at_the_mohr_coulomb_strength() {
    let m = block_material();
    coarse_block(
        BlockTest::Compression { confining: 0.0 },
        m.unconfined_strength(),
    );
}

#[test]
fn coarse_uniaxial_tension_peaks_at_the_tension_cutoff() {
    coarse_block(BlockTest::UniaxialTension, block_material().tension_cutoff);
}

#[test]
fn coarse_biaxial_tension_peaks_at_the_tension_cutoff() {
    coarse_block(BlockTest::BiaxialTension, block_material().tension_cutoff);
}

#[test]
fn coarse_biaxial_compression_peaks_follow_the_mohr_coulomb_envelope() {
    let m = block_material();
    for s in [0.5, 2.0] {
        let confining = s * m.cohesion;
        coarse_block(
            BlockTest::Compression { confining },
            m.confined_strength(confining),
        );
    }
}

#[test]
fn coarse_brazilian_strength_is_the_tension_cutoff_and_cracks_at_the_centre() {
    let cfg = SolidBenchConfig::default();
    let m = disc_material();
    let out = run_brazilian(&m, 40, &cfg).unwrap();
    let e = relative(out.strength, m.tension_cutoff);
    assert!(
        e < 0.10,
        "2P/(πD) = {} vs σ_t = {}",
        out.strength,
        m.tension_cutoff
    );
    assert!(
        out.origin_distance < 0.1,
        "first cut-off {} D from the centre",
        out.origin_distance
    );
}

// ---- symmetry platens --------------------------------------------------------------------

use ryushi::solid::{Platen, PlatenContact};

/// A lattice block between 2D symmetry platens on every face, moving with the affine velocity
/// v = A X (A diagonal: the platens' normal velocities): with mirror particles every particle
/// has its interior support, so the uniform stress of the homogeneous motion is a discrete
/// equilibrium and the motion must stay affine (zero acceleration) to round-off, corners
/// included (they need the reflections in two or three planes), and each platen's reaction is
/// the traction −σ_nn A of that stress on its face.
fn symmetry_platens_keep_a_homogeneous_motion<const D: usize>(n: usize) {
    let dx = 0.1;
    let x0 = lattice_points::<D>(SVector::repeat(0.5 * dx), dx, [n; D]);
    let width = n as f64 * dx;
    let mut body = Solid::new(
        x0,
        dx,
        SolidMaterial::NeoHookean(rock()),
        SolidOptions {
            viscosity: 0.1,
            ..SolidOptions::default()
        },
    )
    .unwrap();
    let rate =
        SVector::<f64, D>::from_fn(|k, _| 0.2 * (k as f64 + 1.0) * if k == 0 { -1.0 } else { 1.0 });
    for k in 0..D {
        for upper in [false, true] {
            let mut normal = SVector::<f64, D>::zeros();
            normal[k] = if upper { -1.0 } else { 1.0 };
            let mut point = SVector::<f64, D>::zeros();
            let mut velocity = SVector::<f64, D>::zeros();
            if upper {
                point[k] = width;
                velocity[k] = rate[k] * width;
            }
            body.add_platen(Platen {
                normal,
                point,
                velocity,
                start: 0.0,
                ramp: 0.0,
                offset: 0.5 * dx,
                contact: PlatenContact::Symmetric,
            })
            .unwrap();
        }
    }
    assert!(body.mirror_count() > 0);
    body.set_velocity(|_, x| x.component_mul(&rate));
    for _ in 0..100 {
        body.step().unwrap();
    }
    let reference = body.reference().position.clone();
    let worst = (0..body.len())
        .map(|i| (body.velocity[i] - reference[i].component_mul(&rate)).amax())
        .fold(0.0, f64::max);
    let scale = rate.amax() * width;
    assert!(
        worst < 1e-10 * scale,
        "{D}D: velocity departs from the affine field by {worst:e} (scale {scale:e})"
    );
    let s = body.cauchy_stress();
    let spread = s.iter().map(|si| (si - s[0]).amax()).fold(0.0, f64::max);
    assert!(
        s[0].amax() > 0.0 && spread < 1e-9 * s[0].amax(),
        "{D}D: stress spread {spread:e} of {:e}",
        s[0].amax()
    );
    // Each platen's reaction is the traction of the homogeneous stress on its face:
    // R·n = −(n·σ n) A, with the face's current area A = Π_{j ≠ k} W F_jj.
    let f = body.deformation()[0];
    for k in 0..2 * D {
        let axis = k / 2;
        let platen = body.platen(k).unwrap();
        let area: f64 = (0..D)
            .filter(|&j| j != axis)
            .map(|j| width * f[(j, j)])
            .product();
        let expected = -s[0][(axis, axis)] * area;
        let got = body.platen_reaction(k).unwrap().dot(&platen.normal);
        assert!(
            (got - expected).abs() < 1e-9 * expected.abs(),
            "{D}D platen {k}: reaction {got:e} vs −σ A = {expected:e}"
        );
    }
}

#[test]
fn symmetry_platens_make_a_homogeneous_stress_an_exact_equilibrium_2d() {
    symmetry_platens_keep_a_homogeneous_motion::<2>(10);
}

#[test]
fn symmetry_platens_make_a_homogeneous_stress_an_exact_equilibrium_3d() {
    symmetry_platens_keep_a_homogeneous_motion::<3>(6);
}

#[test]
fn a_symmetry_platen_with_particles_behind_it_is_rejected() {
    let dx = 0.1;
    let x0 = lattice_points::<2>(SVector::repeat(0.5 * dx), dx, [6, 6]);
    let mut body = Solid::new(
        x0,
        dx,
        SolidMaterial::NeoHookean(rock()),
        SolidOptions::default(),
    )
    .unwrap();
    let err = body
        .add_platen(Platen {
            normal: SVector::from([0.0, 1.0]),
            point: SVector::from([0.0, 0.2]),
            velocity: SVector::zeros(),
            start: 0.0,
            ramp: 0.0,
            offset: 0.5 * dx,
            contact: PlatenContact::Symmetric,
        })
        .unwrap_err()
        .to_string();
    assert!(err.contains("behind a symmetry platen"), "{err}");
}

// ---- J2 (von Mises) in 3D -----------------------------------------------------------------

#[test]
fn coarse_j2_tension_3d_is_elastic_then_yields_at_the_yield_stress() {
    use ryushi::validate::solid::{j2_material, run_j2_tension_3d};
    let m = j2_material();
    let out = run_j2_tension_3d(&m, 5, &SolidBenchConfig::default()).unwrap();
    // A homogeneous stress between symmetry platens: the closed forms of one material point,
    // up to the quasi-static loading's dynamic and viscous stresses (1 %).
    let e = relative(out.elastic_stress, out.elastic_expected);
    assert!(
        e < 0.01,
        "elastic: {} vs E ln λ / J = {}",
        out.elastic_stress,
        out.elastic_expected
    );
    let e = relative(out.plateau, m.yield_stress);
    assert!(
        e < 0.01,
        "plateau {} vs σ_y {}",
        out.plateau,
        m.yield_stress
    );
}
