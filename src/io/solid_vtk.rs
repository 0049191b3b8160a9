//! ParaView output of TLSPH solids: one `.vtp` per frame (VTK XML PolyData, inline base64
//! binary arrays, as [`super::vtk`]) with one vertex per solid particle at its current position
//! and the solid fields as point data.

use super::atomic::write_atomic;
use super::vtk::{data_array, f64_bytes, vec3_bytes};
use crate::Result;
use crate::solid::Solid;
use std::fmt::Write as _;
use std::path::Path;

/// The point-data arrays of a solid frame: displacement u = x − X and velocity (3 components),
/// the Cauchy stress as the six components xx, yy, zz, xy, yz, zx (plane strain's σ_zz
/// included), the von Mises stress sqrt(3/2 s:s), the mean stress tr σ/3 (positive in tension),
/// the accumulated equivalent plastic strain ε̄ᵖ, the cut-off (damage) flag (1 once the tension
/// cut-off has been reached), the yield mode of the latest return (0 elastic, 1 shear, 2 apex,
/// 3 tension), the clamp flag, the body (region) index and the particle id.
pub const SOLID_POINT_ARRAYS: [&str; 12] = [
    "displacement",
    "velocity",
    "stress",
    "von_mises",
    "mean_stress",
    "plastic_strain",
    "cracked",
    "yield_mode",
    "clamped",
    "body",
    "id",
    "max_principal_trial",
];

fn i32_bytes(v: impl Iterator<Item = i32>) -> Vec<u8> {
    v.flat_map(i32::to_le_bytes).collect()
}

/// The `.vtp` text of the solid `bodies` at `time` and `step` (particles numbered body by body,
/// in each body's order).
pub fn solid_vtp_string<const D: usize>(bodies: &[Solid<D>], time: f64, step: usize) -> String {
    let n: usize = bodies.iter().map(Solid::len).sum();
    let mut s = String::with_capacity(300 * n + 2000);
    s.push_str("<?xml version=\"1.0\"?>\n");
    s.push_str("<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n");
    s.push_str("  <PolyData>\n    <FieldData>\n");
    let _ = writeln!(
        s,
        "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{time:e}</DataArray>"
    );
    let _ = writeln!(
        s,
        "      <DataArray type=\"Int64\" Name=\"step\" NumberOfTuples=\"1\" format=\"ascii\">{step}</DataArray>"
    );
    s.push_str("    </FieldData>\n");
    let _ = writeln!(
        s,
        "    <Piece NumberOfPoints=\"{n}\" NumberOfVerts=\"{n}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">"
    );
    s.push_str("      <PointData Scalars=\"von_mises\" Vectors=\"displacement\">\n");
    let disp: Vec<_> = bodies.iter().flat_map(Solid::displacement).collect();
    data_array(&mut s, "Float64", "displacement", 3, &vec3_bytes(&disp));
    let vel: Vec<_> = bodies.iter().flat_map(|b| b.velocity.clone()).collect();
    data_array(&mut s, "Float64", "velocity", 3, &vec3_bytes(&vel));
    let stress = f64_bytes(bodies.iter().flat_map(|b| {
        b.cauchy_stress().iter().flat_map(|m| {
            [
                m[(0, 0)],
                m[(1, 1)],
                m[(2, 2)],
                m[(0, 1)],
                m[(1, 2)],
                m[(2, 0)],
            ]
        })
    }));
    data_array(&mut s, "Float64", "stress", 6, &stress);
    let vm = f64_bytes(bodies.iter().flat_map(Solid::von_mises));
    data_array(&mut s, "Float64", "von_mises", 1, &vm);
    let mean = f64_bytes(bodies.iter().flat_map(Solid::mean_stress));
    data_array(&mut s, "Float64", "mean_stress", 1, &mean);
    let states = || bodies.iter().flat_map(|b| b.material_state().iter());
    data_array(
        &mut s,
        "Float64",
        "plastic_strain",
        1,
        &f64_bytes(states().map(|st| st.plastic_strain)),
    );
    data_array(
        &mut s,
        "Int32",
        "cracked",
        1,
        &i32_bytes(states().map(|st| i32::from(st.cracked))),
    );
    data_array(
        &mut s,
        "Int32",
        "yield_mode",
        1,
        &i32_bytes(states().map(|st| st.mode as i32)),
    );
    let clamped = bodies
        .iter()
        .flat_map(|b| b.clamped().iter().map(|&c| i32::from(c)));
    data_array(&mut s, "Int32", "clamped", 1, &i32_bytes(clamped));
    let body = bodies
        .iter()
        .enumerate()
        .flat_map(|(k, b)| std::iter::repeat_n(k as i32, b.len()));
    data_array(&mut s, "Int32", "body", 1, &i32_bytes(body));
    let id: Vec<u8> = (0..n as i64).flat_map(i64::to_le_bytes).collect();
    data_array(&mut s, "Int64", "id", 1, &id);
    data_array(
        &mut s,
        "Float64",
        "max_principal_trial",
        1,
        &f64_bytes(states().map(|st| st.trial_max_principal)),
    );
    s.push_str("      </PointData>\n      <Points>\n");
    let pos: Vec<_> = bodies.iter().flat_map(|b| b.position.clone()).collect();
    data_array(&mut s, "Float64", "Points", 3, &vec3_bytes(&pos));
    s.push_str("      </Points>\n      <Verts>\n");
    let conn: Vec<u8> = (0..n as i64).flat_map(i64::to_le_bytes).collect();
    data_array(&mut s, "Int64", "connectivity", 1, &conn);
    let offsets: Vec<u8> = (1..=n as i64).flat_map(i64::to_le_bytes).collect();
    data_array(&mut s, "Int64", "offsets", 1, &offsets);
    s.push_str("      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n");
    s
}

/// Writes the solid `bodies` as a `.vtp` file (atomically).
pub fn write_solid_vtp<const D: usize>(
    path: &Path,
    bodies: &[Solid<D>],
    time: f64,
    step: usize,
) -> Result<()> {
    write_atomic(path, solid_vtp_string(bodies, time, step).as_bytes())
}
